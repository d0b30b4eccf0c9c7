openapi: 3.1.0
info:
  title: Easel API
  version: 0.1.0
  summary: Submit stereo pairs, follow jobs live, fetch their artifacts.
  description: |
    Easel turns a stereo pair of an object into a painting. A job is submitted as
    multipart/form-data, runs through the pipeline's stages on a worker pool, and leaves a
    directory of artifacts. Every error is an RFC 9457 problem (application/problem+json).

    Live events are WebSocket streams (`/v1/jobs/{id}/events`, `/v1/events`): JSON text frames
    with a strictly increasing `seq`; a `snapshot` event is followed by one binary frame holding
    the PNG it describes. Reconnect with `?since=<seq>` to receive everything after it.
  license:
    name: Proprietary
    identifier: LicenseRef-Easel
servers:
  - url: http://127.0.0.1:8080
    description: The default of `easel serve`
security:
  - {}
  - bearer: []
tags:
  - name: jobs
    description: Painting jobs and their artifacts
  - name: events
    description: Live WebSocket streams
  - name: service
    description: Health, metrics and the arm
  - name: calibration
    description: Stereo, colour and canvas calibrations the server ran, kept in its database
  - name: captures
    description: Stereo pairs from the server's camera
paths:
  /healthz:
    get:
      tags: [service]
      operationId: getHealth
      summary: Liveness probe
      security: []
      responses:
        "200":
          description: The server is up.
          content:
            application/json:
              schema:
                type: object
                additionalProperties: false
                required: [status, queued]
                properties:
                  status:
                    type: string
                    const: ok
                  queued:
                    type: integer
                    minimum: 0
        "405":
          $ref: "#/components/responses/MethodNotAllowed"
        "503":
          $ref: "#/components/responses/Unavailable"
  /metrics:
    get:
      tags: [service]
      operationId: getMetrics
      summary: Prometheus metrics
      description: Jobs by state, stage-duration histograms, WebSocket clients, dropped snapshots.
      security: []
      responses:
        "200":
          description: Prometheus text exposition format 0.0.4.
          content:
            text/plain:
              schema:
                type: string
        "405":
          $ref: "#/components/responses/MethodNotAllowed"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/robot:
    get:
      tags: [service]
      operationId: getRobot
      summary: The arm behind the server
      responses:
        "200":
          description: |
            The arm jobs paint with (`easel serve --arm`): its spec, connection, state and
            capabilities. Without one, `driver` is null and jobs paint on the 2D paint model.
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Robot"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/calibrations/stereo:
    post:
      tags: [calibration]
      operationId: calibrateStereo
      summary: Stereo calibration from chessboard pairs
      description: |
        Parts: `options` (JSON `{"board": [cols, rows], "square": size, "alpha": 0..1, "force":
        false}`; an implausible result — RMS or epipolar error above 2 px, a focal length outside
        0.25–20× the image width — is refused with 422 naming `options` unless `force`) and
        chessboard pairs `left_<i>` / `right_<i>` (PNG or JPEG, i below 30). A pair without a whole
        board, too few usable pairs, a missing partner or a bad option is a 422 whose `errors` name
        the part. 503 while another calibration runs.
      requestBody:
        required: true
        content:
          multipart/form-data:
            schema:
              type: object
              additionalProperties:
                type: string
                format: binary
      responses:
        "201":
          description: The calibration ran; its record (summary and file) is stored.
          headers:
            Location:
              schema:
                type: string
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Calibration"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "405":
          $ref: "#/components/responses/MethodNotAllowed"
        "413":
          $ref: "#/components/responses/TooLarge"
        "422":
          $ref: "#/components/responses/Unprocessable"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/calibrations/colour:
    post:
      tags: [calibration]
      operationId: calibrateColour
      summary: Colour model from a ColorChecker photo
      description: |
        Parts: `image` (a photo of a 24-patch ColorChecker Classic) and optional `options`
        (JSON `{"affine": bool}`). No chart, or a chart partly out of frame, is a 422 naming
        `image`. The summary has ΔE2000 before/after (mean, max).
      requestBody:
        required: true
        content:
          multipart/form-data:
            schema:
              type: object
              additionalProperties:
                type: string
                format: binary
      responses:
        "201":
          description: The calibration ran; its record (summary and file) is stored.
          headers:
            Location:
              schema:
                type: string
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Calibration"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "405":
          $ref: "#/components/responses/MethodNotAllowed"
        "413":
          $ref: "#/components/responses/TooLarge"
        "422":
          $ref: "#/components/responses/Unprocessable"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/calibrations/canvas:
    post:
      tags: [calibration]
      operationId: calibrateCanvas
      summary: Canvas pose from its ArUco markers
      description: |
        Parts: `image` (the canvas with its four markers) and optional `options` (JSON
        `{"camera": {"K": [9 numbers], "distortion": [...]}}` for the pose). The summary has the
        marker reprojection residual.
      requestBody:
        required: true
        content:
          multipart/form-data:
            schema:
              type: object
              additionalProperties:
                type: string
                format: binary
      responses:
        "201":
          description: The calibration ran; its record (summary and file) is stored.
          headers:
            Location:
              schema:
                type: string
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Calibration"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "405":
          $ref: "#/components/responses/MethodNotAllowed"
        "413":
          $ref: "#/components/responses/TooLarge"
        "422":
          $ref: "#/components/responses/Unprocessable"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/calibrations:
    get:
      tags: [calibration]
      operationId: listCalibrations
      summary: Calibration records, newest first
      parameters:
        - name: limit
          in: query
          required: false
          schema:
            type: integer
            minimum: 1
            maximum: 1000
      responses:
        "200":
          description: The records, without their files.
          content:
            application/json:
              schema:
                type: object
                additionalProperties: false
                required: [calibrations]
                properties:
                  calibrations:
                    type: array
                    items:
                      $ref: "#/components/schemas/Calibration"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "405":
          $ref: "#/components/responses/MethodNotAllowed"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/calibrations/{calibrationId}:
    parameters:
      - $ref: "#/components/parameters/CalibrationId"
    get:
      tags: [calibration]
      operationId: getCalibration
      summary: One calibration record
      responses:
        "200":
          description: The record.
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Calibration"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
        "405":
          $ref: "#/components/responses/MethodNotAllowed"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/calibrations/{calibrationId}/file:
    parameters:
      - $ref: "#/components/parameters/CalibrationId"
    get:
      tags: [calibration]
      operationId: getCalibrationFile
      summary: The calibration file of a record
      responses:
        "200":
          description: stereo.yml / colour.yml (OpenCV FileStorage YAML) or canvas.json.
          content:
            application/yaml:
              schema:
                type: string
            application/json:
              schema:
                type: object
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
        "405":
          $ref: "#/components/responses/MethodNotAllowed"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/jobs:
    post:
      tags: [jobs]
      operationId: createJob
      summary: Submit a job
      parameters:
        - name: Idempotency-Key
          in: header
          required: false
          description: |
            A Structured-Field string (e.g. `"2f1c..."`). A retry with the same key and the same
            parts gets the original job back (header `Idempotent-Replayed: true`); the same key with
            different parts is refused with 422; while the first request is still being processed, 409.
          schema:
            type: string
            maxLength: 257
      requestBody:
        required: true
        content:
          multipart/form-data:
            schema:
              type: object
              description: Either `left` + `right` (and optionally the rest), or `sample`.
              properties:
                capture:
                  type: string
                  pattern: "^[0-9a-f]{32}$"
                  description: |
                    A stereo capture (POST /v1/captures) instead of uploaded images: its pair is the
                    job's left and right. Not together with `sample` or uploaded images.
                background_capture:
                  type: string
                  pattern: "^[0-9a-f]{32}$"
                  description: A capture of the empty scene (with `capture`); its pair is the background.
                sample:
                  type: string
                  pattern: "^[a-z0-9_-]{1,64}$"
                  description: |
                    A bundled sample scene (see GET /v1/samples) instead of uploaded images: its
                    left, right, background and calibration files are used. `params` is still
                    allowed; any uploaded image or calibration with it is refused (422).
                left:
                  type: string
                  contentMediaType: image/png
                  description: |
                    Left image, PNG or JPEG (checked from its header before decoding). Required
                    unless `sample` is given.
                right:
                  type: string
                  contentMediaType: image/png
                  description: Right image, same size as the left one. Required unless `sample` is given.
                background_left:
                  type: string
                  contentMediaType: image/png
                  description: The empty scene from the left camera (with background_right).
                background_right:
                  type: string
                  contentMediaType: image/png
                  description: The empty scene from the right camera (with background_left).
                calibration:
                  type: string
                  description: Stereo calibration, OpenCV FileStorage YAML.
                arm:
                  type: string
                  enum: [model, sim, ur, grbl]
                  description: |
                    The kind of arm the job must be painted with: only a server of the job store
                    with such an arm takes it (docs/fleet.md; `model` is the 2D paint model).
                    Refused (422) when no registered server has one.
                node:
                  type: string
                  pattern: "^[!-~]{1,64}$"
                  description: |
                    The server (`easel serve --node`) that must paint the job; with `arm`, both
                    must hold. Refused (422) when no registered server has the name.
                params:
                  type: object
                  description: Parameters, one section per stage name; validated before queueing.
                box:
                  type: string
                  pattern: "^-?[0-9]{1,9},-?[0-9]{1,9},[0-9]{1,9},[0-9]{1,9}$"
                  description: |
                    Guidance: the object lies inside this box, `x,y,width,height` in pixels of the
                    left image. Must overlap the image and not cover all of it (422 otherwise).
                    Outside it is background; with nothing else marking the object, seeds are
                    found inside it from colour. Goes with any source of images.
                scribbles:
                  type: string
                  contentMediaType: image/png
                  description: |
                    Guidance: a picture of the left image's size; dark (grey <= 63) marks
                    background, light (>= 192) foreground, anything between is unmarked. Marked
                    pixels are hard constraints of the segmentation.
                trimap:
                  type: string
                  contentMediaType: image/png
                  description: |
                    Guidance: a trimap of the left image's size to segment on instead of the
                    automatic one: 0 / 128 / 255, or alphamat-style (read with the thresholds of
                    `scribbles`). One without sure foreground is refused (422).
                mask:
                  type: string
                  contentMediaType: image/png
                  description: |
                    Guidance: the object's mask (grey > 127) instead of the background stage's
                    rough mask; the trimap is made from it. An empty mask is refused (422).
            encoding:
              left:
                contentType: image/png, image/jpeg
              right:
                contentType: image/png, image/jpeg
              background_left:
                contentType: image/png, image/jpeg
              background_right:
                contentType: image/png, image/jpeg
              params:
                contentType: application/json
              scribbles:
                contentType: image/png, image/jpeg
              trimap:
                contentType: image/png, image/jpeg
              mask:
                contentType: image/png, image/jpeg
      responses:
        "202":
          description: Accepted and queued.
          headers:
            Location:
              description: The job's URL.
              schema:
                type: string
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Job"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "409":
          $ref: "#/components/responses/Conflict"
        "413":
          $ref: "#/components/responses/TooLarge"
        "415":
          $ref: "#/components/responses/UnsupportedMediaType"
        "422":
          $ref: "#/components/responses/Unprocessable"
        "429":
          $ref: "#/components/responses/TooManyJobs"
        "503":
          $ref: "#/components/responses/Unavailable"
    get:
      tags: [jobs]
      operationId: listJobs
      summary: List jobs, newest first
      parameters:
        - name: limit
          in: query
          schema:
            type: integer
            minimum: 1
            maximum: 1000
            default: 100
        - name: state
          in: query
          schema:
            $ref: "#/components/schemas/JobState"
      responses:
        "200":
          description: The jobs.
          content:
            application/json:
              schema:
                type: object
                additionalProperties: false
                required: [jobs]
                properties:
                  jobs:
                    type: array
                    items:
                      $ref: "#/components/schemas/Job"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/jobs/{id}:
    parameters:
      - $ref: "#/components/parameters/JobId"
    get:
      tags: [jobs]
      operationId: getJob
      summary: A job's state, stage, progress and ETA
      responses:
        "200":
          description: The job. While it is not finished, `Retry-After` suggests a polling interval.
          headers:
            Retry-After:
              description: Seconds until it is worth asking again (unfinished jobs only).
              schema:
                type: integer
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Job"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/jobs/{id}:cancel:
    parameters:
      - $ref: "#/components/parameters/JobId"
    post:
      tags: [jobs]
      operationId: cancelJob
      summary: Cancel a job
      description: |
        A queued (or queued and paused) job is cancelled at once (200); a running or paused one
        stops at its next checkpoint — between stages, or between strokes where a stage checks
        (202).
      responses:
        "200":
          description: Cancelled.
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Job"
        "202":
          description: Cancellation requested; the job stops at its next checkpoint.
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Job"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "404":
          $ref: "#/components/responses/NotFound"
        "409":
          $ref: "#/components/responses/Conflict"
        "413":
          $ref: "#/components/responses/TooLarge"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/jobs/{id}:rerun:
    parameters:
      - $ref: "#/components/parameters/JobId"
    post:
      tags: [jobs]
      operationId: rerunJob
      summary: Rerun a finished job with other guidance or parameters
      description: |
        A new job (202, its `parent` the job named) from the finished job's images and
        calibration, with the fields sent: `params` is merged into the job's parameters (JSON
        merge patch, RFC 7386); any of `box`, `scribbles`, `trimap`, `mask` replaces all of the
        job's guidance (none sent keeps it). Admitted through the same checks as POST /v1/jobs.
        The new job takes the parent's finished stages up to the first the change affects (its
        parameters changed, or it reads the guidance or the arm and they changed) as they are;
        its manifest marks them `reused_from`. An empty body reruns the job unchanged.
      requestBody:
        required: false
        content:
          multipart/form-data:
            schema:
              type: object
              additionalProperties: false
              properties:
                arm:
                  type: string
                  enum: [model, sim, ur, grbl]
                  description: As in POST /v1/jobs (not taken from the parent).
                node:
                  type: string
                  pattern: "^[!-~]{1,64}$"
                  description: As in POST /v1/jobs (not taken from the parent).
                params:
                  type: object
                  description: Parameters merged into the parent's (RFC 7386).
                box:
                  type: string
                  pattern: "^-?[0-9]{1,9},-?[0-9]{1,9},[0-9]{1,9},[0-9]{1,9}$"
                  description: As in POST /v1/jobs.
                scribbles:
                  type: string
                  contentMediaType: image/png
                  description: As in POST /v1/jobs.
                trimap:
                  type: string
                  contentMediaType: image/png
                  description: As in POST /v1/jobs.
                mask:
                  type: string
                  contentMediaType: image/png
                  description: As in POST /v1/jobs.
            encoding:
              params:
                contentType: application/json
              scribbles:
                contentType: image/png, image/jpeg
              trimap:
                contentType: image/png, image/jpeg
              mask:
                contentType: image/png, image/jpeg
      responses:
        "202":
          description: The new job, accepted and queued.
          headers:
            Location:
              description: The new job's URL.
              schema:
                type: string
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Job"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "404":
          $ref: "#/components/responses/NotFound"
        "409":
          $ref: "#/components/responses/Conflict"
        "413":
          $ref: "#/components/responses/TooLarge"
        "422":
          $ref: "#/components/responses/Unprocessable"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/jobs/{id}:pause:
    parameters:
      - $ref: "#/components/parameters/JobId"
    post:
      tags: [jobs]
      operationId: pauseJob
      summary: Pause a job
      description: |
        A queued job is held in the queue (200, state `paused`; workers pass it over). A running
        job pauses at its next checkpoint — between stages, or between strokes where a stage
        checks — and keeps its worker while paused (202; its state becomes `paused` then, with a
        `job` event). Pausing a paused job changes nothing (200). A job paused when the server
        stops is still paused after the restart.
      responses:
        "200":
          description: The job is paused.
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Job"
        "202":
          description: Pause requested; the job pauses at its next checkpoint.
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Job"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "404":
          $ref: "#/components/responses/NotFound"
        "405":
          $ref: "#/components/responses/MethodNotAllowed"
        "409":
          $ref: "#/components/responses/Conflict"
        "413":
          $ref: "#/components/responses/TooLarge"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/jobs/{id}:resume:
    parameters:
      - $ref: "#/components/parameters/JobId"
    post:
      tags: [jobs]
      operationId: resumeJob
      summary: Resume a paused job
      description: |
        A job held in the queue becomes `queued` again; a job paused at a checkpoint goes on
        (`running`). Resuming a job that is not paused changes nothing (200) and withdraws a
        pause it has not reached yet. A finished job answers 409.
      responses:
        "200":
          description: The job is no longer paused.
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Job"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "404":
          $ref: "#/components/responses/NotFound"
        "405":
          $ref: "#/components/responses/MethodNotAllowed"
        "409":
          $ref: "#/components/responses/Conflict"
        "413":
          $ref: "#/components/responses/TooLarge"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/jobs/{id}/canvas:
    parameters:
      - $ref: "#/components/parameters/JobId"
    post:
      tags: [jobs]
      operationId: postCanvasPhoto
      summary: A photo of the canvas for a job awaiting one
      description: |
        For a job in state `awaiting-canvas` (its arm has no canvas camera: `sim?canvas=posted`, or
        a `ur://` arm without `easel serve --canvas-camera`). The photo's header is checked before it
        is decoded; it is located by the four ArUco markers (DICT_4X4_50 ids 0-3 at the canvas
        corners), rectified and colour-corrected, and the job plans its next round from it.
      requestBody:
        required: true
        content:
          image/png:
            schema:
              type: string
              format: binary
          image/jpeg:
            schema:
              type: string
              format: binary
          multipart/form-data:
            schema:
              type: object
              properties:
                photo:
                  type: string
                  format: binary
      responses:
        "202":
          description: Located; the job goes on with it.
          content:
            application/json:
              schema:
                type: object
                additionalProperties: false
                properties:
                  job:
                    type: string
                  width:
                    type: integer
                  height:
                    type: integer
                  reprojection_rms_px:
                    type: number
                  detail:
                    type: string
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "404":
          $ref: "#/components/responses/NotFound"
        "409":
          $ref: "#/components/responses/Conflict"
        "413":
          $ref: "#/components/responses/TooLarge"
        "422":
          $ref: "#/components/responses/Unprocessable"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/captures:
    post:
      tags: [captures]
      operationId: takeCapture
      summary: Take a stereo pair from the server's stereo camera
      description: |
        From `easel serve --stereo-camera URI`. Stored with its images; at most `--max-captures`
        are kept (the oldest go first). Events capture-started, capture-done / capture-failed.
      parameters:
        - name: background
          in: query
          required: false
          description: The empty scene (submit it as `background_capture`).
          schema:
            type: boolean
      responses:
        "201":
          description: The capture.
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Capture"
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "409":
          $ref: "#/components/responses/Conflict"
        "413":
          $ref: "#/components/responses/TooLarge"
        "503":
          $ref: "#/components/responses/Unavailable"
    get:
      tags: [captures]
      operationId: listCaptures
      summary: The stored captures, newest first
      responses:
        "200":
          description: The captures.
          content:
            application/json:
              schema:
                type: object
                additionalProperties: false
                properties:
                  captures:
                    type: array
                    items:
                      $ref: "#/components/schemas/Capture"
                  stereo_camera:
                    type: [string, "null"]
                  max_captures:
                    type: integer
        "401":
          $ref: "#/components/responses/Unauthorized"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/captures/{capture}:
    parameters:
      - name: capture
        in: path
        required: true
        schema:
          type: string
          pattern: "^[0-9a-f]{32}$"
    get:
      tags: [captures]
      operationId: getCapture
      summary: One capture
      responses:
        "200":
          description: The capture.
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Capture"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/captures/{capture}/{image}:
    parameters:
      - name: capture
        in: path
        required: true
        schema:
          type: string
          pattern: "^[0-9a-f]{32}$"
      - name: image
        in: path
        required: true
        schema:
          type: string
          enum: [left.png, right.png, background_left.png, background_right.png]
    get:
      tags: [captures]
      operationId: getCaptureImage
      summary: One image of a capture
      responses:
        "200":
          description: The PNG.
          content:
            image/png:
              schema:
                type: string
                format: binary
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/nodes:
    get:
      tags: [service]
      operationId: listNodes
      summary: The servers sharing this server's job store
      description: |
        Every `easel serve` registered in the job store (docs/fleet.md), this one included
        (`self`), with the kind of arm it paints with and its last heartbeat. A node whose
        heartbeat is older than its lease has stopped or lost the store; its jobs are taken over
        by the others. A server with its own SQLite store lists itself.
      responses:
        "200":
          description: The nodes, by name.
          content:
            application/json:
              schema:
                type: object
                additionalProperties: false
                required: [nodes]
                properties:
                  nodes:
                    type: array
                    items:
                      $ref: "#/components/schemas/Node"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "405":
          $ref: "#/components/responses/MethodNotAllowed"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/samples:
    get:
      tags: [jobs]
      operationId: listSamples
      summary: The bundled sample scenes
      description: Names usable as the `sample` field of POST /v1/jobs, with the inputs each has.
      responses:
        "200":
          description: The samples, by name.
          content:
            application/json:
              schema:
                type: object
                additionalProperties: false
                required: [samples]
                properties:
                  samples:
                    type: array
                    items:
                      $ref: "#/components/schemas/Sample"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "405":
          $ref: "#/components/responses/MethodNotAllowed"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/jobs/{id}/artifacts/{name}:
    parameters:
      - $ref: "#/components/parameters/JobId"
      - name: name
        in: path
        required: true
        description: A plain file name of [A-Za-z0-9_.-], not starting with a dot.
        schema:
          type: string
          pattern: "^[A-Za-z0-9_-][A-Za-z0-9_.-]{0,127}$"
    get:
      tags: [jobs]
      operationId: getArtifact
      summary: One artifact of a job
      responses:
        "200":
          description: The file, with its media type.
          content:
            image/png:
              schema:
                type: string
                contentMediaType: image/png
            image/jpeg:
              schema:
                type: string
                contentMediaType: image/jpeg
            text/plain:
              schema:
                type: string
            application/json:
              schema:
                type: object
            text/csv:
              schema:
                type: string
            image/tiff:
              schema:
                type: string
            model/gltf-binary:
              schema:
                type: string
                description: recording.glb, the 3D replay of a job painted on the simulated arm.
            model/gltf+json:
              schema:
                type: object
            application/vnd.mcap:
              schema:
                type: string
            text/html:
              schema:
                type: string
            image/svg+xml:
              schema:
                type: string
            application/yaml:
              schema:
                type: string
            application/octet-stream:
              schema:
                type: string
        "400":
          $ref: "#/components/responses/BadRequest"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "404":
          $ref: "#/components/responses/NotFound"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/jobs/{id}/events:
    parameters:
      - $ref: "#/components/parameters/JobId"
      - $ref: "#/components/parameters/Since"
      - $ref: "#/components/parameters/AccessToken"
    get:
      tags: [events]
      operationId: streamJobEvents
      summary: WebSocket stream of one job's events
      description: |
        Upgrade to WebSocket. Text frames are `Event` objects; a `snapshot` event is followed by a
        binary frame with the PNG. While the job paints with an arm, `arm` events carry its state
        (at most 10 a second). Slow clients lose intermediate snapshots and arm states
        (latest-wins per job), never stage, progress, log or job events: a client too far behind
        is closed with code 1008 and a reason naming the seq to resume from.
      responses:
        "101":
          description: Switching to the WebSocket protocol.
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Event"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "404":
          $ref: "#/components/responses/NotFound"
        "426":
          $ref: "#/components/responses/UpgradeRequired"
        "503":
          $ref: "#/components/responses/Unavailable"
  /v1/events:
    parameters:
      - $ref: "#/components/parameters/Since"
      - $ref: "#/components/parameters/AccessToken"
    get:
      tags: [events]
      operationId: streamAllEvents
      summary: WebSocket stream of every job's events
      responses:
        "101":
          description: Switching to the WebSocket protocol.
          content:
            application/json:
              schema:
                $ref: "#/components/schemas/Event"
        "401":
          $ref: "#/components/responses/Unauthorized"
        "403":
          $ref: "#/components/responses/Forbidden"
        "426":
          $ref: "#/components/responses/UpgradeRequired"
        "503":
          $ref: "#/components/responses/Unavailable"
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: Required under /v1 when the server was started with --token (or EASEL_TOKEN).
  parameters:
    JobId:
      name: id
      in: path
      required: true
      schema:
        type: string
        pattern: "^[0-9a-f]{32}$"
    Since:
      name: since
      in: query
      required: false
      description: Replay retained events with a larger seq before live ones.
      schema:
        type: integer
        minimum: 0
    CalibrationId:
      name: calibrationId
      in: path
      required: true
      schema:
        type: integer
        minimum: 1
    AccessToken:
      name: access_token
      in: query
      required: false
      description: The bearer token, for browsers that cannot set headers on a WebSocket.
      schema:
        type: string
  schemas:
    JobState:
      type: string
      enum: [queued, running, paused, succeeded, failed, cancelled, interrupted, awaiting-canvas]
    Job:
      type: object
      additionalProperties: false
      required: [id, state, stage, stage_index, stage_count, progress, created, updated, artifacts, last_seq, links]
      properties:
        id:
          type: string
          pattern: "^[0-9a-f]{32}$"
        state:
          $ref: "#/components/schemas/JobState"
        stage:
          type: string
          description: The current stage, or the last one that ran.
        stage_index:
          type: integer
          minimum: 0
        stage_count:
          type: integer
          minimum: 0
        progress:
          type: number
          minimum: 0
          maximum: 1
        eta_seconds:
          type: number
          minimum: 0
        created:
          type: string
          format: date-time
        updated:
          type: string
          format: date-time
        error:
          type: string
        alarm:
          type: string
          description: >-
            Present when the job ended without the arm's controller confirming the arm at rest
            ("the arm may still be moving: check the pendant …"): a person must check the arm.
            The job's state is then failed, never cancelled.
        nothing_painted:
          type: string
          description: >-
            Present when the job succeeded without putting any paint on the canvas, and why: a
            stage on the way was skipped ("stage 'background' was skipped: …") or the plan had no
            strokes. The job's manifest says the same ("painted": false, "nothing_painted").
        parent:
          type: string
          pattern: "^[0-9a-f]{32}$"
          description: >-
            The job this one reruns (POST /v1/jobs/{id}:rerun). Its manifest lists the stages
            taken from the parent as they were ("reused_from").
        requested_arm:
          type: string
          enum: [model, sim, ur, grbl]
          description: The kind of arm the job asked for (POST /v1/jobs `arm`); absent for any.
        requested_node:
          type: string
          minLength: 1
          description: The server the job asked for (POST /v1/jobs `node`); absent for any.
        node:
          type: string
          minLength: 1
          description: >-
            The server that runs the job, or ran it last (`easel serve --node`; servers sharing a
            PostgreSQL job store each take jobs from the one queue). Absent until a server takes
            the job from the queue.
        artifacts:
          type: array
          items:
            type: string
        last_seq:
          type: integer
          minimum: 0
        links:
          type: object
          additionalProperties: false
          required: [self, events, artifacts]
          properties:
            self:
              type: string
            events:
              type: string
            artifacts:
              type: string
    Capture:
      type: object
      additionalProperties: false
      required: [id, created, camera, background, width, height, skew_ms, images]
      properties:
        id:
          type: string
        created:
          type: string
          format: date-time
        camera:
          type: string
        background:
          type: boolean
        width:
          type: integer
        height:
          type: integer
        skew_ms:
          type: number
        images:
          type: object
          properties:
            left:
              type: string
            right:
              type: string
        links:
          type: object
    Event:
      description: |
        One frame of an event stream. `type` says which of the shapes below it has; every shape
        carries `seq` (strictly increasing per server), `job` (the job's id; a capture's events
        carry the capture's), `time` and `type`, and nothing that is not listed.
      oneOf:
        - $ref: "#/components/schemas/StageEvent"
        - $ref: "#/components/schemas/ProgressEvent"
        - $ref: "#/components/schemas/LogEvent"
        - $ref: "#/components/schemas/JobEvent"
        - $ref: "#/components/schemas/SnapshotEvent"
        - $ref: "#/components/schemas/ResyncEvent"
        - $ref: "#/components/schemas/ArmEvent"
        - $ref: "#/components/schemas/CanvasRequestedEvent"
        - $ref: "#/components/schemas/CanvasReceivedEvent"
        - $ref: "#/components/schemas/CaptureEvent"
      discriminator:
        propertyName: type
        mapping:
          stage: "#/components/schemas/StageEvent"
          progress: "#/components/schemas/ProgressEvent"
          log: "#/components/schemas/LogEvent"
          job: "#/components/schemas/JobEvent"
          snapshot: "#/components/schemas/SnapshotEvent"
          resync: "#/components/schemas/ResyncEvent"
          arm: "#/components/schemas/ArmEvent"
          canvas-requested: "#/components/schemas/CanvasRequestedEvent"
          canvas-received: "#/components/schemas/CanvasReceivedEvent"
          capture-started: "#/components/schemas/CaptureEvent"
          capture-done: "#/components/schemas/CaptureEvent"
          capture-failed: "#/components/schemas/CaptureEvent"
    EventHeader:
      type: object
      required: [seq, job, time, type]
      properties:
        seq:
          type: integer
          minimum: 0
        job:
          type: string
        time:
          type: string
          format: date-time
        type:
          type: string
    StageEvent:
      description: A stage started (`running`) or ended.
      allOf:
        - $ref: "#/components/schemas/EventHeader"
      required: [stage, index, count, status, ms, artifacts]
      properties:
        type:
          const: stage
        stage:
          type: string
        index:
          type: integer
          minimum: 0
        count:
          type: integer
          minimum: 0
        status:
          type: string
          enum: [running, succeeded, failed, skipped]
        ms:
          type: number
          minimum: 0
        artifacts:
          type: array
          items:
            type: string
        message:
          type: string
      unevaluatedProperties: false
    ProgressEvent:
      description: Progress within a stage.
      allOf:
        - $ref: "#/components/schemas/EventHeader"
      required: [stage, fraction, job_progress]
      properties:
        type:
          const: progress
        stage:
          type: string
        fraction:
          type: number
          minimum: 0
          maximum: 1
        job_progress:
          type: number
          minimum: 0
          maximum: 1
        message:
          type: string
      unevaluatedProperties: false
    LogEvent:
      allOf:
        - $ref: "#/components/schemas/EventHeader"
      required: [level, message]
      properties:
        type:
          const: log
        level:
          type: string
          enum: [debug, info, warning, error]
        message:
          type: string
      unevaluatedProperties: false
    JobEvent:
      description: The job's state changed.
      allOf:
        - $ref: "#/components/schemas/EventHeader"
      required: [state]
      properties:
        type:
          const: job
        state:
          $ref: "#/components/schemas/JobState"
        error:
          type: string
        alarm:
          type: string
          description: As Job.alarm.
        nothing_painted:
          type: string
          description: As Job.nothing_painted.
      unevaluatedProperties: false
    SnapshotEvent:
      description: A canvas snapshot; the next frame on the stream is its PNG, `bytes` long.
      allOf:
        - $ref: "#/components/schemas/EventHeader"
      required: [stage, bytes, width, height]
      properties:
        type:
          const: snapshot
        stage:
          type: string
        bytes:
          type: integer
          minimum: 1
        width:
          type: integer
          minimum: 1
        height:
          type: integer
          minimum: 1
      unevaluatedProperties: false
    ResyncEvent:
      description: Events before `oldest_seq` are gone; fetch the job to catch up.
      allOf:
        - $ref: "#/components/schemas/EventHeader"
      required: [oldest_seq, reason]
      properties:
        type:
          const: resync
        oldest_seq:
          type: integer
          minimum: 0
        reason:
          type: string
      unevaluatedProperties: false
    ArmEvent:
      description: The arm's state while a job paints (at most 10 a second).
      allOf:
        - $ref: "#/components/schemas/EventHeader"
      required: [state, stroke, strokes_done, strokes_total, joints, tool_mm, tool_rotation, force_n]
      properties:
        type:
          const: arm
        state:
          $ref: "#/components/schemas/DriverState"
        stroke:
          type: integer
          minimum: -1
          description: The stroke of the current round in progress; -1 during dips and washes.
        strokes_done:
          type: integer
          minimum: 0
          description: Strokes painted in this job so far, every round included.
        strokes_total:
          type: integer
          minimum: 0
          description: Strokes planned in the rounds started so far.
        joints:
          type: array
          description: Joint positions, rad.
          items:
            type: number
        tool_mm:
          $ref: "#/components/schemas/Vector3"
        tool_rotation:
          $ref: "#/components/schemas/Vector3"
        force_n:
          type: number
          minimum: 0
          description: Norm of the force at the tool, N.
      unevaluatedProperties: false
    CanvasRequestedEvent:
      description: The job waits for a photo of the canvas (POST /v1/jobs/{id}/canvas) for `round`.
      allOf:
        - $ref: "#/components/schemas/EventHeader"
      required: [round, message, timeout_s]
      properties:
        type:
          const: canvas-requested
        round:
          type: integer
          minimum: 0
        message:
          type: string
        timeout_s:
          type: number
          minimum: 0
      unevaluatedProperties: false
    CanvasReceivedEvent:
      description: A canvas photo for `round` was accepted and registered.
      allOf:
        - $ref: "#/components/schemas/EventHeader"
      required: [round, width, height, reprojection_rms_px]
      properties:
        type:
          const: canvas-received
        round:
          type: integer
          minimum: 0
        width:
          type: integer
          minimum: 1
        height:
          type: integer
          minimum: 1
        reprojection_rms_px:
          type: number
          minimum: 0
      unevaluatedProperties: false
    CaptureEvent:
      description: A capture (POST /v1/captures) started, was stored, or failed (`error`).
      allOf:
        - $ref: "#/components/schemas/EventHeader"
      required: [capture, camera, background]
      properties:
        type:
          enum: [capture-started, capture-done, capture-failed]
        capture:
          type: string
        camera:
          type: string
        background:
          type: boolean
        error:
          type: string
      unevaluatedProperties: false
    DriverState:
      type: string
      enum: [disconnected, idle, executing, paused, reconnecting, faulted]
    Vector3:
      type: array
      description: |
        `arm` events: `tool_mm` is the tool tip in the robot base frame (mm), `tool_rotation` its
        orientation as an axis-angle vector in the same frame (rad).
      items:
        type: number
      minItems: 3
      maxItems: 3
    Node:
      type: object
      additionalProperties: false
      required: [name, address, arm, heartbeat, self]
      properties:
        name:
          type: string
          minLength: 1
          description: "`easel serve --node`: unique among the live nodes."
        address:
          type: string
          description: host:port its API answers on.
        arm:
          type: string
          enum: ["", sim, ur, grbl]
          description: The kind of arm it paints with; empty for the 2D paint model.
        heartbeat:
          type: string
          format: date-time
        self:
          type: boolean
          description: The server that answered.
    Sample:
      type: object
      additionalProperties: false
      required: [name, inputs, description]
      properties:
        name:
          type: string
          pattern: "^[a-z0-9_-]{1,64}$"
        inputs:
          type: array
          description: The form fields the sample supplies.
          items:
            type: string
            enum: [left, right, background_left, background_right, calibration]
        description:
          type: string
    Robot:
      type: object
      additionalProperties: false
      required: [driver, connected, state, detail]
      properties:
        driver:
          type: [string, "null"]
        connected:
          type: boolean
        state:
          type: string
        detail:
          type: string
        driver_name:
          type: string
        senses_canvas:
          type: boolean
        stroke:
          type: integer
        control_program:
          description: |
            The program on the controller that moves the arm: its state (stopped, playing, pausing,
            paused, resuming, stopping, unknown), whether it guards itself with a watchdog on the
            driver's keep-alive, and the keep-alive's age in seconds (-1 when none is fed).
          type: object
          required: [state, watchdog_armed, keepalive_age_s]
          properties:
            state:
              type: string
            watchdog_armed:
              type: boolean
            keepalive_age_s:
              type: number
        arm:
          description: The newest `arm` event of any job (as it went out on the stream); null before the first.
          oneOf:
            - $ref: "#/components/schemas/Event"
            - type: "null"
        capabilities:
          type: object
        calibration:
          description: The latest calibration record of each kind (null when there is none).
          type: object
          properties:
            stereo:
              oneOf:
                - $ref: "#/components/schemas/Calibration"
                - type: "null"
            colour:
              oneOf:
                - $ref: "#/components/schemas/Calibration"
                - type: "null"
            canvas:
              oneOf:
                - $ref: "#/components/schemas/Calibration"
                - type: "null"
    Calibration:
      type: object
      additionalProperties: false
      required: [id, kind, created, summary, file_name, file_url]
      properties:
        id:
          type: integer
        kind:
          type: string
          enum: [stereo, colour, canvas]
        created:
          type: string
          format: date-time
        summary:
          type: object
          description: |
            stereo: rms_reprojection_px, pair_errors_px (per used pair, its worse view),
            pairs_dropped (left_<i> of pairs far above the median error, left out), problems
            (empty unless options.force stored an implausible one), epipolar_error_px,
            image_size, pairs_used, pairs_without_board, left_coverage / right_coverage (grid, views_per_cell,
            covered_fraction, missing), focal_px, baseline, board, square. colour: delta_e2000
            (before/after: mean, max), gamma, affine, chart_outline_px, image_size. canvas:
            marker_reprojection_rms_px, canvas_corners_px, image_to_canvas_mm, image_size, pose.
        file_name:
          type: string
        file_url:
          type: string
    Problem:
      type: object
      additionalProperties: false
      description: RFC 9457 problem details.
      required: [type, title, status]
      properties:
        type:
          type: string
          format: uri-reference
        title:
          type: string
        status:
          type: integer
          minimum: 400
          maximum: 599
        detail:
          type: string
        instance:
          type: string
          format: uri-reference
        errors:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [field, reason]
            properties:
              field:
                type: string
              reason:
                type: string
  responses:
    BadRequest:
      description: Malformed request (framing, multipart, query).
      content:
        application/problem+json:
          schema:
            $ref: "#/components/schemas/Problem"
    Unauthorized:
      description: A bearer token is required or wrong.
      headers:
        WWW-Authenticate:
          schema:
            type: string
      content:
        application/problem+json:
          schema:
            $ref: "#/components/schemas/Problem"
    Forbidden:
      description: >-
        The Origin does not match the Host: a page of another origin may neither open an event
        stream nor send a request that changes something (every POST).
      content:
        application/problem+json:
          schema:
            $ref: "#/components/schemas/Problem"
    NotFound:
      description: No such job or artifact.
      content:
        application/problem+json:
          schema:
            $ref: "#/components/schemas/Problem"
    Conflict:
      description: The job already finished, or the Idempotency-Key is still in flight.
      content:
        application/problem+json:
          schema:
            $ref: "#/components/schemas/Problem"
    TooLarge:
      description: The body is larger than the limit.
      content:
        application/problem+json:
          schema:
            $ref: "#/components/schemas/Problem"
    UnsupportedMediaType:
      description: Not multipart/form-data.
      content:
        application/problem+json:
          schema:
            $ref: "#/components/schemas/Problem"
    Unprocessable:
      description: A field is missing or invalid (`errors` names it).
      content:
        application/problem+json:
          schema:
            $ref: "#/components/schemas/Problem"
    UpgradeRequired:
      description: This is a WebSocket endpoint.
      content:
        application/problem+json:
          schema:
            $ref: "#/components/schemas/Problem"
    MethodNotAllowed:
      description: The resource does not support this method (see Allow).
      headers:
        Allow:
          schema:
            type: string
      content:
        application/problem+json:
          schema:
            $ref: "#/components/schemas/Problem"
    TooManyJobs:
      description: The queue is full.
      headers:
        Retry-After:
          schema:
            type: integer
      content:
        application/problem+json:
          schema:
            $ref: "#/components/schemas/Problem"
    Unavailable:
      description: >-
        The server is shutting down, this client holds its share of the connections, the server is
        busy, or (calibrations, captures) the resource the request needs is in use or absent;
        Retry-After says when to try again.
      headers:
        Retry-After:
          schema:
            type: integer
      content:
        application/problem+json:
          schema:
            $ref: "#/components/schemas/Problem"
