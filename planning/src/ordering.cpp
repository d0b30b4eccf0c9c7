#include "easel/planning/ordering.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace easel::planning {
namespace {

double dist(cv::Point2d a, cv::Point2d b) {
  return std::hypot(a.x - b.x, a.y - b.y);
}

// Order of one colour's strokes: nearest neighbour from `from`, picking the closer end of each
// stroke, then 2-opt on the open path. Reversing a segment of the tour also reverses every stroke
// in it, so both end points of a stroke are tried.
std::vector<Stroke> order_group(std::vector<Stroke> group, cv::Point2d from, int max_passes) {
  const std::size_t n = group.size();
  if (n < 2) return group;
  std::vector<Stroke> tour;
  tour.reserve(n);
  std::vector<bool> used(n, false);
  cv::Point2d here = from;
  for (std::size_t k = 0; k < n; ++k) {
    double best = 1e300;
    std::size_t best_i = 0;
    bool best_reversed = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (used[i]) continue;
      const double a = dist(here, group[i].points.front());
      const double b = dist(here, group[i].points.back());
      if (a < best) best = a, best_i = i, best_reversed = false;
      if (b < best) best = b, best_i = i, best_reversed = true;
    }
    used[best_i] = true;
    Stroke s = std::move(group[best_i]);
    if (best_reversed) std::reverse(s.points.begin(), s.points.end());
    here = s.points.back();
    tour.push_back(std::move(s));
  }
  // 2-opt: the path is from → tour[0] → ... → tour[n-1]; reversing tour[i..j] replaces the edges
  // (end(i-1) → start(i)) and (end(j) → start(j+1)) by (end(i-1) → end(j)) and (start(i) →
  // start(j+1)).
  auto end_before = [&](std::size_t i) { return i == 0 ? from : tour[i - 1].points.back(); };
  for (int pass = 0; pass < max_passes; ++pass) {
    bool improved = false;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const cv::Point2d a = end_before(i);
      for (std::size_t j = i + 1; j < n; ++j) {
        const cv::Point2d si = tour[i].points.front();
        const cv::Point2d ej = tour[j].points.back();
        double before = dist(a, si);
        double after = dist(a, ej);
        if (j + 1 < n) {
          const cv::Point2d sn = tour[j + 1].points.front();
          before += dist(ej, sn);
          after += dist(si, sn);
        }
        if (after < before - 1e-9) {
          std::reverse(tour.begin() + static_cast<std::ptrdiff_t>(i),
                       tour.begin() + static_cast<std::ptrdiff_t>(j) + 1);
          for (std::size_t k = i; k <= j; ++k) {
            std::reverse(tour[k].points.begin(), tour[k].points.end());
          }
          improved = true;
        }
      }
    }
    if (!improved) break;
  }
  return tour;
}

}  // namespace

ColourOrder colour_order_from_string(const std::string& name) {
  if (name == "light_to_dark") return ColourOrder::light_to_dark;
  if (name == "dark_to_light") return ColourOrder::dark_to_light;
  if (name == "palette") return ColourOrder::palette;
  throw std::invalid_argument("colour order: unknown value '" + name +
                              "' (expected light_to_dark, dark_to_light or palette)");
}

std::string to_string(ColourOrder order) {
  switch (order) {
    case ColourOrder::light_to_dark:
      return "light_to_dark";
    case ColourOrder::dark_to_light:
      return "dark_to_light";
    case ColourOrder::palette:
      return "palette";
  }
  return "palette";
}

std::vector<int> colour_sequence(const Palette& palette, ColourOrder order) {
  std::vector<int> seq(palette.size());
  std::iota(seq.begin(), seq.end(), 0);
  if (order == ColourOrder::palette) return seq;
  std::stable_sort(seq.begin(), seq.end(), [&](int a, int b) {
    const float la = palette[static_cast<std::size_t>(a)].lab.L;
    const float lb = palette[static_cast<std::size_t>(b)].lab.L;
    return order == ColourOrder::light_to_dark ? la > lb : la < lb;
  });
  return seq;
}

std::vector<Stroke> order_strokes(std::vector<Stroke> strokes, const Palette& palette,
                                  const OrderingOptions& options) {
  if (options.max_two_opt_passes < 0) {
    throw std::invalid_argument("ordering: max_two_opt_passes must be >= 0");
  }
  std::vector<std::vector<Stroke>> groups(palette.size());
  for (auto& s : strokes) {
    if (s.colour < 0 || static_cast<std::size_t>(s.colour) >= palette.size()) {
      throw std::invalid_argument("ordering: stroke colour " + std::to_string(s.colour) +
                                  " is not a palette index");
    }
    if (s.points.empty()) throw std::invalid_argument("ordering: a stroke has no points");
    groups[static_cast<std::size_t>(s.colour)].push_back(std::move(s));
  }
  std::vector<Stroke> out;
  out.reserve(strokes.size());
  cv::Point2d here(0.0, 0.0);
  for (const int c : colour_sequence(palette, options.colours)) {
    auto& g = groups[static_cast<std::size_t>(c)];
    if (g.empty()) continue;
    if (options.optimise_travel) g = order_group(std::move(g), here, options.max_two_opt_passes);
    here = g.back().points.back();
    for (auto& s : g)
      out.push_back(std::move(s));
  }
  return out;
}

double travel_length_px(const std::vector<Stroke>& strokes) {
  double sum = 0.0;
  for (std::size_t i = 1; i < strokes.size(); ++i) {
    sum += dist(strokes[i - 1].points.back(), strokes[i].points.front());
  }
  return sum;
}

}  // namespace easel::planning
