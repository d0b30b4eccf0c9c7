// Reference implementation of the clustering loops: plain C++, one point at a time.

#include <limits>

#include "clustering_kernels.hpp"

namespace easel::perception::detail {
namespace {

struct Nearest {
  int index;
  float d2;
};

Nearest nearest_of(float x0, float x1, float x2, const CentreTable& c) {
  Nearest best{0, std::numeric_limits<float>::infinity()};
  for (int m = 0; m < c.size(); ++m) {
    const float d = squared_distance(x0, x1, x2, c.c0()[m], c.c1()[m], c.c2()[m]);
    if (d < best.d2) best = {m, d};
  }
  return best;
}

double nearest_range(const ColourPoints& p, std::size_t begin, std::size_t end,
                     const CentreTable& c, std::uint8_t* labels, float* d2) {
  double sse = 0.0;
  for (std::size_t i = begin; i < end; ++i) {
    const Nearest n = nearest_of(p.c0[i], p.c1[i], p.c2[i], c);
    if (labels != nullptr) labels[i - begin] = static_cast<std::uint8_t>(n.index);
    if (d2 != nullptr) d2[i - begin] = n.d2;
    sse += n.d2;
  }
  return sse;
}

std::size_t first_beyond(const ColourPoints& p, std::size_t begin, std::size_t end,
                         const CentreTable& c, float threshold, float* d2) {
  for (std::size_t i = begin; i < end; ++i) {
    const Nearest n = nearest_of(p.c0[i], p.c1[i], p.c2[i], c);
    if (n.d2 > threshold) {
      *d2 = n.d2;
      return i;
    }
  }
  return end;
}

std::size_t relax_and_argmax(const ColourPoints& p, const ColourVec& c, float* dmin) {
  std::size_t arg = 0;
  float best = -1.0F;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const float d = squared_distance(p.c0[i], p.c1[i], p.c2[i], c[0], c[1], c[2]);
    if (d < dmin[i]) dmin[i] = d;
    if (dmin[i] > best) {
      best = dmin[i];
      arg = i;
    }
  }
  return arg;
}

void online_pass(const ColourPoints& p, const float* weights, bool reverse, CentreTable& c,
                 std::vector<float>& counts) {
  const std::size_t n = p.size();
  for (std::size_t step = 0; step < n; ++step) {
    const std::size_t i = reverse ? n - 1 - step : step;
    const Nearest best = nearest_of(p.c0[i], p.c1[i], p.c2[i], c);
    const int m = best.index;
    const float w = weights != nullptr ? weights[i] : 1.0F;
    counts[m] += w;
    const float inv = w / counts[m];
    c.c0()[m] += (p.c0[i] - c.c0()[m]) * inv;
    c.c1()[m] += (p.c1[i] - c.c1()[m]) * inv;
    c.c2()[m] += (p.c2[i] - c.c2()[m]) * inv;
  }
}

}  // namespace

const Kernels& portable_kernels() {
  static const Kernels k{nearest_range, first_beyond, relax_and_argmax, online_pass};
  return k;
}

const Kernels& kernels() {
  static const Kernels& chosen = avx2_kernels() != nullptr ? *avx2_kernels() : portable_kernels();
  return chosen;
}

}  // namespace easel::perception::detail
