// CIFS orchestration: checks the inputs, runs the outer iterations (local growing, then global
// growing, then re-estimation of the colour models), and finishes according to the mode.

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "easel/perception/colour_space.hpp"
#include "easel/perception/segmentation.hpp"
#include "segmentation/mixing_band.hpp"
#include "segmentation/workspace.hpp"

namespace easel::perception {
namespace {

std::string type_name(const cv::Mat& m) {
  return std::to_string(m.channels()) + "-channel " +
         (m.depth() == CV_8U    ? "8-bit unsigned"
          : m.depth() == CV_16U ? "16-bit unsigned"
          : m.depth() == CV_32F ? "32-bit float"
                                : "depth " + std::to_string(m.depth()));
}

void require(bool ok, const std::string& field, const std::string& expectation) {
  if (!ok) throw std::invalid_argument("segment: options." + field + " must be " + expectation);
}

void validate_inputs(const cv::Mat& image, const cv::Mat& trimap) {
  if (image.empty()) throw std::invalid_argument("segment: image is empty");
  if (image.type() != CV_8UC3) {
    throw std::invalid_argument("segment: image must be 8-bit 3-channel BGR (CV_8UC3), got " +
                                type_name(image));
  }
  if (trimap.empty()) throw std::invalid_argument("segment: trimap is empty");
  if (trimap.type() != CV_8UC1) {
    throw std::invalid_argument("segment: trimap must be 8-bit single-channel (CV_8UC1), got " +
                                type_name(trimap));
  }
  if (trimap.size() != image.size()) {
    throw std::invalid_argument("segment: trimap is " + std::to_string(trimap.cols) + "x" +
                                std::to_string(trimap.rows) + " but image is " +
                                std::to_string(image.cols) + "x" + std::to_string(image.rows));
  }
  int fg = 0, bg = 0;
  for (int y = 0; y < trimap.rows; ++y) {
    const auto* row = trimap.ptr<std::uint8_t>(y);
    for (int x = 0; x < trimap.cols; ++x) {
      const std::uint8_t v = row[x];
      if (v == kTrimapForeground) {
        ++fg;
      } else if (v == kTrimapBackground) {
        ++bg;
      } else if (v != kTrimapUnknown) {
        throw std::invalid_argument("segment: trimap value " + std::to_string(v) + " at (" +
                                    std::to_string(x) + ", " + std::to_string(y) +
                                    ") is not 0 (background), 128 (unknown) or 255 (foreground)");
      }
    }
  }
  if (fg == 0) throw std::invalid_argument("segment: trimap has no sure-foreground (255) pixel");
  if (bg == 0) throw std::invalid_argument("segment: trimap has no sure-background (0) pixel");
}

}  // namespace

void validate_options(const SegmentationOptions& o) {
  require(o.edge_sigma >= 0 && o.edge_sigma <= 10, "edge_sigma", "in [0, 10]");
  require(o.edge_gate > 0, "edge_gate", "positive");
  require(o.edge_gate_growth >= 1, "edge_gate_growth", "at least 1");
  require(o.local_threshold > 0 && o.local_threshold <= 1000, "local_threshold", "in (0, 1000]");
  require(o.local_threshold_growth >= 1 && o.local_threshold_growth <= 10, "local_threshold_growth",
          "in [1, 10]");
  require(o.ambiguity_ratio > 0 && o.ambiguity_ratio <= 1, "ambiguity_ratio", "in (0, 1]");
  require(o.histogram_bins >= 2 && o.histogram_bins <= 64, "histogram_bins", "in [2, 64]");
  require(o.histogram_smoothing >= 0 && o.histogram_smoothing <= 8, "histogram_smoothing",
          "in [0, 8]");
  require(o.global_threshold >= 0, "global_threshold", "non-negative");
  require(o.global_veto > 0, "global_veto", "positive");
  require(o.reference_blend > 0 && o.reference_blend <= 1, "reference_blend", "in (0, 1]");
  require(o.model_radius >= 0, "model_radius", "non-negative");
  require(o.max_iterations >= 1 && o.max_iterations <= 100, "max_iterations", "in [1, 100]");
  require(o.stop_fraction >= 0 && o.stop_fraction < 1, "stop_fraction", "in [0, 1)");
  require(o.final_edge_weight >= 0 && o.final_edge_weight <= 1000, "final_edge_weight",
          "in [0, 1000]");
  require(o.final_global_weight >= 0 && o.final_global_weight <= 1000, "final_global_weight",
          "in [0, 1000]");
  require(o.smoothing_radius >= 0 && o.smoothing_radius <= 20, "smoothing_radius", "in [0, 20]");
  require(o.hole_fill_fraction >= 0 && o.hole_fill_fraction <= 1, "hole_fill_fraction",
          "in [0, 1]");
  require(o.cut_border_fraction >= 0 && o.cut_border_fraction <= 1, "cut_border_fraction",
          "in [0, 1]");
  require(o.matting_band_dilation >= 0 && o.matting_band_dilation <= 50, "matting_band_dilation",
          "in [0, 50]");
  require(o.matting_mixing_ratio > 0 && o.matting_mixing_ratio <= 1, "matting_mixing_ratio",
          "in (0, 1]");
  require(o.matting_mixing_min_distance >= 0 && o.matting_mixing_min_distance <= 442,
          "matting_mixing_min_distance", "in [0, 442]");
  require(o.matting_probe_radius >= 1 && o.matting_probe_radius <= 30, "matting_probe_radius",
          "in [1, 30]");
  // The samples lie beyond the probe radius from the cut and within the search radius of the
  // tested pixel: with no room between the two nothing can be tested.
  require(o.matting_band != MattingBand::mixing ||
              o.matting_probe_radius + 2 <= o.matting_search_radius,
          "matting_probe_radius", "at least 2 below matting_search_radius with the mixing band");
  require(o.matting_samples >= 1 && o.matting_samples <= 64, "matting_samples", "in [1, 64]");
  require(o.matting_search_radius >= 1 && o.matting_search_radius <= 100, "matting_search_radius",
          "in [1, 100]");
  require(o.matting_refine_radius >= 0 && o.matting_refine_radius <= 20, "matting_refine_radius",
          "in [0, 20]");
  require(o.matting_refine_eps > 0 && o.matting_refine_eps <= 1, "matting_refine_eps", "in (0, 1]");
}

namespace {

cv::Mat as_mat(const std::vector<std::uint8_t>& v, int rows, int cols) {
  cv::Mat m(rows, cols, CV_8UC1);
  std::copy(v.begin(), v.end(), m.data);
  return m;
}

// Pixels within `radius` of the unknown region: the colour models should describe what the band is
// likely to contain, not the far corners of the image.
std::vector<int> model_pixels(const cifs::Workspace& ws, double radius) {
  if (radius <= 0 || ws.unknown_pixels.empty()) return {};
  // Only the unknown pixels' bounding box widened by the radius can be that close, and the
  // chamfer distance inside that rectangle is the same as in the whole image (a shortest mask path
  // between two of its points stays inside it).
  int x0 = ws.cols, y0 = ws.rows, x1 = -1, y1 = -1;
  for (const int p : ws.unknown_pixels) {
    const int y = p / ws.cols;
    const int x = p - y * ws.cols;
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  }
  // The 3×3 chamfer metric weighs a straight step 0.955, so a pixel r / 0.955 px away along an axis
  // is still within r.
  const int margin =
      static_cast<int>(std::min(std::ceil(radius / 0.955), 1.0 * (ws.rows + ws.cols))) + 1;
  const cv::Rect roi =
      cv::Rect(cv::Point(x0 - margin, y0 - margin), cv::Point(x1 + margin + 1, y1 + margin + 1)) &
      cv::Rect(0, 0, ws.cols, ws.rows);
  cv::Mat not_unknown(roi.size(), CV_8UC1);
  for (int y = 0; y < roi.height; ++y) {
    const std::uint8_t* unknown =
        ws.unknown_in_trimap.data() + static_cast<std::size_t>(y + roi.y) * ws.cols + roi.x;
    auto* row = not_unknown.ptr<std::uint8_t>(y);
    for (int x = 0; x < roi.width; ++x)
      row[x] = unknown[x] != 0 ? 0 : 255;
  }
  cv::Mat dist;
  cv::distanceTransform(not_unknown, dist, cv::DIST_L2, 3);
  std::vector<int> out;
  for (int y = 0; y < roi.height; ++y) {
    const auto* row = dist.ptr<float>(y);
    const int base = (y + roi.y) * ws.cols + roi.x;
    for (int x = 0; x < roi.width; ++x) {
      if (row[x] <= radius) out.push_back(base + x);
    }
  }
  return out;
}

// Graph-free smoothing: a majority vote over a (2r+1)² window, only where the trimap was unknown.
void majority_smooth(cifs::Workspace& ws, int radius) {
  if (radius <= 0) return;
  cv::Mat fg(ws.rows, ws.cols, CV_32F);
  for (int p = 0; p < ws.size(); ++p) {
    reinterpret_cast<float*>(fg.data)[p] =
        ws.label[static_cast<std::size_t>(p)] == cifs::kForeground ? 1.F : 0.F;
  }
  cv::Mat share;
  cv::boxFilter(fg, share, CV_32F, cv::Size(2 * radius + 1, 2 * radius + 1), cv::Point(-1, -1),
                true, cv::BORDER_REPLICATE);
  for (int p = 0; p < ws.size(); ++p) {
    if (ws.unknown_in_trimap[static_cast<std::size_t>(p)] == 0) continue;
    const float s = reinterpret_cast<const float*>(share.data)[p];
    if (s > 0.5F) ws.label[static_cast<std::size_t>(p)] = cifs::kForeground;
    if (s < 0.5F) ws.label[static_cast<std::size_t>(p)] = cifs::kBackground;
  }
}

// Keeps the foreground components that contain a sure-foreground (or, in multi-cut mode, a cut)
// pixel and fills background components without sure background smaller than `max_hole` pixels.
void clean_components(cifs::Workspace& ws, const cv::Mat& trimap, bool keep_cuts, double max_hole) {
  cv::Mat fg(ws.rows, ws.cols, CV_8UC1), bg(ws.rows, ws.cols, CV_8UC1);
  for (int p = 0; p < ws.size(); ++p) {
    const bool f = ws.label[static_cast<std::size_t>(p)] == cifs::kForeground;
    fg.data[p] = f ? 1 : 0;
    bg.data[p] = f ? 0 : 1;
  }
  cv::Mat cc;
  const int n_fg = cv::connectedComponents(fg, cc, 8, CV_32S);
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(n_fg), 0);
  for (int p = 0; p < ws.size(); ++p) {
    const int id = reinterpret_cast<const int*>(cc.data)[p];
    if (id == 0) continue;
    const bool anchored = trimap.data[p] == kTrimapForeground ||
                          (keep_cuts && ws.state[static_cast<std::size_t>(p)] ==
                                            static_cast<std::uint8_t>(PixelState::cut));
    if (anchored) keep[static_cast<std::size_t>(id)] = 1;
  }
  for (int p = 0; p < ws.size(); ++p) {
    const int id = reinterpret_cast<const int*>(cc.data)[p];
    if (id != 0 && keep[static_cast<std::size_t>(id)] == 0) {
      ws.label[static_cast<std::size_t>(p)] = cifs::kBackground;
      bg.data[p] = 1;
    }
  }
  if (max_hole <= 0) return;
  const int n_bg = cv::connectedComponents(bg, cc, 4, CV_32S);
  std::vector<int> area(static_cast<std::size_t>(n_bg), 0);
  std::vector<std::uint8_t> anchored(static_cast<std::size_t>(n_bg), 0);
  for (int p = 0; p < ws.size(); ++p) {
    const int id = reinterpret_cast<const int*>(cc.data)[p];
    if (id == 0) continue;
    ++area[static_cast<std::size_t>(id)];
    if (trimap.data[p] == kTrimapBackground ||
        (keep_cuts &&
         ws.state[static_cast<std::size_t>(p)] == static_cast<std::uint8_t>(PixelState::cut))) {
      anchored[static_cast<std::size_t>(id)] = 1;
    }
  }
  for (int p = 0; p < ws.size(); ++p) {
    const auto id = static_cast<std::size_t>(reinterpret_cast<const int*>(cc.data)[p]);
    if (id != 0 && anchored[id] == 0 && area[id] < max_hole) {
      ws.label[static_cast<std::size_t>(p)] = cifs::kForeground;
    }
  }
}

// The matting band comes from the states: pixels the growth stopped at (edge_stop, ambiguous) next
// to the cut line, widened by `dilation`. Sharp boundaries thus get a thin band and blurry or
// ambiguous ones a wide one, instead of a fixed number of erosions everywhere.
cv::Mat state_band(const cifs::Workspace& ws, const std::vector<std::uint8_t>& stop_state,
                   const cv::Mat& mask, int dilation) {
  cv::Mat seeds(ws.rows, ws.cols, CV_8UC1, cv::Scalar(0));
  cv::Mat line(ws.rows, ws.cols, CV_8UC1, cv::Scalar(0));
  for (int p = 0; p < ws.size(); ++p) {
    if (ws.unknown_in_trimap[static_cast<std::size_t>(p)] == 0) continue;
    const auto s = stop_state[static_cast<std::size_t>(p)];
    if (s == static_cast<std::uint8_t>(PixelState::edge_stop) ||
        s == static_cast<std::uint8_t>(PixelState::ambiguous)) {
      seeds.data[p] = 255;
    }
    bool on_line = false;
    ws.for_each_neighbour4(p, [&](int q) { on_line = on_line || mask.data[q] != mask.data[p]; });
    if (on_line) line.data[p] = 255;
  }
  // Only stop pixels connected to the cut line belong to the band; stops deep inside textured
  // regions are not boundaries.
  cv::Mat candidates = seeds | line;
  cv::Mat cc;
  const int n = cv::connectedComponents(candidates, cc, 8, CV_32S);
  std::vector<std::uint8_t> touches(static_cast<std::size_t>(n), 0);
  for (int p = 0; p < ws.size(); ++p) {
    if (line.data[p] != 0)
      touches[static_cast<std::size_t>(reinterpret_cast<const int*>(cc.data)[p])] = 1;
  }
  cv::Mat band(ws.rows, ws.cols, CV_8UC1, cv::Scalar(0));
  for (int p = 0; p < ws.size(); ++p) {
    const int id = reinterpret_cast<const int*>(cc.data)[p];
    if (id != 0 && touches[static_cast<std::size_t>(id)] != 0) band.data[p] = 255;
  }
  if (dilation > 0) {
    cv::dilate(
        band, band,
        cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * dilation + 1, 2 * dilation + 1)));
  }
  for (int p = 0; p < ws.size(); ++p) {
    if (ws.unknown_in_trimap[static_cast<std::size_t>(p)] == 0) band.data[p] = 0;
  }
  return band;
}

}  // namespace

