#!/usr/bin/env bash
# Runs examples/paint_sample.py against a live `easel serve` and checks the downloaded canvas.png
# is a valid PNG. Usage: paint_sample_test.sh <easel binary> <source dir>. Exit 77 (skipped) when
# no python3 with requests + websockets is installed (scripts/install-deps installs them).
set -euo pipefail
easel="$1"
src="$2"
source "$src/tests/support/live_server.sh"
python="$(find_client_python)" || {
  echo "no python3 with requests and websockets; run scripts/install-deps" >&2
  exit 77
}
start_live_server "$easel"
# No visual-feedback rounds keep the test short; the job is otherwise the
# standard one on the bundled sample.
"$python" "$src/clients/python/examples/paint_sample.py" --server "$EASEL_URL" --sample vase \
  --params '{"paint": {"rounds": 0}}' --out "$LIVE_DIR/out"
"$python" - "$LIVE_DIR/out/canvas.png" <<'PY'
import struct, sys, zlib
data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n", "canvas.png does not start with the PNG signature"
length, kind = struct.unpack(">I4s", data[8:16])
assert kind == b"IHDR" and length == 13, "the first chunk is not IHDR"
width, height = struct.unpack(">II", data[16:24])
assert width > 0 and height > 0, "empty image"
assert zlib.crc32(data[12:29]) == struct.unpack(">I", data[29:33])[0], "IHDR CRC mismatch"
assert data[-8:-4] == b"IEND", "no IEND chunk at the end"
print(f"canvas.png: a valid {width}x{height} PNG, {len(data)} bytes")
PY
