#include "easel/pipeline/job.hpp"
#include "stages/stages.hpp"

namespace easel::pipeline {

StageList default_stages() {
  StageList list;
  // Order matters: each stage reads artifacts written by the ones before it.
  list.push_back(stages::make_rectify_stage());
  list.push_back(stages::make_disparity_stage());
  list.push_back(stages::make_background_stage());
  list.push_back(stages::make_trimap_stage());
  list.push_back(stages::make_segment_stage());
  list.push_back(stages::make_colours_stage());
  list.push_back(stages::make_orientation_stage());
  list.push_back(stages::make_plan_stage());
  list.push_back(stages::make_paint_stage());
  return list;
}

}  // namespace easel::pipeline
