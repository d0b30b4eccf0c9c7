#include "easel/perception/disparity.hpp"

#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "image_checks.hpp"

namespace easel::perception {
namespace {

constexpr int kDispScale = 16;  // OpenCV's fixed-point disparities carry 4 fractional bits

void require(bool ok, const std::string& field, const std::string& expectation, int got) {
  if (!ok) {
    throw std::invalid_argument("disparity option '" + field + "' must be " + expectation +
                                " (got " + std::to_string(got) + ")");
  }
}

cv::Ptr<cv::StereoMatcher> make_matcher(const DisparityOptions& o, int channels) {
  if (o.matcher == StereoMatcher::bm) {
    auto bm = cv::StereoBM::create(o.num_disparities, o.block_size);
    bm->setMinDisparity(o.min_disparity);
    bm->setUniquenessRatio(o.uniqueness_ratio);
    bm->setSpeckleWindowSize(o.speckle_window_size);
    bm->setSpeckleRange(o.speckle_range);
    bm->setDisp12MaxDiff(o.disp12_max_diff);
    bm->setPreFilterCap(o.pre_filter_cap);
    return bm;
  }
  const int area = o.block_size * o.block_size;
  const int p1 = o.p1 > 0 ? o.p1 : 8 * channels * area;
  const int p2 = o.p2 > 0 ? o.p2 : 32 * channels * area;
  if (p2 <= p1) {
    throw std::invalid_argument("disparity option 'p2' must be larger than p1 (" +
                                std::to_string(p2) + " <= " + std::to_string(p1) + ")");
  }
  int mode = cv::StereoSGBM::MODE_SGBM_3WAY;
  if (o.matcher == StereoMatcher::sgbm) mode = cv::StereoSGBM::MODE_SGBM;
  if (o.matcher == StereoMatcher::sgbm_hh) mode = cv::StereoSGBM::MODE_HH;
  return cv::StereoSGBM::create(o.min_disparity, o.num_disparities, o.block_size, p1, p2,
                                o.disp12_max_diff, o.pre_filter_cap, o.uniqueness_ratio,
                                o.speckle_window_size, o.speckle_range, mode);
}

}  // namespace

StereoMatcher parse_stereo_matcher(const std::string& text, const std::string& field) {
  if (text == "sgbm_3way") return StereoMatcher::sgbm_3way;
  if (text == "sgbm") return StereoMatcher::sgbm;
  if (text == "sgbm_hh") return StereoMatcher::sgbm_hh;
  if (text == "bm") return StereoMatcher::bm;
  throw std::invalid_argument(
      "'" + field + "' must be one of sgbm_3way, sgbm, sgbm_hh, bm (got \"" + text + "\")");
}

std::string to_string(StereoMatcher matcher) {
  switch (matcher) {
    case StereoMatcher::sgbm_3way:
      return "sgbm_3way";
    case StereoMatcher::sgbm:
      return "sgbm";
    case StereoMatcher::sgbm_hh:
      return "sgbm_hh";
    case StereoMatcher::bm:
      return "bm";
  }
  return "unknown";
}

void validate(const DisparityOptions& o) {
  require(o.min_disparity >= 0, "min_disparity", ">= 0", o.min_disparity);
  require(o.num_disparities > 0 && o.num_disparities % 16 == 0, "num_disparities",
          "a positive multiple of 16", o.num_disparities);
  const int min_block = o.matcher == StereoMatcher::bm ? 5 : 1;
  require(o.block_size >= min_block && o.block_size % 2 == 1 && o.block_size <= 255, "block_size",
          "odd and in [" + std::to_string(min_block) + ", 255]", o.block_size);
  require(o.p1 >= 0, "p1", ">= 0 (0 = automatic)", o.p1);
  require(o.p2 >= 0, "p2", ">= 0 (0 = automatic)", o.p2);
  require(o.uniqueness_ratio >= 0 && o.uniqueness_ratio <= 100, "uniqueness_ratio", "in [0, 100]",
          o.uniqueness_ratio);
  require(o.speckle_window_size >= 0, "speckle_window_size", ">= 0", o.speckle_window_size);
  require(o.speckle_range >= 0, "speckle_range", ">= 0", o.speckle_range);
  require(o.pre_filter_cap >= 1 && o.pre_filter_cap <= 63, "pre_filter_cap", "in [1, 63]",
          o.pre_filter_cap);
}

double DisparityMap::invalid_fraction() const {
  if (valid.empty()) return 1.0;
  return 1.0 - static_cast<double>(cv::countNonZero(valid)) / static_cast<double>(valid.total());
}

DisparityMap compute_disparity(const cv::Mat& left, const cv::Mat& right,
                               const DisparityOptions& options) {
  validate(options);
  detail::require_stereo_pair(left, right, "left", "right");
  const int search = options.min_disparity + options.num_disparities;
  if (left.cols <= search + options.block_size) {
    throw std::invalid_argument(
        "left: image width " + std::to_string(left.cols) +
        " leaves no column to match with min_disparity + num_disparities = " +
        std::to_string(search));
  }
  cv::Mat l = left;
  cv::Mat r = right;
  if (options.matcher == StereoMatcher::bm && left.channels() == 3) {
    cv::cvtColor(left, l, cv::COLOR_BGR2GRAY);
    cv::cvtColor(right, r, cv::COLOR_BGR2GRAY);
  }
  cv::Mat fixed;
  make_matcher(options, l.channels())->compute(l, r, fixed);

  DisparityMap map;
  // OpenCV marks invalid pixels with (min_disparity - 1) · 16; anything at or above min · 16 is a
  // match.
  map.valid = fixed >= options.min_disparity * kDispScale;
  fixed.convertTo(map.disparity, CV_32F, 1.0 / kDispScale);
  map.disparity.setTo(DisparityMap::kInvalidDisparity, ~map.valid);
  return map;
}

cv::Mat encode_disparity_16u(const DisparityMap& map) {
  if (map.empty()) throw std::invalid_argument("disparity: map is empty");
  cv::Mat encoded;
  map.disparity.convertTo(encoded, CV_16U, kDispScale);  // saturates negatives (invalid) to 0
  encoded.setTo(0, ~map.valid);
  return encoded;
}

DisparityMap decode_disparity_16u(const cv::Mat& encoded) {
  if (encoded.empty() || encoded.type() != CV_16UC1) {
    throw std::invalid_argument("disparity_raw: expected a one-channel 16-bit image");
  }
  DisparityMap map;
  map.valid = encoded > 0;
  encoded.convertTo(map.disparity, CV_32F, 1.0 / kDispScale);
  map.disparity.setTo(DisparityMap::kInvalidDisparity, ~map.valid);
  return map;
}

cv::Mat colourize_disparity(const DisparityMap& map, float max_disparity) {
  if (map.empty()) throw std::invalid_argument("disparity: map is empty");
  double top = max_disparity;
  if (top <= 0.0) {
    double lo = 0.0;
    cv::minMaxLoc(map.disparity, &lo, &top, nullptr, nullptr, map.valid);
  }
  cv::Mat grey;
  map.disparity.convertTo(grey, CV_8U, top > 0.0 ? 255.0 / top : 0.0);
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_JET);
  colour.setTo(cv::Scalar::all(0), ~map.valid);
  return colour;
}

