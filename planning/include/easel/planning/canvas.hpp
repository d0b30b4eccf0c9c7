#pragma once
// A 2D paint model: the canvas the planner's strokes are executed on, and the digital twin the
// feedback loop looks at.
//
// The brush leaves an opaque round footprint: a pixel it covers takes the paint's colour exactly
// (no blending, as with acrylic or gouache). How much of the footprint it covers depends on the
// paint load, which falls linearly with the distance painted since the last dip: at or above
// `opaque_load` everything under the footprint is covered, below it only a fraction
// load/opaque_load of the pixels — those whose "tooth" (a fixed per-pixel texture of the canvas,
// deterministic from the seed) is low enough. So a long run after a dip leaves dry-brush gaps that
// an open-loop plan does not know about and feedback must find; painting over them again with a
// fresh load closes them.
//
// Independent of any physics engine: a simulator can drive `stamp` with its own, pressure-dependent
// footprint radius.

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "easel/perception/colour_space.hpp"

namespace easel::planning {

struct PaintModelOptions {
  double capacity_mm = 300.0;     ///< paint path one full load lasts until the brush is dry
  double opaque_load = 0.5;       ///< in (0, 1]: loads at or above this cover the whole footprint
  double stamp_spacing_px = 1.0;  ///< distance between footprints along a stroke, > 0
  std::uint32_t tooth_seed = 1;   ///< the canvas texture
  perception::Lab paper{100.F, 0.F, 0.F};
};

/// Throws std::invalid_argument naming the field.
void validate(const PaintModelOptions& options);

class Canvas {
 public:
  /// Throws std::invalid_argument for an empty size, a non-positive scale or bad options.
  Canvas(cv::Size size_px, double mm_per_px, const PaintModelOptions& options = {});

  /// A full load of `colour` (palette index, for the record) of Lab value `lab`.
  void dip(int colour, const perception::Lab& lab);
  /// Cleans the brush: no paint until the next dip.
  void wash();

  /// One footprint at the current load (does not use up paint).
  void stamp(cv::Point2d centre_px, double footprint_radius_px);
  /// One footprint of `paint` at paint load `load` (0..1), by the same coverage rule, for a
  /// simulator that tracks the brush's paint itself; the canvas's own brush is left as it is.
  void deposit(cv::Point2d centre_px, double footprint_radius_px, const perception::Lab& paint,
               double load);
  /// Drags the brush along the polyline, using up paint with the distance (in mm).
  void paint_stroke(const std::vector<cv::Point2d>& points_px, double footprint_radius_px);
  /// The same with a footprint radius per point (e.g. from pressure); sizes must match.
  void paint_stroke(const std::vector<cv::Point2d>& points_px, const std::vector<double>& radii_px);

  [[nodiscard]] double load() const;                                 ///< in [0, 1]
  [[nodiscard]] int loaded_colour() const { return colour_; }        ///< -1 when washed
  [[nodiscard]] const cv::Mat& lab() const { return lab_; }          ///< CV_32FC3
  [[nodiscard]] const cv::Mat& painted() const { return painted_; }  ///< CV_8UC1, 255 = has paint
  [[nodiscard]] cv::Mat to_bgr() const;
  [[nodiscard]] cv::Size size() const { return lab_.size(); }

 private:
  [[nodiscard]] double coverage() const { return coverage_at(load()); }
  [[nodiscard]] double coverage_at(double load) const;
  void cover(cv::Point2d centre_px, double radius_px, const perception::Lab& paint,
             double fraction);

  PaintModelOptions options_;
  double mm_per_px_ = 1.0;
  cv::Mat lab_;
  cv::Mat painted_;
  cv::Mat tooth_;  // CV_32F in [0, 1)
  int colour_ = -1;
  perception::Lab paint_;
  double used_mm_ = 0.0;
  bool loaded_ = false;
};

}  // namespace easel::planning
