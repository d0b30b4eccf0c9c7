#include "easel/perception/depth_foreground.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "synthetic_stereo.hpp"

namespace easel::perception {
namespace {

using testing::ellipse_mask;

double iou(const cv::Mat& a, const cv::Mat& b) {
  const double inter = cv::countNonZero(a & b);
  const double uni = cv::countNonZero(a | b);
  return uni > 0 ? inter / uni : 0.0;
}

// A camera above a table looking at a wall, as disparity: rows above the horizon see the wall at
// disparity `wall`, rows below see the table, whose disparity grows linearly from the horizon
// (d = k·(y − horizon), a plane) until it meets the wall's. Noise is Gaussian in disparity.
struct Room {
  int horizon = 120;
  double table_slope = 0.25;  ///< disparity px per row below the horizon
  float wall = 10.F;
};

DisparityMap room_disparity(cv::Size size, const Room& room, double noise, unsigned seed) {
  DisparityMap map{cv::Mat(size, CV_32F), cv::Mat(size, CV_8U, cv::Scalar(255))};
  cv::RNG rng(seed);
  for (int y = 0; y < size.height; ++y) {
    const auto table = static_cast<float>(room.table_slope * (y - room.horizon));
    for (int x = 0; x < size.width; ++x) {
      map.disparity.at<float>(y, x) =
          std::max(room.wall, table) + static_cast<float>(rng.gaussian(noise));
    }
  }
  return map;
}

void paint(DisparityMap& map, const cv::Mat& region, float disparity, double noise, unsigned seed) {
  cv::RNG rng(seed);
  for (int y = 0; y < map.disparity.rows; ++y)
    for (int x = 0; x < map.disparity.cols; ++x)
      if (region.at<unsigned char>(y, x) != 0)
        map.disparity.at<float>(y, x) = disparity + static_cast<float>(rng.gaussian(noise));
}

const cv::Size kSize(320, 240);

// A vase-like ellipse standing on the table, nearer than the table behind it.
cv::Mat object_on_table() {
  return ellipse_mask(kSize, {160, 150}, {40, 60});
}

TEST(DepthForeground, FindsTheObjectStandingOnTheTableInFrontOfTheWall) {
  auto map = room_disparity(kSize, {}, 0.25, 1U);
  const cv::Mat object = object_on_table();
  paint(map, object, 30.F, 0.25, 2U);
  const auto result = find_foreground_from_depth(map);
  ASSERT_EQ(result.mask.type(), CV_8U);
  EXPECT_GT(iou(result.mask, object), 0.93);
  ASSERT_EQ(result.planes.size(), 2U) << "the wall and the table";
  EXPECT_EQ(result.components_kept, 1);
  EXPECT_NEAR(result.nearest_disparity, 30.F, 0.5F);
  // The two planes are the wall (constant disparity) and the table (disparity grows with the row).
  bool wall = false;
  bool table = false;
  for (const auto& p : result.planes) {
    wall = wall || (std::abs(p.b) < 0.01 && std::abs(p.c - 10.0) < 0.5);
    table = table || std::abs(p.b - 0.25) < 0.01;
    EXPECT_LE(p.behind_fraction, 0.03);  // the room's disparity has no outliers
  }
  EXPECT_TRUE(wall);
  EXPECT_TRUE(table);
}

TEST(DepthForeground, AFlatFaceWithTheRoomBehindItIsNotASupport) {
  // A large frontal board (a book's face) in front of the wall: it is the biggest plane after the
  // wall, but the wall and the table are seen behind it, so it is the object, not a support.
  auto map = room_disparity(kSize, {}, 0.25, 3U);
  cv::Mat board = cv::Mat::zeros(kSize, CV_8U);
  cv::rectangle(board, cv::Rect(70, 40, 150, 110), cv::Scalar(255), cv::FILLED);
  paint(map, board, 24.F, 0.25, 4U);
  const auto result = find_foreground_from_depth(map);
  EXPECT_GT(iou(result.mask, board), 0.95);
  for (const auto& p : result.planes)
    EXPECT_GT(std::abs(p.c - 24.0) + std::abs(p.a) + std::abs(p.b), 1.0) << "the board was taken";
}

TEST(DepthForeground, KeepsTheNearestObjectAndDropsFartherClutter) {
  auto map = room_disparity(kSize, {}, 0.25, 5U);
  const cv::Mat object = object_on_table();
  paint(map, object, 30.F, 0.25, 6U);
  const cv::Mat clutter = ellipse_mask(kSize, {280, 60}, {25, 25});  // a lamp near the wall
  paint(map, clutter, 14.F, 0.25, 7U);
  const auto result = find_foreground_from_depth(map);
  EXPECT_GT(iou(result.mask, object), 0.93);
  EXPECT_EQ(cv::countNonZero(result.mask & clutter), 0);
}

TEST(DepthForeground, InvalidPixelsAndSpecklesStayOut) {
  auto map = room_disparity(kSize, {}, 0.25, 8U);
  const cv::Mat object = object_on_table();
  paint(map, object, 30.F, 0.25, 9U);
  // The matcher leaves the left band invalid and scatters outliers over the table.
  map.valid(cv::Rect(0, 0, 32, kSize.height)).setTo(0);
  cv::RNG rng(10U);
  for (int i = 0; i < 600; ++i) {
    const int x = rng.uniform(32, kSize.width);
    const int y = rng.uniform(200, kSize.height);
    map.disparity.at<float>(y, x) = rng.uniform(0.F, 60.F);
  }
  map.disparity.setTo(DisparityMap::kInvalidDisparity, map.valid == 0);
  const auto result = find_foreground_from_depth(map);
  EXPECT_GT(iou(result.mask, object), 0.9);
  EXPECT_EQ(cv::countNonZero(result.mask(cv::Rect(0, 0, 32, kSize.height))), 0);
}

TEST(DepthForeground, NothingInFrontOfTheSupportsIsNoForeground) {
  const auto map = room_disparity(kSize, {}, 0.25, 11U);
  EXPECT_THROW((void)find_foreground_from_depth(map), NoForegroundError);
}

TEST(DepthForeground, TheGateLimitsTheDepthsThatCount) {
  auto map = room_disparity(kSize, {}, 0.25, 12U);
  const cv::Mat object = object_on_table();
  paint(map, object, 30.F, 0.25, 13U);
  DepthForegroundOptions o;
  o.gate = DisparityGate{35.F, 60.F};  // the object is farther than the workspace
  EXPECT_THROW((void)find_foreground_from_depth(map, o), NoForegroundError);
}

TEST(DepthForeground, TheSameSeedGivesTheSameMask) {
  auto map = room_disparity(kSize, {}, 0.5, 14U);
  paint(map, object_on_table(), 30.F, 0.5, 15U);
  const auto a = find_foreground_from_depth(map);
  const auto b = find_foreground_from_depth(map);
  EXPECT_EQ(cv::countNonZero(a.mask != b.mask), 0);
  ASSERT_EQ(a.planes.size(), b.planes.size());
  for (std::size_t i = 0; i < a.planes.size(); ++i)
    EXPECT_DOUBLE_EQ(a.planes[i].c, b.planes[i].c);
}

TEST(DepthForeground, ThePictureShowsPlanesMaskAndInvalidPixels) {
  auto map = room_disparity(kSize, {}, 0.25, 16U);
  const cv::Mat object = object_on_table();
  paint(map, object, 30.F, 0.25, 17U);
  map.valid(cv::Rect(0, 0, 10, 10)).setTo(0);
  const auto result = find_foreground_from_depth(map);
  const cv::Mat picture = render_support_planes(map, result);
  ASSERT_EQ(picture.type(), CV_8UC3);
  EXPECT_EQ(picture.at<cv::Vec3b>(150, 160), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(picture.at<cv::Vec3b>(5, 5), cv::Vec3b(0, 0, 0));
  EXPECT_NE(picture.at<cv::Vec3b>(40, 20), picture.at<cv::Vec3b>(230, 20)) << "wall vs table";
}

TEST(DepthForeground, ThePhotometricVetoUndoesFattening) {
  // A textured ellipse at disparity 20 in front of a textured wall at 8, and a map that gives the
  // ellipse's disparity to a 6-pixel ring of wall around it, as block matching does.
  const cv::Mat object = ellipse_mask(kSize, {170, 120}, {50, 60});
  const auto pair = testing::render_planes(kSize, 8, object, 20, 21U);
  cv::Mat fat;
  cv::dilate(object, fat, cv::getStructuringElement(cv::MORPH_ELLIPSE, {13, 13}));
  DisparityMap map{cv::Mat(kSize, CV_32F, cv::Scalar(8.F)), cv::Mat(kSize, CV_8U, cv::Scalar(255))};
  map.disparity.setTo(20.F, fat);
  DepthForegroundOptions o;
  o.close_iterations = 0;
  o.open_iterations = 0;
  const auto with_veto = find_foreground_from_depth(map, o, pair.left, pair.right);
  o.photometric_veto = false;
  const auto without = find_foreground_from_depth(map, o, pair.left, pair.right);
  const cv::Mat ring = fat & ~object;
  EXPECT_GT(cv::countNonZero(without.mask & ring), cv::countNonZero(ring) * 9 / 10);
  // The right view sees the wall right of the object; left of it, the 12-px band the object hides
  // from the right camera cannot be checked. And a window that straddles the edge matches neither.
  cv::Mat checkable = ring.clone();
  checkable(cv::Rect(0, 0, 170, kSize.height)).setTo(0);
  cv::Mat near_edge;
  cv::dilate(object, near_edge, cv::getStructuringElement(cv::MORPH_RECT, {5, 5}));
  checkable &= ~near_edge;
  const int n = cv::countNonZero(checkable);
  ASSERT_GT(n, 300);
  EXPECT_LT(cv::countNonZero(with_veto.mask & checkable), n / 10) << "the wall's plane explains it";
  EXPECT_LT(cv::countNonZero(with_veto.mask & ring), cv::countNonZero(without.mask & ring) * 2 / 3);
  EXPECT_GE(cv::countNonZero(with_veto.mask & object), cv::countNonZero(object) * 98 / 100);
  EXPECT_THROW((void)find_foreground_from_depth(map, {}, pair.left, cv::Mat(10, 10, CV_8UC3)),
               std::invalid_argument);
}

TEST(DepthForeground, RefusesBadInputAndOptionsByName) {
  EXPECT_THROW((void)find_foreground_from_depth(DisparityMap{}), std::invalid_argument);
  DisparityMap blind{cv::Mat(kSize, CV_32F, cv::Scalar(-1)), cv::Mat::zeros(kSize, CV_8U)};
  EXPECT_THROW((void)find_foreground_from_depth(blind), std::invalid_argument);
  DepthForegroundOptions o;
  o.plane_tolerance = 0.F;
  try {
    validate(o);
    FAIL() << "plane_tolerance 0 was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("plane_tolerance"), std::string::npos) << e.what();
  }
  o = {};
  o.component_depth_ratio = 1.5;
  EXPECT_THROW(validate(o), std::invalid_argument);
  o = {};
  o.sample_step = 0;
  EXPECT_THROW(validate(o), std::invalid_argument);
}

}  // namespace
}  // namespace easel::perception
