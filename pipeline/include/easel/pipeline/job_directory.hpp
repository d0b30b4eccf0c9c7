#pragma once
// A job's folder of named artifacts. Every write is atomic (temporary file in the same folder,
// fsync, rename, fsync of the folder), so a reader — or a restart after a crash — sees either the
// old file or the new one, never half of one.

#include <filesystem>
#include <functional>
#include <future>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <vector>

namespace easel::pipeline {

/// Writes `bytes` to `path` atomically. Throws std::runtime_error with the path and errno text.
/// When the folder's entry for a new file is flushed: at once (fsync of the folder after the
/// rename), or by the caller later — one fsync of the folder covers every rename before it, so a
/// stage that writes several files flushes its folder once, before it is recorded as finished.
enum class FolderSync { now, by_caller };

void write_file_atomic(const std::filesystem::path& path, std::span<const unsigned char> bytes,
                       FolderSync folder = FolderSync::now);
void write_file_atomic(const std::filesystem::path& path, const std::string& text,
                       FolderSync folder = FolderSync::now);
/// Removes the temporary files of atomic writes a killed process left in `dir` (never an artifact:
/// their names start with '.'); returns how many. Only for a folder no other process writes in.
std::size_t remove_unfinished_writes(const std::filesystem::path& dir);

/// Reads a whole file; throws std::runtime_error naming the path when it cannot.
[[nodiscard]] std::string read_file(const std::filesystem::path& path);

/// Artifact names are plain file names: [A-Za-z0-9_.-], not starting with '.', at most 128
/// characters.
[[nodiscard]] bool is_valid_artifact_name(const std::string& name);

class JobDirectory {
 public:
  /// Creates the folder (and parents) if needed.
  explicit JobDirectory(std::filesystem::path root);

  [[nodiscard]] const std::filesystem::path& root() const { return root_; }
  [[nodiscard]] std::filesystem::path path(const std::string& name) const;
  [[nodiscard]] bool has(const std::string& name) const;

  /// Encodes by extension (.png, .jpg, .tiff, ...); keeps the decoded image in memory for later
  /// reads. With write-behind on, the encoding and the atomic write run on a thread of their own
  /// while the caller goes on; finish_writes() waits for them.
  void write_image(const std::string& name, const cv::Mat& image);
  /// The same with the image's bytes already encoded (an upload stored as it came): `encoded` is
  /// written as it is and must decode (IMREAD_UNCHANGED) to `image`.
  void write_image(const std::string& name, const cv::Mat& image, std::string encoded);
  /// Reads with IMREAD_UNCHANGED (8- and 16-bit PNGs come back as written).
  [[nodiscard]] cv::Mat read_image(const std::string& name) const;

  void write_json(const std::string& name, const nlohmann::json& value);
  [[nodiscard]] nlohmann::json read_json(const std::string& name) const;

  void write_text(const std::string& name, const std::string& text);
  [[nodiscard]] std::string read_text(const std::string& name) const;

  /// Images written from now on are encoded and written beside the caller (run_job turns this on
  /// while a stage runs and finishes the writes before it records the stage as finished).
  void set_write_behind(bool on) { write_behind_ = on; }
  /// Waits for every image write still running and flushes the folder once for them all; throws
  /// the first one's error (the others have ended too). Also run by the destructor, which swallows
  /// errors.
  void finish_writes();
  ~JobDirectory();
  JobDirectory(const JobDirectory&) = delete;
  JobDirectory& operator=(const JobDirectory&) = delete;

  /// Wall time spent in this directory's files since it was made: what a stage's `ms` holds
  /// besides its computing (run_job records the difference per stage, `easel run --timings`).
  struct IoTimes {
    double encode_ms = 0.0;  ///< images to PNG/JPEG bytes, JSON to text (summed over threads)
    double write_ms = 0.0;   ///< atomic writes: temporary file, fsync, rename (summed over threads)
    double read_ms = 0.0;    ///< files read and decoded (not the images kept in memory)
  };
  [[nodiscard]] IoTimes io_times() const;

 private:
  /// Encodes into `buf` (its capacity reused: no reallocation while the encoder appends).
  void encode_and_write(const std::string& name, const cv::Mat& image,
                        std::vector<unsigned char>& buf, FolderSync folder);
  void write_encoded(const std::string& name, const std::string& encoded, FolderSync folder);
  /// Runs `write` here (flushing the folder) or, with write-behind on, on a thread of its own
  /// (finish_writes flushes the folder once for them all).
  void write_now_or_behind(std::function<void(FolderSync)> write);

  std::filesystem::path root_;
  mutable std::map<std::string, cv::Mat> image_cache_;
  mutable std::mutex io_mutex_;  // io_ is added to by the writing threads
  mutable IoTimes io_;
  bool write_behind_ = false;
  std::vector<std::future<void>> writes_;
};

}  // namespace easel::pipeline
