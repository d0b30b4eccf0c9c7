#include "easel/perception/stereo_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

#include "filestorage_guard.hpp"
#include "image_checks.hpp"

namespace easel::perception {
namespace {

cv::Mat read_matrix(const cv::FileStorage& fs, const std::string& key, int rows, int cols,
                    bool required) {
  const cv::FileNode node = fs[key];
  if (node.empty()) {
    if (required) throw std::invalid_argument("calibration: field '" + key + "' is missing");
    return {};
  }
  // FileStorage allocates rows x cols before it reads the data, so a 1 KB file claiming a huge
  // matrix asks for gigabytes (found by fuzz/calibration_fuzz.cpp: 80 GB). No calibration matrix
  // is larger than 16 x 16.
  if (node.isMap() &&
      (static_cast<double>(node["rows"]) > 16 || static_cast<double>(node["cols"]) > 16 ||
       static_cast<double>(node["rows"]) < 0 || static_cast<double>(node["cols"]) < 0)) {
    throw std::invalid_argument("calibration: field '" + key +
                                "' claims more rows or columns than a calibration matrix has");
  }
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception& e) {
    throw std::invalid_argument("calibration: field '" + key + "' is not a matrix: " + e.err);
  }
  if (m.empty() || (rows > 0 && m.rows != rows) || (cols > 0 && m.cols != cols)) {
    throw std::invalid_argument("calibration: field '" + key + "' must be " + std::to_string(rows) +
                                "x" + std::to_string(cols) + " (got " + std::to_string(m.rows) +
                                "x" + std::to_string(m.cols) + ")");
  }
  m.convertTo(m, CV_64F);
  if (!cv::checkRange(m)) {
    throw std::invalid_argument("calibration: field '" + key + "' has non-finite values");
  }
  return m;
}

cv::Mat read_distortion(const cv::FileStorage& fs, const std::string& key) {
  cv::Mat d = read_matrix(fs, key, -1, -1, true);
  d = d.reshape(1, 1);
  const int n = d.cols;
  if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14) {
    throw std::invalid_argument("calibration: field '" + key +
                                "' must have 4, 5, 8, 12 or 14 coefficients (got " +
                                std::to_string(n) + ")");
  }
  return d;
}

cv::Size read_size(const cv::FileStorage& fs) {
  int w = 0;
  int h = 0;
  if (!fs["image_width"].empty() && !fs["image_height"].empty()) {
    fs["image_width"] >> w;
    fs["image_height"] >> h;
  } else if (fs["image_size"].isSeq() && fs["image_size"].size() == 2) {
    w = static_cast<int>(fs["image_size"][0]);
    h = static_cast<int>(fs["image_size"][1]);
  } else {
    throw std::invalid_argument(
        "calibration: the image size is missing (image_width and image_height, or image_size: [w, "
        "h])");
  }
  if (w <= 0 || h <= 0) {
    throw std::invalid_argument("calibration: image size must be positive (got " +
                                std::to_string(w) + "x" + std::to_string(h) + ")");
  }
  return {w, h};
}

// Corner positions of the board in its own plane, row by row as findChessboardCorners returns them.
std::vector<cv::Point3f> board_points(const ChessboardOptions& o) {
  std::vector<cv::Point3f> pts;
  for (int r = 0; r < o.inner_corners.height; ++r) {
    for (int c = 0; c < o.inner_corners.width; ++c) {
      pts.emplace_back(static_cast<float>(c * o.square_size), static_cast<float>(r * o.square_size),
                       0.F);
    }
  }
  return pts;
}

bool find_corners(const cv::Mat& image, const cv::Size& pattern,
                  std::vector<cv::Point2f>& corners) {
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = image;
  }
  if (!cv::findChessboardCorners(grey, pattern, corners,
                                 cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
    return false;
  }
  cv::cornerSubPix(grey, corners, {5, 5}, {-1, -1},
                   {cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-3});
  return true;
}

}  // namespace

