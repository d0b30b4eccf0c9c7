#include "easel/pipeline/params.hpp"

namespace easel::pipeline {

ParamReader::ParamReader(const nlohmann::json& section, std::string prefix)
    : section_(section.is_null() ? nlohmann::json::object() : section), prefix_(std::move(prefix)) {
  if (!section_.is_object()) {
    throw ParamError(prefix_,
                     "must be an object of parameters (got " + core::json_excerpt(section_) + ")");
  }
}

nlohmann::json parse_params(std::string_view text, std::size_t max_bytes) {
  if (text.size() > max_bytes) {
    throw ParamError("params",
                     "larger than the params limit of " + std::to_string(max_bytes) + " bytes");
  }
  nlohmann::json j;
  try {
    j = core::read_json(text, {.max_bytes = max_bytes, .max_depth = kParamsMaxDepth});
  } catch (const core::JsonError& e) {
    throw ParamError("params", std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw ParamError("params", "must be a JSON object of stage sections");
  return j;
}

void ParamReader::finish() const {
  for (const auto& item : section_.items()) {
    if (!seen_.contains(item.key())) {
      throw ParamError(prefix_ + "." + item.key(), "is not a parameter of this stage");
    }
  }
}

}  // namespace easel::pipeline
