// AVX2 build of the clustering loops. Batch loops handle 8 points per register against one
// broadcast centre at a time. The online K-means pass is inherently sequential (each pixel moves a
// centre the next pixel sees), so it vectorises what does not depend on the order: for a block of 8
// pixels the batch loop finds each pixel's nearest and second-nearest centre as the centres stand
// at the block's start; the pixels are then visited in order, and only the (at most 8) centres
// moved earlier in the block need exact distances. Results equal the portable loops bit for bit
// (same distance arithmetic, same lowest-index tie rule).

#include <immintrin.h>

#include <bit>
#include <limits>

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

EASEL_AVX2 double nearest_range(const ColorPoints& p, std::size_t begin, std::size_t end,
                                const CentreTable& c, std::uint8_t* labels, float* d2) {
  const int k = c.size();
  const float* c0 = c.c0();
  const float* c1 = c.c1();
  const float* c2 = c.c2();
  __m256d sse_lo = _mm256_setzero_pd();
  __m256d sse_hi = _mm256_setzero_pd();
  std::size_t i = begin;
  alignas(32) int idx[8];
  for (; i + 8 <= end; i += 8) {
    const __m256 x0 = _mm256_loadu_ps(p.c0.data() + i);
    const __m256 x1 = _mm256_loadu_ps(p.c1.data() + i);
    const __m256 x2 = _mm256_loadu_ps(p.c2.data() + i);
    __m256 best = _mm256_set1_ps(std::numeric_limits<float>::infinity());
    __m256 best_index = _mm256_setzero_ps();
    for (int m = 0; m < k; ++m) {
      const __m256 d = sqdist8(x0, x1, x2, _mm256_broadcast_ss(c0 + m), _mm256_broadcast_ss(c1 + m),
                               _mm256_broadcast_ss(c2 + m));
      const __m256 closer = _mm256_cmp_ps(d, best, _CMP_LT_OQ);
      best = _mm256_blendv_ps(best, d, closer);
      best_index = _mm256_blendv_ps(best_index, _mm256_set1_ps(static_cast<float>(m)), closer);
    }
    if (labels != nullptr) {
      _mm256_store_si256(reinterpret_cast<__m256i*>(idx), _mm256_cvttps_epi32(best_index));
      for (int l = 0; l < 8; ++l)
        labels[i - begin + l] = static_cast<std::uint8_t>(idx[l]);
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

EASEL_AVX2 std::size_t first_beyond(const ColorPoints& p, std::size_t begin, std::size_t end,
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

EASEL_AVX2 std::size_t relax_and_argmax(const ColorPoints& p, const ColorVec& c, float* dmin) {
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

// Exact nearest centre of x given the block's top-2 (computed before any centre in `dirty` moved).
inline Nearest nearest_with_dirty(float x0, float x1, float x2, const CentreTable& c, float d1,
                                  int b1, float d2, int b2, const int* dirty, int dirty_count,
                                  unsigned dirty_mask_small) {
  auto is_dirty = [&](int j) {
    if (j < 32) return ((dirty_mask_small >> j) & 1U) != 0;
    for (int q = 0; q < dirty_count; ++q) {
      if (dirty[q] == j) return true;
    }
    return false;
  };
  Nearest best{0, std::numeric_limits<float>::infinity()};
  if (!is_dirty(b1)) {
    best = {b1, d1};
  } else if (!is_dirty(b2)) {
    best = {b2, d2};
  } else {
    return nearest_scalar(x0, x1, x2, c);  // both top candidates moved: search everything
  }
  for (int q = 0; q < dirty_count; ++q) {
    const int j = dirty[q];
    const float d = squared_distance(x0, x1, x2, c.c0()[j], c.c1()[j], c.c2()[j]);
    if (d < best.d2 || (d == best.d2 && j < best.index)) best = {j, d};
  }
  return best;
}

EASEL_AVX2 void online_pass(const ColorPoints& p, bool reverse, CentreTable& c,
                            std::vector<float>& counts) {
  // Blocks of 8 pixels in visiting order. For each block the batch loop finds every pixel's nearest
  // and second-nearest centre as the centres stand at the block's start; then the pixels are
  // visited one by one, and only the centres moved earlier in the block ("dirty", at most 8) need
  // exact distances.
  const std::size_t n = p.size();
  const int k = c.size();
  const float* c0 = c.c0();
  const float* c1 = c.c1();
  const float* c2 = c.c2();
  alignas(32) float D1[8], D2[8], B1[8], B2[8], X0[8], X1[8], X2[8];
  const __m256 inf = _mm256_set1_ps(std::numeric_limits<float>::infinity());
  std::size_t done = 0;
  while (n - done >= 8) {
    // Lanes hold points [lo, lo + 8); forward visits lanes 0..7, reverse visits 7..0.
    const std::size_t lo = reverse ? n - done - 8 : done;
    const __m256 x0 = _mm256_loadu_ps(p.c0.data() + lo);
    const __m256 x1 = _mm256_loadu_ps(p.c1.data() + lo);
    const __m256 x2 = _mm256_loadu_ps(p.c2.data() + lo);
    __m256 d1 = inf, d2 = inf, b1 = _mm256_setzero_ps(), b2 = _mm256_setzero_ps();
    for (int m = 0; m < k; ++m) {
      const __m256 d = sqdist8(x0, x1, x2, _mm256_broadcast_ss(c0 + m), _mm256_broadcast_ss(c1 + m),
                               _mm256_broadcast_ss(c2 + m));
      const __m256 idx = _mm256_set1_ps(static_cast<float>(m));
      const __m256 first = _mm256_cmp_ps(d, d1, _CMP_LT_OQ);
      const __m256 second = _mm256_cmp_ps(d, d2, _CMP_LT_OQ);
      // New best: the old best becomes second. Else a new second.
      d2 = _mm256_blendv_ps(_mm256_blendv_ps(d2, d, second), d1, first);
      b2 = _mm256_blendv_ps(_mm256_blendv_ps(b2, idx, second), b1, first);
      d1 = _mm256_blendv_ps(d1, d, first);
      b1 = _mm256_blendv_ps(b1, idx, first);
    }
    _mm256_store_ps(D1, d1);
    _mm256_store_ps(D2, d2);
    _mm256_store_ps(B1, b1);
    _mm256_store_ps(B2, b2);
    _mm256_store_ps(X0, x0);
    _mm256_store_ps(X1, x1);
    _mm256_store_ps(X2, x2);
    int dirty[8];
    int dirty_count = 0;
    unsigned dirty_small = 0;
    for (int t = 0; t < 8; ++t) {
      const int l = reverse ? 7 - t : t;
      const Nearest w =
          nearest_with_dirty(X0[l], X1[l], X2[l], c, D1[l], static_cast<int>(B1[l]), D2[l],
                             static_cast<int>(B2[l]), dirty, dirty_count, dirty_small);
      const int m = w.index;
      counts[m] += 1.0F;
      const float inv = 1.0F / counts[m];
      c.c0()[m] += (X0[l] - c.c0()[m]) * inv;
      c.c1()[m] += (X1[l] - c.c1()[m]) * inv;
      c.c2()[m] += (X2[l] - c.c2()[m]) * inv;
      bool known = false;
      for (int q = 0; q < dirty_count; ++q)
        known = known || dirty[q] == m;
      if (!known) {
        dirty[dirty_count++] = m;
        if (m < 32) dirty_small |= 1U << m;
      }
    }
    done += 8;
  }
  for (; done < n; ++done) {
    const std::size_t i = reverse ? n - 1 - done : done;
    const Nearest w = nearest_scalar(p.c0[i], p.c1[i], p.c2[i], c);
    const int m = w.index;
    counts[m] += 1.0F;
    const float inv = 1.0F / counts[m];
    c.c0()[m] += (p.c0[i] - c.c0()[m]) * inv;
    c.c1()[m] += (p.c1[i] - c.c1()[m]) * inv;
    c.c2()[m] += (p.c2[i] - c.c2()[m]) * inv;
  }
}

}  // namespace

const Kernels* avx2_kernels() {
  static const Kernels k{nearest_range, first_beyond, relax_and_argmax, online_pass};
  static const bool supported = __builtin_cpu_supports("avx2") != 0;
  return supported ? &k : nullptr;
}

}  // namespace easel::perception::detail
