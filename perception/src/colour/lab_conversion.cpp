#include "lab_conversion.hpp"

#include <immintrin.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#define EASEL_AVX2 __attribute__((target("avx2,fma")))

namespace easel::perception::detail {
namespace {

// OpenCV's sRGB→XYZ (D65) matrix with each row divided by the white point, so X, Y, Z are relative.
constexpr double kWx = 0.950456;
constexpr double kWz = 1.088754;
constexpr float kM[9] = {static_cast<float>(0.412453 / kWx),
                         static_cast<float>(0.357580 / kWx),
                         static_cast<float>(0.180423 / kWx),
                         0.212671F,
                         0.715160F,
                         0.072169F,
                         static_cast<float>(0.019334 / kWz),
                         static_cast<float>(0.119193 / kWz),
                         static_cast<float>(0.950227 / kWz)};
constexpr float kThreshold = 0.008856F;
constexpr float kSlope = 7.787F;
constexpr float kBias = 16.0F / 116.0F;
// OpenCV's XYZ→sRGB (D65) matrix with each column multiplied by the white point (x, z relative).
constexpr float kInverse[9] = {
    static_cast<float>(3.240479 * kWx),  -1.53715F,  static_cast<float>(-0.498535 * kWz),
    static_cast<float>(-0.969256 * kWx), 1.875991F,  static_cast<float>(0.041556 * kWz),
    static_cast<float>(0.055648 * kWx),  -0.204043F, static_cast<float>(1.057311 * kWz)};
// The inverse's thresholds, OpenCV's too: L of 8 is y = (6/29)^3, f of 6/29 is t = (6/29)^3.
constexpr float kLThreshold = 8.0F;
constexpr float kFThreshold = 6.0F / 29.0F;

const std::array<float, 256>& linear_table() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) {
      const double v = i / 255.0;
      t[static_cast<std::size_t>(i)] =
          static_cast<float>(v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4));
    }
    return t;
  }();
  return table;
}

inline float f_lab(float t) {
  return t > kThreshold ? std::cbrt(t) : kSlope * t + kBias;
}

float linear_of_level(float v) {
  // Linear interpolation of the 256-entry table: within one 8-bit level the companding curve is
  // straight to better than 1e-5.
  const auto& lin = linear_table();
  const float clamped = std::clamp(v, 0.0F, 255.0F);
  const int i = std::min(static_cast<int>(clamped), 254);
  const float t = clamped - static_cast<float>(i);
  return lin[static_cast<std::size_t>(i)] +
         (lin[static_cast<std::size_t>(i) + 1] - lin[static_cast<std::size_t>(i)]) * t;
}

void lab_of_linear(float rl, float gl, float bl, float* L, float* a, float* b) {
  const float x = kM[0] * rl + kM[1] * gl + kM[2] * bl;
  const float y = kM[3] * rl + kM[4] * gl + kM[5] * bl;
  const float z = kM[6] * rl + kM[7] * gl + kM[8] * bl;
  const float fx = f_lab(x);
  const float fy = f_lab(y);
  const float fz = f_lab(z);
  *L = y > kThreshold ? 116.0F * fy - 16.0F : 903.3F * y;
  *a = 500.0F * (fx - fy);
  *b = 200.0F * (fy - fz);
}

void convert_portable(const cv::Vec3b* bgr, std::size_t n, float* L, float* a, float* b) {
  const auto& lin = linear_table();
  for (std::size_t i = 0; i < n; ++i)
    lab_of_linear(lin[bgr[i][2]], lin[bgr[i][1]], lin[bgr[i][0]], L + i, a + i, b + i);
}

// Cube root for t in [0, ~1.1]: exponent-third bit trick (about 3 % off), then three Newton steps.
EASEL_AVX2 inline __m256 cbrt8(__m256 t) {
  const __m256 safe = _mm256_max_ps(t, _mm256_set1_ps(1e-6F));
  __m256i bits = _mm256_castps_si256(safe);
  // bits/3 + bias, with the division done as a multiply-high on the exponent-scaled integer.
  const __m256 approx_int = _mm256_fmadd_ps(_mm256_cvtepi32_ps(bits), _mm256_set1_ps(1.0F / 3.0F),
                                            _mm256_set1_ps(709921077.0F));
  __m256 y = _mm256_castsi256_ps(_mm256_cvtps_epi32(approx_int));
  const __m256 third = _mm256_set1_ps(1.0F / 3.0F);
  const __m256 two = _mm256_set1_ps(2.0F);
  for (int it = 0; it < 3; ++it) {
    const __m256 y2 = _mm256_mul_ps(y, y);
    y = _mm256_mul_ps(_mm256_fmadd_ps(two, y, _mm256_div_ps(safe, y2)), third);
  }
  return y;
}

