#pragma once
// Offscreen rendering of studio meshes through EGL + OpenGL 3.3 core (headless: Mesa's surfaceless
// platform, or an EGL device), straight into cv::Mat: a BGR image with headlight Lambert shading
// and an object-id buffer for ground truth.
//
// EGL is opened at run time (dlopen of libEGL.so.1), so nothing links against GL: on a machine
// without EGL or a GL driver, constructing a Renderer throws RendererUnavailable naming what is
// missing and everything else keeps working. $EASEL_EGL_LIBRARY, when set, is opened instead of
// libEGL.so.1 (another vendor's EGL; or a name that does not exist, to run without GL on purpose).
//
// Camera convention is OpenCV's (the perception module's): x right, y down, z forward; a world
// point X projects to u = fx·x/z + cx, v = fy·y/z + cy with (x, y, z) = pose⁻¹·X, pixel centres at
// integer (u, v).

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "easel/sim/mesh.hpp"

namespace easel::sim {

struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 600.0;
  double fy = 600.0;
  double cx = 319.5;
  double cy = 239.5;
};

struct Camera {
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< camera frame in the world
  double near_m = 0.02;
  double far_m = 20.0;
};

/// A camera at `eye` looking at `target`, image "up" as close to `world_up` as possible.
[[nodiscard]] Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                        const Eigen::Vector3d& world_up = Eigen::Vector3d::UnitZ());

struct RendererOptions {
  Eigen::Vector3d background_rgb = Eigen::Vector3d(0.85, 0.87, 0.90);  ///< 0..1
  double ambient = 0.35;  ///< share of the colour lit regardless of the surface's angle
};

struct RenderResult {
  cv::Mat bgr;  ///< CV_8UC3
  cv::Mat ids;  ///< CV_32SC1: the object id of each pixel, 0 for the background
};

/// Thrown when EGL, an OpenGL 3.3 context or an offscreen framebuffer is not available; the message
/// names the missing package or driver.
class RendererUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Whether a Renderer can be made here; on failure `reason` is what RendererUnavailable would say.
struct RendererProbe {
  bool available = false;
  std::string reason;
  std::string gl_renderer;  ///< e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
};
[[nodiscard]] RendererProbe probe_renderer();

/// Owns an EGL context and the meshes uploaded to it. Not thread-safe; every call makes the context
/// current on the calling thread.
class Renderer {
 public:
  /// Throws RendererUnavailable (see above) or std::invalid_argument for bad options.
  explicit Renderer(RendererOptions options = {});
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;

  /// Uploads a mesh (shaded flat, per triangle) and returns its handle. `id` (> 0) is what the id
  /// buffer shows where it is visible. Throws std::invalid_argument for an empty mesh, id 0, or rgb
  /// outside [0, 1].
  int add_mesh(const TriangleMesh& mesh, const Eigen::Vector3d& rgb, std::uint32_t id,
               const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
  /// A mesh coloured by an image: `uv` per vertex (u along the image's columns, v down its rows,
  /// both 0..1, row 0 at v = 0), bilinear with mipmaps, shaded like add_mesh. Throws
  /// std::invalid_argument for a uv count that is not the vertex count or a bad texture.
  int add_textured_mesh(const TriangleMesh& mesh, const std::vector<Eigen::Vector2d>& uv,
                        const cv::Mat& texture_bgr, std::uint32_t id,
                        const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
  /// Replaces a textured mesh's image (8-bit BGR, any size). Throws for a mesh without uv.
  void set_texture(int handle, const cv::Mat& texture_bgr);
  /// Throws std::invalid_argument for an unknown handle.
  void set_pose(int handle, const Eigen::Isometry3d& pose);
  void set_visible(int handle, bool visible);
  [[nodiscard]] int mesh_count() const;

  /// Renders every visible mesh. Throws std::invalid_argument for a camera with non-positive size,
  /// focal lengths or near/far planes.
  [[nodiscard]] RenderResult render(const Camera& camera);
  [[nodiscard]] const std::string& gl_renderer() const;

 private:
  int upload(const TriangleMesh& mesh, const std::vector<Eigen::Vector2d>* uv,
             const Eigen::Vector3d& rgb, std::uint32_t id, const Eigen::Isometry3d& pose);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace easel::sim
