#pragma once
// The paints the planner may use and the per-pixel colour labels it paints from (the colour stage's
// palette.json and labels.png).

#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>
#include <vector>

#include "easel/perception/colour_space.hpp"

namespace easel::planning {

struct PaletteColour {
  cv::Vec3b srgb;  ///< r, g, b
  perception::Lab lab;
};

using Palette = std::vector<PaletteColour>;

/// The label value of pixels outside the mask.
inline constexpr unsigned char kNoLabel = 255;

/// Reads {"colours": [{"srgb": [r,g,b], "lab": [L,a,b], ...}, ...], ...}; other fields are ignored.
/// Throws std::invalid_argument naming the offending entry.
[[nodiscard]] Palette palette_from_json(const nlohmann::json& j);

/// What the planner paints: labels (CV_8UC1, palette index per pixel, kNoLabel outside the mask),
/// the mask (CV_8UC1, nonzero = paint here) and the palette. Throws std::invalid_argument when the
/// sizes differ, the mask is empty, the palette is empty or larger than 255 colours, or a masked
/// pixel's label is not a palette index (the message gives the count and the first such pixel).
void validate_target(const cv::Mat& labels, const cv::Mat& mask, const Palette& palette);

/// The reduced target in Lab (CV_32FC3): the palette colour of each masked pixel, `paper`
/// elsewhere.
[[nodiscard]] cv::Mat target_lab(const cv::Mat& labels, const cv::Mat& mask, const Palette& palette,
                                 const perception::Lab& paper);

}  // namespace easel::planning
