#include "easel/robot/studio_config.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include "easel/core/json_reader.hpp"

namespace easel::robot {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument("studio: " + field + ": " + what);
}

std::string fixed(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

std::string point_text(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.1f, %.1f, %.1f) mm", p.x(), p.y(), p.z());
  return buf;
}

/// One JSON object read strictly: every key must be taken, or finish() names the stray one.
class ObjectReader {
 public:
  ObjectReader(const json& j, std::string path) : json_(j), path_(std::move(path)) {
    if (!j.is_object()) fail(path_.empty() ? "(top level)" : path_, "must be a JSON object");
  }

  [[nodiscard]] bool has(const std::string& key) const { return json_.contains(key); }

  [[nodiscard]] std::string field(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }

  const json& take(const std::string& key) {
    taken_.insert(key);
    return json_.at(key);
  }

  double number(const std::string& key, double fallback) {
    if (!has(key)) return fallback;
    return number_value(take(key), field(key));
  }

  int integer(const std::string& key, int fallback) {
    if (!has(key)) return fallback;
    const json& v = take(key);
    if (!v.is_number_integer()) fail(field(key), "must be an integer");
    return v.get<int>();
  }

  std::optional<Eigen::Vector3d> point(const std::string& key) {
    if (!has(key)) return std::nullopt;
    return point_value(take(key), field(key));
  }

  void finish() const {
    for (const auto& [key, value] : json_.items()) {
      if (!taken_.count(key)) fail(field(key), "unknown key");
    }
  }

  static double number_value(const json& v, const std::string& field) {
    if (!v.is_number()) fail(field, "must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(field, "must be finite");
    return d;
  }

  static Eigen::Vector3d point_value(const json& v, const std::string& field) {
    if (!v.is_array() || v.size() != 3) fail(field, "must be an array of 3 numbers [x, y, z]");
    Eigen::Vector3d p;
    for (int i = 0; i < 3; ++i)
      p[i] = number_value(v[static_cast<std::size_t>(i)], field + "[" + std::to_string(i) + "]");
    return p;
  }

 private:
  const json& json_;
  std::string path_;
  std::set<std::string> taken_;
};

Eigen::Matrix3d rotation_from_vector(const Eigen::Vector3d& rv) {
  const double angle = rv.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, rv / angle).toRotationMatrix();
}

Eigen::Vector3d vector_from_rotation(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.axis() * aa.angle();
}

json to_json(const Eigen::Vector3d& p) {
  return json::array({p.x(), p.y(), p.z()});
}

void read_canvas(ObjectReader& top, StudioConfig& out) {
  if (!top.has("canvas")) fail("canvas", "missing (the calibrated canvas is required)");
  ObjectReader c(top.take("canvas"), "canvas");
  const bool corners = c.has("corners_mm");
  const bool frame = c.has("origin_mm") || c.has("rotation_vector");
  if (corners == frame) {
    fail("canvas",
         "give either corners_mm (three touched corners) or origin_mm + rotation_vector + "
         "width_mm + height_mm, not both");
  }
  if (corners) {
    if (c.has("width_mm") || c.has("height_mm")) {
      fail("canvas", "width_mm and height_mm are measured from corners_mm; do not give them too");
    }
    ObjectReader k(c.take("corners_mm"), "canvas.corners_mm");
    CornerTouches t;
    const char* names[] = {"top_left", "top_right", "bottom_left"};
    Eigen::Vector3d* targets[] = {&t.top_left_mm, &t.top_right_mm, &t.bottom_left_mm};
    for (int i = 0; i < 3; ++i) {
      const auto p = k.point(names[i]);
      if (!p) fail(k.field(names[i]), "missing");
      *targets[i] = *p;
    }
    k.finish();
    try {
      set_canvas_from_corners(out, t);
    } catch (const std::invalid_argument& e) {
      fail("canvas.corners_mm", e.what());
    }
  } else {
    for (const char* key : {"origin_mm", "rotation_vector", "width_mm", "height_mm"}) {
      if (!c.has(key)) fail(c.field(key), "missing (needed with origin_mm + rotation_vector)");
    }
    out.layout.canvas.origin_mm = *c.point("origin_mm");
    out.layout.canvas.axes = rotation_from_vector(*c.point("rotation_vector"));
    out.layout.canvas_width_mm = c.number("width_mm", 0.0);
    out.layout.canvas_height_mm = c.number("height_mm", 0.0);
    out.corners.reset();
  }
  c.finish();
}

