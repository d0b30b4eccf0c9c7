#include "ur_safety.hpp"

#include <array>

namespace easel::robot::detail {
namespace {

struct Row {
  int value;
  const char* name;
  ErrorCode code;
  const char* meaning;
};

constexpr ErrorCode kOk = ErrorCode::successful;
constexpr ErrorCode kStop = ErrorCode::protective_stop;
constexpr ErrorCode kEstop = ErrorCode::emergency_stop;
constexpr ErrorCode kFault = ErrorCode::controller_error;

constexpr std::array<Row, 22> kModes{{
    {1, "normal", kOk, "normal"},
    {2, "reduced", kOk, "reduced mode (safety limits lowered); the arm may move"},
    {3, "protective_stop", kStop,
     "protective stop (collision or limit); clear it on the pendant, then resume the job from the "
     "last finished stroke"},
    {4, "recovery", kFault,
     "recovery mode (a joint is outside its limits); move it back on the "
     "pendant"},
    {5, "safeguard_stop", kStop, "safeguard stop (safety input opened)"},
    {6, "system_emergency_stop", kEstop, "system emergency stop"},
    {7, "robot_emergency_stop", kEstop, "robot emergency stop pressed"},
    {8, "violation", kFault, "safety violation"},
    {9, "fault", kFault, "safety fault"},
    {10, "validate_joint_id", kFault, "the joints' identity must be validated on the pendant"},
    {11, "undefined_safety_mode", kFault, "the safety system reports an undefined mode"},
    {12, "automatic_mode_safeguard_stop", kStop, "automatic mode safeguard stop"},
    {13, "system_three_position_enabling_stop", kStop,
     "three-position enabling device released (system input)"},
    {14, "tp_three_position_enabling_stop", kStop,
     "three-position enabling device on the teach pendant released"},
    {15, "immi_emergency_stop", kEstop, "IMMI emergency stop"},
    {16, "immi_safeguard_stop", kStop, "IMMI safeguard stop"},
    {17, "profisafe_waiting_for_parameters", kFault,
     "PROFIsafe is waiting for its parameters; the arm cannot move yet"},
    {18, "profisafe_automatic_mode_safeguard_stop", kStop,
     "PROFIsafe automatic mode safeguard stop"},
    {19, "profisafe_safeguard_stop", kStop, "PROFIsafe safeguard stop"},
    {20, "profisafe_emergency_stop", kEstop, "PROFIsafe emergency stop"},
    {22, "safety_api_safeguard_stop", kStop, "safeguard stop through the safety API"},
    {23, "io_plane_stop", kStop, "I/O plane stop"},
}};

}  // namespace

SafetyModeInfo safety_mode_info(int safety_mode) {
  for (const Row& r : kModes) {
    if (r.value == safety_mode) return {r.value, r.name, r.code, r.meaning};
  }
  // Unknown means unknown: never moving on a mode this driver cannot read.
  const std::string name = "unknown (" + std::to_string(safety_mode) + ")";
  return {safety_mode, name, kFault, "the controller reports safety mode " + name};
}

}  // namespace easel::robot::detail
