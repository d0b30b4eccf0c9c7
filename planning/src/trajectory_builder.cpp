#include "easel/planning/trajectory_builder.hpp"

#include <algorithm>
#include <stdexcept>

namespace easel::planning {

void validate(const ToolPathOptions& o) {
  if (!(o.approach_height_mm > o.contact_z_mm)) {
    throw std::invalid_argument("tool path: approach_height_mm must be above contact_z_mm");
  }
  if (!(o.travel_height_mm >= o.approach_height_mm)) {
    throw std::invalid_argument("tool path: travel_height_mm must be >= approach_height_mm");
  }
  if (!(o.hop_height_mm >= o.approach_height_mm && o.hop_height_mm <= o.travel_height_mm)) {
    throw std::invalid_argument(
        "tool path: hop_height_mm must be between approach_height_mm and travel_height_mm");
  }
  if (!(o.travel_speed_mm_s > 0.0) || !(o.approach_speed_mm_s > 0.0) ||
      !(o.paint_speed_mm_s > 0.0)) {
    throw std::invalid_argument("tool path: speeds must be positive");
  }
}

namespace {

// Up from the canvas to the hover height, then to `height` (once when they are the same).
std::vector<ToolPoint> lift(cv::Point2d at, double hover, double height) {
  std::vector<ToolPoint> points{{at.x, at.y, hover}};
  if (height > hover) {
    points.push_back({at.x, at.y, height});
  }
  return points;
}

}  // namespace

Trajectory build_trajectory(const PaintSchedule& schedule, const CanvasMapping& mapping,
                            const ToolPathOptions& o) {
  validate(o);
  validate(mapping);
  Trajectory t;
  t.canvas_width_mm = mapping.canvas_width_mm;
  t.canvas_height_mm = mapping.canvas_height_mm;
  double largest = 0.0;
  for (const auto& s : schedule.strokes) {
    largest = std::max(largest, mapping.to_mm(s.radius_px));
  }
  t.brush_radius_mm = largest > 0.0 ? largest : mapping.mm_per_px;

  std::size_t e = 0;
  bool have_position = false;
  ToolPoint position;
  for (std::size_t i = 0; i < schedule.strokes.size(); ++i) {
    const auto& s = schedule.strokes[i];
    const int index = static_cast<int>(i);
    while (e < schedule.events.size() && schedule.events[e].before_stroke <= index) {
      const auto& ev = schedule.events[e++];
      Motion m;
      m.kind = ev.kind == PaintEventKind::dip ? MotionKind::dip : MotionKind::wash;
      m.colour = ev.colour;
      m.speed_mm_s = o.approach_speed_mm_s;
      t.motions.push_back(m);
      have_position = false;  // the driver went to the pots; the next travel starts from there
    }
    const cv::Point2d first = mapping.to_canvas(s.points.front());
    const cv::Point2d last = mapping.to_canvas(s.points.back());
    // A hop when the brush is still over the canvas; from the pots it comes at the safe height.
    const double arrive = have_position ? position.z_mm : o.travel_height_mm;
    Motion travel{MotionKind::travel, {}, o.travel_speed_mm_s, index, s.colour};
    if (have_position) {
      travel.points.push_back(position);
    }
    travel.points.push_back({first.x, first.y, arrive});
    t.motions.push_back(travel);
    t.motions.push_back(
        {MotionKind::approach,
         {{first.x, first.y, o.approach_height_mm}, {first.x, first.y, o.contact_z_mm}},
         o.approach_speed_mm_s,
         index,
         s.colour});
    Motion paint{MotionKind::paint,         {}, o.paint_speed_mm_s, index, s.colour,
                 mapping.to_mm(s.radius_px)};
    for (const auto& p : s.points) {
      const cv::Point2d mm = mapping.to_canvas(p);
      paint.points.push_back({mm.x, mm.y, o.contact_z_mm});
    }
    t.motions.push_back(paint);
    const bool last_of_load =
        i + 1 == schedule.strokes.size() ||
        (e < schedule.events.size() && schedule.events[e].before_stroke <= index + 1);
    const double leave = last_of_load ? o.travel_height_mm : o.hop_height_mm;
    t.motions.push_back({MotionKind::retract, lift(last, o.approach_height_mm, leave),
                         o.approach_speed_mm_s, index, s.colour});
    position = {last.x, last.y, leave};
    have_position = true;
  }
  return t;
}

}  // namespace easel::planning
