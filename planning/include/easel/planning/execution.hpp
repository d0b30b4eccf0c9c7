#pragma once
// Executing a paint schedule on the 2D canvas model, and scoring a canvas against the reduced
// target.

#include <opencv2/core.hpp>

#include "easel/planning/canvas.hpp"
#include "easel/planning/logistics.hpp"
#include "easel/planning/palette.hpp"

namespace easel::planning {

/// Applies the schedule's dips, washes and strokes in order. Throws std::invalid_argument when a
/// stroke or event names a colour outside the palette.
void execute(const PaintSchedule& schedule, const Palette& palette, Canvas& canvas);

struct CanvasScore {
  double mean_delta_e76 = 0;   ///< inside the mask, against the reduced target
  double covered_percent = 0;  ///< mask pixels with any paint
  double correct_percent = 0;  ///< mask pixels within the ΔE threshold
  double outside_percent = 0;  ///< painted pixels outside the mask, as % of the mask's area
  int uncovered_px = 0;        ///< mask pixels without paint
  int wrong_px = 0;            ///< mask pixels above the ΔE threshold (unpainted ones included)
};

/// `target_lab` from target_lab(). Throws std::invalid_argument for mismatched sizes or an empty
/// mask.
[[nodiscard]] CanvasScore score_canvas(const Canvas& canvas, const cv::Mat& target_lab,
                                       const cv::Mat& mask, double delta_e_threshold);

/// Mask pixels whose ΔE76 to the target exceeds the threshold (CV_8UC1, 255 = still wrong).
[[nodiscard]] cv::Mat wrong_pixels(const Canvas& canvas, const cv::Mat& target_lab,
                                   const cv::Mat& mask, double delta_e_threshold);

/// The same for a canvas known only by its colours (e.g. sensed by a camera): `canvas_lab`
/// CV_32FC3 and `painted` CV_8UC1 (255 = has paint), both of the mask's size.
[[nodiscard]] CanvasScore score_canvas(const cv::Mat& canvas_lab, const cv::Mat& painted,
                                       const cv::Mat& target_lab, const cv::Mat& mask,
                                       double delta_e_threshold);
[[nodiscard]] cv::Mat wrong_pixels(const cv::Mat& canvas_lab, const cv::Mat& target_lab,
                                   const cv::Mat& mask, double delta_e_threshold);

/// Each mask pixel's ΔE76 between `canvas_lab` and `target_lab` (CV_32FC1, 0 outside the mask):
/// the error a stroke removes by painting the pixel right (plan_strokes' `error`).
[[nodiscard]] cv::Mat delta_e76_image(const cv::Mat& canvas_lab, const cv::Mat& target_lab,
                                      const cv::Mat& mask);
/// The same for a canvas of one colour, e.g. the bare paper before round 0.
[[nodiscard]] cv::Mat delta_e76_image(const perception::Lab& canvas, const cv::Mat& target_lab,
                                      const cv::Mat& mask);

}  // namespace easel::planning
