#include "easel/robot/make_driver.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <vector>

#include "easel/core/query.hpp"

namespace easel::robot {
namespace {

std::uint16_t parse_port(const std::string& text, const std::string& uri, const char* which) {
  const auto value = core::parse_number<int>(text);
  if (!value || *value < 1 || *value > 65535) {
    throw std::invalid_argument("arm URI '" + uri + "': " + which + " port '" + text +
                                "' is not a number in 1..65535");
  }
  return static_cast<std::uint16_t>(*value);
}

bool parse_flag(const std::string& value, const std::string& uri, const std::string& key) {
  if (value == "1" || value == "true") return true;
  if (value == "0" || value == "false") return false;
  throw std::invalid_argument("arm URI '" + uri + "': " + key + "='" + value +
                              "' is not 1, 0, true or false");
}

GrblTravel parse_travel(const std::string& value, const std::string& uri) {
  if (value == "negative") return GrblTravel::negative;
  if (value == "positive") return GrblTravel::positive;
  if (value == "unchecked") return GrblTravel::unchecked;
  throw std::invalid_argument("arm URI '" + uri + "': travel='" + value +
                              "' is not negative, positive or unchecked");
}

/// The query keys each scheme takes; anything else is named.
std::string known_keys(const std::string& scheme) {
  if (scheme == "ur") return "studio=FILE, motion_port=N";
  if (scheme == "grbl")
    return "studio=FILE, baud=N, home=1, unlock=1, travel=negative|positive|unchecked";
  return "studio=FILE, home=1, unlock=1, travel=negative|positive|unchecked";
}

void parse_item(const std::string& key, const std::string& value, const std::string& uri,
                ArmUri& out) {
  const bool grbl = out.scheme != "ur";
  if (key == "studio") {
    out.studio_file = value;
  } else if (key == "motion_port" && !grbl) {
    out.motion_port = parse_port(value, uri, "motion");
  } else if (key == "baud" && out.scheme == "grbl") {
    const auto baud = core::parse_number<int>(value);
    if (!baud) {
      throw std::invalid_argument("arm URI '" + uri + "': baud='" + value + "' is not a number");
    }
    out.baud = *baud;
  } else if (key == "home" && grbl) {
    out.home = parse_flag(value, uri, key);
  } else if (key == "unlock" && grbl) {
    out.unlock = parse_flag(value, uri, key);
  } else if (key == "travel" && grbl) {
    out.travel = parse_travel(value, uri);
  } else {
    throw std::invalid_argument("arm URI '" + uri + "': unknown query parameter '" + key +
                                "' (known: " + known_keys(out.scheme) + ")");
  }
}

void parse_query(const std::string& query, const std::string& uri, ArmUri& out) {
  std::map<std::string, std::string> items;
  try {
    items = core::parse_query_map(query);
  } catch (const core::QueryError& e) {
    throw std::invalid_argument("arm URI '" + uri + "': " + e.what());
  }
  for (const auto& [key, value] : items) {
    if (value.empty()) {
      throw std::invalid_argument("arm URI '" + uri + "': " + key + "= needs a value");
    }
    parse_item(key, value, uri, out);
  }
}

/// "grbl+tcp://HOST:PORT" or "grbl:///dev/ttyUSB0" (the query already removed).
void parse_grbl_target(const std::string& rest, const std::string& uri, ArmUri& out) {
  if (out.scheme == "grbl") {
    if (rest.empty() || rest.front() != '/') {
      throw std::invalid_argument("arm URI '" + uri +
                                  "': expected a serial device path, e.g. grbl:///dev/ttyUSB0");
    }
    out.device = rest;
    return;
  }
  const auto colon = rest.rfind(':');
  if (colon == std::string::npos || colon == 0) {
    throw std::invalid_argument("arm URI '" + uri + "': expected grbl+tcp://HOST:PORT");
  }
  out.host = rest.substr(0, colon);
  if (out.host.find_first_of("/?#@ ") != std::string::npos) {
    throw std::invalid_argument("arm URI '" + uri + "': host '" + out.host +
                                "' contains invalid characters");
  }
  std::string port = rest.substr(colon + 1);
  if (!port.empty() && port.back() == '/') port.pop_back();
  out.port = parse_port(port, uri, "GRBL");
}

}  // namespace

ArmUri parse_arm_uri(const std::string& uri) {
  ArmUri out;
  if (uri == "sim" || uri.rfind("sim://", 0) == 0 || uri.rfind("sim:", 0) == 0) {
    out.scheme = "sim";
    return out;
  }
  for (const std::string scheme : {"grbl+tcp", "grbl"}) {
    const std::string prefix = scheme + "://";
    if (uri.rfind(prefix, 0) != 0) continue;
    out.scheme = scheme;
    std::string rest = uri.substr(prefix.size());
    if (const auto q = rest.find('?'); q != std::string::npos) {
      parse_query(rest.substr(q + 1), uri, out);
      rest.erase(q);
    }
    parse_grbl_target(rest, uri, out);
    return out;
  }
  const std::string prefix = "ur://";
  if (uri.rfind(prefix, 0) != 0) {
    throw std::invalid_argument(
        "arm URI '" + uri +
        "': expected "
        "'ur://host[:dashboard,secondary,rtde][?studio=FILE&motion_port=N]', "
        "'grbl+tcp://host:port[?studio=FILE]' or 'grbl:///dev/ttyUSB0[?baud=115200&studio=FILE]'");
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

void apply_studio(const StudioConfig& studio, GrblDriverOptions& options) {
  options.studio = studio.layout;
  options.capabilities.max_tool_speed_mm_s = studio.max_tool_speed_mm_s;
  options.plan.max_speed_mm_s = studio.max_tool_speed_mm_s;
}

namespace {

std::unique_ptr<ArmDriver> make_grbl(const std::string& uri, const ArmUri& parsed,
                                     const DriverOptions& options) {
  GrblDriverOptions grbl = options.grbl;
  grbl.studio = options.studio;
  if (!parsed.studio_file.empty()) {
    try {
      apply_studio(load_studio_file(parsed.studio_file), grbl);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("arm URI '" + uri + "': " + e.what());
    }
  }
  grbl.host = parsed.host;
  grbl.port = parsed.port;
  grbl.device = parsed.device;
  grbl.baud = parsed.baud;
  grbl.home = parsed.home;
  grbl.unlock = parsed.unlock;
  grbl.travel = parsed.travel;
  try {
    return std::make_unique<GrblDriver>(std::move(grbl));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("arm URI '" + uri + "': " + e.what());
  }
}

}  // namespace

std::unique_ptr<ArmDriver> make_driver(const std::string& uri, const DriverOptions& options) {
  const ArmUri parsed = parse_arm_uri(uri);
  if (parsed.scheme == "grbl" || parsed.scheme == "grbl+tcp")
    return make_grbl(uri, parsed, options);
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
