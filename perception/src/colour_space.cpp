#include "easel/perception/colour_space.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "colour/lab_conversion.hpp"

namespace easel::perception {

cv::Mat bgr_to_lab(const cv::Mat& bgr8) {
  if (bgr8.empty() || bgr8.type() != CV_8UC3) {
    throw std::invalid_argument("bgr_to_lab: expected a non-empty 8-bit 3-channel image");
  }
  cv::Mat lab(bgr8.size(), CV_32FC3);
  for (int y = 0; y < bgr8.rows; ++y) {
    detail::bgr_to_lab_pixels(bgr8.ptr<cv::Vec3b>(y), static_cast<std::size_t>(bgr8.cols),
                              lab.ptr<cv::Vec3f>(y));
  }
  return lab;
}

cv::Mat lab_to_bgr(const cv::Mat& lab32) {
  if (lab32.empty() || lab32.type() != CV_32FC3) {
    throw std::invalid_argument("lab_to_bgr: expected a non-empty float 3-channel Lab image");
  }
  cv::Mat bgr8(lab32.size(), CV_8UC3);
  for (int y = 0; y < lab32.rows; ++y) {
    detail::lab_to_bgr_pixels(lab32.ptr<cv::Vec3f>(y), static_cast<std::size_t>(lab32.cols),
                              bgr8.ptr<cv::Vec3b>(y));
  }
  return bgr8;
}

Lab srgb_to_lab(const cv::Vec3b& rgb) {
  const cv::Vec3b bgr(rgb[2], rgb[1], rgb[0]);
  cv::Vec3f lab;
  detail::bgr_to_lab_pixels(&bgr, 1, &lab);
  return {lab[0], lab[1], lab[2]};
}

cv::Vec3b lab_to_srgb(const Lab& lab) {
  const cv::Vec3f px(lab.L, lab.a, lab.b);
  cv::Vec3b bgr;
  detail::lab_to_bgr_pixels(&px, 1, &bgr);
  return {bgr[2], bgr[1], bgr[0]};
}

double srgb_to_linear(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

double linear_to_srgb(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

double delta_e76(const Lab& x, const Lab& y) {
  const double dl = x.L - y.L;
  const double da = x.a - y.a;
  const double db = x.b - y.b;
  return std::sqrt(dl * dl + da * da + db * db);
}

double delta_e2000(const Lab& x, const Lab& y) {
  constexpr double kPi = std::numbers::pi;
  constexpr double kDeg = kPi / 180.0;
  const double pow25_7 = 6103515625.0;  // 25^7

  const double c1 = std::hypot(x.a, x.b);
  const double c2 = std::hypot(y.a, y.b);
  const double c_mean7 = std::pow((c1 + c2) / 2.0, 7.0);
  const double g = 0.5 * (1.0 - std::sqrt(c_mean7 / (c_mean7 + pow25_7)));
  const double a1p = (1.0 + g) * x.a;
  const double a2p = (1.0 + g) * y.a;
  const double c1p = std::hypot(a1p, static_cast<double>(x.b));
  const double c2p = std::hypot(a2p, static_cast<double>(y.b));

  auto hue = [](double b, double ap) {
    if (b == 0.0 && ap == 0.0) return 0.0;
    double h = std::atan2(b, ap);
    if (h < 0) h += 2.0 * std::numbers::pi;
    return h;
  };
  const double h1p = hue(x.b, a1p);
  const double h2p = hue(y.b, a2p);

  const double dLp = y.L - x.L;
  const double dCp = c2p - c1p;
  double dhp = 0.0;
  if (c1p * c2p != 0.0) {
    dhp = h2p - h1p;
    if (dhp > kPi) dhp -= 2.0 * kPi;
    if (dhp < -kPi) dhp += 2.0 * kPi;
  }
  const double dHp = 2.0 * std::sqrt(c1p * c2p) * std::sin(dhp / 2.0);

  const double Lp_mean = (x.L + y.L) / 2.0;
  const double Cp_mean = (c1p + c2p) / 2.0;
  double hp_mean = h1p + h2p;
  if (c1p * c2p != 0.0) {
    if (std::abs(h1p - h2p) <= kPi) {
      hp_mean = (h1p + h2p) / 2.0;
    } else if (h1p + h2p < 2.0 * kPi) {
      hp_mean = (h1p + h2p + 2.0 * kPi) / 2.0;
    } else {
      hp_mean = (h1p + h2p - 2.0 * kPi) / 2.0;
    }
  }

  const double t = 1.0 - 0.17 * std::cos(hp_mean - 30.0 * kDeg) + 0.24 * std::cos(2.0 * hp_mean) +
                   0.32 * std::cos(3.0 * hp_mean + 6.0 * kDeg) -
                   0.20 * std::cos(4.0 * hp_mean - 63.0 * kDeg);
  const double d_theta = 30.0 * kDeg * std::exp(-std::pow((hp_mean / kDeg - 275.0) / 25.0, 2.0));
  const double cp_mean7 = std::pow(Cp_mean, 7.0);
  const double r_c = 2.0 * std::sqrt(cp_mean7 / (cp_mean7 + pow25_7));
  const double l50 = (Lp_mean - 50.0) * (Lp_mean - 50.0);
  const double s_l = 1.0 + 0.015 * l50 / std::sqrt(20.0 + l50);
  const double s_c = 1.0 + 0.045 * Cp_mean;
  const double s_h = 1.0 + 0.015 * Cp_mean * t;
  const double r_t = -std::sin(2.0 * d_theta) * r_c;

  const double tl = dLp / s_l;
  const double tc = dCp / s_c;
  const double th = dHp / s_h;
  return std::sqrt(tl * tl + tc * tc + th * th + r_t * tc * th);
}

}  // namespace easel::perception
