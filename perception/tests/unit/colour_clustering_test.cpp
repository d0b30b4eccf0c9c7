#include "easel/perception/colour_clustering.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "../../src/colour/clustering_kernels.hpp"

namespace easel::perception {
namespace {

using ::testing::ElementsAre;

ColourPoints line(std::initializer_list<float> xs) {
  std::vector<ColourVec> v;
  for (float x : xs)
    v.push_back({x, 0.F, 0.F});
  return make_colour_points(v);
}

std::vector<float> first_channel(const std::vector<ColourVec>& c) {
  std::vector<float> out;
  for (const auto& v : c)
    out.push_back(v[0]);
  return out;
}

// Clustered random colours, the shape of a natural image's colour cloud.
ColourPoints random_cloud(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.F, 6.F);
  std::uniform_int_distribution<int> which(0, 5);
  const ColourVec modes[6] = {{20, 5, 5}, {50, -20, 30}, {70, 10, -40},
                              {90, 0, 0}, {40, 60, 20},  {55, 0, 0}};
  std::vector<ColourVec> v;
  for (std::size_t i = 0; i < n; ++i) {
    const ColourVec& m = modes[which(rng)];
    v.push_back({m[0] + noise(rng), m[1] + noise(rng), m[2] + noise(rng)});
  }
  return make_colour_points(v);
}

TEST(Mdc, EachNewCentreIsThePixelFarthestFromItsNearestCentre) {
  // Probe 0 → c1 = 100 (farthest from the probe), c2 = 0 (farthest from 100). For c3 the distances
  // to the nearest centre are 10→10, 50→50, 60→40, so 50 wins; "farthest from the latest centre"
  // would pick 60 and "largest summed distance" would pick 10 or 60.
  const ColourPoints p = line({0, 10, 100, 50, 60});
  for (MdcVariant v : {MdcVariant::kNaive, MdcVariant::kCached}) {
    EXPECT_THAT(first_channel(mdc_centres(p, 3, 0, v)), ElementsAre(100.F, 0.F, 50.F));
  }
}

TEST(Mdc, StopsWhenEveryPixelEqualsACentre) {
  const ColourPoints p = line({5, 7, 5, 7, 5});
  EXPECT_EQ(mdc_centres(p, 8, 0, MdcVariant::kCached).size(), 2U);
  EXPECT_EQ(mdc_centres(p, 8, 0, MdcVariant::kNaive).size(), 2U);
}

TEST(Mdc, NaiveAndCachedAgreeOnACloud) {
  const ColourPoints p = random_cloud(3000, 1);
  EXPECT_EQ(mdc_centres(p, 12, 1500, MdcVariant::kNaive),
            mdc_centres(p, 12, 1500, MdcVariant::kCached));
}

TEST(Mdc, RejectsBadArguments) {
  const ColourPoints p = line({1, 2});
  EXPECT_THROW((void)mdc_centres(p, 0, 0), std::invalid_argument);
  EXPECT_THROW((void)mdc_centres(p, 257, 0), std::invalid_argument);
  EXPECT_THROW((void)mdc_centres(p, 2, 5), std::invalid_argument);
  EXPECT_THROW((void)mdc_centres(ColourPoints{}, 2, 0), std::invalid_argument);
}

TEST(SubMdc, ReplacesTheWeakestCentreWhenAPixelIsFartherThanItsRadius) {
  // c1 = 100. Scan: 0 is added (radius 100), 2 is added (radius 2, now full), 10 is 8 from its
  // nearest centre > 2 → replaces 2; 50 is 40 away > 8 → replaces 10. 100 itself is at distance 0.
  const ColourPoints p = line({0, 2, 10, 100, 50});
  EXPECT_THAT(first_channel(sub_mdc_centres(p, 3, 0)), ElementsAre(100.F, 0.F, 50.F));
}

TEST(SubMdc, NeverExceedsKAndNeverAddsADuplicate) {
  const ColourPoints p = random_cloud(4000, 2);
  for (int k : {1, 2, 5, 16, 64}) {
    const auto c = sub_mdc_centres(p, k, 0);
    EXPECT_LE(static_cast<int>(c.size()), k);
    EXPECT_EQ(static_cast<int>(c.size()), k);  // 4000 distinct colours: it fills up
    for (std::size_t i = 0; i < c.size(); ++i) {
      for (std::size_t j = i + 1; j < c.size(); ++j)
        EXPECT_NE(c[i], c[j]);
    }
  }
  EXPECT_EQ(sub_mdc_centres(line({3, 3, 9, 9}), 5, 0).size(), 2U);
}

TEST(FirstDistinct, TakesTheFirstKDistinctColoursInScanOrder) {
  EXPECT_THAT(first_channel(first_distinct_colours(line({4, 4, 1, 4, 7, 1, 9}), 3)),
              ElementsAre(4.F, 1.F, 7.F));
}

TEST(OnlineKmeans, EachPixelMovesItsNearestCentreToTheRunningMean) {
  std::vector<ColourVec> c{{0, 0, 0}, {10, 0, 0}};
  online_kmeans(line({1, 9, 2}), c);
  // The centre counts as one sample: 0 → (0+1)/2 = 0.5 → (0+1+2)/3 = 1; 10 → (10+9)/2 = 9.5.
  EXPECT_THAT(first_channel(c), ElementsAre(1.F, 9.5F));
}

TEST(OnlineKmeans, RestartAtZeroLetsTheFirstMemberOverwriteTheCentre) {
  std::vector<ColourVec> c{{0, 0, 0}, {10, 0, 0}};
  OnlineKmeansOptions o;
  o.counts = CountPolicy::kRestartAtZero;
  online_kmeans(line({1, 9, 2}), c, o);
  EXPECT_THAT(first_channel(c), ElementsAre(1.5F, 9.F));
}

TEST(OnlineKmeans, ForwardBackwardDiffersFromForwardForward) {
  // A ramp: the second pass sees the pixels in the other order, so the running means end elsewhere.
  const ColourPoints p = line({0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11});
  const std::vector<ColourVec> start{{0, 0, 0}, {11, 0, 0}};
  OnlineKmeansOptions ff;
  ff.passes = 2;
  ff.order = PassOrder::kForward;
  OnlineKmeansOptions fb = ff;
  fb.order = PassOrder::kForwardBackward;
  auto a = start;
  auto b = start;
  online_kmeans(p, a, ff);
  online_kmeans(p, b, fb);
  EXPECT_NE(a, b);
  // One pass is the same in both orders' first step.
  OnlineKmeansOptions one = fb;
  one.passes = 1;
  auto c = start;
  auto d = start;
  online_kmeans(p, c, one);
  one.order = PassOrder::kForward;
  online_kmeans(p, d, one);
  EXPECT_EQ(c, d);
}

TEST(OnlineKmeans, AccumulatingCountsDifferFromPerPassRestart) {
  const ColourPoints p = random_cloud(500, 3);
  std::vector<ColourVec> a = first_distinct_colours(p, 4);
  std::vector<ColourVec> b = a;
  OnlineKmeansOptions o;
  o.passes = 2;
  online_kmeans(p, a, o);
  o.counts = CountPolicy::kAccumulate;
  online_kmeans(p, b, o);
  EXPECT_NE(a, b);
}

// A point of weight w stands for w copies of it met one after another (the colour cells' reading).
TEST(OnlineKmeans, AWeightIsThatManyRepeatsInARow) {
  const std::vector<ColourVec> colours = {
      {10, 0, 0}, {12, 1, 0}, {40, 5, 5}, {11, 0, 1}, {44, 4, 6}};
  const std::vector<float> weights = {3, 1, 7, 2, 5};
  std::vector<ColourVec> repeated;
  for (std::size_t i = 0; i < colours.size(); ++i)
    repeated.insert(repeated.end(), static_cast<std::size_t>(weights[i]), colours[i]);
  for (auto order : {PassOrder::kForward, PassOrder::kForwardBackward}) {
    OnlineKmeansOptions o;
    o.passes = 3;
    o.order = order;
    std::vector<ColourVec> a = {{0, 0, 0}, {50, 0, 0}};
    std::vector<ColourVec> b = a;
    online_kmeans(make_colour_points(colours), weights, a, o);
    // Backward passes reverse the cells, not the copies; copies of one colour commute anyway.
    online_kmeans(make_colour_points(repeated), b, o);
    for (std::size_t m = 0; m < a.size(); ++m) {
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(a[m][c], b[m][c], 1e-4) << "centre " << m;
    }
  }
  std::vector<ColourVec> c = {{0, 0, 0}};
  EXPECT_THROW(online_kmeans(make_colour_points(colours), std::vector<float>{1, 2}, c),
               std::invalid_argument);
  for (float bad : {0.F, -1.F, std::numeric_limits<float>::quiet_NaN()}) {
    std::vector<float> w = weights;
    w[2] = bad;
    EXPECT_THROW(online_kmeans(make_colour_points(colours), w, c), std::invalid_argument) << bad;
    EXPECT_THROW(lloyd_kmeans(make_colour_points(colours), w, c), std::invalid_argument) << bad;
  }
}

TEST(Lloyd, AWeightIsThatManyCopies) {
  const ColourPoints cloud = random_cloud(500, 21);
  std::mt19937 rng(4);
  std::uniform_int_distribution<int> count(1, 5);
  std::vector<float> w(cloud.size());
  std::vector<ColourVec> copies;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    w[i] = static_cast<float>(count(rng));
    copies.insert(copies.end(), static_cast<std::size_t>(w[i]), cloud.at(i));
  }
  std::vector<ColourVec> a = first_distinct_colours(cloud, 6);
  std::vector<ColourVec> b = a;
  LloydOptions o;
  o.max_iterations = 5;
  o.tolerance = 0.F;
  EXPECT_EQ(lloyd_kmeans(cloud, w, a, o), 5);
  lloyd_kmeans(make_colour_points(copies), b, o);
  for (std::size_t m = 0; m < a.size(); ++m) {
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(a[m][c], b[m][c], 1e-3) << "centre " << m;
  }
  // Unit weights are the unweighted algorithm.
  std::vector<ColourVec> u = first_distinct_colours(cloud, 6);
  std::vector<ColourVec> v = u;
  lloyd_kmeans(cloud, std::vector<float>(cloud.size(), 1.F), u, o);
  lloyd_kmeans(cloud, v, o);
  EXPECT_EQ(u, v);
}

