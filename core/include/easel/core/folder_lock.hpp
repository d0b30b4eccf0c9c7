#pragma once
// One process per folder: an exclusive advisory lock (flock) on a lock file inside it, held for
// the lock object's life and released by the kernel when the process ends in any way, so a crash
// never leaves a stale lock behind.
//
//   auto lock = easel::core::FolderLock::acquire(data_dir / "easel.lock", "easel serve pid 4242");
//   lock.describe("easel serve pid 4242 port 8080");   // once more is known
//
// A second acquire on the same file, from this process or another, throws FolderBusy with the
// holder's own description.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace easel::core {

/// The folder is locked by someone else; holder() is what the holder wrote (may be empty).
class FolderBusy : public std::runtime_error {
 public:
  FolderBusy(const std::filesystem::path& file, std::string holder);
  [[nodiscard]] const std::string& holder() const { return holder_; }

 private:
  std::string holder_;
};

class FolderLock {
 public:
  /// Creates `file` if needed, locks it without waiting and writes `holder` into it (plus a
  /// newline). Throws FolderBusy when another lock holds it, std::system_error when the file cannot
  /// be created or locked for another reason.
  [[nodiscard]] static FolderLock acquire(const std::filesystem::path& file,
                                          std::string_view holder);

  /// The holder text of `file`, or "" when it is absent or empty (for messages and status).
  [[nodiscard]] static std::string read_holder(const std::filesystem::path& file);

  /// Replaces the holder text.
  void describe(std::string_view holder);

  FolderLock(FolderLock&& other) noexcept;
  FolderLock& operator=(FolderLock&& other) noexcept;
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  ~FolderLock();  ///< releases the lock (the file stays: removing it would race a new holder)

  [[nodiscard]] const std::filesystem::path& file() const { return file_; }

 private:
  FolderLock(std::filesystem::path file, int fd) : file_(std::move(file)), fd_(fd) {}
  std::filesystem::path file_;
  int fd_ = -1;
};

}  // namespace easel::core
