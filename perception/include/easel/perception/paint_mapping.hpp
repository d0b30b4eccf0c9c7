#pragma once
// Mapping a reduced palette onto the paints the user actually has. Each palette colour gets the
// paint closest to it in CIEDE2000, with that distance as its residual, so the planner paints with
// real paints and the user sees how far each one is from what the image asked for.
//
// Paint-set JSON (strict: unknown fields, wrong types, duplicates and out-of-range values are
// errors):
//   {"name": "studio acrylics",                          // optional
//    "paints": [{"name": "cadmium red", "srgb": [227, 0, 34]},
//               {"name": "titanium white", "lab": [96.0, -0.3, 2.1]}]}
// Every paint has a unique non-empty name and exactly one of "srgb" (0..255 integers, R G B) or
// "lab" (true-scale CIELAB, L in 0..100).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "easel/perception/colour_reduction.hpp"
#include "easel/perception/colour_space.hpp"

namespace easel::perception {

struct Paint {
  std::string name;
  Lab lab;
  cv::Vec3b srgb;  ///< R, G, B (from "lab" by conversion and clipping)
};

struct PaintSet {
  std::string name;
  std::vector<Paint> paints;
};

/// Throws std::invalid_argument naming the offending field, e.g. "paint set: paints[2].rgb: unknown
/// field".
[[nodiscard]] PaintSet parse_paint_set(const nlohmann::json& json);
/// Reads and parses a paint-set file; errors name the file.
[[nodiscard]] PaintSet load_paint_set(const std::filesystem::path& path);

struct PaintMatch {
  std::size_t paint = 0;     ///< index into PaintSet::paints
  double delta_e2000 = 0.0;  ///< residual between the palette colour and the paint
};

/// The nearest paint (CIEDE2000) of every palette entry, in palette order. Throws when the set is
/// empty.
[[nodiscard]] std::vector<PaintMatch> map_palette_to_paints(
    const std::vector<PaletteEntry>& palette, const PaintSet& paints);

}  // namespace easel::perception
