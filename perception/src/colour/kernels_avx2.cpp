// AVX2 build of the clustering loops. Batch loops handle 8 points per register against one
// broadcast centre at a time. The online K-means pass is inherently sequential (each pixel moves a
// centre the next pixel sees), so it vectorises what does not depend on the order: for a block of 8
// pixels the batch loop finds each pixel's nearest and second-nearest centre as the centres stand
// at the block's start; the pixels are then visited in order, and only the (at most 8) centres
// moved earlier in the block need exact distances. Results equal the portable loops bit for bit
// (same distance arithmetic, same lowest-index tie rule).

#include <immintrin.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <vector>

#include "clustering_kernels.hpp"

#define EASEL_AVX2 __attribute__((target("avx2")))

namespace easel::perception::detail {
namespace {

EASEL_AVX2 inline __m256 sqdist8(__m256 x0, __m256 x1, __m256 x2, __m256 y0, __m256 y1, __m256 y2) {
  const __m256 d0 = _mm256_sub_ps(x0, y0);
  const __m256 d1 = _mm256_sub_ps(x1, y1);
  const __m256 d2 = _mm256_sub_ps(x2, y2);
  return _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(d0, d0), _mm256_mul_ps(d1, d1)),
                       _mm256_mul_ps(d2, d2));
}

// All lanes get the maximum of the 8.
EASEL_AVX2 inline __m256 hmax8(__m256 v) {
  v = _mm256_max_ps(v, _mm256_permute2f128_ps(v, v, 1));
  v = _mm256_max_ps(v, _mm256_shuffle_ps(v, v, _MM_SHUFFLE(1, 0, 3, 2)));
  return _mm256_max_ps(v, _mm256_shuffle_ps(v, v, _MM_SHUFFLE(2, 3, 0, 1)));
}

struct Nearest {
  int index;
  float d2;
};

Nearest nearest_scalar(float x0, float x1, float x2, const CentreTable& c) {
  Nearest best{0, std::numeric_limits<float>::infinity()};
  for (int m = 0; m < c.size(); ++m) {
    const float d = squared_distance(x0, x1, x2, c.c0()[m], c.c1()[m], c.c2()[m]);
    if (d < best.d2) best = {m, d};
  }
  return best;
}

// Squared radius of the ball around each centre inside which it is certainly the nearest: a point
// closer to c_w than half the distance from c_w to any other centre is closer to c_w than to every
// other centre, strictly (triangle inequality: |x − c_j| ≥ |c_w − c_j| − |x − c_w|). The radius is
// shrunk by 0.1 %, far more than the few ulps a float distance can be off, so that a point passing
// the test is the one the exhaustive search would pick, tie rule included.
void safe_radii(const CentreTable& c, float* radius2) {
  const int k = c.size();
  for (int w = 0; w < k; ++w) {
    double nearest = std::numeric_limits<double>::infinity();
    for (int j = 0; j < k; ++j) {
      if (j == w) continue;
      const double d0 = static_cast<double>(c.c0()[w]) - c.c0()[j];
      const double d1 = static_cast<double>(c.c1()[w]) - c.c1()[j];
      const double d2 = static_cast<double>(c.c2()[w]) - c.c2()[j];
      nearest = std::min(nearest, d0 * d0 + d1 * d1 + d2 * d2);
    }
    radius2[w] = static_cast<float>(0.25 * nearest * (0.999 * 0.999));
  }
}

