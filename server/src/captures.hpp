#pragma once
// Stereo captures: POST /v1/captures takes a pair from the configured stereo camera
// (ServerOptions::stereo_camera, robot::make_stereo_camera URIs) and keeps it under
// <data_dir>/captures/<id>/ (left.png, right.png, capture.json), at most max_captures of them
// (the oldest goes first). A job is then submitted from a capture (POST /v1/jobs with the form
// field capture=<id>, and background_capture=<id> for the empty scene) instead of uploaded images.
//
// The camera is opened on the first capture and kept open (a device warms up once; a dir: camera
// goes on with its next files); a failed capture closes it, so the next one opens it again. One
// capture at a time: another request meanwhile is refused (409), never queued behind a device.

#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "easel/robot/stereo_camera.hpp"
#include "easel/server/options.hpp"
#include "event_hub.hpp"
#include "reply.hpp"
#include "samples.hpp"

namespace easel::server {

struct CaptureRecord {
  std::string id;
  std::string created;  ///< RFC 3339 UTC
  std::string camera;   ///< the URI it was taken with
  bool background = false;
  int width = 0;  ///< of each view
  int height = 0;
  double skew_ms = 0.0;  ///< between the two views' exposures
};
void to_json(nlohmann::json& j, const CaptureRecord& c);

class Captures {
 public:
  Captures(const ServerOptions& options, EventHub& hub);

  /// POST /v1/captures[?background=true]: 201 with the record and its image URLs; 409 (none
  /// configured, or one under way) or 503 (the device is absent, busy or delivers nothing) with
  /// the reason naming the device.
  [[nodiscard]] Reply take(const std::string& query);
  /// GET /v1/captures: newest first.
  [[nodiscard]] Reply list() const;
  /// GET /v1/captures/{id} and GET /v1/captures/{id}/{image}; `instance` is the request's path.
  [[nodiscard]] Reply record(const std::string& id, const std::string& instance) const;
  [[nodiscard]] Reply image(const std::string& id, const std::string& name,
                            const std::string& instance) const;
  /// The files a job submitted from capture `id` gets: left/right, or background_left/right when
  /// `as_background`. std::nullopt when there is no such capture.
  [[nodiscard]] std::optional<std::vector<SampleFile>> job_files(const std::string& id,
                                                                 bool as_background) const;

 private:
  [[nodiscard]] std::filesystem::path dir(const std::string& id) const;
  [[nodiscard]] std::vector<CaptureRecord> records() const;  // newest first
  /// The pair as PNGs, then the record (atomic writes), then the oldest beyond max_captures go.
  void store(const CaptureRecord& c, const cv::Mat& left, const cv::Mat& right);
  void prune();

  const ServerOptions& options_;
  EventHub& hub_;
  std::filesystem::path root_;
  std::mutex camera_mutex_;  // one capture at a time
  std::unique_ptr<robot::StereoCamera> camera_;
  mutable std::mutex store_mutex_;  // the captures directory
};

/// Capture ids are 32 lower-case hex digits, like job ids.
[[nodiscard]] bool is_capture_id(const std::string& s);

}  // namespace easel::server
