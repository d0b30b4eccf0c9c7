#pragma once
// The dashboard's files (clients/web) over HTTP, outside /v1:
//   /  and /index.html  → <web dir>/index.html
//   /ui/<file>          → <web dir>/ui/<file>
//   /ui/bootstrap.json  → generated: the stages' default parameters (for the submit form)
//   /vendor/<file>      → <web dir>/node_modules/<file>, only the files the page's import map uses
// Every URL path is checked as text first (no encoded bytes, no dot segments or dot files, a small
// character set), then resolved with symlinks followed and refused unless it is a regular file
// inside the served folder, so nothing outside it can be reached.

#include <boost/beast/http/verb.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "easel/server/options.hpp"
#include "reply.hpp"

namespace easel::server {

/// The relative file path a URL path below a served prefix names, or nullopt when it is not a
/// plain path: empty, longer than 512 bytes or 16 segments, an empty segment, a segment starting
/// with '.' (so no "." / ".." and no dot files), or any byte outside [A-Za-z0-9_.-/] (so no
/// percent-encoding, backslashes, colons or control bytes). Pure; touches no file.
[[nodiscard]] std::optional<std::filesystem::path> plain_relative_path(std::string_view url_path);

/// `root / relative` with every symlink resolved, when that is an existing regular file inside
/// `root` (itself resolved); nullopt otherwise.
[[nodiscard]] std::optional<std::filesystem::path> resolve_inside(
    const std::filesystem::path& root, const std::filesystem::path& relative);

/// The media type of a file the dashboard may serve (html, js/mjs, css, svg, png, jpeg, ico, json,
/// wasm, glb, woff2), or nullopt for any other extension.
[[nodiscard]] std::optional<std::string> dashboard_media_type(std::string_view file_name);

/// Whether `relative` (below node_modules) is a file the dashboard's import map resolves to.
[[nodiscard]] bool is_vendored_module(const std::filesystem::path& relative);

/// What the submit form needs from the server: {"params": {<stage>: {<key>: default}}, "stages":
/// [names in order]}. A stage whose defaults cannot be read is left out.
[[nodiscard]] nlohmann::json dashboard_bootstrap(const ServerOptions& options);

class StaticFiles {
 public:
  /// Finds the folder (DashboardOptions::dir, else find_resource("clients/web")) once; when it is
  /// absent or turned off, `/` answers a short page that says so and links the API.
  StaticFiles(const DashboardOptions& options, nlohmann::json bootstrap);

  /// The answer for `path` (no query), or nullopt when the path is not one of the dashboard's
  /// (the caller answers 404). `if_none_match` is the request's If-None-Match header.
  [[nodiscard]] std::optional<Reply> handle(boost::beast::http::verb method,
                                            const std::string& path,
                                            std::string_view if_none_match) const;

  /// The folder being served; empty when the dashboard is off or was not found.
  [[nodiscard]] const std::filesystem::path& root() const { return root_; }

 private:
  [[nodiscard]] Reply file_reply(const std::filesystem::path& relative_below_root,
                                 const std::string& instance, std::string_view if_none_match,
                                 const char* cache_control) const;
  [[nodiscard]] Reply fallback_index() const;

  DashboardOptions options_;
  std::filesystem::path root_;
  std::string unavailable_reason_;
  std::string bootstrap_;
};

}  // namespace easel::server