EASEL_AVX2 double nearest_range(const ColourPoints& p, std::size_t begin, std::size_t end,
                                const CentreTable& c, std::uint8_t* labels, float* d2) {
  const int k = c.size();
  const float* c0 = c.c0();
  const float* c1 = c.c1();
  const float* c2 = c.c2();
  // Neighbouring pixels mostly share their nearest centre: each block of 8 first tries the
  // previous block's last winner and skips the exhaustive search when all 8 lie in its safe ball.
  std::vector<float> radius2(static_cast<std::size_t>(k));
  safe_radii(c, radius2.data());
  int candidate = 0;
  __m256d sse_lo = _mm256_setzero_pd();
  __m256d sse_hi = _mm256_setzero_pd();
  std::size_t i = begin;
  alignas(32) int idx[8];
  for (; i + 8 <= end; i += 8) {
    const __m256 x0 = _mm256_loadu_ps(p.c0.data() + i);
    const __m256 x1 = _mm256_loadu_ps(p.c1.data() + i);
    const __m256 x2 = _mm256_loadu_ps(p.c2.data() + i);
    __m256 best = sqdist8(x0, x1, x2, _mm256_broadcast_ss(c0 + candidate),
                          _mm256_broadcast_ss(c1 + candidate), _mm256_broadcast_ss(c2 + candidate));
    const __m256 inside =
        _mm256_cmp_ps(best, _mm256_broadcast_ss(radius2.data() + candidate), _CMP_LT_OQ);
    if (_mm256_movemask_ps(inside) == 0xFF) {
      if (labels != nullptr) {
        std::fill_n(labels + (i - begin), 8, static_cast<std::uint8_t>(candidate));
      }
    } else {
      best = _mm256_set1_ps(std::numeric_limits<float>::infinity());
      __m256 best_index = _mm256_setzero_ps();
      for (int m = 0; m < k; ++m) {
        const __m256 d = sqdist8(x0, x1, x2, _mm256_broadcast_ss(c0 + m),
                                 _mm256_broadcast_ss(c1 + m), _mm256_broadcast_ss(c2 + m));
        const __m256 closer = _mm256_cmp_ps(d, best, _CMP_LT_OQ);
        best = _mm256_blendv_ps(best, d, closer);
        best_index = _mm256_blendv_ps(best_index, _mm256_set1_ps(static_cast<float>(m)), closer);
      }
      _mm256_store_si256(reinterpret_cast<__m256i*>(idx), _mm256_cvttps_epi32(best_index));
      if (labels != nullptr) {
        for (int l = 0; l < 8; ++l)
          labels[i - begin + l] = static_cast<std::uint8_t>(idx[l]);
      }
      candidate = idx[7];
    }
    if (d2 != nullptr) _mm256_storeu_ps(d2 + (i - begin), best);
    sse_lo = _mm256_add_pd(sse_lo, _mm256_cvtps_pd(_mm256_castps256_ps128(best)));
    sse_hi = _mm256_add_pd(sse_hi, _mm256_cvtps_pd(_mm256_extractf128_ps(best, 1)));
  }
  alignas(32) double parts[4];
  _mm256_store_pd(parts, _mm256_add_pd(sse_lo, sse_hi));
  double sse = (parts[0] + parts[1]) + (parts[2] + parts[3]);
  for (; i < end; ++i) {
    const Nearest n = nearest_scalar(p.c0[i], p.c1[i], p.c2[i], c);
    if (labels != nullptr) labels[i - begin] = static_cast<std::uint8_t>(n.index);
    if (d2 != nullptr) d2[i - begin] = n.d2;
    sse += n.d2;
  }
  return sse;
}

EASEL_AVX2 std::size_t first_beyond(const ColourPoints& p, std::size_t begin, std::size_t end,
                                    const CentreTable& c, float threshold, float* d2) {
  const int k = c.size();
  const float* c0 = c.c0();
  const float* c1 = c.c1();
  const float* c2 = c.c2();
  const __m256 limit = _mm256_set1_ps(threshold);
  std::size_t i = begin;
  alignas(32) float lanes[8];
  for (; i + 8 <= end; i += 8) {
    const __m256 x0 = _mm256_loadu_ps(p.c0.data() + i);
    const __m256 x1 = _mm256_loadu_ps(p.c1.data() + i);
    const __m256 x2 = _mm256_loadu_ps(p.c2.data() + i);
    __m256 best = _mm256_set1_ps(std::numeric_limits<float>::infinity());
    for (int m = 0; m < k; ++m) {
      best = _mm256_min_ps(best, sqdist8(x0, x1, x2, _mm256_broadcast_ss(c0 + m),
                                         _mm256_broadcast_ss(c1 + m), _mm256_broadcast_ss(c2 + m)));
    }
    const int hits = _mm256_movemask_ps(_mm256_cmp_ps(best, limit, _CMP_GT_OQ));
    if (hits != 0) {
      const int lane = std::countr_zero(static_cast<unsigned>(hits));
      _mm256_store_ps(lanes, best);
      *d2 = lanes[lane];
      return i + static_cast<std::size_t>(lane);
    }
  }
  for (; i < end; ++i) {
    const Nearest n = nearest_scalar(p.c0[i], p.c1[i], p.c2[i], c);
    if (n.d2 > threshold) {
      *d2 = n.d2;
      return i;
    }
  }
  return end;
}

