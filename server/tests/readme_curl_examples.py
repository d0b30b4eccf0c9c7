#!/usr/bin/env python3
"""Runs every curl example of README.md ("Using the server") against a live `easel serve` and
checks its status code and body, so the README cannot drift from the server.

    readme_curl_examples.py <easel binary> <source dir>

An example is a fenced sh block after a `<!-- curl-example: NAME -->` marker. Each runs in bash
in a scratch folder that looks like the repository (its assets/ linked) with EASEL (the server URL) and JOB set, and with `curl` wrapped to append the
status code. Every example needs a check here and every check an example.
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

MARKER = re.compile(r"<!-- curl-example: ([a-z0-9-]+) -->\s*```sh\n(.*?)```", re.S)
# The status of the last response, appended by the wrapper; -i output may hold several.
WRAPPER = 'curl() { command curl -w "\\n__status__=%{http_code}\\n" "$@"; }\n'


def fail(message):
    print(f"FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def examples(readme):
    found = MARKER.findall(open(readme, encoding="utf-8").read())
    if not found:
        fail("README.md has no curl examples")
    return found


class Server:
    def __init__(self, easel, scratch):
        self.log = open(os.path.join(scratch, "server.log"), "w+")
        self.process = subprocess.Popen(
            [easel, "serve", "--port", "0", "--data-dir", os.path.join(scratch, "data")],
            stderr=self.log)
        deadline = time.time() + 30
        while time.time() < deadline:
            self.log.seek(0)
            match = re.search(r"serving on (http://[0-9.]+:[0-9]+)/", self.log.read())
            if match:
                self.url = match.group(1)
                return
            if self.process.poll() is not None:
                fail("easel serve exited early")
            time.sleep(0.1)
        fail("easel serve did not report its port")

    def job(self, job_id):
        with urllib.request.urlopen(f"{self.url}/v1/jobs/{job_id}") as r:
            return json.load(r)

    def wait(self, job_id, states, timeout=240):
        deadline = time.time() + timeout
        while time.time() < deadline:
            job = self.job(job_id)
            if job["state"] in states:
                return job
            time.sleep(0.2)
        fail(f"job {job_id} did not reach {states}: {self.job(job_id)}")

    def stop(self):
        self.process.send_signal(signal.SIGTERM)
        try:
            self.process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.process.kill()


def run(workdir, env, name, script, allowed_rc=(0,)):
    result = subprocess.run(["bash", "-c", WRAPPER + script], cwd=workdir, env=env,
                            capture_output=True, timeout=60)
    out = result.stdout.decode("utf-8", "replace")
    if result.returncode not in allowed_rc:
        fail(f"{name}: exit code {result.returncode}: {result.stderr.decode()[:400]}")
    # A stream cut by --max-time may end before curl's -w output: the status line then says it.
    statuses = re.findall(r"__status__=(\d+)", out) or re.findall(r"^HTTP/1\.1 (\d+)", out, re.M)
    if not statuses:
        fail(f"{name}: no status (output: {out[:200]!r})")
    body = re.sub(r"\n?__status__=\d+\n?", "", out)
    return int(statuses[-1]), body


def expect(name, condition, what):
    if not condition:
        fail(f"{name}: {what}")
    print(f"ok  {name}: {what}")


def main():
    easel, source = sys.argv[1], os.path.abspath(sys.argv[2])
    blocks = examples(os.path.join(source, "README.md"))
    scratch = tempfile.mkdtemp(prefix="easel-curl-")
    server = Server(easel, scratch)
    env = dict(os.environ, EASEL=server.url, JOB="")
    jobs = {}
    workdir = os.path.join(scratch, "repo")
    os.makedirs(workdir)
    os.symlink(os.path.join(source, "assets"), os.path.join(workdir, "assets"))
    downloaded = os.path.join(workdir, "canvas.png")

    def job_for(name):
        # Which job an example acts on: the sample job, except cancel (the queued upload).
        if name == "cancel":
            return jobs["images"]
        return jobs.get("sample", "")

    def check(name, status, body):
        if name == "health":
            expect(name, status == 200 and json.loads(body)["status"] == "ok", "200 status ok")
        elif name == "samples":
            names = [s["name"] for s in json.loads(body)["samples"]]
            expect(name, status == 200 and "vase" in names, "200 and vase listed")
        elif name == "submit-sample":
            job = json.loads(body)
            expect(name, status == 202 and job["state"] in ("queued", "running"),
                   "202 and a queued (or, with an idle worker, already running) job")
            jobs["sample"] = job["id"]
        elif name == "submit-images":
            job = json.loads(body)
            expect(name, status == 202 and len(job["id"]) == 32, "202 and a job")
            jobs["images"] = job["id"]
        elif name == "list":
            listed = json.loads(body)["jobs"]
            expect(name, status == 200 and all(j["state"] == "queued" for j in listed),
                   "200 and only queued jobs")
        elif name == "job":
            job = json.loads(body)
            expect(name, status == 200 and job["id"] == jobs["sample"], "200 and the job")
        elif name == "pause":
            job = json.loads(body)
            expect(name, status in (200, 202) and job["id"] == jobs["sample"],
                   f"{status} (paused or pause requested)")
        elif name == "resume":
            expect(name, status == 200 and json.loads(body)["state"] in ("queued", "running"),
                   "200 and queued or running again")
        elif name == "cancel":
            expect(name, status in (200, 202), f"{status} and cancelled")
            server.wait(jobs["images"], ("cancelled",), timeout=60)
        elif name in ("job-events", "all-events"):
            expect(name, "101 Switching Protocols" in body and '"type":"job"' in body,
                   "101 and job events in the first frames")
        elif name == "artifact":
            data = open(downloaded, "rb").read()
            expect(name, status == 200 and data[:8] == b"\x89PNG\r\n\x1a\n", "200 and a PNG")
        elif name == "robot":
            expect(name, status == 200 and "connected" in json.loads(body), "200 and a status")
        elif name == "metrics":
            expect(name, status == 200 and 'easel_jobs{state="succeeded"} 1' in body,
                   "200 and the finished job counted")
        elif name == "bad-sample":
            problem = json.loads(body)
            expect(name, status == 422 and problem["errors"][0]["field"] == "sample",
                   "422 naming the field")
        else:
            fail(f"example '{name}' has no check in {os.path.basename(__file__)}")

    try:
        for name, script in blocks:
            if name == "artifact":
                server.wait(jobs["sample"], ("succeeded", "failed", "cancelled"))
            env["JOB"] = job_for(name)
            streaming = "--max-time" in script
            status, body = run(workdir, env, name, script, (0, 28) if streaming else (0,))
            check(name, status, body)
        names = [n for n, _ in blocks]
        for required in ("health", "samples", "submit-sample", "submit-images", "list", "job",
                         "pause", "resume", "cancel", "job-events", "all-events", "artifact",
                         "robot", "metrics", "bad-sample"):
            if required not in names:
                fail(f"README.md lost the '{required}' example")
        print(f"all {len(blocks)} README curl examples passed")
    finally:
        server.stop()
        subprocess.run(["rm", "-rf", scratch], check=False)


if __name__ == "__main__":
    main()
