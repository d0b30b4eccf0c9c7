#pragma once
// Dense disparity for a rectified stereo pair (OpenCV StereoSGBM, or StereoBM as the fast
// baseline), as float pixels with an explicit validity mask, plus the encodings the pipeline stores
// and depth from Q.
//
// Inputs: two 8-bit images of the same size, both grey (CV_8UC1) or both BGR (CV_8UC3). 16-bit or
// other depths are refused (convert to 8 bits first; the pipeline's ingest already does), so that
// P1/P2 and pre-filter caps keep the meaning OpenCV documents for 8-bit data.

#include <opencv2/core.hpp>
#include <string>

namespace easel::perception {

enum class StereoMatcher {
  sgbm_3way,  ///< StereoSGBM MODE_SGBM_3WAY: fastest SGBM variant and multi-threaded (default)
  sgbm,       ///< StereoSGBM MODE_SGBM: single pass, 5 directions (the ALGORITHMS.md §2.4 table)
  sgbm_hh,    ///< StereoSGBM MODE_HH: full 8 directions, more memory
  bm,         ///< StereoBM on grey images: the fast block-matching baseline
};

/// Parses "sgbm_3way", "sgbm", "sgbm_hh" or "bm"; throws std::invalid_argument naming `field`.
[[nodiscard]] StereoMatcher parse_stereo_matcher(const std::string& text,
                                                 const std::string& field = "matcher");
[[nodiscard]] std::string to_string(StereoMatcher matcher);

struct DisparityOptions {
  StereoMatcher matcher = StereoMatcher::sgbm_3way;
  int min_disparity = 0;     ///< ≥ 0: the scene is in front of the cameras
  int num_disparities = 64;  ///< positive multiple of 16; the search range is [min, min + num)
  int block_size = 5;        ///< odd; SGBM ≥ 1, BM ≥ 5
  int p1 = 0;                ///< SGBM small-jump penalty; 0 = 8 · channels · block_size²
  int p2 = 0;                ///< SGBM large-jump penalty (> p1); 0 = 32 · channels · block_size²
  int uniqueness_ratio = 10;      ///< percent margin of the best cost over the second best
  int speckle_window_size = 100;  ///< speckle filter: largest blob (pixels) removed; 0 = off
  int speckle_range = 2;    ///< speckle filter: max disparity variation inside a blob (pixels)
  int disp12_max_diff = 1;  ///< left-right consistency tolerance (pixels); < 0 = off
  int pre_filter_cap = 63;  ///< x-Sobel pre-filter clipping, 1..63
};

/// Throws std::invalid_argument naming the first bad field.
void validate(const DisparityOptions& options);

/// Disparity of the left image: `disparity` is CV_32F in pixels (quarter-pixel steps of 1/16 px),
/// with kInvalidDisparity where `valid` (CV_8U, 0/255) is 0.
struct DisparityMap {
  static constexpr float kInvalidDisparity = -1.F;
  cv::Mat disparity;
  cv::Mat valid;
  [[nodiscard]] double invalid_fraction() const;
  [[nodiscard]] bool empty() const { return disparity.empty(); }
};

/// Throws std::invalid_argument for bad images (named "left"/"right") or options.
[[nodiscard]] DisparityMap compute_disparity(const cv::Mat& left, const cv::Mat& right,
                                             const DisparityOptions& options = {});

/// 16-bit PNG encoding: value = round(16 · d), 0 = invalid. A valid disparity below 1/32 px (a
/// point at infinity, which carries no depth) is stored as 0 and so reads back as invalid.
[[nodiscard]] cv::Mat encode_disparity_16u(const DisparityMap& map);
/// Inverse of encode_disparity_16u; throws std::invalid_argument unless CV_16UC1.
[[nodiscard]] DisparityMap decode_disparity_16u(const cv::Mat& encoded);

/// Colourised view (BGR, JET over [0, max_disparity], invalid pixels black). max_disparity ≤ 0 uses
/// the largest valid disparity.
[[nodiscard]] cv::Mat colourize_disparity(const DisparityMap& map, float max_disparity = 0.F);

/// Invalid pixels filled per row with the smaller (farther) of the nearest valid disparities to the
/// left and right — the background interpolation used by KITTI and ALGORITHMS.md §2.4 "bad1 fill".
/// Rows without any valid pixel stay invalid.
[[nodiscard]] DisparityMap fill_invalid_disparity(const DisparityMap& map);

/// 3D points (CV_32FC3, in the calibration's length unit, left rectified camera frame) from the 4×4
/// reprojection matrix Q of stereoRectify; invalid pixels are NaN. Throws unless Q is 4×4.
[[nodiscard]] cv::Mat points_from_disparity(const DisparityMap& map, const cv::Mat& Q);

}  // namespace easel::perception