EASEL_AVX2 std::size_t relax_and_argmax(const ColourPoints& p, const ColourVec& c, float* dmin) {
  const std::size_t n = p.size();
  const __m256 y0 = _mm256_set1_ps(c[0]);
  const __m256 y1 = _mm256_set1_ps(c[1]);
  const __m256 y2 = _mm256_set1_ps(c[2]);
  __m256 best = _mm256_set1_ps(-1.0F);
  __m256i best_index = _mm256_setzero_si256();
  __m256i index = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i step = _mm256_set1_epi32(8);
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256 d = sqdist8(_mm256_loadu_ps(p.c0.data() + i), _mm256_loadu_ps(p.c1.data() + i),
                             _mm256_loadu_ps(p.c2.data() + i), y0, y1, y2);
    const __m256 m = _mm256_min_ps(_mm256_loadu_ps(dmin + i), d);
    _mm256_storeu_ps(dmin + i, m);
    const __m256 larger = _mm256_cmp_ps(m, best, _CMP_GT_OQ);
    best = _mm256_blendv_ps(best, m, larger);
    best_index = _mm256_castps_si256(
        _mm256_blendv_ps(_mm256_castsi256_ps(best_index), _mm256_castsi256_ps(index), larger));
    index = _mm256_add_epi32(index, step);
  }
  // Each lane holds its first maximum; the overall first maximum is the smallest index among the
  // lanes that reach the overall maximum.
  alignas(32) float lane_best[8];
  alignas(32) int lane_index[8];
  _mm256_store_ps(lane_best, best);
  _mm256_store_si256(reinterpret_cast<__m256i*>(lane_index), best_index);
  const float top = _mm256_cvtss_f32(hmax8(best));
  float best_value = -1.0F;
  std::size_t arg = 0;
  if (i > 0) {
    best_value = top;
    arg = std::numeric_limits<std::size_t>::max();
    for (int l = 0; l < 8; ++l) {
      if (lane_best[l] == top && static_cast<std::size_t>(lane_index[l]) < arg) {
        arg = static_cast<std::size_t>(lane_index[l]);
      }
    }
  }
  for (; i < n; ++i) {
    const float d = squared_distance(p.c0[i], p.c1[i], p.c2[i], c[0], c[1], c[2]);
    if (d < dmin[i]) dmin[i] = d;
    if (dmin[i] > best_value) {
      best_value = dmin[i];
      arg = i;
    }
  }
  return arg;
}

// Nearest centre of one point by exhaustive search, 8 centres per register; lowest index on ties,
// like the sequential loop (each lane keeps its first minimum; among lanes reaching the overall
// minimum the smallest index wins).
EASEL_AVX2 inline Nearest nearest_exhaustive(float x0, float x1, float x2, const CentreTable& c) {
  const __m256 p0 = _mm256_set1_ps(x0);
  const __m256 p1 = _mm256_set1_ps(x1);
  const __m256 p2 = _mm256_set1_ps(x2);
  __m256 best = _mm256_set1_ps(std::numeric_limits<float>::infinity());
  __m256i best_index = _mm256_setzero_si256();
  __m256i index = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i step = _mm256_set1_epi32(8);
  for (int m = 0; m < c.padded(); m += 8) {
    const __m256 d = sqdist8(p0, p1, p2, _mm256_loadu_ps(c.c0() + m), _mm256_loadu_ps(c.c1() + m),
                             _mm256_loadu_ps(c.c2() + m));
    const __m256 closer = _mm256_cmp_ps(d, best, _CMP_LT_OQ);
    best = _mm256_blendv_ps(best, d, closer);
    best_index = _mm256_castps_si256(
        _mm256_blendv_ps(_mm256_castsi256_ps(best_index), _mm256_castsi256_ps(index), closer));
    index = _mm256_add_epi32(index, step);
  }
  const __m256 top =
      _mm256_sub_ps(_mm256_setzero_ps(), hmax8(_mm256_sub_ps(_mm256_setzero_ps(), best)));
  const int at_top = _mm256_movemask_ps(_mm256_cmp_ps(best, top, _CMP_EQ_OQ));
  alignas(32) int lane_index[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(lane_index), best_index);
  int arg = std::numeric_limits<int>::max();
  for (unsigned bits = static_cast<unsigned>(at_top); bits != 0; bits &= bits - 1)
    arg = std::min(arg, lane_index[std::countr_zero(bits)]);
  return {arg, _mm256_cvtss_f32(top)};
}

