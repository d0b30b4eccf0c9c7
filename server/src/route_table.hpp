#pragma once
// Which resource a request path names and which methods it takes: a table of routes, each a
// method and a path pattern ("/v1/jobs/{id}:cancel") with its handler. The router answers 404
// (no pattern matches) and 405 (the pattern's routes take other methods, named in Allow) from
// it alone, so no route parses a path of its own.

#include <boost/beast/http/verb.hpp>
#include <functional>
#include <initializer_list>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace easel::server {

/// What a pattern's {name} parameters matched in a path, by name.
using PathParams = std::map<std::string, std::string, std::less<>>;

/// Literal text with {name} parameters. A parameter matches any run of characters other than '/',
/// possibly empty (the route's handler or the router decides whether the value names anything).
class PathPattern {
 public:
  /// Throws std::invalid_argument for a pattern that is not an absolute path, has an unclosed or
  /// empty brace, a repeated name, or two parameters with no literal text between them.
  explicit PathPattern(std::string_view pattern);

  [[nodiscard]] std::optional<PathParams> match(std::string_view path) const;
  /// The number of literal characters: of two patterns that match one path ("/v1/jobs/{id}" and
  /// "/v1/jobs/{id}:cancel" both match ".../abc:cancel"), the one with more names the resource.
  [[nodiscard]] std::size_t specificity() const { return specificity_; }
  [[nodiscard]] const std::string& text() const { return text_; }

 private:
  struct Piece {
    bool parameter = false;
    std::string text;  ///< literal text, or the parameter's name
  };
  [[nodiscard]] bool match_from(std::size_t piece, std::string_view rest, PathParams& out) const;

  std::string text_;
  std::vector<Piece> pieces_;
  std::size_t specificity_ = 0;
};

template <class Handler>
class RouteTable {
 public:
  struct Route {
    boost::beast::http::verb method{};
    std::string_view pattern;
    Handler handler;
  };

  /// What the table knows of one path: the resource's parameters, the handler of the request's
  /// method (nullopt when the resource takes other methods), and the methods it takes.
  struct Found {
    PathParams params;
    std::optional<Handler> handler;
    std::string allow;  ///< e.g. "GET, POST", in the table's order
  };

  /// Throws std::invalid_argument for a malformed pattern or a method given twice for one pattern.
  RouteTable(std::initializer_list<Route> routes) {
    for (const Route& route : routes) {
      Resource& resource = resource_for(route.pattern);
      for (const auto& [method, handler] : resource.methods) {
        if (method == route.method) {
          throw std::invalid_argument("route " + std::string(route.pattern) + " has " +
                                      std::string(boost::beast::http::to_string(method)) +
                                      " twice");
        }
      }
      resource.methods.emplace_back(route.method, route.handler);
    }
  }

  /// The most specific resource whose pattern matches `path`, or nullopt (a 404).
  [[nodiscard]] std::optional<Found> find(boost::beast::http::verb method,
                                          std::string_view path) const {
    const Resource* best = nullptr;
    PathParams params;
    for (const Resource& resource : resources_) {
      if (best != nullptr && resource.pattern.specificity() <= best->pattern.specificity()) {
        continue;
      }
      if (auto matched = resource.pattern.match(path)) {
        best = &resource;
        params = std::move(*matched);
      }
    }
    if (best == nullptr) {
      return std::nullopt;
    }
    Found found{std::move(params), std::nullopt, {}};
    for (const auto& [m, handler] : best->methods) {
      if (m == method) {
        found.handler = handler;
      }
      found.allow +=
          (found.allow.empty() ? "" : ", ") + std::string(boost::beast::http::to_string(m));
    }
    return found;
  }

  /// Every route as (method, pattern), resources in the order they first appear.
  [[nodiscard]] std::vector<std::pair<boost::beast::http::verb, std::string>> routes() const {
    std::vector<std::pair<boost::beast::http::verb, std::string>> out;
    for (const Resource& resource : resources_) {
      for (const auto& method_and_handler : resource.methods) {
        out.emplace_back(method_and_handler.first, resource.pattern.text());
      }
    }
    return out;
  }

 private:
  struct Resource {
    PathPattern pattern;
    std::vector<std::pair<boost::beast::http::verb, Handler>> methods;
  };

  Resource& resource_for(std::string_view pattern) {
    for (Resource& resource : resources_) {
      if (resource.pattern.text() == pattern) {
        return resource;
      }
    }
    return resources_.emplace_back(Resource{PathPattern(pattern), {}});
  }

  std::vector<Resource> resources_;
};

}  // namespace easel::server
