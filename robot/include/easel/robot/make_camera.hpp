#pragma once
// Camera selection by configuration string, like make_driver for arms:
//   v4l2:/dev/video0[?options]   a V4L2 device (or v4l2:0 for an index)
//   video:PATH[?options]         anything else VideoCapture opens: a video file, "frames/%03d.png"
//   dir:PATH                     the images of a directory, one per capture, in name order
// options: width=, height=, fps=, fourcc=MJPG, warmup=N (frames), exposure=lock|auto|<value>,
// wb=lock|auto|<kelvin>. lock (the default) lets the automatic setting settle during the warm-up
// and then holds it.
// A stereo head is "sbs:<camera>" (one device, views side by side) or "<left>+<right>".

#include <memory>
#include <string>

#include "easel/robot/camera.hpp"
#include "easel/robot/stereo_camera.hpp"
#include "easel/robot/video_capture_camera.hpp"

namespace easel::robot {

/// Throws std::invalid_argument naming the part of the URI that is wrong.
[[nodiscard]] VideoCaptureOptions parse_video_capture_uri(const std::string& uri);

/// Opens the camera. Throws std::invalid_argument for a malformed URI and CameraError (naming the
/// device) when the camera is absent, busy or delivers no frame.
[[nodiscard]] std::unique_ptr<Camera> make_camera(const std::string& uri);
[[nodiscard]] std::unique_ptr<StereoCamera> make_stereo_camera(const std::string& uri);

}  // namespace easel::robot
