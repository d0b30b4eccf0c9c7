#!/usr/bin/env python3
"""Fault injection against a real `easel serve` process: real SQLite, real TCP, real job directories.

    fault_injection.py <easel binary> [--fake-ur <easel_fake_ur binary>] [test-name...]

Tests (all by default):
  kill9         SIGKILL in the middle of a job (the bundled vase sample), restart on the same data
                directory: the job resumes and succeeds; every artifact of a stage finished before
                the kill has the same sha256 afterwards; PRAGMA integrity_check is "ok".
  kill9-noresume  the same with --no-resume: the job is marked interrupted with the reason.
  kill9-writes  SIGKILL while a stage's images are being written behind it (a temporary file of
                an artifact seen in the job's folder, and still there after the kill): the
                restarted server resumes the job to the same strokes as an uninterrupted job of
                the same sample.
  fsize         the server runs with RLIMIT_FSIZE (SIGXFSZ ignored), as on a full disk: the job
                fails with a reason naming the write; /healthz, listings and a later job still work.
  readonly      the job directories made read-only (chmod): the same. Skipped, saying so, when the
                process can write anyway (root ignores the mode bits).
  slowloris     a request header sent a byte at a time, and a body that stops halfway: the server
                closes both at its header/body deadline (--read-timeout / --body-timeout) while
                answering other clients at once.
  arm-link      `easel serve --arm ur://…?studio=FILE` against the fake UR controller as a process
                (easel_fake_ur, --fake-ur): mid-paint, every link is cut and refused for a while
                ("drop"), later the controller is killed (SIGKILL) and restarted on the same ports
                (a reboot). The driver reconnects with backoff and goes on from the next unexecuted
                stroke: the job succeeds with every planned stroke executed once and the
                reconnects counted in execution.json; the server answers throughout. Skipped,
                saying so, without --fake-ur.
  arm-kill9     the same server and fake; mid-paint the server is killed (SIGKILL): the control
                program stops the arm on the controller by itself within 0.5 s (its watchdog on the
                driver's RTDE keep-alive, or its motion link closing). Skipped without --fake-ur.
  arm-alarm     the same; mid-paint every link is cut and refused for longer than the driver's
                reconnect budget and its stop confirmation: the job fails (never "cancelled")
                with an alarm, "the arm may still be moving: check the pendant", on the job and on
                its terminal event. Skipped without --fake-ur.

Prints one line per test (PASS / SKIP with the reason) and, for the report, the figures measured;
exits non-zero on the first failure with the server's log tail.
"""

import hashlib
import json
import os
import re
import resource
import shutil
import signal
import socket
import sqlite3
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

EASEL = None
FAKE_UR = None
FIGURES = {}


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


class Server:
    """One `easel serve` child on a free port; `preexec` runs in the child before exec."""

    def __init__(self, data_dir, extra=(), preexec=None):
        self.data_dir = data_dir
        os.makedirs(data_dir, exist_ok=True)
        self.log_path = os.path.join(os.path.dirname(data_dir), "server-%d.log" % time.time_ns())
        self.log = open(self.log_path, "w+")
        self.process = subprocess.Popen(
            [EASEL, "serve", "--port", "0", "--data-dir", data_dir, "--no-dashboard", *extra],
            stdout=self.log, stderr=self.log, preexec_fn=preexec)
        deadline = time.time() + 30
        while time.time() < deadline:
            self.log.seek(0)
            match = re.search(r"serving on http://([0-9.]+):([0-9]+)/", self.log.read())
            if match:
                self.host, self.port = match.group(1), int(match.group(2))
                self.url = "http://%s:%d" % (self.host, self.port)
                return
            if self.process.poll() is not None:
                raise Failure("easel serve exited early:\n" + self.log_tail())
            time.sleep(0.05)
        raise Failure("easel serve did not report its port")

    def log_tail(self, lines=30):
        self.log.seek(0)
        return "".join(self.log.readlines()[-lines:])

    def request(self, method, path, body=None, headers=None, timeout=10):
        req = urllib.request.Request(self.url + path, data=body, method=method,
                                     headers=headers or {})
        try:
            with urllib.request.urlopen(req, timeout=timeout) as r:
                return r.status, r.read()
        except urllib.error.HTTPError as e:
            return e.code, e.read()

    def json(self, path):
        status, body = self.request("GET", path)
        check(status == 200, "GET %s: %d %s" % (path, status, body[:200]))
        return json.loads(body)

    def submit(self, fields):
        boundary = "fault-injection-boundary"
        body = b""
        for name, (content, content_type, filename) in fields.items():
            body += b"--" + boundary.encode() + b"\r\n"
            disposition = 'form-data; name="%s"' % name
            if filename:
                disposition += '; filename="%s"' % filename
            body += b"Content-Disposition: " + disposition.encode() + b"\r\n"
            if content_type:
                body += b"Content-Type: " + content_type.encode() + b"\r\n"
            body += b"\r\n" + content + b"\r\n"
        body += b"--" + boundary.encode() + b"--\r\n"
        return self.request("POST", "/v1/jobs", body,
                            {"Content-Type": "multipart/form-data; boundary=" + boundary})

    def submit_sample(self):
        status, body = self.submit({"sample": (b"vase", None, None)})
        check(status == 202, "submitting the sample: %d %s" % (status, body[:300]))
        return json.loads(body)["id"]

    def wait(self, job_id, states, timeout=300):
        deadline = time.time() + timeout
        while time.time() < deadline:
            job = self.json("/v1/jobs/" + job_id)
            if job["state"] in states:
                return job
            time.sleep(0.1)
        raise Failure("job %s not in %s after %d s (last: %s)" % (job_id, states, timeout, job))

    def kill9(self):
        self.process.send_signal(signal.SIGKILL)
        self.process.wait(timeout=10)

    def stop(self):
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(timeout=60)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self.log.close()


