#!/usr/bin/env bash
# Runs tests/client_test.py against a live `easel serve` (the 2D paint model). Usage:
# client_test.sh <easel binary> <source dir>. Exit 77 (skipped) when no python3 with requests +
# websockets is installed (scripts/install-deps installs them).
set -euo pipefail
easel="$1"
src="$2"
source "$src/tests/support/live_server.sh"
python="$(find_client_python)" || {
  echo "no python3 with requests and websockets; run scripts/install-deps" >&2
  exit 77
}
start_live_server "$easel"
"$python" "$src/clients/python/tests/client_test.py" "$src"
