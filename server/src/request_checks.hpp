#pragma once
// Checks on a request header made before its body is read: the framing shapes used for request
// smuggling that Beast 1.74 accepts (ECOSYSTEM.md §1.2), and Content-Length against the route's
// limit.

#include <boost/beast/http/empty_body.hpp>
#include <boost/beast/http/fields.hpp>
#include <boost/beast/http/message.hpp>
#include <optional>

#include "reply.hpp"

namespace easel::server {

using RequestHeader = boost::beast::http::request_header<>;

/// A 400 problem when the framing is ambiguous: Transfer-Encoding other than exactly "chunked",
/// Transfer-Encoding together with Content-Length, Transfer-Encoding on HTTP/1.0, several
/// Content-Length or Transfer-Encoding fields, or a Host field missing on HTTP/1.1 or given twice.
[[nodiscard]] std::optional<Reply> check_framing(const RequestHeader& header);

/// True for the requests whose handling takes long (decoding and checking uploaded images, running
/// a calibration, capturing from a camera, rectifying a canvas photo): every POST with a body of
/// pictures and POST /v1/captures. HttpSession hands these to the blocking pool so the I/O threads
/// keep answering everyone else meanwhile.
[[nodiscard]] bool runs_long(const RequestHeader& header);

/// The body limit of the route the header asks for.
[[nodiscard]] std::size_t body_limit_for(const RequestHeader& header, std::size_t upload_limit,
                                         std::size_t small_limit);

}  // namespace easel::server
