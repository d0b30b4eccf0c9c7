#!/usr/bin/env python3
"""Paints a bundled sample scene on an Easel server and downloads the result.

    python3 clients/python/examples/paint_sample.py --server http://127.0.0.1:8080 --out result/

Submits `--sample` (default vase), follows the job with a progress bar, and downloads canvas.png
(and recording.glb when the job made one) into --out. Exits 0 when the job succeeded, 1 when it
failed or was cancelled, 2 on an error talking to the server.
"""

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from easel_client import EaselClient, EaselError  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--server", default=os.environ.get("EASEL_SERVER", "http://127.0.0.1:8080"))
    parser.add_argument("--token", default=os.environ.get("EASEL_TOKEN"))
    parser.add_argument("--sample", default="vase")
    parser.add_argument("--params", help="JSON object of stage sections, e.g. '{\"paint\": {}}'")
    parser.add_argument("--out", default=".", help="folder for the downloaded files")
    args = parser.parse_args()

    easel = EaselClient(args.server, token=args.token)
    try:
        params = json.loads(args.params) if args.params else None
        job = easel.submit(sample=args.sample, params=params)
        print(f"submitted job {job['id']}", file=sys.stderr)
        job = easel.wait(job["id"])
        if job["state"] != "succeeded":
            print(f"job {job['state']}: {job.get('error', '')}", file=sys.stderr)
            return 1
        os.makedirs(args.out, exist_ok=True)
        for name in ("canvas.png", "recording.glb"):
            if name in job["artifacts"]:
                path = easel.download(job["id"], name, os.path.join(args.out, name))
                print(f"downloaded {path}", file=sys.stderr)
            elif name == "canvas.png":
                print("the job has no canvas.png", file=sys.stderr)
                return 1
        return 0
    except EaselError as error:
        print(f"easel: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
