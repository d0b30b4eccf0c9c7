#pragma once
// Easel's one sRGB <-> CIELAB (D65) conversion: colour_space.hpp's bgr_to_lab / lab_to_bgr and the
// colour reduction's planes all come here, and no job calls OpenCV's cvtColor Lab codes (whose
// first call of a process builds its tables in software floating point, ~100 ms, and is not
// thread-safe). Same formulas and constants as OpenCV's float conversion, evaluated exactly where
// OpenCV interpolates its tables: 8-bit BGR to Lab through a 256-entry linearisation table, the
// matrix and a real cube root (the AVX2 build: 8 pixels at a time, a Newton-refined cube root);
// Lab to 8-bit BGR through the inverse matrix and the 8-bit level whose interval holds the linear
// value (a table of the 255 level boundaries in linear light), so the level is the rounded
// double-precision formula's. lab_conversion_test.cpp bounds both against the double formula and
// OpenCV on every 8-bit colour.

#include <cstddef>
#include <opencv2/core.hpp>

namespace easel::perception::detail {

void bgr_to_lab_planes(const cv::Vec3b* bgr, std::size_t n, float* L, float* a, float* b);

/// The same, interleaved (L, a, b per pixel, as a CV_32FC3 row).
void bgr_to_lab_pixels(const cv::Vec3b* bgr, std::size_t n, cv::Vec3f* lab);

/// True-scale Lab (L, a, b per pixel) to 8-bit BGR; colours outside sRGB are clipped per channel
/// in linear light, as OpenCV does.
void lab_to_bgr_pixels(const cv::Vec3f* lab, std::size_t n, cv::Vec3b* bgr);

/// The portable build, for tests comparing the two.
void bgr_to_lab_planes_portable(const cv::Vec3b* bgr, std::size_t n, float* L, float* a, float* b);

/// Non-integer sRGB levels (0..255, e.g. the mean colour of a cell of pixels; values outside are
/// clamped) to CIELAB planes: the linearisation interpolates the 8-bit table.
void srgb_levels_to_lab_planes(const float* r, const float* g, const float* b, std::size_t n,
                               float* L, float* a, float* bb);

}  // namespace easel::perception::detail
