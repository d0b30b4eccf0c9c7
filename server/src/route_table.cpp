#include "route_table.hpp"

#include <algorithm>

namespace easel::server {

PathPattern::PathPattern(std::string_view pattern) : text_(pattern) {
  const auto refuse = [&](const std::string& why) {
    throw std::invalid_argument("path pattern '" + text_ + "': " + why);
  };
  if (!pattern.starts_with('/')) {
    refuse("not an absolute path");
  }
  while (!pattern.empty()) {
    const auto open = pattern.find('{');
    if (open != 0) {
      const std::string_view literal = pattern.substr(0, open);
      if (literal.find('}') != std::string_view::npos) {
        refuse("a '}' without its '{'");
      }
      pieces_.push_back({false, std::string(literal)});
      specificity_ += literal.size();
      pattern.remove_prefix(literal.size());
      continue;
    }
    const auto close = pattern.find('}');
    if (close == std::string_view::npos) {
      refuse("an unclosed '{'");
    }
    const std::string name(pattern.substr(1, close - 1));
    if (name.empty() || name.find_first_of("{/") != std::string::npos) {
      refuse("a bad parameter");
    }
    // Two parameters in a row would have no boundary between them.
    if (!pieces_.empty() && pieces_.back().parameter) {
      refuse("two parameters in a row");
    }
    const bool repeated = std::any_of(pieces_.begin(), pieces_.end(), [&](const Piece& p) {
      return p.parameter && p.text == name;
    });
    if (repeated) {
      refuse("the parameter {" + name + "} twice");
    }
    pieces_.push_back({true, name});
    pattern.remove_prefix(close + 1);
  }
}

std::optional<PathParams> PathPattern::match(std::string_view path) const {
  PathParams params;
  if (!match_from(0, path, params)) {
    return std::nullopt;
  }
  return params;
}

bool PathPattern::match_from(std::size_t piece, std::string_view rest, PathParams& out) const {
  if (piece == pieces_.size()) {
    return rest.empty();
  }
  const Piece& p = pieces_[piece];
  if (!p.parameter) {
    return rest.starts_with(p.text) && match_from(piece + 1, rest.substr(p.text.size()), out);
  }
  // The longest value first: "{id}:cancel" on "a:b:cancel" gives id "a:b".
  const std::size_t segment_end = std::min(rest.find('/'), rest.size());
  for (std::size_t length = segment_end + 1; length-- > 0;) {
    if (match_from(piece + 1, rest.substr(length), out)) {
      out[p.text] = std::string(rest.substr(0, length));
      return true;
    }
  }
  return false;
}

}  // namespace easel::server
