// params.json as a job submits it: parsed as JSON, then every section handed to the configure() of
// the default stages, which validate it field by field (ParamReader). Refusals are ParamError; any
// other exception escaping would turn a bad parameter into a 500, so it aborts the run.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string_view>

#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/job.hpp"
#include "easel/pipeline/params.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  nlohmann::json params;
  try {
    params =
        easel::pipeline::parse_params(text, 256 * 1024);  // as the server and `easel run` read it
  } catch (const easel::pipeline::ParamError&) {
    return 0;
  }
  auto stages = easel::pipeline::default_stages();
  for (auto& stage : stages) {
    const auto it = params.find(stage->name());
    try {
      (void)stage->configure(it == params.end() ? nlohmann::json() : *it);
    } catch (const easel::pipeline::ParamError&) {
    }
  }
  return 0;
}
