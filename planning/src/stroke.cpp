#include "easel/planning/stroke.hpp"

#include <cmath>

namespace easel::planning {

double path_length(const std::vector<cv::Point2d>& points) {
  double sum = 0.0;
  for (std::size_t i = 1; i < points.size(); ++i) {
    sum += std::hypot(points[i].x - points[i - 1].x, points[i].y - points[i - 1].y);
  }
  return sum;
}

}  // namespace easel::planning
