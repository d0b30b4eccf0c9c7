#pragma once
// A planned brush stroke in image pixels. Canvas millimetres come from the CanvasMapping at output
// time.

#include <opencv2/core.hpp>
#include <vector>

namespace easel::planning {

enum class StrokeKind {
  fill,     ///< fills a colour segment along the orientation field
  outline,  ///< follows the object boundary (the seed's "geometry edge")
};

struct Stroke {
  int colour = 0;        ///< palette index
  double radius_px = 0;  ///< footprint radius
  StrokeKind kind = StrokeKind::fill;
  std::vector<cv::Point2d> points;  ///< centre line, pixel centres at integers; one point = a dab
  int round = 0;                    ///< 0 = open-loop plan, k = k-th feedback round
  int gain_px = 0;                  ///< target pixels this stroke was planned to cover first
  /// What the stroke is worth, by which a budget keeps strokes: the ΔE76 its first-covered pixels
  /// had before it (summed; the error it removes by painting them right) when the planner was
  /// given an error image, else gain_px.
  double worth = 0.0;
};

[[nodiscard]] double path_length(const std::vector<cv::Point2d>& points);

}  // namespace easel::planning
