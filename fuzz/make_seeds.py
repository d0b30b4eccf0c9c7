#!/usr/bin/env python3
"""Writes the seed inputs of fuzz/corpus/<target>/seed-* (valid and slightly broken examples, all
made here from the formats' specs and the project's own files). Regression inputs found by fuzzing
are committed next to them as regress-* and are not touched by this script."""
import json
import os
import re
import struct
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CORPUS = os.path.join(ROOT, "fuzz", "corpus")


def put(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, "seed-" + name), "wb") as f:
        f.write(data)


def png(w, h, colour_type=2):
    def chunk(kind, payload):
        return (struct.pack(">I", len(payload)) + kind + payload +
                struct.pack(">I", zlib.crc32(kind + payload) & 0xFFFFFFFF))
    ihdr = struct.pack(">IIBBBBB", w, h, 8, colour_type, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IEND", b"")


def png_pixels(w, h):
    """A whole grey PNG (IDAT included): one that decodes, so a submission gets past admission."""
    def chunk(kind, payload):
        return (struct.pack(">I", len(payload)) + kind + payload +
                struct.pack(">I", zlib.crc32(kind + payload) & 0xFFFFFFFF))
    ihdr = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
    rows = (b"\x00" + b"\x80" * (3 * w)) * h
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(rows, 9)) +
            chunk(b"IEND", b""))


def jpeg(w, h, app_segments=1):
    out = b"\xff\xd8"
    for _ in range(app_segments):
        out += b"\xff\xe0" + struct.pack(">H", 16) + b"JFIF\x00\x01\x01\x00\x00\x01\x00\x01\x00\x00"
    sof = struct.pack(">BHHB", 8, h, w, 3) + b"\x01\x11\x00\x02\x11\x01\x03\x11\x01"
    out += b"\xff\xc0" + struct.pack(">H", len(sof) + 2) + sof
    return out + b"\xff\xd9"


# ----- image headers -----
put("image_header", "png-64x48", png(64, 48))
put("image_header", "png-grey-1x1", png(1, 1, 0))
put("image_header", "png-bomb-100000x100000", png(100000, 100000))
put("image_header", "png-zero-width", png(0, 10))
put("image_header", "png-truncated", png(64, 48)[:20])
put("image_header", "jpeg-640x480", jpeg(640, 480))
put("image_header", "jpeg-two-app-segments", jpeg(320, 200, 2))
put("image_header", "jpeg-bomb-65535x65535", jpeg(65535, 65535))
put("image_header", "jpeg-no-sof", b"\xff\xd8\xff\xe0\x00\x04ab\xff\xd9")
put("image_header", "not-an-image", b"GIF89a\x01\x00\x01\x00")

# ----- multipart: first line is the Content-Type, the rest the body -----
B = "XyZzy-boundary"


def form(parts, boundary=B, closing=True):
    body = ""
    for headers, content in parts:
        body += "--" + boundary + "\r\n" + "".join(h + "\r\n" for h in headers) + "\r\n" + content + "\r\n"
    if closing:
        body += "--" + boundary + "--\r\n"
    return body


ct = "multipart/form-data; boundary=" + B
left = ['Content-Disposition: form-data; name="left"; filename="l.png"', "Content-Type: image/png"]
params = ['Content-Disposition: form-data; name="params"', "Content-Type: application/json"]
put("multipart", "two-parts", ct + "\n" + form([(left, "PNGDATA"), (params, '{"plan":{}}')]))
put("multipart", "quoted-boundary", 'multipart/form-data; boundary="a b:c"\n' +
    form([(['Content-Disposition: form-data; name="x"'], "1")], boundary="a b:c"))
put("multipart", "no-closing", ct + "\n" + form([(left, "PNG")], closing=False))
put("multipart", "duplicate-name", ct + "\n" + form([(left, "a"), (left, "b")]))
put("multipart", "empty-headers", ct + "\n--" + B + "\r\n\r\nbody\r\n--" + B + "--")
put("multipart", "escaped-filename", ct + "\n" + form(
    [(['Content-Disposition: form-data; name="f"; filename="a\\"b.png"'], "x")]))
