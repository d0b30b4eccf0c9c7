#pragma once
// The procedural objects, table and wall of the object scenes, as textured parts in their own
// frame: z up, standing on z = 0, the vertical axis through the origin, the front facing -y.

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "easel/sim/object_scene.hpp"
#include "uv_mesh.hpp"

namespace easel::sim::scene_detail {

struct TexturedPart {
  UvMesh geometry;
  cv::Mat texture;  ///< 8-bit BGR
};

[[nodiscard]] std::vector<TexturedPart> make_object(SceneObject object, std::uint32_t seed);

/// A wood table top (z = 0) from y = near_y to y = far_y, `half_width` either side of x = 0; the
/// grain runs along y, across image rows for a camera looking along +y (grain along the rows would
/// give a stereo matcher nothing to match).
[[nodiscard]] TexturedPart make_table(double near_y, double far_y, double half_width,
                                      std::uint32_t seed);

/// A papered wall: the plane y = distance, x within ±half_width, z from z_min to z_max.
[[nodiscard]] TexturedPart make_wall(double distance, double half_width, double z_min, double z_max,
                                     std::uint32_t seed);

}  // namespace easel::sim::scene_detail
