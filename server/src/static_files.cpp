#include "static_files.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <system_error>

#include "easel/pipeline/resources.hpp"

namespace easel::server {
namespace fs = std::filesystem;
namespace http = boost::beast::http;

namespace {

constexpr std::size_t kMaxPathBytes = 512;
constexpr std::size_t kMaxSegments = 16;

// The page's own files change with every checkout and carry no version in their URL: browsers must
// revalidate (cheap, thanks to the ETag). node_modules files only change with package-lock.json.
constexpr const char* kRevalidate = "no-cache";
constexpr const char* kVendorCache = "public, max-age=86400";

bool plain_byte(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-' || c == '.';
}

// Size and modification time identify a version of a file well enough for revalidation, and cost
// no read of the file.
std::string entity_tag(std::uintmax_t size, fs::file_time_type mtime) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "\"%jx-%llx\"", size,
                static_cast<unsigned long long>(mtime.time_since_epoch().count()));
  return buf;
}

// RFC 9110 §13.1.2: a list of entity tags (weak comparison) or "*".
bool matches_any(std::string_view header, std::string_view tag) {
  while (!header.empty()) {
    const auto comma = header.find(',');
    std::string_view item = header.substr(0, comma);
    header.remove_prefix(comma == std::string_view::npos ? header.size() : comma + 1);
    while (!item.empty() && (item.front() == ' ' || item.front() == '\t'))
      item.remove_prefix(1);
    while (!item.empty() && (item.back() == ' ' || item.back() == '\t'))
      item.remove_suffix(1);
    if (item.starts_with("W/")) item.remove_prefix(2);
    if (item == "*" || item == tag) return true;
  }
  return false;
}

void add_common_headers(Reply& r, const std::string& etag, const char* cache_control) {
  r.headers.emplace_back("ETag", etag);
  r.headers.emplace_back("Cache-Control", cache_control);
  r.headers.emplace_back("X-Content-Type-Options", "nosniff");
}

}  // namespace

std::optional<fs::path> plain_relative_path(std::string_view url_path) {
  if (url_path.empty() || url_path.size() > kMaxPathBytes) return std::nullopt;
  fs::path out;
  std::size_t segments = 0;
  while (true) {
    const auto slash = url_path.find('/');
    const std::string_view segment = url_path.substr(0, slash);
    if (segment.empty() || segment.front() == '.' || ++segments > kMaxSegments) return std::nullopt;
    if (!std::all_of(segment.begin(), segment.end(), plain_byte)) return std::nullopt;
    out /= std::string(segment);
    if (slash == std::string_view::npos) break;
    url_path.remove_prefix(slash + 1);
  }
  return out;
}

std::optional<fs::path> resolve_inside(const fs::path& root, const fs::path& relative) {
  if (relative.empty() || relative.is_absolute()) return std::nullopt;
  std::error_code ec;
  const fs::path real_root = fs::canonical(root, ec);
  if (ec) return std::nullopt;
  const fs::path real = fs::canonical(real_root / relative, ec);
  if (ec) return std::nullopt;
  // Component-wise prefix test: "/srv/web-evil" is not inside "/srv/web".
  const auto [r, p] = std::mismatch(real_root.begin(), real_root.end(), real.begin(), real.end());
  if (r != real_root.end() || p == real.end()) return std::nullopt;
  if (!fs::is_regular_file(real, ec) || ec) return std::nullopt;
  return real;
}

std::optional<std::string> dashboard_media_type(std::string_view file_name) {
  static const std::map<std::string, std::string, std::less<>> types = {
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".jpg", "image/jpeg"},
      {".ico", "image/x-icon"},
      {".json", "application/json"},
      {".wasm", "application/wasm"},
      {".glb", "model/gltf-binary"},
      {".woff2", "font/woff2"}};
  const auto dot = file_name.rfind('.');
  if (dot == std::string_view::npos) return std::nullopt;
  const auto it = types.find(file_name.substr(dot));
  if (it == types.end()) return std::nullopt;
  return it->second;
}

bool is_vendored_module(const fs::path& relative) {
  // Exactly what index.html's import map points at: three's module build (which imports
  // three.core.js) and its addons (loaders and controls import siblings under examples/jsm/).
  const std::string p = relative.generic_string();
  if (p == "three/build/three.module.js" || p == "three/build/three.core.js") return true;
  return p.starts_with("three/examples/jsm/") && p.ends_with(".js");
}

nlohmann::json dashboard_bootstrap(const ServerOptions& options) {
  nlohmann::json params = nlohmann::json::object();
  nlohmann::json names = nlohmann::json::array();
  try {
    auto stages = options.stages();
    for (auto& stage : stages) {
      names.push_back(stage->name());
      try {
        params[stage->name()] = stage->configure(nlohmann::json());
      } catch (const std::exception&) {
        // A stage that insists on a parameter has no defaults to show; the form leaves it out and
        // the server names the missing field on submission.
      }
    }
  } catch (const std::exception&) {
    // No stage list at all: the form starts from an empty object.
  }
  return {{"params", params}, {"stages", names}};
}

