// The colour-cell front end of the one-pass methods (src/colour/colour_cells.hpp) and its use by
// cluster_and_label().

#include "../../src/colour/colour_cells.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "easel/perception/colour_reduction.hpp"

namespace easel::perception {
namespace {

cv::Mat noisy_image(int w, int h, unsigned seed) {
  cv::Mat img(h, w, CV_8UC3);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> any(0, 255);
  std::normal_distribution<float> noise(0.F, 4.F);
  // Smooth blobs of colour plus noise and some isolated odd pixels: many distinct cells, some
  // met only outside a sparse sample.
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float fx = static_cast<float>(x) / static_cast<float>(w);
      const float fy = static_cast<float>(y) / static_cast<float>(h);
      cv::Vec3b& p = img.at<cv::Vec3b>(y, x);
      p = {cv::saturate_cast<uchar>(200 * fx + noise(rng)),
           cv::saturate_cast<uchar>(180 * fy + noise(rng)),
           cv::saturate_cast<uchar>(120 + 100 * fx * fy + noise(rng))};
      if (any(rng) < 3)
        p = {static_cast<uchar>(any(rng)), static_cast<uchar>(any(rng)),
             static_cast<uchar>(any(rng))};
    }
  }
  return img;
}

std::uint32_t key(const cv::Vec3b& bgr) {
  return (static_cast<std::uint32_t>(bgr[2] >> 2) << 12) |
         (static_cast<std::uint32_t>(bgr[1] >> 2) << 6) | static_cast<std::uint32_t>(bgr[0] >> 2);
}

TEST(ColourCells, BinsTheSampleInTheOrderItFirstMeetsEachCell) {
  const cv::Mat img = noisy_image(37, 23, 1);
  const std::size_t step = 3;
  const detail::ColourCells cells = detail::bin_colours(img, cv::Mat(), step);
  // Recount by hand.
  std::vector<std::uint32_t> order;
  std::map<std::uint32_t, std::array<double, 4>> sums;
  for (std::size_t i = 0; i < img.total(); i += step) {
    const cv::Vec3b p = img.at<cv::Vec3b>(static_cast<int>(i / 37), static_cast<int>(i % 37));
    if (sums.count(key(p)) == 0) order.push_back(key(p));
    auto& s = sums[key(p)];
    s[0] += 1;
    s[1] += p[2];
    s[2] += p[1];
    s[3] += p[0];
  }
  ASSERT_EQ(cells.keys, order);
  for (std::size_t i = 0; i < order.size(); ++i) {
    const auto& s = sums[order[i]];
    EXPECT_EQ(cells.weights[i], s[0]);
    EXPECT_NEAR(cells.mean_r[i], s[1] / s[0], 1e-4);
    EXPECT_NEAR(cells.mean_g[i], s[2] / s[0], 1e-4);
    EXPECT_NEAR(cells.mean_b[i], s[3] / s[0], 1e-4);
  }
  // The probe, as cluster_colours() takes it: the sample at or before the centre pixel (row 11,
  // column 18 → index 425; the sample 423).
  const cv::Vec3b probe = img.at<cv::Vec3b>(423 / 37, 423 % 37);
  EXPECT_EQ(cells.keys[cells.probe], key(probe));
}

