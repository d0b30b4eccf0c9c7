#include "easel/planning/trajectory.hpp"

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "easel/core/json_fields.hpp"

namespace easel::planning {
namespace {

constexpr std::array<std::pair<MotionKind, const char*>, 6> kKindNames{{
    {MotionKind::travel, "travel"},
    {MotionKind::approach, "approach"},
    {MotionKind::paint, "paint"},
    {MotionKind::retract, "retract"},
    {MotionKind::dip, "dip"},
    {MotionKind::wash, "wash"},
}};

}  // namespace

std::string to_string(MotionKind kind) {
  for (const auto& [k, name] : kKindNames) {
    if (k == kind) return name;
  }
  return "unknown";
}

MotionKind motion_kind_from_string(const std::string& name) {
  for (const auto& [k, n] : kKindNames) {
    if (name == n) return k;
  }
  throw std::invalid_argument("unknown motion kind '" + name + "'");
}

int Trajectory::stroke_count() const {
  std::set<int> strokes;
  for (const auto& m : motions) {
    if (m.kind == MotionKind::paint && m.stroke >= 0) strokes.insert(m.stroke);
  }
  return static_cast<int>(strokes.size());
}

void to_json(nlohmann::json& j, const ToolPoint& p) {
  j = nlohmann::json::array({p.x_mm, p.y_mm, p.z_mm});
}

void from_json(const nlohmann::json& j, ToolPoint& p) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() ||
      !j[2].is_number()) {
    throw std::invalid_argument("tool point: expected [x_mm, y_mm, z_mm]");
  }
  p = {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

void to_json(nlohmann::json& j, const Motion& m) {
  j = {{"kind", to_string(m.kind)}, {"speed_mm_s", m.speed_mm_s}, {"points", m.points}};
  if (m.stroke >= 0) j["stroke"] = m.stroke;
  if (m.colour >= 0) j["colour"] = m.colour;
  if (m.radius_mm > 0.0) j["radius_mm"] = m.radius_mm;
}

void from_json(const nlohmann::json& j, Motion& m) {
  const std::string where = "motion";
  core::require_only_fields(j, {"kind", "speed_mm_s", "points", "stroke", "colour", "radius_mm"},
                            where);
  m.kind = motion_kind_from_string(core::field<std::string>(j, "kind", where));
  m.speed_mm_s = core::field<double>(j, "speed_mm_s", where);
  if (!(m.speed_mm_s > 0.0)) throw std::invalid_argument(where + ": speed_mm_s must be positive");
  m.points = j.contains("points") ? core::field<std::vector<ToolPoint>>(j, "points", where)
                                  : std::vector<ToolPoint>{};
  m.stroke = j.contains("stroke") ? core::field<int>(j, "stroke", where) : -1;
  m.colour = j.contains("colour") ? core::field<int>(j, "colour", where) : -1;
  // -1 means "none" and is written by leaving the field out, so a given index must be >= 0 (a
  // negative one would not read back as itself; found by fuzz/trajectory_fuzz.cpp).
  if (j.contains("stroke") && m.stroke < 0) {
    throw std::invalid_argument(where + ": stroke must be >= 0 (leave it out for none)");
  }
  if (j.contains("colour") && m.colour < 0) {
    throw std::invalid_argument(where + ": colour must be >= 0 (leave it out for none)");
  }
  m.radius_mm = j.contains("radius_mm") ? core::field<double>(j, "radius_mm", where) : 0.0;
  if (!(m.radius_mm >= 0.0)) throw std::invalid_argument(where + ": radius_mm must be >= 0");
}

void to_json(nlohmann::json& j, const Trajectory& t) {
  j = {{"canvas_width_mm", t.canvas_width_mm},
       {"canvas_height_mm", t.canvas_height_mm},
       {"brush_radius_mm", t.brush_radius_mm},
       {"motions", t.motions}};
}

void from_json(const nlohmann::json& j, Trajectory& t) {
  const std::string where = "trajectory";
  core::require_only_fields(
      j, {"canvas_width_mm", "canvas_height_mm", "brush_radius_mm", "motions"}, where);
  t.canvas_width_mm = core::field<double>(j, "canvas_width_mm", where);
  t.canvas_height_mm = core::field<double>(j, "canvas_height_mm", where);
  t.brush_radius_mm = core::field<double>(j, "brush_radius_mm", where);
  if (!(t.canvas_width_mm > 0.0) || !(t.canvas_height_mm > 0.0) || !(t.brush_radius_mm > 0.0)) {
    throw std::invalid_argument(where + ": canvas size and brush radius must be positive");
  }
  if (!j.contains("motions")) throw std::invalid_argument(where + ": missing field 'motions'");
  const auto& motions = j.at("motions");
  if (!motions.is_array()) throw std::invalid_argument(where + ": 'motions' must be an array");
  t.motions.clear();
  t.motions.reserve(motions.size());
  for (std::size_t i = 0; i < motions.size(); ++i) {
    try {
      t.motions.push_back(motions[i].get<Motion>());
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(where + ": motions[" + std::to_string(i) + "]: " + e.what());
    }
  }
}

}  // namespace easel::planning
