#pragma once
// The inner loops of colour clustering, in two builds with identical results: portable C++ and
// AVX2 (chosen at run time). Distances are computed as ((dx·dx + dy·dy) + dz·dz) without FMA
// contraction in both, so both builds pick the same centres, bit for bit; the tests compare them.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "easel/perception/colour_clustering.hpp"

namespace easel::perception::detail {

/// Far enough that no real colour is ever nearest to it; its square still fits a float.
inline constexpr float kFarAway = 1e15F;

/// Centres channel-planar, padded to a multiple of 8 lanes with far-away entries.
class CentreTable {
 public:
  /// Room for `capacity` centres (sub-MDC grows the table up to k).
  CentreTable(std::span<const ColourVec> centres, int capacity);
  [[nodiscard]] int size() const { return size_; }
  [[nodiscard]] int padded() const { return static_cast<int>(c0_.size()); }
  void set(int m, const ColourVec& c);
  void push_back(const ColourVec& c);
  [[nodiscard]] ColourVec at(int m) const { return {c0_[m], c1_[m], c2_[m]}; }
  [[nodiscard]] std::vector<ColourVec> to_vector() const;
  [[nodiscard]] const float* c0() const { return c0_.data(); }
  [[nodiscard]] const float* c1() const { return c1_.data(); }
  [[nodiscard]] const float* c2() const { return c2_.data(); }
  float* c0() { return c0_.data(); }
  float* c1() { return c1_.data(); }
  float* c2() { return c2_.data(); }

 private:
  int size_ = 0;
  std::vector<float> c0_, c1_, c2_;
};

inline float squared_distance(float x0, float x1, float x2, float y0, float y1, float y2) {
  const float d0 = x0 - y0;
  const float d1 = x1 - y1;
  const float d2 = x2 - y2;
  return (d0 * d0 + d1 * d1) + d2 * d2;
}

struct Kernels {
  /// Nearest centre (lowest index on ties) of points [begin, end): labels and/or squared distances
  /// (either may be null). Returns the sum of squared distances.
  double (*nearest_range)(const ColourPoints& points, std::size_t begin, std::size_t end,
                          const CentreTable& centres, std::uint8_t* labels, float* d2);
  /// The first point in [begin, end) whose squared distance to its nearest centre exceeds
  /// `threshold` (end when none); its squared distance goes to *d2.
  std::size_t (*first_beyond)(const ColourPoints& points, std::size_t begin, std::size_t end,
                              const CentreTable& centres, float threshold, float* d2);
  /// dmin[i] = min(dmin[i], |p_i − c|²) for all points; returns the first index of the largest
  /// dmin.
  std::size_t (*relax_and_argmax)(const ColourPoints& points, const ColourVec& c, float* dmin);
  /// One online K-means pass (raster or reverse raster order) updating centres and counts. With
  /// `weights` (null = 1 each), point i stands for weights[i] identical consecutive pixels: the
  /// centre moves by w/(n + w) of the way, exactly where w single steps would take it.
  void (*online_pass)(const ColourPoints& points, const float* weights, bool reverse,
                      CentreTable& centres, std::vector<float>& counts);
};

[[nodiscard]] const Kernels& portable_kernels();
/// nullptr when the machine lacks AVX2.
[[nodiscard]] const Kernels* avx2_kernels();
/// AVX2 when available, else portable.
[[nodiscard]] const Kernels& kernels();

}  // namespace easel::perception::detail
