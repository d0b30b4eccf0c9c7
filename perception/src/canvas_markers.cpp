#include "easel/perception/canvas_markers.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <stdexcept>

#include "easel/perception/colour_space.hpp"

namespace easel::perception {
namespace {

constexpr std::array<const char*, 4> kCornerNames{"top-left", "top-right", "bottom-right",
                                                  "bottom-left"};

// Outward direction of each canvas corner (x, y signs).
constexpr std::array<std::array<int, 2>, 4> kOutward{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}};

cv::Point2d canvas_corner_mm(const CanvasMarkerLayout& l, int c) {
  return {c == 1 || c == 2 ? l.canvas_width_mm : 0.0, c >= 2 ? l.canvas_height_mm : 0.0};
}

cv::Ptr<cv::aruco::Dictionary> dictionary_of(const CanvasMarkerLayout& l) {
  return cv::aruco::getPredefinedDictionary(l.dictionary);
}

cv::Point2d apply(const cv::Matx33d& h, const cv::Point2d& p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
  return {q[0] / q[2], q[1] / q[2]};
}

// Median per channel of the image at canvas-mm points (bilinear), as BGR.
cv::Vec3d median_at(const cv::Mat& bgr, const cv::Matx33d& canvas_to_image,
                    const std::vector<cv::Point2d>& points_mm) {
  std::array<std::vector<double>, 3> values;
  for (const auto& p : points_mm) {
    const cv::Point2d q = apply(canvas_to_image, p);
    if (q.x < 0.0 || q.y < 0.0 || q.x > bgr.cols - 1.0 || q.y > bgr.rows - 1.0) {
      continue;
    }
    cv::Mat patch;
    cv::getRectSubPix(bgr, cv::Size(1, 1),
                      cv::Point2f(static_cast<float>(q.x), static_cast<float>(q.y)), patch, CV_32F);
    const auto v = patch.at<cv::Vec3f>(0, 0);
    for (int k = 0; k < 3; ++k) {
      values[static_cast<std::size_t>(k)].push_back(v[k]);
    }
  }
  cv::Vec3d out;
  for (int k = 0; k < 3; ++k) {
    auto& v = values[static_cast<std::size_t>(k)];
    if (v.empty()) {
      throw CanvasNotFound("locate_canvas: a marker's border lies outside the image");
    }
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    out[k] = v[v.size() / 2];
  }
  return out;
}

// Points on a square ring at `inset_mm` inside (negative: outside) the marker's edge.
std::vector<cv::Point2d> ring(const std::array<cv::Point2d, 4>& marker, double inset_mm) {
  const cv::Point2d a = marker[0] + cv::Point2d(inset_mm, inset_mm);
  const cv::Point2d b = marker[2] - cv::Point2d(inset_mm, inset_mm);
  std::vector<cv::Point2d> out;
  constexpr int kPerSide = 24;
  for (int i = 0; i < kPerSide; ++i) {
    const double t = (i + 0.5) / kPerSide;
    out.emplace_back(a.x + t * (b.x - a.x), a.y);
    out.emplace_back(a.x + t * (b.x - a.x), b.y);
    out.emplace_back(a.x, a.y + t * (b.y - a.y));
    out.emplace_back(b.x, a.y + t * (b.y - a.y));
  }
  return out;
}

}  // namespace

std::array<cv::Point2d, 4> CanvasMarkerLayout::marker_corners_mm(CanvasCorner corner) const {
  const int c = static_cast<int>(corner);
  const cv::Point2d k = canvas_corner_mm(*this, c);
  const auto& o = kOutward[static_cast<std::size_t>(c)];
  const double x0 = o[0] < 0 ? k.x - gap_mm - marker_size_mm : k.x + gap_mm;
  const double y0 = o[1] < 0 ? k.y - gap_mm - marker_size_mm : k.y + gap_mm;
  const double s = marker_size_mm;
  return {cv::Point2d(x0, y0), {x0 + s, y0}, {x0 + s, y0 + s}, {x0, y0 + s}};
}

cv::Rect2d CanvasMarkerLayout::tile_mm(CanvasCorner corner) const {
  const auto m = marker_corners_mm(corner);
  return {m[0].x - margin_mm, m[0].y - margin_mm, marker_size_mm + 2.0 * margin_mm,
          marker_size_mm + 2.0 * margin_mm};
}

