# This file instructs Redocly's linter to ignore the rules contained for specific parts of your API.
# See https://redocly.com/docs/cli/ for more information.
openapi.yaml:
  operation-2xx-response:
    - '#/paths/~1v1~1jobs~1{id}~1events/get/responses'
    - '#/paths/~1v1~1events/get/responses'
