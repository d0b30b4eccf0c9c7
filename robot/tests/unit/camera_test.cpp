#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <thread>

#include "easel/robot/make_camera.hpp"
#include "easel/robot/photo_camera.hpp"
#include "easel/testing/test_support.hpp"

namespace easel::robot {
namespace {

using ::testing::HasSubstr;

// A frame whose pixels say which frame it is and which half it is in.
cv::Mat numbered_frame(int index, cv::Size size = {64, 48}) {
  cv::Mat image(size, CV_8UC3, cv::Scalar(10 * index, 100, 200));
  image.colRange(size.width / 2, size.width).setTo(cv::Scalar(10 * index, 50, 25));
  return image;
}

void write_sequence(const testing::ScratchDir& dir, int count, cv::Size size = {64, 48}) {
  for (int i = 0; i < count; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%03d.png", i);
    ASSERT_TRUE(cv::imwrite((dir / name).string(), numbered_frame(i, size)));
  }
}

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(CameraUri, ParsesEveryOption) {
  const auto o = parse_video_capture_uri(
      "v4l2:/dev/video2?width=1280&height=720&fps=30&fourcc=MJPG&warmup=3&exposure=120&wb=auto");
  EXPECT_EQ(o.device, "/dev/video2");
  EXPECT_EQ(o.width, 1280);
  EXPECT_EQ(o.height, 720);
  EXPECT_DOUBLE_EQ(o.fps, 30.0);
  EXPECT_EQ(o.fourcc, "MJPG");
  EXPECT_EQ(o.warmup_frames, 3);
  ASSERT_TRUE(o.exposure.has_value());
  EXPECT_DOUBLE_EQ(*o.exposure, 120.0);
  EXPECT_FALSE(o.lock_white_balance);
  EXPECT_FALSE(o.white_balance_kelvin.has_value());
}

TEST(CameraUri, NamesTheBadPart) {
  EXPECT_THAT(error_of([] { (void)parse_video_capture_uri("v4l2:/dev/video0?zoom=2"); }),
              HasSubstr("unknown option `zoom`"));
  EXPECT_THAT(error_of([] { (void)parse_video_capture_uri("v4l2:/dev/video0?width=wide"); }),
              HasSubstr("`width` must be a number"));
  EXPECT_THAT(error_of([] { (void)parse_video_capture_uri("v4l2:/dev/video0?fps=-5"); }),
              HasSubstr("`fps` must not be negative"));
  EXPECT_THAT(error_of([] { (void)parse_video_capture_uri("v4l2:/dev/video0?fourcc=MJPEG"); }),
              HasSubstr("`fourcc` must be 4 characters"));
  EXPECT_THAT(error_of([] { (void)make_camera("webcam:/dev/video0"); }),
              HasSubstr("unknown scheme 'webcam'"));
  EXPECT_THAT(error_of([] { (void)make_camera("/dev/video0"); }), HasSubstr("SCHEME:PATH"));
  EXPECT_THAT(error_of([] { (void)make_stereo_camera("v4l2:/dev/video0"); }),
              HasSubstr("sbs:<camera> or <left camera>+<right camera>"));
}

TEST(VideoCaptureCamera, AnAbsentDeviceIsNamed) {
  const std::string message = error_of([] { (void)make_camera("v4l2:/dev/video97"); });
  EXPECT_THAT(message, HasSubstr("/dev/video97"));
  EXPECT_THAT(message, HasSubstr("no such device"));
  // Either half of a stereo pair being absent stops the whole head.
  EXPECT_THAT(error_of([] { (void)make_stereo_camera("v4l2:/dev/video97+v4l2:/dev/video98"); }),
              HasSubstr("/dev/video9"));
}

TEST(VideoCaptureCamera, AFileThatIsNotADeviceIsRefusedWithItsName) {
  testing::ScratchDir dir("easel-camera");
  const auto not_a_device = dir / "video0";
  std::ofstream(not_a_device) << "not a camera";
  const std::string message = error_of([&] {
    VideoCaptureOptions o;
    o.device = not_a_device.string();
    o.api = cv::CAP_V4L2;  // as for a /dev node
    (void)VideoCaptureCamera(o);
  });
  EXPECT_THAT(message, HasSubstr(not_a_device.string()));
  EXPECT_THAT(message, HasSubstr("could not be opened"));
}

TEST(VideoCaptureCamera, DeliversFramesInOrderAndFailsClearlyWhenTheyStop) {
  testing::ScratchDir dir("easel-camera");
  write_sequence(dir, 4);
  auto camera = make_camera("video:" + (dir / "frame_%03d.png").string() + "?warmup=1");
  // The warm-up frame (frame 0) was read and discarded.
  for (int i = 1; i < 4; ++i) {
    const CameraFrame frame = camera->capture();
    ASSERT_EQ(frame.image.type(), CV_8UC3);
    EXPECT_EQ(frame.index, static_cast<std::uint64_t>(i - 1));
    EXPECT_EQ(frame.image.at<cv::Vec3b>(0, 0)[0], 10 * i) << "frame " << i;
  }
  const std::string message = error_of([&] { (void)camera->capture(); });
  EXPECT_THAT(message, HasSubstr("returned no frame"));
  EXPECT_THAT(message, HasSubstr("frame_%03d.png"));
}

TEST(VideoCaptureCamera, ADeviceWithNoFramesIsRefusedBeforeAnyJobUsesIt) {
  testing::ScratchDir dir("easel-camera");
  write_sequence(dir, 2);
  // Warm-up wants more frames than the input has: the camera is refused when it is made.
  EXPECT_THAT(error_of([&] {
                (void)make_camera("video:" + (dir / "frame_%03d.png").string() + "?warmup=5");
              }),
              HasSubstr("returned no frame"));
}

TEST(VideoCaptureCamera, ReportsWhichLocksTheDeviceHonoured) {
  testing::ScratchDir dir("easel-camera");
  write_sequence(dir, 2);
  VideoCaptureOptions o = parse_video_capture_uri("video:" + (dir / "frame_%03d.png").string() +
                                                  "?warmup=0&exposure=50&wb=4500");
  const VideoCaptureCamera camera(o);
  std::vector<std::string> names;
  for (const auto& r : camera.property_requests()) {
    names.push_back(r.name);
    // An image sequence has no exposure control: the request is recorded as not honoured.
    EXPECT_FALSE(r.honoured) << r.name;
  }
  EXPECT_THAT(names, ::testing::IsSupersetOf({"exposure", "white_balance_kelvin"}));
}

TEST(StereoCamera, SideBySideSplitsEachFrameIntoTwoViews) {
  testing::ScratchDir dir("easel-camera");
  write_sequence(dir, 2, {64, 48});
  auto head = make_stereo_camera("sbs:video:" + (dir / "frame_%03d.png").string() + "?warmup=0");
  const StereoFrame frame = head->capture();
  ASSERT_EQ(frame.left.image.size(), cv::Size(32, 48));
  ASSERT_EQ(frame.right.image.size(), cv::Size(32, 48));
  EXPECT_EQ(frame.left.image.at<cv::Vec3b>(5, 5), cv::Vec3b(0, 100, 200));
  EXPECT_EQ(frame.right.image.at<cv::Vec3b>(5, 5), cv::Vec3b(0, 50, 25));
  EXPECT_EQ(frame.skew.count(), 0);
  EXPECT_THAT(head->describe(), HasSubstr("sbs:video:"));
}

TEST(StereoCamera, SideBySideRefusesAnOddWidth) {
  testing::ScratchDir dir("easel-camera");
  write_sequence(dir, 1, {63, 48});
  auto head = make_stereo_camera("sbs:dir:" + dir.path().string());
  EXPECT_THAT(error_of([&] { (void)head->capture(); }), HasSubstr("width 63 is odd"));
}

TEST(StereoCamera, PairsTwoCameras) {
  testing::ScratchDir left("easel-camera-left");
  testing::ScratchDir right("easel-camera-right");
  write_sequence(left, 2);
  write_sequence(right, 2);
  cv::imwrite((right / "frame_000.png").string(), numbered_frame(7));
  auto head = make_stereo_camera("dir:" + left.path().string() + "+dir:" + right.path().string());
  const StereoFrame frame = head->capture();
  EXPECT_EQ(frame.left.image.at<cv::Vec3b>(0, 0)[0], 0);
  EXPECT_EQ(frame.right.image.at<cv::Vec3b>(0, 0)[0], 70);
}

TEST(DirectoryCamera, DeliversImagesInNameOrderAndNamesAFileThatDoesNotDecode) {
  testing::ScratchDir dir("easel-camera");
  write_sequence(dir, 2);
  std::ofstream(dir / "frame_001b.jpg") << "not a jpeg";
  std::ofstream(dir / "notes.txt") << "ignored: not an image extension";
  DirectoryCamera camera(dir.path());
  EXPECT_EQ(camera.remaining(), 3u);
  EXPECT_EQ(camera.capture().image.at<cv::Vec3b>(0, 0)[0], 0);
  EXPECT_EQ(camera.capture().image.at<cv::Vec3b>(0, 0)[0], 10);
  EXPECT_THAT(error_of([&] { (void)camera.capture(); }),
              HasSubstr("frame_001b.jpg is not a readable image"));
  EXPECT_THAT(error_of([&] { (void)camera.capture(); }), HasSubstr("no more images"));
}

TEST(DirectoryCamera, AnEmptyOrMissingDirectoryIsRefused) {
  testing::ScratchDir dir("easel-camera");
  EXPECT_THAT(error_of([&] { DirectoryCamera c(dir.path()); }), HasSubstr("holds no image"));
  EXPECT_THAT(error_of([&] { DirectoryCamera c(dir / "missing"); }),
              HasSubstr("no such directory"));
}

TEST(PhotoInbox, HandsOverAPhotoPostedFromAnotherThread) {
  PhotoInbox inbox("canvas", std::chrono::seconds(10));
  std::thread poster([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    inbox.post(numbered_frame(3));
  });
  const CameraFrame frame = inbox.capture();
  poster.join();
  EXPECT_EQ(frame.image.at<cv::Vec3b>(0, 0)[0], 30);
  EXPECT_EQ(inbox.pending(), 0u);
}

TEST(PhotoInbox, TimesOutClosesAndBoundsWhatItHolds) {
  PhotoInbox inbox("canvas", std::chrono::milliseconds(20), 1);
  EXPECT_THAT(error_of([&] { (void)inbox.capture(); }), HasSubstr("no photo posted within 20 ms"));
  EXPECT_THAT(error_of([&] { inbox.post(cv::Mat()); }), HasSubstr("non-empty 8-bit BGR"));
  inbox.post(numbered_frame(1));
  EXPECT_THAT(error_of([&] { inbox.post(numbered_frame(2)); }), HasSubstr("already holds 1"));
  inbox.close();
  EXPECT_EQ(inbox.capture().image.at<cv::Vec3b>(0, 0)[0], 10)
      << "a photo posted before close is kept";
  EXPECT_THAT(error_of([&] { (void)inbox.capture(); }), HasSubstr("closed"));
}

}  // namespace
}  // namespace easel::robot