put("multipart", "wrong-type", "text/plain\nhello")

# ----- RTDE frames -----
def frame(kind, payload=b""):
    return struct.pack(">HB", len(payload) + 3, ord(kind)) + payload


recipe_types = "DOUBLE,VECTOR6D,VECTOR6D,VECTOR6D,INT32,INT32,UINT32,INT32"
setup_reply = frame("O", b"\x01" + recipe_types.encode())
data = b"\x01" + struct.pack(">d", 12.5) + struct.pack(">6d", *range(6)) * 3 + struct.pack(">iiIi", 7, 1, 2, 42)
put("rtde", "session", frame("V", b"\x01") + frame("v", struct.pack(">IIII", 5, 11, 2, 1000)) +
    setup_reply + frame("S", b"\x01") + frame("U", data) + frame("M", b"\x02hi\x03src\x02"))
put("rtde", "not-found-field", frame("O", b"\x01DOUBLE,NOT_FOUND,VECTOR6D,VECTOR6D,INT32,INT32,UINT32,INT32"))
put("rtde", "short-data", setup_reply + frame("U", data[:20]))
put("rtde", "setup-request", frame("O", struct.pack(">d", 125.0) + b"timestamp,actual_q"))
put("rtde", "oversized-length", b"\xff\xff" + b"U" + b"\x00" * 16)
put("rtde", "zero-length", b"\x00\x00U")

# ----- protocol JSON -----
job = {"id": "0123456789abcdef0123456789abcdef", "state": "running", "stage": "plan", "stage_index": 7,
       "stage_count": 9, "progress": 0.5, "created": "2026-01-01T00:00:00Z",
       "updated": "2026-01-01T00:01:00Z", "artifacts": ["left.png", "view.png"], "last_seq": 41,
       "eta_seconds": 12.0}
put("protocol", "job", json.dumps(job))
put("protocol", "job-list", json.dumps({"jobs": [job, dict(job, state="failed", error="stage 'plan': x")]}))
put("protocol", "job-bad-state", json.dumps(dict(job, state="sleeping")))
ev = {"seq": 5, "job": job["id"], "time": "2026-01-01T00:00:00Z"}
put("protocol", "event-stage", json.dumps(dict(ev, type="stage", stage="plan", index=7, count=9,
                                               status="finished", ms=12.5, artifacts=["strokes.json"])))
put("protocol", "event-canvas-requested", json.dumps(dict(ev, type="canvas-requested", round=1,
                                                          message="post a photo", timeout_s=600.0)))
put("protocol", "event-canvas-received", json.dumps(dict(ev, type="canvas-received", round=1, width=640,
                                                         height=480, reprojection_rms_px=0.3)))
put("protocol", "event-capture-failed", json.dumps(dict(ev, type="capture-failed", capture="",
                                                        camera="v4l2:/dev/video99", background=False,
                                                        error="no such device")))
put("protocol", "event-progress", json.dumps(dict(ev, type="progress", stage="plan", fraction=0.2, job_progress=0.8)))
put("protocol", "event-log", json.dumps(dict(ev, type="log", level="info", message="hello")))
put("protocol", "event-job", json.dumps(dict(ev, type="job", state="succeeded")))
put("protocol", "event-snapshot", json.dumps(dict(ev, type="snapshot", stage="paint", bytes=100, width=4, height=3)))
put("protocol", "event-resync", json.dumps(dict(ev, type="resync", oldest_seq=3, reason="too slow")))
put("protocol", "event-big-int", json.dumps(dict(ev, type="stage", stage="plan", index=1e300, count=9,
                                                 status="x", ms=1, artifacts=[])))
put("protocol", "problem", json.dumps({"type": "https://easel/problems/invalid-input", "title": "Invalid",
                                       "status": 422, "detail": "left: is required",
                                       "errors": [{"field": "left", "reason": "is required"}]}))

