#!/usr/bin/env python3
"""Checks what examples/paint_sample.py downloaded: canvas.png is a whole PNG and recording.glb a
glTF 2.0 binary that follows the recording convention (docs/sim.md): one stroke node per executed
stroke, an animation named "session".

    check_downloads.py OUT_DIR [--require-recording]

Exits 0 when every file present (and required) is valid, 1 with the reason otherwise.
"""

import argparse
import json
import os
import struct
import sys
import zlib


def check_png(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("does not start with the PNG signature")
    offset = 8
    width = height = None
    chunks = []
    while offset < len(data):
        if offset + 12 > len(data):
            raise ValueError(f"truncated chunk header at byte {offset}")
        length, kind = struct.unpack(">I4s", data[offset:offset + 8])
        end = offset + 12 + length
        if end > len(data):
            raise ValueError(f"chunk {kind!r} runs past the end of the file")
        body = data[offset + 8:offset + 8 + length]
        crc = struct.unpack(">I", data[end - 4:end])[0]
        if zlib.crc32(kind + body) != crc:
            raise ValueError(f"CRC mismatch in chunk {kind!r}")
        if kind == b"IHDR":
            width, height = struct.unpack(">II", body[:8])
        chunks.append(kind)
        offset = end
    if not chunks or chunks[0] != b"IHDR" or chunks[-1] != b"IEND" or b"IDAT" not in chunks:
        raise ValueError(f"chunks {chunks[:3]}…{chunks[-1:]}: not IHDR … IDAT … IEND")
    if not width or not height:
        raise ValueError("empty image")
    return f"a valid {width}x{height} PNG, {len(data)} bytes"


def check_glb(path):
    data = open(path, "rb").read()
    if len(data) < 20:
        raise ValueError("shorter than a GLB header")
    magic, version, length = struct.unpack("<4sII", data[:12])
    if magic != b"glTF" or version != 2:
        raise ValueError(f"header {magic!r} version {version}: not glTF 2.0 binary")
    if length != len(data):
        raise ValueError(f"header says {length} bytes, the file has {len(data)}")
    chunk_length, chunk_kind = struct.unpack("<I4s", data[12:20])
    if chunk_kind != b"JSON":
        raise ValueError("the first chunk is not JSON")
    gltf = json.loads(data[20:20 + chunk_length])
    if gltf.get("asset", {}).get("version") != "2.0":
        raise ValueError(f"asset.version is {gltf.get('asset', {}).get('version')!r}")
    easel = gltf["asset"].get("extras", {}).get("easel", {})
    executed = easel.get("strokes_executed")
    if not isinstance(executed, int) or executed <= 0:
        raise ValueError(f"asset.extras.easel.strokes_executed is {executed!r}")
    strokes = [n for n in gltf.get("nodes", []) if n.get("name", "").startswith("stroke_")]
    if len(strokes) != executed:
        raise ValueError(f"{len(strokes)} stroke nodes for {executed} executed strokes")
    animations = [a.get("name") for a in gltf.get("animations", [])]
    if "session" not in animations:
        raise ValueError(f"no animation 'session' (animations: {animations})")
    return f"glTF 2.0, {executed} strokes, {easel.get('duration_s', 0):.1f} s, {len(data)} bytes"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", help="the folder paint_sample.py downloaded into")
    parser.add_argument("--require-recording", action="store_true",
                        help="fail when recording.glb is absent (a server with --arm sim)")
    args = parser.parse_args()
    checks = [("canvas.png", check_png, True),
              ("recording.glb", check_glb, args.require_recording)]
    failed = False
    for name, check, required in checks:
        path = os.path.join(args.out, name)
        if not os.path.exists(path):
            if required:
                print(f"{name}: not downloaded", file=sys.stderr)
                failed = True
            continue
        try:
            print(f"{name}: {check(path)}")
        except (ValueError, KeyError, json.JSONDecodeError, struct.error) as error:
            print(f"{name}: {error}", file=sys.stderr)
            failed = True
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
