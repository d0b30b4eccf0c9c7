#pragma once
// The one parser of URI query strings (RFC 3986 §3.4), for HTTP request targets and for the URIs
// that name arms and cameras ("ur://host?studio=FILE", "v4l2:/dev/video0?width=1280").
//
//   const auto [path, query] = core::split_query("/v1/jobs?limit=5&state=running");
//   for (const auto& [key, value] : core::parse_query_map(query)) ...
//
// Items are split at '&' (empty items are skipped), each at its first '=', and keys and values
// are percent-decoded (§2.1: "%2F" is '/'; '+' stays '+', as RFC 3986 says — only HTML forms mean a
// space by it). Malformed input throws QueryError with a message that names the item, for the
// caller to put behind its own context ("arm URI 'ur://…': …", an HTTP 400).

#include <charconv>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace easel::core {

class QueryError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct QueryItem {
  std::string key;                   ///< decoded
  std::optional<std::string> value;  ///< decoded; nullopt for an item without '=' ("flag")
  std::string raw;                   ///< the item as written, to pass it on untouched
};

/// {before '?', after '?'}; the query is empty when there is no '?'. Views into `uri`.
[[nodiscard]] std::pair<std::string_view, std::string_view> split_query(std::string_view uri);

/// Percent-decodes `text` (RFC 3986 §2.1). Throws QueryError for a '%' not followed by two hex
/// digits.
[[nodiscard]] std::string percent_decode(std::string_view text);

/// Every item of `query` in order. Throws QueryError for bad percent-encoding or an item with an
/// empty key ("=5").
[[nodiscard]] std::vector<QueryItem> parse_query(std::string_view query);

/// parse_query as key → value, for the queries whose keys are names: each key once and with a
/// value. Throws QueryError ("parameter 'limit' is given twice", "parameter 'limit' has no value").
[[nodiscard]] std::map<std::string, std::string> parse_query_map(std::string_view query);

/// `text` as a number when all of it is one ("12", "0.5", "-3"; not "", " 1", "1x" or "0x10"), for
/// the values of a query; nullopt otherwise. The caller names the item in its own message.
template <typename T>
[[nodiscard]] std::optional<T> parse_number(std::string_view text) {
  T value{};
  const char* const end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc{} || ptr != end) {
    return std::nullopt;
  }
  return value;
}

}  // namespace easel::core
