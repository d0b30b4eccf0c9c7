#!/usr/bin/env bash
# CTest's e2e.script: scripts/e2e (the same script the compose e2e service runs) against a local
# `easel serve --arm sim` on a free port and a scratch data dir.
#   e2e_local_server.sh <easel binary> <source dir>
set -euo pipefail
easel="$1"
src="$2"
# shellcheck source=tests/support/live_server.sh
source "$src/tests/support/live_server.sh"
start_live_server "$easel" --arm sim --web-dir "$src/clients/web"
"$src/scripts/e2e" "$EASEL_URL"
