#!/usr/bin/env bash
# The Python client's tests against a live `easel serve`. Usage: live_test.sh <easel binary>
# <source dir> <case>, where case is
#   paint_sample  examples/paint_sample.py on the simulated arm; what it downloaded is checked:
#                 canvas.png a whole PNG, recording.glb a glTF 2.0 binary with one stroke node per
#                 executed stroke (tests/check_downloads.py)
#   client        tests/client_test.py on the 2D paint model (exit status 2 against a stopped
#                 server, the event stream reopened after a cut)
# Exit 77 (skipped) when no python3 with requests + websockets is installed (scripts/install-deps
# installs them).
set -euo pipefail
easel="$1"
src="$2"
case="$3"
# shellcheck source=tests/support/live_server.sh
source "$src/tests/support/live_server.sh"
python="$(find_client_python)" || {
  echo "no python3 with requests and websockets; run scripts/install-deps" >&2
  exit 77
}
case "$case" in
  paint_sample)
    start_live_server "$easel" --arm sim
    # One brush, eight colours and no visual-feedback rounds keep the job short (about 60
    # strokes); it is otherwise the standard job on the bundled sample.
    "$python" "$src/clients/python/examples/paint_sample.py" --server "$EASEL_URL" --sample vase \
      --params '{"paint": {"rounds": 0}, "plan": {"radii_mm": [6.0]}, "colours": {"k": 8}}' \
      --out "$LIVE_DIR/out"
    "$python" "$src/clients/python/tests/check_downloads.py" "$LIVE_DIR/out" --require-recording
    ;;
  client)
    start_live_server "$easel"
    "$python" "$src/clients/python/tests/client_test.py" "$src"
    ;;
  *)
    echo "live_test.sh: unknown case '$case' (paint_sample, client)" >&2
    exit 2
    ;;
esac
