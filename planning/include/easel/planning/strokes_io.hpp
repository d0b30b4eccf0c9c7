#pragma once
// strokes.json (protocol/schemas/strokes.schema.json) and strokes.svg: the plan in canvas
// millimetres.

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "easel/planning/canvas_mapping.hpp"
#include "easel/planning/logistics.hpp"
#include "easel/planning/palette.hpp"

namespace easel::planning {

inline constexpr const char* kStrokesSchema = "easel.strokes/1";

/// `summary` (may be null) is stored as given (counts, travel before/after ordering, ...).
[[nodiscard]] nlohmann::json strokes_to_json(const PaintSchedule& schedule, const Palette& palette,
                                             const CanvasMapping& mapping,
                                             const nlohmann::json& summary);

struct ParsedStrokes {
  PaintSchedule schedule;  ///< strokes back in image pixels
  Palette palette;
  CanvasMapping mapping;
};

/// Strict: unknown fields, wrong types, or out-of-range indices throw std::invalid_argument naming
/// them.
[[nodiscard]] ParsedStrokes strokes_from_json(const nlohmann::json& j);

/// An SVG in canvas millimetres: one group per colour in painting order, round caps and joins,
/// stroke width = brush diameter. Dabs (one-point strokes) are circles.
[[nodiscard]] std::string strokes_to_svg(const PaintSchedule& schedule, const Palette& palette,
                                         const CanvasMapping& mapping);

}  // namespace easel::planning
