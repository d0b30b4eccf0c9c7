// The quality mode's refinement after its MDC start (ALGORITHMS.md §5.6 shows MDC + Lloyd stalls in
// a local optimum about 5 % above k-means++): Lloyd on a regular 1-in-8 subsample, then a few
// relocation moves — the centre whose removal costs least is re-seeded at the worst-fitting pixel
// of the cluster with the largest error, kept only when the error falls — and finally Lloyd on
// every pixel.

#include "quality_refinement.hpp"

#include <limits>

#include "clustering_kernels.hpp"
#include "point_sampling.hpp"

namespace easel::perception::detail {
namespace {

struct ClusterStats {
  std::vector<double>
      removal_cost;  // error increase if the cluster vanished (members → 2nd nearest)
  std::vector<double> sse;
  std::vector<std::size_t> worst;  // member farthest from its centre
  double total = 0.0;
};

ClusterStats cluster_stats(const ColourPoints& s, const std::vector<ColourVec>& c) {
  const std::size_t k = c.size();
  ClusterStats st;
  st.removal_cost.assign(k, 0.0);
  st.sse.assign(k, 0.0);
  st.worst.assign(k, 0);
  std::vector<float> worst_d(k, -1.0F);
  for (std::size_t i = 0; i < s.size(); ++i) {
    float d1 = std::numeric_limits<float>::infinity();
    float d2 = d1;
    std::size_t j1 = 0;
    for (std::size_t j = 0; j < k; ++j) {
      const float d = squared_distance(s.c0[i], s.c1[i], s.c2[i], c[j][0], c[j][1], c[j][2]);
      if (d < d1) {
        d2 = d1;
        d1 = d;
        j1 = j;
      } else if (d < d2) {
        d2 = d;
      }
    }
    st.removal_cost[j1] += static_cast<double>(d2) - d1;
    st.sse[j1] += d1;
    st.total += d1;
    if (d1 > worst_d[j1]) {
      worst_d[j1] = d1;
      st.worst[j1] = i;
    }
  }
  return st;
}

}  // namespace

ColourPoints quality_sample(const ColourPoints& points) {
  return every_nth(points, 8);
}

void refine_for_quality(const ColourPoints& points, const ColourPoints& s,
                        std::vector<ColourVec>& centres, int full_iterations) {
  constexpr int kRelocations = 4;
  LloydOptions coarse;
  coarse.max_iterations = 20;
  coarse.tolerance = 0.02F;
  lloyd_kmeans(s, centres, coarse);
  if (centres.size() > 1) {
    ClusterStats st = cluster_stats(s, centres);
    for (int t = 0; t < kRelocations; ++t) {
      std::size_t drop = 0;
      std::size_t grow = 0;
      for (std::size_t j = 1; j < centres.size(); ++j) {
        if (st.removal_cost[j] < st.removal_cost[drop]) drop = j;
        if (st.sse[j] > st.sse[grow]) grow = j;
      }
      if (drop == grow) break;
      std::vector<ColourVec> trial = centres;
      trial[drop] = s.at(st.worst[grow]);
      LloydOptions local = coarse;
      local.max_iterations = 8;
      lloyd_kmeans(s, trial, local);
      ClusterStats next = cluster_stats(s, trial);
      if (!(next.total < st.total)) break;
      centres = std::move(trial);
      st = std::move(next);
    }
  }
  if (full_iterations > 0) {
    LloydOptions fine;
    fine.max_iterations = full_iterations;
    fine.tolerance = 0.02F;
    lloyd_kmeans(points, centres, fine);
  }
}

}  // namespace easel::perception::detail
