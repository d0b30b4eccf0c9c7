#pragma once
// Trimap values (8-bit single channel), the convention of the whole pipeline: the automatic
// trimap, a user's trimap, scribbles and the segmentation's input all use them.

#include <cstdint>

namespace easel::perception {

inline constexpr std::uint8_t kTrimapBackground = 0;
inline constexpr std::uint8_t kTrimapUnknown = 128;
inline constexpr std::uint8_t kTrimapForeground = 255;

}  // namespace easel::perception
