#pragma once
// Every response and event the integration tests receive, checked against protocol/openapi.yaml.
//
// When EASEL_PROTOCOL_CHECK names a command (ctest sets it to protocol/tests/check_traffic.py with
// the spec), the test client appends each HTTP response and WebSocket frame to a traffic file of
// this process, and after the last test the command validates the file: a response or an event that
// disagrees with the spec fails the test program, with the checker's lines. Without the variable
// nothing is recorded.

#include <string>

namespace easel::server::testing {

struct HttpResult;
struct WsMessage;

void record_http(const std::string& method, const std::string& target, const HttpResult& result);
void record_ws(const std::string& target, const WsMessage& message);

}  // namespace easel::server::testing
