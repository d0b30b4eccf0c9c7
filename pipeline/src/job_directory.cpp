#include "easel/pipeline/job_directory.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <exception>
#include <fstream>
#include <functional>
#include <future>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "easel/core/json_reader.hpp"

namespace easel::pipeline {
namespace {

[[noreturn]] void fail(const std::string& what, const std::filesystem::path& p) {
  throw std::runtime_error(what + " '" + p.string() + "': " + std::strerror(errno));
}

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) {
      ::close(fd_);
    }
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  [[nodiscard]] int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

void sync_folder(const std::filesystem::path& dir) {
  const Fd dir_fd(::open(dir.c_str(), O_RDONLY | O_DIRECTORY));
  if (dir_fd.get() >= 0) {
    (void)::fsync(dir_fd.get());
  }
}

}  // namespace

// write_file_atomic's temporary: ".<name>" + kTemporaryMark + six mkstemp characters.
constexpr std::string_view kTemporaryMark = ".tmp-";
constexpr std::size_t kTemporaryRandom = 6;

void write_file_atomic(const std::filesystem::path& path, std::span<const unsigned char> bytes,
                       FolderSync folder) {
  const auto dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  // Built by appending: GCC 12 at -O3 warns falsely (-Wrestrict) on chained string concatenation.
  std::string leaf(".");
  leaf.append(path.filename().string())
      .append(kTemporaryMark)
      .append(std::string(kTemporaryRandom, 'X'));
  const std::string tmpl = (dir / leaf).string();
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  Fd fd(::mkstemp(name.data()));
  if (fd.get() < 0) {
    fail("cannot create a temporary file for", path);
  }
  const std::filesystem::path tmp(name.data());
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd.get(), bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      const int saved = errno;
      ::unlink(tmp.c_str());
      errno = saved;
      fail("cannot write", path);
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd.get()) != 0 || ::close(fd.release()) != 0) {
    const int saved = errno;
    ::unlink(tmp.c_str());
    errno = saved;
    fail("cannot flush", path);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int saved = errno;
    ::unlink(tmp.c_str());
    errno = saved;
    fail("cannot rename into place", path);
  }
  if (folder == FolderSync::now) {
    sync_folder(dir);
  }
}

void write_file_atomic(const std::filesystem::path& path, const std::string& text,
                       FolderSync folder) {
  write_file_atomic(
      path, std::span(reinterpret_cast<const unsigned char*>(text.data()), text.size()), folder);
}

std::size_t remove_unfinished_writes(const std::filesystem::path& dir) {
  std::size_t removed = 0;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const auto mark = name.rfind(kTemporaryMark);
    if (name.front() == '.' && mark != std::string::npos &&
        name.size() == mark + kTemporaryMark.size() + kTemporaryRandom &&
        entry.is_regular_file(ec) && std::filesystem::remove(entry.path(), ec)) {
      ++removed;
    }
  }
  return removed;
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error("cannot open '" + path.string() + "'");
  }
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) {
    throw std::runtime_error("cannot read '" + path.string() + "'");
  }
  return s.str();
}

bool is_valid_artifact_name(const std::string& name) {
  if (name.empty() || name.size() > 128 || name.front() == '.') {
    return false;
  }
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) {
      return false;
    }
  }
  return true;
}

JobDirectory::JobDirectory(std::filesystem::path root) : root_(std::move(root)) {
  std::filesystem::create_directories(root_);
}

std::filesystem::path JobDirectory::path(const std::string& name) const {
  if (!is_valid_artifact_name(name)) {
    throw std::invalid_argument("invalid artifact name '" + name + "'");
  }
  return root_ / name;
}

bool JobDirectory::has(const std::string& name) const {
  // An image still being written behind the stage is there for the stage's own reads.
  return image_cache_.contains(name) || std::filesystem::exists(path(name));
}

namespace {

// Adds the wall time of its scope to `total_ms`, under `mutex`.
class Timed {
 public:
  Timed(double& total_ms, std::mutex& mutex) : total_ms_(total_ms), mutex_(mutex) {}
  Timed(const Timed&) = delete;
  Timed& operator=(const Timed&) = delete;
  ~Timed() {
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0_).count();
    const std::lock_guard lock(mutex_);
    total_ms_ += ms;
  }

 private:
  double& total_ms_;
  std::mutex& mutex_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

}  // namespace

void JobDirectory::encode_and_write(const std::string& name, const cv::Mat& image,
                                    std::vector<unsigned char>& buf, FolderSync folder) {
  const auto p = path(name);
  const auto t0 = std::chrono::steady_clock::now();
  if (image.empty() || !cv::imencode(p.extension().string(), image, buf)) {
    throw std::runtime_error("cannot encode artifact '" + name + "'");
  }
  const auto t1 = std::chrono::steady_clock::now();
  write_file_atomic(p, buf, folder);
  const auto t2 = std::chrono::steady_clock::now();
  const std::lock_guard lock(io_mutex_);
  io_.encode_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
  io_.write_ms += std::chrono::duration<double, std::milli>(t2 - t1).count();
}

