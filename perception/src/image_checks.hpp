#pragma once
// Checks shared by the perception functions: every refusal names the offending input.

#include <opencv2/core.hpp>
#include <string>

namespace easel::perception::detail {

/// 8-bit, 1 or 3 channels, non-empty. `name` is the input's name in the message.
void require_8bit_image(const cv::Mat& image, const std::string& name);

/// Both pass require_8bit_image and have the same size and channel count.
void require_stereo_pair(const cv::Mat& left, const cv::Mat& right, const std::string& left_name,
                         const std::string& right_name);

/// Non-empty CV_8UC1.
void require_mask(const cv::Mat& mask, const std::string& name);

[[nodiscard]] std::string size_text(const cv::Size& size);

}  // namespace easel::perception::detail
