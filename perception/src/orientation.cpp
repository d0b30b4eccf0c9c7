#include "easel/perception/orientation.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace easel::perception {
namespace {

void require_mask(const cv::Mat& mask, const char* what) {
  if (mask.empty()) throw std::invalid_argument(std::string(what) + ": mask is empty");
  if (mask.type() != CV_8UC1) {
    throw std::invalid_argument(std::string(what) + ": mask must be 8-bit single-channel");
  }
}

OrientationSample from_sum(const cv::Vec2d& s, double w) {
  OrientationSample out;
  if (!(w > 0.0)) return out;
  double theta = 0.5 * std::atan2(s[1], s[0]);  // (−π/2, π/2]
  if (theta <= -std::numbers::pi / 2) theta += std::numbers::pi;
  out.gradient_angle = theta;
  out.tangent = {-std::sin(theta), std::cos(theta)};
  out.confidence = std::min(1.0, std::hypot(s[0], s[1]) / w);
  out.valid = true;
  return out;
}

std::vector<BoundarySample> checked_samples(const cv::Mat& mask, const BoundarySampleOptions& o) {
  auto samples = boundary_samples(mask, o);
  if (samples.empty()) {
    throw std::invalid_argument("orientation: mask has no foreground/background boundary");
  }
  return samples;
}

}  // namespace

std::vector<BoundarySample> boundary_samples(const cv::Mat& mask,
                                             const BoundarySampleOptions& options) {
  require_mask(mask, "boundary_samples");
  if (!(options.smoothing_sigma_px >= 0.0)) {
    throw std::invalid_argument("boundary_samples: smoothing_sigma_px must be >= 0");
  }
  const cv::Mat fg_full = mask > 0;
  // Only the surroundings of the object matter: work on its bounding box plus the blur's reach.
  cv::Rect roi = cv::boundingRect(fg_full);  // of the nonzero pixels
  if (roi.empty()) return {};
  const int pad = static_cast<int>(std::ceil(3.0 * options.smoothing_sigma_px)) + 3;
  roi = cv::Rect(roi.x - pad, roi.y - pad, roi.width + 2 * pad, roi.height + 2 * pad) &
        cv::Rect(0, 0, mask.cols, mask.rows);
  const cv::Mat fg = fg_full(roi).clone();
  const cv::Mat n4 = cv::getStructuringElement(cv::MORPH_CROSS, {3, 3});
  cv::Mat boundary;
  cv::morphologyEx(fg, boundary, cv::MORPH_GRADIENT, n4, {-1, -1}, 1, cv::BORDER_REPLICATE);

  cv::Mat unit;
  fg.convertTo(unit, CV_32F, 1.0 / 255.0);
  if (options.smoothing_sigma_px > 0.0) {
    cv::GaussianBlur(unit, unit, {0, 0}, options.smoothing_sigma_px, options.smoothing_sigma_px,
                     cv::BORDER_REPLICATE);
  }
  cv::Mat gx, gy;
  cv::Sobel(unit, gx, CV_32F, 1, 0, 3, 1.0 / 8.0, 0, cv::BORDER_REPLICATE);
  cv::Sobel(unit, gy, CV_32F, 0, 1, 3, 1.0 / 8.0, 0, cv::BORDER_REPLICATE);

  std::vector<BoundarySample> out;
  for (int y = 0; y < fg.rows; ++y) {
    const auto* b = boundary.ptr<unsigned char>(y);
    const auto* px = gx.ptr<float>(y);
    const auto* py = gy.ptr<float>(y);
    for (int x = 0; x < fg.cols; ++x) {
      if (b[x] == 0) continue;
      const float w = std::hypot(px[x], py[x]);
      if (!(w > 1e-6F)) continue;
      // cos 2θ = (gx² − gy²)/w², sin 2θ = 2 gx gy / w²; times w.
      const float inv = 1.F / w;
      out.push_back({cv::Point2f(static_cast<float>(x + roi.x), static_cast<float>(y + roi.y)), w,
                     cv::Vec2f((px[x] * px[x] - py[x] * py[x]) * inv, 2.F * px[x] * py[x] * inv)});
    }
  }
  return out;
}