def integrity(data_dir):
    db = sqlite3.connect(os.path.join(data_dir, "easel.db"))
    try:
        return db.execute("PRAGMA integrity_check").fetchone()[0]
    finally:
        db.close()


def finished_artifacts(server, job_id):
    """sha256 of every artifact of every stage the manifest lists as succeeded."""
    status, body = server.request("GET", "/v1/jobs/%s/artifacts/manifest.json" % job_id)
    if status != 200:
        return {}
    manifest = json.loads(body)
    sums = {}
    for stage in manifest.get("stages", []):
        if stage.get("status") != "succeeded":
            continue
        for name in stage.get("artifacts", []):
            s, data = server.request("GET", "/v1/jobs/%s/artifacts/%s" % (job_id, name))
            check(s == 200, "artifact %s of a finished stage: %d" % (name, s))
            sums[name] = hashlib.sha256(data).hexdigest()
    return sums


def kill_mid_job(scratch, resume):
    data = os.path.join(scratch, "data")
    server = Server(data)
    try:
        job_id = server.submit_sample()
        # Mid-job: at least two stages finished (ingest and one more), the job still running.
        deadline = time.time() + 300
        sums = {}
        while time.time() < deadline:
            job = server.json("/v1/jobs/" + job_id)
            check(job["state"] in ("queued", "running"),
                  "the job ended (%s) before it could be killed: %s" % (job["state"], job))
            sums = finished_artifacts(server, job_id)
            if len(sums) >= 3 and job["state"] == "running":
                break
            time.sleep(0.05)
        check(len(sums) >= 3, "no finished stages to check after 300 s")
        server.kill9()
    finally:
        server.stop()
    check(integrity(data) == "ok", "integrity_check after SIGKILL: " + integrity(data))

    server = Server(data, [] if resume else ["--no-resume"])
    try:
        started = time.time()
        job = server.wait(job_id, ("succeeded", "failed", "interrupted", "cancelled"))
        if resume:
            check(job["state"] == "succeeded", "resumed job ended %s: %s" % (job["state"], job))
            FIGURES["kill9_resume_to_success_s"] = round(time.time() - started, 1)
        else:
            check(job["state"] == "interrupted", "job ended %s, not interrupted" % job["state"])
            check(job.get("error"), "an interrupted job names why")
        after = {name: hashlib.sha256(server.request(
            "GET", "/v1/jobs/%s/artifacts/%s" % (job_id, name))[1]).hexdigest() for name in sums}
        changed = [n for n in sums if sums[n] != after[n]]
        check(not changed, "artifacts changed across the kill: %s" % changed)
        FIGURES["kill9_artifacts_checked" + ("" if resume else "_noresume")] = len(sums)
        listed = server.json("/v1/jobs/" + job_id)["artifacts"]
        missing = [n for n in sums if n not in listed]
        check(not missing, "finished artifacts no longer listed: %s" % missing)
    finally:
        server.stop()
    check(integrity(data) == "ok", "integrity_check after the restart: " + integrity(data))


