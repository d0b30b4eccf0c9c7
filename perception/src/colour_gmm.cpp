#include "colour_gmm.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace easel::perception::detail {

ColourGmm::ColourGmm(int components, double variance_floor)
    : components_(components), variance_floor_(variance_floor) {}

void ColourGmm::initialise(const ColorPoints& points) {
  fitted_.clear();
  if (points.size() == 0) return;
  std::vector<ColorVec> centres = mdc_centres(points, components_, points.size() / 2);
  LloydOptions lloyd;
  lloyd.max_iterations = 10;  // GrabCut's k-means runs ten iterations
  lloyd_kmeans(points, centres, lloyd);
  std::vector<std::uint8_t> labels(points.size());
  assign_nearest(points, centres, labels);
  fit(points, labels);
}

void ColourGmm::refit(const ColorPoints& points) {
  if (fitted_.empty() || points.size() == 0) {
    initialise(points);
    return;
  }
  std::vector<std::uint8_t> labels(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const cv::Vec3f c(points.c0[i], points.c1[i], points.c2[i]);
    double best = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < fitted_.size(); ++k) {
      const double v = log_term(fitted_[k], c);
      if (v > best) {
        best = v;
        labels[i] = static_cast<std::uint8_t>(k);
      }
    }
  }
  fit(points, labels);
}

void ColourGmm::fit(const ColorPoints& points, const std::vector<std::uint8_t>& labels) {
  const int k_max = 1 + *std::max_element(labels.begin(), labels.end());
  std::vector<cv::Vec3d> sum(static_cast<std::size_t>(k_max));
  std::vector<cv::Matx33d> products(static_cast<std::size_t>(k_max), cv::Matx33d::zeros());
  std::vector<double> count(static_cast<std::size_t>(k_max), 0.0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const cv::Vec3d c(points.c0[i], points.c1[i], points.c2[i]);
    sum[labels[i]] += c;
    products[labels[i]] += c * c.t();
    count[labels[i]] += 1;
  }
  fitted_.clear();
  const auto total = static_cast<double>(points.size());
  for (std::size_t k = 0; k < count.size(); ++k) {
    if (count[k] == 0) continue;
    Component c;
    c.mean = sum[k] / count[k];
    cv::Matx33d cov = products[k] * (1.0 / count[k]) - c.mean * c.mean.t();
    for (int d = 0; d < 3; ++d)
      cov(d, d) += variance_floor_;
    c.inverse = cov.inv(cv::DECOMP_CHOLESKY);
    c.log_weight =
        std::log(count[k] / total) - 0.5 * std::log(std::max(1e-300, cv::determinant(cov)));
    fitted_.push_back(c);
  }
}

double ColourGmm::log_term(const Component& c, const cv::Vec3f& colour) const {
  const cv::Vec3d d = cv::Vec3d(colour[0], colour[1], colour[2]) - c.mean;
  return c.log_weight - 0.5 * d.dot(c.inverse * d);
}

double ColourGmm::neg_log_density(const cv::Vec3f& colour) const {
  // log-sum-exp over the components: a colour far from all of them is unlikely, not impossible.
  double best = -std::numeric_limits<double>::infinity();
  std::array<double, kMaxComponents> terms{};
  for (std::size_t k = 0; k < fitted_.size(); ++k) {
    terms[k] = log_term(fitted_[k], colour);
    best = std::max(best, terms[k]);
  }
  double s = 0;
  for (std::size_t k = 0; k < fitted_.size(); ++k)
    s += std::exp(terms[k] - best);
  return -(best + std::log(s));
}

}  // namespace easel::perception::detail
