// The multipart/form-data parser on arbitrary bytes: the first line is the Content-Type header
// value, the rest the body, so one input exercises both multipart_boundary and parse_multipart.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "easel/server/multipart.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const auto newline = input.find('\n');
  const std::string_view content_type = input.substr(0, newline);
  const std::string_view body =
      newline == std::string_view::npos ? std::string_view() : input.substr(newline + 1);
  try {
    const std::string boundary = easel::server::multipart_boundary(content_type);
    const auto parts = easel::server::parse_multipart(body, boundary);
    // Every part body must lie inside the input: a view past its end would be a parser bug that
    // ASan only sees when someone reads it.
    for (const auto& part : parts) {
      if (part.body.data() < body.data() ||
          part.body.data() + part.body.size() > body.data() + body.size()) {
        __builtin_trap();
      }
    }
  } catch (const easel::server::MultipartError&) {
    // Refusing the input with a reason is the expected outcome for most of it.
  }
  return 0;
}
