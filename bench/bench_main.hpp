#pragma once
// What the data-driven benchmarks share: where ../shared's evaluation data is, and a main() that
// takes --data DIR and --no-retention before handing the rest to Google Benchmark.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

#include "easel/perception/memory_retention.hpp"

namespace easel::bench {

/// $EASEL_SHARED_DIR/data/<name> (as the tests read it), else ../shared/data/<name> next to the
/// source tree (EASEL_SOURCE_DIR).
inline std::filesystem::path shared_data_dir(const char* name) {
  const char* shared = std::getenv("EASEL_SHARED_DIR");
  const std::filesystem::path root =
      shared != nullptr ? std::filesystem::path(shared)
                        : std::filesystem::path(EASEL_SOURCE_DIR) / ".." / "shared";
  return root / "data" / name;
}

/// Runs the registered benchmarks. `--data DIR` replaces `data_dir`; memory is kept for reuse as
/// the easel binary does (every method gets it) unless `--no-retention` is given.
inline int run_benchmarks(int argc, char** argv, std::filesystem::path& data_dir) {
  bool retain = true;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--data") == 0 && i + 1 < argc) {
      data_dir = argv[++i];
    } else if (std::strcmp(argv[i], "--no-retention") == 0) {
      retain = false;
    } else {
      rest.push_back(argv[i]);
    }
  }
  if (retain && !easel::perception::retain_freed_memory()) {
    std::fprintf(stderr, "memory retention unavailable\n");
  }
  int rest_count = static_cast<int>(rest.size());
  benchmark::Initialize(&rest_count, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace easel::bench
