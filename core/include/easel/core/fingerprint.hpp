#pragma once
// The one content fingerprint of the project: 64-bit FNV-1a
// (http://www.isthe.com/chongo/tech/comp/fnv/) as 16 lower-case hex digits. It detects change (a
// resumed job's inputs, an idempotent upload), it is not a defence against anyone choosing
// colliding inputs. The published parameters (offset basis 14695981039346656037, prime
// 1099511628211) make it match any other FNV-1a 64 tool.

#include <cstdint>
#include <string>
#include <string_view>

namespace easel::core {

inline constexpr std::uint64_t kFnv1a64OffsetBasis = 14695981039346656037ULL;
inline constexpr std::uint64_t kFnv1a64Prime = 1099511628211ULL;

/// FNV-1a 64 of `bytes`, continuing from `state` (the offset basis for a fresh hash).
[[nodiscard]] constexpr std::uint64_t fnv1a64(std::string_view bytes,
                                              std::uint64_t state = kFnv1a64OffsetBasis) {
  for (const char c : bytes) {
    state ^= static_cast<unsigned char>(c);
    state *= kFnv1a64Prime;
  }
  return state;
}

/// fnv1a64(bytes) as 16 lower-case hex digits.
[[nodiscard]] std::string fingerprint(std::string_view bytes);

}  // namespace easel::core