# ----- trajectory.json -----
traj = {"canvas_width_mm": 400.0, "canvas_height_mm": 300.0, "brush_radius_mm": 2.0, "motions": [
    {"kind": "travel", "speed_mm_s": 200.0, "points": [[0, 0, 20], [10, 10, 20]]},
    {"kind": "dip", "speed_mm_s": 100.0, "colour": 1},
    {"kind": "paint", "speed_mm_s": 50.0, "stroke": 0, "colour": 1, "radius_mm": 2.0,
     "points": [[10, 10, 0], [20, 12, 0], [30, 15, 0]]},
    {"kind": "retract", "speed_mm_s": 100.0, "points": [[30, 15, 20]]}]}
put("trajectory", "small", json.dumps(traj))
put("trajectory", "no-motions", json.dumps({k: v for k, v in traj.items() if k != "motions"}))
put("trajectory", "float-stroke", json.dumps(dict(traj, motions=[dict(traj["motions"][2], stroke=1e300)])))
put("trajectory", "bad-kind", json.dumps(dict(traj, motions=[{"kind": "fly", "speed_mm_s": 1}])))

# ----- strokes.json -----
strokes = {"schema": "easel.strokes/1", "canvas": {"width_mm": 400.0, "height_mm": 300.0},
           "mapping": {"image_width_px": 640, "image_height_px": 480, "mm_per_px": 0.5, "offset_mm": [40.0, 30.0]},
           "palette": [{"srgb": [20, 20, 20], "lab": [7.0, 0.0, 0.0]}, {"srgb": [200, 40, 30], "lab": [45.0, 60.0, 45.0]}],
           "strokes": [{"colour": 0, "radius_mm": 2.0, "kind": "outline", "round": 0, "points_mm": [[50, 40], [60, 45]]},
                       {"colour": 1, "radius_mm": 3.0, "kind": "fill", "round": 1, "points_mm": [[70, 40]]}],
           "events": [{"kind": "dip", "before_stroke": 0, "colour": 0}, {"kind": "wash", "before_stroke": 1, "colour": 0},
                      {"kind": "dip", "before_stroke": 1, "colour": 1}],
           "summary": {"strokes": 2}}
put("strokes", "small", json.dumps(strokes))
put("strokes", "no-canvas", json.dumps({k: v for k, v in strokes.items() if k != "canvas"}))
put("strokes", "bad-offset", json.dumps(dict(strokes, mapping=dict(strokes["mapping"], offset_mm="x"))))
put("strokes", "colour-out-of-range", json.dumps(dict(strokes, strokes=[dict(strokes["strokes"][0], colour=5)])))

# ----- params.json -----
put("params", "empty", "{}")
put("params", "sections", json.dumps({"disparity": {"num_disparities": 64}, "segment": {"max_iterations": 5},
                                      "colours": {}, "plan": {}, "paint": {}}))
put("params", "wrong-type", json.dumps({"segment": {"max_iterations": 2.5}}))
put("params", "unknown-stage", json.dumps({"sharpen": {}}))
put("params", "big-number", json.dumps({"trimap": {"smoothing_radius": 1e300}, "segment": {"max_iterations": -1}}))

# ----- scene.json (the studio's own, and broken variants) -----
with open(os.path.join(ROOT, "assets", "studio", "scene.json")) as f:
    scene_text = f.read()
scene = json.loads(scene_text)
put("scene", "studio", scene_text)
put("scene", "duplicate-pot", json.dumps(dict(scene, paint_pots=scene["paint_pots"] + scene["paint_pots"][:1])))
put("scene", "negative-canvas", json.dumps(dict(scene, canvas=dict(scene["canvas"], width_mm=-1))))
put("scene", "no-pots", json.dumps(dict(scene, paint_pots=[])))

# ----- URDF: the studio arm with every mesh replaced by a primitive, plus small hand-made ones -----
with open(os.path.join(ROOT, "assets", "studio", "arm", "easel_arm.urdf")) as f:
    urdf = f.read()
