// Easel's Lab conversion (src/colour/lab_conversion.hpp, behind colour_space.hpp's bgr_to_lab and
// lab_to_bgr) against references that share no code with it: the CIE formulas in double
// precision, OpenCV's float cvtColor on every 8-bit colour, and scikit-image or colour-science when
// python3 has one of them. The figures measured are in the comments; the bounds leave a margin.

#include "../../src/colour/lab_conversion.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "easel/perception/colour_space.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::perception {
namespace {

// Textbook CIELAB (D65, sRGB companding) in double precision, OpenCV's matrix and constants.
cv::Vec3d reference_lab(const cv::Vec3b& bgr) {
  static const std::array<double, 256> lin = [] {
    std::array<double, 256> t{};
    for (std::size_t c = 0; c < 256; ++c) {
      const double v = static_cast<double>(c) / 255.0;
      t[c] = v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
    }
    return t;
  }();
  const double r = lin[bgr[2]], g = lin[bgr[1]], b = lin[bgr[0]];
  const double x = (0.412453 * r + 0.357580 * g + 0.180423 * b) / 0.950456;
  const double y = 0.212671 * r + 0.715160 * g + 0.072169 * b;
  const double z = (0.019334 * r + 0.119193 * g + 0.950227 * b) / 1.088754;
  auto f = [](double t) { return t > 0.008856 ? std::cbrt(t) : 7.787 * t + 16.0 / 116.0; };
  const double L = y > 0.008856 ? 116.0 * std::cbrt(y) - 16.0 : 903.3 * y;
  return {L, 500.0 * (f(x) - f(y)), 200.0 * (f(y) - f(z))};
}

TEST(LabPlanes, AgreeWithTheFormulaAndWithTheInterleavedImage) {
  std::vector<cv::Vec3b> colours;
  for (int b = 0; b < 256; b += 15) {
    for (int g = 0; g < 256; g += 15) {
      for (int r = 0; r < 256; r += 15)
        colours.emplace_back(b, g, r);
    }
  }
  colours.emplace_back(255, 255, 255);
  colours.emplace_back(0, 0, 0);
  colours.emplace_back(1, 2, 3);
  const std::size_t n = colours.size();
  std::vector<float> L(n), a(n), b(n), Lp(n), ap(n), bp(n);
  detail::bgr_to_lab_planes(colours.data(), n, L.data(), a.data(), b.data());
  detail::bgr_to_lab_planes_portable(colours.data(), n, Lp.data(), ap.data(), bp.data());
  // bgr_to_lab converts the same way, chunk by chunk into an interleaved image.
  const cv::Mat image = bgr_to_lab(cv::Mat(1, static_cast<int>(n), CV_8UC3, colours.data()));
  for (std::size_t i = 0; i < n; ++i) {
    const cv::Vec3d r = reference_lab(colours[i]);
    EXPECT_NEAR(L[i], r[0], 2e-3) << i;
    EXPECT_NEAR(a[i], r[1], 5e-3) << i;
    EXPECT_NEAR(b[i], r[2], 5e-3) << i;
    EXPECT_NEAR(Lp[i], r[0], 2e-3) << i;
    EXPECT_NEAR(ap[i], r[1], 5e-3) << i;
    EXPECT_NEAR(bp[i], r[2], 5e-3) << i;
    EXPECT_EQ(image.at<cv::Vec3f>(0, static_cast<int>(i)), cv::Vec3f(L[i], a[i], b[i])) << i;
  }
}

// The cell front end converts mean colours (fractional levels): at whole levels it must be the
// 8-bit conversion, and in between follow the formula.
TEST(LabPlanes, FractionalLevelsFollowTheFormula) {
  std::vector<cv::Vec3b> whole;
  std::vector<float> r, g, b;
  for (int v = 0; v < 256; v += 5) {
    whole.emplace_back(static_cast<uchar>(255 - v), static_cast<uchar>(v / 2),
                       static_cast<uchar>(v));
    r.push_back(static_cast<float>(v));
    g.push_back(static_cast<float>(v / 2));
    b.push_back(static_cast<float>(255 - v));
  }
  const std::size_t n = whole.size();
  std::vector<float> L(n), A(n), B(n), L8(n), A8(n), B8(n);
  detail::srgb_levels_to_lab_planes(r.data(), g.data(), b.data(), n, L.data(), A.data(), B.data());
  detail::bgr_to_lab_planes(whole.data(), n, L8.data(), A8.data(), B8.data());
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_NEAR(L[i], L8[i], 1e-3) << i;
    EXPECT_NEAR(A[i], A8[i], 1e-3) << i;
    EXPECT_NEAR(B[i], B8[i], 1e-3) << i;
  }
  // Half-way levels: the double-precision formula with a fractional input.
  auto reference = [](double rr, double gg, double bb) {
    auto lin = [](double c) {
      const double v = c / 255.0;
      return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
    };
    const double x = (0.412453 * lin(rr) + 0.357580 * lin(gg) + 0.180423 * lin(bb)) / 0.950456;
    const double y = 0.212671 * lin(rr) + 0.715160 * lin(gg) + 0.072169 * lin(bb);
    const double z = (0.019334 * lin(rr) + 0.119193 * lin(gg) + 0.950227 * lin(bb)) / 1.088754;
    auto f = [](double t) { return t > 0.008856 ? std::cbrt(t) : 7.787 * t + 16.0 / 116.0; };
    return cv::Vec3d(y > 0.008856 ? 116.0 * std::cbrt(y) - 16.0 : 903.3 * y, 500.0 * (f(x) - f(y)),
                     200.0 * (f(y) - f(z)));
  };
  const std::vector<float> hr = {0.5F, 100.25F, 254.5F, 37.7F, 300.F, -2.F};
  const std::vector<float> hg = {1.5F, 3.75F, 128.5F, 200.1F, 10.F, 0.F};
  const std::vector<float> hb = {2.5F, 250.5F, 0.5F, 64.9F, 20.F, 5.F};
  std::vector<float> hl(hr.size()), ha(hr.size()), hbb(hr.size());
  detail::srgb_levels_to_lab_planes(hr.data(), hg.data(), hb.data(), hr.size(), hl.data(),
                                    ha.data(), hbb.data());
  for (std::size_t i = 0; i < hr.size(); ++i) {
    // Out-of-range levels are clamped to 0..255.
    const cv::Vec3d ref = reference(std::clamp(hr[i], 0.F, 255.F), std::clamp(hg[i], 0.F, 255.F),
                                    std::clamp(hb[i], 0.F, 255.F));
    EXPECT_NEAR(hl[i], ref[0], 5e-3) << i;
    EXPECT_NEAR(ha[i], ref[1], 1e-2) << i;
    EXPECT_NEAR(hbb[i], ref[2], 1e-2) << i;
  }
}