TEST(ColourCells, CoarseCellsMergeEightFineOnesWithTheirWeights) {
  const cv::Mat img = noisy_image(64, 40, 2);
  const detail::ColourCells fine = detail::bin_colours(img, cv::Mat(), 2);
  const detail::ColourCells coarse = detail::coarsen(fine);
  EXPECT_LT(coarse.keys.size(), fine.keys.size());
  double fine_total = 0, coarse_total = 0, fine_r = 0, coarse_r = 0;
  for (std::size_t i = 0; i < fine.keys.size(); ++i) {
    fine_total += fine.weights[i];
    fine_r += fine.weights[i] * fine.mean_r[i];
  }
  for (std::size_t i = 0; i < coarse.keys.size(); ++i) {
    coarse_total += coarse.weights[i];
    coarse_r += coarse.weights[i] * coarse.mean_r[i];
    // Every 5-bit cell's mean lies inside its 8-level range.
    const float lo = static_cast<float>(((coarse.keys[i] >> 10) & 31U) * 8U);
    EXPECT_GE(coarse.mean_r[i], lo);
    EXPECT_LE(coarse.mean_r[i], lo + 7.F);
  }
  EXPECT_EQ(coarse_total, fine_total);
  EXPECT_NEAR(coarse_r, fine_r, 1e-6 * fine_r);
  // The first fine cell's coarse cell comes first; the probe follows its fine cell.
  const std::uint32_t k0 = fine.keys[0];
  EXPECT_EQ(coarse.keys[0], ((k0 >> 13) << 10) | (((k0 >> 7) & 31U) << 5) | ((k0 >> 1) & 31U));
  const std::uint32_t kp = fine.keys[fine.probe];
  EXPECT_EQ(coarse.keys[coarse.probe],
            ((kp >> 13) << 10) | (((kp >> 7) & 31U) << 5) | ((kp >> 1) & 31U));
}

// Labels through the cells: a pixel gets the label of its cell — the sampled cells' labels as
// given, the others' from the labeller at the cell's centre colour — on the whole image (the
// vector loop), with a partial mask and on a non-continuous view (the scalar loop).
TEST(ColourCells, EveryPixelTakesItsCellsLabel) {
  const cv::Mat whole = noisy_image(131, 47, 3);
  const cv::Mat view = whole(cv::Rect(7, 3, 101, 37));  // not continuous
  cv::Mat partial(whole.size(), CV_8UC1, cv::Scalar(0));
  cv::circle(partial, {60, 20}, 19, cv::Scalar(255), cv::FILLED);
  struct Case {
    cv::Mat image, mask;
  };
  for (const Case& c : {Case{whole, cv::Mat()}, Case{whole, partial}, Case{view, cv::Mat()}}) {
    for (std::size_t step : {1U, 4U, 29U}) {
      detail::ColourCells cells = detail::bin_colours(c.image, c.mask, step);
      std::vector<std::uint8_t> sampled(cells.keys.size());
      std::map<std::uint32_t, std::uint8_t> expected;
      for (std::size_t i = 0; i < cells.keys.size(); ++i) {
        sampled[i] = static_cast<std::uint8_t>(255 - i % 200);  // label 255 included
        expected[cells.keys[i]] = sampled[i];
      }
      // The labeller names a colour by its levels, so the test can tell which colour it was given.
      auto labeller = [](const float* r, const float* g, const float* b, std::size_t n,
                         std::uint8_t* out) {
        for (std::size_t i = 0; i < n; ++i) {
          EXPECT_EQ(std::fmod(r[i], 4.F), 1.5F);  // cell centres are 4q + 1.5
          out[i] = static_cast<std::uint8_t>(
              (static_cast<int>(r[i]) + static_cast<int>(g[i]) + static_cast<int>(b[i])) % 50);
        }
      };
      const std::vector<std::uint8_t> labels =
          detail::label_pixels(c.image, c.mask, cells, sampled, labeller);
      std::size_t j = 0;
      std::size_t unsampled = 0;
      for (int y = 0; y < c.image.rows; ++y) {
        for (int x = 0; x < c.image.cols; ++x) {
          if (!c.mask.empty() && c.mask.at<std::uint8_t>(y, x) == 0) continue;
          ASSERT_LT(j, labels.size());
          const cv::Vec3b p = c.image.at<cv::Vec3b>(y, x);
          const std::uint8_t got = labels[j++];
          const auto it = expected.find(key(p));
          if (it != expected.end()) {
            EXPECT_EQ(got, it->second) << "step " << step << " at " << x << "," << y;
          } else {
            ++unsampled;
            const int r = static_cast<int>((p[2] >> 2) * 4U + 1U);
            const int g = static_cast<int>((p[1] >> 2) * 4U + 1U);
            const int b = static_cast<int>((p[0] >> 2) * 4U + 1U);
            EXPECT_EQ(got, (r + g + b) % 50) << "step " << step;
          }
        }
      }
      EXPECT_EQ(j, labels.size());
      if (step == 1) {
        EXPECT_EQ(unsampled, 0U);
      }
      if (step == 29) {
        EXPECT_GT(unsampled, 50U);
      }
    }
  }
}

