#pragma once
// The scene the coarse-grid cut tests (box_cut_test.cpp, scribble_cut_test.cpp) share: a textured
// wall, two colours in speckles, with a red-brown disc in front of it.

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace easel::perception::testing {

struct DiscScene {
  cv::Mat image;   ///< CV_8UC3, 200 × 160
  cv::Mat object;  ///< CV_8UC1, 255 on the disc (centre (100, 80), radius 40)
};

inline DiscScene disc_on_textured_wall() {
  DiscScene s;
  const cv::Size size(200, 160);
  cv::RNG rng(11);
  s.image = cv::Mat(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      s.image.at<cv::Vec3b>(y, x) =
          rng.uniform(0, 2) == 0 ? cv::Vec3b(120, 140, 110) : cv::Vec3b(160, 150, 180);
    }
  }
  s.object = cv::Mat::zeros(size, CV_8UC1);
  cv::circle(s.object, {100, 80}, 40, cv::Scalar(255), cv::FILLED);
  s.image.setTo(cv::Scalar(40, 60, 170), s.object);
  // A camera's noise: no colour is exactly repeated (an energy's boundary cells are measured
  // under their side's mixture, so a noiseless colour there would be infinitely unlikely).
  cv::Mat noise(size, CV_8UC3);
  rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(6));
  cv::add(s.image, noise, s.image, cv::noArray(), CV_8UC3);
  return s;
}

inline double iou(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<double>(cv::countNonZero(a & b)) /
         static_cast<double>(cv::countNonZero(a | b));
}

}  // namespace easel::perception::testing
