#pragma once
// More paint pots when a job has more colours than the scene: the studio's pots are a row, so more
// rows of the same row are set beside it, away from the canvas.

#include "easel/sim/scene.hpp"

namespace easel::sim {

/// The scene with a pot for every colour in [0, colours): the pots it has, plus copies of its pot
/// row shifted away from the canvas by the spacing of the row's first two pots, as many rows as
/// needed. Whether the arm reaches them is checked when a trajectory is executed. Throws
/// std::invalid_argument when more pots are needed and the scene has fewer than two to take the
/// row from.
[[nodiscard]] Scene with_pots_for_colours(Scene scene, int colours);

}  // namespace easel::sim
