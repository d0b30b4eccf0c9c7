#include "synthetic_stereo.hpp"

#include <opencv2/imgproc.hpp>

namespace easel::perception::testing {

cv::Mat random_texture(cv::Size size, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat noise(size, CV_8UC3);
  rng.fill(noise, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
  cv::Mat texture;
  cv::GaussianBlur(noise, texture, {0, 0}, 0.8);
  cv::normalize(texture, texture, 0, 255, cv::NORM_MINMAX);
  return texture;
}

SyntheticPair render_planes(cv::Size size, int background_disparity, const cv::Mat& object,
                            int object_disparity, unsigned seed) {
  // A fixed texture width keeps the background identical across renders with different disparities.
  constexpr int kMaxDisparity = 256;
  CV_Assert(background_disparity >= 0 && object_disparity >= 0 &&
            std::max(background_disparity, object_disparity) < kMaxDisparity);
  const int margin = kMaxDisparity;
  const cv::Mat back = random_texture({size.width + margin, size.height}, seed);
  const cv::Mat front = random_texture({size.width + margin, size.height}, seed + 7919U);
  SyntheticPair pair;
  pair.left.create(size, CV_8UC3);
  pair.right.create(size, CV_8UC3);
  const bool has_object = !object.empty();
  if (has_object) pair.object_mask = object.clone();
  auto in_object = [&](int x, int y) {
    return has_object && x >= 0 && x < size.width && object.at<unsigned char>(y, x) != 0;
  };
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      pair.left.at<cv::Vec3b>(y, x) =
          in_object(x, y) ? front.at<cv::Vec3b>(y, x) : back.at<cv::Vec3b>(y, x);
      // A right-view pixel x sees the left-view point x + d of whichever plane is in front.
      const int xo = x + object_disparity;
      pair.right.at<cv::Vec3b>(y, x) = in_object(xo, y)
                                           ? front.at<cv::Vec3b>(y, xo)
                                           : back.at<cv::Vec3b>(y, x + background_disparity);
    }
  }
  return pair;
}

cv::Mat ellipse_mask(cv::Size size, cv::Point centre, cv::Size axes) {
  cv::Mat mask = cv::Mat::zeros(size, CV_8U);
  cv::ellipse(mask, centre, axes, 0.0, 0.0, 360.0, cv::Scalar(255), cv::FILLED);
  return mask;
}

}  // namespace easel::perception::testing
