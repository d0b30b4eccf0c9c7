#include "easel/planning/logistics.hpp"

#include <stdexcept>

#include "easel/planning/ordering.hpp"

namespace easel::planning {

double paint_use_mm(const Stroke& stroke, const CanvasMapping& mapping) {
  return mapping.to_mm(path_length(stroke.points) + 2.0 * stroke.radius_px);
}

PaintSchedule schedule_paint(std::vector<Stroke> ordered, const CanvasMapping& mapping,
                             const PaintLogisticsOptions& options) {
  validate(mapping);
  if (!(options.dip_interval_mm > 0.0)) {
    throw std::invalid_argument("logistics: dip_interval_mm must be positive");
  }
  PaintSchedule out;
  int colour = -1;
  double since_dip_mm = 0.0;
  for (std::size_t i = 0; i < ordered.size(); ++i) {
    const Stroke& s = ordered[i];
    const double use_mm = paint_use_mm(s, mapping);
    const int index = static_cast<int>(i);
    if (s.colour != colour) {
      if (colour >= 0 && options.wash_between_colours) {
        out.events.push_back({PaintEventKind::wash, index, colour});
        ++out.washes;
      }
      out.events.push_back({PaintEventKind::dip, index, s.colour});
      ++out.dips;
      colour = s.colour;
      since_dip_mm = 0.0;
    } else if (since_dip_mm + use_mm > options.dip_interval_mm) {
      // Re-inking the same colour needs no wash.
      out.events.push_back({PaintEventKind::dip, index, s.colour});
      ++out.dips;
      since_dip_mm = 0.0;
    }
    since_dip_mm += use_mm;
    out.paint_length_mm += mapping.to_mm(path_length(s.points));
  }
  out.travel_mm = mapping.to_mm(travel_length_px(ordered));
  out.strokes = std::move(ordered);
  return out;
}

}  // namespace easel::planning
