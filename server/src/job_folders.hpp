#pragma once
// Where a job's files are: its uploads and the pipeline's work folder, in the data directory or in
// the folder every node of a fleet shares (--jobs-dir).

#include <filesystem>
#include <string>

#include "easel/server/options.hpp"

namespace easel::server {

[[nodiscard]] inline std::filesystem::path jobs_root(const ServerOptions& options) {
  return options.fleet.jobs_dir.empty() ? options.data_dir / "jobs" : options.fleet.jobs_dir;
}

[[nodiscard]] inline std::filesystem::path uploads_dir(const ServerOptions& options,
                                                       const std::string& id) {
  return jobs_root(options) / id / "uploads";
}

[[nodiscard]] inline std::filesystem::path work_dir(const ServerOptions& options,
                                                    const std::string& id) {
  return jobs_root(options) / id / "work";
}

}  // namespace easel::server
