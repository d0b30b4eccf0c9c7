#include "easel/core/query.hpp"

namespace easel::core {
namespace {

int hex_digit(char c) {
  if (c >= '0' && c <= '9') {
    return c - '0';
  }
  if (c >= 'a' && c <= 'f') {
    return c - 'a' + 10;
  }
  if (c >= 'A' && c <= 'F') {
    return c - 'A' + 10;
  }
  return -1;
}

// Keys echo into error messages: a long one is cut.
std::string shown(std::string_view text) {
  constexpr std::size_t kMax = 40;
  return "'" + std::string(text.substr(0, kMax)) + (text.size() > kMax ? "...'" : "'");
}

}  // namespace

std::pair<std::string_view, std::string_view> split_query(std::string_view uri) {
  const auto q = uri.find('?');
  if (q == std::string_view::npos) {
    return {uri, {}};
  }
  return {uri.substr(0, q), uri.substr(q + 1)};
}

std::string percent_decode(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '%') {
      out.push_back(text[i]);
      continue;
    }
    const bool two_more = i + 2 < text.size();
    const int hi = two_more ? hex_digit(text[i + 1]) : -1;
    const int lo = two_more ? hex_digit(text[i + 2]) : -1;
    if (hi < 0 || lo < 0) {
      throw QueryError("bad percent-encoding in " + shown(text) +
                       " ('%' must be followed by two hex digits)");
    }
    out.push_back(static_cast<char>(hi * 16 + lo));
    i += 2;
  }
  return out;
}

std::vector<QueryItem> parse_query(std::string_view query) {
  std::vector<QueryItem> items;
  while (!query.empty()) {
    const auto amp = query.find('&');
    const std::string_view raw = query.substr(0, amp);
    query.remove_prefix(amp == std::string_view::npos ? query.size() : amp + 1);
    if (raw.empty()) {
      continue;
    }
    const auto eq = raw.find('=');
    QueryItem item;
    item.raw = std::string(raw);
    item.key = percent_decode(raw.substr(0, eq));
    if (item.key.empty()) {
      throw QueryError("a query parameter without a name: " + shown(raw));
    }
    if (eq != std::string_view::npos) {
      item.value = percent_decode(raw.substr(eq + 1));
    }
    items.push_back(std::move(item));
  }
  return items;
}

std::map<std::string, std::string> parse_query_map(std::string_view query) {
  std::map<std::string, std::string> out;
  for (auto& item : parse_query(query)) {
    if (!item.value) {
      throw QueryError("parameter " + shown(item.key) + " has no value");
    }
    if (!out.emplace(item.key, std::move(*item.value)).second) {
      throw QueryError("parameter " + shown(item.key) + " is given twice");
    }
  }
  return out;
}

}  // namespace easel::core
