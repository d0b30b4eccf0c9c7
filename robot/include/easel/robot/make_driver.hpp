#pragma once
// Driver selection by configuration string for the real arms. The simulated studio lives in
// easel::sim, above this module: pipeline::make_arm("sim") (`easel run --arm sim`) builds it.
//   "ur://HOST"                         Universal Robots at HOST on the standard ports
//   "ur://HOST:DASHBOARD,SECONDARY,RTDE" the same with the three ports given (e.g. URSim port
//                                        mappings)
//   "...?studio=FILE"                   the studio file (studio_config.hpp) a job paints in

#include <memory>
#include <string>

#include "easel/robot/arm_driver.hpp"
#include "easel/robot/studio.hpp"
#include "easel/robot/studio_config.hpp"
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
  std::string studio_file;  ///< from "?studio=…"; empty when not given
  /// from "?motion_port=…": the port the control program connects back to; 0 when not given
  std::uint16_t motion_port = 0;
};

/// Throws std::invalid_argument naming what is wrong with the URI.
[[nodiscard]] ArmUri parse_arm_uri(const std::string& uri);

/// Applies a studio file's layout, reach and speeds to the UR driver's options.
void apply_studio(const StudioConfig& studio, UrDriverOptions& options);

/// Throws std::invalid_argument for a malformed URI, a studio file that does not load (naming the
/// file and the field), "sim" (pointing to pipeline::make_arm) or a driver this build does not
/// have. With "?studio=" the file's layout replaces `options.studio`.
[[nodiscard]] std::unique_ptr<ArmDriver> make_driver(const std::string& uri,
                                                     const DriverOptions& options);
/// The same with default options.
[[nodiscard]] std::unique_ptr<ArmDriver> make_driver(const std::string& uri);

}  // namespace easel::robot