void validate(const WindowedOrientationOptions& o) {
  if (!(o.samples.smoothing_sigma_px >= 0.0)) {
    throw std::invalid_argument("orientation: smoothing_sigma_px must be >= 0");
  }
  if (!(o.window_radius_px >= 1.0)) {
    throw std::invalid_argument("orientation: window_radius_px must be >= 1");
  }
  if (!(o.window_growth > 1.0))
    throw std::invalid_argument("orientation: window_growth must be > 1");
  if (!(o.max_window_radius_px >= 0.0)) {
    throw std::invalid_argument(
        "orientation: max_window_radius_px must be >= 0 (0 = image diagonal)");
  }
  if (!(o.min_weight > 0.0)) throw std::invalid_argument("orientation: min_weight must be > 0");
}

WindowedOrientationField::WindowedOrientationField(const cv::Mat& mask,
                                                   const WindowedOrientationOptions& options)
    : options_(options), size_(mask.size()) {
  validate(options);
  require_mask(mask, "orientation");
  auto raw = checked_samples(mask, options.samples);
  max_radius_ = options.max_window_radius_px > 0.0 ? options.max_window_radius_px
                                                   : std::hypot(mask.cols, mask.rows);
  cell_px_ = options.window_radius_px;
  cells_x_ = static_cast<int>(std::ceil(mask.cols / cell_px_));
  cells_y_ = static_cast<int>(std::ceil(mask.rows / cell_px_));
  cells_.assign(static_cast<std::size_t>(cells_x_) * cells_y_, Cell{});
  auto cell_of = [&](const BoundarySample& s) {
    const int cx = std::min(cells_x_ - 1, static_cast<int>(s.position.x / cell_px_));
    const int cy = std::min(cells_y_ - 1, static_cast<int>(s.position.y / cell_px_));
    return cy * cells_x_ + cx;
  };
  std::vector<int> counts(cells_.size(), 0);
  for (const auto& s : raw)
    ++counts[static_cast<std::size_t>(cell_of(s))];
  int start = 0;
  for (std::size_t i = 0; i < cells_.size(); ++i) {
    cells_[i].first = start;
    start += counts[i];
  }
  samples_.resize(raw.size());
  std::vector<int> fill(cells_.size(), 0);
  for (const auto& s : raw) {
    const auto index = static_cast<std::size_t>(cell_of(s));
    auto& c = cells_[index];
    samples_[static_cast<std::size_t>(c.first + fill[index]++)] = s;
    c.count += 1;
    c.centroid += cv::Point2d(s.position) * s.weight;
    c.doubled_sum += cv::Vec2d(s.doubled[0], s.doubled[1]);
    c.weight_sum += s.weight;
  }
  for (auto& c : cells_) {
    if (c.weight_sum > 0.0) c.centroid *= 1.0 / c.weight_sum;
  }
}

void WindowedOrientationField::accumulate(cv::Point2d p, double radius, cv::Vec2d& s,
                                          double& w) const {
  s = {0.0, 0.0};
  w = 0.0;
  const int x0 = std::max(0, static_cast<int>(std::floor((p.x - radius) / cell_px_)));
  const int x1 = std::min(cells_x_ - 1, static_cast<int>(std::floor((p.x + radius) / cell_px_)));
  const int y0 = std::max(0, static_cast<int>(std::floor((p.y - radius) / cell_px_)));
  const int y1 = std::min(cells_y_ - 1, static_cast<int>(std::floor((p.y + radius) / cell_px_)));
  const bool aggregate = radius > 4.0 * cell_px_;
  const double inv_r = 1.0 / radius;
  // phi = 1 - d / r, zero from d = r on: the squared distance rules out the samples beyond the
  // window before any square root, and the coordinates are image-sized, so sqrt needs none of
  // std::hypot's care against overflow (hypot was most of this loop's time).
  const double r2 = radius * radius;
  const auto weight = [&](double dx, double dy) {
    const double d2 = dx * dx + dy * dy;
    return d2 >= r2 ? 0.0 : 1.0 - std::sqrt(d2) * inv_r;
  };
  for (int cy = y0; cy <= y1; ++cy) {
    for (int cx = x0; cx <= x1; ++cx) {
      const Cell& c = cells_[static_cast<std::size_t>(cy * cells_x_ + cx)];
      if (c.count == 0) continue;
      if (aggregate) {
        const double phi = weight(c.centroid.x - p.x, c.centroid.y - p.y);
        if (phi <= 0.0) continue;
        s += phi * c.doubled_sum;
        w += phi * c.weight_sum;
        continue;
      }
      for (int i = c.first; i < c.first + c.count; ++i) {
        const BoundarySample& q = samples_[static_cast<std::size_t>(i)];
        const double phi = weight(q.position.x - p.x, q.position.y - p.y);
        if (phi <= 0.0) continue;
        s[0] += phi * q.doubled[0];
        s[1] += phi * q.doubled[1];
        w += phi * q.weight;
      }
    }
  }
}