double BoardCoverage::covered_fraction() const {
  if (views_per_cell.empty()) return 0.0;
  const auto covered =
      std::count_if(views_per_cell.begin(), views_per_cell.end(), [](int n) { return n > 0; });
  return static_cast<double>(covered) / static_cast<double>(views_per_cell.size());
}

std::vector<std::string> BoardCoverage::missing() const {
  static const char* const names3x3[] = {"top-left",    "top",    "top-right",
                                         "left",        "centre", "right",
                                         "bottom-left", "bottom", "bottom-right"};
  std::vector<std::string> out;
  for (std::size_t i = 0; i < views_per_cell.size(); ++i) {
    if (views_per_cell[i] > 0) continue;
    if (grid == cv::Size(3, 3)) {
      out.emplace_back(names3x3[i]);
    } else {
      const int w = std::max(grid.width, 1);
      out.push_back("row " + std::to_string(static_cast<int>(i) / w + 1) + ", column " +
                    std::to_string(static_cast<int>(i) % w + 1));
    }
  }
  return out;
}

BoardCoverage board_coverage(const std::vector<std::vector<cv::Point2f>>& views,
                             cv::Size image_size, cv::Size grid) {
  if (grid.width < 1 || grid.height < 1)
    throw std::invalid_argument("coverage grid: needs at least 1x1 cells");
  if (image_size.width < 1 || image_size.height < 1)
    throw std::invalid_argument("coverage: image size is empty");
  BoardCoverage coverage;
  coverage.grid = grid;
  coverage.views_per_cell.assign(static_cast<std::size_t>(grid.area()), 0);
  std::vector<char> seen(coverage.views_per_cell.size());
  for (const auto& corners : views) {
    std::fill(seen.begin(), seen.end(), 0);
    for (const auto& p : corners) {
      const int col =
          std::clamp(static_cast<int>(p.x * grid.width / image_size.width), 0, grid.width - 1);
      const int row =
          std::clamp(static_cast<int>(p.y * grid.height / image_size.height), 0, grid.height - 1);
      seen[static_cast<std::size_t>(row * grid.width + col)] = 1;
    }
    for (std::size_t i = 0; i < seen.size(); ++i)
      coverage.views_per_cell[i] += seen[i];
  }
  return coverage;
}

std::vector<cv::Point2f> find_chessboard(const cv::Mat& image, cv::Size inner_corners) {
  if (image.empty()) throw std::invalid_argument("chessboard: the image is empty");
  std::vector<cv::Point2f> corners;
  if (!find_corners(image, inner_corners, corners)) corners.clear();
  return corners;
}

double StereoCalibration::rectified_focal_length() const {
  return P1.empty() ? 0.0 : P1.at<double>(0, 0);
}

double StereoCalibration::baseline() const {
  return T.empty() ? 0.0 : cv::norm(T);
}

void compute_rectification(StereoCalibration& c, double alpha) {
  cv::stereoRectify(c.M1, c.D1, c.M2, c.D2, c.image_size, c.R, c.T, c.R1, c.R2, c.P1, c.P2, c.Q,
                    cv::CALIB_ZERO_DISPARITY, alpha, c.image_size);
}

namespace {
StereoCalibration read_calibration(const cv::FileStorage& fs);
}  // namespace

