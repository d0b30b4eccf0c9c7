#pragma once
// Project-made targets for the planning tests.

#include <opencv2/imgproc.hpp>

#include "easel/perception/orientation.hpp"
#include "easel/planning/canvas_mapping.hpp"
#include "easel/planning/palette.hpp"

namespace easel::planning::testing {

struct Target {
  cv::Mat mask, labels;
  Palette palette;
};

/// An ellipse split into three colours: a light left part, a mid middle band and a dark right part.
inline Target three_band_ellipse(cv::Size size = {160, 120}) {
  Target t;
  t.mask = cv::Mat(size, CV_8UC1, cv::Scalar(0));
  cv::ellipse(t.mask, {size.width / 2, size.height / 2}, {size.width * 2 / 5, size.height * 2 / 5},
              0, 0, 360, cv::Scalar(255), cv::FILLED);
  t.labels = cv::Mat(size, CV_8UC1, cv::Scalar(kNoLabel));
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      if (t.mask.at<unsigned char>(y, x) == 0) continue;
      t.labels.at<unsigned char>(y, x) = static_cast<unsigned char>(x < size.width * 2 / 5   ? 0
                                                                    : x < size.width * 3 / 5 ? 1
                                                                                             : 2);
    }
  }
  for (const cv::Vec3b& rgb :
       {cv::Vec3b(230, 200, 150), cv::Vec3b(200, 60, 60), cv::Vec3b(40, 30, 90)}) {
    t.palette.push_back({rgb, perception::srgb_to_lab(rgb)});
  }
  return t;
}

/// 1 mm per pixel, the canvas exactly the image.
inline CanvasMapping unit_mapping(cv::Size size) {
  return fit_image_to_canvas(size, size.width, size.height);
}

}  // namespace easel::planning::testing
