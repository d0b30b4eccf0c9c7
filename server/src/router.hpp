#pragma once
// Maps requests to answers through one table of routes (router.cpp, route_table.hpp). Runs on the
// I/O threads, where every route is quick (reads of in-memory state, enqueueing a job, opening a
// file), and on the blocking pool for the long requests (request_checks.hpp: uploads, calibrations,
// captures); no stage ever runs here.

#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "calibration_routes.hpp"
#include "captures.hpp"
#include "easel/server/options.hpp"
#include "job_manager.hpp"
#include "metrics.hpp"
#include "reply.hpp"
#include "route_table.hpp"
#include "static_files.hpp"

namespace easel::server {

using Request = boost::beast::http::request<boost::beast::http::string_body>;

struct SubmitForm;  // submit_route.cpp

/// Where a WebSocket client wants events from.
struct EventStreamTarget {
  std::string job;  ///< empty: every job
  std::optional<std::uint64_t> since;
};

class Router {
 public:
  /// Without `captures`, /v1/captures answers 409 (no stereo camera).
  Router(const ServerOptions& options, JobManager& jobs, Metrics& metrics,
         Captures* captures = nullptr)
      : options_(options),
        jobs_(jobs),
        metrics_(metrics),
        captures_(captures),
        static_files_(options.dashboard, dashboard_bootstrap(options)),
        calibrations_(std::make_shared<CalibrationRoutes>(options.data_dir, options.arm)) {}

  /// Every route: HEAD answers as GET without the body; OPTIONS answers 204 with `Allow` (and, for
  /// an allowed origin, the CORS preflight headers); a request from an allowed origin gets
  /// Access-Control-Allow-Origin.
  [[nodiscard]] Reply handle(const Request& req) const;
  /// For a WebSocket upgrade request: the stream to attach, or the reply refusing it.
  [[nodiscard]] std::variant<Reply, EventStreamTarget> upgrade_target(
      const boost::beast::http::request_header<>& req) const;

  /// Every route as (method, pattern): what protocol/openapi.yaml must list.
  [[nodiscard]] static std::vector<std::pair<boost::beast::http::verb, std::string>> route_list();

 private:
  /// What a route's handler gets: the request, its path and query, the pattern's parameters.
  struct RouteCall {
    const Request& req;
    const std::string& path;
    const std::string& query;
    const PathParams& params;
    /// The value of one of the pattern's parameters.
    [[nodiscard]] const std::string& param(std::string_view name) const {
      return params.find(name)->second;
    }
  };
  using Handler = Reply (Router::*)(const RouteCall&) const;
  [[nodiscard]] static const RouteTable<Handler>& routes();

  [[nodiscard]] Reply route(const Request& req, bool check_token) const;
  /// The table's answer for `path`: the route's reply, 404 when a parameter names nothing, 405
  /// when the resource takes other methods; nullopt when no route's pattern matches.
  [[nodiscard]] std::optional<Reply> dispatch(const Request& req, const std::string& path,
                                              const std::string& query) const;
  /// 404 when a parameter of the path names nothing: {id} a job, {calibrationId} a calibration.
  [[nodiscard]] std::optional<Reply> refuse_parameters(const PathParams& params,
                                                       const std::string& path) const;

