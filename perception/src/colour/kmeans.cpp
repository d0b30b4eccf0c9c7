// Online (MacQueen) and batch (Lloyd) K-means, and the final nearest-centre assignment.

#include <cmath>
#include <stdexcept>
#include <string>

#include "clustering_kernels.hpp"

namespace easel::perception {

ColourPoints make_colour_points(std::span<const ColourVec> colours) {
  ColourPoints p;
  p.c0.reserve(colours.size());
  p.c1.reserve(colours.size());
  p.c2.reserve(colours.size());
  for (const ColourVec& c : colours) {
    p.c0.push_back(c[0]);
    p.c1.push_back(c[1]);
    p.c2.push_back(c[2]);
  }
  return p;
}

bool clustering_uses_simd() {
  return detail::avx2_kernels() != nullptr;
}

namespace {

void check_weights(const ColourPoints& points, std::span<const float> weights, const char* who) {
  if (weights.size() != points.size()) {
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(weights.size()) +
                                " weights for " + std::to_string(points.size()) + " points");
  }
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (!(weights[i] > 0.0F) || !std::isfinite(weights[i])) {
      throw std::invalid_argument(std::string(who) + ": weights[" + std::to_string(i) +
                                  "] must be finite and positive (got " +
                                  std::to_string(weights[i]) + ")");
    }
  }
}

}  // namespace

void online_kmeans(const ColourPoints& points, std::vector<ColourVec>& centres,
                   const OnlineKmeansOptions& options) {
  online_kmeans(points, {}, centres, options);
}

void online_kmeans(const ColourPoints& points, std::span<const float> weights,
                   std::vector<ColourVec>& centres, const OnlineKmeansOptions& options) {
  if (!weights.empty()) check_weights(points, weights, "online_kmeans");
  if (options.passes < 0) {
    throw std::invalid_argument("online_kmeans: passes must be >= 0 (got " +
                                std::to_string(options.passes) + ")");
  }
  if (centres.empty() || centres.size() > 256) {
    throw std::invalid_argument("online_kmeans: needs 1..256 centres (got " +
                                std::to_string(centres.size()) + ")");
  }
  detail::CentreTable table(centres, static_cast<int>(centres.size()));
  const float start = options.counts == CountPolicy::kRestartAtZero ? 0.0F : 1.0F;
  std::vector<float> counts(centres.size(), start);
  for (int pass = 0; pass < options.passes; ++pass) {
    if (pass > 0 && options.counts != CountPolicy::kAccumulate)
      counts.assign(centres.size(), start);
    const bool reverse = options.order == PassOrder::kForwardBackward && pass % 2 == 1;
    detail::kernels().online_pass(points, weights.empty() ? nullptr : weights.data(), reverse,
                                  table, counts);
  }
  centres = table.to_vector();
}

int lloyd_kmeans(const ColourPoints& points, std::vector<ColourVec>& centres,
                 const LloydOptions& options) {
  return lloyd_kmeans(points, {}, centres, options);
}

int lloyd_kmeans(const ColourPoints& points, std::span<const float> weights,
                 std::vector<ColourVec>& centres, const LloydOptions& options) {
  if (!weights.empty()) check_weights(points, weights, "lloyd_kmeans");
  if (centres.empty() || centres.size() > 256) {
    throw std::invalid_argument("lloyd_kmeans: needs 1..256 centres (got " +
                                std::to_string(centres.size()) + ")");
  }
  const std::size_t n = points.size();
  const std::size_t k = centres.size();
  std::vector<std::uint8_t> labels(n);
  constexpr std::size_t kSets = 4;
  std::vector<double> sums;
  int iteration = 0;
  while (iteration < options.max_iterations) {
    ++iteration;
    const detail::CentreTable table(centres, static_cast<int>(k));
    detail::kernels().nearest_range(points, 0, n, table, labels.data(), nullptr);
    // Neighbouring pixels mostly share a label, and adding into the same sums back to back makes
    // every addition wait for the previous one: four interleaved sets of sums break that chain.
    sums.assign(4 * kSets * k, 0.0);
    if (weights.empty()) {
      for (std::size_t i = 0; i < n; ++i) {
        double* s = &sums[4 * (kSets * labels[i] + (i % kSets))];
        s[0] += points.c0[i];
        s[1] += points.c1[i];
        s[2] += points.c2[i];
        s[3] += 1.0;
      }
    } else {
      for (std::size_t i = 0; i < n; ++i) {
        double* s = &sums[4 * (kSets * labels[i] + (i % kSets))];
        const double w = weights[i];
        s[0] += w * points.c0[i];
        s[1] += w * points.c1[i];
        s[2] += w * points.c2[i];
        s[3] += w;
      }
    }
    for (std::size_t m = 0; m < k; ++m) {
      double* total = &sums[4 * kSets * m];
      for (std::size_t set = 1; set < kSets; ++set) {
        for (std::size_t c = 0; c < 4; ++c)
          total[c] += total[4 * set + c];
      }
    }
    float moved = 0.0F;
    for (std::size_t m = 0; m < k; ++m) {
      const double* s = &sums[4 * kSets * m];
      if (s[3] == 0.0) continue;  // an empty cluster keeps its centre
      const ColourVec c{static_cast<float>(s[0] / s[3]), static_cast<float>(s[1] / s[3]),
                        static_cast<float>(s[2] / s[3])};
      const float d = std::sqrt(
          detail::squared_distance(c[0], c[1], c[2], centres[m][0], centres[m][1], centres[m][2]));
      moved = std::max(moved, d);
      centres[m] = c;
    }
    if (moved <= options.tolerance) break;
  }
  return iteration;
}

double assign_nearest(const ColourPoints& points, std::span<const ColourVec> centres,
                      std::span<std::uint8_t> labels) {
  if (centres.empty() || centres.size() > 256) {
    throw std::invalid_argument("assign_nearest: needs 1..256 centres (got " +
                                std::to_string(centres.size()) + ")");
  }
  if (labels.size() != points.size()) {
    throw std::invalid_argument("assign_nearest: labels has " + std::to_string(labels.size()) +
                                " entries for " + std::to_string(points.size()) + " points");
  }
  const detail::CentreTable table(centres, static_cast<int>(centres.size()));
  return detail::kernels().nearest_range(points, 0, points.size(), table, labels.data(), nullptr);
}

}  // namespace easel::perception
