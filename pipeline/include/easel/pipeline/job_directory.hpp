#pragma once
// A job's folder of named artifacts. Every write is atomic (temporary file in the same folder, fsync,
// rename, fsync of the folder), so a reader — or a restart after a crash — sees either the old file or
// the new one, never half of one.

#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <span>
#include <string>

#include <nlohmann/json.hpp>

namespace easel::pipeline {

/// Writes `bytes` to `path` atomically. Throws std::runtime_error with the path and errno text.
void write_file_atomic(const std::filesystem::path& path, std::span<const unsigned char> bytes);
void write_file_atomic(const std::filesystem::path& path, const std::string& text);

/// Reads a whole file; throws std::runtime_error naming the path when it cannot.
[[nodiscard]] std::string read_file(const std::filesystem::path& path);

/// Artifact names are plain file names: [A-Za-z0-9_.-], not starting with '.', at most 128 characters.
[[nodiscard]] bool is_valid_artifact_name(const std::string& name);

class JobDirectory {
 public:
  /// Creates the folder (and parents) if needed.
  explicit JobDirectory(std::filesystem::path root);

  [[nodiscard]] const std::filesystem::path& root() const { return root_; }
  [[nodiscard]] std::filesystem::path path(const std::string& name) const;
  [[nodiscard]] bool has(const std::string& name) const;

  /// Encodes by extension (.png, .jpg, .tiff, ...); keeps the decoded image in memory for later reads.
  void write_image(const std::string& name, const cv::Mat& image);
  /// Reads with IMREAD_UNCHANGED (8- and 16-bit PNGs come back as written).
  [[nodiscard]] cv::Mat read_image(const std::string& name) const;

  void write_json(const std::string& name, const nlohmann::json& value);
  [[nodiscard]] nlohmann::json read_json(const std::string& name) const;

  void write_text(const std::string& name, const std::string& text);
  [[nodiscard]] std::string read_text(const std::string& name) const;

 private:
  std::filesystem::path root_;
  mutable std::map<std::string, cv::Mat> image_cache_;
};

}  // namespace easel::pipeline