def test_kill9(scratch):
    kill_mid_job(scratch, resume=True)


def strokes_of(server, job_id):
    """The planned strokes and their palette (strokes.json without its timing summary)."""
    status, body = server.request("GET", "/v1/jobs/%s/artifacts/strokes.json" % job_id)
    check(status == 200, "strokes.json of job %s: %d" % (job_id, status))
    plan = json.loads(body)
    return {key: plan.get(key) for key in ("canvas", "palette", "strokes", "events")}


# One feedback-free round keeps each job short; the stages before paint are the standard job's.
ONE_ROUND = json.dumps({"paint": {"rounds": 0}}).encode()


def submit_one_round(server):
    status, body = server.submit({"sample": (b"vase", None, None),
                                  "params": (ONE_ROUND, "application/json", None)})
    check(status == 202, "submitting the sample: %d %s" % (status, body[:300]))
    return json.loads(body)["id"]


def temporaries(work, images_only=False):
    """The temporary files of atomic writes in a job's folder (of images only: those written
    behind the stage)."""
    mark = ".png.tmp-" if images_only else ".tmp-"
    try:
        return [n for n in os.listdir(work) if mark in n and not n.startswith(".manifest")]
    except FileNotFoundError:
        return []


def kill_during_a_write(data, attempts=12):
    """Submits the sample and SIGKILLs the server while a stage's image is being written behind
    it (a temporary file of an artifact in the job's folder). When the write had ended between
    the look and the kill, the server is started again (resuming the job) and the next write is
    tried. Returns the job whose folder kept a temporary file, and the number of kills."""
    job_id = None
    for attempt in range(1, attempts + 1):
        server = Server(data)
        try:
            if job_id is None:
                job_id = submit_one_round(server)
            work = os.path.join(data, "jobs", job_id, "work")
            deadline = time.time() + 120
            next_look = 0.0
            while not temporaries(work, images_only=True):
                # The job's state only now and then: the folder is watched as closely as it can be.
                if time.time() >= next_look:
                    check(time.time() < deadline, "no artifact write seen in 120 s")
                    check(server.process.poll() is None, "the server exited during the job")
                    state = server.json("/v1/jobs/" + job_id)["state"]
                    check(state in ("queued", "running"),
                          "the job ended (%s) before a kill landed during a write" % state)
                    next_look = time.time() + 0.2
            server.kill9()
        finally:
            server.stop()
        cut = temporaries(work, images_only=True)
        if cut:
            FIGURES["kill9_writes_cut"] = sorted(n.split(".tmp-")[0].lstrip(".") for n in cut)
            return job_id, attempt
    raise Failure("no kill landed during a write in %d attempts" % attempts)


def test_kill9_writes(scratch):
    """SIGKILL while a stage's images are written behind it: the restart resumes the job to the
    same strokes as an uninterrupted job of the same sample, and leaves no temporary file."""
    data = os.path.join(scratch, "data")
    job_id, kills = kill_during_a_write(data)
    FIGURES["kill9_writes_kills"] = kills
    check(integrity(data) == "ok", "integrity_check after SIGKILL: " + integrity(data))
    server = Server(data)
    try:
        job = server.wait(job_id, ("succeeded", "failed", "interrupted", "cancelled"))
        check(job["state"] == "succeeded", "resumed job ended %s: %s" % (job["state"], job))
        resumed = strokes_of(server, job_id)
        reference_id = submit_one_round(server)
        reference = server.wait(reference_id, ("succeeded", "failed", "interrupted", "cancelled"))
        check(reference["state"] == "succeeded", "reference job: %s" % reference)
        check(resumed == strokes_of(server, reference_id),
              "the resumed job planned other strokes than an uninterrupted one")
        FIGURES["kill9_writes_strokes"] = len(resumed["strokes"] or [])
    finally:
        server.stop()
    left = temporaries(os.path.join(data, "jobs", job_id, "work"))
    check(not left, "temporary files of the cut writes left after the resume: %s" % left)


def test_kill9_noresume(scratch):
    kill_mid_job(scratch, resume=False)


