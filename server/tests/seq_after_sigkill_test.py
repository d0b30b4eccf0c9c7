#!/usr/bin/env python3
"""Sequence numbers never repeat across a crash: a real `easel serve` (simulated arm, real SQLite
file) is killed with SIGKILL while its job paints, started again on the same data directory, and
every event seq seen after the restart must be greater than every seq seen before it.

    seq_after_sigkill_test.py <easel binary> <source dir>

Exit 77 (skipped) when no python3 with requests + websockets runs this script.
"""

import asyncio
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time


def reexec_with_client_python():
    """A pyenv shim first on PATH may lack Debian's requests and websockets: use the first
    python3 on PATH that has them (as tests/support/live_server.sh does)."""
    for folder in os.environ.get("PATH", "").split(os.pathsep):
        candidate = os.path.join(folder, "python3")
        if not os.access(candidate, os.X_OK) or os.path.realpath(candidate) == os.path.realpath(
                sys.executable):
            continue
        if subprocess.run([candidate, "-c", "import requests, websockets"],
                          capture_output=True).returncode == 0:
            os.execv(candidate, [candidate] + sys.argv)
    print("no python3 with requests and websockets; run scripts/install-deps", file=sys.stderr)
    sys.exit(77)


try:
    import requests
    import websockets
except ImportError:
    reexec_with_client_python()

# Progress and snapshot events after the last stage change: the ones a crash used to lose the
# persisted seq of. The paint stage on the simulated arm sends one per stroke.
EVENTS_BEFORE_KILL = 150
EVENTS_AFTER_RESTART = 40


def fail(message):
    print(f"FAIL: {message}", file=sys.stderr)
    sys.exit(1)


class Server:
    def __init__(self, easel, data_dir, log_path):
        self.log_path = log_path
        self.log = open(log_path, "a+")
        self.process = subprocess.Popen(
            [easel, "serve", "--port", "0", "--arm", "sim", "--data-dir", data_dir],
            stderr=self.log, stdout=subprocess.DEVNULL)
        deadline = time.time() + 30
        start = self.log.tell()
        while time.time() < deadline:
            self.log.seek(start)
            match = re.search(r"serving on http://[0-9.]+:([0-9]+)/", self.log.read())
            if match:
                self.port = int(match.group(1))
                return
            if self.process.poll() is not None:
                fail("easel serve exited early:\n" + open(log_path).read())
            time.sleep(0.1)
        fail("easel serve did not report its port")

    def url(self, path):
        return f"http://127.0.0.1:{self.port}{path}"

    def kill(self, sig):
        self.process.send_signal(sig)
        self.process.wait(timeout=30)


async def collect(port, job_id, want, stop_when=None):
    """Text events of the job's live stream until `want` of them or the job ends."""
    seen = []
    uri = f"ws://127.0.0.1:{port}/v1/jobs/{job_id}/events"
    async with websockets.connect(uri, max_size=None, open_timeout=20) as ws:
        while len(seen) < want:
            message = await asyncio.wait_for(ws.recv(), timeout=60)
            if isinstance(message, bytes):
                continue
            event = json.loads(message)
            if event["type"] == "resync":
                continue  # seq 0: not an event number
            seen.append(event)
            if event["type"] == "job" and event["state"] in ("succeeded", "failed", "cancelled"):
                break
            if stop_when and stop_when(event, seen):
                break
    return seen


def main():
    easel = sys.argv[1]
    scratch = tempfile.mkdtemp(prefix="easel-seq-sigkill-")
    data = os.path.join(scratch, "data")
    log = os.path.join(scratch, "server.log")
    server = None
    try:
        server = Server(easel, data, log)
        # No feedback rounds keep the job short; it still paints hundreds of strokes.
        params = {"paint": {"rounds": 0}}
        r = requests.post(server.url("/v1/jobs"),
                          files={"sample": (None, "vase"),
                                 "params": (None, json.dumps(params), "application/json")},
                          timeout=30)
        if r.status_code != 202:
            fail(f"submit: {r.status_code} {r.text}")
        job_id = r.json()["id"]

        def painting_long_enough(event, seen):
            in_paint = [e for e in seen if e.get("stage") == "paint" and e["type"] != "stage"]
            return len(in_paint) >= EVENTS_BEFORE_KILL

        before = asyncio.run(collect(server.port, job_id, 100000, painting_long_enough))
        if not painting_long_enough(None, before):
            fail(f"the job ended before the kill: {before[-1]}")
        # Whatever the server handed out before it died is at most this, plus what was in flight.
        server.kill(signal.SIGKILL)
        highest_before = max(e["seq"] for e in before)

        server = Server(easel, data, log)
        job = requests.get(server.url(f"/v1/jobs/{job_id}"), timeout=10).json()
        after = asyncio.run(collect(server.port, job_id, EVENTS_AFTER_RESTART))
        if not after:
            fail("no events after the restart")
        lowest_after = min(e["seq"] for e in after)
        print(f"{len(before)} events before SIGKILL (highest seq {highest_before}); "
              f"{len(after)} after the restart (lowest seq {lowest_after}); "
              f"the job's last_seq after the restart: {job['last_seq']}")
        if lowest_after <= highest_before:
            fail(f"seq {lowest_after} after the restart repeats a number up to "
                 f"{highest_before} that clients saw before the crash")
        for a, b in zip(after, after[1:]):
            if b["seq"] <= a["seq"]:
                fail(f"seq not increasing after the restart: {a['seq']} then {b['seq']}")
        server.kill(signal.SIGTERM)
        server = None
        print("ok")
    finally:
        if server is not None and server.process.poll() is None:
            server.kill(signal.SIGKILL)
        if sys.exc_info()[0] is not None and os.path.exists(log):
            print(open(log).read()[-3000:], file=sys.stderr)
        shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    main()
