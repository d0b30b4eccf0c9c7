#!/usr/bin/env python3
"""A fleet of real `easel serve` processes on one real PostgreSQL database (docs/fleet.md).

1. Three nodes (the 2D paint model) share the store and a job folder; N jobs are submitted, each
   to a node in turn. Every job succeeds, and the nodes' logs together say each job ran exactly
   once ("easel: job X: running on node Y"): a job claimed twice would be named twice.
2. Two nodes with simulated arms: a job painting on one is SIGKILLed with its node. The other
   node takes it over when the lease runs out and finishes it; the stages that had finished
   before the kill were not run again (their start times in the manifest are unchanged), and the
   job names the node that finished it.

    fleet_test.py <easel binary> <easel-test-postgres binary> [jobs, default 30]

Exits 77 (skipped) when easel-test-postgres does: no PostgreSQL installed.
"""

import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
import urllib.request

LEASE_S = 3  # short, so the takeover comes quickly; heartbeat every second


def fail(message):
    print(f"FAIL: {message}", file=sys.stderr)
    sys.exit(1)


class Node:
    def __init__(self, easel, name, uri, tmp, jobs_dir, arm="model"):
        self.name = name
        self.log_path = os.path.join(tmp, f"{name}.log")
        self.log = open(self.log_path, "w+")
        self.process = subprocess.Popen(
            [easel, "serve", "--port", "0", "--no-dashboard", "--node", name, "--store", uri,
             "--data-dir", os.path.join(tmp, name), "--jobs-dir", jobs_dir, "--arm", arm,
             "--lease", str(LEASE_S), "--heartbeat", "1", "--queue", "64"],
            stdout=self.log, stderr=subprocess.STDOUT)
        self.port = self._wait_for_port()

    def _wait_for_port(self):
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            self.log.flush()
            m = re.search(r"serving on http://[0-9.]+:([0-9]+)/", self.text())
            if m:
                return int(m.group(1))
            if self.process.poll() is not None:
                fail(f"node {self.name} exited with {self.process.returncode}: {self.text()!r}")
            time.sleep(0.05)
        fail(f"node {self.name} did not say where it serves within 120 s")

    def text(self):
        with open(self.log_path) as f:
            return f.read()

    def runs(self):
        """job id -> how many times this node's log says it started running it."""
        counts = {}
        for job in re.findall(r"easel: job ([0-9a-f]{32}): running on node", self.text()):
            counts[job] = counts.get(job, 0) + 1
        return counts

    def stop(self):
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            self.process.wait(timeout=120)
        self.log.close()


def request(port, method, target, body=None, headers=None):
    r = urllib.request.Request(f"http://127.0.0.1:{port}{target}", data=body, method=method,
                               headers=headers or {})
    with urllib.request.urlopen(r, timeout=60) as response:
        return response.status, json.load(response)


def submit_sample(port, params):
    boundary = "easel-fleet-test"
    body = (f"--{boundary}\r\nContent-Disposition: form-data; name=\"sample\"\r\n\r\nvase\r\n"
            f"--{boundary}\r\nContent-Disposition: form-data; name=\"params\"\r\n"
            f"Content-Type: application/json\r\n\r\n{json.dumps(params)}\r\n"
            f"--{boundary}--\r\n").encode()
    status, job = request(port, "POST", "/v1/jobs", body,
                          {"Content-Type": f"multipart/form-data; boundary={boundary}"})
    if status != 202:
        fail(f"submit to port {port}: {status}")
    return job["id"]


def job(port, job_id):
    return request(port, "GET", f"/v1/jobs/{job_id}")[1]


def wait_until(what, predicate, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.1)
    fail(f"{what}: not within {timeout} s")