  // The routes' handlers, in the table's order (router.cpp).
  [[nodiscard]] Reply health(const RouteCall& call) const;
  [[nodiscard]] Reply prometheus(const RouteCall& call) const;
  [[nodiscard]] Reply robot(const RouteCall& call) const;
  [[nodiscard]] Reply nodes(const RouteCall& call) const;
  [[nodiscard]] Reply samples(const RouteCall& call) const;
  /// The event streams answer a plain GET with 426 (a WebSocket upgrade is upgrade_target's).
  [[nodiscard]] Reply needs_upgrade(const RouteCall& call) const;
  [[nodiscard]] Reply list(const RouteCall& call) const;
  [[nodiscard]] Reply submit_job(const RouteCall& call) const;
  [[nodiscard]] Reply get_job(const RouteCall& call) const;
  [[nodiscard]] Reply rerun(const RouteCall& call) const;
  [[nodiscard]] Reply cancel(const RouteCall& call) const;
  [[nodiscard]] Reply pause(const RouteCall& call) const;
  [[nodiscard]] Reply resume(const RouteCall& call) const;
  [[nodiscard]] Reply canvas(const RouteCall& call) const;
  [[nodiscard]] Reply artifact(const RouteCall& call) const;
  [[nodiscard]] Reply calibrations(const RouteCall& call) const;
  [[nodiscard]] Reply calibrate_stereo(const RouteCall& call) const;
  [[nodiscard]] Reply calibrate_colour(const RouteCall& call) const;
  [[nodiscard]] Reply calibrate_canvas(const RouteCall& call) const;
  [[nodiscard]] Reply calibration(const RouteCall& call) const;
  [[nodiscard]] Reply calibration_file(const RouteCall& call) const;
  [[nodiscard]] Reply take_capture(const RouteCall& call) const;
  [[nodiscard]] Reply captures(const RouteCall& call) const;
  [[nodiscard]] Reply capture(const RouteCall& call) const;
  [[nodiscard]] Reply capture_image(const RouteCall& call) const;

  [[nodiscard]] Reply preflight(const Request& req) const;
  [[nodiscard]] bool allowed_origin(std::string_view origin) const;
  /// POST /v1/jobs, or with `parent` POST /v1/jobs/{parent}:rerun: the parent's images, its
  /// parameters merged with the new ones (RFC 7386), and new guidance or else the parent's
  /// (submit_route.cpp).
  [[nodiscard]] Reply submit(const Request& req, const std::string& parent = {}) const;
  /// The files of a bundled sample, a capture or a rerun's parent that the form asks for, into
  /// `files`; a reply when the form asks for several sources or one that does not exist.
  [[nodiscard]] std::optional<Reply> add_own_files(const SubmitForm& form,
                                                   const std::string& parent,
                                                   const std::string& instance, Submission& sub,
                                                   std::vector<SampleFile>& files) const;
  [[nodiscard]] std::optional<Reply> add_sample(const std::string& name,
                                                const std::string& instance,
                                                std::vector<SampleFile>& files) const;
  /// The files of the job a rerun starts from into `files`, its parameters and box into `sub`.
  [[nodiscard]] std::optional<Reply> add_rerun_source(const std::string& parent,
                                                      const std::string& instance,
                                                      bool new_guidance, bool new_params,
                                                      Submission& sub,
                                                      std::vector<SampleFile>& files) const;
  /// Every input checked (pipeline::admit_inputs) and `sub` completed; a reply when refused.
  [[nodiscard]] std::optional<Reply> admit(const SubmitForm& form,
                                           const std::vector<SampleFile>& own_files,
                                           const std::string& instance, Submission& sub) const;
  /// Hands `sub` to the job manager: 202 with the job, or the refusal.
  [[nodiscard]] Reply queue(const Submission& sub, const std::string& instance) const;
  [[nodiscard]] std::optional<Reply> authorize(const boost::beast::http::request_header<>& req,
                                               const std::string& query) const;
  /// 403 for a request a page of another origin made (ServerOptions::allowed_origins).
  [[nodiscard]] std::optional<Reply> refuse_cross_site(
      const boost::beast::http::request_header<>& req, const std::string& path) const;

  const ServerOptions& options_;
  JobManager& jobs_;
  Metrics& metrics_;
  Captures* captures_;
  StaticFiles static_files_;
  std::shared_ptr<const CalibrationRoutes> calibrations_;
};

/// The media type of an artifact, by extension.
[[nodiscard]] std::string media_type_for(const std::string& name);

}  // namespace easel::server
