#pragma once

#include <vector>

#include "easel/perception/color_clustering.hpp"

namespace easel::perception::detail {

/// Lloyd on a subsample, relocation moves, then `full_iterations` Lloyd iterations on every point.
void refine_for_quality(const ColorPoints& points, std::vector<ColorVec>& centres,
                        int full_iterations);

}  // namespace easel::perception::detail