TEST(ColourCells, AFullMaskTakesTheSamePathAsNoMask) {
  // The unmasked image takes the vector loops, a mask the scalar ones: same answer.
  const cv::Mat img = noisy_image(90, 50, 4);
  const cv::Mat full(img.size(), CV_8UC1, cv::Scalar(255));
  for (auto method : {ColourReductionMethod::kSubMdcKmeans, ColourReductionMethod::kMdcKmeans,
                      ColourReductionMethod::kKmeans}) {
    for (auto space : {ClusteringSpace::kRgb, ClusteringSpace::kLab}) {
      ColourReductionOptions o;
      o.method = method;
      o.space = space;
      o.k = 12;
      o.sample_step = 5;
      const ColourClustering a = cluster_and_label(img, cv::Mat(), o);
      const ColourClustering b = cluster_and_label(img, full, o);
      EXPECT_EQ(a.centres, b.centres) << to_string(method) << " " << to_string(space);
      EXPECT_EQ(a.labels, b.labels) << to_string(method) << " " << to_string(space);
    }
  }
}

TEST(ColourCells, LabelsAreTheNearestCentreOfTheCellColour) {
  // Against a per-pixel assignment: a pixel may only differ where it lies within a cell's width of
  // the boundary between two centres, and then by little.
  const cv::Mat img = noisy_image(160, 120, 5);
  ColourReductionOptions o;
  o.k = 16;
  const ColourClustering c = cluster_and_label(img, cv::Mat(), o);
  ASSERT_EQ(c.labels.size(), img.total());
  const ClusteringInput in = make_clustering_input(img, cv::Mat(), ClusteringSpace::kLab);
  std::vector<std::uint8_t> exact(img.total());
  assign_nearest(in.points, c.centres, exact);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < exact.size(); ++i) {
    if (exact[i] == c.labels[i]) continue;
    ++differ;
    auto d = [&](std::uint8_t l) {
      const ColourVec& m = c.centres[l];
      return std::hypot(in.points.c0[i] - m[0], in.points.c1[i] - m[1], in.points.c2[i] - m[2]);
    };
    // At most twice the largest CIELAB diameter of a cell (5.7 ΔE76, near saturated blue).
    EXPECT_LT(d(c.labels[i]) - d(exact[i]), 11.5) << i;
  }
  EXPECT_LT(differ, exact.size() / 20);
}

TEST(ColourCells, FlatColoursKeepTheirExactValue) {
  // Cells stand at their pixels' mean colour, not the cell centre.
  cv::Mat img(30, 40, CV_8UC3, cv::Scalar(13, 201, 99));
  img(cv::Rect(0, 0, 20, 30)).setTo(cv::Scalar(250, 2, 61));
  for (auto space : {ClusteringSpace::kRgb, ClusteringSpace::kLab}) {
    ColourReductionOptions o;
    o.k = 2;
    o.space = space;
    const ColourReduction r = reduce_colours(img, cv::Mat(), o);
    ASSERT_EQ(r.palette.size(), 2U);
    cv::Mat diff;
    cv::absdiff(img, r.reduced, diff);
    double max_diff = 0;
    cv::minMaxLoc(diff.reshape(1), nullptr, &max_diff);
    EXPECT_LE(max_diff, 1.0) << to_string(space);
  }
}

