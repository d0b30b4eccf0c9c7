#pragma once
// Driver selection by configuration string for the real arms. The simulated studio lives in
// easel::sim, above this module: pipeline::make_arm("sim") (`easel run --arm sim`) builds it.
//   "ur://HOST"                         Universal Robots at HOST on the standard ports
//   "ur://HOST:DASHBOARD,SECONDARY,RTDE" the same with the three ports given (e.g. URSim port
//                                        mappings)
//   "grbl+tcp://HOST:PORT"              a GRBL 1.1 controller behind a TCP bridge (grbl_driver.hpp)
//   "grbl:///dev/ttyUSB0[?baud=115200]" a GRBL 1.1 controller on a serial device
//   "...?studio=FILE"                   the studio file (studio_config.hpp) a job paints in
// GRBL also takes home=1 ($H on connect), unlock=1 ($X on connect when in alarm) and
// travel=negative|positive|unchecked (GrblTravel).

#include <memory>
#include <string>

#include "easel/robot/arm_driver.hpp"
#include "easel/robot/grbl_driver.hpp"
#include "easel/robot/studio.hpp"
#include "easel/robot/studio_config.hpp"
#include "easel/robot/ur_driver.hpp"

namespace easel::robot {

struct DriverOptions {
  StudioLayout studio;
  /// UR-specific settings; host, ports and studio are filled in from the URI and `studio`.
  UrDriverOptions ur;
  /// GRBL-specific settings; the link, the query's flags and studio come from the URI.
  GrblDriverOptions grbl;
};

struct ArmUri {
  std::string scheme;  ///< "sim", "ur", "grbl+tcp" or "grbl" (serial)
  std::string host;
  UrPorts ports;
  std::uint16_t port = 0;                    ///< grbl+tcp
  std::string device;                        ///< grbl: the serial device
  int baud = 115200;                         ///< grbl: "?baud=…"
  bool home = false;                         ///< grbl: "?home=1"
  bool unlock = false;                       ///< grbl: "?unlock=1"
  GrblTravel travel = GrblTravel::negative;  ///< grbl: "?travel=…"
  std::string studio_file;                   ///< from "?studio=…"; empty when not given
  /// from "?motion_port=…": the port the control program connects back to; 0 when not given
  std::uint16_t motion_port = 0;
};

/// Throws std::invalid_argument naming what is wrong with the URI.
[[nodiscard]] ArmUri parse_arm_uri(const std::string& uri);

/// Applies a studio file's layout, reach and speeds to the UR driver's options.
void apply_studio(const StudioConfig& studio, UrDriverOptions& options);
/// The same for a GRBL machine (its reach comes from its travel settings, not the file).
void apply_studio(const StudioConfig& studio, GrblDriverOptions& options);

/// Throws std::invalid_argument for a malformed URI, a studio file that does not load (naming the
/// file and the field), "sim" (pointing to pipeline::make_arm) or a driver this build does not
/// have. With "?studio=" the file's layout replaces `options.studio`.
[[nodiscard]] std::unique_ptr<ArmDriver> make_driver(const std::string& uri,
                                                     const DriverOptions& options);
/// The same with default options.
[[nodiscard]] std::unique_ptr<ArmDriver> make_driver(const std::string& uri);

}  // namespace easel::robot
