#include "easel/server/multipart.hpp"

#include <algorithm>
#include <cctype>
#include <set>

namespace easel::server {
namespace {

constexpr std::string_view kCrlf = "\r\n";

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t'))
    s.remove_suffix(1);
  return s;
}

// RFC 2046 bchars.
bool is_bchar(char c) {
  if (std::isalnum(static_cast<unsigned char>(c)) != 0) return true;
  return std::string_view("'()+_,-./:=? ").find(c) != std::string_view::npos;
}

bool is_token_char(char c) {
  if (c <= 32 || c >= 127) return false;
  return std::string_view("()<>@,;:\\\"/[]?={}").find(c) == std::string_view::npos;
}

// Parses `; key=value; key="quoted"` parameters. Keys are lower-cased; duplicates are refused.
std::vector<std::pair<std::string, std::string>> parse_parameters(std::string_view s,
                                                                  const char* what) {
  std::vector<std::pair<std::string, std::string>> params;
  while (true) {
    s = trim(s);
    if (s.empty()) return params;
    if (s.front() != ';')
      throw MultipartError(std::string(what) + ": expected ';' between parameters");
    s.remove_prefix(1);
    s = trim(s);
    std::size_t k = 0;
    while (k < s.size() && is_token_char(s[k]))
      ++k;
    if (k == 0 || k >= s.size() || s[k] != '=') {
      throw MultipartError(std::string(what) + ": malformed parameter");
    }
    std::string key = lower(s.substr(0, k));
    s.remove_prefix(k + 1);
    std::string value;
    if (!s.empty() && s.front() == '"') {
      std::size_t i = 1;
      bool closed = false;
      for (; i < s.size(); ++i) {
        if (s[i] == '\\') {
          if (i + 1 >= s.size()) break;
          value.push_back(s[++i]);
        } else if (s[i] == '"') {
          closed = true;
          break;
        } else if (s[i] == '\r' || s[i] == '\n' || s[i] == '\0') {
          break;
        } else {
          value.push_back(s[i]);
        }
      }
      if (!closed) throw MultipartError(std::string(what) + ": unterminated quoted string");
      s.remove_prefix(i + 1);
    } else {
      std::size_t v = 0;
      while (v < s.size() && is_token_char(s[v]))
        ++v;
      if (v == 0)
        throw MultipartError(std::string(what) + ": parameter '" + key + "' has no value");
      value = std::string(s.substr(0, v));
      s.remove_prefix(v);
    }
    for (const auto& p : params) {
      if (p.first == key) {
        throw MultipartError(std::string(what) + ": parameter '" + key + "' given twice");
      }
    }
    params.emplace_back(std::move(key), std::move(value));
  }
}

// Splits "type/subtype; params" into the lower-cased media type and the rest.
std::pair<std::string, std::string_view> split_media_type(std::string_view value) {
  const auto semi = value.find(';');
  const auto type = trim(value.substr(0, semi));
  return {lower(type), semi == std::string_view::npos ? std::string_view() : value.substr(semi)};
}

void parse_part_headers(std::string_view headers, FormPart& part) {
  bool have_disposition = false;
  bool have_type = false;
  while (!headers.empty()) {
    const auto end = headers.find(kCrlf);
    const std::string_view line = headers.substr(0, end);
    headers.remove_prefix(end == std::string_view::npos ? headers.size() : end + 2);
    if (line.find('\r') != std::string_view::npos || line.find('\n') != std::string_view::npos) {
      throw MultipartError("part header: bare CR or LF");
    }
    if (!line.empty() && (line.front() == ' ' || line.front() == '\t')) {
      throw MultipartError("part header: folded header lines are not accepted");
    }
    const auto colon = line.find(':');
    if (colon == std::string_view::npos || colon == 0) {
      throw MultipartError("part header: line without a field name");
    }
    const std::string field = lower(line.substr(0, colon));
    for (const char c : field) {
      if (!is_token_char(c)) throw MultipartError("part header: invalid field name");
    }
    const std::string_view value = trim(line.substr(colon + 1));
    if (field == "content-disposition") {
      if (have_disposition) throw MultipartError("part header: Content-Disposition given twice");
      have_disposition = true;
      auto [kind, rest] = split_media_type(value);
      if (kind != "form-data") {
        throw MultipartError("part header: Content-Disposition must be form-data, not '" + kind +
                             "'");
      }
      for (auto& [key, v] : parse_parameters(rest, "Content-Disposition")) {
        if (key == "name") {
          part.name = std::move(v);
        } else if (key == "filename") {
          part.filename = std::move(v);
        } else if (key == "filename*") {
          // RFC 7578 §4.2: senders must not use it; a strict receiver refuses rather than guesses.
          throw MultipartError("part header: filename* is not accepted");
        }
      }
    } else if (field == "content-type") {
      if (have_type) throw MultipartError("part header: Content-Type given twice");
      have_type = true;
      auto [type, rest] = split_media_type(value);
      const auto slash = type.find('/');
      if (slash == std::string::npos || slash == 0 || slash + 1 == type.size()) {
        throw MultipartError("part header: Content-Type '" + type + "' is not type/subtype");
      }
      (void)parse_parameters(rest, "Content-Type");
      part.content_type = std::move(type);
    } else if (field == "content-transfer-encoding") {
      throw MultipartError(
          "part header: Content-Transfer-Encoding is not accepted (RFC 7578 §4.7)");
    }
    // Other part headers carry nothing a form needs; they are allowed and ignored.
  }
  if (!have_disposition) throw MultipartError("part without a Content-Disposition header");
  if (part.name.empty()) throw MultipartError("part without a name");
}

}  // namespace