EASEL_AVX2 inline __m256 f_lab8(__m256 t) {
  const __m256 linear = _mm256_fmadd_ps(_mm256_set1_ps(kSlope), t, _mm256_set1_ps(kBias));
  const __m256 above = _mm256_cmp_ps(t, _mm256_set1_ps(kThreshold), _CMP_GT_OQ);
  return _mm256_blendv_ps(linear, cbrt8(t), above);
}

EASEL_AVX2 inline __m256 matrix_row(int k, __m256 r, __m256 g, __m256 b) {
  return _mm256_fmadd_ps(
      _mm256_set1_ps(kM[k]), r,
      _mm256_fmadd_ps(_mm256_set1_ps(kM[k + 1]), g, _mm256_mul_ps(_mm256_set1_ps(kM[k + 2]), b)));
}

EASEL_AVX2 inline void lab_of_linear8(const float* rl, const float* gl, const float* bl, float* L,
                                      float* a, float* b) {
  const __m256 r = _mm256_load_ps(rl);
  const __m256 g = _mm256_load_ps(gl);
  const __m256 bb = _mm256_load_ps(bl);
  const __m256 x = matrix_row(0, r, g, bb);
  const __m256 y = matrix_row(3, r, g, bb);
  const __m256 z = matrix_row(6, r, g, bb);
  const __m256 fx = f_lab8(x);
  const __m256 fy = f_lab8(y);
  const __m256 fz = f_lab8(z);
  const __m256 l_cbrt = _mm256_fmsub_ps(_mm256_set1_ps(116.0F), fy, _mm256_set1_ps(16.0F));
  const __m256 l_lin = _mm256_mul_ps(_mm256_set1_ps(903.3F), y);
  const __m256 above = _mm256_cmp_ps(y, _mm256_set1_ps(kThreshold), _CMP_GT_OQ);
  _mm256_storeu_ps(L, _mm256_blendv_ps(l_lin, l_cbrt, above));
  _mm256_storeu_ps(a, _mm256_mul_ps(_mm256_set1_ps(500.0F), _mm256_sub_ps(fx, fy)));
  _mm256_storeu_ps(b, _mm256_mul_ps(_mm256_set1_ps(200.0F), _mm256_sub_ps(fy, fz)));
}

EASEL_AVX2 void convert_avx2(const cv::Vec3b* bgr, std::size_t n, float* L, float* a, float* b) {
  const auto& lin = linear_table();
  alignas(32) float rl[8], gl[8], bl[8];
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    for (int l = 0; l < 8; ++l) {
      bl[l] = lin[bgr[i + l][0]];
      gl[l] = lin[bgr[i + l][1]];
      rl[l] = lin[bgr[i + l][2]];
    }
    lab_of_linear8(rl, gl, bl, L + i, a + i, b + i);
  }
  convert_portable(bgr + i, n - i, L + i, a + i, b + i);
}

// linear_of_level for 8 levels: the table's two entries by gathers.
EASEL_AVX2 inline void linear_of_level8(const float* levels, float* out) {
  const float* lin = linear_table().data();
  const __m256 v = _mm256_min_ps(_mm256_max_ps(_mm256_loadu_ps(levels), _mm256_setzero_ps()),
                                 _mm256_set1_ps(255.0F));
  const __m256i i = _mm256_min_epi32(_mm256_cvttps_epi32(v), _mm256_set1_epi32(254));
  const __m256 t = _mm256_sub_ps(v, _mm256_cvtepi32_ps(i));
  const __m256 lo = _mm256_i32gather_ps(lin, i, 4);
  const __m256 hi = _mm256_i32gather_ps(lin + 1, i, 4);
  _mm256_store_ps(out, _mm256_add_ps(lo, _mm256_mul_ps(_mm256_sub_ps(hi, lo), t)));
}

EASEL_AVX2 void convert_levels_avx2(const float* r, const float* g, const float* b, std::size_t n,
                                    float* L, float* a, float* bb) {
  alignas(32) float rl[8], gl[8], bl[8];
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    linear_of_level8(r + i, rl);
    linear_of_level8(g + i, gl);
    linear_of_level8(b + i, bl);
    lab_of_linear8(rl, gl, bl, L + i, a + i, bb + i);
  }
  for (; i < n; ++i) {
    lab_of_linear(linear_of_level(r[i]), linear_of_level(g[i]), linear_of_level(b[i]), L + i, a + i,
                  bb + i);
  }
}

// The 8-bit level of a linear value is the k with boundary[k] <= v < boundary[k + 1], where
// boundary[k] is the linear value of the encoded level k - 1/2: the double formula rounded. A
// table over 4096 equal steps of linear light gives the level at each step's start; the sRGB curve
// is steepest at 0 (12.92 × 255 levels per unit), 0.8 levels a step, so the loop below moves up
// at most once.
constexpr int kLevelSteps = 4096;