put("urdf", "studio-primitives", re.sub(r'<mesh filename="[^"]*"/>', '<box size="0.1 0.1 0.1"/>', urdf))
put("urdf", "studio-meshes", urdf)
small = """<?xml version="1.0"?>
<robot name="two">
  <link name="base"><visual><geometry><cylinder radius="0.05" length="0.1"/></geometry></visual></link>
  <link name="arm"><collision><geometry><sphere radius="0.02"/></geometry></collision>
    <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0.1" rpy="0 0 1.57"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="10"/></joint>
</robot>
"""
put("urdf", "two-links", small)
put("urdf", "loop", small.replace("</robot>", '<joint name="j2" type="fixed"><parent link="arm"/><child link="base"/></joint>\n</robot>'))
put("urdf", "zero-axis", small.replace('<axis xyz="0 0 1"/>', '<axis xyz="0 0 0"/>'))
put("urdf", "nan-origin", small.replace('xyz="0 0 0.1"', 'xyz="nan 0 0.1"'))
put("urdf", "not-xml", "<robot name=")

# ----- stereo calibration YAML -----
with open(os.path.join(ROOT, "assets", "samples", "vase", "stereo.yml")) as f:
    yml = f.read()
put("calibration", "vase", yml)
minimal = """%YAML:1.0
---
image_size: [640, 480]
M1: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]
D1: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
M2: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 500., 0., 320., 0., 500., 240., 0., 0., 1. ]
D2: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
R: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -0.06, 0., 0. ]
"""
put("calibration", "minimal-recomputed", minimal)
put("calibration", "t-four-elements", minimal.replace("rows: 3\n   cols: 1\n   dt: d\n   data: [ -0.06, 0., 0. ]",
                                                       "rows: 1\n   cols: 4\n   dt: d\n   data: [ -0.06, 0., 0., 1. ]"))
put("calibration", "width-string", minimal.replace("image_size: [640, 480]", "image_width: abc\nimage_height: 480"))
put("calibration", "json", json.dumps({"image_size": [2, 2]}))

# ----- HTTP: first byte = read size (0 = unlimited), then the bytes a client sends -----
def http(read_size, text):
    return bytes([read_size]) + (text.encode() if isinstance(text, str) else text)


auth = "Authorization: Bearer fuzz-token\r\n"
put("http", "healthz", http(0, "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n"))
put("http", "pipelined", http(7, "GET /v1/jobs?limit=5&state=queued HTTP/1.1\r\nHost: x\r\n" + auth + "\r\n"
                              "GET /metrics HTTP/1.1\r\nHost: x\r\n\r\nGET /v1/robot HTTP/1.1\r\nHost: x\r\n" + auth + "\r\n"))
body = form([(left, png_pixels(96, 72).decode("latin-1")),
             (['Content-Disposition: form-data; name="right"; filename="r.png"', "Content-Type: image/png"],
              png_pixels(96, 72).decode("latin-1")),
             (params, '{"segment":{"max_iterations":3}}')])
body_bytes = body.encode("latin-1")
put("http", "submit", http(0, ("POST /v1/jobs HTTP/1.1\r\nHost: x\r\n" + auth + "Content-Type: " + ct +
                               "\r\nIdempotency-Key: \"k1\"\r\nContent-Length: " + str(len(body_bytes)) +
                               "\r\n\r\n").encode() + body_bytes))
put("http", "submit-chunked", http(3, ("POST /v1/jobs HTTP/1.1\r\nHost: x\r\n" + auth + "Content-Type: " + ct +
                                       "\r\nTransfer-Encoding: chunked\r\n\r\n" + format(len(body_bytes), "x") +
                                       "\r\n").encode() + body_bytes + b"\r\n0\r\n\r\n"))
put("http", "smuggling", http(0, "POST /v1/jobs HTTP/1.1\r\nHost: x\r\nContent-Length: 4\r\n"
                              "Transfer-Encoding: chunked\r\n\r\n0\r\n\r\n"))
put("http", "websocket-since", http(0, "GET /v1/events?since=10&access_token=fuzz-token HTTP/1.1\r\nHost: x\r\n"
                                    "Upgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Version: 13\r\n"
                                    "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nOrigin: http://x\r\n\r\n"))
