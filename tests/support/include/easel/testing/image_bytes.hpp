#pragma once
// Image bytes the tests build by hand: what a decompression bomb looks like to a header reader.

#include <cstdint>
#include <string>

namespace easel::testing {

/// A PNG signature and an IHDR chunk claiming `width` x `height` (8-bit RGB), with no pixel data
/// and a zero CRC (a header reader does not check it; a decoder does).
inline std::string png_header_claiming(std::uint32_t width, std::uint32_t height) {
  std::string s("\x89PNG\r\n\x1a\n", 8);
  const auto be32 = [&s](std::uint32_t v) {
    for (int i = 3; i >= 0; --i) {
      s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
    }
  };
  be32(13);
  s += "IHDR";
  be32(width);
  be32(height);
  s += std::string("\x08\x02\x00\x00\x00", 5);
  be32(0);
  return s;
}

}  // namespace easel::testing