StereoCalibration parse_stereo_calibration(const std::string& text) {
  // Before OpenCV parses anything: its parsers hang or overflow the stack on some inputs.
  detail::check_filestorage_text(text);
  cv::FileStorage fs;
  try {
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  } catch (const cv::Exception& e) {
    // e.err: OpenCV's reason without its version, source file and line (what() has them all).
    throw std::invalid_argument("calibration: cannot parse: " + e.err);
  } catch (const std::length_error& e) {
    // FileStorage sizes a string from the input (found by fuzz/calibration_fuzz.cpp).
    throw std::invalid_argument(std::string("calibration: cannot parse: ") + e.what());
  }
  if (!fs.isOpened()) throw std::invalid_argument("calibration: not an OpenCV FileStorage file");
  // FileNode lookups assert (cv::Exception) on a top level that is not a map (found by
  // fuzz/calibration_fuzz.cpp); other shape errors inside OpenCV are reported the same way below.
  if (!fs.root().isMap()) throw std::invalid_argument("calibration: the top level must be a map");
  try {
    return read_calibration(fs);
  } catch (const cv::Exception& e) {
    throw std::invalid_argument("calibration: malformed field: " + e.err);
  } catch (const std::length_error& e) {
    throw std::invalid_argument(std::string("calibration: malformed field: ") + e.what());
  }
}

namespace {
StereoCalibration read_calibration(const cv::FileStorage& fs) {
  StereoCalibration c;
  c.image_size = read_size(fs);
  c.M1 = read_matrix(fs, "M1", 3, 3, true);
  c.D1 = read_distortion(fs, "D1");
  c.M2 = read_matrix(fs, "M2", 3, 3, true);
  c.D2 = read_distortion(fs, "D2");
  c.R = read_matrix(fs, "R", 3, 3, true);
  c.T = read_matrix(fs, "T", -1, -1, true);
  // Checked before reshaping: reshape throws cv::Exception for a count not divisible by 3 (found
  // by fuzz/calibration_fuzz.cpp).
  if (c.T.total() * static_cast<std::size_t>(c.T.channels()) != 3) {
    throw std::invalid_argument("calibration: field 'T' must have 3 elements");
  }
  c.T = c.T.reshape(1, 3);
  if (c.baseline() <= 0.0)
    throw std::invalid_argument("calibration: field 'T' is zero (no baseline)");
  c.R1 = read_matrix(fs, "R1", 3, 3, false);
  c.R2 = read_matrix(fs, "R2", 3, 3, false);
  c.P1 = read_matrix(fs, "P1", 3, 4, false);
  c.P2 = read_matrix(fs, "P2", 3, 4, false);
  c.Q = read_matrix(fs, "Q", 4, 4, false);
  if (c.R1.empty() || c.R2.empty() || c.P1.empty() || c.P2.empty() || c.Q.empty()) {
    compute_rectification(c);
  }
  return c;
}
}  // namespace