void check_positive(double v, const std::string& field) {
  if (!(v > 0.0)) fail(field, "must be > 0 (got " + std::to_string(v) + ")");
}

void check_reach(const Eigen::Vector3d& p, double reach_mm, const std::string& field) {
  if (!p.allFinite()) fail(field, "must be finite");
  if (p.norm() > reach_mm) {
    fail(field, point_text(p) + " is " + fixed(p.norm()) + " mm from the base, beyond reach_mm " +
                    fixed(reach_mm));
  }
}

}  // namespace

void set_canvas_from_corners(StudioConfig& config, const CornerTouches& corners,
                             const CanvasCalibrationOptions& options) {
  const CanvasCalibrationReport r = calibrate_canvas(corners, options);
  config.layout.canvas = r.calibration;
  config.layout.canvas_width_mm = r.width_mm;
  config.layout.canvas_height_mm = r.height_mm;
  config.corners = corners;
}

StudioConfig studio_from_json(const json& j) {
  ObjectReader top(j, "");
  if (!top.has("version")) fail("version", "missing (this build reads version 1)");
  const int version = top.integer("version", 0);
  if (version != kStudioFileVersion) {
    fail("version", std::to_string(version) + " is not supported (this build reads version " +
                        std::to_string(kStudioFileVersion) + ")");
  }
  StudioConfig out;
  StudioLayout& s = out.layout;
  read_canvas(top, out);
  if (auto tip = top.point("brush_tip_mm")) s.brush.offset_mm = *tip;
  if (top.has("paint_pots_mm")) {
    const json& pots = top.take("paint_pots_mm");
    if (!pots.is_array()) fail("paint_pots_mm", "must be an array of [x, y, z] (one per colour)");
    for (std::size_t i = 0; i < pots.size(); ++i) {
      s.paint_pots_mm.push_back(
          ObjectReader::point_value(pots[i], "paint_pots_mm[" + std::to_string(i) + "]"));
    }
  }
  s.water_mm = top.point("water_mm");
  s.dry_mm = top.point("dry_mm");
  s.dry_press_mm = top.number("dry_press_mm", s.dry_press_mm);
  if (auto rv = top.point("container_rotation_vector"))
    s.container_axes = rotation_from_vector(*rv);
  s.dip_depth_mm = top.number("dip_depth_mm", s.dip_depth_mm);
  s.container_clearance_mm = top.number("container_clearance_mm", s.container_clearance_mm);
  s.wash_repeats = top.integer("wash_repeats", s.wash_repeats);
  s.container_speed_mm_s = top.number("container_speed_mm_s", s.container_speed_mm_s);
  s.canvas_clearance_mm = top.number("canvas_clearance_mm", s.canvas_clearance_mm);
  s.dwell_s = top.number("dwell_s", s.dwell_s);
  s.dab_dwell_s = top.number("dab_dwell_s", s.dab_dwell_s);
  s.tool_acceleration_mm_s2 = top.number("tool_acceleration_mm_s2", s.tool_acceleration_mm_s2);
  s.joint_acceleration_rad_s2 =
      top.number("joint_acceleration_rad_s2", s.joint_acceleration_rad_s2);
  out.reach_mm = top.number("reach_mm", out.reach_mm);
  out.max_tool_speed_mm_s = top.number("max_tool_speed_mm_s", out.max_tool_speed_mm_s);
  s.joint_speed_rad_s = top.number("joint_speed_rad_s", s.joint_speed_rad_s);
  top.finish();
  validate_studio(out);
  return out;
}

