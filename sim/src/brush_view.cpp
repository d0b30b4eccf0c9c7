#include "easel/sim/brush_view.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace easel::sim {

StereoHead head_facing_brush(const Arm& arm, const Eigen::VectorXd& q,
                             const BrushViewOptions& options) {
  if (!(options.distance_m > 0.0) || !std::isfinite(options.distance_m)) {
    throw std::invalid_argument("BrushViewOptions.distance_m: must be positive");
  }
  if (q.size() != arm.chain.dof()) {
    throw std::invalid_argument("head_facing_brush: joints: expected " +
                                std::to_string(arm.chain.dof()) + " values, got " +
                                std::to_string(q.size()));
  }
  const Eigen::Isometry3d tool = arm.tool_pose(q);
  const Eigen::Vector3d axis = tool.linear().col(2);
  const Eigen::Vector3d middle = tool.translation() - axis * options.handle_middle_from_tip_m;
  // Away from the base, horizontal, and square to the brush.
  Eigen::Vector3d out = middle - arm.base_pose.translation();
  out.z() = 0.0;
  out -= axis * axis.dot(out);
  if (out.norm() < 1e-9) out = axis.unitOrthogonal();
  out.normalize();
  const double e = options.elevation_deg * M_PI / 180.0;
  const Eigen::Vector3d towards_eye =
      (std::cos(e) * out + std::sin(e) * Eigen::Vector3d::UnitZ()).normalized();
  StereoHead head = options.head;
  // The pair straddles the line of sight: the left camera half a baseline to the left.
  const Eigen::Isometry3d centre = look_at(middle + towards_eye * options.distance_m, middle);
  head.left_pose = centre;
  head.left_pose.translation() -= centre.linear().col(0) * (0.5 * head.baseline_m);
  return head;
}

Eigen::Vector3d tip_in_camera(const Arm& arm, const Eigen::VectorXd& q, const Camera& camera) {
  return camera.pose.inverse() * arm.tool_pose(q).translation();
}

}  // namespace easel::sim
