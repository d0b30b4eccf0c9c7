#!/usr/bin/env python3
"""The finished jobs of an Easel server and a SHA-256 of each of their artifacts, as JSON.

    job_snapshot.py SERVER_URL [--min-jobs N] > snapshot.json

CTest container.e2e takes one before the server container is replaced and one after, and compares
them byte for byte: the jobs and their files live in the data volume, not in the container. Exits 1
when fewer than --min-jobs (default 1) jobs succeeded or a succeeded job has no canvas.png or
recording.glb (then there is nothing worth comparing), 2 when the server does not answer.
"""

import argparse
import hashlib
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "clients", "python"))

from easel_client import EaselClient, EaselError  # noqa: E402

# The artifacts every finished sample job must have (scripts/e2e downloads and checks both).
REQUIRED = ("canvas.png", "recording.glb")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("server")
    parser.add_argument("--min-jobs", type=int, default=1)
    args = parser.parse_args()
    easel = EaselClient(args.server)
    try:
        jobs = easel.jobs(state="succeeded", limit=1000)
        snapshot = {}
        for job in sorted(jobs, key=lambda j: j["id"]):
            missing = [name for name in REQUIRED if name not in job["artifacts"]]
            if missing:
                print(f"job_snapshot: job {job['id']} has no {', '.join(missing)}", file=sys.stderr)
                return 1
            snapshot[job["id"]] = {name: hashlib.sha256(easel.artifact(job["id"], name)).hexdigest()
                                   for name in sorted(job["artifacts"])}
    except EaselError as error:
        print(f"job_snapshot: {error}", file=sys.stderr)
        return 2
    if len(snapshot) < args.min_jobs:
        print(f"job_snapshot: {len(snapshot)} succeeded jobs, expected at least {args.min_jobs}",
              file=sys.stderr)
        return 1
    json.dump(snapshot, sys.stdout, indent=1, sort_keys=True)
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
