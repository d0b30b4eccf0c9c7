#!/usr/bin/env python3
"""The traffic checker fails on drift: each case injects one disagreement with openapi.yaml into
otherwise valid traffic (shaped as the server sends it) and expects the checker to name it."""

import copy
import json
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import check_traffic  # noqa: E402

SPEC = check_traffic.Spec(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..",
                                       "openapi.yaml"))
JOB_ID = "37b306facf8c4cff50789e0f59802e65"
JOB = {
    "id": JOB_ID, "state": "running", "stage": "ingest", "stage_index": 0, "stage_count": 10,
    "progress": 0.0, "created": "2026-12-24T11:12:19Z", "updated": "2026-12-24T11:12:19Z",
    "artifacts": [], "last_seq": 1,
    "links": {"self": f"/v1/jobs/{JOB_ID}", "events": f"/v1/jobs/{JOB_ID}/events",
              "artifacts": f"/v1/jobs/{JOB_ID}/artifacts/"},
}
STAGE_EVENT = {"seq": 3, "job": JOB_ID, "time": "2026-12-24T11:12:19.120Z", "type": "stage",
               "stage": "ingest", "index": 0, "count": 10, "status": "succeeded", "ms": 41.5,
               "artifacts": ["left.png"]}
SNAPSHOT_EVENT = {"seq": 4, "job": JOB_ID, "time": "2026-12-24T11:12:20Z", "type": "snapshot",
                  "stage": "paint", "bytes": 1200, "width": 64, "height": 48}
EVENTS = f"/v1/jobs/{JOB_ID}/events?since=0"


def http(method, target, status, body, content_type="application/json"):
    return {"kind": "http", "method": method, "target": target, "status": status,
            "content_type": content_type, "body": json.dumps(body)}


def text(event):
    return {"kind": "ws", "target": EVENTS, "text": json.dumps(event)}


def problems(*records):
    path = os.path.join(os.environ.get("TMPDIR", "/tmp"), f"traffic-test-{os.getpid()}.jsonl")
    with open(path, "w", encoding="utf-8") as f:
        for r in records:
            f.write(json.dumps(r) + "\n")
    try:
        return check_traffic.check_files(SPEC, [path])[1]
    finally:
        os.remove(path)


class TrafficChecker(unittest.TestCase):
    def assert_names(self, found, *words):
        self.assertEqual(len(found), 1, found)
        for w in words:
            self.assertIn(w, found[0])

    def test_valid_traffic_passes(self):
        self.assertEqual(problems(
            http("GET", f"/v1/jobs/{JOB_ID}", 200, JOB),
            http("POST", "/v1/jobs", 202, JOB),
            http("GET", "/v1/jobs?limit=5", 200, {"jobs": [JOB]}),
            http("POST", f"/v1/jobs/{JOB_ID}:cancel", 409,
                 {"type": "about:blank", "title": "Conflict", "status": 409, "detail": "done"},
                 "application/problem+json"),
            text(STAGE_EVENT), text(SNAPSHOT_EVENT),
            {"kind": "ws", "target": EVENTS, "binary_bytes": 1200, "png": True}), [])

    def test_a_field_the_schema_does_not_list(self):
        job = dict(JOB, colour_count=7)
        self.assert_names(problems(http("GET", f"/v1/jobs/{JOB_ID}", 200, job)), "colour_count")

    def test_a_missing_required_field(self):
        job = copy.deepcopy(JOB)
        del job["links"]["events"]
        self.assert_names(problems(http("GET", f"/v1/jobs/{JOB_ID}", 200, job)), "events")

    def test_a_wrong_type_and_a_bad_time(self):
        self.assert_names(problems(http("GET", f"/v1/jobs/{JOB_ID}", 200,
                                        dict(JOB, progress="half"))), "/progress")
        self.assert_names(problems(http("GET", f"/v1/jobs/{JOB_ID}", 200,
                                        dict(JOB, created="yesterday"))), "date-time")

    def test_an_event_missing_a_field_of_its_type(self):
        event = dict(STAGE_EVENT)
        del event["ms"]
        self.assert_names(problems(text(event)), "'ms' is a required property")

    def test_an_event_with_a_field_of_another_type(self):
        self.assert_names(problems(text(dict(STAGE_EVENT, timeout_s=30))), "timeout_s")
        self.assert_names(problems(text(dict(STAGE_EVENT, type="painted"))), "'painted'")

    def test_an_undocumented_status_path_and_media_type(self):
        self.assert_names(problems(http("GET", f"/v1/jobs/{JOB_ID}", 418, JOB)), "no 418")
        self.assert_names(problems(http("GET", "/v1/painters", 200, {})), "no path")
        self.assert_names(problems(http("GET", f"/v1/jobs/{JOB_ID}", 200, JOB, "text/html")),
                          "media type")

    def test_a_snapshot_without_its_png(self):
        self.assert_names(problems(text(SNAPSHOT_EVENT), text(STAGE_EVENT)), "PNG was due")
        self.assert_names(problems(text(SNAPSHOT_EVENT), {"kind": "ws", "target": EVENTS,
                                                           "binary_bytes": 99, "png": True}),
                          "99 bytes")

    def test_connections_to_one_stream_are_told_apart(self):
        # Two pages on one job's events: each snapshot's PNG comes on its own connection.
        def on(stream, record):
            return dict(record, stream=stream)
        png = {"kind": "ws", "target": EVENTS, "binary_bytes": 1200, "png": True}
        self.assertEqual(problems(on(1, text(SNAPSHOT_EVENT)), on(2, text(STAGE_EVENT)),
                                  on(1, png)), [])
        self.assert_names(problems(on(1, text(SNAPSHOT_EVENT)), on(1, text(STAGE_EVENT))),
                          "PNG was due")

    def test_a_body_the_recorder_could_not_read_is_checked_but_for_its_body(self):
        unread = {"kind": "http", "method": "GET", "target": f"/v1/jobs/{JOB_ID}", "status": 200,
                  "content_type": "application/json", "body_unavailable": True}
        self.assertEqual(problems(unread), [])
        self.assert_names(problems(dict(unread, status=418)), "no 418")
        self.assert_names(problems(dict(unread, content_type="text/html")), "media type")


if __name__ == "__main__":
    unittest.main()
