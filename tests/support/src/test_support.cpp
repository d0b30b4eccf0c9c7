#include "easel/testing/test_support.hpp"

#include <cstdlib>
#include <random>
#include <stdexcept>

namespace easel::testing {

ScratchDir::ScratchDir(const std::string& prefix) {
  std::random_device rd;
  const auto base = std::filesystem::temp_directory_path();
  for (int attempt = 0; attempt < 100; ++attempt) {
    auto candidate = base / (prefix + "-" + std::to_string(rd()));
    if (std::filesystem::create_directory(candidate)) {
      path_ = candidate;
      return;
    }
  }
  throw std::runtime_error("ScratchDir: could not create a unique folder under " + base.string());
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::filesystem::path source_dir() { return EASEL_SOURCE_DIR; }

std::optional<std::filesystem::path> shared_path(const std::string& relative) {
  const char* env = std::getenv("EASEL_SHARED_DIR");
  const std::filesystem::path root = env != nullptr ? std::filesystem::path(env)
                                                    : std::filesystem::path(EASEL_SHARED_DIR_DEFAULT);
  auto p = root / relative;
  if (std::filesystem::exists(p)) return p;
  return std::nullopt;
}

}  // namespace easel::testing
