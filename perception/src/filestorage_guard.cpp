#include "filestorage_guard.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace easel::perception::detail {
namespace {

// Appends the pieces of a message: GCC 12 warns falsely (-Wrestrict, PR 105651) on chains of
// "literal" + std::string.
template <class... Pieces>
[[noreturn]] void refuse(const Pieces&... pieces) {
  std::string why = "calibration: ";
  (why.append(pieces), ...);
  throw std::invalid_argument(why);
}

std::string line_label(std::size_t line) {
  std::string s = "line ";
  s.append(std::to_string(line));
  return s;
}

// Quote-unaware on purpose: an overestimate only refuses files no calibration tool writes.
void check_nesting(std::string_view text, int max_nesting) {
  int depth = 0;
  std::size_t line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    const char next = i + 1 < text.size() ? text[i + 1] : '\0';
    if (c == '\n') ++line;
    if (c == '[' || c == '{' || (c == '<' && next != '/' && next != '?' && next != '!')) {
      if (++depth > max_nesting) {
        refuse("nested deeper than ", std::to_string(max_nesting), " levels (", line_label(line),
               ")");
      }
    } else if (c == ']' || c == '}' || (c == '<' && next == '/') || (c == '/' && next == '>')) {
      depth = std::max(depth - 1, 0);
    }
  }
}

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \r");
  return s.substr(b, e - b + 1);
}

// OpenCV's YAML reader skips '%' directives, then takes the first "---" as the document start; the
// document's top level ends where a line is indented less than its first key, and the reader then
// skips three bytes and looks for "---" or "..." — and loops forever on anything else starting
// with '-'. A top level starting at column 0 cannot end early, so only "..." (refused) or the end
// of the text ends it.
void check_yaml_document(std::string_view text) {
  bool header_done = false;  // directives and the optional "---" are behind us
  bool content = false;      // the first key has been seen
  std::size_t line_no = 0;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto end = std::min(text.find('\n', start), text.size());
    const std::string_view line = text.substr(start, end - start);
    start = end + 1;
    ++line_no;
    const std::string_view t = trim(line);
    if (t.empty() || t.front() == '#') continue;  // blank or comment (OpenCV skips both)
    if (t.substr(0, 3) == "..." || (content && t.substr(0, 3) == "---")) {
      refuse("'", t.substr(0, 3), "' at ", line_label(line_no),
             ": only one YAML document is accepted");
    }
    if (!content && !header_done && t.front() == '%') continue;
    if (!content && !header_done && t.substr(0, 3) == "---") {
      const std::string_view rest = trim(t.substr(3));
      if (!rest.empty() && rest.front() != '#') {
        refuse("text after '---' at ", line_label(line_no),
               ": the document must start on the next line");
      }
      header_done = true;
      continue;
    }
    if (!content) {
      const char c = line.front();
      const bool key_start = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
      if (!key_start) {
        refuse("the top level must be a map whose keys start at column 0 (", line_label(line_no),
               ")");
      }
      content = true;
    }
  }
}

}  // namespace

void check_filestorage_text(std::string_view text, const FileStorageTextLimits& limits) {
  if (text.size() > limits.max_bytes) {
    refuse("larger than ", std::to_string(limits.max_bytes), " bytes");
  }
  std::size_t line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n') ++line;
    if (u < 0x20 && c != '\n' && c != '\r' && c != '\t') {
      refuse("control character ", std::to_string(u), " at ", line_label(line));
    }
    // OpenCV splits lines at '\n' only but stops reading a line at '\r': a lone CR would make
    // its view of where lines start differ from the check below.
    if (c == '\r' && (i + 1 == text.size() || text[i + 1] != '\n')) {
      refuse("a carriage return without a line feed at ", line_label(line));
    }
  }
  check_nesting(text, limits.max_nesting);
  // OpenCV picks the format from the first bytes, after an optional UTF-8 byte-order mark.
  std::string_view body = text;
  if (body.substr(0, 3) == "\xEF\xBB\xBF") body.remove_prefix(3);
  if (body.substr(0, 5) == "%YAML") check_yaml_document(body);
}

}  // namespace easel::perception::detail
