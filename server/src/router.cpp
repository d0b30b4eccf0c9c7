#include "router.hpp"

#include <algorithm>
#include <boost/beast/core/string.hpp>
#include <boost/beast/http/field.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <charconv>
#include <map>
#include <utility>
#include <vector>

#include "canvas_route.hpp"
#include "easel/core/fingerprint.hpp"
#include "easel/core/query.hpp"
#include "easel/pipeline/admission.hpp"
#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/image_header.hpp"
#include "easel/pipeline/job_directory.hpp"
#include "easel/pipeline/params.hpp"
#include "easel/server/multipart.hpp"
#include "samples.hpp"

namespace easel::server {
namespace http = boost::beast::http;
using pipeline::ImageFormat;
using pipeline::ImageHeaderError;
using pipeline::ImageInfo;
using pipeline::is_guidance_picture;
using pipeline::read_image_header;

namespace {

struct Target {
  std::string path;
  std::string query;
};

Target split_target(std::string_view target) {
  const auto [path, query] = core::split_query(target);
  return {std::string(path), std::string(query)};
}

std::optional<std::uint64_t> parse_uint(const std::string& s) {
  std::uint64_t v = 0;
  const auto* end = s.data() + s.size();
  const auto [p, ec] = std::from_chars(s.data(), end, v);
  if (s.empty() || ec != std::errc() || p != end) {
    return std::nullopt;
  }
  return v;
}

bool is_job_id(const std::string& s) {
  return s.size() == 32 && std::all_of(s.begin(), s.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

// RFC 6455 §4.2.1: the key is 16 random bytes in base64 (24 characters, the last two "=="); the
// 22nd character carries 2 bits and 4 zero bits, so it is one of A, Q, g, w.
bool is_websocket_key(std::string_view key) {
  constexpr std::string_view kBase64 =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  if (key.size() != 24 || key.substr(22) != "==") {
    return false;
  }
  if (key.substr(0, 22).find_first_not_of(kBase64) != std::string_view::npos) {
    return false;
  }
  return std::string_view("AQgw").find(key[21]) != std::string_view::npos;
}

bool constant_time_equal(std::string_view a, std::string_view b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff |= static_cast<unsigned char>(a[i] ^ (i < b.size() ? b[i] : 0));
  }
  return diff == 0;
}

// Served with the artifacts though no stage lists it (docs/server.md).
constexpr const char* kManifestName = "manifest.json";

nlohmann::json robot_status(const std::shared_ptr<pipeline::Arm>& arm,
                            nlohmann::json last_arm_state) {
  if (!arm) {
    return {{"driver", nullptr},
            {"connected", false},
            {"state", "unavailable"},
            {"arm", nullptr},
            {"detail",
             "no arm driver configured (easel serve --arm): jobs paint on the 2D paint model"}};
  }
  const robot::ArmState s = arm->driver().state();
  const robot::Capabilities c = arm->driver().capabilities();
  return {{"driver", arm->spec()},
          {"driver_name", arm->driver_name()},
          {"connected", s.driver_state != robot::DriverState::disconnected},
          {"state", robot::to_string(s.driver_state)},
          {"senses_canvas", arm->can_sense()},
          {"stroke", s.stroke},
          {"control_program",
           {{"state", s.control_program.state},
            {"watchdog_armed", s.control_program.watchdog_armed},
            {"keepalive_age_s", s.control_program.keepalive_age_s}}},
          {"arm", std::move(last_arm_state)},
          {"detail",
           "jobs paint with '" + arm->spec() + "'" +
               (arm->can_sense() ? "" : "; it cannot sense the canvas, so no feedback rounds")},
          {"capabilities",
           {{"degrees_of_freedom", c.degrees_of_freedom},
            {"reach_mm", c.reach_mm},
            {"force_sensing", c.force_sensing},
            {"max_tool_speed_mm_s", c.max_tool_speed_mm_s},
            {"max_joint_speed_rad_s", c.max_joint_speed_rad_s},
            {"min_footprint_radius_mm", c.min_footprint_radius_mm},
            {"max_footprint_radius_mm", c.max_footprint_radius_mm}}}};
}

// 200 with the job when the action is done, 202 when a running job acts at its next checkpoint.
Reply job_action_reply(JobActionOutcome outcome, const protocol::Job& job, const std::string& id,
                       const std::string& instance) {
  switch (outcome) {
    case JobActionOutcome::not_found:
      return not_found(instance, "no job '" + id + "'");
    case JobActionOutcome::already_finished:
      return problem_reply(409, "job-finished", "Job already finished",
                           std::string("the job is ") + protocol::to_string(job.state), instance);
    case JobActionOutcome::requested:
      return json_reply(202, job);
    case JobActionOutcome::done:
      break;
  }
  return json_reply(200, job);
}

}  // namespace

std::string media_type_for(const std::string& name) {
  static const std::map<std::string, std::string> types = {{".png", "image/png"},
                                                           {".jpg", "image/jpeg"},
                                                           {".jpeg", "image/jpeg"},
                                                           {".json", "application/json"},
                                                           {".svg", "image/svg+xml"},
                                                           {".yml", "application/yaml"},
                                                           {".yaml", "application/yaml"},
                                                           {".txt", "text/plain; charset=utf-8"},
                                                           {".csv", "text/csv"},
                                                           {".tif", "image/tiff"},
                                                           {".tiff", "image/tiff"},
                                                           {".glb", "model/gltf-binary"},
                                                           {".gltf", "model/gltf+json"},
                                                           {".mcap", "application/vnd.mcap"},
                                                           {".html", "text/html; charset=utf-8"}};
  const auto dot = name.rfind('.');
  if (dot != std::string::npos) {
    const auto it = types.find(name.substr(dot));
    if (it != types.end()) {
      return it->second;
    }
  }
  return "application/octet-stream";
}

std::optional<Reply> Router::authorize(const http::request_header<>& req,
                                       const std::string& query) const {
  if (options_.token.empty()) {
    return std::nullopt;
  }
  const std::string_view auth = req[http::field::authorization];
  // The scheme is case-insensitive (RFC 9110 §11.1); one or more spaces before the credentials.
  if (const auto space = auth.find(' ');
      space != std::string_view::npos && boost::beast::iequals(auth.substr(0, space), "Bearer")) {
    const auto credentials = auth.find_first_not_of(' ', space);
    if (credentials != std::string_view::npos &&
        constant_time_equal(auth.substr(credentials), options_.token)) {
      return std::nullopt;
    }
  }
  // Browsers cannot set headers on a WebSocket: the token may come as a query parameter there.
  if (boost::beast::websocket::is_upgrade(req)) {
    try {
      const auto q = core::parse_query_map(query);
      if (q.contains("access_token") && constant_time_equal(q.at("access_token"), options_.token)) {
        return std::nullopt;
      }
    } catch (const core::QueryError&) {  // a malformed query carries no token
    }
  }
  Reply r = problem_reply(
      401, "unauthorized", "Unauthorized",
      auth.empty() ? "this server requires a bearer token" : "the bearer token is not valid",
      split_target(req.target()).path);
  r.headers.emplace_back("WWW-Authenticate", "Bearer realm=\"easel\"");
  return r;
}

std::optional<Reply> Router::refuse_cross_site(const http::request_header<>& req,
                                               const std::string& path) const {
  const std::string origin(req[http::field::origin]);
  const std::string_view fetch_site = req["Sec-Fetch-Site"];
  if (origin.empty() && fetch_site.empty()) {
    return std::nullopt;  // not a browser's request
  }
  if (!origin.empty()) {
    if (allowed_origin(origin)) {
      return std::nullopt;
    }
    const auto scheme_end = origin.find("://");
    const bool own = scheme_end != std::string::npos &&
                     origin.substr(scheme_end + 3) == std::string_view(req[http::field::host]);
    if (!own) {
      return problem_reply(403, "bad-origin", "Origin not allowed",
                           "the Origin " + origin.substr(0, 100) +
                               " is not this server's (allow it with --allow-origin)",
                           path);
    }
  }
  if (fetch_site == "cross-site" || fetch_site == "same-site") {
    return problem_reply(403, "bad-origin", "Origin not allowed",
                         "a page of another site made this request (Sec-Fetch-Site: " +
                             std::string(fetch_site) + ")",
                         path);
  }
  return std::nullopt;
}

bool Router::allowed_origin(std::string_view origin) const {
  return !origin.empty() &&
         std::find(options_.allowed_origins.begin(), options_.allowed_origins.end(), origin) !=
             options_.allowed_origins.end();
}

Reply Router::handle(const Request& req) const {
  Reply r;
  if (req.method() == http::verb::head) {
    Request get = req;
    get.method(http::verb::get);
    r = route(get, true);
    r.head_only = true;
  } else if (req.method() == http::verb::options) {
    r = preflight(req);
  } else {
    r = route(req, true);
  }
  if (const std::string_view origin = req[http::field::origin]; allowed_origin(origin)) {
    r.headers.emplace_back("Access-Control-Allow-Origin", std::string(origin));
    r.headers.emplace_back("Vary", "Origin");
  }
  return r;
}

// The route's own 405 names the methods it takes. A preflight carries no credentials (Fetch
// standard), so it is answered without the token check; the request it announces is checked.
Reply Router::preflight(const Request& req) const {
  Reply probe = route(req, false);
  if (probe.status != 405) {
    return probe;  // 404, 400: the path itself is wrong
  }
  std::string allow;
  for (const auto& [name, value] : probe.headers) {
    if (boost::beast::iequals(name, "Allow")) {
      allow = value;
    }
  }
  if (allow.find("GET") != std::string::npos) {
    allow += ", HEAD";
  }
  allow += ", OPTIONS";
  Reply r;
  r.status = 204;
  r.content_type.clear();
  r.headers.emplace_back("Allow", allow);
  if (allowed_origin(req[http::field::origin])) {
    r.headers.emplace_back("Access-Control-Allow-Methods", allow);
    r.headers.emplace_back("Access-Control-Allow-Headers",
                           "Authorization, Content-Type, Idempotency-Key");
    r.headers.emplace_back("Access-Control-Max-Age", "600");
  }
  return r;
}

// The API's routes; every path and method is in protocol/openapi.yaml, and every one of the
// document's in here (route_table_test.cpp). HEAD and OPTIONS are handle()'s, for every route.
const RouteTable<Router::Handler>& Router::routes() {
  using http::verb;
  static const RouteTable<Handler> table = {
      {verb::get, "/healthz", &Router::health},
      {verb::get, "/metrics", &Router::prometheus},
      {verb::get, "/v1/robot", &Router::robot},
      {verb::get, "/v1/nodes", &Router::nodes},
      {verb::get, "/v1/samples", &Router::samples},
      {verb::get, "/v1/events", &Router::needs_upgrade},
      {verb::get, "/v1/jobs", &Router::list},
      {verb::post, "/v1/jobs", &Router::submit_job},
      {verb::get, "/v1/jobs/{id}", &Router::get_job},
      {verb::post, "/v1/jobs/{id}:rerun", &Router::rerun},
      {verb::post, "/v1/jobs/{id}:cancel", &Router::cancel},
      {verb::post, "/v1/jobs/{id}:pause", &Router::pause},
      {verb::post, "/v1/jobs/{id}:resume", &Router::resume},
      {verb::get, "/v1/jobs/{id}/events", &Router::needs_upgrade},
      {verb::post, "/v1/jobs/{id}/canvas", &Router::canvas},
      {verb::get, "/v1/jobs/{id}/artifacts/{name}", &Router::artifact},
      {verb::get, "/v1/calibrations", &Router::calibrations},
      {verb::post, "/v1/calibrations/stereo", &Router::calibrate_stereo},
      {verb::post, "/v1/calibrations/colour", &Router::calibrate_colour},
      {verb::post, "/v1/calibrations/canvas", &Router::calibrate_canvas},
      {verb::get, "/v1/calibrations/{calibrationId}", &Router::calibration},
      {verb::get, "/v1/calibrations/{calibrationId}/file", &Router::calibration_file},
      {verb::get, "/v1/captures", &Router::captures},
      {verb::post, "/v1/captures", &Router::take_capture},
      {verb::get, "/v1/captures/{capture}", &Router::capture},
      {verb::get, "/v1/captures/{capture}/{image}", &Router::capture_image},
  };
  return table;
}

std::vector<std::pair<http::verb, std::string>> Router::route_list() {
  return routes().routes();
}

Reply Router::route(const Request& req, bool check_token) const {
  const auto [path, query] = split_target(req.target());
  const auto method = req.method();
  if (path.empty() || path.front() != '/') {
    return problem_reply(400, "bad-target", "Bad request target",
                         "the request target must be an absolute path", std::string(req.target()));
  }
  // /healthz and /metrics stay open for probes; the token and the origin guard /v1 only, before
  // anything of it is told (an unknown /v1 path is a 401 without the token).
  const bool v1 = path == "/v1" || path.starts_with("/v1/");
  if (v1 && check_token) {
    if (auto denied = authorize(req, query)) {
      return *denied;
    }
  }
  const bool safe =
      method == http::verb::get || method == http::verb::head || method == http::verb::options;
  if (v1 && !safe) {
    if (auto refused = refuse_cross_site(req, path)) {
      return *refused;
    }
  }
  if (auto reply = dispatch(req, path, query)) {
    return *reply;
  }
  if (!v1) {
    if (auto page = static_files_.handle(method, path, req[http::field::if_none_match])) {
      return *page;
    }
  }
  return not_found(path);
}

std::optional<Reply> Router::dispatch(const Request& req, const std::string& path,
                                      const std::string& query) const {
  const auto found = routes().find(req.method(), path);
  if (!found) {
    return std::nullopt;
  }
  // A path that names nothing is 404 whatever the method.
  if (auto refused = refuse_parameters(found->params, path)) {
    return *refused;
  }
  if (!found->handler) {
    return method_not_allowed(path, found->allow);
  }
  return (this->*(*found->handler))(RouteCall{req, path, query, found->params});
}

std::optional<Reply> Router::refuse_parameters(const PathParams& params,
                                               const std::string& path) const {
  if (const auto id = params.find("id"); id != params.end()) {
    if (!is_job_id(id->second) || !jobs_.get(id->second)) {
      return not_found(path, "no job '" + id->second + "'");
    }
  }
  if (const auto id = params.find("calibrationId"); id != params.end()) {
    if (!parse_calibration_id(id->second)) {
      return not_found(path);
    }
  }
  return std::nullopt;
}

Reply Router::health(const RouteCall& /*call*/) const {
  return json_reply(200, {{"status", "ok"}, {"queued", jobs_.queued()}});
}

Reply Router::prometheus(const RouteCall& /*call*/) const {
  Reply r;
  r.content_type = "text/plain; version=0.0.4; charset=utf-8";
  r.body = metrics_.render(jobs_.counts_by_state());
  return r;
}

Reply Router::robot(const RouteCall& /*call*/) const {
  nlohmann::json status = robot_status(options_.arm, jobs_.last_arm_state());
  status["calibration"] = calibrations_->latest();
  return json_reply(200, status);
}

Reply Router::nodes(const RouteCall& /*call*/) const {
  return json_reply(200, jobs_.nodes());
}

Reply Router::samples(const RouteCall& /*call*/) const {
  return json_reply(200, {{"samples", list_samples()}});
}

Reply Router::needs_upgrade(const RouteCall& call) const {
  return problem_reply(426, "upgrade-required", "Upgrade required", "this is a WebSocket endpoint",
                       call.path);
}

Reply Router::submit_job(const RouteCall& call) const {
  return submit(call.req);
}

Reply Router::get_job(const RouteCall& call) const {
  const auto job = jobs_.get(call.param("id"));
  if (!job) {
    return not_found(call.path, "no job '" + call.param("id") + "'");
  }
  Reply r = json_reply(200, *job);
  if (!protocol::is_terminal(job->state)) {
    r.headers.emplace_back("Retry-After", "1");
  }
  return r;
}

Reply Router::rerun(const RouteCall& call) const {
  return submit(call.req, call.param("id"));
}

Reply Router::cancel(const RouteCall& call) const {
  protocol::Job job;
  const JobActionOutcome outcome = jobs_.cancel(call.param("id"), job);
  return job_action_reply(outcome, job, call.param("id"), call.path);
}

Reply Router::pause(const RouteCall& call) const {
  protocol::Job job;
  const JobActionOutcome outcome = jobs_.pause(call.param("id"), job);
  return job_action_reply(outcome, job, call.param("id"), call.path);
}

Reply Router::resume(const RouteCall& call) const {
  protocol::Job job;
  const JobActionOutcome outcome = jobs_.resume(call.param("id"), job);
  return job_action_reply(outcome, job, call.param("id"), call.path);
}

Reply Router::canvas(const RouteCall& call) const {
  const std::string& id = call.param("id");
  const auto job = jobs_.get(id);
  if (!job) {
    return not_found(call.path, "no job '" + id + "'");
  }
  if (!job->node.empty() && job->node != jobs_.node() && !protocol::is_terminal(job->state)) {
    // The photo goes to the arm that paints the job, which is another server's.
    return problem_reply(
        409, "job-on-another-node", "Job runs on another server",
        "job " + id + " runs on node '" + job->node + "': post the canvas photo to that server",
        call.path);
  }
  return post_canvas_photo(call.req, *job, options_);
}

Reply Router::list(const RouteCall& call) const {
  const std::string& path = call.path;
  std::map<std::string, std::string> q;
  if (auto bad = read_query(call.query, path, q)) {
    return *bad;
  }
  std::size_t limit = 100;
  std::optional<protocol::JobState> state;
  for (const auto& [key, value] : q) {
    if (key == "limit") {
      const auto v = parse_uint(value);
      if (!v || *v == 0 || *v > 1000) {
        return problem_reply(400, "bad-query", "Bad query string",
                             "limit must be an integer in [1, 1000]", path);
      }
      limit = *v;
    } else if (key == "state") {
      try {
        state = protocol::job_state_from_string(value);
      } catch (const std::invalid_argument& e) {
        return problem_reply(400, "bad-query", "Bad query string", e.what(), path);
      }
    } else {
      return problem_reply(400, "bad-query", "Bad query string",
                           "unknown query parameter '" + key + "'", path);
    }
  }
  return json_reply(200, protocol::JobList{jobs_.list(limit, state)});
}

Reply Router::artifact(const RouteCall& call) const {
  const std::string& id = call.param("id");
  const std::string& name = call.param("name");
  if (!pipeline::is_valid_artifact_name(name)) {
    return problem_reply(400, "bad-artifact-name", "Invalid artifact name",
                         "artifact names are plain file names of [A-Za-z0-9_.-]", call.path);
  }
  // What the job lists (its stages' finished outputs) and its manifest, nothing else of the job
  // directory: not the uploads, a stage's half-written files or the directory's lock.
  const auto job = jobs_.get(id);
  const bool listed =
      job && (name == kManifestName || std::find(job->artifacts.begin(), job->artifacts.end(),
                                                 name) != job->artifacts.end());
  const auto file = jobs_.work_dir(id) / name;
  std::error_code ec;
  if (!listed || !std::filesystem::is_regular_file(file, ec)) {
    return not_found(call.path, "job '" + id + "' has no artifact '" + name + "' (yet)");
  }
  Reply r;
  r.content_type = media_type_for(name);
  r.file = file;
  return r;
}

Reply Router::calibrations(const RouteCall& call) const {
  return calibrations_->list(call.query, call.path);
}

Reply Router::calibrate_stereo(const RouteCall& call) const {
  return calibrations_->calibrate(call.req, "stereo", call.path);
}

Reply Router::calibrate_colour(const RouteCall& call) const {
  return calibrations_->calibrate(call.req, "colour", call.path);
}

Reply Router::calibrate_canvas(const RouteCall& call) const {
  return calibrations_->calibrate(call.req, "canvas", call.path);
}

Reply Router::calibration(const RouteCall& call) const {
  return calibrations_->record(*parse_calibration_id(call.param("calibrationId")), call.path);
}

Reply Router::calibration_file(const RouteCall& call) const {
  return calibrations_->file(*parse_calibration_id(call.param("calibrationId")), call.path);
}

Reply Router::take_capture(const RouteCall& call) const {
  if (captures_ == nullptr) {
    return problem_reply(409, "no-stereo-camera", "No stereo camera",
                         "this server takes no captures", call.path);
  }
  return captures_->take(call.query);
}

Reply Router::captures(const RouteCall& call) const {
  if (captures_ == nullptr) {
    return not_found(call.path);
  }
  return captures_->list();
}

Reply Router::capture(const RouteCall& call) const {
  if (captures_ == nullptr) {
    return not_found(call.path);
  }
  return captures_->record(call.param("capture"), call.path);
}

Reply Router::capture_image(const RouteCall& call) const {
  if (captures_ == nullptr) {
    return not_found(call.path);
  }
  return captures_->image(call.param("capture"), call.param("image"), call.path);
}

std::variant<Reply, EventStreamTarget> Router::upgrade_target(
    const http::request_header<>& req) const {
  const auto [path, query] = split_target(req.target());
  if (auto denied = authorize(req, query)) {
    return *denied;
  }
  // Cross-site WebSocket hijacking: a browser page from another origin must not attach.
  if (auto refused = refuse_cross_site(req, path)) {
    return *refused;
  }
  if (!is_websocket_key(req["Sec-WebSocket-Key"])) {
    return problem_reply(400, "bad-websocket-key", "Bad WebSocket handshake",
                         "Sec-WebSocket-Key must be a base64-encoded 16-byte nonce (RFC 6455 §4.1)",
                         path);
  }
  EventStreamTarget target;
  std::map<std::string, std::string> q;
  if (auto bad = read_query(query, path, q)) {
    return *bad;
  }
  for (const auto& [key, value] : q) {
    if (key == "since") {
      target.since = parse_uint(value);
      if (!target.since) {
        return problem_reply(400, "bad-query", "Bad query string",
                             "since must be a non-negative integer", path);
      }
    } else if (key != "access_token") {
      return problem_reply(400, "bad-query", "Bad query string",
                           "unknown query parameter '" + key + "'", path);
    }
  }
  if (req.method() != http::verb::get) {
    return method_not_allowed(path, "GET");
  }
  // The streams are the table's routes that a plain GET would answer with 426.
  if (const auto found = routes().find(http::verb::get, path);
      found && found->handler == &Router::needs_upgrade) {
    if (auto refused = refuse_parameters(found->params, path)) {
      return *refused;
    }
    if (const auto id = found->params.find("id"); id != found->params.end()) {
      target.job = id->second;
    }
    return target;
  }
  return problem_reply(400, "no-websocket-here", "WebSocket not offered here",
                       "WebSocket streams are /v1/events and /v1/jobs/{id}/events", path);
}

}  // namespace easel::server
