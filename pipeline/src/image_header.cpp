#include "easel/pipeline/image_header.hpp"

#include <cstring>
#include <string>

namespace easel::pipeline {
namespace {

std::uint32_t be32(std::string_view b, std::size_t at) {
  return (static_cast<std::uint32_t>(static_cast<unsigned char>(b[at])) << 24) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 1])) << 16) |
         (static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 2])) << 8) |
         static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 3]));
}

unsigned be16(std::string_view b, std::size_t at) {
  return (static_cast<unsigned>(static_cast<unsigned char>(b[at])) << 8) |
         static_cast<unsigned>(static_cast<unsigned char>(b[at + 1]));
}

unsigned char byte(std::string_view b, std::size_t at) {
  return static_cast<unsigned char>(b[at]);
}

ImageInfo read_png(std::string_view b) {
  // Signature (8), IHDR length (4) = 13, "IHDR", width (4), height (4), ...
  if (b.size() < 33) throw ImageHeaderError("PNG is truncated before the end of IHDR");
  if (be32(b, 8) != 13 || b.substr(12, 4) != "IHDR") {
    throw ImageHeaderError("PNG does not start with an IHDR chunk");
  }
  const std::uint32_t w = be32(b, 16);
  const std::uint32_t h = be32(b, 20);
  if (w > 0x7fffffffU || h > 0x7fffffffU) throw ImageHeaderError("PNG dimensions out of range");
  return {ImageFormat::png, static_cast<int>(w), static_cast<int>(h)};
}

bool is_sof(unsigned char m) {
  // SOF0..SOF15 except DHT (C4), JPG (C8) and DAC (CC).
  return m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
}

ImageInfo read_jpeg(std::string_view b) {
  std::size_t at = 2;
  while (true) {
    if (at >= b.size()) throw ImageHeaderError("JPEG ends before a frame header (SOF)");
    if (byte(b, at) != 0xFF) throw ImageHeaderError("JPEG marker expected");
    while (at < b.size() && byte(b, at) == 0xFF)
      ++at;  // fill bytes
    if (at >= b.size()) throw ImageHeaderError("JPEG ends inside a marker");
    const unsigned char marker = byte(b, at++);
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;  // no length
    if (marker == 0xD8 || marker == 0x00) throw ImageHeaderError("JPEG has an invalid marker");
    if (marker == 0xD9 || marker == 0xDA) throw ImageHeaderError("JPEG has no frame header (SOF)");
    if (at + 2 > b.size()) throw ImageHeaderError("JPEG ends inside a segment length");
    const unsigned length = be16(b, at);
    if (length < 2) throw ImageHeaderError("JPEG segment length is invalid");
    if (is_sof(marker)) {
      if (length < 8 || at + 7 > b.size()) throw ImageHeaderError("JPEG frame header is truncated");
      const unsigned h = be16(b, at + 3);
      const unsigned w = be16(b, at + 5);
      return {ImageFormat::jpeg, static_cast<int>(w), static_cast<int>(h)};
    }
    at += length;
  }
}

// Scans entropy-coded data from `at` to the next marker that is not a stuffed byte (FF 00), a
// restart marker (RST0-7) or fill: returns the marker's position (at its FF), or npos.
std::size_t next_marker(std::string_view b, std::size_t at) {
  for (; at + 1 < b.size(); ++at) {
    if (byte(b, at) != 0xFF) {
      continue;
    }
    const unsigned char m = byte(b, at + 1);
    if (m == 0x00 || m == 0xFF || (m >= 0xD0 && m <= 0xD7)) {
      continue;
    }
    return at;
  }
  return std::string_view::npos;
}

bool jpeg_reaches_eoi(std::string_view b) {
  std::size_t at = 2;
  bool in_scan = false;  // the previous segment was a start of scan (SOS): entropy data follows
  while (true) {
    if (in_scan) {
      at = next_marker(b, at);
      if (at == std::string_view::npos) {
        return false;
      }
    }
    if (at + 1 >= b.size() || byte(b, at) != 0xFF) {
      return false;
    }
    while (at < b.size() && byte(b, at) == 0xFF)
      ++at;
    if (at >= b.size()) {
      return false;
    }
    const unsigned char marker = byte(b, at++);
    if (marker == 0xD9) {
      return true;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {
      continue;
    }
    if (at + 2 > b.size()) {
      return false;
    }
    const unsigned length = be16(b, at);
    if (length < 2) {
      return false;
    }
    at += length;
    in_scan = marker == 0xDA;
  }
}

}  // namespace

void check_image_complete(std::string_view bytes, ImageFormat format) {
  if (format == ImageFormat::jpeg && !jpeg_reaches_eoi(bytes)) {
    throw ImageHeaderError("JPEG is truncated: it ends before its end-of-image marker");
  }
}

const char* to_string(ImageFormat f) {
  return f == ImageFormat::png ? "PNG" : "JPEG";
}

ImageInfo read_image_header(std::string_view bytes, const ImageLimits& limits) {
  static constexpr char kPng[] = "\x89PNG\r\n\x1a\n";
  ImageInfo info;
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), kPng, 8) == 0) {
    info = read_png(bytes);
  } else if (bytes.size() >= 3 && byte(bytes, 0) == 0xFF && byte(bytes, 1) == 0xD8 &&
             byte(bytes, 2) == 0xFF) {
    info = read_jpeg(bytes);
  } else {
    throw ImageHeaderError("not an image in a format Easel reads (PNG or JPEG)");
  }
  if (info.width <= 0 || info.height <= 0) throw ImageHeaderError("image has a zero dimension");
  if (info.width < limits.min_width || info.height < limits.min_height) {
    throw ImageHeaderError(
        std::string(to_string(info.format)) + " is " + std::to_string(info.width) + "x" +
        std::to_string(info.height) + "; the smallest image Easel works on is " +
        std::to_string(limits.min_width) + "x" + std::to_string(limits.min_height));
  }
  if (info.width > limits.max_width || info.height > limits.max_height) {
    throw ImageHeaderError(std::string(to_string(info.format)) + " is " +
                           std::to_string(info.width) + "x" + std::to_string(info.height) +
                           "; the limit is " + std::to_string(limits.max_width) + "x" +
                           std::to_string(limits.max_height));
  }
  if (static_cast<std::int64_t>(info.width) * info.height > limits.max_pixels) {
    throw ImageHeaderError(std::string(to_string(info.format)) + " is " +
                           std::to_string(info.width) + "x" + std::to_string(info.height) + " = " +
                           std::to_string(static_cast<std::int64_t>(info.width) * info.height) +
                           " pixels; the limit is " + std::to_string(limits.max_pixels));
  }
  return info;
}

}  // namespace easel::pipeline
