#!/usr/bin/env bash
# Runs one browser test file with node:test. Exit 77 (CTest: skipped) when what it needs is absent:
# Debian's chromium and the npm modules (scripts/install-deps installs both).
set -euo pipefail
test_file="$1"
here="$(cd "$(dirname "$0")" && pwd)"
chromium="${EASEL_CHROMIUM:-/usr/bin/chromium}"
if [ ! -x "$chromium" ]; then
  echo "e2e: $chromium is absent; run scripts/install-deps (Debian package chromium)" >&2
  exit 77
fi
for module in playwright-core three; do
  if [ ! -d "$here/../node_modules/$module" ]; then
    echo "e2e: clients/web/node_modules/$module is absent; run scripts/install-deps (npm ci in clients/web)" >&2
    exit 77
  fi
done
if ! command -v node >/dev/null 2>&1; then
  echo "e2e: node is absent" >&2
  exit 77
fi
cd "$here/.."
# Every API response and WebSocket frame the pages receive is checked against the OpenAPI spec
# after the test (protocol/tests/check_traffic.py: a real JSON Schema validator).
traffic="$(mktemp "${TMPDIR:-/tmp}/easel-e2e-traffic-XXXXXX.jsonl")"
status=0
EASEL_PROTOCOL_TRAFFIC="$traffic" node --test --test-reporter=spec "tests/$test_file" || status=$?
if [ "$status" -eq 0 ] && [ -s "$traffic" ]; then
  if python3 ../../protocol/tests/check_traffic.py "$traffic"; then
    echo "e2e: $(wc -l < "$traffic") responses and frames of the pages agree with protocol/openapi.yaml"
  else
    echo "e2e: the pages' traffic disagrees with protocol/openapi.yaml (kept in $traffic)" >&2
    exit 1
  fi
fi
rm -f "$traffic"
exit "$status"