DisparityMap fill_invalid_disparity(const DisparityMap& map) {
  if (map.empty()) throw std::invalid_argument("disparity: map is empty");
  DisparityMap out{map.disparity.clone(), map.valid.clone()};
  const int cols = map.disparity.cols;
  std::vector<float> from_left(static_cast<std::size_t>(cols));
  for (int y = 0; y < map.disparity.rows; ++y) {
    const float* d = map.disparity.ptr<float>(y);
    const unsigned char* v = map.valid.ptr<unsigned char>(y);
    float* o = out.disparity.ptr<float>(y);
    unsigned char* ov = out.valid.ptr<unsigned char>(y);
    constexpr float kNone = std::numeric_limits<float>::infinity();
    float last = kNone;
    for (int x = 0; x < cols; ++x) {
      if (v[x] != 0) last = d[x];
      from_left[static_cast<std::size_t>(x)] = last;
    }
    last = kNone;
    for (int x = cols - 1; x >= 0; --x) {
      if (v[x] != 0) {
        last = d[x];
        continue;
      }
      const float best = std::min(from_left[static_cast<std::size_t>(x)], last);
      if (best != kNone) {
        o[x] = best;
        ov[x] = 255;
      }
    }
  }
  return out;
}

cv::Mat points_from_disparity(const DisparityMap& map, const cv::Mat& Q) {
  if (map.empty()) throw std::invalid_argument("disparity: map is empty");
  if (Q.rows != 4 || Q.cols != 4) throw std::invalid_argument("Q: expected a 4x4 matrix");
  cv::Mat points;
  cv::reprojectImageTo3D(map.disparity, points, Q, false, CV_32F);
  points.setTo(cv::Scalar::all(std::numeric_limits<float>::quiet_NaN()), ~map.valid);
  return points;
}

}  // namespace easel::perception
