#pragma once
// Rendered object scenes: one procedural object (a painted vase, a mug with a handle, a beach ball,
// a book, a bottle, a toy figure) standing on a wood table in front of a textured wall, seen by
// the simulator's StereoHead through the offscreen Renderer. Each scene gives what a job with
// images gets (the stereo pair, the empty-scene pair, the calibration) plus the ground-truth
// object mask from the id buffer, so the perception stages can be measured on data whose truth is
// exact. Everything is made by code (no outside images) and deterministic for a seed.
//
// World frame: z up, the table top at z = 0, the camera looking along +y. Defaults follow the
// geometry the perception stages were designed around: the object ~0.6 m away (disparity ~52 px),
// the wall at 1.4 m (~22 px), 640×480, f = 520 px, baseline 6 cm, eye 0.16 m above the table.

#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "easel/perception/stereo_calibration.hpp"
#include "easel/sim/renderer.hpp"
#include "easel/sim/stereo_head.hpp"

namespace easel::sim {

enum class SceneObject { vase, mug, ball, book, bottle, figure };

/// Every object, in a fixed order (the order of `easel eval scenes`).
[[nodiscard]] const std::vector<SceneObject>& all_scene_objects();
/// "vase", "mug", "ball", "book", "bottle", "figure".
[[nodiscard]] std::string scene_object_name(SceneObject object);
/// One line saying what the object is and why it is in the set (what it tests).
[[nodiscard]] std::string scene_object_description(SceneObject object);
/// Throws std::invalid_argument naming the unknown name and listing the known ones.
[[nodiscard]] SceneObject parse_scene_object(const std::string& name);

struct ObjectSceneOptions {
  SceneObject object = SceneObject::vase;
  /// Textures and sensor noise. The same seed gives the same images on the same renderer.
  std::uint32_t seed = 7;
  int width = 640;  ///< image size; the focal length scales with the width
  int height = 480;
  double focal_px = 520.0;  ///< at width 640
  double baseline_m = 0.06;
  double eye_height_m = 0.16;       ///< camera centre above the table top; the view is horizontal
  double object_distance_m = 0.60;  ///< from the left camera to the object's vertical axis
  double object_offset_m = -0.01;   ///< sideways (camera x) offset of that axis
  double wall_distance_m = 1.40;
  /// Samples per pixel along each axis: the scene is rendered this many times larger and
  /// box-filtered down, so object edges are blended like a real camera's, not aliased. 1..4.
  int supersample = 3;
  /// Gaussian sensor noise (grey levels) added to each image independently; 0 for none.
  double noise_sigma = 1.5;
};

struct ObjectScene {
  cv::Mat left, right;                        ///< CV_8UC3 BGR, with the object
  cv::Mat background_left, background_right;  ///< the same views without it
  /// CV_8UC1, 255 where more than half of the pixel's samples see the object (left view).
  cv::Mat mask_gt;
  perception::StereoCalibration calibration;  ///< StereoHead::calibration() of the head used
  StereoHead head;
};

/// Throws std::invalid_argument naming the field for bad options.
void validate(const ObjectSceneOptions& options);

/// Renders the scene with `renderer` (its meshes are left untouched: the scene's meshes are added,
/// drawn and hidden again, so one Renderer can render many scenes). Throws std::invalid_argument
/// for bad options and RendererUnavailable when drawing fails.
[[nodiscard]] ObjectScene render_object_scene(Renderer& renderer,
                                              const ObjectSceneOptions& options = {});

/// Writes the files of a bundled sample (assets/samples/<name>/): left.jpg, right.jpg,
/// background_left.jpg, background_right.jpg (JPEG quality 95), mask_gt.png and stereo.yml (the
/// calibration as perception::write_stereo_calibration writes it). Creates `dir`. Throws
/// std::runtime_error naming the file that could not be written.
void write_object_scene(const ObjectScene& scene, const std::filesystem::path& dir);

}  // namespace easel::sim
