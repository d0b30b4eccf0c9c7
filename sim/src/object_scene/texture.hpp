#pragma once
// Procedural textures for the object scenes: smooth value noise (the fine random structure a
// stereo matcher needs on every surface) and painting an image texel by texel.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>

namespace easel::sim::scene_detail {

/// CV_32FC1 noise with mean ~0.5 in [0, 1]: `octaves` layers of bicubically upsampled random
/// grids, the coarsest with `cells_x` × `cells_y` cells across the image, each next one twice as
/// fine and half as strong. Deterministic for a seed.
[[nodiscard]] cv::Mat value_noise(cv::Size size, double cells_x, double cells_y, int octaves,
                                  std::uint32_t seed);

/// An 8-bit BGR image from `rgb(x, y)` (linear 0..1 per channel, clamped).
[[nodiscard]] cv::Mat paint(cv::Size size, const std::function<Eigen::Vector3d(int x, int y)>& rgb);

}  // namespace easel::sim::scene_detail
