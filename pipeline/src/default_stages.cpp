#include "easel/pipeline/job.hpp"
#include "stages/stages.hpp"

namespace easel::pipeline {

StageList default_stages() {
  StageList list;
  // Order matters: each stage reads artifacts written by the ones before it.
  list.push_back(stages::make_colours_stage());
  return list;
}

}  // namespace easel::pipeline