json studio_to_json(const StudioConfig& c) {
  const StudioLayout& s = c.layout;
  json canvas;
  if (c.corners) {
    canvas["corners_mm"] = {{"top_left", to_json(c.corners->top_left_mm)},
                            {"top_right", to_json(c.corners->top_right_mm)},
                            {"bottom_left", to_json(c.corners->bottom_left_mm)}};
  } else {
    canvas["origin_mm"] = to_json(s.canvas.origin_mm);
    canvas["rotation_vector"] = to_json(vector_from_rotation(s.canvas.axes));
    canvas["width_mm"] = s.canvas_width_mm;
    canvas["height_mm"] = s.canvas_height_mm;
  }
  json j;
  j["version"] = kStudioFileVersion;
  j["canvas"] = canvas;
  j["brush_tip_mm"] = to_json(s.brush.offset_mm);
  j["paint_pots_mm"] = json::array();
  for (const auto& p : s.paint_pots_mm)
    j["paint_pots_mm"].push_back(to_json(p));
  if (s.water_mm) j["water_mm"] = to_json(*s.water_mm);
  if (s.dry_mm) j["dry_mm"] = to_json(*s.dry_mm);
  j["dry_press_mm"] = s.dry_press_mm;
  j["container_rotation_vector"] = to_json(vector_from_rotation(s.container_axes));
  j["dip_depth_mm"] = s.dip_depth_mm;
  j["container_clearance_mm"] = s.container_clearance_mm;
  j["wash_repeats"] = s.wash_repeats;
  j["container_speed_mm_s"] = s.container_speed_mm_s;
  j["canvas_clearance_mm"] = s.canvas_clearance_mm;
  j["dwell_s"] = s.dwell_s;
  j["dab_dwell_s"] = s.dab_dwell_s;
  j["tool_acceleration_mm_s2"] = s.tool_acceleration_mm_s2;
  j["joint_acceleration_rad_s2"] = s.joint_acceleration_rad_s2;
  j["reach_mm"] = c.reach_mm;
  j["max_tool_speed_mm_s"] = c.max_tool_speed_mm_s;
  j["joint_speed_rad_s"] = s.joint_speed_rad_s;
  return j;
}