StereoCalibration read_stereo_calibration(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("calibration: cannot open " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return parse_stereo_calibration(text.str());
}

std::string format_stereo_calibration(const StereoCalibration& c) {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "image_width" << c.image_size.width << "image_height" << c.image_size.height;
  fs << "M1" << c.M1 << "D1" << c.D1 << "M2" << c.M2 << "D2" << c.D2 << "R" << c.R << "T" << c.T;
  fs << "R1" << c.R1 << "R2" << c.R2 << "P1" << c.P1 << "P2" << c.P2 << "Q" << c.Q;
  return fs.releaseAndGetString();
}

void write_stereo_calibration(const std::filesystem::path& path, const StereoCalibration& c) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << format_stereo_calibration(c);
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

void require_image_size(const StereoCalibration& c, const cv::Size& size, const std::string& what) {
  if (size != c.image_size) {
    throw std::invalid_argument(what + ": size " + detail::size_text(size) +
                                " differs from the calibration's image size " +
                                detail::size_text(c.image_size));
  }
}

RectificationMaps make_rectification_maps(const StereoCalibration& c) {
  RectificationMaps maps;
  maps.image_size = c.image_size;
  cv::initUndistortRectifyMap(c.M1, c.D1, c.R1, c.P1, c.image_size, CV_16SC2, maps.left_x,
                              maps.left_y);
  cv::initUndistortRectifyMap(c.M2, c.D2, c.R2, c.P2, c.image_size, CV_16SC2, maps.right_x,
                              maps.right_y);
  return maps;
}

RectifiedPair rectify_pair(const cv::Mat& left, const cv::Mat& right,
                           const RectificationMaps& maps) {
  detail::require_stereo_pair(left, right, "left", "right");
  if (left.size() != maps.image_size) {
    throw std::invalid_argument("left: size " + detail::size_text(left.size()) +
                                " differs from the calibration's image size " +
                                detail::size_text(maps.image_size));
  }
  RectifiedPair out;
  cv::remap(left, out.left, maps.left_x, maps.left_y, cv::INTER_LINEAR);
  cv::remap(right, out.right, maps.right_x, maps.right_y, cv::INTER_LINEAR);
  return out;
}

namespace {

// Mean |y_left - y_right| of the corners once rectified.
double rectified_epipolar_error(const std::vector<std::vector<cv::Point2f>>& left_corners,
                                const std::vector<std::vector<cv::Point2f>>& right_corners,
                                const StereoCalibration& c) {
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < left_corners.size(); ++i) {
    std::vector<cv::Point2f> l, r;
    cv::undistortPoints(left_corners[i], l, c.M1, c.D1, c.R1, c.P1);
    cv::undistortPoints(right_corners[i], r, c.M2, c.D2, c.R2, c.P2);
    for (std::size_t k = 0; k < l.size(); ++k)
      sum += std::abs(l[k].y - r[k].y);
    count += l.size();
  }
  return count > 0 ? sum / static_cast<double>(count) : 0.0;
}

// Each pair's rig pose (right camera from left) from the two cameras' own views of the board.
struct RigPose {
  cv::Mat R;  // 3x3
  cv::Mat T;  // 3x1
};

RigPose rig_pose(const cv::Mat& rvec_left, const cv::Mat& tvec_left, const cv::Mat& rvec_right,
                 const cv::Mat& tvec_right) {
  cv::Mat rl, rr;
  cv::Rodrigues(rvec_left, rl);
  cv::Rodrigues(rvec_right, rr);
  RigPose p;
  p.R = rr * rl.t();
  p.T = tvec_right.reshape(1, 3) - p.R * tvec_left.reshape(1, 3);
  return p;
}

double median_of(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// The rig is rigid: every pair must see the same rig pose. A pair whose pose departs from the
// median pair's by more than max_rig_deviation of the baseline, or by more than
// max_rig_rotation_deg, is one whose views were not taken together (or whose board was misread).
std::vector<bool> rig_pose_outliers(const std::vector<RigPose>& poses,
                                    const ChessboardOptions& options) {
  std::vector<bool> out(poses.size(), false);
  if (poses.size() < 3) return out;
  cv::Mat t_median(3, 1, CV_64F);
  cv::Mat r_median(3, 1, CV_64F);
  std::vector<cv::Mat> rvecs(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i)
    cv::Rodrigues(poses[i].R, rvecs[i]);
  for (int k = 0; k < 3; ++k) {
    std::vector<double> t, r;
    for (std::size_t i = 0; i < poses.size(); ++i) {
      t.push_back(poses[i].T.at<double>(k));
      r.push_back(rvecs[i].at<double>(k));
    }
    t_median.at<double>(k) = median_of(t);
    r_median.at<double>(k) = median_of(r);
  }
  cv::Mat median_rotation;
  cv::Rodrigues(r_median, median_rotation);
  const double baseline = cv::norm(t_median);
  const double max_angle = options.max_rig_rotation_deg * CV_PI / 180.0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    cv::Mat delta;
    cv::Rodrigues(poses[i].R * median_rotation.t(), delta);
    out[i] = cv::norm(poses[i].T - t_median) > options.max_rig_deviation * baseline ||
             cv::norm(delta) > max_angle;
  }
  return out;
}

// The stereo solve: both cameras alone first (a joint solve from scratch converges poorly when
// the views are few), pairs that disagree on the rig's pose left out when they are a minority,
// then the joint refinement. Fills the calibration, its errors and the coverage; used_pairs must
// name the pairs in the order of the corners, and names the pairs kept on return.
void solve_stereo(std::vector<std::vector<cv::Point2f>> left_corners,
                  std::vector<std::vector<cv::Point2f>> right_corners, cv::Size size,
                  const ChessboardOptions& options, StereoCalibrationReport& report) {
  std::vector<std::vector<cv::Point3f>> object(left_corners.size(), board_points(options));
  StereoCalibration& c = report.calibration;
  c.image_size = size;
  std::vector<cv::Mat> rl, tl, rr, tr;
  const int mono_flags = cv::CALIB_FIX_K3;
  cv::calibrateCamera(object, left_corners, size, c.M1, c.D1, rl, tl, mono_flags);
  cv::calibrateCamera(object, right_corners, size, c.M2, c.D2, rr, tr, mono_flags);
  std::vector<RigPose> poses;
  for (std::size_t i = 0; i < rl.size(); ++i)
    poses.push_back(rig_pose(rl[i], tl[i], rr[i], tr[i]));
  const std::vector<bool> outlier = rig_pose_outliers(poses, options);
  const auto outliers = static_cast<std::size_t>(std::count(outlier.begin(), outlier.end(), true));
  // A majority that disagrees says nothing about which pairs are right: keep all, and let
  // calibration_problems name the disagreement.
  const bool drop = outliers > 0 && 3 * outliers <= outlier.size() &&
                    static_cast<int>(outlier.size() - outliers) >= options.min_pairs;
  std::vector<int> kept;
  for (std::size_t i = 0, k = 0; i < outlier.size(); ++i) {
    if (outlier[i]) {
      (drop ? report.dropped_pairs : report.disagreeing_pairs).push_back(report.used_pairs[i]);
      if (drop) continue;
    }
    kept.push_back(report.used_pairs[i]);
    if (k != i) {
      left_corners[k] = std::move(left_corners[i]);
      right_corners[k] = std::move(right_corners[i]);
    }
    ++k;
  }
  left_corners.resize(kept.size());
  right_corners.resize(kept.size());
  object.resize(kept.size());
  report.used_pairs = std::move(kept);

  cv::Mat E, F, per_view;
  report.rms_reprojection_error =
      cv::stereoCalibrate(object, left_corners, right_corners, c.M1, c.D1, c.M2, c.D2, size, c.R,
                          c.T, E, F, per_view, cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_FIX_K3,
                          {cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-6});
  c.T = c.T.reshape(1, 3);
  report.pair_errors.clear();
  for (int i = 0; i < per_view.rows; ++i)
    report.pair_errors.push_back(std::max(per_view.at<double>(i, 0), per_view.at<double>(i, 1)));
  compute_rectification(c, options.rectify_alpha);
  report.left_coverage = board_coverage(left_corners, size);
  report.right_coverage = board_coverage(right_corners, size);
  report.rectified_epipolar_error = rectified_epipolar_error(left_corners, right_corners, c);
}

}  // namespace

