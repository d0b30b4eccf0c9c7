"""A small client of the Easel server: submit jobs (images or a bundled sample), follow their
events with a progress bar, download artifacts, pause / resume / cancel.

Only Debian's python3-requests and python3-websockets (10.x) are needed.

    from easel_client import EaselClient
    easel = EaselClient("http://127.0.0.1:8080")
    job = easel.submit(sample="vase")
    job = easel.wait(job["id"])               # progress bar on stderr; the finished job
    easel.download(job["id"], "canvas.png", "canvas.png")
"""

import asyncio
import json
import sys
import time

import requests
import websockets

__all__ = ["EaselClient", "EaselError", "EventType", "ProgressBar", "SNAPSHOT_PNG"]

TERMINAL_STATES = ("succeeded", "failed", "cancelled", "interrupted")


class EventType:
    """The types of the server's events, as protocol/openapi.yaml names them (Event's
    discriminator; unit.protocol.client_event_types checks this list against the document)."""
    STAGE = "stage"
    PROGRESS = "progress"
    LOG = "log"
    JOB = "job"
    SNAPSHOT = "snapshot"
    RESYNC = "resync"
    ARM = "arm"
    CANVAS_REQUESTED = "canvas-requested"
    CANVAS_RECEIVED = "canvas-received"
    CAPTURE_STARTED = "capture-started"
    CAPTURE_DONE = "capture-done"
    CAPTURE_FAILED = "capture-failed"


# Not the server's: what follow() passes for the binary frame (the PNG) after a snapshot event.
SNAPSHOT_PNG = "snapshot_png"


class EaselError(Exception):
    """The server answered with an error, or could not be reached (`status` None). `problem` is
    the answer's RFC 9457 problem object (or None)."""

    def __init__(self, status, problem, text):
        self.status = status
        self.problem = problem
        if status is None:
            message = text
        elif problem:
            message = f"{problem.get('title', 'error')} ({status}): {problem.get('detail', '')}"
        else:
            message = f"HTTP {status}: {text[:200]}"
        super().__init__(message)


def _unreachable(server, error):
    """One line for a failed connection: the operating system's reason (requests' own message is
    a page of nested causes), found down the chain of exceptions that led to it."""
    reason, cause = error.__class__.__name__, error
    while cause is not None:
        if isinstance(cause, OSError) and cause.strerror:
            reason = cause.strerror.lower()
            break
        cause = cause.__cause__ or cause.__context__
    return EaselError(None, None, f"cannot reach the server at {server}: {reason}")


class ProgressBar:
    """Draws the job's progress on a stream: redrawn in place on a terminal, lines otherwise."""

    def __init__(self, stream=sys.stderr, width=30):
        self.stream = stream
        self.width = width
        self.tty = stream.isatty()
        self.last_line = None

    def update(self, fraction, label):
        fraction = min(max(fraction, 0.0), 1.0)
        filled = int(fraction * self.width + 0.5)
        line = f"[{'#' * filled}{'.' * (self.width - filled)}] {fraction * 100:3.0f}%  {label}"
        if self.tty:
            self.stream.write("\r\033[K" + line)
        elif line != self.last_line:
            self.stream.write(line + "\n")
        self.last_line = line
        self.stream.flush()

    def finish(self, message):
        if self.tty:
            self.stream.write("\r\033[K")
        self.stream.write(message + "\n")
        self.stream.flush()