// Every 8-bit colour with red level r: 256 × 256 BGR pixels (row = blue, column = green).
cv::Mat colours_with_red(int r) {
  cv::Mat m(256, 256, CV_8UC3);
  for (int b = 0; b < 256; ++b) {
    for (int g = 0; g < 256; ++g)
      m.at<cv::Vec3b>(b, g) =
          cv::Vec3b(static_cast<uchar>(b), static_cast<uchar>(g), static_cast<uchar>(r));
  }
  return m;
}

struct Differences {
  double max = 0.0;
  double sum = 0.0;
  std::size_t n = 0;
  void add(double d) {
    max = std::max(max, d);
    sum += d;
    ++n;
  }
  [[nodiscard]] double mean() const { return n == 0 ? 0.0 : sum / static_cast<double>(n); }
};

double delta_e(const cv::Vec3f& x, const cv::Vec3d& y) {
  return std::sqrt((x[0] - y[0]) * (x[0] - y[0]) + (x[1] - y[1]) * (x[1] - y[1]) +
                   (x[2] - y[2]) * (x[2] - y[2]));
}

// Measured on every colour: max 0.00016, mean 0.000017 (AVX2 build).
TEST(LabConversion, EveryColourIsTheDoublePrecisionFormula) {
  Differences d;
  for (int r = 0; r < 256; ++r) {
    const cv::Mat bgr = colours_with_red(r);
    const cv::Mat lab = bgr_to_lab(bgr);
    for (int y = 0; y < 256; ++y) {
      for (int x = 0; x < 256; ++x)
        d.add(delta_e(lab.at<cv::Vec3f>(y, x), reference_lab(bgr.at<cv::Vec3b>(y, x))));
    }
  }
  std::printf("every 8-bit colour against the double formula: max |ΔE| %.5f, mean %.6f\n", d.max,
              d.mean());
  EXPECT_LT(d.max, 0.001);
  EXPECT_LT(d.mean(), 0.0001);
}

