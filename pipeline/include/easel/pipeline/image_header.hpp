#pragma once
// Reads an input image's format and size from its first bytes, so an image that is not PNG or
// JPEG, or that would decode to too many pixels, is refused before any decoder sees it
// (decompression bombs). One reader for every way in: the server checks uploads with it, and
// run_job checks every input file with it before decoding (`easel run`, the server's worker).

#include <cstdint>
#include <stdexcept>
#include <string_view>

namespace easel::pipeline {

enum class ImageFormat { png, jpeg };
[[nodiscard]] const char* to_string(ImageFormat f);

struct ImageInfo {
  ImageFormat format = ImageFormat::png;
  int width = 0;
  int height = 0;
};

struct ImageLimits {
  /// Smaller than any stage can work with (a stage may ask for more: Stage::check_image_size).
  int min_width = 16;
  int min_height = 16;
  int max_width = 8192;
  int max_height = 8192;
  std::int64_t max_pixels = 40'000'000;
};

class ImageHeaderError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Throws ImageHeaderError when the bytes are not a PNG (signature + IHDR) or a JPEG (SOI, then a
/// SOF marker before the scan), or the size is outside the limits.
[[nodiscard]] ImageInfo read_image_header(std::string_view bytes, const ImageLimits& limits = {});

/// Throws ImageHeaderError when a JPEG ends before its end-of-image marker (EOI) — a truncated
/// file, which libjpeg decodes without an error, filling the missing rows with grey. The segments
/// are walked by their lengths and the entropy-coded data scanned for markers, so an EOI inside an
/// embedded thumbnail (EXIF) does not count. PNG needs no such check: its decoder fails on a cut
/// stream. `bytes` must have passed read_image_header.
void check_image_complete(std::string_view bytes, ImageFormat format);

}  // namespace easel::pipeline
