# Sourced by the shell tests that need a live `easel serve`:
#   source tests/support/live_server.sh
#   start_live_server <easel binary> [serve options...]   # sets EASEL_URL, LIVE_DIR, LIVE_PID
# The server gets a free port (--port 0) and a scratch data directory; it is stopped (SIGTERM) and
# the scratch directory removed when the sourcing script exits.

LIVE_DIR="$(mktemp -d "${TMPDIR:-/tmp}/easel-live.XXXXXX")"
LIVE_PID=""

stop_live_server() {
  if [ -n "$LIVE_PID" ] && kill -0 "$LIVE_PID" 2>/dev/null; then
    kill -TERM "$LIVE_PID" 2>/dev/null || true
    for _ in $(seq 1 100); do kill -0 "$LIVE_PID" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$LIVE_PID" 2>/dev/null || true
  fi
  LIVE_PID=""
}

live_server_cleanup() {
  local rc=$?
  stop_live_server
  if [ "$rc" -ne 0 ] && [ -f "$LIVE_DIR/server.log" ]; then
    echo "--- server log (last 30 lines) ---" >&2
    tail -n 30 "$LIVE_DIR/server.log" >&2
  fi
  rm -rf "$LIVE_DIR"
  exit "$rc"
}
trap live_server_cleanup EXIT

start_live_server() {
  local easel="$1"
  shift
  # The log exists before the server is started: the background job may open it only after the
  # first read below, and under `set -e` a failing sed there ends the calling test.
  : >"$LIVE_DIR/server.log"
  "$easel" serve --port 0 --data-dir "$LIVE_DIR/data" "$@" 2>"$LIVE_DIR/server.log" &
  LIVE_PID=$!
  local port=""
  for _ in $(seq 1 300); do
    port="$(sed -n 's|.*serving on http://[0-9.]*:\([0-9]*\)/.*|\1|p' "$LIVE_DIR/server.log")"
    [ -n "$port" ] && break
    kill -0 "$LIVE_PID" 2>/dev/null || { echo "easel serve exited early" >&2; return 1; }
    sleep 0.1
  done
  [ -n "$port" ] || { echo "easel serve did not report its port" >&2; return 1; }
  EASEL_URL="http://127.0.0.1:$port"
  export EASEL_URL
}

# The first python3 on PATH that has Debian's requests and websockets (a pyenv shim may not).
find_client_python() {
  local p
  for p in $(type -ap python3); do
    if "$p" -c 'import requests, websockets' 2>/dev/null; then
      echo "$p"
      return 0
    fi
  done
  return 1
}
