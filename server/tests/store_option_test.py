#!/usr/bin/env python3
"""`easel serve --store`: a store URI it cannot use is an error at start that names the option
and never the password, within a bound; a real PostgreSQL database (easel-test-postgres) holds
the jobs of a real `easel serve`, which runs a submitted sample job to success and lists it; a
second server with its own data directory on the same database under the first's --node name is
refused, naming the first's address (one under a name of its own joins: docs/fleet.md).

    store_option_test.py <easel binary> <easel-test-postgres binary> [bound in seconds, default 10]

The PostgreSQL part is skipped (the rest still runs) when easel-test-postgres exits 77: no
PostgreSQL installed.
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


def fail(message):
    print(f"FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def refused(easel, store, data_dir, bound, expect, extra=()):
    began = time.monotonic()
    r = subprocess.run([easel, "serve", "--port", "0", "--no-dashboard", "--data-dir", data_dir,
                        "--store", store, *extra], capture_output=True, text=True, timeout=30)
    took = time.monotonic() - began
    said = r.stdout + r.stderr
    if r.returncode != 2:
        fail(f"--store {store!r}: exit {r.returncode}, not 2: {said!r}")
    for text in ["--store"] + expect:
        if text not in said:
            fail(f"--store {store!r}: the error does not say {text!r}: {said!r}")
    if "hunter2" in said or "serving on" in said:
        fail(f"--store {store!r}: printed the password or served: {said!r}")
    if took > bound:
        fail(f"--store {store!r}: took {took:.2f} s to give up (bound {bound} s)")
    print(f"refused in {took * 1000:.0f} ms: {said.strip()}")
    return said


def start_server(easel, data_dir, store, log, extra=()):
    process = subprocess.Popen([easel, "serve", "--port", "0", "--no-dashboard", "--data-dir",
                                data_dir, "--store", store, *extra], stdout=log,
                               stderr=subprocess.STDOUT)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        log.flush()
        with open(log.name) as f:
            text = f.read()
        m = re.search(r"serving on http://[0-9.]+:([0-9]+)/ \(data in [^,]+, jobs in ([^)]+)\)",
                      text)
        if m:
            return process, int(m.group(1)), m.group(2)
        if process.poll() is not None:
            fail(f"easel serve --store exited with {process.returncode}: {text!r}")
        time.sleep(0.05)
    process.kill()
    fail("easel serve --store did not say where it serves within 60 s")


def submit_sample(port):
    boundary = "easel-store-test"
    body = (f"--{boundary}\r\nContent-Disposition: form-data; name=\"sample\"\r\n\r\nvase\r\n"
            f"--{boundary}\r\nContent-Disposition: form-data; name=\"params\"\r\n"
            f"Content-Type: application/json\r\n\r\n{{\"paint\": {{\"rounds\": 0}}}}\r\n"
            f"--{boundary}--\r\n").encode()
    request = urllib.request.Request(f"http://127.0.0.1:{port}/v1/jobs", data=body, method="POST",
                                     headers={"Content-Type":
                                              f"multipart/form-data; boundary={boundary}"})
    with urllib.request.urlopen(request, timeout=30) as r:
        if r.status != 202:
            fail(f"submit: {r.status}")
        return json.load(r)["id"]


def get(port, target):
    with urllib.request.urlopen(f"http://127.0.0.1:{port}{target}", timeout=30) as r:
        return json.load(r)


def with_postgres(easel, helper, tmp, bound):
    pg = subprocess.Popen([helper], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        uri = pg.stdout.readline().strip()
        if not uri:
            if pg.wait(timeout=30) == 77:
                print("SKIP: the PostgreSQL part: no PostgreSQL installed (scripts/install-deps)")
                return
            fail(f"easel-test-postgres exited with {pg.returncode}")
        password = re.match(r"postgresql://[^:]+:([^@]+)@", uri).group(1)
        with open(os.path.join(tmp, "serve.log"), "w+") as log:
            server, port, shown = start_server(easel, os.path.join(tmp, "a"), uri, log,
                                               ["--node", "studio"])
            try:
                if password in shown or "***" not in shown:
                    fail(f"the serving line shows the store as {shown!r}")
                job = submit_sample(port)
                deadline = time.monotonic() + 240
                state = ""
                while time.monotonic() < deadline and state not in ("succeeded", "failed"):
                    state = get(port, f"/v1/jobs/{job}")["state"]
                    time.sleep(0.2)
                if state != "succeeded":
                    fail(f"the job ended {state!r}")
                listed = [j["id"] for j in get(port, "/v1/jobs?limit=10")["jobs"]]
                if job not in listed:
                    fail(f"the job is not listed: {listed}")
                said = refused(easel, uri, os.path.join(tmp, "b"), bound,
                               ["'studio'", f"127.0.0.1:{port}"], ["--node", "studio"])
                if password in said:
                    fail("the refusal printed the password")
                print(f"job {job} succeeded with its record in PostgreSQL")
            finally:
                server.send_signal(signal.SIGTERM)
                server.wait(timeout=60)
            if password in open(log.name).read():
                fail("the server's log holds the password")
    finally:
        pg.stdin.close()
        pg.wait(timeout=60)


def main():
    easel, helper = sys.argv[1], sys.argv[2]
    bound = float(sys.argv[3]) if len(sys.argv) > 3 else 10.0
    with tempfile.TemporaryDirectory(prefix="easel-store-option-") as tmp:
        data = os.path.join(tmp, "data")
        refused(easel, "mysql://u:hunter2@h/db", data, bound, ["unknown scheme 'mysql'"])
        refused(easel, "postgresql://u:hunter2@h/db?colour=blue", data, bound, ["colour"])
        refused(easel, "postgresql://easel:hunter2@127.0.0.1:1/jobs", data, bound,
                ["cannot connect", "postgresql://easel:***@127.0.0.1:1/jobs"])
        with_postgres(easel, helper, tmp, bound)
    print("passed")


if __name__ == "__main__":
    main()
