// The job a user runs, not its kernels: pipeline::run_job on the bundled sample (stereo pair,
// empty scene, calibration; 640x480) from ingest to plan — every stage the default job has but
// paint — into a fresh job directory each time, every artifact written and fsynced as in a real
// job. Per stage: its wall time from the manifest and the part of it spent encoding, writing and
// reading files (io_ms), as counters; "to_strokes_ms" is their sum, "job_ms" the whole run_job
// call (inputs read, checked and decoded included). In the same run, the kernels alone (disparity
// of the rectified pair) for the ratio docs/performance.md reports. The job runs with OpenCV's
// pool at one thread and at two (the argument): what the second core buys per stage. Memory is
// kept for reuse and the heap marked for huge pages as the easel binary does at start
// (`--no-retention` leaves glibc's defaults: every stage's buffers fresh pages again).
//
//   ./build/release/bench/easel_job_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only

#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <opencv2/core/utility.hpp>
#include <string>

#include "bench_main.hpp"
#include "easel/perception/disparity.hpp"
#include "easel/pipeline/job.hpp"
#include "easel/pipeline/job_directory.hpp"
#include "easel/pipeline/observer.hpp"

namespace {

namespace fs = std::filesystem;
using easel::pipeline::JobInputs;

JobInputs sample() {
  const fs::path dir = fs::path(EASEL_SOURCE_DIR) / "assets" / "samples" / "vase";
  JobInputs in;
  in.left = dir / "left.jpg";
  in.right = dir / "right.jpg";
  in.background_left = dir / "background_left.jpg";
  in.background_right = dir / "background_right.jpg";
  in.calibration = dir / "stereo.yml";
  return in;
}

easel::pipeline::StageList stages_to_plan() {
  auto stages = easel::pipeline::default_stages();
  std::erase_if(stages, [](const auto& s) { return s->name() == "paint"; });
  return stages;
}

void BM_JobToStrokes(benchmark::State& state) {
  const int threads_before = cv::getNumThreads();
  cv::setNumThreads(static_cast<int>(state.range(0)));
  const JobInputs in = sample();
  const fs::path out = fs::temp_directory_path() / "easel-job-bench";
  easel::pipeline::Observer quiet;
  easel::pipeline::RunOptions options;
  options.resume = false;
  options.force = true;
  std::map<std::string, double> stage_ms, io_ms;
  double to_strokes = 0.0, job = 0.0;
  for (auto _ : state) {
    auto stages = stages_to_plan();
    const auto t0 = std::chrono::steady_clock::now();
    const auto result = easel::pipeline::run_job(in, stages, out, quiet, options);
    job += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!result.succeeded()) {
      state.SkipWithError(result.error.c_str());
      break;
    }
    for (const auto& s : result.manifest.stages) {
      if (!s.ms) continue;
      stage_ms[s.name] += *s.ms;
      to_strokes += *s.ms;
      if (s.io_ms) io_ms[s.name] += s.io_ms->encode_ms + s.io_ms->write_ms + s.io_ms->read_ms;
    }
  }
  const auto n = static_cast<double>(state.iterations());
  for (const auto& [name, ms] : stage_ms) {
    state.counters[name + "_ms"] = ms / n;
    state.counters[name + "_io_ms"] = io_ms[name] / n;
  }
  state.counters["to_strokes_ms"] = to_strokes / n;
  state.counters["job_ms"] = job / n;
  fs::remove_all(out);
  cv::setNumThreads(threads_before);
}
BENCHMARK(BM_JobToStrokes)
    ->ArgName("threads")
    ->Arg(2)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);

// The disparity kernel on the job's own rectified pair, for the stage/kernel ratio.
void BM_DisparityKernelOnTheSample(benchmark::State& state) {
  const fs::path out = fs::temp_directory_path() / "easel-job-bench-kernel";
  {
    auto stages = stages_to_plan();
    easel::pipeline::Observer quiet;
    easel::pipeline::RunOptions options;
    options.resume = false;
    options.force = true;
    (void)easel::pipeline::run_job(sample(), stages, out, quiet, options);
  }
  const easel::pipeline::JobDirectory dir(out);
  const cv::Mat left = dir.read_image("view.png");
  const cv::Mat right = dir.read_image("rectified_right.png");
  for (auto _ : state)
    benchmark::DoNotOptimize(easel::perception::compute_disparity(left, right));
  fs::remove_all(out);
}
BENCHMARK(BM_DisparityKernelOnTheSample)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path no_data;
  return easel::bench::run_benchmarks(argc, argv, no_data);
}
