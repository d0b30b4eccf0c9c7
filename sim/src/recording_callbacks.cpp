// recorder_callbacks: a SessionRecorder fed by Studio::execute.
#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "easel/sim/recording.hpp"

namespace easel::sim {
namespace {

// What the callbacks remember between calls: the footprints seen during the current motion.
struct Tracker {
  int motion = -1;
  double footprint_sum_mm = 0.0;
  int footprint_count = 0;
};

}  // namespace

ExecutionCallbacks recorder_callbacks(SessionRecorder& recorder,
                                      const planning::Trajectory& trajectory,
                                      std::vector<Eigen::Vector3d> palette,
                                      ExecutionCallbacks next) {
  if (palette.empty()) {
    for (const PaintPot& pot : recorder.scene().paint_pots) {
      if (pot.colour >= static_cast<int>(palette.size()))
        palette.resize(static_cast<std::size_t>(pot.colour) + 1, Eigen::Vector3d(0.5, 0.5, 0.5));
      palette[static_cast<std::size_t>(pot.colour)] = pot.rgb;
    }
  }
  for (std::size_t i = 0; i < palette.size(); ++i) {
    if (!palette[i].allFinite() || palette[i].minCoeff() < 0.0 || palette[i].maxCoeff() > 1.0) {
      throw std::invalid_argument("recorder_callbacks: palette[" + std::to_string(i) +
                                  "] must lie in [0, 1]");
    }
  }
  auto tracker = std::make_shared<Tracker>();
  ExecutionCallbacks cb;
  cb.on_state = [&recorder, tracker, next_state = next.on_state](const StudioState& s) {
    recorder.add_state(s.time_s, s.joints);
    if (s.motion != tracker->motion) *tracker = Tracker{s.motion, 0.0, 0};
    if (s.footprint_radius_mm > 0.0) {
      tracker->footprint_sum_mm += s.footprint_radius_mm;
      ++tracker->footprint_count;
    }
    if (next_state) next_state(s);
  };
  cb.on_motion_done = [&recorder, &trajectory, tracker, palette = std::move(palette),
                       next_done = next.on_motion_done](int motion, const MotionTrace& trace) {
    // The studio's rule for an executed stroke (ExecutionReport::strokes_executed).
    const bool executed = trace.kind == planning::MotionKind::paint && trace.completed &&
                          trace.contact_fraction >= 0.5 && !trace.contact_path.empty();
    if (executed && motion >= 0 && motion < static_cast<int>(trajectory.motions.size())) {
      const planning::Motion& m = trajectory.motions[static_cast<std::size_t>(motion)];
      double radius_mm = m.radius_mm > 0.0 ? m.radius_mm : trajectory.brush_radius_mm;
      if (tracker->motion == motion && tracker->footprint_count > 0)
        radius_mm = tracker->footprint_sum_mm / tracker->footprint_count;
      if (radius_mm <= 0.0) radius_mm = 1.0;
      const Eigen::Vector3d rgb = m.colour >= 0 && m.colour < static_cast<int>(palette.size())
                                      ? palette[static_cast<std::size_t>(m.colour)]
                                      : Eigen::Vector3d(0.5, 0.5, 0.5);
      RecordedStroke stroke;
      stroke.time_s = recorder.last_state_time_s();
      stroke.path_mm = trace.contact_path;
      stroke.width_mm = 2.0 * radius_mm;
      stroke.rgb = rgb;
      stroke.planned_stroke = trace.stroke;
      // The measured footprint at every contact point, where the studio gave one for each.
      const bool measured =
          trace.contact_radius_mm.size() == trace.contact_path.size() &&
          std::all_of(trace.contact_radius_mm.begin(), trace.contact_radius_mm.end(),
                      [](double r) { return std::isfinite(r) && r > 0.0; });
      if (measured) stroke.radius_mm = trace.contact_radius_mm;
      recorder.add_stroke(std::move(stroke));
    }
    if (next_done) next_done(motion, trace);
  };
  return cb;
}

}  // namespace easel::sim
