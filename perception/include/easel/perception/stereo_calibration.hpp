#pragma once
// Stereo calibration: the OpenCV FileStorage YAML that OpenCV's stereo calibration sample writes
// (M1 D1 M2 D2 R T R1 R2 P1 P2 Q) plus the image size it is valid for, rectification, and
// calibration from chessboard pairs.

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace easel::perception {

/// Camera matrices M1/M2 (3×3), distortion D1/D2 (1×N), right-from-left rotation R (3×3) and
/// translation T (3×1), and the rectification R1 R2 (3×3), P1 P2 (3×4), Q (4×4) of
/// cv::stereoRectify. All CV_64F.
struct StereoCalibration {
  cv::Size image_size;
  cv::Mat M1, D1, M2, D2, R, T, R1, R2, P1, P2, Q;

  /// Rectified focal length in pixels (P1(0,0)) and baseline (|T|, in the calibration's unit).
  [[nodiscard]] double rectified_focal_length() const;
  [[nodiscard]] double baseline() const;
};

/// Parses FileStorage text (YAML or XML). The image size is `image_width` + `image_height` or
/// `image_size: [w, h]`. M1 D1 M2 D2 R T are required; when any of R1 R2 P1 P2 Q is missing, all
/// five are recomputed with stereoRectify (alpha 0). Throws std::invalid_argument naming the
/// missing or malformed field.
[[nodiscard]] StereoCalibration parse_stereo_calibration(const std::string& text);
[[nodiscard]] StereoCalibration read_stereo_calibration(const std::filesystem::path& path);

/// YAML text with every field, readable by parse_stereo_calibration and by OpenCV's FileStorage.
[[nodiscard]] std::string format_stereo_calibration(const StereoCalibration& calibration);
void write_stereo_calibration(const std::filesystem::path& path,
                              const StereoCalibration& calibration);

/// Recomputes R1 R2 P1 P2 Q from the intrinsics and extrinsics (CALIB_ZERO_DISPARITY). alpha as in
/// stereoRectify: 0 keeps only valid pixels, 1 keeps every source pixel.
void compute_rectification(StereoCalibration& calibration, double alpha = 0.0);

/// Throws std::invalid_argument when `size` is not the calibration's image size (`what` names the
/// input).
void require_image_size(const StereoCalibration& calibration, const cv::Size& size,
                        const std::string& what);

struct RectificationMaps {
  cv::Size image_size;
  cv::Mat left_x, left_y, right_x, right_y;  ///< fixed-point maps for cv::remap
};

[[nodiscard]] RectificationMaps make_rectification_maps(const StereoCalibration& calibration);

/// Rectified left and right images (bilinear). Throws when a size differs from the maps' size.
struct RectifiedPair {
  cv::Mat left, right;
};
[[nodiscard]] RectifiedPair rectify_pair(const cv::Mat& left, const cv::Mat& right,
                                         const RectificationMaps& maps);

struct ChessboardOptions {
  cv::Size inner_corners{9, 6};  ///< corners per row and per column (not squares)
  double square_size = 0.025;  ///< edge of one square, in the unit the baseline should come out in
  double rectify_alpha = 0.0;  ///< see compute_rectification
  int min_pairs = 3;           ///< pairs in which both views show the whole board
  /// The rig is rigid, so every pair's two views, each solved alone, must place the right camera
  /// in the same pose from the left one. A pair whose pose departs from the median pair's by more
  /// than this share of the baseline, or by more than max_rig_rotation_deg, was not taken at one
  /// moment (or its board was misread): it is left out, when such pairs are at most a third and
  /// min_pairs remain. > 0.
  double max_rig_deviation = 0.25;
  double max_rig_rotation_deg = 5.0;  ///< > 0
};

/// Which parts of an image the board was seen in: calibration extrapolates badly into regions no
/// view covered (distortion above all), so a guided calibration tells the user where to hold the
/// board next. The image is cut into a grid (3×3 by default, named top-left … bottom-right).
struct BoardCoverage {
  cv::Size grid{3, 3};
  std::vector<int> views_per_cell;  ///< row-major, grid.area() entries
  [[nodiscard]] double covered_fraction() const;
  /// Names of the cells no view reached: "top-left", "top", "top-right", "left", "centre", ...
  /// (for other grids: "row R, column C", 1-based).
  [[nodiscard]] std::vector<std::string> missing() const;
};

/// Counts, for each cell, the views with at least one board corner in it.
[[nodiscard]] BoardCoverage board_coverage(const std::vector<std::vector<cv::Point2f>>& views,
                                           cv::Size image_size, cv::Size grid = {3, 3});

/// The board's inner corners (sub-pixel), or an empty vector when the whole board is not visible.
[[nodiscard]] std::vector<cv::Point2f> find_chessboard(const cv::Mat& image,
                                                       cv::Size inner_corners);

struct StereoCalibrationReport {
  StereoCalibration calibration;
  BoardCoverage left_coverage;          ///< of the used pairs' left views
  BoardCoverage right_coverage;         ///< of the used pairs' right views
  double rms_reprojection_error = 0.0;  ///< pixels, from stereoCalibrate over both views
  double rectified_epipolar_error =
      0.0;                          ///< mean |y_left − y_right| of the rectified corners, pixels
  std::vector<int> used_pairs;      ///< indices into the inputs
  std::vector<int> rejected_pairs;  ///< board not found in at least one view
  std::vector<double> pair_errors;  ///< per used pair: RMS reprojection error of its worse view, px
  std::vector<int> dropped_pairs;   ///< disagreed on the rig's pose (max_rig_deviation): left out
  /// Disagreed on the rig's pose but were too many to leave out: kept, and the calibration
  /// implausible (calibration_problems).
  std::vector<int> disagreeing_pairs;
};

/// Bounds beyond which a calibration is not worth writing. The defaults leave a good chessboard
/// calibration (an RMS well under 1 px, OpenCV's tutorials) room to spare.
struct CalibrationSanity {
  double max_rms_px = 2.0;
  double max_epipolar_px = 2.0;
  double min_focal_ratio = 0.25;  ///< focal length / image width: a horizontal view of 127°
  double max_focal_ratio = 20.0;  ///< a view of 2.9°
};

/// Each way `report` falls outside `sanity`, in words; empty when the calibration is plausible.
[[nodiscard]] std::vector<std::string> calibration_problems(const StereoCalibrationReport& report,
                                                            const CalibrationSanity& sanity = {});

/// Calibrates both cameras and their relative pose from chessboard views, pair i being (lefts[i],
/// rights[i]). Throws std::invalid_argument for mismatched counts or sizes, bad options, or fewer
/// than min_pairs usable pairs (listing the rejected ones).
[[nodiscard]] StereoCalibrationReport calibrate_stereo_from_chessboards(
    const std::vector<cv::Mat>& lefts, const std::vector<cv::Mat>& rights,
    const ChessboardOptions& options = {});

}  // namespace easel::perception
