#pragma once
// The tool path handed to an arm driver: what to do at the canvas, in the canvas frame, in
// millimetres.
//
// Canvas frame: origin at the canvas's top-left corner as seen by the painter, x to the right, y
// down the canvas, z along the canvas normal pointing away from the canvas. z = 0 is the surface; a
// negative z presses the brush into it (bristles bend, the footprint grows). Where the canvas, the
// paint pots and the water cup are in the world is the driver's business (scene file or
// calibration), so dips and washes name a colour, not a place.

#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

namespace easel::planning {

struct ToolPoint {
  double x_mm = 0.0;
  double y_mm = 0.0;
  double z_mm = 0.0;

  friend bool operator==(const ToolPoint&, const ToolPoint&) = default;
};

enum class MotionKind {
  travel,    ///< move above the canvas (z > 0) without touching it
  approach,  ///< lower onto the canvas at the start of a stroke
  paint,     ///< the brush touches the canvas along `points`
  retract,   ///< lift off at the end of a stroke
  dip,       ///< load the brush from the pot of `colour`
  wash,      ///< clean the brush before changing colour
};

[[nodiscard]] std::string to_string(MotionKind kind);
/// Throws std::invalid_argument naming the unknown value.
[[nodiscard]] MotionKind motion_kind_from_string(const std::string& name);

struct Motion {
  MotionKind kind = MotionKind::travel;
  std::vector<ToolPoint> points;  ///< empty for dip and wash
  double speed_mm_s = 50.0;
  int stroke = -1;  ///< index of the planned stroke this motion belongs to, -1 for none
  int colour = -1;  ///< palette index of the paint, -1 for none
  /// Footprint radius a paint motion asks for (a driver may realise it by pressing harder); 0 = the
  /// trajectory's brush_radius_mm. Optional in JSON.
  double radius_mm = 0.0;

  friend bool operator==(const Motion&, const Motion&) = default;
};

struct Trajectory {
  double canvas_width_mm = 0.0;
  double canvas_height_mm = 0.0;
  double brush_radius_mm = 0.0;
  std::vector<Motion> motions;

  /// Number of distinct strokes (motions of kind `paint` carry their stroke index).
  [[nodiscard]] int stroke_count() const;

  friend bool operator==(const Trajectory&, const Trajectory&) = default;
};

void to_json(nlohmann::json& j, const ToolPoint& p);
void from_json(const nlohmann::json& j, ToolPoint& p);
void to_json(nlohmann::json& j, const Motion& m);
void from_json(const nlohmann::json& j, Motion& m);
void to_json(nlohmann::json& j, const Trajectory& t);
/// Strict: unknown fields, wrong types or negative sizes throw std::invalid_argument naming the
/// field.
void from_json(const nlohmann::json& j, Trajectory& t);

}  // namespace easel::planning
