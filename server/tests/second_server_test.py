#!/usr/bin/env python3
"""One server per data directory: a real `easel serve` holds its data directory, and a second
`easel serve --data-dir` on the same folder exits non-zero within a second, naming the first one's
pid and port, and starts nothing (no port bound, no job touched). Once the first one is stopped,
the folder can be served again.

    second_server_test.py <easel binary> [bound in seconds, default 1]

The bound is the time from starting the second process to its exit; the sanitizer build passes a
larger one (an ASan binary takes ~0.5 s just to start on a busy 2-core machine).
"""

import os
import re
import signal
import subprocess
import sys
import tempfile
import time


def fail(message):
    print(f"FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def start_server(easel, data_dir, log):
    process = subprocess.Popen([easel, "serve", "--port", "0", "--data-dir", data_dir,
                                "--no-dashboard"], stdout=log, stderr=subprocess.STDOUT)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        log.flush()
        with open(log.name) as f:
            m = re.search(r"serving on http://[0-9.]+:([0-9]+)", f.read())
        if m:
            return process, int(m.group(1))
        if process.poll() is not None:
            fail(f"the first server exited with {process.returncode}")
        time.sleep(0.05)
    process.kill()
    fail("the first server did not say where it serves within 30 s")


def main():
    easel = sys.argv[1]
    bound = float(sys.argv[2]) if len(sys.argv) > 2 else 1.0
    with tempfile.TemporaryDirectory(prefix="easel-second-server-") as tmp:
        data_dir = os.path.join(tmp, "data")
        with open(os.path.join(tmp, "first.log"), "w+") as log:
            first, port = start_server(easel, data_dir, log)
            try:
                began = time.monotonic()
                second = subprocess.run([easel, "serve", "--port", "0", "--data-dir", data_dir,
                                         "--no-dashboard"], capture_output=True, text=True,
                                        timeout=10)
                took = time.monotonic() - began
                said = second.stdout + second.stderr
                if second.returncode == 0:
                    fail(f"the second server exited 0: {said!r}")
                if took > bound:
                    fail(f"the second server took {took:.2f} s to give up (bound {bound} s)")
                holder = f"easel serve pid {first.pid} port {port}"
                if holder not in said:
                    fail(f"the refusal does not name the first server ({holder!r}): {said!r}")
                if "serving on" in said:
                    fail(f"the second server served: {said!r}")
                print(f"second server refused in {took * 1000:.0f} ms: {said.strip()}")
            finally:
                first.send_signal(signal.SIGTERM)
                first.wait(timeout=30)
        # The folder is free once the first server is gone.
        with open(os.path.join(tmp, "again.log"), "w+") as log:
            again, _ = start_server(easel, data_dir, log)
            again.send_signal(signal.SIGTERM)
            if again.wait(timeout=30) != 0:
                fail(f"the restarted server exited with {again.returncode}")
    print("1 passed, 0 failed")


if __name__ == "__main__":
    main()
