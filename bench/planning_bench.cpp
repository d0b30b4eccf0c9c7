// Orientation + stroke planning for a 640×480 target (acceptance: ≤ 30 ms), beside the global-RBF
// orientation and the Hertzmann-1998 peer measured in the same run; plus the angular error of both
// orientation fields on synthetic shapes whose boundary tangent is known (counters, in degrees).

#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "easel/peers/hertzmann.hpp"
#include "easel/perception/orientation.hpp"
#include "easel/planning/stroke_planner.hpp"

namespace {

using namespace easel;

struct Target {
  cv::Mat mask, labels;
  planning::Palette palette;
};

// An object made of an ellipse and a bar, its colours in smooth bands (like a reduced photograph).
Target synthetic_target() {
  Target t;
  t.mask = cv::Mat(480, 640, CV_8UC1, cv::Scalar(0));
  cv::ellipse(t.mask, {300, 250}, {200, 150}, 20, 0, 360, cv::Scalar(255), cv::FILLED);
  cv::rectangle(t.mask, cv::Rect(420, 60, 160, 60), cv::Scalar(255), cv::FILLED);
  t.labels = cv::Mat(t.mask.size(), CV_8UC1, cv::Scalar(planning::kNoLabel));
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) {
      if (t.mask.at<unsigned char>(y, x) == 0) continue;
      const double v = 0.5 + 0.25 * std::sin(x / 37.0) + 0.25 * std::cos(y / 29.0 + x / 91.0);
      t.labels.at<unsigned char>(y, x) = static_cast<unsigned char>(std::min(7.0, v * 8.0));
    }
  }
  for (int c = 0; c < 8; ++c) {
    const auto v = static_cast<unsigned char>(30 + 28 * c);
    const cv::Vec3b rgb(v, static_cast<unsigned char>(255 - v), 128);
    t.palette.push_back({rgb, perception::srgb_to_lab(rgb)});
  }
  return t;
}

planning::CanvasMapping mapping_for(const cv::Mat& m) {
  return planning::fit_image_to_canvas(m.size(), m.cols * 0.5, m.rows * 0.5);
}

planning::StrokePlannerOptions planner_options() {
  planning::StrokePlannerOptions o;
  o.radii_mm = {4.0, 2.0, 1.0};  // 8, 4, 2 px
  return o;
}

void BM_OrientationAndPlanning640x480(benchmark::State& state) {
  const Target t = synthetic_target();
  const auto mapping = mapping_for(t.mask);
  std::size_t strokes = 0;
  for (auto _ : state) {
    const perception::WindowedOrientationField field(t.mask);
    const auto plan =
        planning::plan_strokes(t.labels, t.mask, t.palette, field, mapping, planner_options());
    strokes = plan.size();
    benchmark::DoNotOptimize(plan.data());
  }
  state.counters["strokes"] = static_cast<double>(strokes);
}
BENCHMARK(BM_OrientationAndPlanning640x480)->Unit(benchmark::kMillisecond);

void BM_WindowedOrientationBuild640x480(benchmark::State& state) {
  const Target t = synthetic_target();
  for (auto _ : state) {
    const perception::WindowedOrientationField field(t.mask);
    benchmark::DoNotOptimize(field.samples().data());
  }
}
BENCHMARK(BM_WindowedOrientationBuild640x480)->Unit(benchmark::kMillisecond);

// Peer: the same planning with the global RBF field (built once per iteration, M ≤ 1000 centres).
void BM_GlobalRbfOrientationAndPlanning640x480(benchmark::State& state) {
  const Target t = synthetic_target();
  const auto mapping = mapping_for(t.mask);
  for (auto _ : state) {
    const perception::GlobalRbfOrientationField field(t.mask);
    const auto plan =
        planning::plan_strokes(t.labels, t.mask, t.palette, field, mapping, planner_options());
    benchmark::DoNotOptimize(plan.data());
  }
}
BENCHMARK(BM_GlobalRbfOrientationAndPlanning640x480)->Unit(benchmark::kMillisecond);

