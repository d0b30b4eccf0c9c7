#pragma once
// The order in which strokes are painted: colours one after another (light to dark by default, so
// dark paint covers light mistakes and the palette stays cleaner), and within a colour an order
// that cuts the brush's travel between strokes (nearest neighbour, then 2-opt; a stroke may be
// painted backwards).

#include <string>
#include <vector>

#include "easel/planning/palette.hpp"
#include "easel/planning/stroke.hpp"

namespace easel::planning {

enum class ColourOrder { light_to_dark, dark_to_light, palette };

/// "light_to_dark", "dark_to_light", "palette"; throws std::invalid_argument for anything else.
[[nodiscard]] ColourOrder colour_order_from_string(const std::string& name);
[[nodiscard]] std::string to_string(ColourOrder order);

/// Palette indices in painting order (by Lab lightness L for the light/dark orders).
[[nodiscard]] std::vector<int> colour_sequence(const Palette& palette, ColourOrder order);

struct OrderingOptions {
  ColourOrder colours = ColourOrder::light_to_dark;
  bool optimise_travel =
      true;  ///< false keeps the planner's order within a colour (for comparison)
  int max_two_opt_passes = 20;  ///< 2-opt stops earlier when a pass improves nothing
};

/// Groups strokes by colour in the colour sequence, and orders each group. Throws
/// std::invalid_argument when a stroke's colour is not in the palette.
[[nodiscard]] std::vector<Stroke> order_strokes(std::vector<Stroke> strokes, const Palette& palette,
                                                const OrderingOptions& options = {});

/// Pen-up travel in pixels: the distances from each stroke's end to the next one's start.
[[nodiscard]] double travel_length_px(const std::vector<Stroke>& strokes);

}  // namespace easel::planning
