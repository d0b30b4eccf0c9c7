#pragma once
// Driver selection by configuration string, for `easel run --arm` and the server:
//   "sim"                               the simulated studio (not built yet: a clear error)
//   "ur://HOST"                         Universal Robots at HOST on the standard ports
//   "ur://HOST:DASHBOARD,SECONDARY,RTDE" the same with the three ports given (e.g. URSim port
//   mappings)

#include <memory>
#include <string>

#include "easel/robot/arm_driver.hpp"
#include "easel/robot/studio.hpp"
#include "easel/robot/ur_driver.hpp"

namespace easel::robot {

struct DriverOptions {
  StudioLayout studio;
  /// UR-specific settings; host, ports and studio are filled in from the URI and `studio`.
  UrDriverOptions ur;
};

struct ArmUri {
  std::string scheme;  ///< "sim" or "ur"
  std::string host;
  UrPorts ports;
};

/// Throws std::invalid_argument naming what is wrong with the URI.
[[nodiscard]] ArmUri parse_arm_uri(const std::string& uri);

/// Throws std::invalid_argument for a malformed URI or a driver this build does not have.
[[nodiscard]] std::unique_ptr<ArmDriver> make_driver(const std::string& uri,
                                                     const DriverOptions& options = {});

}  // namespace easel::robot
