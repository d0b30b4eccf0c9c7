#pragma once
// Reading the artifacts the orientation, plan and paint stages share: mask.png (0/255), labels.png
// (palette index per pixel, 255 outside the mask) and palette.json (only "colours"[i].srgb / .lab
// are read). Private to the pipeline's stages.

#include <opencv2/core.hpp>

#include "easel/pipeline/job_directory.hpp"
#include "easel/planning/palette.hpp"

namespace easel::pipeline::stages::detail {

/// mask.png as CV_8UC1 (any nonzero = foreground). Throws std::invalid_argument naming the
/// artifact.
[[nodiscard]] cv::Mat read_mask(const JobDirectory& dir);

struct PaintTarget {
  cv::Mat mask;
  cv::Mat labels;
  planning::Palette palette;
};

/// mask.png, labels.png and palette.json, checked against each other (planning::validate_target).
[[nodiscard]] PaintTarget read_paint_target(const JobDirectory& dir);

/// Whether all of `names` exist; otherwise `reason` names the first missing one.
[[nodiscard]] bool has_all(const JobDirectory& dir, std::initializer_list<const char*> names,
                           std::string& reason);

}  // namespace easel::pipeline::stages::detail