StereoCalibrationReport calibrate_stereo_from_chessboards(const std::vector<cv::Mat>& lefts,
                                                          const std::vector<cv::Mat>& rights,
                                                          const ChessboardOptions& options) {
  if (options.inner_corners.width < 2 || options.inner_corners.height < 2) {
    throw std::invalid_argument("board: needs at least 2x2 inner corners");
  }
  if (!(options.square_size > 0.0)) throw std::invalid_argument("square: size must be > 0");
  if (options.min_pairs < 1) throw std::invalid_argument("min_pairs: must be >= 1");
  if (!(options.max_rig_deviation > 0.0) || !(options.max_rig_rotation_deg > 0.0)) {
    throw std::invalid_argument("max_rig_deviation, max_rig_rotation_deg: must be > 0");
  }
  if (lefts.size() != rights.size()) {
    throw std::invalid_argument("right: " + std::to_string(rights.size()) + " images but " +
                                std::to_string(lefts.size()) + " left images");
  }
  if (lefts.empty()) throw std::invalid_argument("left: no images given");
  const cv::Size size = lefts.front().size();
  StereoCalibrationReport report;
  std::vector<std::vector<cv::Point2f>> left_corners, right_corners;
  for (std::size_t i = 0; i < lefts.size(); ++i) {
    std::string n =
        "[";  // appended piecewise: GCC 12 warns falsely on "[" + to_string(i) (-Wrestrict)
    n.append(std::to_string(i)).append("]");
    detail::require_stereo_pair(lefts[i], rights[i], "left" + n, "right" + n);
    if (lefts[i].size() != size) {
      throw std::invalid_argument("left" + n + ": size " + detail::size_text(lefts[i].size()) +
                                  " differs from left[0]'s " + detail::size_text(size));
    }
    std::vector<cv::Point2f> l, r;
    if (find_corners(lefts[i], options.inner_corners, l) &&
        find_corners(rights[i], options.inner_corners, r)) {
      left_corners.push_back(std::move(l));
      right_corners.push_back(std::move(r));
      report.used_pairs.push_back(static_cast<int>(i));
    } else {
      report.rejected_pairs.push_back(static_cast<int>(i));
    }
  }
  if (static_cast<int>(report.used_pairs.size()) < options.min_pairs) {
    std::string rejected;
    for (const int i : report.rejected_pairs) {
      if (!rejected.empty()) rejected.append(", ");
      rejected.append(std::to_string(i));
    }
    throw std::invalid_argument(
        "board: found the whole " + std::to_string(options.inner_corners.width) + "x" +
        std::to_string(options.inner_corners.height) + " board in both views of only " +
        std::to_string(report.used_pairs.size()) + " pairs (need " +
        std::to_string(options.min_pairs) + "; rejected pairs: " + rejected + ")");
  }
  solve_stereo(std::move(left_corners), std::move(right_corners), size, options, report);
  return report;
}