// OpenCV interpolates tables built once per process (the ~100 ms this conversion avoids), so the
// difference is OpenCV's interpolation error (the test above puts ours within 0.0002 of the
// formula). Measured on every colour: max 0.547, mean 0.156.
TEST(LabConversion, EveryColourIsWithinOpenCvsInterpolationError) {
  Differences d;
  for (int r = 0; r < 256; ++r) {
    const cv::Mat bgr = colours_with_red(r);
    const cv::Mat ours = bgr_to_lab(bgr);
    cv::Mat f;
    cv::Mat theirs;
    bgr.convertTo(f, CV_32FC3, 1.0 / 255.0);
    cv::cvtColor(f, theirs, cv::COLOR_BGR2Lab);
    for (int y = 0; y < 256; ++y) {
      for (int x = 0; x < 256; ++x)
        d.add(delta_e(ours.at<cv::Vec3f>(y, x), cv::Vec3d(theirs.at<cv::Vec3f>(y, x))));
    }
  }
  std::printf("every 8-bit colour against OpenCV's float cvtColor: max |ΔE| %.4f, mean %.5f\n",
              d.max, d.mean());
  EXPECT_LT(d.max, 0.6);
  EXPECT_LT(d.mean(), 0.2);
}

TEST(LabConversion, EveryColourComesBackFromItsLab) {
  for (int r = 0; r < 256; ++r) {
    const cv::Mat bgr = colours_with_red(r);
    const cv::Mat back = lab_to_bgr(bgr_to_lab(bgr));
    cv::Mat diff;
    cv::absdiff(back, bgr, diff);
    ASSERT_EQ(cv::countNonZero(diff.reshape(1)), 0) << "red level " << r;
  }
}

// A grid of Lab colours, in and out of the sRGB gamut (CV_32FC3, one row).
cv::Mat lab_grid() {
  std::vector<cv::Vec3f> v;
  for (int L = 0; L <= 100; ++L) {
    for (int a = -128; a <= 127; a += 2) {
      for (int b = -128; b <= 127; b += 2)
        v.emplace_back(static_cast<float>(L), static_cast<float>(a) + 0.3F,
                       static_cast<float>(b) - 0.3F);
    }
  }
  return cv::Mat(v, true).reshape(3, 1);
}

// The double-precision inverse, OpenCV's thresholds and matrix: encoded sRGB (0..1, unrounded)
// of one Lab colour, BGR order, each channel clipped to [0, 1] in linear light first.
cv::Vec3d reference_encoded_bgr(const cv::Vec3f& lab) {
  const double L = lab[0];
  double y = 0.0;
  double fy = 0.0;
  if (L <= 8.0) {
    y = L / 903.3;
    fy = 7.787 * y + 16.0 / 116.0;
  } else {
    fy = (L + 16.0) / 116.0;
    y = fy * fy * fy;
  }
  auto inverse_f = [](double f) {
    return f <= 6.0 / 29.0 ? (f - 16.0 / 116.0) / 7.787 : f * f * f;
  };
  const double x = inverse_f(lab[1] / 500.0 + fy) * 0.950456;
  const double z = inverse_f(fy - lab[2] / 200.0) * 1.088754;
  const double r = 3.240479 * x - 1.53715 * y - 0.498535 * z;
  const double g = -0.969256 * x + 1.875991 * y + 0.041556 * z;
  const double b = 0.055648 * x - 0.204043 * y + 1.057311 * z;
  auto encode = [](double v) { return linear_to_srgb(std::clamp(v, 0.0, 1.0)); };
  return {encode(b), encode(g), encode(r)};
}

