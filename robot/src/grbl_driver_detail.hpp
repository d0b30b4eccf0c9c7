#pragma once
// Pieces of the GRBL driver shared by its two files and tested on their own.

#include <string>

#include "easel/robot/grbl_driver.hpp"

namespace easel::robot::detail {

/// ArmState::safety_status for a report: "normal", "alarm", "door" (and ", pins X…" when an
/// input is triggered).
[[nodiscard]] std::string grbl_safety(const grbl::Status& report);

/// ArmState::control_program.state: Idle → "stopped", Run/Jog/Home → "playing", Hold:1 →
/// "pausing", Hold:0 → "paused", Alarm/Sleep → "stopped", Door → "paused".
[[nodiscard]] std::string grbl_program_state(const grbl::Status& report);

/// Checks `$$` against what the driver needs and the studio: mm reports ($13=0), steps finer
/// than max_step_mm ($100–$102), every studio place within the travel ($130–$132, unless
/// unchecked). Sets the reach and tool speed in `caps`. Returns the first problem, or empty.
[[nodiscard]] std::string check_settings(const grbl::Settings& settings,
                                         const GrblDriverOptions& options, Capabilities& caps);

}  // namespace easel::robot::detail
