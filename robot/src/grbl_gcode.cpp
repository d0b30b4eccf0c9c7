#include "easel/robot/grbl_gcode.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace easel::robot::grbl {
namespace {

std::string number(double value, int decimals) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument("G-code: a value is not finite");
  }
  char buffer[400];  // DBL_MAX has 309 digits
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  std::string text = buffer;
  if (text.find('.') != std::string::npos) {
    while (text.back() == '0') {
      text.pop_back();
    }
    if (text.back() == '.') {
      text.pop_back();
    }
  }
  return text == "-0" ? "0" : text;
}

std::string fixed3(double value) {
  char buffer[400];
  std::snprintf(buffer, sizeof buffer, "%.3f", value);
  return buffer;
}

class Writer {
 public:
  Writer(const GcodeOptions& options, std::vector<GcodeLine>& out) : options_(options), out_(out) {}

  void line(std::string text, int segment, bool completes = false) {
    if (text.size() > kMaxLineChars) {
      throw std::invalid_argument("G-code for segment " + std::to_string(segment) + ": '" + text +
                                  "' is longer than GRBL's " + std::to_string(kMaxLineChars) +
                                  " characters");
    }
    out_.push_back({std::move(text), segment, completes});
  }

  [[nodiscard]] std::string prefix(const char* motion) const {
    return std::string(options_.machine_coordinates ? "G53" : "") + motion;
  }

  [[nodiscard]] std::string axis(char name, double value) const {
    std::string text(1, name);
    text.append(number(value, options_.decimals));
    return text;
  }

  /// A free-space move: up first when the target is higher, across, then down.
  void rapid(const Eigen::Vector3d& to, std::optional<Eigen::Vector3d>& at, int segment) {
    const std::string xy = axis('X', to.x()) + axis('Y', to.y());
    const std::string z = axis('Z', to.z());
    const bool rise_first = !at || to.z() >= at->z();
    if (rise_first) {
      line(prefix("G0") + z, segment);
    }
    line(prefix("G0") + xy, segment);
    if (!rise_first) {
      line(prefix("G0") + z, segment);
    }
    at = to;
  }

  void feed_move(const Waypoint& w, std::optional<Eigen::Vector3d>& at, int segment) {
    std::string text = prefix("G1") + axis('X', w.position_mm.x()) + axis('Y', w.position_mm.y()) +
                       axis('Z', w.position_mm.z());
    const double feed = std::round(w.speed_mm_s * 60.0 * 10.0) / 10.0;
    if (!feed_ || *feed_ != feed) {
      text.append("F").append(number(feed, 1));
      feed_ = feed;
    }
    line(std::move(text), segment);
    at = w.position_mm;
  }

  void dwell(double seconds, int segment, bool completes) {
    line("G4P" + number(seconds, 3), segment, completes);
  }

 private:
  const GcodeOptions& options_;
  std::vector<GcodeLine>& out_;
  std::optional<double> feed_;  ///< the modal feed rate set so far
};

}  // namespace

void validate(const GcodeOptions& options) {
  if (options.decimals < 0 || options.decimals > 4) {
    throw std::invalid_argument("GcodeOptions.decimals must be in 0..4");
  }
  if (!(options.sync_dwell_s >= 0.001) || options.sync_dwell_s > 1.0) {
    throw std::invalid_argument("GcodeOptions.sync_dwell_s must be in [0.001, 1] s");
  }
}

std::vector<GcodeLine> plan_gcode(const ExecutionPlan& plan, const GcodeOptions& options,
                                  std::size_t first_segment,
                                  const std::optional<Eigen::Vector3d>& start) {
  validate(options);
  std::vector<GcodeLine> out;
  Writer writer(options, out);
  writer.line("G21G90G94", -1);
  std::optional<Eigen::Vector3d> at = start;
  bool first_move = true;
  for (std::size_t s = first_segment; s < plan.segments.size(); ++s) {
    const int segment = static_cast<int>(s);
    const auto& waypoints = plan.segments[s].waypoints;
    for (std::size_t i = 0; i < waypoints.size(); ++i) {
      const Waypoint& w = waypoints[i];
      // The first move of a program comes from wherever the tool is: a rapid, as on the UR.
      if (w.joint_move || first_move) {
        writer.rapid(w.position_mm, at, segment);
      } else {
        writer.feed_move(w, at, segment);
      }
      first_move = false;
      const bool last = i + 1 == waypoints.size();
      if (w.dwell_s > 0.0) {
        writer.dwell(w.dwell_s, segment, last);
      }
    }
    if (waypoints.empty() || !(waypoints.back().dwell_s > 0.0)) {
      writer.dwell(options.sync_dwell_s, segment, true);
    }
  }
  return out;
}

TravelLimits travel_limits(const Settings& settings, bool positive_space) {
  TravelLimits limits;
  for (int axis = 0; axis < 3; ++axis) {
    const int number = setting::max_travel_x + axis;
    const auto travel = settings.get(number);
    if (!travel || !(*travel > 0.0)) {
      throw std::invalid_argument(
          "GRBL setting $" + std::to_string(number) + " (maximum travel) is " +
          (travel ? std::to_string(*travel) : std::string("missing")) + ": it must be > 0 mm");
    }
    limits.min_mm[axis] = positive_space ? 0.0 : -*travel;
    limits.max_mm[axis] = positive_space ? *travel : 0.0;
  }
  return limits;
}

std::string check_travel(const ExecutionPlan& plan, const TravelLimits& limits) {
  constexpr double kTolerance = 1e-6;
  static constexpr char kAxes[] = {'X', 'Y', 'Z'};
  for (std::size_t s = 0; s < plan.segments.size(); ++s) {
    const auto& waypoints = plan.segments[s].waypoints;
    for (std::size_t i = 0; i < waypoints.size(); ++i) {
      const Eigen::Vector3d& p = waypoints[i].position_mm;
      for (int a = 0; a < 3; ++a) {
        if (p[a] >= limits.min_mm[a] - kTolerance && p[a] <= limits.max_mm[a] + kTolerance) {
          continue;
        }
        return "segment " + std::to_string(s) + " waypoint " + std::to_string(i) + " (" +
               planning::to_string(waypoints[i].kind) + ") goes to " + kAxes[a] + "=" +
               fixed3(p[a]) + " mm, outside the machine's " + kAxes[a] + " travel [" +
               fixed3(limits.min_mm[a]) + ", " + fixed3(limits.max_mm[a]) + "] ($" +
               std::to_string(setting::max_travel_x + a) + ")";
      }
    }
  }
  return {};
}

}  // namespace easel::robot::grbl
