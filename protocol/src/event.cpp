#include "easel/protocol/event.hpp"

#include <stdexcept>

#include "json_integer.hpp"

namespace easel::protocol {
namespace {

struct TypeName {
  const char* operator()(const StageEventData&) const { return "stage"; }
  const char* operator()(const ProgressEventData&) const { return "progress"; }
  const char* operator()(const LogEventData&) const { return "log"; }
  const char* operator()(const JobEventData&) const { return "job"; }
  const char* operator()(const SnapshotEventData&) const { return "snapshot"; }
  const char* operator()(const ResyncEventData&) const { return "resync"; }
  const char* operator()(const ArmEventData&) const { return "arm"; }
  const char* operator()(const CanvasRequestedEventData&) const { return "canvas-requested"; }
  const char* operator()(const CanvasReceivedEventData&) const { return "canvas-received"; }
  const char* operator()(const CaptureEventData& d) const {
    if (d.phase == "started") return "capture-started";
    if (d.phase == "done") return "capture-done";
    return "capture-failed";
  }
};

struct Writer {
  nlohmann::json& j;
  void operator()(const StageEventData& d) const {
    j["stage"] = d.stage;
    j["index"] = d.index;
    j["count"] = d.count;
    j["status"] = d.status;
    j["ms"] = d.ms;
    j["artifacts"] = d.artifacts;
    if (!d.message.empty()) j["message"] = d.message;
  }
  void operator()(const ProgressEventData& d) const {
    j["stage"] = d.stage;
    j["fraction"] = d.fraction;
    j["job_progress"] = d.job_progress;
    if (!d.message.empty()) j["message"] = d.message;
  }
  void operator()(const LogEventData& d) const {
    j["level"] = d.level;
    j["message"] = d.message;
  }
  void operator()(const JobEventData& d) const {
    j["state"] = to_string(d.state);
    if (!d.error.empty()) j["error"] = d.error;
    if (!d.alarm.empty()) j["alarm"] = d.alarm;
    if (!d.nothing_painted.empty()) j["nothing_painted"] = d.nothing_painted;
  }
  void operator()(const SnapshotEventData& d) const {
    j["stage"] = d.stage;
    j["bytes"] = d.bytes;
    j["width"] = d.width;
    j["height"] = d.height;
  }
  void operator()(const ResyncEventData& d) const {
    j["oldest_seq"] = d.oldest_seq;
    j["reason"] = d.reason;
  }
  void operator()(const ArmEventData& d) const {
    j["state"] = d.state;
    j["stroke"] = d.stroke;
    j["strokes_done"] = d.strokes_done;
    j["strokes_total"] = d.strokes_total;
    j["joints"] = d.joints;
    j["tool_mm"] = d.tool_mm;
    j["tool_rotation"] = d.tool_rotation;
    j["force_n"] = d.force_n;
  }
  void operator()(const CanvasRequestedEventData& d) const {
    j["round"] = d.round;
    j["message"] = d.message;
    j["timeout_s"] = d.timeout_s;
  }
  void operator()(const CanvasReceivedEventData& d) const {
    j["round"] = d.round;
    j["width"] = d.width;
    j["height"] = d.height;
    j["reprojection_rms_px"] = d.reprojection_rms_px;
  }
  void operator()(const CaptureEventData& d) const {
    j["capture"] = d.capture;
    j["camera"] = d.camera;
    j["background"] = d.background;
    if (!d.error.empty()) j["error"] = d.error;
  }
};

std::array<double, 3> vector3_field(const nlohmann::json& j, const char* key) {
  const nlohmann::json& v = j.at(key);
  if (!v.is_array() || v.size() != 3) {
    throw nlohmann::json::type_error::create(
        302, std::string("field '") + key + "' must be an array of 3 numbers", &v);
  }
  return {v.at(0).get<double>(), v.at(1).get<double>(), v.at(2).get<double>()};
}

}  // namespace

const char* event_type(const EventData& data) {
  return std::visit(TypeName{}, data);
}

void to_json(nlohmann::json& j, const Event& e) {
  j = {{"seq", e.seq}, {"job", e.job}, {"time", e.time}, {"type", event_type(e.data)}};
  std::visit(Writer{j}, e.data);
}

void from_json(const nlohmann::json& j, Event& e) {
  e.seq = detail::integer_field<std::uint64_t>(j, "seq");
  e.job = j.at("job").get<std::string>();
  e.time = j.at("time").get<std::string>();
  const auto type = j.at("type").get<std::string>();
  if (type == "stage") {
    StageEventData d;
    d.stage = j.at("stage").get<std::string>();
    d.index = detail::integer_field<int>(j, "index");
    d.count = detail::integer_field<int>(j, "count");
    d.status = j.at("status").get<std::string>();
    d.ms = j.at("ms").get<double>();
    d.artifacts = j.at("artifacts").get<std::vector<std::string>>();
    d.message = j.value("message", std::string());
    e.data = d;
  } else if (type == "progress") {
    ProgressEventData d;
    d.stage = j.at("stage").get<std::string>();
    d.fraction = j.at("fraction").get<double>();
    d.job_progress = j.at("job_progress").get<double>();
    d.message = j.value("message", std::string());
    e.data = d;
  } else if (type == "log") {
    e.data = LogEventData{j.at("level").get<std::string>(), j.at("message").get<std::string>()};
  } else if (type == "job") {
    e.data = JobEventData{job_state_from_string(j.at("state").get<std::string>()),
                          j.value("error", std::string()), j.value("alarm", std::string()),
                          j.value("nothing_painted", std::string())};
  } else if (type == "snapshot") {
    e.data = SnapshotEventData{
        j.at("stage").get<std::string>(), detail::integer_field<std::uint64_t>(j, "bytes"),
        detail::integer_field<int>(j, "width"), detail::integer_field<int>(j, "height")};
  } else if (type == "resync") {
    e.data = ResyncEventData{detail::integer_field<std::uint64_t>(j, "oldest_seq"),
                             j.at("reason").get<std::string>()};
  } else if (type == "arm") {
    ArmEventData d;
    d.state = j.at("state").get<std::string>();
    d.stroke = detail::integer_field<int>(j, "stroke");
    d.strokes_done = detail::integer_field<int>(j, "strokes_done");
    d.strokes_total = detail::integer_field<int>(j, "strokes_total");
    d.joints = j.at("joints").get<std::vector<double>>();
    d.tool_mm = vector3_field(j, "tool_mm");
    d.tool_rotation = vector3_field(j, "tool_rotation");
    d.force_n = j.at("force_n").get<double>();
    e.data = d;
  } else if (type == "canvas-requested") {
    e.data = CanvasRequestedEventData{detail::integer_field<int>(j, "round"),
                                      j.at("message").get<std::string>(),
                                      j.at("timeout_s").get<double>()};
  } else if (type == "canvas-received") {
    e.data = CanvasReceivedEventData{
        detail::integer_field<int>(j, "round"), detail::integer_field<int>(j, "width"),
        detail::integer_field<int>(j, "height"), j.at("reprojection_rms_px").get<double>()};
  } else if (type == "capture-started" || type == "capture-done" || type == "capture-failed") {
    e.data = CaptureEventData{type.substr(8), j.at("capture").get<std::string>(),
                              j.at("camera").get<std::string>(), j.at("background").get<bool>(),
                              j.value("error", std::string())};
  } else {
    throw std::invalid_argument("type: unknown event type '" + type + "'");
  }
}

}  // namespace easel::protocol
