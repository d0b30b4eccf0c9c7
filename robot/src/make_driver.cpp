#include "easel/robot/make_driver.hpp"

#include <algorithm>
#include <charconv>
#include <map>
#include <stdexcept>
#include <vector>

#include "easel/core/query.hpp"

namespace easel::robot {
namespace {

std::uint16_t parse_port(const std::string& text, const std::string& uri, const char* which) {
  int value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || value < 1 || value > 65535) {
    throw std::invalid_argument("arm URI '" + uri + "': " + which + " port '" + text +
                                "' is not a number in 1..65535");
  }
  return static_cast<std::uint16_t>(value);
}

/// "studio=FILE" and "motion_port=N"; anything else is named.
void parse_query(const std::string& query, const std::string& uri, ArmUri& out) {
  std::map<std::string, std::string> items;
  try {
    items = core::parse_query_map(query);
  } catch (const core::QueryError& e) {
    throw std::invalid_argument("arm URI '" + uri + "': " + e.what());
  }
  for (const auto& [key, value] : items) {
    if (key != "studio" && key != "motion_port") {
      throw std::invalid_argument("arm URI '" + uri + "': unknown query parameter '" + key +
                                  "' (known: studio=FILE, motion_port=N)");
    }
    if (value.empty()) {
      throw std::invalid_argument("arm URI '" + uri + "': " + key + "= needs a value");
    }
    if (key == "studio") {
      out.studio_file = value;
    } else {
      out.motion_port = parse_port(value, uri, "motion");
    }
  }
}

}  // namespace

ArmUri parse_arm_uri(const std::string& uri) {
  ArmUri out;
  if (uri == "sim" || uri.rfind("sim://", 0) == 0 || uri.rfind("sim:", 0) == 0) {
    out.scheme = "sim";
    return out;
  }
  const std::string prefix = "ur://";
  if (uri.rfind(prefix, 0) != 0) {
    throw std::invalid_argument(
        "arm URI '" + uri +
        "': expected "
        "'ur://host[:dashboard,secondary,rtde][?studio=FILE&motion_port=N]'");
  }
  out.scheme = "ur";
  std::string rest = uri.substr(prefix.size());
  if (const auto q = rest.find('?'); q != std::string::npos) {
    parse_query(rest.substr(q + 1), uri, out);
    rest.erase(q);
  }
  if (!rest.empty() && rest.back() == '/') rest.pop_back();
  const auto colon = rest.find(':');
  out.host = rest.substr(0, colon);
  if (out.host.empty()) throw std::invalid_argument("arm URI '" + uri + "': the host is missing");
  if (out.host.find_first_of("/?#@ ") != std::string::npos) {
    throw std::invalid_argument("arm URI '" + uri + "': host '" + out.host +
                                "' contains invalid characters");
  }
  if (colon == std::string::npos) return out;
  std::vector<std::string> ports;
  std::string item;
  for (char c : rest.substr(colon + 1)) {
    if (c == ',') {
      ports.push_back(item);
      item.clear();
    } else {
      item += c;
    }
  }
  ports.push_back(item);
  if (ports.size() != 3) {
    throw std::invalid_argument("arm URI '" + uri +
                                "': give all three ports as :dashboard,secondary,rtde");
  }
  out.ports.dashboard = parse_port(ports[0], uri, "dashboard");
  out.ports.secondary = parse_port(ports[1], uri, "secondary");
  out.ports.rtde = parse_port(ports[2], uri, "rtde");
  return out;
}

void apply_studio(const StudioConfig& studio, UrDriverOptions& options) {
  options.studio = studio.layout;
  options.capabilities.reach_mm = studio.reach_mm;
  options.capabilities.max_tool_speed_mm_s = studio.max_tool_speed_mm_s;
  options.plan.max_speed_mm_s = studio.max_tool_speed_mm_s;
}

std::unique_ptr<ArmDriver> make_driver(const std::string& uri, const DriverOptions& options) {
  const ArmUri parsed = parse_arm_uri(uri);
  if (parsed.scheme == "sim") {
    throw std::invalid_argument(
        "arm '" + uri +
        "': the simulated studio is built by easel::sim, not by robot::make_driver; use "
        "pipeline::make_arm(\"sim\") in code, or `--arm sim` / `--arm sim:<scene.json>` on "
        "`easel run` and `easel serve`");
  }
  UrDriverOptions ur = options.ur;
  ur.studio = options.studio;
  if (!parsed.studio_file.empty()) {
    try {
      apply_studio(load_studio_file(parsed.studio_file), ur);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("arm URI '" + uri + "': " + e.what());
    }
  }
  ur.host = parsed.host;
  ur.ports = parsed.ports;
  if (parsed.motion_port != 0) ur.motion_port = parsed.motion_port;
  return std::make_unique<UrDriver>(std::move(ur));
}

std::unique_ptr<ArmDriver> make_driver(const std::string& uri) {
  const DriverOptions defaults;
  return make_driver(uri, defaults);
}

}  // namespace easel::robot
