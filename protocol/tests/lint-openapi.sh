#!/usr/bin/env bash
# Lints protocol/openapi.yaml with the pinned @redocly/cli. Exit 77 (CTest: skipped) when the tools
# were not installed (scripts/install-deps runs `npm ci` in protocol/).
set -euo pipefail
dir="$1"
cd "$dir"
cli="./node_modules/.bin/redocly"
if [ ! -x "$cli" ]; then
  echo "openapi lint: $cli is absent; run scripts/install-deps (npm ci in protocol/)" >&2
  exit 77
fi

REDOCLY_TELEMETRY=off REDOCLY_SUPPRESS_UPDATE_NOTICE=true "$cli" lint --format=stylish openapi.yaml
