// sub-MDC+K (the library default: colour cells; and per pixel) next to Wu's quantizer and
// libimagequant (default speed) on the same 640×480 centre crops of the first Kodak images, from
// the 8-bit BGR image to palette + per-pixel labels, one thread: the timing protocol of `easel eval
// colour` (docs/perception-colour.md), as a benchmark. Read the ratios within one run.
//
//   ./build/release/bench/easel_colour_bench [--data DIR] [--no-retention]
//   --benchmark_repetitions=3 --benchmark_report_aggregates_only
//
// DIR defaults to $EASEL_SHARED_DIR/data/kodak, else ../shared/data/kodak next to the source tree;
// without it the benchmarks skip, saying so.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "bench_main.hpp"
#include "easel/peers/colour_peers.hpp"
#include "easel/perception/colour_reduction.hpp"

namespace {

namespace fs = std::filesystem;
namespace p = easel::perception;

fs::path g_data_dir = easel::bench::shared_data_dir("kodak");
constexpr std::size_t kImages = 6;

// The first kImages images by name, landscape, centre-cropped to 640×480.
const std::vector<cv::Mat>& images() {
  static const std::vector<cv::Mat> loaded = [] {
    std::vector<cv::Mat> out;
    std::vector<fs::path> names;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(g_data_dir, ec))
      names.push_back(e.path());
    std::sort(names.begin(), names.end());
    for (const auto& name : names) {
      if (out.size() == kImages) break;
      cv::Mat img = cv::imread(name.string(), cv::IMREAD_COLOR);
      if (img.empty()) continue;
      if (img.rows > img.cols) cv::rotate(img, img, cv::ROTATE_90_CLOCKWISE);
      if (img.cols < 640 || img.rows < 480) continue;
      out.push_back(img(cv::Rect((img.cols - 640) / 2, (img.rows - 480) / 2, 640, 480)).clone());
    }
    return out;
  }();
  return loaded;
}

template <typename Quantizer>
void run_over_images(benchmark::State& state, Quantizer quantize_one) {
  const auto& all = images();
  if (all.empty()) {
    state.SkipWithError(
        ("no Kodak images under " + g_data_dir.string() + " (pass --data DIR): skipped").c_str());
    return;
  }
  cv::setNumThreads(1);
  const int k = static_cast<int>(state.range(0));
  for (auto _ : state) {
    for (const cv::Mat& img : all) {
      const std::vector<std::uint8_t> labels = quantize_one(img, k);
      benchmark::DoNotOptimize(labels.data());
    }
  }
  state.counters["ms_per_image"] = benchmark::Counter(
      static_cast<double>(all.size()) * 1e-3,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_SubMdcCells(benchmark::State& state) {
  const p::ColourReductionOptions options;  // the library default: colour cells, CIELAB
  run_over_images(state, [&](const cv::Mat& img, int k) {
    p::ColourReductionOptions o = options;
    o.k = k;
    return p::cluster_and_label(img, cv::Mat(), o).labels;
  });
}

void BM_SubMdcPerPixel(benchmark::State& state) {
  run_over_images(state, [](const cv::Mat& img, int k) {
    p::ColourReductionOptions o;
    o.k = k;
    o.colour_cells = false;
    return p::cluster_and_label(img, cv::Mat(), o).labels;
  });
}

void BM_Wu(benchmark::State& state) {
  run_over_images(
      state, [](const cv::Mat& img, int k) { return easel::peers::wu_quantize(img, k).labels; });
}

void BM_LibimagequantDefault(benchmark::State& state) {
  run_over_images(state, [](const cv::Mat& img, int k) {
    return easel::peers::libimagequant_quantize(img, k).labels;
  });
}

BENCHMARK(BM_SubMdcCells)->Arg(16)->Arg(64)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_SubMdcPerPixel)
    ->Arg(16)
    ->Arg(64)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();
BENCHMARK(BM_Wu)->Arg(16)->Arg(64)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_LibimagequantDefault)
    ->Arg(16)
    ->Arg(64)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

}  // namespace

int main(int argc, char** argv) {
  return easel::bench::run_benchmarks(argc, argv, g_data_dir);
}