put("http", "job-artifact", http(0, "GET /v1/jobs/0123456789abcdef0123456789abcdef/artifacts/../x HTTP/1.1\r\n"
                                 "Host: x\r\n" + auth + "\r\nPOST /v1/jobs/0123456789abcdef0123456789abcdef:cancel HTTP/1.1\r\n"
                                 "Host: x\r\n" + auth + "Content-Length: 0\r\n\r\n"))
put("http", "bad-token", http(0, "GET /v1/jobs HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer nope\r\n\r\n"))
photo = png(8, 6)
put("http", "canvas-photo", http(0, ("POST /v1/jobs/0123456789abcdef0123456789abcdef/canvas HTTP/1.1\r\nHost: x\r\n" +
                                     auth + "Content-Type: image/png\r\nContent-Length: " + str(len(photo)) +
                                     "\r\n\r\n").encode() + photo))
photo_form = form([(['Content-Disposition: form-data; name="photo"; filename="c.png"', "Content-Type: image/png"],
                    photo.decode("latin-1"))]).encode("latin-1")
put("http", "canvas-photo-form", http(0, ("POST /v1/jobs/0123456789abcdef0123456789abcdef/canvas HTTP/1.1\r\n"
                                          "Host: x\r\n" + auth + "Content-Type: " + ct + "\r\nContent-Length: " +
                                          str(len(photo_form)) + "\r\n\r\n").encode() + photo_form))
put("http", "captures", http(0, "POST /v1/captures?background=true HTTP/1.1\r\nHost: x\r\n" + auth +
                             "Content-Length: 0\r\n\r\nGET /v1/captures HTTP/1.1\r\nHost: x\r\n" + auth +
                             "\r\nGET /v1/captures/0123456789abcdef0123456789abcdef/left.png HTTP/1.1\r\nHost: x\r\n" +
                             auth + "\r\n"))
capture_form = form([(['Content-Disposition: form-data; name="capture"'], "0123456789abcdef0123456789abcdef"),
                     (['Content-Disposition: form-data; name="background_capture"'],
                      "fedcba9876543210fedcba9876543210")]).encode("latin-1")
put("http", "submit-capture", http(0, ("POST /v1/jobs HTTP/1.1\r\nHost: x\r\n" + auth + "Content-Type: " + ct +
                                       "\r\nContent-Length: " + str(len(capture_form)) + "\r\n\r\n").encode() +
                                   capture_form))

# Nesting and width far beyond every JSON reader's bounds (core::read_json: depth and size): deep
# arrays and objects, a wide object, inside the places each format nests values. Under the 64 KB
# -max_len of the fuzzers; the HTTP submission carries the 120,000 levels that once crashed the
# server whole.
def deep_arrays(n):
    return "[" * n + "]" * n


def deep_objects(n):
    return '{"a":' * n + "1" + "}" * n


for target, wrap in [("params", '{"segment": %s}'), ("protocol", '{"jobs": [%s]}'),
                     ("strokes", '{"canvas": %s}'), ("trajectory", '{"motions": [%s]}'),
                     ("scene", '{"canvas": %s}')]:
    put(target, "deep-arrays", wrap % deep_arrays(2000))
    put(target, "deep-objects", wrap % deep_objects(2000))
    put(target, "wide-object", wrap % ("{" + ",".join('"k%d": %d' % (i, i) for i in range(3000)) + "}"))
deep_params = '{"sketch": {"steps": ' + deep_arrays(120000) + "}}"
deep_form = form([(left, png_pixels(96, 72).decode("latin-1")),
                  (['Content-Disposition: form-data; name="right"; filename="r.png"', "Content-Type: image/png"],
                   png_pixels(96, 72).decode("latin-1")),
                  (params, deep_params)]).encode("latin-1")
put("http", "submit-deep-params", http(0, ("POST /v1/jobs HTTP/1.1\r\nHost: x\r\n" + auth + "Content-Type: " + ct +
                                           "\r\nContent-Length: " + str(len(deep_form)) + "\r\n\r\n").encode() +
                                       deep_form))
