// CIFS (normal mode, default options) next to OpenCV's GrabCut (5 iterations, mask mode) on the
// same 640×480 images of the GrabCut set and the same band trimaps (ground truth eroded / dilated
// by r = 5, 10, 20: the protocol of `easel eval segment --trimap band:R`), one thread. Read the
// ratio of the two in one run; this machine's absolute times drift between runs.
//
//   ./build/release/bench/easel_segmentation_bench [--data DIR] [--no-retention]
//   --benchmark_repetitions=3
//   --benchmark_report_aggregates_only
//
// DIR defaults to $EASEL_SHARED_DIR/data/grabcut, else ../shared/data/grabcut next to the source
// tree; without it the benchmarks skip, saying so.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "bench_main.hpp"
#include "easel/peers/segmentation_peers.hpp"
#include "easel/perception/segmentation.hpp"
#include "segment_eval_support.hpp"

namespace {

namespace fs = std::filesystem;
namespace p = easel::perception;

fs::path g_data_dir = easel::bench::shared_data_dir("grabcut");
constexpr std::size_t kImages = 4;  // GrabCut needs ~1 s per image: a few keep a run short

struct Case {
  cv::Mat bgr;
  cv::Mat ground_truth;  // 0 background, 128 the unlabelled boundary, 255 foreground
};

// The first kImages 640×480 images of the set, by name.
const std::vector<Case>& cases() {
  static const std::vector<Case> loaded = [] {
    std::vector<Case> out;
    std::vector<fs::path> names;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(g_data_dir / "data_GT", ec))
      names.push_back(e.path());
    std::sort(names.begin(), names.end());
    for (const auto& image_path : names) {
      if (out.size() == kImages) break;
      const auto gt_path = g_data_dir / "boundary_GT" / image_path.stem().concat(".bmp");
      Case c{cv::imread(image_path.string(), cv::IMREAD_COLOR),
             cv::imread(gt_path.string(), cv::IMREAD_GRAYSCALE)};
      if (c.bgr.cols == 640 && c.bgr.rows == 480 && c.ground_truth.size() == c.bgr.size())
        out.push_back(std::move(c));
    }
    return out;
  }();
  return loaded;
}

template <typename Segmenter>
void run_over_cases(benchmark::State& state, Segmenter segment_one) {
  const auto& all = cases();
  if (all.empty()) {
    state.SkipWithError(
        ("no 640x480 GrabCut images under " + g_data_dir.string() + " (pass --data DIR): skipped")
            .c_str());
    return;
  }
  std::vector<cv::Mat> trimaps;
  for (const auto& c : all)
    trimaps.push_back(
        easel::cli::segeval::band_trimap(c.ground_truth, static_cast<int>(state.range(0))));
  cv::setNumThreads(1);
  for (auto _ : state) {
    for (std::size_t i = 0; i < all.size(); ++i) {
      cv::Mat mask = segment_one(all[i].bgr, trimaps[i]);
      benchmark::DoNotOptimize(mask.data);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(all.size()));
  state.counters["ms_per_image"] = benchmark::Counter(
      static_cast<double>(all.size()) * 1e-3,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_Cifs(benchmark::State& state) {
  const p::SegmentationOptions options;
  run_over_cases(state, [&](const cv::Mat& bgr, const cv::Mat& trimap) {
    return p::segment(bgr, trimap, options).mask;
  });
}
BENCHMARK(BM_Cifs)
    ->Arg(5)
    ->Arg(10)
    ->Arg(20)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

void BM_GrabCut(benchmark::State& state) {
  run_over_cases(state, [](const cv::Mat& bgr, const cv::Mat& trimap) {
    return easel::peers::grabcut_segment(bgr, trimap);
  });
}
BENCHMARK(BM_GrabCut)
    ->Arg(5)
    ->Arg(10)
    ->Arg(20)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

}  // namespace

int main(int argc, char** argv) {
  return easel::bench::run_benchmarks(argc, argv, g_data_dir);
}
