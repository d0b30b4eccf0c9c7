#pragma once
// Maps requests to answers. Runs on the I/O threads: every route is quick (reads of in-memory
// state, enqueueing a job, opening a file); no stage ever runs here. The exception is
// /v1/calibrations (calibration_routes.hpp), which calibrates in the request, one at a time.

#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>

#include "calibration_routes.hpp"
#include "captures.hpp"
#include "easel/server/options.hpp"
#include "job_manager.hpp"
#include "metrics.hpp"
#include "reply.hpp"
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

 private:
  [[nodiscard]] Reply route(const Request& req, bool check_token) const;
  /// The /v1 routes, once the token and the origin have passed.
  [[nodiscard]] Reply route_v1(const Request& req, const std::string& path,
                               const std::string& query) const;
  /// /v1/jobs/{id} and below.
  [[nodiscard]] Reply route_job(const Request& req, const std::string& path) const;
  [[nodiscard]] Reply cancel(const std::string& id, const std::string& instance) const;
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
  [[nodiscard]] Reply captures(const Request& req, const std::string& path,
                               const std::string& query) const;
  [[nodiscard]] Reply list(const Request& req, const std::string& query) const;
  [[nodiscard]] Reply pause_or_resume(const std::string& id, bool pause,
                                      const std::string& instance) const;
  [[nodiscard]] Reply artifact(const std::string& id, const std::string& name,
                               const std::string& instance) const;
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