void CanvasMarkerLayout::validate() const {
  auto positive = [](double v, const char* field) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string("CanvasMarkerLayout.") + field +
                                  ": must be positive, got " + std::to_string(v));
    }
  };
  positive(marker_size_mm, "marker_size_mm");
  positive(canvas_width_mm, "canvas_width_mm");
  positive(canvas_height_mm, "canvas_height_mm");
  if (!(gap_mm >= 0.0) || !std::isfinite(gap_mm)) {
    throw std::invalid_argument("CanvasMarkerLayout.gap_mm: must be >= 0");
  }
  if (!(margin_mm > 0.0) || margin_mm > gap_mm) {
    throw std::invalid_argument("CanvasMarkerLayout.margin_mm: must be in (0, gap_mm = " +
                                std::to_string(gap_mm) + "], got " + std::to_string(margin_mm));
  }
  if (dictionary < cv::aruco::DICT_4X4_50 || dictionary > cv::aruco::DICT_APRILTAG_36h11) {
    throw std::invalid_argument("CanvasMarkerLayout.dictionary: unknown ArUco dictionary " +
                                std::to_string(dictionary));
  }
  const auto dict = dictionary_of(*this);
  std::set<int> seen;
  for (std::size_t c = 0; c < 4; ++c) {
    const int id = marker_ids[c];
    if (id < 0 || id >= dict->bytesList.rows) {
      throw std::invalid_argument("CanvasMarkerLayout.marker_ids[" + std::to_string(c) + "]: id " +
                                  std::to_string(id) + " is not in the dictionary (0.." +
                                  std::to_string(dict->bytesList.rows - 1) + ")");
    }
    if (!seen.insert(id).second) {
      throw std::invalid_argument("CanvasMarkerLayout.marker_ids: id " + std::to_string(id) +
                                  " is used twice");
    }
  }
}