def synthetic_png(width, height, shift, disc=True):
    """A gradient with a disc, the disc moved `shift` pixels: a crude stereo pair (without the
    disc: its background)."""
    import struct
    import zlib
    rows = []
    cx, cy, r = width // 2 + shift, height // 2, min(width, height) // 4
    for y in range(height):
        row = bytearray(b"\x00")
        for x in range(width):
            inside = disc and (x - cx) ** 2 + (y - cy) ** 2 < r * r
            row += bytes((200, 40, 40) if inside else ((x * 2) % 256, (y * 2) % 256, 180))
        rows.append(bytes(row))

    def chunk(kind, payload):
        return (struct.pack(">I", len(payload)) + kind + payload +
                struct.pack(">I", zlib.crc32(kind + payload) & 0xffffffff))
    return (b"\x89PNG\r\n\x1a\n" +
            chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(b"".join(rows))) + chunk(b"IEND", b""))


def still_serving(server):
    """/healthz, the job list and a small new job (its files under the limit) all still work."""
    status, _ = server.request("GET", "/healthz")
    check(status == 200, "/healthz after the failure: %d" % status)
    server.json("/v1/jobs")
    # A plain wall and nothing in front of it: the depth-only background would find no object,
    # so the job asks for the empty-scene method and ends succeeded with nothing painted.
    params = json.dumps({"background": {"method": "empty-scene"}}).encode()
    status, body = server.submit({"left": (synthetic_png(160, 120, 6), "image/png", "l.png"),
                                  "right": (synthetic_png(160, 120, 0), "image/png", "r.png"),
                                  "params": (params, "application/json", None)})
    check(status == 202, "a new job after the failure: %d %s" % (status, body[:200]))
    job = server.wait(json.loads(body)["id"], ("succeeded", "failed", "cancelled", "interrupted"))
    check(job["state"] == "succeeded", "the small job after the failure: %s" % job)
    return job


def failing_write_job(server):
    job_id = server.submit_sample()
    job = server.wait(job_id, ("succeeded", "failed", "cancelled", "interrupted"))
    check(job["state"] == "failed", "the job %s although its writes fail" % job["state"])
    error = job.get("error", "")
    check(re.search(r"(too large|No space|Read-only|Permission denied|cannot write|write)", error,
                    re.I), "the job's error does not say what failed: %r" % error)
    return error


def test_fsize(scratch):
    limit = 256 * 1024  # easel.db and the uploads stay below; the decoded PNGs do not

    def limit_writes():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # write() then fails with EFBIG
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    server = Server(os.path.join(scratch, "data"), preexec=limit_writes)
    try:
        FIGURES["fsize_error"] = failing_write_job(server)
        small = still_serving(server)
        FIGURES["fsize_small_job_after"] = small["state"] + (
            ": " + small["error"] if small.get("error") else "")
        # The database's WAL may reach the limit too: the server logs it and goes on (it used to
        # end in std::terminate on the worker thread).
        FIGURES["fsize_store_write_failures_logged"] = server.log_tail(1000).count(
            "not persisted")
    finally:
        server.stop()


def test_readonly(scratch):
    data = os.path.join(scratch, "data")
    server = Server(data)
    jobs = os.path.join(data, "jobs")
    try:
        os.makedirs(jobs, exist_ok=True)
        os.chmod(jobs, 0o555)
        probe = os.path.join(jobs, "probe")
        try:
            open(probe, "w").close()
            os.remove(probe)
            return "SKIP: this process writes into a 0555 folder anyway (root); see the fsize test"
        except PermissionError:
            pass
        status, body = server.submit({"sample": (b"vase", None, None)})
        if status == 202:
            job = server.wait(json.loads(body)["id"], ("succeeded", "failed", "cancelled"))
            check(job["state"] == "failed", "job %s in a read-only data directory" % job["state"])
        else:
            check(500 <= status < 600 or status == 507, "submission answered %d" % status)
        status, _ = server.request("GET", "/healthz")
        check(status == 200, "/healthz with a read-only data directory: %d" % status)
    finally:
        os.chmod(jobs, 0o755)
        server.stop()
    return None


