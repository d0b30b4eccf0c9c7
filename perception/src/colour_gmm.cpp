#include "colour_gmm.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace easel::perception::detail {

ColourGmm::ColourGmm(int components, double variance_floor)
    : components_(components), variance_floor_(variance_floor) {}

void ColourGmm::initialise(const ColourPoints& points) {
  fitted_.clear();
  if (points.size() == 0) return;
  std::vector<ColourVec> centres = mdc_centres(points, components_, points.size() / 2);
  LloydOptions lloyd;
  lloyd.max_iterations = 10;  // GrabCut's k-means runs ten iterations
  lloyd_kmeans(points, centres, lloyd);
  std::vector<std::uint8_t> labels(points.size());
  assign_nearest(points, centres, labels);
  fit(points, labels);
}

void ColourGmm::refit(const ColourPoints& points) {
  if (fitted_.empty() || points.size() == 0) {
    initialise(points);
    return;
  }
  std::vector<std::uint8_t> labels(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const cv::Vec3f c(points.c0[i], points.c1[i], points.c2[i]);
    float best = -std::numeric_limits<float>::infinity();
    for (std::size_t k = 0; k < fitted_.size(); ++k) {
      const float v = log_term(fitted_[k], c);
      if (v > best) {
        best = v;
        labels[i] = static_cast<std::uint8_t>(k);
      }
    }
  }
  fit(points, labels);
}

void ColourGmm::fit(const ColourPoints& points, const std::vector<std::uint8_t>& labels) {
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
    const cv::Vec3d mean = sum[k] / count[k];
    cv::Matx33d cov = products[k] * (1.0 / count[k]) - mean * mean.t();
    for (int d = 0; d < 3; ++d)
      cov(d, d) += variance_floor_;
    const cv::Matx33d a = cov.inv(cv::DECOMP_CHOLESKY);
    c.mean = cv::Vec3f(mean);
    c.a00 = static_cast<float>(a(0, 0));
    c.a01 = static_cast<float>(a(0, 1));
    c.a02 = static_cast<float>(a(0, 2));
    c.a11 = static_cast<float>(a(1, 1));
    c.a12 = static_cast<float>(a(1, 2));
    c.a22 = static_cast<float>(a(2, 2));
    c.log_weight = static_cast<float>(std::log(count[k] / total) -
                                      0.5 * std::log(std::max(1e-300, cv::determinant(cov))));
    fitted_.push_back(c);
  }
}

float ColourGmm::log_term(const Component& c, const cv::Vec3f& colour) {
  const float d0 = colour[0] - c.mean[0], d1 = colour[1] - c.mean[1], d2 = colour[2] - c.mean[2];
  const float q = c.a00 * d0 * d0 + c.a11 * d1 * d1 + c.a22 * d2 * d2 +
                  2.F * (c.a01 * d0 * d1 + c.a02 * d0 * d2 + c.a12 * d1 * d2);
  return c.log_weight - 0.5F * q;
}

double ColourGmm::neg_log_density(const cv::Vec3f& colour) const {
  // log-sum-exp over the components: a colour far from all of them is unlikely, not impossible.
  std::array<float, kMaxComponents> terms{};
  float best = -std::numeric_limits<float>::infinity();
  for (std::size_t k = 0; k < fitted_.size(); ++k) {
    terms[k] = log_term(fitted_[k], colour);
    best = std::max(best, terms[k]);
  }
  float s = 0;
  for (std::size_t k = 0; k < fitted_.size(); ++k)
    s += std::exp(terms[k] - best);
  return -static_cast<double>(best + std::log(s));
}

}  // namespace easel::perception::detail
