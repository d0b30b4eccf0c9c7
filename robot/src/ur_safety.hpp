#pragma once
// The UR safety modes (RTDE safety_status / safety_mode; CB3 uses 1–9, e-Series 1–23, 21 unused),
// named as in UR's own ur_dashboard_msgs/SafetyStatus, and what each means for a job.

#include <string>

#include "easel/robot/arm_driver.hpp"

namespace easel::robot::detail {

struct SafetyModeInfo {
  int value = 0;
  std::string name;  ///< lower case, e.g. "protective_stop"; "unknown (n)" outside the table
  /// successful when the arm may move (normal, reduced); else the code a job ends with.
  ErrorCode code = ErrorCode::controller_error;
  std::string meaning;  ///< what a person at the pendant needs to know
};

[[nodiscard]] SafetyModeInfo safety_mode_info(int safety_mode);

}  // namespace easel::robot::detail