struct LevelTable {
  std::array<float, 257> boundary{};
  std::array<std::uint8_t, kLevelSteps + 1> at_step{};
};

const LevelTable& level_table() {
  static const LevelTable table = [] {
    LevelTable t;
    t.boundary[0] = 0.0F;
    for (int k = 1; k < 256; ++k) {
      const double v = (k - 0.5) / 255.0;
      t.boundary[static_cast<std::size_t>(k)] =
          static_cast<float>(v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4));
    }
    t.boundary[256] = 2.0F;  // above every clipped value
    std::size_t k = 0;
    for (int s = 0; s <= kLevelSteps; ++s) {
      const float v = static_cast<float>(s) / kLevelSteps;
      while (v >= t.boundary[k + 1])
        ++k;
      t.at_step[static_cast<std::size_t>(s)] = static_cast<std::uint8_t>(k);
    }
    return t;
  }();
  return table;
}

std::uint8_t level_of_linear(float v) {
  if (!(v > 0.0F)) return 0;  // NaN too
  if (v >= 1.0F) return 255;
  const LevelTable& t = level_table();
  // v × 4096 is exact in float, so the step's start is at or below v.
  std::size_t k = t.at_step[static_cast<std::size_t>(v * kLevelSteps)];
  while (v >= t.boundary[k + 1])
    ++k;
  return static_cast<std::uint8_t>(k);
}

float inverse_f_lab(float f) {
  return f <= kFThreshold ? (f - kBias) / kSlope : f * f * f;
}

cv::Vec3b bgr_of_lab(const cv::Vec3f& lab) {
  float y = 0.0F;
  float fy = 0.0F;
  if (lab[0] <= kLThreshold) {
    y = lab[0] / 903.3F;
    fy = kSlope * y + kBias;
  } else {
    fy = (lab[0] + 16.0F) / 116.0F;
    y = fy * fy * fy;
  }
  const float x = inverse_f_lab(lab[1] / 500.0F + fy);
  const float z = inverse_f_lab(fy - lab[2] / 200.0F);
  const float r = kInverse[0] * x + kInverse[1] * y + kInverse[2] * z;
  const float g = kInverse[3] * x + kInverse[4] * y + kInverse[5] * z;
  const float b = kInverse[6] * x + kInverse[7] * y + kInverse[8] * z;
  return {level_of_linear(b), level_of_linear(g), level_of_linear(r)};
}

bool use_avx2() {
  static const bool avx2 =
      __builtin_cpu_supports("avx2") != 0 && __builtin_cpu_supports("fma") != 0;
  return avx2;
}

}  // namespace

void bgr_to_lab_planes_portable(const cv::Vec3b* bgr, std::size_t n, float* L, float* a, float* b) {
  convert_portable(bgr, n, L, a, b);
}

void bgr_to_lab_planes(const cv::Vec3b* bgr, std::size_t n, float* L, float* a, float* b) {
  if (use_avx2()) {
    convert_avx2(bgr, n, L, a, b);
  } else {
    convert_portable(bgr, n, L, a, b);
  }
}

void srgb_levels_to_lab_planes(const float* r, const float* g, const float* b, std::size_t n,
                               float* L, float* a, float* bb) {
  if (use_avx2()) {
    convert_levels_avx2(r, g, b, n, L, a, bb);
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    lab_of_linear(linear_of_level(r[i]), linear_of_level(g[i]), linear_of_level(b[i]), L + i, a + i,
                  bb + i);
  }
}

void bgr_to_lab_pixels(const cv::Vec3b* bgr, std::size_t n, cv::Vec3f* lab) {
  // Planes a chunk at a time, for the 8-wide path, then interleaved.
  constexpr std::size_t kChunk = 512;
  alignas(32) std::array<float, kChunk> L{};
  alignas(32) std::array<float, kChunk> a{};
  alignas(32) std::array<float, kChunk> b{};
  for (std::size_t i = 0; i < n; i += kChunk) {
    const std::size_t m = std::min(kChunk, n - i);
    bgr_to_lab_planes(bgr + i, m, L.data(), a.data(), b.data());
    for (std::size_t j = 0; j < m; ++j)
      lab[i + j] = {L[j], a[j], b[j]};
  }
}

void lab_to_bgr_pixels(const cv::Vec3f* lab, std::size_t n, cv::Vec3b* bgr) {
  for (std::size_t i = 0; i < n; ++i)
    bgr[i] = bgr_of_lab(lab[i]);
}

}  // namespace easel::perception::detail
