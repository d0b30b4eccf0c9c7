#pragma once
// Test helpers: scratch folders that clean up after themselves, and the evaluation data in ../shared.

#include <filesystem>
#include <optional>
#include <string>

namespace easel::testing {

/// A fresh, empty folder under the system temp directory, removed (recursively) on destruction.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& prefix = "easel-test");
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

/// The repository root (for bundled assets).
[[nodiscard]] std::filesystem::path source_dir();

/// The evaluation-data folder (EASEL_SHARED_DIR in the environment, else the repository's ../shared/data
/// parent), or nullopt when `relative` does not exist below it.
[[nodiscard]] std::optional<std::filesystem::path> shared_path(const std::string& relative);

}  // namespace easel::testing

/// Skips the current test with a clear message when ../shared/<relative> is absent; otherwise declares
/// `std::filesystem::path var` pointing at it.
#define EASEL_REQUIRE_SHARED(var, relative)                                                    \
  const auto var##_optional = ::easel::testing::shared_path(relative);                         \
  if (!var##_optional) {                                                                       \
    GTEST_SKIP() << "evaluation data ../shared/" << (relative)                                 \
                 << " is absent; set EASEL_SHARED_DIR to run this test";                       \
  }                                                                                            \
  const std::filesystem::path var = *var##_optional
