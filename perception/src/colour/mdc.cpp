// Maximum distance clustering, equation (1), in its two costs (ALGORITHMS.md §5.1).

#include <limits>
#include <stdexcept>
#include <string>

#include "clustering_kernels.hpp"

namespace easel::perception {
namespace {

void check_arguments(const ColourPoints& points, int k, std::size_t probe, const char* who) {
  if (k < 1 || k > 256) {
    throw std::invalid_argument(std::string(who) + ": k must be in 1..256 (got " +
                                std::to_string(k) + ")");
  }
  if (points.size() == 0) throw std::invalid_argument(std::string(who) + ": no points");
  if (probe >= points.size()) {
    throw std::invalid_argument(std::string(who) + ": probe index " + std::to_string(probe) +
                                " is outside the " + std::to_string(points.size()) + " points");
  }
}

}  // namespace

std::vector<ColourVec> mdc_centres(const ColourPoints& points, int k, std::size_t probe,
                                   MdcVariant variant) {
  check_arguments(points, k, probe, "mdc_centres");
  const detail::Kernels& kern = detail::kernels();
  const std::size_t n = points.size();
  std::vector<float> dmin(n, std::numeric_limits<float>::infinity());
  // The probe is only a starting point: the first centre is the colour farthest from it.
  const std::size_t first = kern.relax_and_argmax(points, points.at(probe), dmin.data());
  std::vector<ColourVec> centres{points.at(first)};
  if (variant == MdcVariant::kCached) {
    dmin.assign(n, std::numeric_limits<float>::infinity());
    std::size_t next = kern.relax_and_argmax(points, centres.back(), dmin.data());
    while (static_cast<int>(centres.size()) < k && dmin[next] > 0.0F) {
      centres.push_back(points.at(next));
      next = kern.relax_and_argmax(points, centres.back(), dmin.data());
    }
    return centres;
  }
  // Naive: every scan measures each pixel against every centre chosen so far, as the seed did.
  std::vector<float> d2(n);
  while (static_cast<int>(centres.size()) < k) {
    const detail::CentreTable table(centres, static_cast<int>(centres.size()));
    kern.nearest_range(points, 0, n, table, nullptr, d2.data());
    std::size_t arg = 0;
    for (std::size_t i = 1; i < n; ++i) {
      if (d2[i] > d2[arg]) arg = i;
    }
    if (d2[arg] <= 0.0F) break;  // every pixel already equals a centre
    centres.push_back(points.at(arg));
  }
  return centres;
}

std::vector<ColourVec> sub_mdc_centres(const ColourPoints& points, int k, std::size_t probe,
                                       int scans) {
  check_arguments(points, k, probe, "sub_mdc_centres");
  if (scans < 1) {
    throw std::invalid_argument("sub_mdc_centres: scans must be >= 1 (got " +
                                std::to_string(scans) + ")");
  }
  const detail::Kernels& kern = detail::kernels();
  const std::size_t n = points.size();
  std::vector<float> scratch(n, std::numeric_limits<float>::infinity());
  const std::size_t first = kern.relax_and_argmax(points, points.at(probe), scratch.data());
  scratch = {};

  detail::CentreTable table(std::span<const ColourVec>(), k);
  table.push_back(points.at(first));
  // radius[m] = d_max of centre m (squared): its separation when it was created or last replaced.
  // The first centre is never replaced.
  std::vector<float> radius{std::numeric_limits<float>::infinity()};
  int weakest = 0;
  for (int scan = 0; scan < scans; ++scan) {
    bool changed = false;
    std::size_t i = 0;
    while (i < n) {
      // Centres only change at an event; between events the batch kernel scans with fixed
      // centres. An event is a pixel beyond the weakest radius (replace) or, while there is room,
      // any pixel at non-zero distance (add).
      const bool full = table.size() == k;
      const float threshold = full ? radius[weakest] : 0.0F;
      float d2 = 0.0F;
      i = kern.first_beyond(points, i, n, table, threshold, &d2);
      if (i == n) break;
      if (d2 > radius[weakest]) {
        table.set(weakest, points.at(i));
        radius[weakest] = d2;
      } else {
        table.push_back(points.at(i));
        radius.push_back(d2);
      }
      changed = true;
      weakest = 0;
      for (int m = 1; m < table.size(); ++m) {
        if (radius[m] < radius[weakest]) weakest = m;
      }
      ++i;
    }
    if (!changed) break;
  }
  return table.to_vector();
}

std::vector<ColourVec> first_distinct_colours(const ColourPoints& points, int k) {
  if (k < 1 || k > 256) {
    throw std::invalid_argument("first_distinct_colours: k must be in 1..256 (got " +
                                std::to_string(k) + ")");
  }
  std::vector<ColourVec> out;
  for (std::size_t i = 0; i < points.size() && static_cast<int>(out.size()) < k; ++i) {
    const ColourVec c = points.at(i);
    bool seen = false;
    for (const ColourVec& o : out)
      seen = seen || o == c;
    if (!seen) out.push_back(c);
  }
  return out;
}

}  // namespace easel::perception
