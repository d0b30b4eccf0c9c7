#include "easel/pipeline/job_directory.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>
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
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  [[nodiscard]] int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

}  // namespace

void write_file_atomic(const std::filesystem::path& path, std::span<const unsigned char> bytes) {
  const auto dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  // Built by appending: GCC 12 at -O3 warns falsely (-Wrestrict) on chained string concatenation.
  std::string leaf(".");
  leaf.append(path.filename().string()).append(".tmp-XXXXXX");
  const std::string tmpl = (dir / leaf).string();
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  Fd fd(::mkstemp(name.data()));
  if (fd.get() < 0) fail("cannot create a temporary file for", path);
  const std::filesystem::path tmp(name.data());
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd.get(), bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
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
  const Fd dir_fd(::open(dir.c_str(), O_RDONLY | O_DIRECTORY));
  if (dir_fd.get() >= 0) (void)::fsync(dir_fd.get());
}

void write_file_atomic(const std::filesystem::path& path, const std::string& text) {
  write_file_atomic(path,
                    std::span(reinterpret_cast<const unsigned char*>(text.data()), text.size()));
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open '" + path.string() + "'");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw std::runtime_error("cannot read '" + path.string() + "'");
  return s.str();
}

bool is_valid_artifact_name(const std::string& name) {
  if (name.empty() || name.size() > 128 || name.front() == '.') return false;
  for (const char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) return false;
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
  return std::filesystem::exists(path(name));
}

void JobDirectory::write_image(const std::string& name, const cv::Mat& image) {
  const auto p = path(name);
  std::vector<unsigned char> buf;
  if (image.empty() || !cv::imencode(p.extension().string(), image, buf)) {
    throw std::runtime_error("cannot encode artifact '" + name + "'");
  }
  write_file_atomic(p, buf);
  image_cache_[name] = image.clone();
}

cv::Mat JobDirectory::read_image(const std::string& name) const {
  if (auto it = image_cache_.find(name); it != image_cache_.end()) return it->second;
  const auto p = path(name);
  cv::Mat m = cv::imread(p.string(), cv::IMREAD_UNCHANGED);
  if (m.empty()) throw std::runtime_error("cannot read artifact '" + name + "' from " + p.string());
  image_cache_[name] = m;
  return m;
}

void JobDirectory::write_json(const std::string& name, const nlohmann::json& value) {
  write_file_atomic(path(name), value.dump(2) + "\n");
}

namespace {
// strokes.json of a large plan is a few MiB; nothing a stage writes comes near this.
constexpr std::size_t kMaxJsonArtifactBytes = 256U << 20;
}  // namespace

nlohmann::json JobDirectory::read_json(const std::string& name) const {
  const std::string text = read_file(path(name));
  try {
    // Written by the stages, but a job folder is the user's to edit: read as untrusted.
    return core::read_json(text, {.max_bytes = kMaxJsonArtifactBytes, .max_depth = 32});
  } catch (const core::JsonError& e) {
    throw std::runtime_error("artifact '" + name + "' is not valid JSON: " + e.what());
  }
}

void JobDirectory::write_text(const std::string& name, const std::string& text) {
  write_file_atomic(path(name), text);
}

std::string JobDirectory::read_text(const std::string& name) const {
  return read_file(path(name));
}

}  // namespace easel::pipeline
