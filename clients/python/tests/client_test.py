#!/usr/bin/env python3
"""The Python client against a live server (EASEL_URL): one line and exit status 2 when the
server is not there, and an event stream that drops mid-job is opened again from the last event
seen, through a real TCP proxy that cuts the first connection: no event lost, none repeated.

    EASEL_URL=http://127.0.0.1:PORT client_test.py <source dir>
"""

import json
import os
import socket
import subprocess
import sys
import threading
import unittest

SOURCE = sys.argv.pop(1)
sys.path.insert(0, os.path.join(SOURCE, "clients", "python"))
sys.path.insert(0, os.path.join(SOURCE, "protocol", "tests"))
import check_traffic  # noqa: E402
from easel_client import SNAPSHOT_PNG, EaselClient, EaselError, EventType  # noqa: E402

QUICK = {"paint": {"rounds": 0}, "plan": {"radii_mm": [6.0]}, "colours": {"k": 8}}


def closed_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class CuttingProxy:
    """Forwards TCP to the server; the first connection is cut after `cut_after` bytes from the
    server (mid-stream), later ones are passed whole."""

    def __init__(self, upstream_port, cut_after):
        self.upstream_port = upstream_port
        self.cut_after = cut_after
        self.connections = 0
        self.listener = socket.socket()
        self.listener.bind(("127.0.0.1", 0))
        self.listener.listen(8)
        self.port = self.listener.getsockname()[1]
        threading.Thread(target=self.accept, daemon=True).start()

    def accept(self):
        while True:
            try:
                client, _ = self.listener.accept()
            except OSError:
                return
            self.connections += 1
            upstream = socket.create_connection(("127.0.0.1", self.upstream_port))
            limit = self.cut_after if self.connections == 1 else None
            threading.Thread(target=self.pipe, args=(client, upstream, None), daemon=True).start()
            threading.Thread(target=self.pipe, args=(upstream, client, limit), daemon=True).start()

    @staticmethod
    def pipe(source, sink, limit):
        sent = 0
        try:
            while True:
                data = source.recv(4096)
                if not data:
                    break
                if limit is not None and sent + len(data) >= limit:
                    sink.sendall(data[:max(limit - sent, 1)])
                    break
                sink.sendall(data)
                sent += len(data)
        except OSError:
            pass
        for s in (source, sink):
            try:
                s.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            s.close()


class PythonClient(unittest.TestCase):
    def test_a_stopped_server_is_one_line_and_exit_status_2(self):
        run = subprocess.run([sys.executable, os.path.join(SOURCE, "clients", "python", "examples",
                                                            "paint_sample.py"),
                              "--server", f"http://127.0.0.1:{closed_port()}"],
                             capture_output=True, text=True, timeout=60)
        self.assertEqual(run.returncode, 2, run.stderr)
        lines = run.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, run.stderr)
        self.assertIn("cannot reach the server", lines[0])
        self.assertIn("connection refused", lines[0])

    def test_the_event_stream_is_opened_again_after_a_drop(self):
        url = os.environ["EASEL_URL"]
        job = EaselClient(url).submit(sample="vase", params=QUICK)
        proxy = CuttingProxy(int(url.rsplit(":", 1)[1]), cut_after=1500)
        client = EaselClient(f"http://127.0.0.1:{proxy.port}")
        through_cut, whole = [], []

        def collect(into, frames=None):
            def on_event(event):
                if frames is not None:
                    frames.append(event)
                if event["type"] == SNAPSHOT_PNG:
                    return True
                into.append((event["seq"], event["type"]))
                return not (event["type"] == EventType.JOB and
                            event["state"] in ("succeeded", "failed", "cancelled"))
            return on_event

        client.follow(job["id"], collect(through_cut))
        frames = []
        self.assertGreaterEqual(proxy.connections, 2, "the stream was never cut")
        seqs = [seq for seq, _ in through_cut]
        self.assertEqual(seqs, sorted(set(seqs)), "events repeated or out of order")
        EaselClient(url).follow(job["id"], collect(whole, frames))
        self.assertEqual(self.disagreements(frames, job["id"]), [])
        # Snapshots and arm states are latest-wins (a client may miss intermediate ones, the
        # spec says); every other event must have come through the cut.
        kept = (EventType.SNAPSHOT, EventType.ARM)
        self.assertEqual([e for e in through_cut if e[1] not in kept],
                         [e for e in whole if e[1] not in kept],
                         "the reconnected stream lost events")

    @staticmethod
    def disagreements(frames, job_id):
        """The whole stream as the client saw it, checked against protocol/openapi.yaml."""
        target = f"/v1/jobs/{job_id}/events?since=0"
        records = []
        for e in frames:
            if e["type"] == SNAPSHOT_PNG:
                records.append({"kind": "ws", "target": target, "binary_bytes": len(e["png"]),
                                "png": e["png"].startswith(b"\x89PNG\r\n\x1a\n")})
            else:
                records.append({"kind": "ws", "target": target, "text": json.dumps(e)})
        path = os.path.join(os.environ.get("TMPDIR", "/tmp"), f"client-traffic-{os.getpid()}.jsonl")
        with open(path, "w", encoding="utf-8") as f:
            f.writelines(json.dumps(r) + "\n" for r in records)
        try:
            spec = check_traffic.Spec(os.path.join(SOURCE, "protocol", "openapi.yaml"))
            return check_traffic.check_files(spec, [path])[1]
        finally:
            os.remove(path)

    def test_a_stream_that_cannot_be_opened_again_is_an_easel_error(self):
        client = EaselClient(f"http://127.0.0.1:{closed_port()}")
        with self.assertRaises(EaselError) as raised:
            client.follow("0" * 32, lambda e: True, reconnects=1)
        self.assertIn("could not be opened again", str(raised.exception))


if __name__ == "__main__":
    unittest.main()
