// `easel arm status` and `easel arm calibrate-canvas`: looking at a real arm and measuring its
// studio before a job paints with it.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "easel/pipeline/arm.hpp"
#include "easel/robot/make_driver.hpp"
#include "easel/robot/studio_config.hpp"

namespace easel::cli {
namespace {

std::string fixed(double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string vector_text(const Eigen::Vector3d& v, int decimals) {
  return fixed(v.x(), decimals) + " " + fixed(v.y(), decimals) + " " + fixed(v.z(), decimals);
}

/// A connected driver for `spec`: a real arm through robot::make_driver (no studio needed to look
/// at it), the simulated studio through pipeline::make_arm. Keeps the arm alive with the driver.
struct ConnectedArm {
  std::shared_ptr<pipeline::Arm> sim;
  std::unique_ptr<robot::ArmDriver> real;
  robot::ArmDriver& driver() { return real ? *real : sim->driver(); }
};

ConnectedArm connect_arm(const std::string& spec) {
  ConnectedArm arm;
  if (spec.rfind("ur://", 0) == 0 || spec.rfind("grbl://", 0) == 0 ||
      spec.rfind("grbl+tcp://", 0) == 0) {
    arm.real = robot::make_driver(spec);
    const robot::Status s = arm.real->connect();
    if (!s.ok()) {
      throw std::runtime_error("arm '" + spec + "': " + robot::to_string(s.code) + ": " +
                               s.message);
    }
    return arm;
  }
  arm.sim = pipeline::make_arm(spec);
  if (!arm.sim) throw std::invalid_argument("arm 'model': the 2D paint model has no arm to show");
  return arm;
}

nlohmann::json state_json(const std::string& spec, const robot::ArmState& s) {
  nlohmann::json j;
  j["arm"] = spec;
  j["driver_state"] = robot::to_string(s.driver_state);
  j["safety"] = s.safety_status.empty() ? "unknown" : s.safety_status;
  j["joints_rad"] = s.joints_rad;
  j["tool_position_mm"] = {s.tool_position_mm.x(), s.tool_position_mm.y(), s.tool_position_mm.z()};
  j["tool_rotation_vector"] = {s.tool_rotation_vector.x(), s.tool_rotation_vector.y(),
                               s.tool_rotation_vector.z()};
  j["wrench"] = s.wrench;
  j["controller_time_s"] = s.controller_time_s;
  j["control_program"] = {{"state", s.control_program.state},
                          {"watchdog_armed", s.control_program.watchdog_armed},
                          {"keepalive_age_s", s.control_program.keepalive_age_s}};
  return j;
}

int run_status(const std::string& spec, bool as_json) {
  ConnectedArm arm = connect_arm(spec);
  if (const robot::Status s = arm.driver().refresh_state(); !s.ok()) {
    std::cerr << "easel: arm '" << spec << "': " << robot::to_string(s.code) << ": " << s.message
              << "\n";
    return 1;
  }
  const robot::ArmState s = arm.driver().state();
  if (as_json) {
    std::cout << state_json(spec, s).dump(2) << std::endl;
    return 0;
  }
  std::cout << "arm: " << spec << "\n"
            << "driver: " << robot::to_string(s.driver_state) << "\n"
            << "safety: " << (s.safety_status.empty() ? "unknown" : s.safety_status) << "\n"
            << "tool position (mm, base frame): " << vector_text(s.tool_position_mm, 2) << "\n"
            << "tool rotation vector (rad): " << vector_text(s.tool_rotation_vector, 4) << "\n"
            << "joints (rad):";
  if (s.joints_rad.empty()) std::cout << " unknown";
  for (double q : s.joints_rad)
    std::cout << " " << fixed(q, 4);
  std::cout << "\ncontroller time (s): " << fixed(s.controller_time_s, 3) << "\n"
            << "control program: " << s.control_program.state
            << (s.control_program.watchdog_armed ? ", watchdog armed" : ", no watchdog armed");
  if (s.control_program.keepalive_age_s >= 0.0)
    std::cout << ", last keep-alive " << fixed(1000.0 * s.control_program.keepalive_age_s, 0)
              << " ms ago";
  std::cout << std::endl;
  return 0;
}

struct CalibrateArgs {
  std::string arm;
  std::string out;
  std::string brush_tip;
  double min_edge_mm = robot::CanvasCalibrationOptions{}.min_edge_mm;
  double max_skew_deg = robot::CanvasCalibrationOptions{}.max_skew_deg;
};

Eigen::Vector3d parse_triple(const std::string& text, const std::string& option) {
  Eigen::Vector3d v;
  std::stringstream in(text);
  std::string item;
  int i = 0;
  while (std::getline(in, item, ',')) {
    if (i >= 3) break;
    std::size_t used = 0;
    try {
      v[i] = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(v[i])) break;
    ++i;
  }
  if (i != 3 || std::getline(in, item, ',')) {
    throw std::invalid_argument(option + " '" + text + "': expected three numbers X,Y,Z (mm)");
  }
  return v;
}

/// Waits for Enter, then reads where the brush tip is. Throws on a closed stdin or a lost arm.
Eigen::Vector3d touch(robot::ArmDriver& driver, const std::string& corner) {
  std::cout << "Jog or freedrive the brush tip onto the canvas's " << corner
            << " corner, then press Enter." << std::endl;
  std::string line;
  if (!std::getline(std::cin, line)) {
    throw std::runtime_error("stdin closed before the " + corner + " corner was recorded");
  }
  if (const robot::Status s = driver.refresh_state(); !s.ok()) {
    throw std::runtime_error("reading the tool pose: " + robot::to_string(s.code) + ": " +
                             s.message);
  }
  const robot::ArmState state = driver.state();
  const Eigen::Vector3d p = state.tool_position_mm;
  std::cout << "  " << corner << ": (" << fixed(p.x(), 2) << ", " << fixed(p.y(), 2) << ", "
            << fixed(p.z(), 2) << ") mm" << std::endl;
  return p;
}

int run_calibrate(const CalibrateArgs& a) {
  // The studio file to update, checked before the arm is touched.
  const bool updating = std::filesystem::exists(a.out);
  nlohmann::json studio;
  if (updating) {
    std::ifstream in(a.out);
    try {
      studio = nlohmann::json::parse(in);
    } catch (const nlohmann::json::parse_error& e) {
      std::cerr << "easel: --out '" << a.out << "': not JSON: " << e.what() << "\n";
      return 2;
    }
    if (!studio.is_object()) {
      std::cerr << "easel: --out '" << a.out << "': not a studio file (not a JSON object)\n";
      return 2;
    }
  } else if (a.brush_tip.empty()) {
    std::cerr << "easel: a new studio file needs --brush-tip-mm X,Y,Z (the brush tip in the "
                 "flange frame, which must also be the pendant's active TCP while calibrating)\n";
    return 2;
  }
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  if (!a.brush_tip.empty()) tip = parse_triple(a.brush_tip, "--brush-tip-mm");

  ConnectedArm arm = connect_arm(a.arm);
  robot::ArmDriver& driver = arm.driver();
  std::cout << "Connected to " << a.arm << ". The corners are read as the TCP position: the "
            << "pendant's active TCP must be the brush tip. Corners are named as seen facing "
            << "the canvas." << std::endl;
  robot::CornerTouches corners;
  corners.top_left_mm = touch(driver, "top-left");
  corners.top_right_mm = touch(driver, "top-right");
  corners.bottom_left_mm = touch(driver, "bottom-left");

  robot::StudioConfig measured;
  robot::CanvasCalibrationReport report;
  try {
    report = robot::calibrate_canvas(corners, {a.min_edge_mm, a.max_skew_deg});
  } catch (const std::invalid_argument& e) {
    std::cerr << "easel: these corners are refused: " << e.what()
              << "; nothing was written. Touch the corners again.\n";
    return 1;
  }
  std::cout << "Canvas: width " << fixed(report.width_mm, 1) << " mm, height "
            << fixed(report.height_mm, 1) << " mm, skew " << fixed(report.skew_deg, 2) << " deg"
            << std::endl;

  robot::set_canvas_from_corners(measured, corners, {a.min_edge_mm, a.max_skew_deg});
  const nlohmann::json fresh = robot::studio_to_json(measured);
  if (!updating) {
    studio = fresh;
    studio.erase("paint_pots_mm");  // nothing measured yet: the user adds them
  }
  studio["canvas"] = fresh["canvas"];
  if (!a.brush_tip.empty()) studio["brush_tip_mm"] = {tip.x(), tip.y(), tip.z()};
  robot::StudioConfig config;
  try {
    config = robot::studio_from_json(studio);
  } catch (const std::invalid_argument& e) {
    std::cerr << "easel: --out '" << a.out << "' would not be a valid studio file: " << e.what()
              << "; nothing was written\n";
    return 1;
  }
  robot::save_studio_file(a.out, config);
  std::cout << (updating ? "Updated the canvas in " : "Wrote ") << a.out << std::endl;
  if (config.layout.paint_pots_mm.empty() || !config.layout.water_mm) {
    std::cout << "Next: add paint_pots_mm (one [x, y, z] rim centre per palette colour) and "
                 "water_mm to it (`easel arm status` shows where the brush tip is)."
              << std::endl;
  }
  return 0;
}

int guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const std::invalid_argument& e) {
    std::cerr << "easel: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "easel: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace

void register_arm(CLI::App& app, int& exit_code) {
  CLI::App* arm = app.add_subcommand("arm", "Look at an arm and measure its studio");
  arm->require_subcommand(1);

  struct StatusArgs {
    std::string arm;
    bool json = false;
  };
  auto status = std::make_shared<StatusArgs>();
  CLI::App* st = arm->add_subcommand(
      "status", "Connect to an arm and print its driver state, safety, tool pose and joints");
  st->add_option("--arm", status->arm,
                 "The arm: ur://host[:dashboard,secondary,rtde], grbl+tcp://host:port, "
                 "grbl:///dev/ttyUSB0[?baud=N], sim or sim:<scene.json>")
      ->required();
  st->add_flag("--json", status->json, "Print one JSON object");
  st->callback([status, &exit_code] {
    exit_code = guarded([&] { return run_status(status->arm, status->json); });
  });

  auto cal = std::make_shared<CalibrateArgs>();
  CLI::App* cc = arm->add_subcommand(
      "calibrate-canvas",
      "Measure the canvas by touching three corners with the brush tip; writes or updates the "
      "studio file that `--arm ur://host?studio=FILE` paints in");
  cc->add_option("--arm", cal->arm, "The arm: ur://host[:dashboard,secondary,rtde]")->required();
  cc->add_option("--out", cal->out, "Studio file to write, or whose canvas to update")->required();
  cc->add_option("--brush-tip-mm", cal->brush_tip,
                 "Brush tip in the flange frame, X,Y,Z mm (required for a new file)");
  cc->add_option("--min-edge-mm", cal->min_edge_mm, "Refuse corners closer than this")
      ->capture_default_str();
  cc->add_option("--max-skew-deg", cal->max_skew_deg,
                 "Refuse corners further than this from square")
      ->capture_default_str();
  cc->callback([cal, &exit_code] { exit_code = guarded([&] { return run_calibrate(*cal); }); });
}

}  // namespace easel::cli