TEST(Lloyd, LowersTheSquaredErrorOfItsStart) {
  const ColourPoints p = random_cloud(3000, 4);
  std::vector<ColourVec> c = first_distinct_colours(p, 6);
  std::vector<std::uint8_t> labels(p.size());
  const double before = assign_nearest(p, c, labels);
  EXPECT_GT(lloyd_kmeans(p, c), 1);
  const double after = assign_nearest(p, c, labels);
  EXPECT_LT(after, 0.5 * before);
}

TEST(AssignNearest, PicksTheLowestIndexOnTiesAndChecksSizes) {
  const ColourPoints p = line({5, 0, 10});
  const std::vector<ColourVec> c{{0, 0, 0}, {10, 0, 0}};
  std::vector<std::uint8_t> labels(3);
  EXPECT_FLOAT_EQ(static_cast<float>(assign_nearest(p, c, labels)), 25.F);
  EXPECT_THAT(labels, ElementsAre(0, 0, 1));
  std::vector<std::uint8_t> short_labels(2);
  EXPECT_THROW((void)assign_nearest(p, c, short_labels), std::invalid_argument);
}

// The AVX2 kernels must give bit-identical results to the portable ones.
class SimdKernels : public ::testing::Test {
 protected:
  void SetUp() override {
    if (detail::avx2_kernels() == nullptr) GTEST_SKIP() << "no AVX2 on this machine";
  }
  const detail::Kernels& simd() { return *detail::avx2_kernels(); }
  const detail::Kernels& portable() { return detail::portable_kernels(); }
  // One online pass per k and direction from the first k distinct colours, in both builds.
  void expect_online_passes_match(const ColourPoints& p, const float* weights,
                                  std::initializer_list<int> ks) {
    for (int k : ks) {
      for (bool reverse : {false, true}) {
        const auto start = first_distinct_colours(p, k);
        detail::CentreTable a(start, k);
        detail::CentreTable b(start, k);
        std::vector<float> na(start.size(), 1.F);
        std::vector<float> nb(start.size(), 1.F);
        simd().online_pass(p, weights, reverse, a, na);
        portable().online_pass(p, weights, reverse, b, nb);
        EXPECT_EQ(a.to_vector(), b.to_vector()) << "k " << k << " reverse " << reverse;
        EXPECT_EQ(na, nb);
      }
    }
  }
};