// Float arithmetic puts the linear value within ~2e-7 of the double one, up to ~0.001 of a level
// where the sRGB curve is steepest: channels that close to a rounding boundary may go either way.
// Measured: every other channel of the 1.66 M grid colours is the rounded formula.
TEST(LabConversion, LabToBgrIsTheRoundedDoublePrecisionFormula) {
  const cv::Mat lab = lab_grid();
  const cv::Mat bgr = lab_to_bgr(lab);
  std::size_t off = 0;
  std::size_t near_a_boundary = 0;
  constexpr double kFloatMargin = 2e-3;
  for (int i = 0; i < lab.cols; ++i) {
    const cv::Vec3d e = reference_encoded_bgr(lab.at<cv::Vec3f>(0, i));
    for (int c = 0; c < 3; ++c) {
      const double level = 255.0 * e[c];
      if (std::abs(level - std::floor(level) - 0.5) < kFloatMargin) {
        ++near_a_boundary;
        continue;
      }
      if (bgr.at<cv::Vec3b>(0, i)[c] != static_cast<int>(std::lround(level))) ++off;
    }
  }
  std::printf(
      "Lab grid: %zu channels off the rounded formula (%zu within 0.002 level of a boundary)\n",
      off, near_a_boundary);
  EXPECT_EQ(off, 0U);
}

// OpenCV's inverse gamma is a spline through 1024 points, then rounded: a level apart where the
// two fall on either side of a boundary. Measured on the grid: max 1 level, 0.00 % of channels.
TEST(LabConversion, LabToBgrIsWithinOneLevelOfOpenCv) {
  const cv::Mat lab = lab_grid();
  const cv::Mat ours = lab_to_bgr(lab);
  cv::Mat f;
  cv::Mat theirs;
  cv::cvtColor(lab, f, cv::COLOR_Lab2BGR);
  f.convertTo(theirs, CV_8UC3, 255.0);
  cv::Mat diff;
  cv::absdiff(ours, theirs, diff);
  double max_level = 0.0;
  cv::minMaxLoc(diff.reshape(1), nullptr, &max_level);
  const double share = static_cast<double>(cv::countNonZero(diff.reshape(1))) /
                       static_cast<double>(diff.total() * 3);
  std::printf("Lab grid against OpenCV's Lab2BGR: max %g levels, %.4f %% of channels differ\n",
              max_level, 100.0 * share);
  EXPECT_LE(max_level, 1.0);
  EXPECT_LT(share, 0.001);
}

// A third reference, from python3's scikit-image (or colour-science) when installed. scikit-image
// uses OpenCV's matrix and nearly its white point (0.95047, 1.08883); colour-science derives its
// matrix and white point from the sRGB primaries and uses the exact CIE ε and κ. Their formulas
// with those constants, evaluated here in plain Python on the same grid, differ from ours by at
// most 0.0053 (scikit-image) and 0.014 (colour-science) ΔE; neither library is installed on the
// development machine, so the bounds below are those estimates with a margin.
TEST(LabConversion, AgreesWithAPythonColourLibrary) {
  const testing::ScratchDir dir("easel-lab-reference");
  const std::filesystem::path out = dir / "lab.f64";
  const std::filesystem::path script =
      testing::source_dir() / "perception/tests/reference/lab_reference.py";
  constexpr int kStep = 5;
  const std::string command =
      "python3 '" + script.string() + "' " + std::to_string(kStep) + " '" + out.string() + "' 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string said;
  std::array<char, 256> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr)
    said += buffer.data();
  const int status = pclose(pipe);
  if (!said.empty() && said.back() == '\n') said.pop_back();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    GTEST_SKIP() << "no python colour library to compare with: " << said;
  }
  std::vector<int> levels;
  for (int v = 0; v < 256; v += kStep)
    levels.push_back(v);
  if (levels.back() != 255) levels.push_back(255);
  std::ifstream in(out, std::ios::binary);
  Differences d;
  for (int r : levels) {
    for (int g : levels) {
      for (int b : levels) {
        std::array<double, 3> ref{};
        in.read(reinterpret_cast<char*>(ref.data()), sizeof ref);
        ASSERT_TRUE(in) << "short reference file";
        const Lab ours = srgb_to_lab(
            cv::Vec3b(static_cast<uchar>(r), static_cast<uchar>(g), static_cast<uchar>(b)));
        d.add(delta_e({ours.L, ours.a, ours.b}, cv::Vec3d(ref[0], ref[1], ref[2])));
      }
    }
  }
  std::printf("%zu colours against %s: max |ΔE| %.4f, mean %.5f\n", d.n, said.c_str(), d.max,
              d.mean());
  const bool skimage = said == "scikit-image";
  EXPECT_LT(d.max, skimage ? 0.02 : 0.05);
  EXPECT_LT(d.mean(), skimage ? 0.01 : 0.02);
}

}  // namespace
}  // namespace easel::perception
