#include "easel/core/fingerprint.hpp"

#include <array>

namespace easel::core {

std::string fingerprint(std::string_view bytes) {
  static constexpr std::array<char, 16> kHex = {'0', '1', '2', '3', '4', '5', '6', '7',
                                                '8', '9', 'a', 'b', 'c', 'd', 'e', 'f'};
  std::uint64_t h = fnv1a64(bytes);
  std::string out(16, '0');
  for (int i = 15; i >= 0; --i) {
    out[static_cast<std::size_t>(i)] = kHex[h & 0xFU];
    h >>= 4U;
  }
  return out;
}

}  // namespace easel::core