StaticFiles::StaticFiles(const DashboardOptions& options, nlohmann::json bootstrap)
    : options_(options), bootstrap_(bootstrap.dump()) {
  if (!options_.enabled) {
    unavailable_reason_ = "the dashboard is turned off (easel serve --no-dashboard)";
    return;
  }
  fs::path dir = options_.dir;
  if (dir.empty()) {
    try {
      dir = pipeline::find_resource("clients/web");
    } catch (const std::exception& e) {
      unavailable_reason_ = e.what();
      return;
    }
  }
  std::error_code ec;
  if (!fs::is_regular_file(dir / "index.html", ec)) {
    unavailable_reason_ = "no index.html in " + dir.string();
    return;
  }
  root_ = fs::canonical(dir, ec);
  if (ec) {
    root_.clear();
    unavailable_reason_ = "cannot open " + dir.string() + ": " + ec.message();
  }
}

std::optional<Reply> StaticFiles::handle(http::verb method, const std::string& path,
                                         std::string_view if_none_match) const {
  const bool index = path == "/" || path == "/index.html";
  const bool app = path.starts_with("/ui/");
  const bool vendor = path.starts_with("/vendor/");
  if (!index && !app && !vendor) return std::nullopt;
  if (method != http::verb::get) {
    Reply r = problem_reply(405, "method-not-allowed", "Method not allowed",
                            "the dashboard's files support GET", path);
    r.headers.emplace_back("Allow", "GET");
    return r;
  }
  if (root_.empty()) {
    if (index) return fallback_index();
    return not_found(path, unavailable_reason_);
  }
  if (index) return file_reply("index.html", path, if_none_match, kRevalidate);
  if (path == "/ui/bootstrap.json") {
    Reply r;
    r.body = bootstrap_;
    r.headers.emplace_back("Cache-Control", "no-store");
    return r;
  }
  const std::string_view rest = std::string_view(path).substr(app ? 4 : 8);
  const auto relative = plain_relative_path(rest);
  if (!relative) {
    return problem_reply(400, "bad-path", "Invalid path",
                         "dashboard paths are plain file names of [A-Za-z0-9_.-] separated by '/' "
                         "(no dot segments, no percent-encoding)",
                         path);
  }
  if (vendor) {
    if (!is_vendored_module(*relative)) {
      return not_found(path, "only the modules the dashboard imports are served");
    }
    return file_reply(fs::path("node_modules") / *relative, path, if_none_match, kVendorCache);
  }
  return file_reply(fs::path("ui") / *relative, path, if_none_match, kRevalidate);
}

Reply StaticFiles::file_reply(const fs::path& relative_below_root, const std::string& instance,
                              std::string_view if_none_match, const char* cache_control) const {
  const auto type = dashboard_media_type(relative_below_root.filename().string());
  if (!type) return not_found(instance, "not a file type the dashboard serves");
  const auto file = resolve_inside(root_, relative_below_root);
  if (!file) return not_found(instance, "the dashboard has no file '" + instance + "'");
  std::error_code ec;
  const auto size = fs::file_size(*file, ec);
  const auto mtime = ec ? fs::file_time_type{} : fs::last_write_time(*file, ec);
  if (ec) return not_found(instance, "the dashboard has no file '" + instance + "'");
  if (size > options_.max_file_bytes) {
    return not_found(instance, "the file is larger than the dashboard's limit of " +
                                   std::to_string(options_.max_file_bytes) + " bytes");
  }
  const std::string etag = entity_tag(size, mtime);
  Reply r;
  r.content_type = *type;
  add_common_headers(r, etag, cache_control);
  if (!if_none_match.empty() && matches_any(if_none_match, etag)) {
    r.status = 304;
    return r;
  }
  r.file = *file;
  return r;
}

Reply StaticFiles::fallback_index() const {
  Reply r;
  r.content_type = "text/html; charset=utf-8";
  std::string why;
  for (const char c : unavailable_reason_) {
    if (c == '<') {
      why += "&lt;";
    } else if (c == '&') {
      why += "&amp;";
    } else {
      why += c;
    }
  }
  r.body =
      "<!doctype html><title>Easel</title><h1>Easel server</h1><p>API under <code>/v1</code>: "
      "<a href=\"/v1/jobs\">/v1/jobs</a>, <a href=\"/v1/robot\">/v1/robot</a>, "
      "<a href=\"/healthz\">/healthz</a>, <a href=\"/metrics\">/metrics</a>.</p><p>No dashboard: " +
      why + "</p>";
  return r;
}

}  // namespace easel::server