OrientationSample WindowedOrientationField::at(cv::Point2d p) const {
  double radius = options_.window_radius_px;
  while (true) {
    cv::Vec2d s;
    double w = 0.0;
    accumulate(p, radius, s, w);
    if (w >= options_.min_weight) {
      OrientationSample out = from_sum(s, w);
      out.window_radius_px = radius;
      return out;
    }
    if (radius >= max_radius_) return {};
    radius = std::min(max_radius_, radius * options_.window_growth);
  }
}

GlobalRbfOrientationField::GlobalRbfOrientationField(const cv::Mat& mask,
                                                     const GlobalRbfOrientationOptions& options) {
  require_mask(mask, "global orientation");
  if (options.max_centres < 3) {
    throw std::invalid_argument("global orientation: max_centres must be >= 3");
  }
  const auto samples = checked_samples(mask, options.samples);
  const std::size_t stride = (samples.size() + options.max_centres - 1) / options.max_centres;
  std::vector<cv::Vec2d> values;
  for (std::size_t i = 0; i < samples.size(); i += stride) {
    centres_.emplace_back(samples[i].position);
    values.emplace_back(samples[i].doubled[0], samples[i].doubled[1]);
  }
  const int m = static_cast<int>(centres_.size());
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(m + 3, m + 3);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(m + 3, 2);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) {
      a(i, j) = std::hypot(centres_[i].x - centres_[j].x, centres_[i].y - centres_[j].y);
    }
    const double poly[3] = {1.0, centres_[i].x, centres_[i].y};
    for (int k = 0; k < 3; ++k) {
      a(i, m + k) = poly[k];
      a(m + k, i) = poly[k];
    }
    rhs(i, 0) = values[static_cast<std::size_t>(i)][0];
    rhs(i, 1) = values[static_cast<std::size_t>(i)][1];
  }
  const Eigen::MatrixXd sol = a.partialPivLu().solve(rhs);
  lambda_.resize(static_cast<std::size_t>(m));
  for (int i = 0; i < m; ++i)
    lambda_[static_cast<std::size_t>(i)] = {sol(i, 0), sol(i, 1)};
  for (int k = 0; k < 3; ++k)
    poly_[k] = {sol(m + k, 0), sol(m + k, 1)};
}

OrientationSample GlobalRbfOrientationField::at(cv::Point2d p) const {
  cv::Vec2d s = poly_[0] + p.x * poly_[1] + p.y * poly_[2];
  for (std::size_t i = 0; i < centres_.size(); ++i) {
    s += std::hypot(centres_[i].x - p.x, centres_[i].y - p.y) * lambda_[i];
  }
  // An interpolant has no weight sum; its confidence is only the magnitude relative to unit
  // vectors.
  const double norm = std::hypot(s[0], s[1]);
  OrientationSample out = from_sum(s, std::max(norm, 1e-12));
  out.valid = norm > 0.0;
  return out;
}

namespace {
unsigned char angle_to_byte(double theta) {
  const double t = (theta + std::numbers::pi / 2) / std::numbers::pi;  // (0, 1]
  return cv::saturate_cast<unsigned char>(t * 255.0);
}
}  // namespace

