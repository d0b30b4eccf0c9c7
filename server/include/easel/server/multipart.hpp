#pragma once
// A strict multipart/form-data parser (RFC 7578 on RFC 2046) for bodies already held in memory (the
// HTTP layer caps their size). Pure functions: no I/O, no allocation beyond the part list, so they
// are easy to fuzz. Anything outside the strict grammar is refused with a MultipartError saying
// what.

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace easel::server {

class MultipartError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct MultipartLimits {
  std::size_t max_parts = 8;
  std::size_t max_part_header_bytes = 1024;  ///< all header lines of one part together
  std::size_t max_name_bytes = 64;           ///< the form field name
};

struct FormPart {
  std::string name;          ///< Content-Disposition name
  std::string filename;      ///< Content-Disposition filename, empty when absent
  std::string content_type;  ///< lower-cased media type without parameters; "" when absent
  std::string_view body;     ///< points into the parsed body
};

/// The boundary of a `multipart/form-data; boundary=...` Content-Type (quoted or not). Throws when
/// the type is not multipart/form-data or the boundary is missing or not 1–70 RFC 2046 characters.
[[nodiscard]] std::string multipart_boundary(std::string_view content_type);

/// Splits `body` into parts. No preamble; CRLF line ends only; every part has a Content-Disposition
/// of form-data with a non-empty name; names are unique; only CRLF may follow the closing
/// delimiter.
[[nodiscard]] std::vector<FormPart> parse_multipart(std::string_view body,
                                                    std::string_view boundary,
                                                    const MultipartLimits& limits = {});

}  // namespace easel::server
