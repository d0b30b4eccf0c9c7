#pragma once
// The canvas as a camera sees it: the painted canvas textured onto the board, four ArUco markers
// just outside its corners (perception's CanvasMarkerLayout), and a camera over the canvas whose
// photo is located by the markers and rectified back to the canvas frame, as a real studio camera
// would be. The simulator's own canvas texture is the ground truth it is compared with.

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>

#include "easel/perception/canvas_markers.hpp"
#include "easel/sim/renderer.hpp"
#include "easel/sim/scene.hpp"

namespace easel::sim {

/// `base` with the canvas size taken from the scene.
[[nodiscard]] perception::CanvasMarkerLayout canvas_marker_layout(
    const Scene& scene, perception::CanvasMarkerLayout base = {});

/// Meshes added by dress_canvas.
struct CanvasDressing {
  int surface = -1;  ///< the painted canvas (textured quad on the board's face)
  std::uint32_t surface_id = 0;
  std::array<int, 4> markers{-1, -1, -1, -1};  ///< by perception::CanvasCorner
  std::array<std::uint32_t, 4> marker_ids{};
  std::uint32_t last_id = 0;
};

struct CanvasDressingOptions {
  /// Height of the textured quads above the board's face: enough for the depth buffer to keep
  /// them in front of the board, small against the 1 mm localisation budget.
  double lift_mm = 0.1;
  double marker_px_per_mm = 8.0;  ///< resolution of the marker textures
};

/// Adds the painted canvas (`canvas_bgr`, row 0 at the canvas's top edge, covering the whole
/// canvas) and the four marker tiles in the canvas plane, ids from `first_id`. Throws
/// std::invalid_argument for a bad layout or image.
CanvasDressing dress_canvas(Renderer& renderer, const Scene& scene,
                            const perception::CanvasMarkerLayout& layout, const cv::Mat& canvas_bgr,
                            std::uint32_t first_id, const CanvasDressingOptions& options = {});

/// Replaces the painted canvas's texture.
void show_canvas(Renderer& renderer, const CanvasDressing& dressing, const cv::Mat& canvas_bgr);

struct CanvasCameraOptions {
  int width = 1280;
  int height = 960;
  double distance_m = 1.0;  ///< from the canvas centre, along the view axis
  /// Rotation of the view away from the canvas normal, about the canvas's x axis (0 = straight
  /// on). The camera stays aimed at the canvas centre.
  double tilt_deg = 0.0;
  /// Share of the image the canvas with its markers spans (the focal length is chosen for it).
  double fill = 0.9;
  /// Photograph the blank canvas once, before the first sense(), and correct every photo by it
  /// (perception::FlatField): the headlight's fall-off across the canvas is not bilinear between
  /// the markers. false = the marker levels alone.
  bool flat_field = true;
};

/// A pinhole camera looking at the canvas centre from outside the canvas (its image upright:
/// image x along canvas x). Throws std::invalid_argument naming the bad option.
[[nodiscard]] Camera canvas_camera(const Scene& scene, const CanvasCameraOptions& options,
                                   const perception::CanvasMarkerLayout& layout);

/// The camera's intrinsics as perception's CameraModel (no distortion).
[[nodiscard]] perception::CameraModel camera_model(const Camera& camera);

/// The true canvas pose in a camera: R (canvas axes in the camera frame) and the canvas origin, mm.
struct TrueCanvasPose {
  Eigen::Matrix3d R_camera_canvas;
  Eigen::Vector3d t_camera_canvas_mm;
};
[[nodiscard]] TrueCanvasPose true_canvas_pose(const Scene& scene, const Camera& camera);

/// How far a marker-based location is from the truth, over the four canvas corners.
struct CanvasLocalisationError {
  double corner_mm = 0.0;     ///< the image→canvas homography applied to the true corners' pixels
  double corner_3d_mm = 0.0;  ///< the corners placed by the estimated pose vs the true pose
  double angle_deg = 0.0;     ///< rotation between the estimated and the true canvas axes
};
/// Throws std::invalid_argument when `location` has no pose (located without intrinsics).
[[nodiscard]] CanvasLocalisationError canvas_localisation_error(
    const Scene& scene, const Camera& camera, const perception::CanvasLocation& location);

/// A renderer holding the studio without the arm (parked out of view) plus the dressed canvas, and
/// the camera over it. Throws RendererUnavailable when there is no GL.
class CanvasCamera {
 public:
  CanvasCamera(const Scene& scene, CanvasCameraOptions camera = {},
               perception::CanvasMarkerLayout markers = {});

  struct View {
    RenderResult photo;
    perception::CanvasLocation location;
    cv::Mat rectified;  ///< canvas frame, 8-bit BGR
  };
  /// Shows `canvas_bgr` on the board, renders, locates by the markers and rectifies at
  /// `px_per_mm`. Throws perception::CanvasNotFound when the markers are not seen.
  [[nodiscard]] View sense(const cv::Mat& canvas_bgr, double px_per_mm,
                           const perception::RectifyCanvasOptions& rectify = {});
  /// Renders the canvas as it is (no localisation).
  [[nodiscard]] RenderResult photograph(const cv::Mat& canvas_bgr);

  [[nodiscard]] const Camera& camera() const { return camera_; }
  void set_camera(const Camera& camera) {
    camera_ = camera;
    flat_.reset();  // another view, another fall-off
  }
  [[nodiscard]] const perception::CanvasMarkerLayout& layout() const { return layout_; }
  [[nodiscard]] Renderer& renderer() { return renderer_; }

 private:
  Renderer renderer_;
  perception::CanvasMarkerLayout layout_;
  Camera camera_;
  CanvasDressing dressing_;
  bool use_flat_field_ = true;
  std::optional<perception::FlatField> flat_;  // of the blank canvas, at flat_px_per_mm_
  double flat_px_per_mm_ = 0.0;
};

}  // namespace easel::sim
