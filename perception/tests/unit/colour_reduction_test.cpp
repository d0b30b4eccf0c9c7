#include "easel/perception/colour_reduction.hpp"

#include <gtest/gtest.h>

#include <random>

namespace easel::perception {
namespace {

// Four flat quadrants (BGR) with mild noise.
cv::Mat quadrants(int w = 64, int h = 48) {
  cv::Mat img(h, w, CV_8UC3);
  const cv::Vec3b colours[4] = {{200, 30, 30}, {30, 200, 30}, {30, 30, 200}, {220, 220, 220}};
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> noise(-3, 3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const cv::Vec3b c = colours[(y >= h / 2 ? 2 : 0) + (x >= w / 2 ? 1 : 0)];
      img.at<cv::Vec3b>(y, x) = {cv::saturate_cast<uchar>(c[0] + noise(rng)),
                                 cv::saturate_cast<uchar>(c[1] + noise(rng)),
                                 cv::saturate_cast<uchar>(c[2] + noise(rng))};
    }
  }
  return img;
}

TEST(ReduceColours, FindsTheFourQuadrantColoursWithEveryMethodAndSpace) {
  const cv::Mat img = quadrants();
  for (auto method : {ColourReductionMethod::kSubMdcKmeans, ColourReductionMethod::kMdcKmeans,
                      ColourReductionMethod::kMdcKmeansNaive, ColourReductionMethod::kQuality}) {
    for (auto space : {ClusteringSpace::kRgb, ClusteringSpace::kLab}) {
      ColourReductionOptions o;
      o.method = method;
      o.space = space;
      o.k = 4;
      const ColourReduction r = reduce_colours(img, cv::Mat(), o);
      ASSERT_EQ(r.palette.size(), 4U) << to_string(method) << " " << to_string(space);
      double share = 0.0;
      for (const auto& e : r.palette)
        share += e.share;
      EXPECT_NEAR(share, 1.0, 1e-9);
      // Every pixel is rendered with its quadrant's colour: within the noise of the original.
      cv::Mat diff;
      cv::absdiff(img, r.reduced, diff);
      double max_diff = 0;
      cv::minMaxLoc(diff.reshape(1), nullptr, &max_diff);
      EXPECT_LE(max_diff, 6.0) << to_string(method) << " " << to_string(space);
      // Labels index the palette colour the reduced image shows.
      const auto& p = r.palette[r.labels.at<uchar>(40, 60)].srgb;
      EXPECT_EQ(r.reduced.at<cv::Vec3b>(40, 60), cv::Vec3b(p[2], p[1], p[0]));
    }
  }
}

TEST(ReduceColours, OnlyMaskedPixelsCount) {
  cv::Mat img = quadrants();
  cv::Mat mask(img.size(), CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(0, 0, 32, 48)).setTo(255);  // the left half: two colours
  ColourReductionOptions o;
  o.k = 2;
  const ColourReduction r = reduce_colours(img, mask, o);
  ASSERT_EQ(r.palette.size(), 2U);
  EXPECT_EQ(r.palette[0].pixel_count + r.palette[1].pixel_count, 32U * 48U);
  EXPECT_EQ(r.labels.at<uchar>(10, 50), ColourReduction::kOutsideMask);
  EXPECT_EQ(r.reduced.at<cv::Vec3b>(10, 50), cv::Vec3b(255, 255, 255));
  EXPECT_LT(r.labels.at<uchar>(10, 10), 2);
}

TEST(ReduceColours, SubMdcKeepsARareContrastingColourThatKmeansMerges) {
  // A grey ramp with a tiny saturated red patch (0.2 % of the pixels).
  cv::Mat img(100, 100, CV_8UC3);
  for (int y = 0; y < 100; ++y) {
    for (int x = 0; x < 100; ++x)
      img.at<cv::Vec3b>(y, x) = cv::Vec3b::all(static_cast<uchar>(x * 2));
  }
  img(cv::Rect(50, 50, 4, 5)).setTo(cv::Scalar(0, 0, 255));
  ColourReductionOptions o;
  o.k = 4;
  const Lab red = srgb_to_lab({255, 0, 0});
  auto closest_to_red = [&](const ColourReduction& r) {
    double best = 1e9;
    for (const auto& e : r.palette)
      best = std::min(best, delta_e2000(e.lab, red));
    return best;
  };
  EXPECT_LT(closest_to_red(reduce_colours(img, cv::Mat(), o)), 5.0);
  o.method = ColourReductionMethod::kKmeans;
  EXPECT_GT(closest_to_red(reduce_colours(img, cv::Mat(), o)), 20.0);
}

TEST(ReduceColours, RejectsBadInputNamingIt) {
  const cv::Mat img = quadrants();
  auto message = [&](const cv::Mat& image, const cv::Mat& mask, ColourReductionOptions o) {
    try {
      (void)reduce_colours(image, mask, o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  ColourReductionOptions o;
  o.k = 0;
  EXPECT_NE(message(img, cv::Mat(), o).find("k must be in 1..256"), std::string::npos);
  o.k = 257;
  EXPECT_NE(message(img, cv::Mat(), o).find("k must be in 1..256"), std::string::npos);
  o.k = 256;
  const cv::Mat full(img.size(), CV_8UC1, cv::Scalar(255));
  EXPECT_NE(message(img, full, o).find("at most 255 with a mask"), std::string::npos);
  o.k = 4;
  EXPECT_NE(message(img, cv::Mat(img.size(), CV_8UC1, cv::Scalar(0)), o).find("selects no pixel"),
            std::string::npos);
  EXPECT_NE(message(img, cv::Mat(10, 10, CV_8UC1, cv::Scalar(255)), o).find("mask is 10x10"),
            std::string::npos);
  EXPECT_NE(message(img, cv::Mat(img.size(), CV_32FC1, cv::Scalar(1)), o).find("single-channel"),
            std::string::npos);
  EXPECT_NE(message(cv::Mat(4, 4, CV_8UC1), cv::Mat(), o).find("3-channel"), std::string::npos);
  o.method = ColourReductionMethod::kKmeans;
  o.kmeans_passes = 0;
  EXPECT_NE(message(img, cv::Mat(), o).find("kmeans_passes"), std::string::npos);
  o = {};
  o.sample_step = 0;
  EXPECT_NE(message(img, cv::Mat(), o).find("sample_step"), std::string::npos);
  o.sample_step = 65;
  EXPECT_NE(message(img, cv::Mat(), o).find("sample_step"), std::string::npos);
  o = {};
  o.refine_iterations = -1;
  EXPECT_NE(message(img, cv::Mat(), o).find("refine_iterations"), std::string::npos);
}

// A smooth image with many colours, for the sampled clustering.
cv::Mat gradient_image() {
  cv::Mat img(60, 80, CV_8UC3);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x)
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(3 * x), static_cast<uchar>(4 * y),
                                          static_cast<uchar>((x * y) % 256));
  }
  return img;
}

TEST(ClusterColours, SampleStepOneWithoutRefinementIsThePapersComposition) {
  const ClusteringInput in =
      make_clustering_input(gradient_image(), cv::Mat(), ClusteringSpace::kLab);
  ColourReductionOptions o;
  o.k = 8;
  o.sample_step = 1;
  o.refine_iterations = 0;
  std::vector<ColourVec> expected = sub_mdc_centres(in.points, 8, in.probe);
  online_kmeans(in.points, expected);
  EXPECT_EQ(cluster_colours(in, o), expected);
}

TEST(ClusterColours, SampledClusteringSeesOnlyTheSampleAndTheBatchStepLowersItsError) {
  const ClusteringInput in =
      make_clustering_input(gradient_image(), cv::Mat(), ClusteringSpace::kLab);
  ColourReductionOptions o;
  o.k = 8;
  o.sample_step = 3;
  o.refine_iterations = 0;
  // The same centres as clustering the sample on its own.
  ClusteringInput sample;
  for (std::size_t i = 0; i < in.points.size(); i += 3) {
    sample.points.c0.push_back(in.points.c0[i]);
    sample.points.c1.push_back(in.points.c1[i]);
    sample.points.c2.push_back(in.points.c2[i]);
  }
  sample.probe = in.probe / 3;
  ColourReductionOptions literal = o;
  literal.sample_step = 1;
  const std::vector<ColourVec> unrefined = cluster_colours(in, o);
  EXPECT_EQ(unrefined, cluster_colours(sample, literal));
  // One batch step never raises the sample's squared error, and here it lowers it.
  o.refine_iterations = 1;
  const std::vector<ColourVec> refined = cluster_colours(in, o);
  std::vector<std::uint8_t> labels(sample.points.size());
  const double before = assign_nearest(sample.points, unrefined, labels);
  const double after = assign_nearest(sample.points, refined, labels);
  EXPECT_LT(after, before);
}

TEST(ReduceColours, NamesRoundTrip) {
  for (auto m : {ColourReductionMethod::kSubMdcKmeans, ColourReductionMethod::kMdcKmeans,
                 ColourReductionMethod::kMdcKmeansNaive, ColourReductionMethod::kKmeans,
                 ColourReductionMethod::kQuality}) {
    EXPECT_EQ(parse_colour_reduction_method(to_string(m)), m);
  }
  EXPECT_EQ(parse_clustering_space("rgb"), ClusteringSpace::kRgb);
  EXPECT_THROW((void)parse_colour_reduction_method("octree"), std::invalid_argument);
  EXPECT_THROW((void)parse_clustering_space("hsv"), std::invalid_argument);
}

TEST(ReduceColoursAuto, PicksTheSmallestKThatMeetsTheTarget) {
  // Five well-separated flat colours in stripes: k = 5 renders them exactly, k = 4 cannot.
  cv::Mat img(40, 50, CV_8UC3);
  const cv::Vec3b colours[5] = {{0, 0, 0}, {255, 255, 255}, {0, 0, 255}, {0, 255, 0}, {255, 0, 0}};
  for (int x = 0; x < 50; ++x)
    img.col(x).setTo(cv::Scalar(colours[x / 10]));
  AutoColourCountOptions a;
  a.target_p99_delta_e2000 = 1.0;
  a.max_k = 32;
  const AutoColourCount r = reduce_colours_auto(img, cv::Mat(), ColourReductionOptions{}, a);
  EXPECT_TRUE(r.met_target);
  EXPECT_EQ(r.k, 5);
  EXPECT_LT(r.p99_delta_e2000, 1.0);
  a.max_k = 3;
  const AutoColourCount capped = reduce_colours_auto(img, cv::Mat(), ColourReductionOptions{}, a);
  EXPECT_FALSE(capped.met_target);
  EXPECT_EQ(capped.k, 3);
  a.min_k = 0;
  EXPECT_THROW((void)reduce_colours_auto(img, cv::Mat(), ColourReductionOptions{}, a),
               std::invalid_argument);
}

}  // namespace
}  // namespace easel::perception
