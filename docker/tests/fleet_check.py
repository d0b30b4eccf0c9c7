#!/usr/bin/env python3
"""Checks two Easel nodes that share one PostgreSQL job store and one job folder.

    fleet_check.py URL_A URL_B [--jobs N] [--timeout S]

CTest container.e2e runs it against compose's fleet profile (node-a and node-b, published on the
host). It checks, and exits 1 naming the first that fails:
  1. GET /v1/nodes on each node lists both, each node's own entry marked `self`, both with the
     simulated arm;
  2. N jobs of the bundled sample (no feedback rounds), all submitted to A, all succeed, and the
     `node` fields name both nodes (each ran at least one: one worker per node, so while A paints
     one job B claims the next); B reports each job as A does;
  3. a job submitted to A asking for B (the multipart field `node`) is followed to its end over A's
     WebSocket (its events come from B through the store), and A reports it succeeded on B; its
     canvas.png, written by B into the shared job folder, is the same PNG from either node.
Exits 2 when a node does not answer.
"""

import argparse
import json
import os
import signal
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "clients", "python"))

from easel_client import TERMINAL_STATES as TERMINAL, EaselClient, EaselError, EventType  # noqa: E402

PARAMS = {"paint": {"rounds": 0}}
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def fail(message):
    print(f"fleet_check: FAILED: {message}", file=sys.stderr)
    sys.exit(1)


def submit(client, node=None):
    """POST /v1/jobs with the sample, as `curl -F sample=vase -F 'params=…;type=application/json'`."""
    files = [("sample", (None, "vase")), ("params", (None, json.dumps(PARAMS), "application/json"))]
    if node is not None:
        files.append(("node", (None, node)))
    return client._request("POST", "/v1/jobs", files=files).json()


def wait_all(client, ids, deadline):
    jobs = {}
    while True:
        for job_id in ids:
            if job_id not in jobs:
                job = client.job(job_id)
                if job["state"] in TERMINAL:
                    jobs[job_id] = job
        if len(jobs) == len(ids):
            return [jobs[i] for i in ids]
        if time.monotonic() > deadline:
            left = {i: client.job(i)["state"] for i in ids if i not in jobs}
            fail(f"jobs not finished within the time allowed: {left}")
        time.sleep(0.5)


def own_name(client, label):
    nodes = client._request("GET", "/v1/nodes").json()["nodes"]
    own = [n["name"] for n in nodes if n["self"]]
    if len(own) != 1:
        fail(f"{label}'s /v1/nodes marks {len(own)} nodes as self: {nodes}")
    return own[0], nodes


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("url_a")
    parser.add_argument("url_b")
    parser.add_argument("--jobs", type=int, default=4)
    parser.add_argument("--timeout", type=int, default=300, help="seconds for all the checks")
    args = parser.parse_args()
    deadline = time.monotonic() + args.timeout
    # The WebSocket follow below has no deadline of its own.
    signal.signal(signal.SIGALRM, lambda *_: fail(f"the checks took more than {args.timeout + 10} s"))
    signal.alarm(args.timeout + 10)
    a = EaselClient(args.url_a)
    b = EaselClient(args.url_b)

    # 1. Both nodes list both.
    name_a, nodes_a = own_name(a, "A")
    name_b, nodes_b = own_name(b, "B")
    if name_a == name_b:
        fail(f"both nodes call themselves {name_a!r}")
    for label, nodes in (("A", nodes_a), ("B", nodes_b)):
        arms = {n["name"]: n["arm"] for n in nodes}
        if arms.get(name_a) != "sim" or arms.get(name_b) != "sim":
            fail(f"{label}'s /v1/nodes does not list {name_a} and {name_b} with the simulated arm: {nodes}")
        # What compose tells each node to advertise (--advertise), not the 0.0.0.0 it binds.
        addresses = {n["name"]: n["address"] for n in nodes}
        for name in (name_a, name_b):
            if addresses.get(name) != f"{name}:8080":
                fail(f"{label}'s /v1/nodes gives {name} the address {addresses.get(name)!r}, not {name}:8080")
    print(f"fleet_check: nodes {name_a} (A) and {name_b} (B), each listed by both")

    # 2. N jobs submitted to A, run by both.
    ids = [submit(a)["id"] for _ in range(args.jobs)]
    jobs = wait_all(a, ids, deadline)
    for job in jobs:
        print(f"fleet_check: job {job['id']} {job['state']} on {job.get('node')}")
    bad = [(j["id"], j["state"], j.get("error")) for j in jobs if j["state"] != "succeeded"]
    if bad:
        fail(f"jobs that did not succeed: {bad}")
    ran = {j.get("node") for j in jobs}
    if ran != {name_a, name_b}:
        fail(f"the {args.jobs} jobs ran on {sorted(map(str, ran))}, not on both {name_a} and {name_b}")
    for job in jobs:
        other = b.job(job["id"])
        if (other["state"], other.get("node")) != ("succeeded", job["node"]):
            fail(f"B reports job {job['id']} as {other['state']} on {other.get('node')}, A as succeeded on {job['node']}")
    counts = {n: sum(1 for j in jobs if j["node"] == n) for n in (name_a, name_b)}
    print(f"fleet_check: {args.jobs} jobs submitted to A succeeded, ran on both: {counts}")

    # 3. A job asked of B, followed on A.
    job_id = submit(a, node=name_b)["id"]
    seen = []

    def on_event(event):
        kind = event.get("type")
        seen.append(kind)
        if kind == EventType.JOB and event.get("state") in TERMINAL:
            return False
        return not (kind == EventType.RESYNC and a.job(job_id)["state"] in TERMINAL)

    a.follow(job_id, on_event)
    job = a.job(job_id)
    if (job["state"], job.get("node")) != ("succeeded", name_b):
        fail(f"the job asked of {name_b} is {job['state']} on {job.get('node')} by A ({job.get('error')})")
    if EventType.PROGRESS not in seen:
        fail(f"A's WebSocket gave no progress event of the job B ran: {seen}")
    canvas_a = a.artifact(job_id, "canvas.png")
    canvas_b = b.artifact(job_id, "canvas.png")
    if not canvas_a.startswith(PNG_SIGNATURE) or canvas_a != canvas_b:
        fail(f"canvas.png of job {job_id}: {len(canvas_a)} bytes from A, {len(canvas_b)} from B, "
             f"PNG from A: {canvas_a.startswith(PNG_SIGNATURE)}")
    print(f"fleet_check: job {job_id} asked of {name_b} via A: succeeded on {name_b}, {len(seen)} events "
          f"over A's WebSocket, canvas.png ({len(canvas_a)} bytes) the same from both")
    print("fleet_check: passed")


if __name__ == "__main__":
    try:
        main()
    except EaselError as error:
        print(f"fleet_check: {error}", file=sys.stderr)
        sys.exit(2)
