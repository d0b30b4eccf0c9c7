#pragma once
// The simulated studio as the robot module sees a real one: canvas frame, pots, water cup and the
// container orientation in the arm's base frame (mm), plus the moves. With it the simulator builds
// the same ExecutionPlan a UR would run (robot/execution_plan.hpp) from the same trajectory.

#include "easel/robot/studio.hpp"
#include "easel/sim/arm.hpp"
#include "easel/sim/scene.hpp"

namespace easel::sim {

/// Pots are indexed by colour; a colour no pot holds is a non-finite rim, which the plan refuses
/// naming the colour.
[[nodiscard]] robot::StudioLayout studio_layout(const Scene& scene, const Arm& arm,
                                                const robot::StudioMoves& moves);

}  // namespace easel::sim
