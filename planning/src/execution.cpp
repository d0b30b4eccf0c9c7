#include "easel/planning/execution.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace easel::planning {
namespace {

const PaletteColour& colour_at(const Palette& palette, int c, const char* what) {
  if (c < 0 || static_cast<std::size_t>(c) >= palette.size()) {
    throw std::invalid_argument(std::string("execute: ") + what + " colour " + std::to_string(c) +
                                " is not a palette index");
  }
  return palette[static_cast<std::size_t>(c)];
}

}  // namespace

void execute(const PaintSchedule& schedule, const Palette& palette, Canvas& canvas) {
  std::size_t e = 0;
  for (std::size_t i = 0; i < schedule.strokes.size(); ++i) {
    while (e < schedule.events.size() && schedule.events[e].before_stroke <= static_cast<int>(i)) {
      const PaintEvent& ev = schedule.events[e++];
      if (ev.kind == PaintEventKind::wash) {
        canvas.wash();
      } else {
        canvas.dip(ev.colour, colour_at(palette, ev.colour, "dip").lab);
      }
    }
    const Stroke& s = schedule.strokes[i];
    (void)colour_at(palette, s.colour, "stroke");
    canvas.paint_stroke(s.points, s.radius_px);
  }
}

cv::Mat wrong_pixels(const Canvas& canvas, const cv::Mat& target, const cv::Mat& mask, double thr) {
  return wrong_pixels(canvas.lab(), target, mask, thr);
}

CanvasScore score_canvas(const Canvas& canvas, const cv::Mat& target, const cv::Mat& mask,
                         double thr) {
  return score_canvas(canvas.lab(), canvas.painted(), target, mask, thr);
}

cv::Mat delta_e76_image(const cv::Mat& canvas_lab, const cv::Mat& target, const cv::Mat& mask) {
  if (target.size() != canvas_lab.size() || mask.size() != canvas_lab.size() ||
      target.type() != CV_32FC3 || canvas_lab.type() != CV_32FC3 || mask.type() != CV_8UC1) {
    throw std::invalid_argument(
        "canvas and target (CV_32FC3) and mask (CV_8UC1) must be of one size");
  }
  cv::Mat out(mask.size(), CV_32FC1, cv::Scalar(0));
  for (int y = 0; y < mask.rows; ++y) {
    const auto* m = mask.ptr<unsigned char>(y);
    const auto* c = canvas_lab.ptr<cv::Vec3f>(y);
    const auto* t = target.ptr<cv::Vec3f>(y);
    auto* o = out.ptr<float>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (m[x] != 0) o[x] = static_cast<float>(cv::norm(c[x] - t[x]));
    }
  }
  return out;
}

cv::Mat wrong_pixels(const cv::Mat& canvas_lab, const cv::Mat& target, const cv::Mat& mask,
                     double thr) {
  return (delta_e76_image(canvas_lab, target, mask) > thr) & (mask != 0);
}

cv::Mat delta_e76_image(const perception::Lab& canvas, const cv::Mat& target, const cv::Mat& mask) {
  return delta_e76_image(cv::Mat(target.size(), CV_32FC3, cv::Scalar(canvas.L, canvas.a, canvas.b)),
                         target, mask);
}

CanvasScore score_canvas(const cv::Mat& canvas_lab, const cv::Mat& painted, const cv::Mat& target,
                         const cv::Mat& mask, double thr) {
  const cv::Mat wrong = wrong_pixels(canvas_lab, target, mask, thr);
  if (painted.size() != mask.size() || painted.type() != CV_8UC1) {
    throw std::invalid_argument("score: painted (CV_8UC1) and mask sizes differ");
  }
  CanvasScore s;
  double sum = 0.0;
  int n = 0, covered = 0, outside = 0;
  for (int y = 0; y < mask.rows; ++y) {
    const auto* m = mask.ptr<unsigned char>(y);
    const auto* p = painted.ptr<unsigned char>(y);
    const auto* c = canvas_lab.ptr<cv::Vec3f>(y);
    const auto* t = target.ptr<cv::Vec3f>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (m[x] == 0) {
        outside += p[x] != 0;
        continue;
      }
      ++n;
      covered += p[x] != 0;
      sum += cv::norm(c[x] - t[x]);
    }
  }
  if (n == 0) throw std::invalid_argument("score: mask is empty");
  s.mean_delta_e76 = sum / n;
  s.covered_percent = 100.0 * covered / n;
  s.uncovered_px = n - covered;
  s.wrong_px = cv::countNonZero(wrong);
  s.correct_percent = 100.0 * (n - s.wrong_px) / n;
  s.outside_percent = 100.0 * outside / n;
  return s;
}

}  // namespace easel::planning
