#pragma once
// A studio file: what a real arm's job needs that the simulated studio takes from its scene — the
// calibrated canvas, the brush tip, paint pots, water cup, drying pad, approach clearances and
// speeds. Strict JSON (docs/robot.md has the schema): unknown keys, wrong types, non-finite numbers
// and a studio the arm cannot reach are errors that name the field.
//
// Used as `ur://host?studio=studio.json` (make_driver) and written by
// `easel arm calibrate-canvas`.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "easel/robot/calibration.hpp"
#include "easel/robot/studio.hpp"

namespace easel::robot {

inline constexpr int kStudioFileVersion = 1;

struct StudioConfig {
  /// What the execution plan uses; the canvas frame and size are computed from `corners` when
  /// the file gives them.
  StudioLayout layout;
  /// The three touched corners (base frame, mm), when the canvas was calibrated that way.
  std::optional<CornerTouches> corners;
  /// The workspace: a sphere of this radius about the base (UR5e 850, UR10e 1300, UR3e 500).
  double reach_mm = 850.0;
  /// Cap on every planned tool speed (the planner's own speeds are used below it).
  double max_tool_speed_mm_s = 250.0;
};

/// Parses and validates. Throws std::invalid_argument naming the field ("canvas.corners_mm.
/// top_right", "paint_pots_mm[2]", ...) and what is wrong with it.
[[nodiscard]] StudioConfig studio_from_json(const nlohmann::json& json);

/// The file form of `config`; studio_from_json(studio_to_json(c)) reproduces c.
[[nodiscard]] nlohmann::json studio_to_json(const StudioConfig& config);

/// Checks what the JSON types cannot: finite numbers, positive depths and speeds, everything
/// within reach, pots off the canvas, a brush that points into the canvas. Throws
/// std::invalid_argument naming the field.
void validate_studio(const StudioConfig& config);

/// The canvas from three touched corners (calibrate_canvas), with the measured size.
void set_canvas_from_corners(StudioConfig& config, const CornerTouches& corners,
                             const CanvasCalibrationOptions& options = {});

/// Reads a studio file; errors name the file and the field.
[[nodiscard]] StudioConfig load_studio_file(const std::filesystem::path& path);
/// Writes atomically (a temporary file renamed over `path`).
void save_studio_file(const std::filesystem::path& path, const StudioConfig& config);

}  // namespace easel::robot
