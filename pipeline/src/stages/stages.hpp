#pragma once
// Factories of the standard stages, one file each under pipeline/src/stages/.
// Each stage adapts one module function: it reads its options with ParamReader, loads its input
// artifacts from the job directory, calls the module, and writes its artifacts.

#include "easel/pipeline/stage.hpp"

namespace easel::pipeline::stages {

// (the perception, planning and execution stages are added here as their modules land)
std::unique_ptr<Stage> make_rectify_stage();
std::unique_ptr<Stage> make_disparity_stage();
std::unique_ptr<Stage> make_background_stage();
std::unique_ptr<Stage> make_trimap_stage();
std::unique_ptr<Stage> make_orientation_stage();
std::unique_ptr<Stage> make_plan_stage();
std::unique_ptr<Stage> make_paint_stage();
std::unique_ptr<Stage>
make_segment_stage();  ///< "segment": view.png + trimap.png → mask, alpha, state
std::unique_ptr<Stage> make_colours_stage();  ///< "colours": palette.json, reduced.png, labels.png

}  // namespace easel::pipeline::stages