std::vector<std::string> calibration_problems(const StereoCalibrationReport& report,
                                              const CalibrationSanity& sanity) {
  std::vector<std::string> problems;
  const auto px = [](double v) {
    std::ostringstream o;
    o.precision(3);
    o << v << " px";
    return o.str();
  };
  if (!(report.rms_reprojection_error <= sanity.max_rms_px)) {
    problems.push_back("the RMS reprojection error is " + px(report.rms_reprojection_error) +
                       ", above " + px(sanity.max_rms_px) +
                       ": the boards do not fit one camera model (pairs taken at different "
                       "moments, left and right images mismatched, a wrong --board)");
  }
  if (!(report.rectified_epipolar_error <= sanity.max_epipolar_px)) {
    problems.push_back("the rectified epipolar error is " + px(report.rectified_epipolar_error) +
                       ", above " + px(sanity.max_epipolar_px) +
                       ": rectified rows of the two cameras do not line up");
  }
  if (!report.disagreeing_pairs.empty()) {
    problems.push_back(std::to_string(report.disagreeing_pairs.size()) + " of " +
                       std::to_string(report.used_pairs.size()) +
                       " pairs disagree on where the right camera is from the left one: too many "
                       "to leave out (are the left and right images of each pair taken together "
                       "and listed in the same order?)");
  }
  const auto& c = report.calibration;
  const double width = c.image_size.width;
  for (const auto& [name, m] : {std::pair{"left", &c.M1}, std::pair{"right", &c.M2}}) {
    const double f = m->empty() ? 0.0 : m->at<double>(0, 0);
    if (!(f >= sanity.min_focal_ratio * width && f <= sanity.max_focal_ratio * width)) {
      problems.push_back(std::string("the ") + name + " focal length is " + px(f) + ", outside " +
                         px(sanity.min_focal_ratio * width) + " .. " +
                         px(sanity.max_focal_ratio * width) + " for images " +
                         std::to_string(c.image_size.width) + " wide");
    }
  }
  return problems;
}

}  // namespace easel::perception
