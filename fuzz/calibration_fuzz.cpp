// Stereo calibration YAML (OpenCV FileStorage text) as uploaded with a job. Documented refusal:
// std::invalid_argument naming the field; a cv::Exception escaping would become an unexplained
// stage failure, so it is a finding too.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "easel/perception/stereo_calibration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto c = easel::perception::parse_stereo_calibration(text);
    if (c.image_size.width <= 0 || c.image_size.height <= 0 || c.M1.rows != 3 || c.T.rows != 3) {
      __builtin_trap();
    }
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