TEST_F(SimdKernels, OnlinePassMatchesPortable) {
  expect_online_passes_match(random_cloud(20001, 5), nullptr, {1, 3, 16, 40});
}

TEST_F(SimdKernels, BatchKernelsMatchPortable) {
  const ColourPoints p = random_cloud(1003, 6);
  const auto centres = first_distinct_colours(p, 13);
  const detail::CentreTable t(centres, 13);
  std::vector<std::uint8_t> la(p.size()), lb(p.size());
  std::vector<float> da(p.size()), db(p.size());
  const double sa = simd().nearest_range(p, 0, p.size(), t, la.data(), da.data());
  const double sb = portable().nearest_range(p, 0, p.size(), t, lb.data(), db.data());
  EXPECT_EQ(la, lb);
  EXPECT_EQ(da, db);
  EXPECT_NEAR(sa, sb, 1e-6 * sb);
  float xa = 0, xb = 0;
  EXPECT_EQ(simd().first_beyond(p, 3, p.size(), t, 100.F, &xa),
            portable().first_beyond(p, 3, p.size(), t, 100.F, &xb));
  EXPECT_EQ(xa, xb);
  std::vector<float> ma(p.size(), 1e30F), mb(p.size(), 1e30F);
  EXPECT_EQ(simd().relax_and_argmax(p, centres[2], ma.data()),
            portable().relax_and_argmax(p, centres[2], mb.data()));
  EXPECT_EQ(ma, mb);
}

