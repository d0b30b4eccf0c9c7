#include "easel/pipeline/admission.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <opencv2/imgcodecs.hpp>

#include "easel/pipeline/errors.hpp"
#include "easel/testing/image_bytes.hpp"

namespace easel::pipeline {
namespace {

std::string png(int w, int h, int value = 90) {
  std::vector<unsigned char> buf;
  EXPECT_TRUE(cv::imencode(".png", cv::Mat(h, w, CV_8UC3, cv::Scalar::all(value)), buf));
  return {buf.begin(), buf.end()};
}

// The input named by the InputError that `admit` throws, and its reason ("" when none is thrown).
std::pair<std::string, std::string> refusal(const std::function<void()>& admit) {
  try {
    admit();
  } catch (const InputError& e) {
    return {e.input(), e.reason()};
  }
  return {};
}

class AdmitInputs : public ::testing::Test {
 protected:
  std::string left = png(64, 48, 10);
  std::string right = png(64, 48, 20);
  InputBytes pair() const {
    InputBytes in;
    in.images["left"] = {left};
    in.images["right"] = {right};
    return in;
  }
  std::pair<std::string, std::string> refused(const InputBytes& in,
                                              const InputLimits& limits = {}) const {
    return refusal([&] { (void)admit_inputs(in, limits); });
  }
};

TEST_F(AdmitInputs, APairIsAdmittedWithItsSize) {
  InputBytes in = pair();
  in.box = "-4,8,40,30";
  const AdmittedInputs a = admit_inputs(in, {});
  EXPECT_EQ(a.width, 64);
  EXPECT_EQ(a.height, 48);
  EXPECT_EQ(a.images.size(), 2U);
  ASSERT_TRUE(a.box.has_value());
  EXPECT_EQ(*a.box, cv::Rect(0, 8, 36, 30));  // clipped to the image
}

TEST_F(AdmitInputs, TheStereoPairIsRequiredAndTheEmptySceneComesAsAPair) {
  InputBytes no_right = pair();
  no_right.images.erase("right");
  EXPECT_EQ(refused(no_right), std::make_pair(std::string("right"), std::string("is required")));
  InputBytes half = pair();
  const std::string background = png(64, 48, 30);
  half.images["background_left"] = {background};
  EXPECT_EQ(refused(half).first, "background_right");
  InputBytes unknown = pair();
  unknown.images["depth"] = {left};
  EXPECT_EQ(refused(unknown).first, "depth");
}

TEST_F(AdmitInputs, EveryImageHasLeftsSize) {
  InputBytes in = pair();
  const std::string small = png(32, 24, 255);
  in.images["scribbles"] = {small};
  EXPECT_EQ(refused(in),
            std::make_pair(std::string("scribbles"), std::string("is 32x24 but left is 64x48")));
}

TEST_F(AdmitInputs, TheJobsPixelBudgetIsCheckedFromTheHeadersAlone) {
  InputBytes in = pair();
  const std::string claims_big = testing::png_header_claiming(4000, 3000);  // no pixel data
  in.images["left"] = {claims_big, false};
  in.images["right"] = {claims_big, false};
  InputLimits limits;
  limits.max_job_pixels = 20'000'000;
  // Two headers of 12 MP each: refused on the budget, naming the image that goes over, from the
  // headers alone (they have no pixel data to decode).
  const auto [input, reason] = refused(in, limits);
  EXPECT_EQ(input, "right");
  EXPECT_NE(reason.find("more than the per-job budget of 20000000"), std::string::npos) << reason;
}

TEST_F(AdmitInputs, DecodesOnlyWhatItIsAskedTo) {
  InputBytes in = pair();
  std::string damaged = png(64, 48, 40);
  damaged[damaged.size() / 2] ^= 0x5a;  // inside the compressed data: the header still reads
  damaged[damaged.size() / 2 + 1] ^= 0x5a;
  in.images["right"] = {damaged, true};
  EXPECT_EQ(refused(in).first, "right");
  in.images["right"] = {damaged, false};  // the caller decodes it itself
  EXPECT_NO_THROW((void)admit_inputs(in, {}));
}

TEST_F(AdmitInputs, GuidanceAndCalibrationAreReadForThisImage) {
  InputBytes nothing_marked = pair();
  const std::string unknown_only = png(64, 48, 128);
  nothing_marked.images["scribbles"] = {unknown_only};
  EXPECT_EQ(refused(nothing_marked).first, "scribbles");
  InputBytes whole = pair();
  whole.box = "0,0,64,48";
  EXPECT_EQ(refused(whole).first, "box");
  InputBytes calibrated = pair();
  calibrated.calibration = "not yaml at all";
  EXPECT_EQ(refused(calibrated).first, "calibration");
}

}  // namespace
}  // namespace easel::pipeline
