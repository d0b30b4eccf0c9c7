#pragma once
// A regular subsample of the clustering points. Taking every step-th point in scan order keeps the
// raster / reverse-raster order the online K-means pass depends on, is deterministic, and works
// the same with or without a mask (the points are the masked pixels, gathered in scan order).

#include <cstddef>

#include "easel/perception/colour_clustering.hpp"

namespace easel::perception::detail {

/// Points 0, step, 2·step, … (all of them when step <= 1).
[[nodiscard]] ColourPoints every_nth(const ColourPoints& points, std::size_t step);

}  // namespace easel::perception::detail
