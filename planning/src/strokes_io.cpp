#include "easel/planning/strokes_io.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "easel/core/json_fields.hpp"
#include "easel/planning/ordering.hpp"

namespace easel::planning {
namespace {

double round3(double v) {
  return std::round(v * 1000.0) / 1000.0;
}

const char* kind_name(StrokeKind k) {
  return k == StrokeKind::outline ? "outline" : "fill";
}

std::string hex(const cv::Vec3b& rgb) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", rgb[0], rgb[1], rgb[2]);
  return buf;
}

}  // namespace

nlohmann::json strokes_to_json(const PaintSchedule& schedule, const Palette& palette,
                               const CanvasMapping& mapping, const nlohmann::json& summary) {
  nlohmann::json j;
  j["schema"] = kStrokesSchema;
  j["canvas"] = {{"width_mm", mapping.canvas_width_mm}, {"height_mm", mapping.canvas_height_mm}};
  j["mapping"] = {{"image_width_px", mapping.image_size.width},
                  {"image_height_px", mapping.image_size.height},
                  {"mm_per_px", mapping.mm_per_px},
                  {"offset_mm", {mapping.offset_mm.x, mapping.offset_mm.y}}};
  nlohmann::json colours = nlohmann::json::array();
  for (const auto& c : palette) {
    colours.push_back(
        {{"srgb", {c.srgb[0], c.srgb[1], c.srgb[2]}}, {"lab", {c.lab.L, c.lab.a, c.lab.b}}});
  }
  j["palette"] = colours;
  nlohmann::json strokes = nlohmann::json::array();
  for (const auto& s : schedule.strokes) {
    nlohmann::json pts = nlohmann::json::array();
    for (const auto& p : s.points) {
      const cv::Point2d mm = mapping.to_canvas(p);
      pts.push_back({round3(mm.x), round3(mm.y)});
    }
    strokes.push_back({{"colour", s.colour},
                       {"radius_mm", mapping.to_mm(s.radius_px)},
                       {"kind", kind_name(s.kind)},
                       {"round", s.round},
                       {"points_mm", pts}});
  }
  j["strokes"] = strokes;
  nlohmann::json events = nlohmann::json::array();
  for (const auto& e : schedule.events) {
    events.push_back({{"kind", e.kind == PaintEventKind::dip ? "dip" : "wash"},
                      {"before_stroke", e.before_stroke},
                      {"colour", e.colour}});
  }
  j["events"] = events;
  j["summary"] = summary.is_null() ? nlohmann::json::object() : summary;
  return j;
}

