#include "easel/pipeline/image_header.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "easel/testing/image_bytes.hpp"

namespace easel::pipeline {
namespace {

std::string encode(const cv::Mat& m, const std::string& ext) {
  std::vector<unsigned char> buf;
  EXPECT_TRUE(cv::imencode(ext, m, buf));
  return {buf.begin(), buf.end()};
}

std::string png_header(std::uint32_t w, std::uint32_t h) {
  return testing::png_header_claiming(w, h);
}

TEST(ImageHeader, ReadsRealPngAndJpegSizes) {
  const cv::Mat img(37, 53, CV_8UC3, cv::Scalar(10, 20, 30));
  const auto png = read_image_header(encode(img, ".png"));
  EXPECT_EQ(png.format, ImageFormat::png);
  EXPECT_EQ(png.width, 53);
  EXPECT_EQ(png.height, 37);
  const auto jpg = read_image_header(encode(img, ".jpg"));
  EXPECT_EQ(jpg.format, ImageFormat::jpeg);
  EXPECT_EQ(jpg.width, 53);
  EXPECT_EQ(jpg.height, 37);
}

TEST(ImageHeader, RefusesBombsBeforeDecoding) {
  EXPECT_THROW((void)read_image_header(png_header(30000, 30000)), ImageHeaderError);
  EXPECT_THROW((void)read_image_header(png_header(8000, 8000)), ImageHeaderError);  // 64 MP > 40 MP
  EXPECT_NO_THROW((void)read_image_header(png_header(6000, 6000)));
  ImageLimits small;
  small.max_width = 100;
  EXPECT_THROW((void)read_image_header(png_header(101, 10), small), ImageHeaderError);
  EXPECT_THROW((void)read_image_header(png_header(0, 10)), ImageHeaderError);
  EXPECT_THROW((void)read_image_header(png_header(0x80000000U, 1)), ImageHeaderError);
  try {
    (void)read_image_header(png_header(7000, 7000));
    FAIL() << "no error";
  } catch (const ImageHeaderError& e) {
    EXPECT_STREQ(e.what(), "PNG is 7000x7000 = 49000000 pixels; the limit is 40000000");
  }
}

TEST(ImageHeader, RefusesOtherFormatsAndTruncations) {
  EXPECT_THROW((void)read_image_header(""), ImageHeaderError);
  EXPECT_THROW((void)read_image_header("GIF89a......"), ImageHeaderError);
  EXPECT_THROW((void)read_image_header(encode(cv::Mat(4, 4, CV_8UC3), ".bmp")), ImageHeaderError);
  const auto png = png_header(10, 10);
  for (std::size_t n = 0; n < 24; ++n) {
    EXPECT_THROW((void)read_image_header(png.substr(0, n)), ImageHeaderError) << n;
  }
  const auto jpg = encode(cv::Mat(9, 9, CV_8UC3, cv::Scalar(1, 2, 3)), ".jpg");
  const auto sof = jpg.find("\xFF\xC0");
  ASSERT_NE(sof, std::string::npos);
  for (std::size_t n = 0; n < sof + 9; ++n) {
    EXPECT_THROW((void)read_image_header(jpg.substr(0, n)), ImageHeaderError) << n;
  }
  // SOI followed directly by the scan: no frame header.
  EXPECT_THROW((void)read_image_header(std::string("\xFF\xD8\xFF\xDA\x00\x02", 6)),
               ImageHeaderError);
}

TEST(ImageHeader, RefusesImagesBelowTheSmallestSize) {
  EXPECT_THROW((void)read_image_header(png_header(1, 1)), ImageHeaderError);
  EXPECT_THROW((void)read_image_header(png_header(640, 15)), ImageHeaderError);
  EXPECT_NO_THROW((void)read_image_header(png_header(16, 16)));
  ImageLimits tiny;
  tiny.min_width = tiny.min_height = 1;
  EXPECT_NO_THROW((void)read_image_header(png_header(1, 1), tiny));
}

// libjpeg decodes a cut JPEG without an error (the missing rows grey): the end-of-image marker must
// be there, found by walking the segments, not by searching for FF D9 (an EXIF thumbnail has one).
TEST(ImageHeader, AJpegMustReachItsEndOfImageMarker) {
  cv::Mat img(48, 64, CV_8UC3);
  cv::randu(img, 0, 255);
  const auto jpg = encode(img, ".jpg");
  EXPECT_NO_THROW(check_image_complete(jpg, ImageFormat::jpeg));
  EXPECT_NO_THROW(check_image_complete(jpg + "trailing bytes", ImageFormat::jpeg));
  for (const std::size_t cut : {jpg.size() - 2, jpg.size() - 1, jpg.size() / 2, std::size_t{200}}) {
    EXPECT_THROW(check_image_complete(jpg.substr(0, cut), ImageFormat::jpeg), ImageHeaderError)
        << cut;
  }
  // A thumbnail inside an APP1 segment ends in FF D9 before the main image's scan: a main image
  // cut short is still incomplete.
  const auto thumb = encode(cv::Mat(16, 16, CV_8UC3, cv::Scalar(9, 9, 9)), ".jpg");
  const std::string payload = "Exif" + std::string(2, '\0') + thumb;
  std::string app1 = "\xFF\xE1";
  app1.push_back(static_cast<char>(((payload.size() + 2) >> 8) & 0xFF));
  app1.push_back(static_cast<char>((payload.size() + 2) & 0xFF));
  const std::string with_thumb = jpg.substr(0, 2) + app1 + payload + jpg.substr(2);
  EXPECT_NO_THROW(check_image_complete(with_thumb, ImageFormat::jpeg));
  EXPECT_THROW(
      check_image_complete(with_thumb.substr(0, with_thumb.size() - 100), ImageFormat::jpeg),
      ImageHeaderError);
  cv::Mat decoded = cv::imdecode(std::vector<unsigned char>(with_thumb.begin(), with_thumb.end()),
                                 cv::IMREAD_COLOR);
  EXPECT_EQ(decoded.size(), img.size()) << "the test's JPEG is not one libjpeg reads";
  // PNGs are left to their decoder.
  EXPECT_NO_THROW(check_image_complete(png_header(20, 20), ImageFormat::png));
}

}  // namespace
}  // namespace easel::pipeline
