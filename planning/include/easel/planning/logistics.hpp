#pragma once
// Paint logistics around the ordered strokes: load the brush (dip) before the first stroke of a
// colour and whenever the next stroke would take the paint since the last dip beyond L mm; wash
// before changing colour. A dip never falls inside a stroke, so no stroke may be longer than L.

#include <vector>

#include "easel/planning/canvas_mapping.hpp"
#include "easel/planning/stroke.hpp"

namespace easel::planning {

/// Paint a stroke uses up, in mm of "paint path": its length plus one footprint diameter for
/// touching down. The canvas model (Canvas::paint_stroke) uses paint by the same rule, so a dip
/// every L mm of it keeps the load the model expects.
[[nodiscard]] double paint_use_mm(const Stroke& stroke, const CanvasMapping& mapping);

struct PaintLogisticsOptions {
  double dip_interval_mm = 150.0;  ///< L: paint use (paint_use_mm) between dips
  bool wash_between_colours = true;
};

enum class PaintEventKind { dip, wash };

struct PaintEvent {
  PaintEventKind kind = PaintEventKind::dip;
  int before_stroke = 0;  ///< index into PaintSchedule::strokes
  int colour = -1;        ///< the colour dipped, or the colour washed out
};

struct PaintSchedule {
  std::vector<Stroke> strokes;  ///< in painting order
  std::vector<PaintEvent>
      events;  ///< sorted by before_stroke, washes before dips at the same stroke
  int dips = 0;
  int washes = 0;
  double paint_length_mm = 0;  ///< brush-down path (without the touch-down allowance)
  double travel_mm = 0;  ///< pen-up path between strokes on the canvas (dip/wash trips excluded)
};

/// Throws std::invalid_argument naming the field for a non-positive L.
[[nodiscard]] PaintSchedule schedule_paint(std::vector<Stroke> ordered,
                                           const CanvasMapping& mapping,
                                           const PaintLogisticsOptions& options = {});

}  // namespace easel::planning
