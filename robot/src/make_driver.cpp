#include "easel/robot/make_driver.hpp"

#include <charconv>
#include <stdexcept>
#include <vector>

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

}  // namespace

ArmUri parse_arm_uri(const std::string& uri) {
  ArmUri out;
  if (uri == "sim" || uri.rfind("sim://", 0) == 0) {
    out.scheme = "sim";
    return out;
  }
  const std::string prefix = "ur://";
  if (uri.rfind(prefix, 0) != 0) {
    throw std::invalid_argument("arm URI '" + uri +
                                "': expected 'sim' or 'ur://host[:dashboard,secondary,rtde]'");
  }
  out.scheme = "ur";
  std::string rest = uri.substr(prefix.size());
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

std::unique_ptr<ArmDriver> make_driver(const std::string& uri, const DriverOptions& options) {
  const ArmUri parsed = parse_arm_uri(uri);
  if (parsed.scheme == "sim") {
    throw std::invalid_argument(
        "arm 'sim': the simulated studio driver is not part of this build yet; use ur://host for a "
        "Universal Robots arm");
  }
  UrDriverOptions ur = options.ur;
  ur.host = parsed.host;
  ur.ports = parsed.ports;
  ur.studio = options.studio;
  return std::make_unique<UrDriver>(std::move(ur));
}

}  // namespace easel::robot
