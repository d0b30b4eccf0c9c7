#pragma once
// The painting target of the arm tests: a two-colour disc as the segment and colours stages would
// leave it (mask.png, labels.png, palette.json). Header-only; the includer links easel::perception.

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "easel/perception/colour_space.hpp"

namespace easel::testing {

struct DiscTarget {
  cv::Mat mask;            ///< 120×90, 255 inside the disc
  cv::Mat labels;          ///< 0 on the disc's left half, 1 on its right, 255 outside
  nlohmann::json palette;  ///< {"colours": [{"srgb", "lab"}, ...]}: a red and a blue
};

inline DiscTarget disc_target() {
  DiscTarget t;
  t.mask = cv::Mat(90, 120, CV_8UC1, cv::Scalar(0));
  cv::circle(t.mask, {60, 45}, 35, cv::Scalar(255), cv::FILLED);
  t.labels = cv::Mat(t.mask.size(), CV_8UC1, cv::Scalar(255));
  t.labels.setTo(0, t.mask);
  cv::Mat right = t.mask.clone();
  right(cv::Rect(0, 0, 60, 90)).setTo(0);
  t.labels.setTo(1, right);
  nlohmann::json colours = nlohmann::json::array();
  const int rgb[2][3] = {{200, 60, 40}, {40, 60, 140}};
  for (const auto& c : rgb) {
    const auto lab = perception::srgb_to_lab(cv::Vec3b(c[0], c[1], c[2]));
    colours.push_back({{"srgb", {c[0], c[1], c[2]}}, {"lab", {lab.L, lab.a, lab.b}}});
  }
  t.palette = {{"colours", colours}};
  return t;
}

}  // namespace easel::testing
