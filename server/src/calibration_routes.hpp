#pragma once
// /v1/calibrations: running a calibration on uploaded images and keeping the result
// (CalibrationStore), and the latest of each kind for GET /v1/robot.
//
//   POST /v1/calibrations/stereo   multipart: "options" (JSON {"board": [cols, rows],
//                                  "square": size}) and chessboard pairs "left_<i>" / "right_<i>"
//   POST /v1/calibrations/colour   multipart: "image" (a photo of a ColorChecker Classic), optional
//                                  "options" (JSON {"affine": bool})
//   POST /v1/calibrations/canvas   multipart: "image" (a photo of the canvas with its four ArUco
//                                  markers), optional "options" (JSON {"camera": {"K": [9 numbers],
//                                  "distortion": [...]}}) for the pose
//   GET  /v1/calibrations          newest first: {"calibrations": [...]} (?limit=1..1000)
//   GET  /v1/calibrations/{id}     one record; /v1/calibrations/{id}/file the calibration file
//
// A calibration runs on the server's blocking pool (HttpSession: runs_long), not on an I/O thread
// (seconds for a stereo set), one at a time: a second one meanwhile is answered 503 with
// Retry-After.

#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "easel/server/calibration_store.hpp"
#include "easel/server/options.hpp"
#include "reply.hpp"

namespace easel::server {

using Request = boost::beast::http::request<boost::beast::http::string_body>;

struct CalibrationLimits {
  int max_stereo_pairs = 30;
  int max_image_side = 4096;
  std::int64_t max_image_pixels = 12'000'000;
};

/// A calibration record's id as a path names it (a positive integer), or nullopt.
[[nodiscard]] std::optional<std::int64_t> parse_calibration_id(std::string_view text);

class CalibrationRoutes {
 public:
  /// Opens the records in `data_dir`/easel.db. With an `arm`, its canvas photos are
  /// colour-corrected by the latest colour calibration: the stored one from the start, each new one
  /// from when it is posted.
  CalibrationRoutes(const std::filesystem::path& data_dir,
                    std::shared_ptr<pipeline::Arm> arm = nullptr, CalibrationLimits limits = {});

  // The routes' answers (the router's table names the paths); `instance` is the request's path.
  /// GET /v1/calibrations: newest first, ?limit=.
  [[nodiscard]] Reply list(const std::string& query, const std::string& instance) const;
  /// POST /v1/calibrations/{stereo,colour,canvas}: runs the calibration of `kind` and keeps it.
  [[nodiscard]] Reply calibrate(const Request& req, const std::string& kind,
                                const std::string& instance) const;
  /// GET /v1/calibrations/{id} and its /file.
  [[nodiscard]] Reply record(std::int64_t id, const std::string& instance) const;
  [[nodiscard]] Reply file(std::int64_t id, const std::string& instance) const;
  /// {"stereo": record or null, "colour": ..., "canvas": ...}: the latest of each kind.
  [[nodiscard]] nlohmann::json latest() const;

 private:
  CalibrationLimits limits_;
  std::shared_ptr<pipeline::Arm> arm_;
  std::unique_ptr<CalibrationStore> store_;
  mutable std::mutex running_;
};

}  // namespace easel::server
