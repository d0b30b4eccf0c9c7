#include "easel/sim/sim_arm.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <stdexcept>
#include <string>

namespace easel::sim {
namespace {

std::array<double, 6> force_wrench(const StudioState& s, const Eigen::Isometry3d& base_pose) {
  // The force sensor reads the canvas pushing back along the brush axis (towards the flange).
  const Eigen::Vector3d force_world = -s.contact_force_n * s.tool_pose.linear().col(2);
  const Eigen::Vector3d force_base = base_pose.linear().transpose() * force_world;
  return {force_base.x(), force_base.y(), force_base.z(), 0.0, 0.0, 0.0};
}

}  // namespace

SimArm::SimArm(Scene scene, SimArmOptions options)
    : studio_(std::move(scene), options.studio), options_(std::move(options)) {
  if (!(options_.min_press_mm > 0.0) ||
      !(options_.min_press_mm <= options_.studio.brush.max_compression_mm)) {
    throw std::invalid_argument("SimArmOptions.min_press_mm must be in (0, max_compression_mm]");
  }
}

std::unique_ptr<SimArm> SimArm::from_scene_file(const std::filesystem::path& scene_file,
                                                SimArmOptions options) {
  return std::make_unique<SimArm>(load_scene(scene_file), std::move(options));
}

robot::Status SimArm::connect() {
  connected_ = true;
  return robot::Status::success();
}

void SimArm::disconnect() {
  stop();
  connected_ = false;
}

robot::Capabilities SimArm::capabilities() const {
  robot::Capabilities c;
  const KinematicChain& chain = studio_.arm().chain;
  c.degrees_of_freedom = chain.dof();
  double reach_m = chain.tip_offset().translation().norm();
  double max_joint_speed = 0.0;
  for (const auto& j : chain.joints()) {
    reach_m += j.origin.translation().norm();
    if (j.type == JointType::prismatic) {  // a gantry's axis reaches as far as it travels
      reach_m += std::max(std::abs(j.limits.lower), std::abs(j.limits.upper));
    }
    if (std::isfinite(j.limits.velocity) && j.limits.velocity > 0.0) {
      max_joint_speed = std::max(max_joint_speed, j.limits.velocity);
    }
  }
  c.reach_mm = reach_m * 1000.0;
  c.force_sensing = true;
  if (max_joint_speed > 0.0) {
    c.max_joint_speed_rad_s = max_joint_speed;
  }
  c.max_tool_speed_mm_s = robot::ExecutionPlanOptions{}.max_speed_mm_s;
  const BrushOptions& b = options_.studio.brush;
  c.min_footprint_radius_mm = std::min(
      b.max_footprint_radius_mm, b.tip_radius_mm + b.footprint_growth * options_.min_press_mm);
  c.max_footprint_radius_mm = std::min(b.max_footprint_radius_mm,
                                       b.tip_radius_mm + b.footprint_growth * b.max_compression_mm);
  return c;
}

double SimArm::press_for_radius(double radius_mm) const {
  const BrushOptions& b = options_.studio.brush;
  const double press =
      b.footprint_growth > 0.0 ? (radius_mm - b.tip_radius_mm) / b.footprint_growth : 0.0;
  const double deepest = std::min(
      b.max_compression_mm, b.footprint_growth > 0.0
                                ? (b.max_footprint_radius_mm - b.tip_radius_mm) / b.footprint_growth
                                : b.max_compression_mm);
  return std::clamp(press, options_.min_press_mm, std::max(options_.min_press_mm, deepest));
}

planning::Trajectory SimArm::pressed_for_footprints(const planning::Trajectory& trajectory) const {
  planning::Trajectory out = trajectory;
  for (std::size_t i = 0; i < out.motions.size(); ++i) {
    auto& m = out.motions[i];
    if (m.kind != planning::MotionKind::paint) {
      continue;
    }
    const double radius = m.radius_mm > 0.0 ? m.radius_mm : trajectory.brush_radius_mm;
    const double z = -press_for_radius(radius);
    const double contact_z = m.points.empty() ? 0.0 : m.points.back().z_mm;
    for (auto& p : m.points) {
      p.z_mm = std::min(p.z_mm, z);
    }
    // The approach must end where the paint begins, or the brush would touch down twice.
    if (i > 0 && out.motions[i - 1].kind == planning::MotionKind::approach &&
        out.motions[i - 1].stroke == m.stroke && !out.motions[i - 1].points.empty()) {
      auto& touch = out.motions[i - 1].points.back();
      touch.z_mm = std::min(touch.z_mm, z);
    }
    // Likewise a retract that starts with the last paint point starts there; one that starts
    // with the hover point is left as it is, or the brush would not rise.
    if (i + 1 < out.motions.size() && out.motions[i + 1].kind == planning::MotionKind::retract &&
        out.motions[i + 1].stroke == m.stroke && !out.motions[i + 1].points.empty()) {
      auto& lift = out.motions[i + 1].points.front();
      if (lift.z_mm <= contact_z) {
        lift.z_mm = std::min(lift.z_mm, z);
      }
    }
  }
  return out;
}

robot::ExecutionResult SimArm::execute(const planning::Trajectory& trajectory,
                                       const robot::ExecuteCallbacks& callbacks) {
  robot::ExecutionResult result;
  if (!connected_) {
    result.status = {robot::ErrorCode::not_connected, "sim arm: connect() first"};
    return result;
  }
  if (executing_.exchange(true)) {
    result.status = {robot::ErrorCode::invalid_goal, "sim arm: a trajectory is already executing"};
    return result;
  }
  stop_requested_ = false;
  paused_ = false;
  completed_segments_ = 0;
  studio_.resume();  // a pause left over from a stopped job must not hold this one

  StudioObservers observers;
  {
    const std::lock_guard lock(mutex_);
    observers = observers_;
  }
  const int total = trajectory.stroke_count();
  ExecutionCallbacks cb;
  cb.on_state = [&](const StudioState& s) {
    // stop() may have landed before the studio started (and reset its flag): repeat it.
    if (stop_requested_) {
      studio_.stop();
    }
    if (observers.on_state) {
      observers.on_state(s);
    }
    if (callbacks.on_state) {
      robot::ArmState a = state();
      callbacks.on_state(a);
    }
  };
  cb.on_motion_done = [&](int motion, const MotionTrace& trace) {
    ++completed_segments_;
    if (observers.on_motion_done) {
      observers.on_motion_done(motion, trace);
    }
    if (trace.kind != planning::MotionKind::paint || trace.stroke < 0) {
      return;
    }
    if (!trace.completed || trace.contact_fraction < 0.5) {
      return;
    }
    result.strokes_done.push_back(trace.stroke);
    if (callbacks.on_stroke_done) {
      callbacks.on_stroke_done({trace.stroke, static_cast<int>(result.strokes_done.size()), total});
    }
  };

  cb.on_planned = callbacks.on_planned;
  try {
    const ExecutionReport report = studio_.execute(pressed_for_footprints(trajectory), cb);
    {
      const std::lock_guard lock(mutex_);
      report_ = report;
    }
    result.planned_duration_s = report.planned_duration_s;
    if (report.stopped || stop_requested_) {
      result.status = {robot::ErrorCode::preempted,
                       "sim arm: stopped after " + std::to_string(result.strokes_done.size()) +
                           " of " + std::to_string(total) + " strokes"};
    }
    // A stroke that lost the canvas is not a fault of the arm: strokes_done says which are painted.
  } catch (const std::invalid_argument& e) {
    result.status = {robot::ErrorCode::invalid_goal, e.what()};
  }
  executing_ = false;
  paused_ = false;
  return result;
}

robot::Status SimArm::pause() {
  if (!executing_) {
    return {robot::ErrorCode::invalid_goal, "sim arm: nothing is executing"};
  }
  paused_ = true;
  studio_.pause();
  return robot::Status::success();
}

robot::Status SimArm::resume() {
  paused_ = false;
  studio_.resume();
  return robot::Status::success();
}

robot::Status SimArm::stop() {
  stop_requested_ = true;
  studio_.stop();
  return robot::Status::success();
}

robot::ArmState SimArm::state() const {
  const StudioState s = studio_.state();
  const Eigen::Isometry3d& base = studio_.arm().base_pose;
  robot::ArmState a;
  if (!connected_) {
    a.driver_state = robot::DriverState::disconnected;
  } else if (executing_) {
    a.driver_state = paused_ ? robot::DriverState::paused : robot::DriverState::executing;
  } else {
    a.driver_state = robot::DriverState::idle;
  }
  // The simulated controller runs the plan itself: nothing to guard with a watchdog.
  a.control_program.state = executing_ ? (paused_ ? "paused" : "playing") : "stopped";
  a.joints_rad.assign(s.joints.data(), s.joints.data() + s.joints.size());
  const Eigen::Isometry3d tool = base.inverse() * s.tool_pose;
  a.tool_position_mm = tool.translation() * 1000.0;
  const Eigen::AngleAxisd aa(tool.linear());
  a.tool_rotation_vector = aa.axis() * aa.angle();
  a.wrench = force_wrench(s, base);
  a.stroke = s.stroke;
  a.completed_segments = completed_segments_;
  a.controller_time_s = s.time_s;
  return a;
}

cv::Mat SimArm::sense_canvas() const {
  cv::Mat truth = studio_.canvas_image();
  if (options_.canvas_sensing == CanvasSensing::truth) {
    return truth;
  }
  const std::lock_guard lock(camera_mutex_);
  if (!camera_tried_) {
    camera_tried_ = true;
    try {
      camera_ = std::make_unique<CanvasCamera>(studio_.scene(), options_.canvas_camera);
    } catch (const RendererUnavailable& e) {
      camera_unavailable_ = e.what();
      if (options_.canvas_sensing == CanvasSensing::camera_when_available) {
        std::clog << "SimArm: no canvas camera, sense_canvas() returns the simulator's canvas: "
                  << camera_unavailable_ << '\n';
      }
    }
  }
  if (!camera_) {
    if (options_.canvas_sensing == CanvasSensing::camera) {
      throw RendererUnavailable("SimArm: canvas_sensing = camera: " + camera_unavailable_);
    }
    return truth;
  }
  return camera_->sense(truth, truth.cols / studio_.scene().canvas.width_mm).rectified;
}

cv::Mat SimArm::canvas_truth() const {
  return studio_.canvas_image();
}

std::string SimArm::canvas_sensing_source() const {
  if (options_.canvas_sensing == CanvasSensing::truth) {
    return "simulator canvas (canvas_sensing = truth)";
  }
  const std::lock_guard lock(camera_mutex_);
  if (!camera_tried_) {
    return "camera (not used yet)";
  }
  if (camera_) {
    return "camera, located by ArUco markers and rectified";
  }
  return "simulator canvas (no renderer: " + camera_unavailable_ + ")";
}

double SimArm::canvas_px_per_mm() const {
  const cv::Mat image = studio_.canvas_image();
  return image.cols / studio_.scene().canvas.width_mm;
}

void SimArm::clear_canvas() {
  studio_.clear_canvas();
}

void SimArm::set_palette(std::vector<Eigen::Vector3d> rgb) {
  studio_.set_palette(std::move(rgb));
}

void SimArm::set_observers(StudioObservers observers) {
  const std::lock_guard lock(mutex_);
  observers_ = std::move(observers);
}

ExecutionReport SimArm::last_report() const {
  const std::lock_guard lock(mutex_);
  return report_;
}

}  // namespace easel::sim