TEST(ColourCells, CellsAndPixelsAgreeOnANaturalLookingImage) {
  // The cell front end is an approximation of the per-pixel method: its error stays close.
  const cv::Mat img = noisy_image(200, 150, 6);
  ColourReductionOptions cells;
  ColourReductionOptions pixels = cells;
  pixels.colour_cells = false;
  auto mse = [&](const ColourReductionOptions& o) {
    const ColourClustering c = cluster_and_label(img, cv::Mat(), o);
    const ClusteringInput in = make_clustering_input(img, cv::Mat(), ClusteringSpace::kLab);
    double se = 0;
    for (std::size_t i = 0; i < c.labels.size(); ++i) {
      const ColourVec& m = c.centres[c.labels[i]];
      const double d0 = in.points.c0[i] - m[0], d1 = in.points.c1[i] - m[1],
                   d2 = in.points.c2[i] - m[2];
      se += d0 * d0 + d1 * d1 + d2 * d2;
    }
    return se / static_cast<double>(c.labels.size());
  };
  const double with_cells = mse(cells);
  const double per_pixel = mse(pixels);
  EXPECT_LT(with_cells, 1.25 * per_pixel);
  EXPECT_GT(with_cells, 0.0);
}

// Few colours at cell resolution: the palette still gets every colour k has room for.
TEST(ColourCells, ImagesWithFewCellsKeepTheirColours) {
  // A low-contrast ramp: 16 grey levels in four 4-level cells (two 8-level ones).
  cv::Mat ramp(20, 64, CV_8UC3);
  for (int x = 0; x < ramp.cols; ++x)
    ramp.col(x).setTo(cv::Scalar::all(240 + x / 4));
  ColourReductionOptions o;
  o.k = 16;
  EXPECT_EQ(reduce_colours(ramp, cv::Mat(), o).palette.size(), 16U);
  // Two flat colours inside one 4-level cell stay two, exactly.
  cv::Mat two(10, 20, CV_8UC3, cv::Scalar::all(100));
  two(cv::Rect(0, 0, 10, 10)).setTo(cv::Scalar::all(102));
  o.k = 2;
  const ColourReduction r = reduce_colours(two, cv::Mat(), o);
  ASSERT_EQ(r.palette.size(), 2U);
  EXPECT_EQ(cv::norm(r.reduced, two, cv::NORM_INF), 0.0);
  // The automatic count can then meet a tight target on the ramp.
  AutoColourCountOptions a;
  a.target_p99_delta_e2000 = 0.5;
  const AutoColourCount automatic =
      reduce_colours_auto(ramp, cv::Mat(), ColourReductionOptions{}, a);
  EXPECT_TRUE(automatic.met_target);
  EXPECT_LE(automatic.k, 16);
  // Many fine cells but few coarse ones (k = 64 on a 256-cell gradient): the seeds move to the
  // fine cells, so every colour k allows is found.
  cv::Mat gradient(32, 256, CV_8UC3);
  for (int x = 0; x < gradient.cols; ++x)
    gradient.col(x).setTo(cv::Scalar(x, 128 + x / 8, 64));
  o.k = 64;
  EXPECT_EQ(reduce_colours(gradient, cv::Mat(), o).palette.size(), 64U);
}

TEST(ColourCells, RejectsBadOptionsAndEmptyMasks) {
  const cv::Mat img = noisy_image(20, 10, 7);
  ColourReductionOptions o;
  o.coarse_refine_iterations = -1;
  try {
    (void)cluster_and_label(img, cv::Mat(), o);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("coarse_refine_iterations"), std::string::npos);
  }
  o = {};
  o.refine_weight_exponent = 1.5F;
  try {
    (void)cluster_and_label(img, cv::Mat(), o);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("refine_weight_exponent"), std::string::npos);
  }
  o = {};
  EXPECT_THROW((void)cluster_and_label(img, cv::Mat(img.size(), CV_8UC1, cv::Scalar(0)), o),
               std::invalid_argument);
}

}  // namespace
}  // namespace easel::perception
