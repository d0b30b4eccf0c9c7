// The PNG / JPEG header sniffer that guards every upload against decompression bombs. Besides not
// crashing, an accepted header must respect the limits it was given.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "easel/pipeline/image_header.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const easel::pipeline::ImageLimits limits;
  try {
    const auto info = easel::pipeline::read_image_header(bytes, limits);
    if (info.width < limits.min_width || info.height < limits.min_height ||
        info.width > limits.max_width || info.height > limits.max_height ||
        static_cast<std::int64_t>(info.width) * info.height > limits.max_pixels) {
      __builtin_trap();
    }
    easel::pipeline::check_image_complete(bytes, info.format);
  } catch (const easel::pipeline::ImageHeaderError&) {
  }
  return 0;
}
