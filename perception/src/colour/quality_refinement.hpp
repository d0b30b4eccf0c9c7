#pragma once

#include <vector>

#include "easel/perception/color_clustering.hpp"

namespace easel::perception::detail {

/// The regular subsample the quality mode starts on (every 8th point).
[[nodiscard]] ColorPoints quality_sample(const ColorPoints& points);

/// Lloyd on `sample` (quality_sample(points)), relocation moves, then `full_iterations` Lloyd
/// iterations on every point.
void refine_for_quality(const ColorPoints& points, const ColorPoints& sample,
                        std::vector<ColorVec>& centres, int full_iterations);

}  // namespace easel::perception::detail