// Half the distance from centre w to its nearest other centre, in double precision.
EASEL_AVX2 inline double half_separation(const CentreTable& c, int w) {
  const __m256 y0 = _mm256_broadcast_ss(c.c0() + w);
  const __m256 y1 = _mm256_broadcast_ss(c.c1() + w);
  const __m256 y2 = _mm256_broadcast_ss(c.c2() + w);
  __m256 nearest = _mm256_set1_ps(std::numeric_limits<float>::infinity());
  const __m256i wv = _mm256_set1_epi32(w);
  __m256i index = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i step = _mm256_set1_epi32(8);
  for (int m = 0; m < c.padded(); m += 8) {
    const __m256 d = sqdist8(y0, y1, y2, _mm256_loadu_ps(c.c0() + m), _mm256_loadu_ps(c.c1() + m),
                             _mm256_loadu_ps(c.c2() + m));
    const __m256 self = _mm256_castsi256_ps(_mm256_cmpeq_epi32(index, wv));
    nearest = _mm256_min_ps(nearest, _mm256_blendv_ps(d, nearest, self));
    index = _mm256_add_epi32(index, step);
  }
  const float d2 = -_mm256_cvtss_f32(hmax8(_mm256_sub_ps(_mm256_setzero_ps(), nearest)));
  // The float squared distance may be a few ulps above the true one: take it 1e-5 smaller.
  return 0.5 * std::sqrt(static_cast<double>(d2) * (1.0 - 1e-5));
}

EASEL_AVX2 void online_pass(const ColourPoints& p, const float* weights, bool reverse,
                            CentreTable& c, std::vector<float>& counts) {
  // Each pixel first tries the previous pixel's winner w: when the pixel is closer to c_w than
  // (almost) half the distance from c_w to every other centre, w is its nearest centre (triangle
  // inequality) and the exhaustive search is skipped. The half separations are recorded per centre
  // and kept valid as lower bounds without touching them: a move of any centre by δ shortens any
  // separation by at most δ, so each recorded value is reduced by half the total movement since
  // it was recorded (`drift`). A centre's value is re-recorded when it wins an exhaustive search
  // and has become stale. The margins (0.2 % on the squared test, the movement measured in double
  // from the stored floats) exceed float rounding, so the pass picks exactly the centres the
  // exhaustive loop picks.
  const std::size_t n = p.size();
  const int k = c.size();
  std::vector<double> half_sep(static_cast<std::size_t>(k));
  std::vector<double> drift_at(static_cast<std::size_t>(k), 0.0);
  for (int m = 0; m < k; ++m)
    half_sep[static_cast<std::size_t>(m)] = k > 1 ? half_separation(c, m) : 1e300;
  double drift = 0.0;
  int candidate = 0;
  float* c0 = c.c0();
  float* c1 = c.c1();
  float* c2 = c.c2();
  for (std::size_t step = 0; step < n; ++step) {
    const std::size_t i = reverse ? n - 1 - step : step;
    const float x0 = p.c0[i];
    const float x1 = p.c1[i];
    const float x2 = p.c2[i];
    const auto cu = static_cast<std::size_t>(candidate);
    const float dc = squared_distance(x0, x1, x2, c0[candidate], c1[candidate], c2[candidate]);
    const double safe = half_sep[cu] - (drift - drift_at[cu]);
    Nearest w{candidate, dc};
    if (!(safe > 0.0 && static_cast<double>(dc) < safe * safe * 0.998)) {
      w = nearest_exhaustive(x0, x1, x2, c);
      const auto wu = static_cast<std::size_t>(w.index);
      if (drift - drift_at[wu] > 0.05 * half_sep[wu] && k > 1) {
        half_sep[wu] = half_separation(c, w.index);
        drift_at[wu] = drift;
      }
    }
    const int m = w.index;
    const float weight = weights != nullptr ? weights[i] : 1.0F;
    counts[static_cast<std::size_t>(m)] += weight;
    const float inv = weight / counts[static_cast<std::size_t>(m)];
    const float o0 = c0[m];
    const float o1 = c1[m];
    const float o2 = c2[m];
    c0[m] = o0 + (x0 - o0) * inv;
    c1[m] = o1 + (x1 - o1) * inv;
    c2[m] = o2 + (x2 - o2) * inv;
    const double m0 = static_cast<double>(c0[m]) - o0;
    const double m1 = static_cast<double>(c1[m]) - o1;
    const double m2 = static_cast<double>(c2[m]) - o2;
    drift += 0.5 * std::sqrt(m0 * m0 + m1 * m1 + m2 * m2);
    candidate = m;
  }
}

}  // namespace

const Kernels* avx2_kernels() {
  static const Kernels k{nearest_range, first_beyond, relax_and_argmax, online_pass};
  static const bool supported = __builtin_cpu_supports("avx2") != 0;
  return supported ? &k : nullptr;
}

}  // namespace easel::perception::detail
