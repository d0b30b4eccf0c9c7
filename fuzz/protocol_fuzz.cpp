// The wire types clients parse from the server (job, job list, event, problem), strict from_json
// on arbitrary JSON. A refusal is a nlohmann::json::exception or std::invalid_argument; a value
// that parses must survive a round trip through to_json.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string_view>

#include "easel/core/json_reader.hpp"
#include "easel/protocol/event.hpp"
#include "easel/protocol/job.hpp"
#include "easel/protocol/problem.hpp"

namespace {

template <typename T>
void parse_as(const nlohmann::json& j) {
  T value;
  try {
    value = j.get<T>();
  } catch (const nlohmann::json::exception&) {
    return;
  } catch (const std::invalid_argument&) {
    return;
  }
  const nlohmann::json again = value;
  (void)again.get<T>();  // what we wrote must read back without throwing
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  nlohmann::json j;
  try {
    j = easel::core::read_json(text);  // as the clients read the server's replies
  } catch (const easel::core::JsonError&) {
    return 0;
  }
  parse_as<easel::protocol::Job>(j);
  parse_as<easel::protocol::JobList>(j);
  parse_as<easel::protocol::Event>(j);
  parse_as<easel::protocol::Problem>(j);
  return 0;
}
