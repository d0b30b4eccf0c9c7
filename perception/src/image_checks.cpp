#include "image_checks.hpp"

#include <stdexcept>

namespace easel::perception::detail {

std::string size_text(const cv::Size& size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

void require_8bit_image(const cv::Mat& image, const std::string& name) {
  if (image.empty()) throw std::invalid_argument(name + ": image is empty");
  if (image.depth() != CV_8U) {
    throw std::invalid_argument(name + ": only 8-bit images are accepted (got depth " +
                                std::to_string(image.depth()) +
                                "); convert 16-bit images to 8 bits first");
  }
  if (image.channels() != 1 && image.channels() != 3) {
    throw std::invalid_argument(name + ": expected 1 (grey) or 3 (BGR) channels, got " +
                                std::to_string(image.channels()));
  }
}

void require_stereo_pair(const cv::Mat& left, const cv::Mat& right, const std::string& left_name,
                         const std::string& right_name) {
  require_8bit_image(left, left_name);
  require_8bit_image(right, right_name);
  if (left.size() != right.size()) {
    throw std::invalid_argument(right_name + ": size " + size_text(right.size()) +
                                " differs from " + left_name + "'s " + size_text(left.size()));
  }
  if (left.channels() != right.channels()) {
    throw std::invalid_argument(right_name + ": has " + std::to_string(right.channels()) +
                                " channels but " + left_name + " has " +
                                std::to_string(left.channels()));
  }
}

void require_mask(const cv::Mat& mask, const std::string& name) {
  if (mask.empty()) throw std::invalid_argument(name + ": mask is empty");
  if (mask.type() != CV_8UC1) {
    throw std::invalid_argument(name + ": expected a one-channel 8-bit mask (0 / 255)");
  }
}

}  // namespace easel::perception::detail