class EaselClient:
    """`server`: http://host:port. `token`: the bearer token when the server requires one."""

    def __init__(self, server="http://127.0.0.1:8080", token=None, timeout=60):
        self.server = server.rstrip("/")
        if not self.server.startswith("http://"):
            raise ValueError(f"server: {server!r} must start with http://")
        self.token = token
        self.timeout = timeout
        self.session = requests.Session()
        if token:
            self.session.headers["Authorization"] = f"Bearer {token}"

    # -- HTTP ------------------------------------------------------------------------------
    def _request(self, method, path, **kwargs):
        try:
            response = self.session.request(method, self.server + path, timeout=self.timeout,
                                            **kwargs)
        except requests.RequestException as error:
            raise _unreachable(self.server, error) from None
        if response.status_code >= 400:
            problem = None
            if response.headers.get("Content-Type", "").startswith("application/problem+json"):
                problem = response.json()
            raise EaselError(response.status_code, problem, response.text)
        return response

    def submit(self, left=None, right=None, *, background_left=None, background_right=None,
               calibration=None, params=None, sample=None, idempotency_key=None):
        """Submits a job from image files (paths) or a bundled `sample`; returns the queued job.
        `params` is a dict of stage sections."""
        if sample is None and (left is None or right is None):
            raise ValueError("give left and right images, or sample")
        files = []
        opened = []
        try:
            for field, path in (("left", left), ("right", right),
                                ("background_left", background_left),
                                ("background_right", background_right),
                                ("calibration", calibration)):
                if path is not None:
                    handle = open(path, "rb")
                    opened.append(handle)
                    files.append((field, (str(path).rsplit("/", 1)[-1], handle)))
            if sample is not None:
                files.append(("sample", (None, sample)))
            if params is not None:
                files.append(("params", (None, json.dumps(params), "application/json")))
            headers = {}
            if idempotency_key:
                headers["Idempotency-Key"] = f'"{idempotency_key}"'
            return self._request("POST", "/v1/jobs", files=files, headers=headers).json()
        finally:
            for handle in opened:
                handle.close()

    def job(self, job_id):
        return self._request("GET", f"/v1/jobs/{job_id}").json()

    def jobs(self, state=None, limit=None):
        query = {k: v for k, v in (("state", state), ("limit", limit)) if v is not None}
        return self._request("GET", "/v1/jobs", params=query).json()["jobs"]

    def samples(self):
        return self._request("GET", "/v1/samples").json()["samples"]

    def pause(self, job_id):
        return self._request("POST", f"/v1/jobs/{job_id}:pause").json()

    def resume(self, job_id):
        return self._request("POST", f"/v1/jobs/{job_id}:resume").json()

    def cancel(self, job_id):
        return self._request("POST", f"/v1/jobs/{job_id}:cancel").json()

    def artifact(self, job_id, name):
        """The bytes of one artifact."""
        return self._request("GET", f"/v1/jobs/{job_id}/artifacts/{name}").content

    def download(self, job_id, name, path):
        with open(path, "wb") as out:
            out.write(self.artifact(job_id, name))
        return path

    # -- events ----------------------------------------------------------------------------
    def follow(self, job_id, on_event, since=0, reconnects=5):
        """Calls `on_event(event)` for each event of the job (from `since`) until it returns
        False. Snapshot PNGs are passed as `on_event({"type": SNAPSHOT_PNG, "png": bytes})`.
        When the stream drops, it is opened again with `since` = the last sequence number seen
        (up to `reconnects` times in a row, 0.5 s, 1 s, 2 s … apart), so no event is lost or
        repeated; EaselError when the server cannot be reached."""
        base = "ws://" + self.server[len("http://"):] + f"/v1/jobs/{job_id}/events?since="
        headers = {"Authorization": f"Bearer {self.token}"} if self.token else {}
        state = {"since": since, "done": False}

        async def stream():
            async with websockets.connect(base + str(state["since"]), extra_headers=headers,
                                          max_size=64 << 20, ping_interval=20) as ws:
                async for message in ws:
                    if isinstance(message, bytes):
                        event = {"type": SNAPSHOT_PNG, "png": message}
                    else:
                        event = json.loads(message)
                        state["since"] = max(state["since"], event.get("seq", 0))
                    if on_event(event) is False:
                        state["done"] = True
                        return

        failures = 0
        while not state["done"]:
            seen = state["since"]
            try:
                asyncio.run(stream())
                if state["done"]:
                    return
                error = "the server closed the event stream"
            except websockets.exceptions.InvalidStatusCode as refused:
                raise EaselError(refused.status_code, None,
                                 f"the event stream was refused ({refused.status_code})") from None
            except (OSError, asyncio.TimeoutError, websockets.exceptions.WebSocketException) as e:
                error = f"{e.__class__.__name__}: {e}"
            failures = 0 if state["since"] > seen else failures + 1
            if failures > reconnects:
                raise EaselError(None, None, f"the event stream of job {job_id} dropped and could "
                                             f"not be opened again ({error})")
            time.sleep(0.5 * 2 ** max(failures - 1, 0))

    def wait(self, job_id, progress=True, stream=sys.stderr):
        """Follows the job to its end (with a progress bar when `progress`); returns the job."""
        job = self.job(job_id)
        if job["state"] in TERMINAL_STATES:
            return job
        bar = ProgressBar(stream) if progress else None

        def on_event(event):
            kind = event["type"]
            if bar and kind == EventType.PROGRESS:
                bar.update(event["job_progress"], f"{event['stage']} {event.get('message', '')}")
            elif bar and kind == EventType.STAGE and event["status"] in ("running", "succeeded"):
                done = event["index"] + (1 if event["status"] == "succeeded" else 0)
                bar.update(done / max(event["count"], 1), f"{event['stage']} {event['status']}")
            elif kind == EventType.JOB:
                if bar and event["state"] == "paused":
                    bar.update(self.job(job_id)["progress"], "paused")
                if event["state"] in TERMINAL_STATES:
                    return False
            elif kind == EventType.RESYNC and self.job(job_id)["state"] in TERMINAL_STATES:
                return False
            return True

        self.follow(job_id, on_event)
        job = self.job(job_id)
        if bar:
            bar.finish(f"job {job_id} {job['state']}" +
                       (f": {job['error']}" if job.get("error") else ""))
        return job