// Image-like points: runs of slowly varying colour (where the shortcuts of the AVX2 kernels apply)
// interleaved with bursts of unrelated colours and exact repeats (where they must fall back).
ColourPoints coherent_image(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.F, 0.7F);
  std::uniform_real_distribution<float> any(-60.F, 100.F);
  std::uniform_int_distribution<int> run(1, 120);
  std::vector<ColourVec> v;
  ColourVec base{50, 0, 0};
  while (v.size() < n) {
    base = {any(rng), any(rng) * 0.6F, any(rng) * 0.6F};
    const int length = run(rng);
    for (int t = 0; t < length && v.size() < n; ++t) {
      base = {base[0] + noise(rng), base[1] + noise(rng), base[2] + noise(rng)};
      v.push_back(t % 17 == 16 ? v.back() : base);
    }
  }
  return make_colour_points(v);
}

TEST_F(SimdKernels, CoherentNearestSearchReturnsTheExhaustiveAnswer) {
  const ColourPoints p = coherent_image(50003, 8);
  for (int k : {1, 2, 7, 16, 64, 256}) {
    std::vector<ColourVec> centres = first_distinct_colours(p, k);
    if (k >= 7) {
      centres[3] = centres[5];                                             // a duplicate centre
      centres[1] = {centres[2][0] + 1e-4F, centres[2][1], centres[2][2]};  // a near-duplicate
    }
    const detail::CentreTable t(centres, k);
    std::vector<std::uint8_t> la(p.size()), lb(p.size());
    std::vector<float> da(p.size()), db(p.size());
    const double sa = simd().nearest_range(p, 0, p.size(), t, la.data(), da.data());
    const double sb = portable().nearest_range(p, 0, p.size(), t, lb.data(), db.data());
    EXPECT_EQ(la, lb) << "k " << k;
    EXPECT_EQ(da, db) << "k " << k;
    EXPECT_NEAR(sa, sb, 1e-9 * sb) << "k " << k;
    // Ranges that start mid-block and distances without labels take the same path.
    std::vector<float> dc(p.size() - 5);
    simd().nearest_range(p, 5, p.size(), t, nullptr, dc.data());
    EXPECT_TRUE(std::equal(dc.begin(), dc.end(), db.begin() + 5)) << "k " << k;
  }
}

TEST_F(SimdKernels, CoherentOnlinePassMatchesPortable) {
  expect_online_passes_match(coherent_image(60007, 9), nullptr, {1, 2, 16, 64, 200});
}

TEST_F(SimdKernels, WeightedOnlinePassMatchesPortable) {
  const ColourPoints p = coherent_image(20011, 12);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> count(1, 400);
  std::vector<float> w(p.size());
  for (float& x : w)
    x = static_cast<float>(count(rng));
  expect_online_passes_match(p, w.data(), {1, 5, 16, 64});
}

}  // namespace
}  // namespace easel::perception
