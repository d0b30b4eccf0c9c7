#pragma once
// Live events of jobs (WebSocket /v1/jobs/{id}/events and /v1/events). Each is one JSON text frame
// with a sequence number that strictly increases across the whole server; a client reconnects with
// ?since=<seq> and receives every stage, progress, log and job event after it. A snapshot event is
// followed immediately by one binary frame holding the PNG it describes; snapshots are latest-wins,
// so a slow client may see fewer of them (and their seqs are then absent). Arm events (the arm's
// state while a job paints with it, at most ten a second per job) are latest-wins per job too.

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

#include "easel/protocol/job.hpp"

namespace easel::protocol {

struct StageEventData {
  std::string stage;
  int index = 0;
  int count = 0;
  std::string status;  ///< running | succeeded | failed | skipped
  double ms = 0.0;
  std::vector<std::string> artifacts;
  std::string message;
};

struct ProgressEventData {
  std::string stage;
  double fraction = 0.0;  ///< of the stage, in [0, 1]
  double job_progress = 0.0;
  std::string message;
};

struct LogEventData {
  std::string level;  ///< debug | info | warning | error
  std::string message;
};

struct JobEventData {
  JobState state = JobState::queued;
  std::string error;
  std::string alarm;            ///< Job::alarm
  std::string nothing_painted;  ///< Job::nothing_painted
};

struct SnapshotEventData {
  std::string stage;
  std::uint64_t bytes = 0;  ///< size of the PNG in the binary frame that follows
  int width = 0;
  int height = 0;
};

/// The arm while the job paints with it.
struct ArmEventData {
  std::string state;  ///< the driver's state: disconnected, idle, executing, paused, reconnecting,
                      ///< faulted
  int stroke = -1;    ///< stroke of the current round in progress; −1 during dips and washes
  int strokes_done = 0;                   ///< strokes painted in this job so far (every round)
  int strokes_total = 0;                  ///< strokes planned in the rounds started so far
  std::vector<double> joints;             ///< joint positions, rad
  std::array<double, 3> tool_mm{};        ///< tool tip, robot base frame, mm
  std::array<double, 3> tool_rotation{};  ///< axis·angle, robot base frame, rad
  double force_n = 0.0;                   ///< norm of the force at the tool, N
};

/// A job waits for a photo of its canvas ("canvas-requested") after painting a round with an arm
/// that has no canvas camera; "canvas-received" when a posted photo was located and taken.
struct CanvasRequestedEventData {
  int round = 0;  ///< the feedback round the photo is for (1: after the open-loop plan)
  std::string message;
  double timeout_s = 0.0;  ///< after this long without a photo the feedback loop ends
};

struct CanvasReceivedEventData {
  int round = 0;
  int width = 0;  ///< of the photo
  int height = 0;
  double reprojection_rms_px = 0.0;  ///< of the 16 marker corners through the fitted homography
};

/// A capture from the stereo camera (server-wide: `job` is empty). type "capture-started",
/// "capture-done" or "capture-failed" by `phase`.
struct CaptureEventData {
  std::string phase;    ///< started | done | failed
  std::string capture;  ///< the capture's id (empty when it failed)
  std::string camera;   ///< the camera URI
  bool background = false;
  std::string error;  ///< why it failed
};

/// Sent once when a client asks to resume from a seq older than the server still holds.
struct ResyncEventData {
  std::uint64_t oldest_seq = 0;
  std::string reason;
};

using EventData = std::variant<StageEventData, ProgressEventData, LogEventData, JobEventData,
                               SnapshotEventData, ResyncEventData, ArmEventData,
                               CanvasRequestedEventData, CanvasReceivedEventData, CaptureEventData>;

struct Event {
  std::uint64_t seq = 0;
  std::string job;   ///< job id; empty for server-wide events
  std::string time;  ///< RFC 3339 UTC with milliseconds
  EventData data;
};

/// "stage", "progress", "log", "job", "snapshot", "resync", "arm", "canvas-requested",
/// "canvas-received", "capture-started", "capture-done" or "capture-failed".
[[nodiscard]] const char* event_type(const EventData& data);

/// Flat objects: {"seq", "job", "time", "type", ...fields of the data}.
void to_json(nlohmann::json& j, const Event& e);
/// Strict about "type" and the fields each type requires.
void from_json(const nlohmann::json& j, Event& e);

}  // namespace easel::protocol
