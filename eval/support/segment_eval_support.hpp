#pragma once
// Pieces of `easel eval segment`: trimap protocols made from ground truth, composites with known
// alpha, and the scores. Ground-truth masks use 0 background, 255 foreground, 128 "ignore".

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

namespace easel::cli::segeval {

/// Trimap from a binary mask (non-zero = foreground): sure foreground = the mask eroded by a disc
/// of `erode_radius`, sure background = outside the mask dilated by `dilate_radius`, unknown
/// between. The small, evaluation-only stand-in for the pipeline's trimap maker.
[[nodiscard]] cv::Mat trimap_from_mask(const cv::Mat& mask, int erode_radius, int dilate_radius);

/// The band protocol: erosion of the GT foreground (255) and dilation of GT foreground ∪ ignore
/// (≥ 128) by `radius`, so the ignore pixels are always inside the band.
[[nodiscard]] cv::Mat band_trimap(const cv::Mat& gt, int radius);

/// The box protocol: the tight box of the GT foreground (>= 128) widened by `margin` px on every
/// side, clipped to the image.
[[nodiscard]] cv::Rect gt_box(const cv::Mat& gt, int margin);

/// The scribble protocol: the morphological skeleton (Lantuéjoul) of the GT foreground (255)
/// eroded by a disc of `erosion`, and of the GT background (0) eroded likewise, each drawn `width`
/// px wide and kept inside its eroded region. Trimap values: 255 / 0 marked, 128 unmarked.
[[nodiscard]] cv::Mat gt_scribbles(const cv::Mat& gt, int erosion, int width = 3);

struct NoiseOptions {
  double jitter_px = 4.0;  ///< amplitude of the smooth boundary displacement
  int jitter_cell = 24;    ///< px between independent jitter values
  int spurious_blobs = 4;  ///< foreground blobs added near the object
  int holes = 3;           ///< background holes punched inside the object
  int trimap_radius = 10;  ///< erosion / dilation of the noisy mask
};
/// A rough mask like 3D background subtraction gives (GT with a jittered boundary, spurious blobs
/// and holes, fixed by `seed`), turned into a trimap by trimap_from_mask.
[[nodiscard]] cv::Mat noisy_trimap(const cv::Mat& gt, unsigned seed,
                                   const NoiseOptions& options = {});

struct Scores {
  double error_band = 0;   ///< misclassified / scored pixels inside the trimap's unknown region
  double error_all = 0;    ///< misclassified / scored pixels over the image
  double iou = 0;          ///< foreground intersection over union
  double boundary_f = 0;   ///< F-measure of boundary pixels matched within 2 px
  double thin_recall = 0;  ///< recall of GT foreground within 2 px of non-foreground
  int band_pixels = 0;
};
/// Scores `mask` (0/255) against `gt`; GT-128 pixels are ignored everywhere.
[[nodiscard]] Scores score_mask(const cv::Mat& mask, const cv::Mat& gt, const cv::Mat& trimap);

/// GT holes: background components of GT that do not touch the border and have at least `min_area`
/// pixels. Returns a 0/255 mask of hole pixels (empty mask if none).
[[nodiscard]] cv::Mat gt_holes(const cv::Mat& gt, int min_area = 50);

/// A known-alpha composite: alpha = the GT foreground (≥ 128) blurred by a Gaussian of
/// `feather_sigma`, composite = alpha · image + (1 − alpha) · background (resized to the image).
struct Composite {
  cv::Mat image;   ///< CV_8UC3
  cv::Mat alpha;   ///< CV_8UC1
  cv::Mat binary;  ///< CV_8UC1 0/255, the unfeathered mask
};
[[nodiscard]] Composite make_composite(const cv::Mat& image, const cv::Mat& gt,
                                       const cv::Mat& background, double feather_sigma);

struct AlphaScores {
  double sad = 0;  ///< Σ |α − α_gt| over the trimap's unknown region, α in [0, 1], in thousands
  double mse = 0;  ///< mean (α − α_gt)² there
};
[[nodiscard]] AlphaScores score_alpha(const cv::Mat& alpha, const cv::Mat& truth,
                                      const cv::Mat& trimap);

/// Fixed-erosion band (the GrabCut-style band CIFS is compared with): pixels within `width` px of
/// the cut line, inside the trimap's unknown region.
[[nodiscard]] cv::Mat fixed_band(const cv::Mat& mask, const cv::Mat& trimap, int width);

}  // namespace easel::cli::segeval