def many_jobs_once_each(easel, uri, tmp, count):
    jobs_dir = os.path.join(tmp, "jobs-1")
    nodes = [Node(easel, f"node-{i}", uri, tmp, jobs_dir) for i in range(3)]
    try:
        began = time.monotonic()
        ids = [submit_sample(nodes[i % 3].port, {"paint": {"rounds": 0}}) for i in range(count)]

        def all_finished():
            states = [job(nodes[0].port, i)["state"] for i in ids]
            return states if all(s in ("succeeded", "failed", "cancelled") for s in states) else None

        states = wait_until(f"{count} jobs finished", all_finished, 60 + 20 * count)
        took = time.monotonic() - began
        bad = [(i, s) for i, s in zip(ids, states) if s != "succeeded"]
        if bad:
            fail(f"jobs that did not succeed: {bad}")
        runs = {}
        per_node = {}
        for n in nodes:
            for job_id, times in n.runs().items():
                runs[job_id] = runs.get(job_id, 0) + times
                per_node[n.name] = per_node.get(n.name, 0) + times
        twice = {j: t for j, t in runs.items() if t != 1}
        if twice or set(runs) != set(ids):
            fail(f"not every job ran exactly once: ran {len(runs)} of {len(ids)}, "
                 f"more than once: {twice}")
        for n in nodes:
            for job_id in ids:
                if job(n.port, job_id)["state"] != "succeeded":
                    fail(f"node {n.name} does not show job {job_id} succeeded")
        print(f"{count} jobs on 3 nodes in {took:.1f} s, each run once; runs per node: "
              f"{per_node}")
    finally:
        for n in nodes:
            n.stop()


def stage_starts(jobs_dir, job_id):
    with open(os.path.join(jobs_dir, job_id, "work", "manifest.json")) as f:
        manifest = json.load(f)
    return {s["name"]: s.get("started", "") for s in manifest["stages"]
            if s["status"] in ("succeeded", "skipped")}


def a_killed_node_s_job_is_finished_elsewhere(easel, uri, tmp):
    jobs_dir = os.path.join(tmp, "jobs-2")
    nodes = {name: Node(easel, name, uri, tmp, jobs_dir, arm="sim") for name in ("left", "right")}
    try:
        job_id = submit_sample(nodes["left"].port, {"paint": {"rounds": 1}})
        painting = wait_until(
            "the job painting", lambda: (lambda j: j if j["stage"] == "paint" and
                                         j["state"] == "running" else None)(
                job(nodes["left"].port, job_id)), 300)
        victim = nodes[painting["node"]]
        survivor = nodes["right" if victim.name == "left" else "left"]
        finished_before = stage_starts(jobs_dir, job_id)
        victim.process.send_signal(signal.SIGKILL)
        victim.process.wait(timeout=30)
        killed_at = time.monotonic()
        done = wait_until("the job finished by the other node",
                          lambda: (lambda j: j if j["state"] in ("succeeded", "failed",
                                                                 "interrupted") else None)(
                              job(survivor.port, job_id)), 600)
        if done["state"] != "succeeded":
            fail(f"the job ended {done['state']}: {done.get('error')}")
        if done.get("node") != survivor.name:
            fail(f"the job names node {done.get('node')!r}, not {survivor.name!r}")
        after = stage_starts(jobs_dir, job_id)
        repeated = [s for s, started in finished_before.items() if after.get(s) != started]
        if repeated:
            fail(f"stages that had finished ran again: {repeated}")
        if f"taken over from node {victim.name}" not in survivor.text():
            fail(f"{survivor.name}'s log does not say it took the job over")
        print(f"node {victim.name} killed while painting; {survivor.name} finished the job "
              f"{time.monotonic() - killed_at:.1f} s later without repeating "
              f"{sorted(finished_before)}")
    finally:
        for n in nodes.values():
            n.stop()


def main():
    easel, helper = sys.argv[1], sys.argv[2]
    count = int(sys.argv[3]) if len(sys.argv) > 3 else 30
    pg = subprocess.Popen([helper], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        first = pg.stdout.readline().strip()
        if not first:
            if pg.wait(timeout=30) == 77:
                print("SKIP: no PostgreSQL installed (scripts/install-deps)")
                sys.exit(77)
            fail(f"easel-test-postgres exited with {pg.returncode}")
        with tempfile.TemporaryDirectory(prefix="easel-fleet-") as tmp:
            many_jobs_once_each(easel, first, tmp, count)
            a_killed_node_s_job_is_finished_elsewhere(easel, first, tmp)
    finally:
        pg.stdin.close()
        pg.wait(timeout=60)
    print("passed")


if __name__ == "__main__":
    main()
