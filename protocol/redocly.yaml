# Lint configuration for openapi.yaml: every recommended rule as an error. The two WebSocket
# operations answer 101 instead of a 2xx; that exception is listed in .redocly.lint-ignore.yaml.
extends:
  - recommended-strict