// Peer: Hertzmann plans against the canvas it paints, so its time includes painting on the model.
void BM_HertzmannPlanAndPaint640x480(benchmark::State& state) {
  const Target t = synthetic_target();
  const auto mapping = mapping_for(t.mask);
  const cv::Mat reference =
      perception::lab_to_bgr(planning::target_lab(t.labels, t.mask, t.palette, {100.F, 0.F, 0.F}));
  for (auto _ : state) {
    planning::Canvas canvas(t.mask.size(), mapping.mm_per_px);
    const auto strokes =
        peers::hertzmann_paint(reference, t.mask, t.palette, mapping, {}, {}, canvas);
    benchmark::DoNotOptimize(strokes.data());
  }
}
BENCHMARK(BM_HertzmannPlanAndPaint640x480)->Unit(benchmark::kMillisecond);

// Mean axial angle (degrees) between the field's stroke direction and the true boundary tangent at
// mask pixels within `band` px of the boundary.
template <typename TangentAt>
double band_error(const cv::Mat& mask, double band, TangentAt true_tangent,
                  const perception::OrientationField& field) {
  cv::Mat dist;
  cv::distanceTransform(mask, dist, cv::DIST_L2, 5);
  double sum = 0.0;
  int n = 0;
  for (int y = 0; y < mask.rows; y += 2) {
    for (int x = 0; x < mask.cols; x += 2) {
      const float d = dist.at<float>(y, x);
      if (d <= 0.F || d > band) continue;
      const auto s = field.at({static_cast<double>(x), static_cast<double>(y)});
      sum += perception::axial_angle_difference(std::atan2(s.tangent.y, s.tangent.x),
                                                true_tangent(x, y));
      ++n;
    }
  }
  return sum / n * 180.0 / std::numbers::pi;
}

void angular_error(benchmark::State& state, bool ellipse) {
  cv::Mat mask(480, 640, CV_8UC1, cv::Scalar(0));
  const double a = 220, b = 130, cx = 320, cy = 240;
  if (ellipse) {
    cv::ellipse(mask, {320, 240}, {220, 130}, 0, 0, 360, cv::Scalar(255), cv::FILLED);
  } else {
    cv::rectangle(mask, cv::Rect(100, 110, 440, 260), cv::Scalar(255), cv::FILLED);
  }
  auto tangent = [&](int x, int y) {
    if (!ellipse) {
      // Nearest edge of the rectangle [100, 539] × [110, 369].
      const double dl = x - 100, dr = 539 - x, dt = y - 110, db = 369 - y;
      return std::min(dl, dr) < std::min(dt, db) ? std::numbers::pi / 2 : 0.0;
    }
    double best = 1e18, best_t = 0.0;
    for (int k = 0; k < 1440; ++k) {
      const double t = k * std::numbers::pi / 720.0;
      const double d = std::hypot(cx + a * std::cos(t) - x, cy + b * std::sin(t) - y);
      if (d < best) best = d, best_t = t;
    }
    return std::atan2(b * std::cos(best_t), -a * std::sin(best_t));
  };
  double windowed_near = 0, windowed_deep = 0, global_near = 0, global_deep = 0;
  for (auto _ : state) {
    const perception::WindowedOrientationField windowed(mask);
    const perception::GlobalRbfOrientationField global(mask);
    windowed_near = band_error(mask, 10.0, tangent, windowed);
    global_near = band_error(mask, 10.0, tangent, global);
    windowed_deep = band_error(mask, 40.0, tangent, windowed);
    global_deep = band_error(mask, 40.0, tangent, global);
  }
  state.counters["windowed_deg_10px"] = windowed_near;
  state.counters["global_deg_10px"] = global_near;
  state.counters["windowed_deg_40px"] = windowed_deep;
  state.counters["global_deg_40px"] = global_deep;
}
void BM_AngularErrorRectangle(benchmark::State& state) {
  angular_error(state, false);
}
void BM_AngularErrorEllipse(benchmark::State& state) {
  angular_error(state, true);
}
BENCHMARK(BM_AngularErrorRectangle)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_AngularErrorEllipse)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

// One OpenCV thread: the machine is shared, and the planner's time is single-threaded work anyway.
int main(int argc, char** argv) {
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
