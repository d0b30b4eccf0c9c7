#include "easel/perception/paint_mapping.hpp"

#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "easel/core/json_fields.hpp"
#include "easel/core/json_reader.hpp"

namespace easel::perception {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& reason) {
  throw std::invalid_argument("paint set: " + field + ": " + reason);
}

std::array<double, 3> read_triple(const nlohmann::json& v, const std::string& field,
                                  bool integers) {
  if (!v.is_array() || v.size() != 3)
    fail(field, "must be an array of 3 numbers (got " + core::json_excerpt(v) + ")");
  std::array<double, 3> out{};
  for (std::size_t i = 0; i < 3; ++i) {
    const bool ok = integers ? v[i].is_number_integer() : v[i].is_number();
    if (!ok) {
      fail(field, std::string("must hold ") + (integers ? "integers" : "numbers") + " (got " +
                      core::json_excerpt(v) + ")");
    }
    out[i] = v[i].get<double>();
  }
  return out;
}

Paint parse_paint(const nlohmann::json& j, const std::string& where) {
  core::require_only_fields(j, {"name", "srgb", "lab"}, "paint set: " + where);
  Paint p;
  if (!j.contains("name") || !j["name"].is_string() || j["name"].get<std::string>().empty()) {
    fail(where + ".name", "must be a non-empty string");
  }
  p.name = j["name"].get<std::string>();
  const bool has_srgb = j.contains("srgb");
  const bool has_lab = j.contains("lab");
  if (has_srgb == has_lab) fail(where, "needs exactly one of srgb or lab");
  if (has_srgb) {
    const auto v = read_triple(j["srgb"], where + ".srgb", true);
    for (double c : v) {
      if (c < 0 || c > 255)
        fail(where + ".srgb",
             "values must be in 0..255 (got " + core::json_excerpt(j["srgb"]) + ")");
    }
    p.srgb = {static_cast<std::uint8_t>(v[0]), static_cast<std::uint8_t>(v[1]),
              static_cast<std::uint8_t>(v[2])};
    p.lab = srgb_to_lab(p.srgb);
  } else {
    const auto v = read_triple(j["lab"], where + ".lab", false);
    if (v[0] < 0 || v[0] > 100 || std::abs(v[1]) > 200 || std::abs(v[2]) > 200) {
      fail(where + ".lab",
           "L must be in 0..100 and a, b in -200..200 (got " + core::json_excerpt(j["lab"]) + ")");
    }
    p.lab = {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
    p.srgb = lab_to_srgb(p.lab);
  }
  return p;
}

}  // namespace

PaintSet parse_paint_set(const nlohmann::json& json) {
  if (!json.is_object()) fail("(top level)", "must be an object with a \"paints\" array");
  core::require_only_fields(json, {"name", "paints"}, "paint set");
  PaintSet set;
  if (json.contains("name")) {
    if (!json["name"].is_string()) fail("name", "must be a string");
    set.name = json["name"].get<std::string>();
  }
  if (!json.contains("paints") || !json["paints"].is_array() || json["paints"].empty()) {
    fail("paints", "must be a non-empty array");
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < json["paints"].size(); ++i) {
    const std::string where = "paints[" + std::to_string(i) + "]";
    Paint p = parse_paint(json["paints"][i], where);
    if (!names.insert(p.name).second)
      fail(where + ".name", "duplicate paint name '" + p.name + "'");
    set.paints.push_back(std::move(p));
  }
  return set;
}

PaintSet load_paint_set(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("paint set file '" + path.string() + "' cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json j;
  try {
    j = core::read_json(text.str(), {.max_bytes = 1 << 20, .max_depth = 8});
  } catch (const core::JsonError& e) {
    throw std::invalid_argument("paint set file '" + path.string() +
                                "' is not valid JSON: " + e.what());
  }
  try {
    return parse_paint_set(j);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("'" + path.string() + "': " + e.what());
  }
}

std::vector<PaintMatch> map_palette_to_paints(const std::vector<PaletteEntry>& palette,
                                              const PaintSet& paints) {
  if (paints.paints.empty())
    throw std::invalid_argument("map_palette_to_paints: the paint set is empty");
  std::vector<PaintMatch> out;
  out.reserve(palette.size());
  for (const PaletteEntry& e : palette) {
    PaintMatch best{0, std::numeric_limits<double>::infinity()};
    for (std::size_t i = 0; i < paints.paints.size(); ++i) {
      const double d = delta_e2000(e.lab, paints.paints[i].lab);
      if (d < best.delta_e2000) best = {i, d};
    }
    out.push_back(best);
  }
  return out;
}

}  // namespace easel::perception