cv::Mat draw_marker_tile(const CanvasMarkerLayout& layout, CanvasCorner corner, double px_per_mm) {
  layout.validate();
  if (!(px_per_mm >= 1.0) || !std::isfinite(px_per_mm)) {
    throw std::invalid_argument("draw_marker_tile: px_per_mm must be >= 1");
  }
  const auto dict = dictionary_of(layout);
  const int marker_px = static_cast<int>(std::lround(layout.marker_size_mm * px_per_mm));
  const int margin_px = static_cast<int>(std::lround(layout.margin_mm * px_per_mm));
  cv::Mat marker;
  cv::aruco::drawMarker(dict, layout.marker_ids[static_cast<std::size_t>(corner)], marker_px,
                        marker, 1);
  cv::Mat tile(marker_px + 2 * margin_px, marker_px + 2 * margin_px, CV_8UC1, cv::Scalar(255));
  marker.copyTo(tile(cv::Rect(margin_px, margin_px, marker_px, marker_px)));
  cv::Mat bgr;
  cv::cvtColor(tile, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

PrintableCanvas draw_canvas_with_markers(const CanvasMarkerLayout& layout, double px_per_mm,
                                         const cv::Mat& canvas_bgr) {
  layout.validate();
  if (!(px_per_mm >= 1.0) || !std::isfinite(px_per_mm)) {
    throw std::invalid_argument("draw_canvas_with_markers: px_per_mm must be >= 1");
  }
  if (!canvas_bgr.empty() && canvas_bgr.type() != CV_8UC3) {
    throw std::invalid_argument("draw_canvas_with_markers: canvas_bgr must be 8-bit BGR");
  }
  const double border_mm = layout.gap_mm + layout.marker_size_mm + layout.margin_mm;
  const auto px = [&](double mm) { return static_cast<int>(std::lround(mm * px_per_mm)); };
  PrintableCanvas out;
  out.px_per_mm = px_per_mm;
  out.canvas_origin_px = {border_mm * px_per_mm, border_mm * px_per_mm};
  out.bgr =
      cv::Mat(px(layout.canvas_height_mm + 2.0 * border_mm),
              px(layout.canvas_width_mm + 2.0 * border_mm), CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Rect canvas_rect(px(border_mm), px(border_mm), px(layout.canvas_width_mm),
                             px(layout.canvas_height_mm));
  if (!canvas_bgr.empty()) {
    cv::resize(canvas_bgr, out.bgr(canvas_rect), canvas_rect.size(), 0.0, 0.0, cv::INTER_AREA);
  }
  for (int c = 0; c < 4; ++c) {
    const auto corner = static_cast<CanvasCorner>(c);
    const cv::Rect2d t = layout.tile_mm(corner);
    const cv::Mat tile = draw_marker_tile(layout, corner, px_per_mm);
    const cv::Rect at(px(t.x + border_mm), px(t.y + border_mm), tile.cols, tile.rows);
    tile.copyTo(out.bgr(at & cv::Rect(0, 0, out.bgr.cols, out.bgr.rows)));
  }
  return out;
}

CanvasLocation locate_canvas(const cv::Mat& image, const CanvasLocateOptions& options,
                             const std::optional<CameraModel>& camera) {
  const CanvasMarkerLayout& layout = options.layout;
  layout.validate();
  if (image.empty()) {
    throw std::invalid_argument("locate_canvas: image is empty");
  }
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    throw std::invalid_argument("locate_canvas: image must be 8-bit gray or BGR");
  }
  if (!(options.max_reprojection_rms_px > 0.0)) {
    throw std::invalid_argument("CanvasLocateOptions.max_reprojection_rms_px: must be positive");
  }
  cv::Mat bgr;
  if (image.channels() == 1) {
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  } else {
    bgr = image;
  }
  auto params = cv::aruco::DetectorParameters::create();
  if (options.refine_corners) {
    params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
    params->cornerRefinementWinSize = 3;
    params->cornerRefinementMinAccuracy = 0.01;
    params->cornerRefinementMaxIterations = 50;
  }
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(bgr, dictionary_of(layout), corners, ids, params);

  CanvasLocation out;
  std::array<bool, 4> found{};
  for (std::size_t d = 0; d < ids.size(); ++d) {
    for (std::size_t c = 0; c < 4; ++c) {
      if (ids[d] != layout.marker_ids[c]) {
        continue;
      }
      if (found[c]) {
        throw CanvasNotFound("locate_canvas: marker id " + std::to_string(ids[d]) + " (" +
                             kCornerNames[c] + ") is seen twice");
      }
      found[c] = true;
      for (std::size_t k = 0; k < 4; ++k) {
        out.marker_corners_px[c][k] = corners[d][k];
      }
    }
  }
  std::string missing;
  for (std::size_t c = 0; c < 4; ++c) {
    if (found[c]) {
      continue;
    }
    missing += (missing.empty() ? "" : ", ") + std::to_string(layout.marker_ids[c]) + " (" +
               kCornerNames[c] + ")";
  }
  if (!missing.empty()) {
    throw CanvasNotFound("locate_canvas: canvas markers not found: id " + missing + "; saw " +
                         std::to_string(ids.size()) + " marker(s) of the dictionary");
  }

  std::vector<cv::Point2d> image_points, canvas_points;
  for (int c = 0; c < 4; ++c) {
    const auto mm = layout.marker_corners_mm(static_cast<CanvasCorner>(c));
    for (std::size_t k = 0; k < 4; ++k) {
      image_points.push_back(out.marker_corners_px[static_cast<std::size_t>(c)][k]);
      canvas_points.push_back(mm[k]);
    }
  }
  const cv::Mat h = cv::findHomography(image_points, canvas_points, 0);
  if (h.empty()) {
    throw CanvasNotFound("locate_canvas: the marker corners are degenerate");
  }
  out.image_to_canvas = cv::Matx33d(h);
  out.canvas_to_image = out.image_to_canvas.inv();
  double sq = 0.0;
  for (std::size_t i = 0; i < image_points.size(); ++i) {
    const cv::Point2d e = apply(out.canvas_to_image, canvas_points[i]) - image_points[i];
    sq += e.dot(e);
  }
  out.reprojection_rms_px = std::sqrt(sq / static_cast<double>(image_points.size()));
  if (!(out.reprojection_rms_px <= options.max_reprojection_rms_px)) {
    throw CanvasNotFound(
        "locate_canvas: the markers do not lie on one plane as laid out "
        "(reprojection " +
        std::to_string(out.reprojection_rms_px) + " px RMS > " +
        std::to_string(options.max_reprojection_rms_px) + "); wrong layout or a misdetection");
  }
  for (int c = 0; c < 4; ++c) {
    out.canvas_corners_px[static_cast<std::size_t>(c)] =
        apply(out.canvas_to_image, canvas_corner_mm(layout, c));
  }

  // One border cell (ArUco's black frame) is size / (bits + 2) wide.
  const double cell_mm = layout.marker_size_mm / (dictionary_of(layout)->markerSize + 2);
  for (int c = 0; c < 4; ++c) {
    const auto m = layout.marker_corners_mm(static_cast<CanvasCorner>(c));
    auto& lv = out.levels[static_cast<std::size_t>(c)];
    lv.black = median_at(bgr, out.canvas_to_image, ring(m, 0.5 * cell_mm));
    lv.white = median_at(bgr, out.canvas_to_image, ring(m, -0.5 * layout.margin_mm));
    if (!(cv::norm(lv.white - lv.black, cv::NORM_INF) > 0.0) ||
        std::min({lv.white[0] - lv.black[0], lv.white[1] - lv.black[1],
                  lv.white[2] - lv.black[2]}) < 8.0) {
      throw CanvasNotFound(std::string("locate_canvas: the ") +
                           kCornerNames[static_cast<std::size_t>(c)] +
                           " marker shows no contrast between its black border and white margin");
    }
  }

  if (camera) {
    std::vector<cv::Point3d> object;
    for (const auto& p : canvas_points) {
      object.emplace_back(p.x, p.y, 0.0);
    }
    cv::Mat rvec, tvec;
    const cv::Mat K(camera->K);
    const cv::Mat dist = camera->distortion.empty() ? cv::Mat() : cv::Mat(camera->distortion);
    if (!cv::solvePnP(object, image_points, K, dist, rvec, tvec, false, cv::SOLVEPNP_IPPE)) {
      throw CanvasNotFound("locate_canvas: solvePnP found no canvas pose");
    }
    cv::solvePnPRefineLM(object, image_points, K, dist, rvec, tvec);
    CanvasPose pose;
    cv::Mat R;
    cv::Rodrigues(rvec, R);
    pose.R_camera_canvas = cv::Matx33d(R);
    pose.t_camera_canvas_mm = cv::Vec3d(tvec);
    std::vector<cv::Point2d> projected;
    cv::projectPoints(object, rvec, tvec, K, dist, projected);
    double e2 = 0.0;
    for (std::size_t i = 0; i < projected.size(); ++i) {
      const cv::Point2d e = projected[i] - image_points[i];
      e2 += e.dot(e);
    }
    pose.reprojection_rms_px = std::sqrt(e2 / static_cast<double>(projected.size()));
    out.pose = pose;
  }
  return out;
}

namespace {

// sRGB encoding in tables: 8-bit level to linear light, and linear light (in 1/4096 steps) back.
struct LinearLight {
  static constexpr int kSteps = 4096;
  std::array<double, 256> linear{};
  std::array<uchar, kSteps + 1> encode{};
  LinearLight() {
    for (int v = 0; v < 256; ++v) {
      linear[static_cast<std::size_t>(v)] = srgb_to_linear(v / 255.0);
    }
    for (int i = 0; i <= kSteps; ++i) {
      encode[static_cast<std::size_t>(i)] =
          cv::saturate_cast<uchar>(255.0 * linear_to_srgb(static_cast<double>(i) / kSteps));
    }
  }
  [[nodiscard]] uchar to_level(double t) const {
    return encode[static_cast<std::size_t>(std::lround(std::clamp(t, 0.0, 1.0) * kSteps))];
  }
  static const LinearLight& get() {
    static const LinearLight tables;
    return tables;
  }
};

cv::Vec3d linear_of(const cv::Vec3d& level) {
  return {srgb_to_linear(level[0] / 255.0), srgb_to_linear(level[1] / 255.0),
          srgb_to_linear(level[2] / 255.0)};
}

// The photo warped into the canvas frame, the colour model applied to it and to the marker levels.
cv::Mat warp_to_canvas(const cv::Mat& image, const CanvasLocation& location,
                       const CanvasMarkerLayout& layout, const RectifyCanvasOptions& options,
                       std::array<MarkerLevels, 4>& levels) {
  layout.validate();
  if (image.empty() || image.type() != CV_8UC3) {
    throw std::invalid_argument("rectify_canvas: image must be 8-bit BGR");
  }
  const double s = options.px_per_mm;
  if (!(s > 0.0) || !std::isfinite(s) ||
      s * std::max(layout.canvas_width_mm, layout.canvas_height_mm) > 16384.0) {
    throw std::invalid_argument(
        "RectifyCanvasOptions.px_per_mm: must be positive and give at "
        "most 16384 px a side");
  }
  const cv::Size size(static_cast<int>(std::lround(layout.canvas_width_mm * s)),
                      static_cast<int>(std::lround(layout.canvas_height_mm * s)));
  const cv::Matx33d to_px(s, 0.0, -0.5, 0.0, s, -0.5, 0.0, 0.0, 1.0);
  cv::Mat out;
  cv::warpPerspective(image, out, cv::Mat(to_px * location.image_to_canvas), size, cv::INTER_LINEAR,
                      cv::BORDER_REPLICATE);
  levels = location.levels;
  if (options.colour_model) {
    out = apply_colour_model(out, *options.colour_model);
    for (auto& lv : levels) {
      lv.black = apply_colour_model(lv.black, *options.colour_model);
      lv.white = apply_colour_model(lv.white, *options.colour_model);
    }
  }
  return out;
}

// A location from locate_canvas has them; a hand-made one may not.
void check_levels(const std::array<MarkerLevels, 4>& levels) {
  for (std::size_t c = 0; c < 4; ++c) {
    const auto& lv = levels[c];
    for (int k = 0; k < 3; ++k) {
      if (!(lv.white[k] - lv.black[k] >= 1.0) || !std::isfinite(lv.white[k] + lv.black[k])) {
        throw std::invalid_argument("rectify_canvas: location.levels[" + std::to_string(c) +
                                    "]: white must exceed black in every channel (a location "
                                    "from locate_canvas has them)");
      }
    }
  }
}

// The four markers' black and white levels, bilinear in the rectangle of the marker centres
// (which encloses the canvas): in encoded 8-bit values, or in linear light.
class MarkerLight {
 public:
  MarkerLight(const std::array<MarkerLevels, 4>& levels, const CanvasMarkerLayout& layout,
              double px_per_mm, bool linear)
      : s_(px_per_mm) {
    std::array<cv::Point2d, 4> centre;
    for (std::size_t c = 0; c < 4; ++c) {
      black_[c] = linear ? linear_of(levels[c].black) : levels[c].black;
      white_[c] = linear ? linear_of(levels[c].white) : levels[c].white;
      const auto m = layout.marker_corners_mm(static_cast<CanvasCorner>(c));
      centre[c] = 0.5 * (m[0] + m[2]);
    }
    x0_ = centre[0].x;
    x1_ = centre[1].x;
    y0_ = centre[0].y;
    y1_ = centre[3].y;
  }
  // Black and white at output pixel (i, j).
  void at(int i, int j, cv::Vec3d& black, cv::Vec3d& white) const {
    const double v = ((i + 0.5) / s_ - y0_) / (y1_ - y0_);
    const double u = ((j + 0.5) / s_ - x0_) / (x1_ - x0_);
    const double w[4] = {(1 - u) * (1 - v), u * (1 - v), u * v, (1 - u) * v};
    black = cv::Vec3d::all(0.0);
    white = cv::Vec3d::all(0.0);
    for (std::size_t c = 0; c < 4; ++c) {
      black += w[c] * black_[c];
      white += w[c] * white_[c];
    }
  }
  // What the markers' white shows above their black, over all four.
  [[nodiscard]] cv::Vec3d contrast() const {
    cv::Vec3d sum = cv::Vec3d::all(0.0);
    for (std::size_t c = 0; c < 4; ++c) {
      sum += white_[c] - black_[c];
    }
    return sum;
  }

 private:
  double s_, x0_ = 0, x1_ = 1, y0_ = 0, y1_ = 1;
  std::array<cv::Vec3d, 4> black_, white_;
};

// Each marker's black and white back to 0 and 255, in the photo's encoded values (`markers`
// not linear): it undoes a camera's gain and offset of those values exactly.
void correct_by_markers(cv::Mat& out, const MarkerLight& markers) {
  cv::Vec3d black, white;
  for (int i = 0; i < out.rows; ++i) {
    auto* row = out.ptr<cv::Vec3b>(i);
    for (int j = 0; j < out.cols; ++j) {
      markers.at(i, j, black, white);
      for (int k = 0; k < 3; ++k) {
        row[j][k] =
            cv::saturate_cast<uchar>((row[j][k] - black[k]) * 255.0 / (white[k] - black[k]));
      }
    }
  }
}

// Above the markers' black, divided by the blank canvas above its markers' black (dark frame and
// flat field), times the paper; the markers' contrast now against then gives the change of
// exposure. In linear light (`now` and `then` linear), where a lamp's fall-off is a gain.
void correct_by_flat_field(cv::Mat& out, const MarkerLight& now, const FlatField& flat,
                           const MarkerLight& then) {
  if (flat.linear.type() != CV_32FC3 || flat.linear.size() != out.size()) {
    throw std::invalid_argument(
        "RectifyCanvasOptions.flat_field: a flat field of the same canvas at the same px_per_mm "
        "is needed (from flat_field_from_blank)");
  }
  const LinearLight& light = LinearLight::get();
  cv::Vec3d gain;
  for (int k = 0; k < 3; ++k) {
    gain[k] = then.contrast()[k] / now.contrast()[k] * srgb_to_linear(flat.paper_bgr[k] / 255.0);
  }
  cv::Vec3d black_now, black_then, white;
  for (int i = 0; i < out.rows; ++i) {
    auto* row = out.ptr<cv::Vec3b>(i);
    const auto* blank = flat.linear.ptr<cv::Vec3f>(i);
    for (int j = 0; j < out.cols; ++j) {
      now.at(i, j, black_now, white);
      then.at(i, j, black_then, white);
      for (int k = 0; k < 3; ++k) {
        const double lit = std::max(blank[j][k] - black_then[k], 1e-4);
        row[j][k] = light.to_level((light.linear[row[j][k]] - black_now[k]) / lit * gain[k]);
      }
    }
  }
}

}  // namespace

FlatField flat_field_from_blank(const cv::Mat& photo, const CanvasLocation& location,
                                const CanvasMarkerLayout& layout,
                                const RectifyCanvasOptions& options, const cv::Vec3d& paper_bgr) {
  for (int k = 0; k < 3; ++k) {
    if (!(paper_bgr[k] > 0.0 && paper_bgr[k] <= 255.0)) {
      throw std::invalid_argument("flat_field_from_blank: paper_bgr must be in (0, 255]");
    }
  }
  FlatField flat;
  const cv::Mat blank = warp_to_canvas(photo, location, layout, options, flat.levels);
  check_levels(flat.levels);
  const LinearLight& light = LinearLight::get();
  flat.linear.create(blank.size(), CV_32FC3);
  for (int i = 0; i < blank.rows; ++i) {
    const auto* src = blank.ptr<cv::Vec3b>(i);
    auto* dst = flat.linear.ptr<cv::Vec3f>(i);
    for (int j = 0; j < blank.cols; ++j) {
      for (int k = 0; k < 3; ++k) {
        dst[j][k] = static_cast<float>(light.linear[src[j][k]]);
      }
    }
  }
  flat.paper_bgr = paper_bgr;
  return flat;
}

cv::Mat rectify_canvas(const cv::Mat& image, const CanvasLocation& location,
                       const CanvasMarkerLayout& layout, const RectifyCanvasOptions& options) {
  std::array<MarkerLevels, 4> levels;
  cv::Mat out = warp_to_canvas(image, location, layout, options, levels);
  if (!options.photometric) {
    return out;
  }
  check_levels(levels);
  const bool flat = options.flat_field.has_value();
  const MarkerLight markers(levels, layout, options.px_per_mm, flat);
  if (flat) {
    check_levels(options.flat_field->levels);
    correct_by_flat_field(out, markers, *options.flat_field,
                          MarkerLight(options.flat_field->levels, layout, options.px_per_mm, true));
  } else {
    correct_by_markers(out, markers);
  }
  return out;
}

cv::Mat missing_paint_mask(const cv::Mat& target, const cv::Mat& canvas, double delta_e,
                           double blur_sigma) {
  if (target.type() != CV_8UC3 || canvas.type() != CV_8UC3 || target.size() != canvas.size()) {
    throw std::invalid_argument("missing paint: target and canvas must be 8-bit BGR of one size");
  }
  cv::Mat a, b;
  cv::GaussianBlur(target, a, cv::Size(), blur_sigma);
  cv::GaussianBlur(canvas, b, cv::Size(), blur_sigma);
  cv::Mat diff;
  cv::absdiff(bgr_to_lab(a), bgr_to_lab(b), diff);
  diff = diff.mul(diff);
  cv::Mat channels[3];
  cv::split(diff, channels);
  cv::Mat de;
  cv::sqrt(channels[0] + channels[1] + channels[2], de);
  return de > delta_e;
}

double mask_iou(const cv::Mat& a, const cv::Mat& b) {
  const int united = cv::countNonZero(a | b);
  return united == 0 ? 0.0 : static_cast<double>(cv::countNonZero(a & b)) / united;
}

}  // namespace easel::perception