void validate_studio(const StudioConfig& c) {
  const StudioLayout& s = c.layout;
  check_positive(c.reach_mm, "reach_mm");
  if (c.reach_mm > 3000.0) fail("reach_mm", "more than 3000 mm is no arm this driver knows");
  check_positive(c.max_tool_speed_mm_s, "max_tool_speed_mm_s");
  if (c.max_tool_speed_mm_s > 1000.0)
    fail("max_tool_speed_mm_s", "must be at most 1000 (painting, not pick-and-place)");
  check_positive(s.joint_speed_rad_s, "joint_speed_rad_s");
  if (s.joint_speed_rad_s > 3.15) fail("joint_speed_rad_s", "must be at most 3.15");
  check_positive(s.dip_depth_mm, "dip_depth_mm");
  check_positive(s.container_clearance_mm, "container_clearance_mm");
  check_positive(s.dry_press_mm, "dry_press_mm");
  check_positive(s.container_speed_mm_s, "container_speed_mm_s");
  if (s.container_speed_mm_s > c.max_tool_speed_mm_s)
    fail("container_speed_mm_s", "must not exceed max_tool_speed_mm_s");
  if (s.wash_repeats < 1 || s.wash_repeats > 20) fail("wash_repeats", "must be in 1..20");
  check_positive(s.canvas_clearance_mm, "canvas_clearance_mm");
  if (!(s.dwell_s >= 0.0 && s.dwell_s <= 60.0)) fail("dwell_s", "must be in 0..60");
  if (!(s.dab_dwell_s >= 0.0 && s.dab_dwell_s <= 10.0)) fail("dab_dwell_s", "must be in 0..10");
  check_positive(s.tool_acceleration_mm_s2, "tool_acceleration_mm_s2");
  if (s.tool_acceleration_mm_s2 > 5000.0)
    fail("tool_acceleration_mm_s2", "must be at most 5000 (painting, not pick-and-place)");
  check_positive(s.joint_acceleration_rad_s2, "joint_acceleration_rad_s2");
  if (s.joint_acceleration_rad_s2 > 10.0) fail("joint_acceleration_rad_s2", "must be at most 10");
  if (!s.brush.offset_mm.allFinite() || s.brush.offset_mm.norm() > 1000.0)
    fail("brush_tip_mm", "must be finite and within 1000 mm of the flange");
  if (!s.container_axes.allFinite()) fail("container_rotation_vector", "must be finite");

  check_positive(s.canvas_width_mm, "canvas.width_mm");
  check_positive(s.canvas_height_mm, "canvas.height_mm");
  const CanvasCalibration& k = s.canvas;
  const std::string canvas_field = c.corners ? "canvas.corners_mm" : "canvas";
  const struct {
    const char* name;
    double x, y;
  } corners[] = {{"top-left", 0, 0},
                 {"top-right", s.canvas_width_mm, 0},
                 {"bottom-left", 0, s.canvas_height_mm},
                 {"bottom-right", s.canvas_width_mm, s.canvas_height_mm}};
  for (const auto& corner : corners) {
    check_reach(k.to_base(corner.x, corner.y, 0.0), c.reach_mm,
                canvas_field + " (" + corner.name + " corner)");
  }
  // The brush points along the canvas's into-canvas axis. Pointing it upwards means the corners
  // were touched in the wrong order (top-right and bottom-left swapped mirror the frame).
  if (k.axes.col(2).z() > 0.5) {
    fail(canvas_field,
         "the brush would point upwards into this canvas: were top_right and bottom_left swapped? "
         "(corners are named as seen by the painter facing the canvas)");
  }
  const Eigen::Vector3d down = s.container_axes.col(2);
  auto check_container = [&](const Eigen::Vector3d& rim, double depth, const std::string& field) {
    check_reach(rim, c.reach_mm, field);
    check_reach(rim - s.container_clearance_mm * down, c.reach_mm,
                field + " (the approach " + fixed(s.container_clearance_mm) + " mm above it)");
    check_reach(rim + depth * down, c.reach_mm, field + " (" + fixed(depth) + " mm down into it)");
    const Eigen::Vector3d on_canvas = k.to_canvas(rim);
    if (on_canvas.x() >= 0.0 && on_canvas.x() <= s.canvas_width_mm && on_canvas.y() >= 0.0 &&
        on_canvas.y() <= s.canvas_height_mm && std::abs(on_canvas.z()) < s.container_clearance_mm) {
      fail(field, point_text(rim) + " lies on the canvas");
    }
  };
  for (std::size_t i = 0; i < s.paint_pots_mm.size(); ++i) {
    check_container(s.paint_pots_mm[i], s.dip_depth_mm, "paint_pots_mm[" + std::to_string(i) + "]");
  }
  if (s.water_mm) check_container(*s.water_mm, s.dip_depth_mm, "water_mm");
  if (s.dry_mm) check_container(*s.dry_mm, s.dry_press_mm, "dry_mm");
}

StudioConfig load_studio_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("studio file '" + path.string() + "': cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  json j;
  try {
    j = core::read_json(text.str(), {.max_bytes = 1 << 20, .max_depth = 8});
  } catch (const core::JsonError& e) {
    throw std::invalid_argument("studio file '" + path.string() + "': not JSON: " + e.what());
  }
  try {
    return studio_from_json(j);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("studio file '" + path.string() + "': " + e.what());
  }
}

void save_studio_file(const std::filesystem::path& path, const StudioConfig& config) {
  validate_studio(config);
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << studio_to_json(config).dump(2) << "\n";
    if (!out) throw std::runtime_error("studio file '" + path.string() + "': cannot be written");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace easel::robot
