#pragma once
// 8-bit BGR to true-scale CIELAB (D65, sRGB companding) written straight into channel planes. Same
// formulas and constants as OpenCV's float conversion (colour_space.hpp's bgr_to_lab), but
// evaluated exactly (a 256-entry sRGB linearisation table and a real cube root) where OpenCV
// interpolates a lookup table: it matches the double-precision formula to 0.005 and OpenCV to
// within a few tenths of ΔE (tested). The AVX2 build converts 8 pixels at a time with a
// Newton-refined cube root.

#include <cstddef>
#include <opencv2/core.hpp>

namespace easel::perception::detail {

void bgr_to_lab_planes(const cv::Vec3b* bgr, std::size_t n, float* L, float* a, float* b);

/// The portable build, for tests comparing the two.
void bgr_to_lab_planes_portable(const cv::Vec3b* bgr, std::size_t n, float* L, float* a, float* b);

/// Non-integer sRGB levels (0..255, e.g. the mean colour of a cell of pixels; values outside are
/// clamped) to CIELAB planes: the linearisation interpolates the 8-bit table.
void srgb_levels_to_lab_planes(const float* r, const float* g, const float* b, std::size_t n,
                               float* L, float* a, float* bb);

}  // namespace easel::perception::detail
