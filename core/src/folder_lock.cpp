#include "easel/core/folder_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <system_error>
#include <utility>

namespace easel::core {
namespace {

std::system_error os_error(const std::string& what, const std::filesystem::path& file) {
  return {errno, std::generic_category(), what + " " + file.string()};
}

// The holder text is short; a lock file that grew (or is not ours) is shown by its start.
constexpr std::size_t kHolderBytes = 512;

std::string read_fd(int fd) {
  std::array<char, kHolderBytes> buf{};
  const ssize_t n = ::pread(fd, buf.data(), buf.size(), 0);
  std::string text = n > 0 ? std::string(buf.data(), static_cast<std::size_t>(n)) : std::string();
  while (!text.empty() && (text.back() == '\n' || text.back() == '\0')) {
    text.pop_back();
  }
  return text;
}

}  // namespace

FolderBusy::FolderBusy(const std::filesystem::path& file, std::string holder)
    : std::runtime_error(file.parent_path().string() + " is in use by another process" +
                         (holder.empty() ? std::string() : " (" + holder + ")") +
                         "; stop it first, or use another folder"),
      holder_(std::move(holder)) {}

FolderLock FolderLock::acquire(const std::filesystem::path& file, std::string_view holder) {
  // O_CLOEXEC: a program this process starts must not inherit (and so keep) the lock.
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw os_error("cannot open the lock file", file);
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    std::string current = read_fd(fd);
    ::close(fd);
    if (err == EWOULDBLOCK) {
      throw FolderBusy(file, std::move(current));
    }
    errno = err;
    throw os_error("cannot lock", file);
  }
  FolderLock lock(file, fd);
  lock.describe(holder);
  return lock;
}

std::string FolderLock::read_holder(const std::filesystem::path& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    return {};
  }
  std::string text = read_fd(fd);
  ::close(fd);
  return text;
}

void FolderLock::describe(std::string_view holder) {
  const std::string text = std::string(holder) + "\n";
  if (::ftruncate(fd_, 0) != 0 ||
      ::pwrite(fd_, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size())) {
    throw os_error("cannot write the lock file", file_);
  }
}

FolderLock::FolderLock(FolderLock&& other) noexcept
    : file_(std::move(other.file_)), fd_(std::exchange(other.fd_, -1)) {}

FolderLock& FolderLock::operator=(FolderLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) {
      ::close(fd_);
    }
    file_ = std::move(other.file_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) {
    ::close(fd_);  // closing the last descriptor releases the flock
  }
}

}  // namespace easel::core
