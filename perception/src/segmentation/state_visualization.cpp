#include <stdexcept>

#include "easel/perception/segmentation.hpp"

namespace easel::perception {

cv::Mat visualize_states(const cv::Mat& state, const cv::Mat& mask) {
  if (state.type() != CV_8UC1 || mask.type() != CV_8UC1 || state.size() != mask.size()) {
    throw std::invalid_argument(
        "visualize_states: state and mask must be same-sized 8-bit single-channel");
  }
  // BGR per PixelState value; background pixels at half brightness so the cut stays visible.
  static const cv::Vec3b kColours[] = {
      {160, 160, 160},  // seed
      {60, 200, 60},    // local
      {220, 120, 40},   // global
      {40, 40, 230},    // edge_stop
      {40, 220, 230},   // ambiguous
      {220, 60, 220},   // resolved
      {230, 230, 40},   // cut
      {255, 255, 255},  // matte
      {0, 140, 255},    // mixed
  };
  cv::Mat out(state.size(), CV_8UC3);
  for (int y = 0; y < state.rows; ++y) {
    for (int x = 0; x < state.cols; ++x) {
      const int s = std::min<int>(state.at<std::uint8_t>(y, x), 8);
      cv::Vec3b c = kColours[s];
      if (mask.at<std::uint8_t>(y, x) == 0) c = c / 2;
      out.at<cv::Vec3b>(y, x) = c;
    }
  }
  return out;
}

}  // namespace easel::perception