std::string multipart_boundary(std::string_view content_type) {
  auto [type, rest] = split_media_type(content_type);
  if (type != "multipart/form-data") {
    throw MultipartError("Content-Type must be multipart/form-data, not '" + type + "'");
  }
  std::string boundary;
  for (auto& [key, value] : parse_parameters(rest, "Content-Type")) {
    if (key == "boundary") boundary = std::move(value);
  }
  if (boundary.empty()) throw MultipartError("Content-Type has no boundary parameter");
  if (boundary.size() > 70) throw MultipartError("boundary is longer than 70 characters");
  if (boundary.back() == ' ') throw MultipartError("boundary ends with a space");
  for (const char c : boundary) {
    if (!is_bchar(c)) throw MultipartError("boundary has a character RFC 2046 does not allow");
  }
  return boundary;
}

std::vector<FormPart> parse_multipart(std::string_view body, std::string_view boundary,
                                      const MultipartLimits& limits) {
  if (boundary.empty() || boundary.size() > 70) throw MultipartError("invalid boundary");
  const std::string first = "--" + std::string(boundary);
  const std::string delimiter = "\r\n--" + std::string(boundary);
  if (body.substr(0, first.size()) != first) {
    throw MultipartError("body does not start with the boundary (no preamble is accepted)");
  }
  std::size_t pos = first.size();
  std::vector<FormPart> parts;
  std::set<std::string> names;
  while (true) {
    const std::string_view after = body.substr(pos);
    if (after.substr(0, 2) == "--") {
      const std::string_view epilogue = after.substr(2);
      if (!epilogue.empty() && epilogue != kCrlf) {
        throw MultipartError("data after the closing boundary");
      }
      if (parts.empty()) throw MultipartError("no parts");
      return parts;
    }
    if (after.substr(0, 2) != kCrlf) {
      throw MultipartError("boundary not followed by CRLF");
    }
    pos += 2;
    if (parts.size() == limits.max_parts) {
      throw MultipartError("more than " + std::to_string(limits.max_parts) + " parts");
    }
    const std::string_view rest = body.substr(pos);
    FormPart part;
    std::string_view headers;
    if (rest.substr(0, 2) == kCrlf) {
      headers = {};
      pos += 2;
    } else {
      const auto end = rest.find("\r\n\r\n");
      const std::size_t limit = std::min(rest.size(), limits.max_part_header_bytes);
      if (end == std::string_view::npos || end > limit) {
        throw MultipartError(end == std::string_view::npos
                                 ? "part headers are not terminated by an empty line"
                                 : "part headers are longer than " +
                                       std::to_string(limits.max_part_header_bytes) + " bytes");
      }
      headers = rest.substr(0, end);
      pos += end + 4;
    }
    parse_part_headers(headers, part);
    if (part.name.size() > limits.max_name_bytes) throw MultipartError("part name is too long");
    if (!names.insert(part.name).second) {
      throw MultipartError("part '" + part.name + "' given twice");
    }
    const auto end = body.find(delimiter, pos);
    if (end == std::string_view::npos) {
      throw MultipartError("part '" + part.name +
                           "' is not closed by a boundary (truncated body?)");
    }
    part.body = body.substr(pos, end - pos);
    parts.push_back(std::move(part));
    pos = end + delimiter.size();
  }
}

}  // namespace easel::server
