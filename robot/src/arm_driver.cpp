#include "easel/robot/arm_driver.hpp"

namespace easel::robot {

std::string to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::successful:
      return "successful";
    case ErrorCode::invalid_goal:
      return "invalid_goal";
    case ErrorCode::invalid_joints:
      return "invalid_joints";
    case ErrorCode::old_header_timestamp:
      return "old_header_timestamp";
    case ErrorCode::path_tolerance_violated:
      return "path_tolerance_violated";
    case ErrorCode::goal_tolerance_violated:
      return "goal_tolerance_violated";
    case ErrorCode::preempted:
      return "preempted";
    case ErrorCode::not_connected:
      return "not_connected";
    case ErrorCode::connection_failed:
      return "connection_failed";
    case ErrorCode::timeout:
      return "timeout";
    case ErrorCode::protocol_error:
      return "protocol_error";
    case ErrorCode::protective_stop:
      return "protective_stop";
    case ErrorCode::emergency_stop:
      return "emergency_stop";
    case ErrorCode::controller_error:
      return "controller_error";
    case ErrorCode::unavailable:
      return "unavailable";
  }
  return "unknown";
}

std::string to_string(DriverState state) {
  switch (state) {
    case DriverState::disconnected:
      return "disconnected";
    case DriverState::idle:
      return "idle";
    case DriverState::executing:
      return "executing";
    case DriverState::paused:
      return "paused";
    case DriverState::reconnecting:
      return "reconnecting";
    case DriverState::faulted:
      return "faulted";
  }
  return "unknown";
}

}  // namespace easel::robot
