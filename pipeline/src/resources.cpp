#include "easel/pipeline/resources.hpp"

#include <cstdlib>
#include <stdexcept>
#include <system_error>

namespace easel::pipeline {
namespace {

std::filesystem::path executable_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path{} : exe.parent_path();
}

}  // namespace

std::vector<std::filesystem::path> resource_search_path() {
  std::vector<std::filesystem::path> roots;
  if (const char* env = std::getenv("EASEL_RESOURCE_DIR"); env != nullptr && *env != '\0') {
    roots.emplace_back(env);
  }
  if (const auto exe = executable_dir(); !exe.empty()) {
    roots.push_back(exe.parent_path() / "share" / "easel");
  }
  roots.emplace_back(EASEL_SOURCE_DIR);
  return roots;
}

std::filesystem::path find_resource(const std::filesystem::path& relative) {
  std::string looked;
  for (const auto& root : resource_search_path()) {
    const auto candidate = root / relative;
    std::error_code ec;
    if (std::filesystem::exists(candidate, ec)) return candidate;
    looked += (looked.empty() ? "" : ", ") + candidate.string();
  }
  throw std::runtime_error("resource '" + relative.string() + "' not found (looked in: " + looked +
                           "; set EASEL_RESOURCE_DIR to a folder that holds it)");
}

}  // namespace easel::pipeline
