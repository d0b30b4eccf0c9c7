#include "easel/pipeline/params.hpp"

namespace easel::pipeline {

ParamReader::ParamReader(const nlohmann::json& section, std::string prefix)
    : section_(section.is_null() ? nlohmann::json::object() : section), prefix_(std::move(prefix)) {
  if (!section_.is_object()) {
    throw ParamError(prefix_, "must be an object of parameters (got " + section_.dump() + ")");
  }
}

void ParamReader::finish() const {
  for (const auto& item : section_.items()) {
    if (!seen_.contains(item.key())) {
      throw ParamError(prefix_ + "." + item.key(), "is not a parameter of this stage");
    }
  }
}

}  // namespace easel::pipeline
