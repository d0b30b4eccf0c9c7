#include "point_sampling.hpp"

#include <algorithm>

namespace easel::perception::detail {

ColourPoints every_nth(const ColourPoints& points, std::size_t step) {
  step = std::max<std::size_t>(step, 1);
  ColourPoints s;
  const std::size_t n = (points.size() + step - 1) / step;
  s.c0.reserve(n);
  s.c1.reserve(n);
  s.c2.reserve(n);
  for (std::size_t i = 0; i < points.size(); i += step) {
    s.c0.push_back(points.c0[i]);
    s.c1.push_back(points.c1[i]);
    s.c2.push_back(points.c2[i]);
  }
  return s;
}

}  // namespace easel::perception::detail
