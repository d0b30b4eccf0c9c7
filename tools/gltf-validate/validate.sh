#!/usr/bin/env bash
# Runs validate.mjs on a glTF file. Exit 77 (CTest: skipped) when node or the pinned validator is
# absent (scripts/install-deps runs `npm ci` in tools/gltf-validate/).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
if ! command -v node >/dev/null 2>&1; then
  echo "gltf-validate: node is absent; install nodejs and run scripts/install-deps" >&2
  exit 77
fi
if [ ! -d "$here/node_modules/gltf-validator" ]; then
  echo "gltf-validate: $here/node_modules/gltf-validator is absent; run scripts/install-deps (npm ci in tools/gltf-validate/)" >&2
  exit 77
fi
exec node "$here/validate.mjs" "$@"