void JobDirectory::write_encoded(const std::string& name, const std::string& encoded,
                                 FolderSync folder) {
  const Timed t(io_.write_ms, io_mutex_);
  write_file_atomic(path(name), encoded, folder);
}

void JobDirectory::write_now_or_behind(std::function<void(FolderSync)> write) {
  if (!write_behind_) {
    write(FolderSync::now);
    return;
  }
  writes_.push_back(
      std::async(std::launch::async, [write = std::move(write)] { write(FolderSync::by_caller); }));
}

void JobDirectory::write_image(const std::string& name, const cv::Mat& image) {
  (void)path(name);  // an invalid name is the caller's error, here and now
  const cv::Mat kept = image.clone();
  image_cache_[name] = kept;
  // Room for the encoded bytes is taken here, by the caller's thread: its heap is the one marked
  // for huge pages (perception::retain_freed_memory), where a writing thread's own arena would
  // fault the growing buffer in 4 KiB at a time. A PNG seldom exceeds its raw pixels; when it
  // does, the vector grows as usual.
  auto buf = std::make_shared<std::vector<unsigned char>>();
  buf->reserve(image.total() * image.elemSize() + static_cast<std::size_t>(image.rows) + 4096);
  // The clone is never written to again: a thread may read it while the caller reads the cache.
  write_now_or_behind(
      [this, name, kept, buf](FolderSync folder) { encode_and_write(name, kept, *buf, folder); });
}

void JobDirectory::write_image(const std::string& name, const cv::Mat& image, std::string encoded) {
  (void)path(name);
  image_cache_[name] = image.clone();
  write_now_or_behind([this, name, bytes = std::move(encoded)](FolderSync folder) {
    write_encoded(name, bytes, folder);
  });
}

void JobDirectory::finish_writes() {
  std::exception_ptr first;
  const bool wrote = !writes_.empty();
  for (auto& w : writes_) {
    try {
      w.get();
    } catch (...) {
      if (!first) {
        first = std::current_exception();
      }
    }
  }
  writes_.clear();
  if (first) {
    std::rethrow_exception(first);
  }
  if (wrote) {
    const Timed t(io_.write_ms, io_mutex_);
    sync_folder(root_);
  }
}

JobDirectory::~JobDirectory() {
  // A destructor cannot report: run_job finishes the writes itself and reports their errors.
  try {
    finish_writes();
  } catch (...) {  // NOLINT(bugprone-empty-catch)
  }
}

JobDirectory::IoTimes JobDirectory::io_times() const {
  const std::lock_guard lock(io_mutex_);
  return io_;
}

cv::Mat JobDirectory::read_image(const std::string& name) const {
  if (auto it = image_cache_.find(name); it != image_cache_.end()) {
    return it->second;
  }
  const auto p = path(name);
  const Timed t(io_.read_ms, io_mutex_);
  cv::Mat m = cv::imread(p.string(), cv::IMREAD_UNCHANGED);
  if (m.empty()) {
    throw std::runtime_error("cannot read artifact '" + name + "' from " + p.string());
  }
  image_cache_[name] = m;
  return m;
}

void JobDirectory::write_json(const std::string& name, const nlohmann::json& value) {
  std::string text;
  {
    const Timed t(io_.encode_ms, io_mutex_);
    text = value.dump(2) + "\n";
  }
  const Timed t(io_.write_ms, io_mutex_);
  write_file_atomic(path(name), text);
}

namespace {
// strokes.json of a large plan is a few MiB; nothing a stage writes comes near this.
constexpr std::size_t kMaxJsonArtifactBytes = 256U << 20;
}  // namespace

nlohmann::json JobDirectory::read_json(const std::string& name) const {
  const Timed t(io_.read_ms, io_mutex_);
  const std::string text = read_file(path(name));
  try {
    // Written by the stages, but a job folder is the user's to edit: read as untrusted.
    return core::read_json(text, {.max_bytes = kMaxJsonArtifactBytes, .max_depth = 32});
  } catch (const core::JsonError& e) {
    throw std::runtime_error("artifact '" + name + "' is not valid JSON: " + e.what());
  }
}

void JobDirectory::write_text(const std::string& name, const std::string& text) {
  const Timed t(io_.write_ms, io_mutex_);
  write_file_atomic(path(name), text);
}

std::string JobDirectory::read_text(const std::string& name) const {
  return read_file(path(name));
}

}  // namespace easel::pipeline
