#pragma once

#include <vector>

#include "easel/perception/colour_clustering.hpp"

namespace easel::perception::detail {

/// The regular subsample the quality mode starts on (every 8th point).
[[nodiscard]] ColourPoints quality_sample(const ColourPoints& points);

/// Lloyd on `sample` (quality_sample(points)), relocation moves, then `full_iterations` Lloyd
/// iterations on every point.
void refine_for_quality(const ColourPoints& points, const ColourPoints& sample,
                        std::vector<ColourVec>& centres, int full_iterations);

}  // namespace easel::perception::detail