ParsedStrokes strokes_from_json(const nlohmann::json& j) {
  const std::string top = "strokes.json";
  core::require_only_fields(
      j, {"schema", "canvas", "mapping", "palette", "strokes", "events", "summary"}, top);
  if (core::field<std::string>(j, "schema", top) != kStrokesSchema) {
    throw std::invalid_argument(top + ": 'schema' must be \"" + std::string(kStrokesSchema) + "\"");
  }
  ParsedStrokes out;
  if (!j.contains("canvas")) throw std::invalid_argument(top + ": missing field 'canvas'");
  const auto& canvas = j.at("canvas");
  core::require_only_fields(canvas, {"width_mm", "height_mm"}, top + ": canvas");
  out.mapping.canvas_width_mm = core::field<double>(canvas, "width_mm", top + ": canvas");
  out.mapping.canvas_height_mm = core::field<double>(canvas, "height_mm", top + ": canvas");
  if (!j.contains("mapping")) throw std::invalid_argument(top + ": missing field 'mapping'");
  const auto& m = j.at("mapping");
  const std::string mw = top + ": mapping";
  core::require_only_fields(m, {"image_width_px", "image_height_px", "mm_per_px", "offset_mm"}, mw);
  out.mapping.image_size = {core::field<int>(m, "image_width_px", mw),
                            core::field<int>(m, "image_height_px", mw)};
  out.mapping.mm_per_px = core::field<double>(m, "mm_per_px", mw);
  const auto off = core::field<std::vector<double>>(m, "offset_mm", mw);
  if (off.size() != 2) throw std::invalid_argument(mw + ": 'offset_mm' must be [x, y]");
  out.mapping.offset_mm = {off[0], off[1]};
  try {
    validate(out.mapping);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(top + ": " + e.what());
  }
  if (!j.contains("palette")) throw std::invalid_argument(top + ": missing field 'palette'");
  out.palette = palette_from_json(nlohmann::json{{"colours", j.at("palette")}});
  const int colours = static_cast<int>(out.palette.size());

  if (!j.contains("strokes") || !j.at("strokes").is_array()) {
    throw std::invalid_argument(top + ": 'strokes' must be an array");
  }
  const auto& strokes = j.at("strokes");
  for (std::size_t i = 0; i < strokes.size(); ++i) {
    const std::string w = top + ": strokes[" + std::to_string(i) + "]";
    core::require_only_fields(strokes[i], {"colour", "radius_mm", "kind", "round", "points_mm"}, w);
    Stroke s;
    s.colour = core::field<int>(strokes[i], "colour", w);
    if (s.colour < 0 || s.colour >= colours) {
      throw std::invalid_argument(w + ": 'colour' is not a palette index");
    }
    const double r_mm = core::field<double>(strokes[i], "radius_mm", w);
    if (!(r_mm > 0.0)) throw std::invalid_argument(w + ": 'radius_mm' must be positive");
    s.radius_px = out.mapping.to_px(r_mm);
    const auto kind = core::field<std::string>(strokes[i], "kind", w);
    if (kind != "fill" && kind != "outline") {
      throw std::invalid_argument(w + ": 'kind' must be \"fill\" or \"outline\"");
    }
    s.kind = kind == "outline" ? StrokeKind::outline : StrokeKind::fill;
    s.round = core::field<int>(strokes[i], "round", w);
    if (!strokes[i].contains("points_mm"))
      throw std::invalid_argument(w + ": missing field 'points_mm'");
    const auto& pts = strokes[i].at("points_mm");
    if (!pts.is_array() || pts.empty()) {
      throw std::invalid_argument(w + ": 'points_mm' must be a non-empty array");
    }
    for (const auto& p : pts) {
      if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) {
        throw std::invalid_argument(w + ": 'points_mm' entries must be [x, y]");
      }
      s.points.push_back(out.mapping.to_image({p[0].get<double>(), p[1].get<double>()}));
    }
    out.schedule.strokes.push_back(std::move(s));
  }
  if (!j.contains("events") || !j.at("events").is_array()) {
    throw std::invalid_argument(top + ": 'events' must be an array");
  }
  const auto& events = j.at("events");
  int last = 0;
  for (std::size_t i = 0; i < events.size(); ++i) {
    const std::string w = top + ": events[" + std::to_string(i) + "]";
    core::require_only_fields(events[i], {"kind", "before_stroke", "colour"}, w);
    PaintEvent e;
    const auto kind = core::field<std::string>(events[i], "kind", w);
    if (kind != "dip" && kind != "wash")
      throw std::invalid_argument(w + ": 'kind' must be dip or wash");
    e.kind = kind == "dip" ? PaintEventKind::dip : PaintEventKind::wash;
    e.before_stroke = core::field<int>(events[i], "before_stroke", w);
    if (e.before_stroke < last || e.before_stroke > static_cast<int>(strokes.size())) {
      throw std::invalid_argument(w + ": 'before_stroke' out of range or out of order");
    }
    last = e.before_stroke;
    e.colour = core::field<int>(events[i], "colour", w);
    if (e.colour < 0 || e.colour >= colours) {
      throw std::invalid_argument(w + ": 'colour' is not a palette index");
    }
    (e.kind == PaintEventKind::dip ? out.schedule.dips : out.schedule.washes) += 1;
    out.schedule.events.push_back(e);
  }
  for (const auto& s : out.schedule.strokes) {
    out.schedule.paint_length_mm += out.mapping.to_mm(path_length(s.points));
  }
  out.schedule.travel_mm = out.mapping.to_mm(travel_length_px(out.schedule.strokes));
  return out;
}

std::string strokes_to_svg(const PaintSchedule& schedule, const Palette& palette,
                           const CanvasMapping& mapping) {
  std::ostringstream o;
  o.precision(6);
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:inkscape="
       "\"http://www.inkscape.org/namespaces/inkscape\" width=\""
    << mapping.canvas_width_mm << "mm\" height=\"" << mapping.canvas_height_mm
    << "mm\" viewBox=\"0 0 " << mapping.canvas_width_mm << ' ' << mapping.canvas_height_mm
    << "\">\n";
  // Groups in painting order: a colour appears once, where its first stroke is painted.
  std::vector<int> order;
  for (const auto& s : schedule.strokes) {
    if (std::find(order.begin(), order.end(), s.colour) == order.end()) order.push_back(s.colour);
  }
  for (const int c : order) {
    const std::string colour = hex(palette.at(static_cast<std::size_t>(c)).srgb);
    o << "  <g id=\"colour-" << c << "\" inkscape:groupmode=\"layer\" inkscape:label=\"colour " << c
      << ' ' << colour << "\" fill=\"none\" stroke=\"" << colour
      << "\" stroke-linecap=\"round\" stroke-linejoin=\"round\">\n";
    for (const auto& s : schedule.strokes) {
      if (s.colour != c) continue;
      const double width = 2.0 * mapping.to_mm(s.radius_px);
      if (s.points.size() == 1) {
        const cv::Point2d p = mapping.to_canvas(s.points.front());
        o << "    <circle cx=\"" << round3(p.x) << "\" cy=\"" << round3(p.y) << "\" r=\""
          << width / 2 << "\" fill=\"" << colour << "\" stroke=\"none\"/>\n";
        continue;
      }
      o << "    <polyline stroke-width=\"" << width << "\" points=\"";
      for (std::size_t i = 0; i < s.points.size(); ++i) {
        const cv::Point2d p = mapping.to_canvas(s.points[i]);
        o << (i ? " " : "") << round3(p.x) << ',' << round3(p.y);
      }
      o << "\"/>\n";
    }
    o << "  </g>\n";
  }
  o << "</svg>\n";
  return o.str();
}

}  // namespace easel::planning
