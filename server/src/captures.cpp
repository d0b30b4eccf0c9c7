#include "captures.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>

#include "clock.hpp"
#include "easel/core/query.hpp"
#include "easel/pipeline/job_directory.hpp"
#include "easel/robot/make_camera.hpp"

namespace easel::server {
namespace {

constexpr const char* kViews[2][2] = {{"left.png", "right.png"},
                                      {"background_left.png", "background_right.png"}};

// Time-ordered: the first 12 hex digits are the capture's Unix time in ms, so names sort by age.
std::string new_capture_id() {
  static thread_local std::mt19937_64 rng{std::random_device{}()};
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                      std::chrono::system_clock::now().time_since_epoch())
                      .count();
  char buf[33];
  std::snprintf(buf, sizeof buf, "%012llx%016llx%04x",
                static_cast<unsigned long long>(ms) & 0xffffffffffffULL,
                static_cast<unsigned long long>(rng()), static_cast<unsigned>(rng() & 0xffff));
  return buf;
}

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + p.filename().string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

Reply capture_problem(int status, const std::string& slug, const std::string& title,
                      const std::string& detail) {
  return problem_reply(status, slug, title, detail, "/v1/captures");
}

nlohmann::json with_links(const CaptureRecord& c) {
  nlohmann::json j = c;
  const std::string self = "/v1/captures/" + c.id;
  const auto& names = kViews[c.background ? 1 : 0];
  j["images"] = {{"left", self + "/" + names[0]}, {"right", self + "/" + names[1]}};
  j["links"] = {{"self", self}};
  return j;
}

}  // namespace