cv::Mat render_orientation(const OrientationField& field, cv::Size size, int step) {
  if (step < 1) throw std::invalid_argument("render_orientation: step must be >= 1");
  cv::Mat out(size, CV_8UC1, cv::Scalar(0));
  if (size.empty()) return out;
  // Grid coordinates: every step-th pixel, plus the last one of each axis.
  const auto axis = [step](int n) {
    std::vector<int> at;
    for (int v = 0; v < n; v += step)
      at.push_back(v);
    if (at.back() != n - 1) at.push_back(n - 1);
    return at;
  };
  const std::vector<int> xs = axis(size.width);
  const std::vector<int> ys = axis(size.height);
  // Per grid point: (cos 2θ, sin 2θ), or NaN where the field has no data.
  cv::Mat grid(static_cast<int>(ys.size()), static_cast<int>(xs.size()), CV_64FC2);
  for (int j = 0; j < grid.rows; ++j) {
    for (int i = 0; i < grid.cols; ++i) {
      const OrientationSample s =
          field.at({static_cast<double>(xs[i]), static_cast<double>(ys[j])});
      const double nan = std::numeric_limits<double>::quiet_NaN();
      grid.at<cv::Vec2d>(j, i) =
          s.valid ? cv::Vec2d(std::cos(2.0 * s.gradient_angle), std::sin(2.0 * s.gradient_angle))
                  : cv::Vec2d(nan, nan);
    }
  }
  std::size_t j = 0;
  for (int y = 0; y < size.height; ++y) {
    while (j + 2 < ys.size() && ys[j + 1] <= y)
      ++j;
    const double ty = ys.size() == 1
                          ? 0.0
                          : static_cast<double>(y - ys[j]) / static_cast<double>(ys[j + 1] - ys[j]);
    const std::size_t j1 = std::min(j + 1, ys.size() - 1);
    auto* row = out.ptr<unsigned char>(y);
    std::size_t i = 0;
    for (int x = 0; x < size.width; ++x) {
      while (i + 2 < xs.size() && xs[i + 1] <= x)
        ++i;
      const std::size_t i1 = std::min(i + 1, xs.size() - 1);
      const double tx =
          xs.size() == 1 ? 0.0
                         : static_cast<double>(x - xs[i]) / static_cast<double>(xs[i + 1] - xs[i]);
      const cv::Vec2d& nearest = grid.at<cv::Vec2d>(static_cast<int>(ty < 0.5 ? j : j1),
                                                    static_cast<int>(tx < 0.5 ? i : i1));
      if (std::isnan(nearest[0])) continue;
      cv::Vec2d sum(0.0, 0.0);
      for (const auto& [gj, gi, w] :
           {std::tuple{j, i, (1 - ty) * (1 - tx)}, std::tuple{j, i1, (1 - ty) * tx},
            std::tuple{j1, i, ty * (1 - tx)}, std::tuple{j1, i1, ty * tx}}) {
        const cv::Vec2d& v = grid.at<cv::Vec2d>(static_cast<int>(gj), static_cast<int>(gi));
        if (!std::isnan(v[0])) sum += w * v;
      }
      row[x] = angle_to_byte(0.5 * std::atan2(sum[1], sum[0]));
    }
  }
  return out;
}

cv::Mat render_boundary_orientation(const std::vector<BoundarySample>& samples, cv::Size size) {
  cv::Mat out(size, CV_8UC1, cv::Scalar(0));
  for (const auto& s : samples) {
    const int x = static_cast<int>(s.position.x);
    const int y = static_cast<int>(s.position.y);
    if (x < 0 || y < 0 || x >= size.width || y >= size.height) continue;
    const OrientationSample o = from_sum({s.doubled[0], s.doubled[1]}, s.weight);
    out.at<unsigned char>(y, x) = angle_to_byte(o.gradient_angle);
  }
  return out;
}

double axial_angle_difference(double a, double b) {
  double d = std::fmod(std::abs(a - b), std::numbers::pi);
  return std::min(d, std::numbers::pi - d);
}

}  // namespace easel::perception