def closed_within(sock, seconds, trickle=None):
    """Sends `trickle` a byte at a time (0.25 s apart) until the server closes; the elapsed time."""
    start = time.time()
    sock.settimeout(0.25)
    i = 0
    while time.time() - start < seconds:
        if trickle is not None and i < len(trickle):
            try:
                sock.send(trickle[i:i + 1])
            except (BrokenPipeError, ConnectionResetError):
                return time.time() - start
            i += 1
        try:
            data = sock.recv(4096)
            if data == b"":
                return time.time() - start
        except socket.timeout:
            continue
        except ConnectionResetError:
            return time.time() - start
    return None


def test_slowloris(scratch):
    server = Server(os.path.join(scratch, "data"), ["--read-timeout", "2", "--body-timeout", "3"])
    try:
        header = socket.create_connection((server.host, server.port))
        endless = b"GET /healthz HTTP/1.1\r\nHost: x\r\n" + b"X-Slow: " + b"a" * 4000
        body = socket.create_connection((server.host, server.port))
        body_connected = time.time()
        body.sendall(b"POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Type: multipart/form-data; "
                     b"boundary=b\r\nContent-Length: 100000\r\n\r\n--b\r\n")
        # Other clients are answered at once meanwhile.
        t0 = time.time()
        status, _ = server.request("GET", "/healthz", timeout=5)
        check(status == 200, "/healthz while two clients stall: %d" % status)
        FIGURES["slowloris_healthz_ms"] = round((time.time() - t0) * 1e3, 1)
        took = closed_within(header, 15, trickle=endless)
        check(took is not None, "a header trickled a byte per 0.25 s was not cut within 15 s")
        FIGURES["slowloris_header_closed_after_s"] = round(took, 1)
        check(closed_within(body, 15) is not None,
              "a body that stopped halfway was not cut within 15 s")
        FIGURES["slowloris_body_closed_after_s"] = round(time.time() - body_connected, 1)
        status, _ = server.request("GET", "/healthz", timeout=5)
        check(status == 200, "/healthz after the stalled clients: %d" % status)
        header.close()
        body.close()
    finally:
        server.stop()


# A flat canvas 400 × 300 mm (the planner's default) in front of the arm, with pots for up to
# eight colours.
ARM_STUDIO = {
    "version": 1,
    "canvas": {"corners_mm": {"top_left": [360, -200, 20], "top_right": [360, 200, 20],
                              "bottom_left": [660, -200, 20]}},
    "brush_tip_mm": [0, 0, 175],
    "paint_pots_mm": [[250 + 60 * i, 270, 40] for i in range(8)],
    "water_mm": [250, -280, 40],
    "dry_mm": [170, -280, 30],
    "container_clearance_mm": 35,
    "dip_depth_mm": 10,
    "reach_mm": 850,
}


