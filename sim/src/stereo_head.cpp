#include "easel/sim/stereo_head.hpp"

#include <cmath>
#include <stdexcept>

namespace easel::sim {
namespace {

void check(const StereoHead& h) {
  if (!(h.baseline_m > 0.0) || !std::isfinite(h.baseline_m)) {
    throw std::invalid_argument("StereoHead.baseline_m: must be positive, got " +
                                std::to_string(h.baseline_m));
  }
  const auto& k = h.intrinsics;
  if (k.width <= 0 || k.height <= 0 || !(k.fx > 0.0) || !(k.fy > 0.0) || !std::isfinite(k.cx) ||
      !std::isfinite(k.cy)) {
    throw std::invalid_argument(
        "StereoHead.intrinsics: width, height, fx, fy must be positive and cx, cy finite");
  }
}

}  // namespace

Camera StereoHead::left() const {
  return {intrinsics, left_pose, near_m, far_m};
}

Camera StereoHead::right() const {
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();
  offset.translation() = Eigen::Vector3d(baseline_m, 0.0, 0.0);
  return {intrinsics, left_pose * offset, near_m, far_m};
}

perception::StereoCalibration StereoHead::calibration() const {
  check(*this);
  perception::StereoCalibration c;
  c.image_size = cv::Size(intrinsics.width, intrinsics.height);
  c.M1 = (cv::Mat_<double>(3, 3) << intrinsics.fx, 0.0, intrinsics.cx, 0.0, intrinsics.fy,
          intrinsics.cy, 0.0, 0.0, 1.0);
  c.M2 = c.M1.clone();
  c.D1 = cv::Mat::zeros(1, 5, CV_64F);
  c.D2 = cv::Mat::zeros(1, 5, CV_64F);
  c.R = cv::Mat::eye(3, 3, CV_64F);
  c.T = (cv::Mat_<double>(3, 1) << -baseline_m, 0.0, 0.0);
  perception::compute_rectification(c);
  return c;
}

StereoFrames render_stereo(Renderer& renderer, const StereoHead& head) {
  check(head);
  return {renderer.render(head.left()), renderer.render(head.right())};
}

}  // namespace easel::sim