cv::Mat matte_band(const cv::Mat& image, const cv::Mat& mask, const cv::Mat& band,
                   const SegmentationOptions& o) {
  return refine_alpha(image,
                      estimate_alpha(image, mask, band, o.matting_samples, o.matting_search_radius),
                      band, o.matting_refine_radius, o.matting_refine_eps);
}

std::string to_string(SegmentationMode mode) {
  switch (mode) {
    case SegmentationMode::normal:
      return "normal";
    case SegmentationMode::multi_cut:
      return "multi_cut";
    case SegmentationMode::matting:
      return "matting";
  }
  return "normal";
}

std::string to_string(MattingBand band) {
  return band == MattingBand::stop_states ? "stop_states" : "mixing";
}

MattingBand matting_band_from_string(const std::string& name) {
  if (name == "mixing") return MattingBand::mixing;
  if (name == "stop_states") return MattingBand::stop_states;
  throw std::invalid_argument("matting band must be mixing or stop_states (got \"" + name + "\")");
}

SegmentationMode segmentation_mode_from_string(const std::string& name) {
  if (name == "normal") return SegmentationMode::normal;
  if (name == "multi_cut") return SegmentationMode::multi_cut;
  if (name == "matting") return SegmentationMode::matting;
  throw std::invalid_argument("segmentation mode must be normal, multi_cut or matting (got \"" +
                              name + "\")");
}

