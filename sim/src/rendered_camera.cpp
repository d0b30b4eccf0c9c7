#include "easel/sim/rendered_camera.hpp"

#include <stdexcept>
#include <utility>

namespace easel::sim {

robot::CameraIntrinsics to_robot_intrinsics(const CameraIntrinsics& i) {
  robot::CameraIntrinsics out;
  out.image_size = cv::Size(i.width, i.height);
  out.camera_matrix = cv::Matx33d(i.fx, 0.0, i.cx, 0.0, i.fy, i.cy, 0.0, 0.0, 1.0);
  return out;
}

RenderedCamera::RenderedCamera(std::shared_ptr<Renderer> renderer, sim::Camera camera,
                               std::string name)
    : renderer_(std::move(renderer)), camera_(camera), name_(std::move(name)) {
  if (!renderer_) throw std::invalid_argument("rendered camera '" + name_ + "': no renderer");
  set_intrinsics(to_robot_intrinsics(camera_.intrinsics));
  set_pose(camera_.pose);
}

std::string RenderedCamera::describe() const {
  return "sim:" + name_;
}

robot::CameraFrame RenderedCamera::capture() {
  robot::CameraFrame frame;
  try {
    frame.image = renderer_->render(camera_).bgr;
  } catch (const std::exception& e) {
    throw robot::CameraError(describe() + ": " + e.what());
  }
  frame.taken_at = std::chrono::system_clock::now();
  frame.index = frames_++;
  return frame;
}

RenderedStereoCamera::RenderedStereoCamera(std::shared_ptr<Renderer> renderer,
                                           const StereoHead& head)
    : left_(renderer, head.left(), "left"), right_(renderer, head.right(), "right") {}

robot::StereoFrame RenderedStereoCamera::capture() {
  robot::StereoFrame f;
  f.left = left_.capture();
  f.right = right_.capture();
  f.right.taken_at = f.left.taken_at;  // one scene state: the pair is simultaneous
  return f;
}

}  // namespace easel::sim
