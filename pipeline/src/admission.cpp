#include "easel/pipeline/admission.hpp"

#include <opencv2/core.hpp>
#include <stdexcept>

#include "easel/perception/stereo_calibration.hpp"
#include "easel/pipeline/errors.hpp"

namespace easel::pipeline {

void check_calibration(const std::string& yaml, int width, int height) {
  try {
    const auto calibration = perception::parse_stereo_calibration(yaml);
    perception::require_image_size(calibration, cv::Size(width, height), "the stereo pair");
  } catch (const std::invalid_argument& e) {
    std::string reason = e.what();
    // parse_stereo_calibration's messages start with the input's name; InputError adds it again.
    if (reason.rfind("calibration: ", 0) == 0) {
      reason = reason.substr(13);
    }
    throw InputError("calibration", reason);
  }
}

}  // namespace easel::pipeline