bool is_capture_id(const std::string& s) {
  return s.size() == 32 && std::all_of(s.begin(), s.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

void to_json(nlohmann::json& j, const CaptureRecord& c) {
  j = {{"id", c.id},          {"created", c.created},
       {"camera", c.camera},  {"background", c.background},
       {"width", c.width},    {"height", c.height},
       {"skew_ms", c.skew_ms}};
}

Captures::Captures(const ServerOptions& options, EventHub& hub)
    : options_(options), hub_(hub), root_(options.data_dir / "captures") {}

std::filesystem::path Captures::dir(const std::string& id) const {
  return root_ / id;
}

std::vector<CaptureRecord> Captures::records() const {
  std::vector<CaptureRecord> out;
  std::error_code ec;
  if (!std::filesystem::is_directory(root_, ec)) return out;
  for (const auto& entry : std::filesystem::directory_iterator(root_, ec)) {
    const std::string id = entry.path().filename().string();
    if (!is_capture_id(id)) continue;
    try {
      const auto j = nlohmann::json::parse(read_file(entry.path() / "capture.json"));
      CaptureRecord c;
      c.id = id;
      c.created = j.at("created").get<std::string>();
      c.camera = j.at("camera").get<std::string>();
      c.background = j.at("background").get<bool>();
      c.width = j.at("width").get<int>();
      c.height = j.at("height").get<int>();
      c.skew_ms = j.at("skew_ms").get<double>();
      out.push_back(std::move(c));
    } catch (const std::exception&) {
      // A capture cut short by a crash has no record yet: it is not listed, and pruned later.
    }
  }
  std::sort(out.begin(), out.end(),
            [](const CaptureRecord& a, const CaptureRecord& b) { return a.id > b.id; });
  return out;
}

void Captures::prune() {
  std::vector<std::string> ids;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(root_, ec)) {
    const std::string id = entry.path().filename().string();
    if (is_capture_id(id)) ids.push_back(id);
  }
  std::sort(ids.begin(), ids.end(), std::greater<>());
  for (std::size_t i = options_.captures.max_captures; i < ids.size(); ++i) {
    std::filesystem::remove_all(dir(ids[i]), ec);
  }
}

namespace {

// `?background=true|false`, the only query a capture takes; a refusal for anything else.
std::optional<Reply> read_capture_query(const std::string& query, bool& background) {
  background = false;
  try {
    for (const auto& [key, value] : core::parse_query_map(query)) {
      if (key != "background" || (value != "true" && value != "false")) {
        return capture_problem(400, "bad-query", "Bad query string",
                               "the only query parameter is background=true|false");
      }
      background = value == "true";
    }
  } catch (const core::QueryError& e) {
    return capture_problem(400, "bad-query", "Bad query string", e.what());
  }
  return std::nullopt;
}

}  // namespace

void Captures::store(const CaptureRecord& c, const cv::Mat& left, const cv::Mat& right) {
  const std::lock_guard store_lock(store_mutex_);
  std::filesystem::create_directories(dir(c.id));
  const auto& names = kViews[c.background ? 1 : 0];
  for (int v = 0; v < 2; ++v) {
    std::vector<unsigned char> png;
    if (!cv::imencode(".png", v == 0 ? left : right, png)) {
      throw std::runtime_error("PNG encoding failed");
    }
    pipeline::write_file_atomic(dir(c.id) / names[v], std::string(png.begin(), png.end()));
  }
  // The record last: a capture is listed only once its images are complete.
  pipeline::write_file_atomic(dir(c.id) / "capture.json", nlohmann::json(c).dump(2));
  prune();
}

Reply Captures::take(const std::string& query) {
  bool background = false;
  if (auto refused = read_capture_query(query, background)) {
    return *refused;
  }
  const std::string& uri = options_.captures.stereo_camera;
  if (uri.empty()) {
    return capture_problem(409, "no-stereo-camera", "No stereo camera",
                           "no stereo camera is configured (easel serve --stereo-camera URI)");
  }
  std::unique_lock lock(camera_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) {
    return capture_problem(409, "capture-in-progress", "Capture in progress",
                           "the stereo camera '" + uri + "' is taking another capture; retry");
  }
  hub_.publish("", protocol::CaptureEventData{"started", "", uri, background, ""});
  const auto failed = [&](int status, const std::string& slug, const std::string& detail) {
    camera_.reset();  // the next capture opens the device again
    hub_.publish("", protocol::CaptureEventData{"failed", "", uri, background, detail});
    Reply r = capture_problem(status, slug, "Capture failed", detail);
    if (status == 503) r.headers.emplace_back("Retry-After", "5");
    return r;
  };
  robot::StereoFrame frame;
  try {
    if (!camera_) camera_ = robot::make_stereo_camera(uri);
    frame = camera_->capture();
  } catch (const robot::CameraError& e) {
    return failed(503, "camera-unavailable", e.what());
  } catch (const std::invalid_argument& e) {
    return failed(409, "bad-stereo-camera", "stereo camera '" + uri + "': " + e.what());
  } catch (const std::exception& e) {
    return failed(503, "camera-unavailable", "stereo camera '" + uri + "': " + e.what());
  }
  const cv::Mat& left = frame.left.image;
  const cv::Mat& right = frame.right.image;
  if (left.empty() || right.empty() || left.size() != right.size() || left.type() != CV_8UC3 ||
      right.type() != CV_8UC3) {
    return failed(503, "camera-unavailable",
                  "stereo camera '" + uri +
                      "' delivered an empty or mismatched pair (the views must be 8-bit colour "
                      "images of one size)");
  }

  CaptureRecord c;
  c.id = new_capture_id();
  c.created = rfc3339_now(true);
  c.camera = uri;
  c.background = background;
  c.width = left.cols;
  c.height = left.rows;
  c.skew_ms = static_cast<double>(frame.skew.count()) / 1000.0;
  try {
    store(c, left, right);
  } catch (const std::exception& e) {
    std::error_code ec;
    std::filesystem::remove_all(dir(c.id), ec);
    hub_.publish("", protocol::CaptureEventData{"failed", "", uri, background, e.what()});
    return capture_problem(500, "internal", "Internal error",
                           std::string("storing the capture: ") + e.what());
  }
  hub_.publish("", protocol::CaptureEventData{"done", c.id, uri, background, ""});
  Reply r = json_reply(201, with_links(c));
  r.headers.emplace_back("Location", "/v1/captures/" + c.id);
  return r;
}

Reply Captures::list() const {
  nlohmann::json list = nlohmann::json::array();
  {
    const std::lock_guard lock(store_mutex_);
    for (const auto& c : records()) {
      list.push_back(with_links(c));
    }
  }
  return json_reply(200, {{"captures", list},
                          {"stereo_camera", options_.captures.stereo_camera.empty()
                                                ? nlohmann::json()
                                                : nlohmann::json(options_.captures.stereo_camera)},
                          {"max_captures", options_.captures.max_captures}});
}

Reply Captures::record(const std::string& id, const std::string& instance) const {
  const std::lock_guard lock(store_mutex_);
  if (is_capture_id(id)) {
    for (const auto& c : records()) {
      if (c.id == id) {
        return json_reply(200, with_links(c));
      }
    }
  }
  return problem_reply(404, "not-found", "Not found", "no capture '" + id + "'", instance);
}

Reply Captures::image(const std::string& id, const std::string& name,
                      const std::string& instance) const {
  const std::lock_guard lock(store_mutex_);
  if (!is_capture_id(id) || !std::filesystem::is_regular_file(dir(id) / "capture.json")) {
    return problem_reply(404, "not-found", "Not found", "no capture '" + id + "'", instance);
  }
  const bool known = std::any_of(std::begin(kViews), std::end(kViews), [&](const auto& pair) {
    return name == pair[0] || name == pair[1];
  });
  std::error_code ec;
  if (!known || !std::filesystem::is_regular_file(dir(id) / name, ec)) {
    return problem_reply(404, "not-found", "Not found",
                         "capture '" + id + "' has no image '" + name + "'", instance);
  }
  Reply r;
  r.content_type = "image/png";
  r.file = dir(id) / name;
  return r;
}

std::optional<std::vector<SampleFile>> Captures::job_files(const std::string& id,
                                                           bool as_background) const {
  if (!is_capture_id(id)) return std::nullopt;
  const std::lock_guard lock(store_mutex_);
  std::optional<CaptureRecord> record;
  for (auto& c : records()) {
    if (c.id == id) record = c;
  }
  if (!record) return std::nullopt;
  const auto& stored = kViews[record->background ? 1 : 0];
  const auto& fields = kViews[as_background ? 1 : 0];
  std::vector<SampleFile> out;
  for (int v = 0; v < 2; ++v) {
    std::string field = fields[v];
    field.resize(field.size() - 4);  // without ".png"
    out.push_back({field, fields[v], read_file(dir(id) / stored[v])});
  }
  return out;
}

}  // namespace easel::server
