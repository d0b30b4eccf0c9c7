#include "easel/peers/hertzmann.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>

#include "easel/planning/execution.hpp"

namespace easel::peers {
namespace {

int nearest_paint(const cv::Vec3f& bgr, const planning::Palette& palette) {
  const cv::Vec3b px(cv::saturate_cast<unsigned char>(bgr[2]),
                     cv::saturate_cast<unsigned char>(bgr[1]),
                     cv::saturate_cast<unsigned char>(bgr[0]));
  const perception::Lab lab = perception::srgb_to_lab(px);
  int best = 0;
  double best_d = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < palette.size(); ++i) {
    const double d = perception::delta_e76(lab, palette[i].lab);
    if (d < best_d) best_d = d, best = static_cast<int>(i);
  }
  return best;
}

cv::Vec3f palette_bgr(const planning::Palette& palette, int c) {
  const auto& p = palette[static_cast<std::size_t>(c)].srgb;
  return {static_cast<float>(p[2]), static_cast<float>(p[1]), static_cast<float>(p[0])};
}

}  // namespace

planning::PaintSchedule schedule_in_order(std::vector<planning::Stroke> strokes,
                                          const planning::CanvasMapping& mapping,
                                          const planning::PaintLogisticsOptions& logistics) {
  // schedule_paint already washes on a colour change and dips every L mm; it just must not reorder.
  return planning::schedule_paint(std::move(strokes), mapping, logistics);
}

std::vector<planning::Stroke> hertzmann_paint(const cv::Mat& reference_bgr, const cv::Mat& mask,
                                              const planning::Palette& palette,
                                              const planning::CanvasMapping& mapping,
                                              const planning::PaintLogisticsOptions& logistics,
                                              const HertzmannOptions& o, planning::Canvas& canvas) {
  if (reference_bgr.type() != CV_8UC3 || mask.type() != CV_8UC1 ||
      reference_bgr.size() != mask.size() || canvas.size() != mask.size()) {
    throw std::invalid_argument(
        "hertzmann: reference (8-bit BGR), mask and canvas must have one size");
  }
  if (o.radii_px.empty() || o.min_length < 0 || o.max_length < o.min_length ||
      !(o.grid_factor > 0.0)) {
    throw std::invalid_argument("hertzmann: bad options");
  }
  if (palette.empty()) throw std::invalid_argument("hertzmann: palette is empty");
  std::mt19937 rng(o.seed);
  std::vector<planning::Stroke> painted;
  cv::Mat source;
  reference_bgr.convertTo(source, CV_32FC3);
  const cv::Size size = mask.size();

  for (const double radius : o.radii_px) {
    cv::Mat ref;
    cv::GaussianBlur(source, ref, {0, 0}, std::max(0.5, o.blur_factor * radius));
    cv::Mat grey, gx, gy;
    cv::cvtColor(ref, grey, cv::COLOR_BGR2GRAY);
    cv::Sobel(grey, gx, CV_32F, 1, 0, 3);
    cv::Sobel(grey, gy, CV_32F, 0, 1, 3);
    cv::Mat canvas_bgr;
    canvas.to_bgr().convertTo(canvas_bgr, CV_32FC3);
    // The canvas starts "infinitely far" from every colour: unpainted pixels always need paint.
    cv::Mat diff(size, CV_32F, cv::Scalar(0));
    for (int y = 0; y < size.height; ++y) {
      for (int x = 0; x < size.width; ++x) {
        if (mask.at<unsigned char>(y, x) == 0) continue;
        diff.at<float>(y, x) = canvas.painted().at<unsigned char>(y, x) == 0
                                   ? 1e6F
                                   : static_cast<float>(cv::norm(canvas_bgr.at<cv::Vec3f>(y, x) -
                                                                 ref.at<cv::Vec3f>(y, x)));
      }
    }
    auto canvas_far = [&](cv::Point p) { return canvas.painted().at<unsigned char>(p) == 0; };
    std::vector<planning::Stroke> layer;
    const int grid = std::max(1, static_cast<int>(std::lround(o.grid_factor * radius)));
    for (int gy0 = 0; gy0 < size.height; gy0 += grid) {
      for (int gx0 = 0; gx0 < size.width; gx0 += grid) {
        const cv::Rect cell = cv::Rect(gx0, gy0, grid, grid) & cv::Rect({0, 0}, size);
        double error = 0.0;
        float best = -1.F;
        cv::Point start;
        for (int y = cell.y; y < cell.y + cell.height; ++y) {
          for (int x = cell.x; x < cell.x + cell.width; ++x) {
            const float d = diff.at<float>(y, x);
            error += std::min(d, 1e3F);
            if (d > best) best = d, start = {x, y};
          }
        }
        if (error / (grid * grid) <= o.threshold || best <= 0.F) continue;
        // makeSplineStroke
        planning::Stroke s;
        s.radius_px = radius;
        s.colour = nearest_paint(ref.at<cv::Vec3f>(start), palette);
        const cv::Vec3f stroke_colour = palette_bgr(palette, s.colour);
        cv::Point2d p(start);
        s.points.push_back(p);
        cv::Point2d last_d(0.0, 0.0);
        for (int i = 1; i <= o.max_length; ++i) {
          const cv::Point ip(static_cast<int>(std::lround(p.x)),
                             static_cast<int>(std::lround(p.y)));
          const cv::Vec3f r = ref.at<cv::Vec3f>(ip);
          if (i > o.min_length && !canvas_far(ip) &&
              cv::norm(r - canvas_bgr.at<cv::Vec3f>(ip)) < cv::norm(r - stroke_colour)) {
            break;
          }
          const double g_x = gx.at<float>(ip), g_y = gy.at<float>(ip);
          if (std::hypot(g_x, g_y) < 1e-6) break;
          cv::Point2d d(-g_y, g_x);
          if (last_d.dot(d) < 0) d = -d;
          d = o.curvature_filter * d + (1.0 - o.curvature_filter) * last_d;
          d *= 1.0 / std::max(1e-12, std::hypot(d.x, d.y));
          const cv::Point2d next = p + radius * d;
          if (next.x < 0 || next.y < 0 || next.x > size.width - 1 || next.y > size.height - 1)
            break;
          p = next;
          s.points.push_back(p);
          last_d = d;
        }
        layer.push_back(std::move(s));
      }
    }
    std::shuffle(layer.begin(), layer.end(), rng);
    planning::execute(schedule_in_order(layer, mapping, logistics), palette, canvas);
    for (auto& s : layer)
      painted.push_back(std::move(s));
  }
  return painted;
}

}  // namespace easel::peers
