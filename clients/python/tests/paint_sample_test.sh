#!/usr/bin/env bash
# Runs examples/paint_sample.py against a live `easel serve --arm sim` and checks what it
# downloaded: canvas.png a whole PNG, recording.glb a glTF 2.0 binary with one stroke node per
# executed stroke (tests/check_downloads.py). Usage: paint_sample_test.sh <easel binary> <source
# dir>. Exit 77 (skipped) when no python3 with requests + websockets is installed
# (scripts/install-deps installs them).
set -euo pipefail
easel="$1"
src="$2"
source "$src/tests/support/live_server.sh"
python="$(find_client_python)" || {
  echo "no python3 with requests and websockets; run scripts/install-deps" >&2
  exit 77
}
start_live_server "$easel" --arm sim
# One brush, eight colours and no visual-feedback rounds keep the job short (about 60 strokes);
# it is otherwise the standard job on the bundled sample.
"$python" "$src/clients/python/examples/paint_sample.py" --server "$EASEL_URL" --sample vase \
  --params '{"paint": {"rounds": 0}, "plan": {"radii_mm": [6.0]}, "colours": {"k": 8}}' \
  --out "$LIVE_DIR/out"
"$python" "$src/clients/python/tests/check_downloads.py" "$LIVE_DIR/out" --require-recording
