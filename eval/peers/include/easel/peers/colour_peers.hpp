#pragma once
// Colour quantizers Easel's colour reduction is compared with (ALGORITHMS.md §5.5). Each takes the
// same 8-bit BGR image and returns a palette and one label per pixel (raster order), no dithering.

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "easel/perception/colour_reduction.hpp"

namespace easel::peers {

struct QuantizedImage {
  std::vector<cv::Vec3b> palette_bgr;
  std::vector<std::uint8_t> labels;  ///< palette index per pixel, raster order
};

/// Wu's greedy variance-minimising orthogonal bipartition ("Efficient statistical computations for
/// optimal color quantization", Graphics Gems II, 1991) on a 33³ moment table; pixels map to the
/// box of their 5-bit cell, as in Wu's code. With `nearest_remap` they map to the nearest palette
/// colour instead.
[[nodiscard]] QuantizedImage wu_quantize(const cv::Mat& bgr, int k, bool nearest_remap = false);

/// Heckbert's median cut (SIGGRAPH 1982) on a 5-bit-per-channel histogram: split the most populous
/// box along its longest axis at the pixel median; representatives are the box means;
/// nearest-colour mapping.
[[nodiscard]] QuantizedImage median_cut(const cv::Mat& bgr, int k);

/// libimagequant (the system library): max `k` colours, `speed` 1..10 (0 = the library default),
/// no dithering.
[[nodiscard]] QuantizedImage libimagequant_quantize(const cv::Mat& bgr, int k, int speed = 0);

/// OpenCV cv::kmeans with k-means++ seeding, `iterations` Lloyd iterations, one attempt, fixed RNG
/// seed, clustering in RGB or CIELAB.
[[nodiscard]] QuantizedImage opencv_kmeans(const cv::Mat& bgr, int k,
                                           perception::ClusteringSpace space, int iterations = 15);

}  // namespace easel::peers