SegmentationResult segment(const cv::Mat& image, const cv::Mat& trimap_in,
                           const SegmentationOptions& o) {
  validate_options(o);
  validate_inputs(image, trimap_in);
  const cv::Mat trimap = trimap_in.isContinuous() ? trimap_in : trimap_in.clone();

  cifs::Workspace ws;
  ws.rows = image.rows;
  ws.cols = image.cols;
  const auto n = static_cast<std::size_t>(ws.size());
  const cv::Mat lab = bgr_to_lab(image);
  ws.lab = lab.ptr<cv::Vec3f>();
  ws.label.resize(n);
  ws.state.assign(n, cifs::kNoState);
  ws.unknown_in_trimap.resize(n);
  int unknown = 0;
  for (std::size_t p = 0; p < n; ++p) {
    const std::uint8_t t = trimap.data[p];
    ws.label[p] = t == kTrimapForeground   ? cifs::kForeground
                  : t == kTrimapBackground ? cifs::kBackground
                                           : cifs::kUnknown;
    ws.unknown_in_trimap[p] = t == kTrimapUnknown ? 1 : 0;
    if (t == kTrimapUnknown) {
      ++unknown;
      ws.unknown_pixels.push_back(static_cast<int>(p));
    } else {
      ws.state[p] = static_cast<std::uint8_t>(PixelState::seed);
    }
  }
  if (o.use_edge_gate) {
    ws.edge = cifs::edge_strength(lab, o.edge_sigma);
  } else {
    ws.edge.assign(n, 0.F);
  }
  ws.model_pixels = model_pixels(ws, o.model_radius);
  ws.reference.assign(ws.lab, ws.lab + n);
  ws.reference_blend = static_cast<float>(o.reference_blend);
  if (o.use_global) cifs::estimate_llr(ws, o.histogram_bins, o.histogram_smoothing);

  SegmentationResult result;
  result.unknown_pixels = unknown;
  const auto gate_at = [&](int t) {
    if (!o.use_edge_gate) return cifs::kInfinity;
    return static_cast<float>(std::min(1.0, o.edge_gate * std::pow(o.edge_gate_growth, t)));
  };
  int t = 0;
  for (; t < o.max_iterations; ++t) {
    int grown = 0;
    if (o.use_local) {
      const cifs::LocalStep step{
          static_cast<float>(o.local_threshold * std::pow(o.local_threshold_growth, t)), gate_at(t),
          static_cast<float>(o.ambiguity_ratio),
          o.use_global ? static_cast<float>(o.global_veto) : cifs::kInfinity};
      grown += cifs::grow_local(ws, step);
    }
    if (o.use_global) {
      grown += cifs::grow_global(ws, static_cast<float>(o.global_threshold), gate_at(t));
      cifs::estimate_llr(ws, o.histogram_bins, o.histogram_smoothing);
    }
    if (grown <= o.stop_fraction * unknown) {
      ++t;
      break;
    }
  }
  result.iterations = t;
  const float final_gate = gate_at(std::max(0, t - 1));
  cifs::record_stop_states(ws, final_gate, static_cast<float>(o.ambiguity_ratio));
  const std::vector<std::uint8_t> stop_state = ws.state;

  if (o.mode == SegmentationMode::multi_cut) {
    cifs::cut_enclosed_regions(ws, final_gate, static_cast<float>(o.cut_border_fraction),
                               static_cast<float>(o.global_threshold));
  }
  for (std::size_t p = 0; p < n; ++p) {
    if (ws.label[p] == cifs::kUnknown) ++result.resolved_pixels;
  }
  const cifs::FinalPass pass{o.use_local ? 1.F : 0.F,
                             o.use_edge_gate ? static_cast<float>(o.final_edge_weight) : 0.F,
                             o.use_global ? static_cast<float>(o.final_global_weight) : 0.F};
  cifs::resolve_remaining(ws, pass);
  majority_smooth(ws, o.smoothing_radius);
  const bool multi = o.mode == SegmentationMode::multi_cut;
  clean_components(ws, trimap, multi, multi ? 0.0 : o.hole_fill_fraction * static_cast<double>(n));

  result.mask = cv::Mat(ws.rows, ws.cols, CV_8UC1);
  for (std::size_t p = 0; p < n; ++p)
    result.mask.data[p] = ws.label[p] == cifs::kForeground ? 255 : 0;

  if (o.mode == SegmentationMode::matting) {
    cv::Mat band;
    cv::Mat mixed;
    if (o.matting_band == MattingBand::stop_states) {
      band = state_band(ws, stop_state, result.mask, o.matting_band_dilation);
    } else {
      cifs::MixingBandOptions m;
      m.ratio = o.matting_mixing_ratio;
      m.min_distance = o.matting_mixing_min_distance;
      m.probe_radius = o.matting_probe_radius;
      m.samples = o.matting_samples;
      m.search_radius = o.matting_search_radius;
      band = cifs::mixing_band(image, result.mask, as_mat(ws.unknown_in_trimap, ws.rows, ws.cols),
                               m, &mixed);
    }
    result.alpha = matte_band(image, result.mask, band, o);
    for (std::size_t p = 0; p < n; ++p) {
      if (band.data[p] == 0) continue;
      ws.state[p] = static_cast<std::uint8_t>(
          !mixed.empty() && mixed.data[p] != 0 ? PixelState::mixed : PixelState::matte);
    }
  } else {
    result.alpha = result.mask.clone();
  }
  for (auto& s : ws.state) {
    if (s == cifs::kNoState) s = static_cast<std::uint8_t>(PixelState::resolved);
  }
  result.state = as_mat(ws.state, ws.rows, ws.cols);
  return result;
}

}  // namespace easel::perception
