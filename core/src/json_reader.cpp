#include "easel/core/json_reader.hpp"

#include <unordered_set>
#include <vector>

namespace easel::core {
namespace {

using json = nlohmann::json;

// nlohmann's messages start with "[json.exception.parse_error.101] "; the rest says what and where.
std::string without_exception_id(const std::string& what) {
  if (what.rfind("[json.exception.", 0) == 0) {
    if (const auto end = what.find("] "); end != std::string::npos) {
      return what.substr(end + 2);
    }
  }
  return what;
}

// Counts the nesting and the keys of every open object while nlohmann's (iterative) parser runs.
class Strictness {
 public:
  explicit Strictness(int max_depth) : max_depth_(max_depth) {}

  bool operator()(int /*depth*/, json::parse_event_t event, const json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        open(true);
        break;
      case json::parse_event_t::array_start:
        open(false);
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        close();
        break;
      case json::parse_event_t::key:
        add_key(parsed.get_ref<const std::string&>());
        break;
      case json::parse_event_t::value:
        break;
    }
    return true;
  }

 private:
  void open(bool object) {
    if (++depth_ > max_depth_) {
      throw JsonError("nested deeper than " + std::to_string(max_depth_) + " levels");
    }
    containers_.push_back(object);
    if (object) {
      keys_.emplace_back();
    }
  }

  void close() {
    --depth_;
    if (containers_.empty()) {
      return;
    }
    if (containers_.back()) {
      keys_.pop_back();
    }
    containers_.pop_back();
  }

  void add_key(const std::string& key) {
    if (keys_.empty()) {
      return;
    }
    if (!keys_.back().insert(key).second) {
      throw JsonError("the key " + json_excerpt(json(key), 40) + " appears twice in one object");
    }
  }

  int max_depth_;
  int depth_ = 0;
  std::vector<bool> containers_;  // per open container: is it an object
  std::vector<std::unordered_set<std::string>> keys_;
};

}  // namespace

json read_json(std::string_view text, const JsonLimits& limits) {
  if (limits.max_bytes == 0 || limits.max_depth <= 0) {
    throw std::invalid_argument("read_json: max_bytes and max_depth must be positive");
  }
  if (text.size() > limits.max_bytes) {
    throw JsonError("larger than " + std::to_string(limits.max_bytes) + " bytes (" +
                    std::to_string(text.size()) + ")");
  }
  Strictness strictness(limits.max_depth);
  try {
    return json::parse(text, [&](int depth, json::parse_event_t event, json& parsed) {
      return strictness(depth, event, parsed);
    });
  } catch (const json::exception& e) {
    // parse_error, or out_of_range for a number beyond a double (1e3000).
    throw JsonError(without_exception_id(e.what()));
  }
}

std::string json_excerpt(const json& value, std::size_t max_chars) {
  std::string text;
  switch (value.type()) {
    case json::value_t::object:
      text =
          "an object of " + std::to_string(value.size()) + (value.size() == 1 ? " key" : " keys");
      break;
    case json::value_t::array:
      text = "an array of " + std::to_string(value.size()) +
             (value.size() == 1 ? " value" : " values");
      break;
    case json::value_t::string: {
      // Cut the string before quoting it, so a long one is never copied whole.
      const auto& s = value.get_ref<const std::string&>();
      const bool cut = s.size() > max_chars;
      text = json(cut ? s.substr(0, max_chars) : s)
                 .dump(-1, ' ', false, json::error_handler_t::replace);
      if (cut) {
        text.insert(text.size() - 1, "...");
      }
      break;
    }
    default:
      text = value.dump();
      break;
  }
  if (text.size() > max_chars + 5) {
    text = text.substr(0, max_chars) + "...";
  }
  return text;
}

}  // namespace easel::core