class FakeUr:
    """easel_fake_ur on fixed loopback ports (so a restarted one is where the driver looks)."""

    def __init__(self, scratch, ports):
        self.ports = ports
        self.log = open(os.path.join(scratch, "fake-ur-%d.log" % time.time_ns()), "w")
        self.process = subprocess.Popen(
            [FAKE_UR, "--ports", ",".join(map(str, ports)), "--time-scale", "20"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.log, text=True)
        line = self.process.stdout.readline()
        check(line, "easel_fake_ur did not start (ports %s in use?)" % (ports,))
        check(json.loads(line)["rtde"] == ports[2], "easel_fake_ur on other ports: " + line)

    def command(self, text):
        self.process.stdin.write(text + "\n")
        self.process.stdin.flush()
        return json.loads(self.process.stdout.readline())

    def kill9(self):
        self.process.send_signal(signal.SIGKILL)
        self.process.wait(timeout=10)

    def stop(self):
        if self.process.poll() is None:
            try:
                self.process.stdin.close()
                self.process.wait(timeout=10)
            except (OSError, subprocess.TimeoutExpired):
                self.process.kill()
                self.process.wait()
        self.log.close()


def free_ports(n):
    socks = [socket.socket() for _ in range(n)]
    try:
        for s in socks:
            s.bind(("127.0.0.1", 0))
        return [s.getsockname()[1] for s in socks]
    finally:
        for s in socks:
            s.close()


def strokes_done(server):
    robot = server.json("/v1/robot")
    return (robot.get("arm") or {}).get("strokes_done") or 0, robot


def wait_for_strokes(server, job_id, at_least, timeout=120):
    deadline = time.time() + timeout
    while time.time() < deadline:
        done, arm = strokes_done(server)
        if done >= at_least:
            return done
        job = server.json("/v1/jobs/" + job_id)
        check(job["state"] in ("queued", "running"),
              "the job ended (%s) before the link could be cut: %s" % (job["state"], job))
        time.sleep(0.05)
    raise Failure("fewer than %d strokes painted after %d s (robot: %s)" % (at_least, timeout, arm))


def wait_for_arm_state(server, accept, timeout=30):
    deadline = time.time() + timeout
    while time.time() < deadline:
        state = ((server.json("/v1/robot").get("arm") or {}).get("state"))
        if accept(state):
            return state
        time.sleep(0.02)
    raise Failure("the arm's state did not change within %d s" % timeout)


def start_fake_arm(scratch):
    """easel_fake_ur on free ports, and the `--arm` URI with a studio file for it."""
    studio = os.path.join(scratch, "studio.json")
    with open(studio, "w") as f:
        json.dump(ARM_STUDIO, f)
    ports = free_ports(3)
    return ports, FakeUr(scratch, ports), "ur://127.0.0.1:%d,%d,%d?studio=%s" % (*ports, studio)


def submit_arm_sample(server):
    """The bundled sample, painted in one round with one brush (59 strokes, docs/dashboard.md)."""
    params = json.dumps({"paint": {"rounds": 0}, "plan": {"radii_mm": [6.0]},
                         "colours": {"k": 8}}).encode()
    status, body = server.submit({"sample": (b"vase", None, None),
                                  "params": (params, "application/json", None)})
    check(status == 202, "submitting the arm job: %d %s" % (status, body[:300]))
    return json.loads(body)["id"]


def test_arm_link(scratch):
    if not FAKE_UR:
        return "SKIP: no --fake-ur binary given (the CTest test passes easel_fake_ur)"
    ports, fake, uri = start_fake_arm(scratch)
    server = None
    try:
        server = Server(os.path.join(scratch, "data"), ["--arm", uri])
        job_id = submit_arm_sample(server)

        # 1. Every link cut and refused for 400 ms, mid-paint.
        first = wait_for_strokes(server, job_id, 2)
        fake.command("drop 400")
        status, _ = server.request("GET", "/healthz")
        check(status == 200, "/healthz while the arm link is down: %d" % status)
        # 2. The controller dies and comes back on the same ports (a reboot: no program, no
        #    memory of the job) — once the driver is back from the first outage, or the two would
        #    be one reconnection (strokes take well under a second each).
        time.sleep(0.5)
        wait_for_arm_state(server, lambda state: state != "reconnecting")
        second = wait_for_strokes(server, job_id, strokes_done(server)[0] + 2)
        fake.kill9()
        fake.stop()
        down_at = time.time()
        status, _ = server.request("GET", "/healthz")
        check(status == 200, "/healthz while the controller is dead: %d" % status)
        check(server.json("/v1/jobs/" + job_id)["state"] == "running",
              "the job did not survive the controller's death")
        time.sleep(0.3)
        fake = FakeUr(scratch, ports)
        FIGURES["arm_link_restart_outage_s"] = round(time.time() - down_at, 2)

        job = server.wait(job_id, ("succeeded", "failed", "cancelled", "interrupted"))
        check(job["state"] == "succeeded", "the arm job ended %s: %s" % (job["state"], job))
        status, body = server.request("GET", "/v1/jobs/%s/artifacts/execution.json" % job_id)
        check(status == 200, "execution.json: %d" % status)
        execution = json.loads(body)
        check(execution["strokes_executed"] == execution["strokes_planned"],
              "strokes executed %d of %d planned" % (execution["strokes_executed"],
                                                     execution["strokes_planned"]))
        check(execution["reconnects"] >= 2,
              "execution.json counts %d reconnects for two outages" % execution["reconnects"])
        after = fake.command("status")
        check(after["programs"] >= 1, "the restarted controller got no program: %s" % after)
        FIGURES["arm_link_strokes"] = execution["strokes_planned"]
        FIGURES["arm_link_cut_after_strokes"] = [first, second]
        FIGURES["arm_link_reconnects"] = execution["reconnects"]
        still_serving(server)
    finally:
        fake.stop()
        if server:
            server.stop()


def test_arm_kill9(scratch):
    if not FAKE_UR:
        return "SKIP: no --fake-ur binary given (the CTest test passes easel_fake_ur)"
    _, fake, uri = start_fake_arm(scratch)
    server = None
    try:
        server = Server(os.path.join(scratch, "data"), ["--arm", uri])
        wait_for_strokes(server, submit_arm_sample(server), 2)
        check(fake.command("status")["program_running"], "no program runs mid-paint")
        server.kill9()
        killed_at = time.time()
        server = None
        while fake.command("status")["program_running"] and time.time() - killed_at < 5.0:
            time.sleep(0.005)
        stopped_after = time.time() - killed_at
        after = fake.command("status")
        check(not after["program_running"], "the arm still moves 5 s after its server died")
        stopped_itself = "motion link closed" in after.get("last_message", "")
        check(after["watchdog_trips"] == 1 or stopped_itself,
              "neither the watchdog nor the motion link stopped it: %s" % after)
        check(stopped_after <= 0.5, "the arm moved on for %.2f s after the server died" %
              stopped_after)
        FIGURES["arm_kill9_stopped_after_s"] = round(stopped_after, 3)
    finally:
        fake.stop()
        if server:
            server.stop()


def test_arm_alarm(scratch):
    if not FAKE_UR:
        return "SKIP: no --fake-ur binary given (the CTest test passes easel_fake_ur)"
    _, fake, uri = start_fake_arm(scratch)
    server = None
    try:
        server = Server(os.path.join(scratch, "data"), ["--arm", uri])
        job_id = submit_arm_sample(server)
        wait_for_strokes(server, job_id, 2)
        fake.command("drop 20000")  # longer than the reconnect budget (~3 s) and the confirmation
        cut_at = time.time()
        job = server.wait(job_id, ("succeeded", "failed", "cancelled", "interrupted"), timeout=60)
        FIGURES["arm_alarm_after_s"] = round(time.time() - cut_at, 1)
        check(job["state"] == "failed", "the job ended %s: %s" % (job["state"], job))
        alarm = job.get("alarm", "")
        check("the arm may still be moving: check the pendant" in alarm,
              "no alarm on the job: %s" % job)
        status, body = server.request("GET", "/v1/jobs/%s/artifacts/manifest.json" % job_id)
        check(status == 200 and json.loads(body).get("alarm") == alarm,
              "the manifest does not carry the alarm: %d %s" % (status, body[:300]))
        # The controller's own guard stopped the arm meanwhile: the alarm is the driver's honest
        # "I could not confirm it", not motion the fake still shows.
        check(not fake.command("status")["program_running"], "the fake arm still runs")
        still_serving(server)
    finally:
        fake.stop()
        if server:
            server.stop()


TESTS = {
    "kill9": test_kill9,
    "kill9-noresume": test_kill9_noresume,
    "kill9-writes": test_kill9_writes,
    "fsize": test_fsize,
    "readonly": test_readonly,
    "slowloris": test_slowloris,
    "arm-link": test_arm_link,
    "arm-kill9": test_arm_kill9,
    "arm-alarm": test_arm_alarm,
}


def main():
    global EASEL
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    global FAKE_UR
    EASEL = os.path.abspath(sys.argv[1])
    args = sys.argv[2:]
    if len(args) >= 2 and args[0] == "--fake-ur":
        FAKE_UR = os.path.abspath(args[1])
        args = args[2:]
    names = args or list(TESTS)
    for name in names:
        if name not in TESTS:
            print("unknown test %r (known: %s)" % (name, ", ".join(TESTS)), file=sys.stderr)
            return 2
    for name in names:
        scratch = tempfile.mkdtemp(prefix="easel-fault-")
        t0 = time.time()
        try:
            note = TESTS[name](scratch)
        except Failure as e:
            print("FAIL %s: %s" % (name, e))
            for log in sorted(f for f in os.listdir(scratch) if f.endswith(".log")):
                print("--- %s (tail) ---" % log)
                print("".join(open(os.path.join(scratch, log)).readlines()[-20:]))
            return 1
        finally:
            shutil.rmtree(scratch, ignore_errors=True)
        took = time.time() - t0
        print("%s %s (%.1f s)%s" % ("SKIP" if note else "PASS", name, took,
                                   (": " + note[6:]) if note else ""))
    print("figures: " + json.dumps(FIGURES, sort_keys=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
