#pragma once
// Reading and checking the user's input files (private to the pipeline).

#include <map>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "easel/pipeline/job.hpp"

namespace easel::pipeline::detail {

struct LoadedInputs {
  cv::Mat left, right;                        ///< 8-bit BGR
  cv::Mat background_left, background_right;  ///< empty when not given
  std::string calibration_yaml;               ///< empty when not given
  // Guidance (JobInputs::guidance), empty when not given.
  std::optional<cv::Rect> box;  ///< clipped to the image
  cv::Mat scribbles, trimap;    ///< CV_8UC1 trimap values (perception::read_marking)
  cv::Mat mask;                 ///< CV_8UC1 0 / 255
  nlohmann::json description;   ///< per input: path, bytes, fingerprint, size, conversion
  /// The uploaded bytes of the scene and empty-scene images that are PNGs needing no conversion:
  /// ingest stores them as they came instead of encoding the decoded image again.
  std::map<std::string, std::string> uploaded_png;
};

/// Throws InputError naming the input and the reason.
[[nodiscard]] LoadedInputs load_inputs(const JobInputs& inputs, const InputLimits& limits);

}  // namespace easel::pipeline::detail
