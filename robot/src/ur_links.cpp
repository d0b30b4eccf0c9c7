#include "ur_links.hpp"

#include <chrono>

namespace easel::robot::detail {
namespace {

using Clock = std::chrono::steady_clock;

Millis remaining(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<Millis>(deadline - Clock::now());
  return left.count() > 0 ? left : Millis(0);
}

template <std::size_t N>
std::array<double, N> take(const rtde::Value& v) {
  std::array<double, N> a{};
  for (std::size_t i = 0; i < N && i < v.size(); ++i)
    a[i] = v[i];
  return a;
}

// RTDE integers arrive widened to double; a hostile value must not make the conversion undefined.
int to_int(double v) {
  if (!(v >= -2147483648.0 && v <= 2147483647.0)) return -1;
  return static_cast<int>(v);
}

}  // namespace

void DashboardLink::connect(const std::string& host, std::uint16_t port, Millis timeout) {
  socket_.connect(host, port, timeout);
  const std::string greeting = socket_.read_line(timeout);
  if (greeting.rfind("Connected:", 0) != 0) {
    socket_.close();
    throw LinkError(ErrorCode::protocol_error,
                    "dashboard server: unexpected greeting '" + greeting.substr(0, 80) + "'");
  }
}

std::string DashboardLink::command(const std::string& line, Millis timeout) {
  socket_.write(line + "\n", timeout);
  return socket_.read_line(timeout);
}

std::string DashboardLink::command_expect(const std::string& line, const std::string& expected,
                                          Millis timeout) {
  std::string reply = command(line, timeout);
  if (reply.rfind(expected, 0) != 0) {
    throw LinkError(ErrorCode::controller_error,
                    "dashboard server refused '" + line + "': " + reply);
  }
  return reply;
}

std::vector<std::string> driver_output_recipe(const RtdeRegisters& registers) {
  return {"timestamp",
          "actual_TCP_pose",
          "actual_q",
          "actual_TCP_force",
          "runtime_state",
          "robot_mode",
          "safety_mode",
          "output_int_register_" + std::to_string(registers.progress),
          "output_int_register_" + std::to_string(registers.consumed)};
}

void RtdeLink::connect(const std::string& host, std::uint16_t port, Millis timeout,
                       double frequency_hz, const RtdeRegisters& registers) {
  buffer_.clear();
  socket_.connect(host, port, timeout);
  try {
    socket_.write(rtde::encode_request_protocol_version(rtde::kProtocolVersion), timeout);
    const auto accepted =
        rtde::parse_accepted(await_reply(rtde::PackageType::request_protocol_version, timeout),
                             rtde::PackageType::request_protocol_version);
    if (!accepted.ok()) throw LinkError(ErrorCode::protocol_error, "RTDE: " + accepted.error);
    if (!*accepted.value) {
      throw LinkError(ErrorCode::protocol_error, "RTDE: the controller refused protocol version " +
                                                     std::to_string(rtde::kProtocolVersion) +
                                                     " (needs software ≥ 3.2.19171)");
    }
    socket_.write(rtde::encode_get_urcontrol_version(), timeout);
    const auto version = rtde::parse_urcontrol_version(
        await_reply(rtde::PackageType::get_urcontrol_version, timeout));
    if (!version.ok()) throw LinkError(ErrorCode::protocol_error, "RTDE: " + version.error);
    version_ = *version.value;

    const auto names = driver_output_recipe(registers);
    socket_.write(rtde::encode_setup_outputs(frequency_hz, names), timeout);
    const auto recipe = rtde::parse_setup_outputs_reply(
        await_reply(rtde::PackageType::setup_outputs, timeout), names);
    if (!recipe.ok()) throw LinkError(ErrorCode::protocol_error, "RTDE: " + recipe.error);
    recipe_ = *recipe.value;
    const std::vector<rtde::FieldType> expected = {
        rtde::FieldType::dbl,      rtde::FieldType::vector6d, rtde::FieldType::vector6d,
        rtde::FieldType::vector6d, rtde::FieldType::uint32,   rtde::FieldType::int32,
        rtde::FieldType::int32,    rtde::FieldType::int32,    rtde::FieldType::int32};
    if (recipe_.types != expected) {
      throw LinkError(ErrorCode::protocol_error,
                      "RTDE: the output recipe came back with unexpected field types");
    }

    // The keep-alive the control program's watchdog (rtde_set_watchdog) listens to.
    const std::vector<std::string> inputs = {"input_int_register_" +
                                             std::to_string(registers.keepalive)};
    socket_.write(rtde::encode_setup_inputs(inputs), timeout);
    const auto input_recipe = rtde::parse_setup_inputs_reply(
        await_reply(rtde::PackageType::setup_inputs, timeout), inputs);
    if (!input_recipe.ok()) {
      throw LinkError(ErrorCode::protocol_error, "RTDE: " + input_recipe.error);
    }
    input_recipe_ = *input_recipe.value;
    if (input_recipe_.types != std::vector<rtde::FieldType>{rtde::FieldType::int32}) {
      throw LinkError(ErrorCode::protocol_error,
                      "RTDE: the keep-alive input came back with an unexpected type");
    }

    socket_.write(rtde::encode_start(), timeout);
    const auto started = rtde::parse_accepted(await_reply(rtde::PackageType::start, timeout),
                                              rtde::PackageType::start);
    if (!started.ok()) throw LinkError(ErrorCode::protocol_error, "RTDE: " + started.error);
    if (!*started.value)
      throw LinkError(ErrorCode::protocol_error,
                      "RTDE: the controller refused to start the stream");
  } catch (const LinkError&) {
    socket_.close();
    throw;
  }
}

rtde::Frame RtdeLink::read_frame(Millis timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    auto r = rtde::next_frame(buffer_);
    if (r.status == rtde::FrameStatus::complete) {
      buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(r.consumed));
      return std::move(r.frame);
    }
    if (r.status == rtde::FrameStatus::malformed) {
      socket_.close();
      throw LinkError(ErrorCode::protocol_error, "RTDE: " + r.error);
    }
    const Millis left = remaining(deadline);
    if (left.count() == 0) {
      throw LinkError(ErrorCode::timeout, "RTDE: no complete package within " +
                                              std::to_string(timeout.count()) + " ms");
    }
    socket_.read_some(buffer_, left);
  }
}

rtde::Frame RtdeLink::await_reply(rtde::PackageType type, Millis timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    rtde::Frame f = read_frame(remaining(deadline));
    if (f.type == type) return f;
    // Text messages and data packages may arrive at any time; other replies out of order are
    // skipped too.
    if (f.type == rtde::PackageType::text_message) {
      const auto m = rtde::parse_text_message(f);
      if (m.ok()) last_message_ = m.value->source + ": " + m.value->message;
    }
  }
}

RtdeSample RtdeLink::read_sample(Millis timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    const rtde::Frame f = read_frame(remaining(deadline));
    if (f.type == rtde::PackageType::text_message) {
      const auto m = rtde::parse_text_message(f);
      if (!m.ok()) throw LinkError(ErrorCode::protocol_error, "RTDE: " + m.error);
      last_message_ = m.value->source + ": " + m.value->message;
      continue;
    }
    if (f.type != rtde::PackageType::data_package) continue;
    const auto values = rtde::parse_data_package(f, recipe_);
    if (!values.ok()) {
      socket_.close();
      throw LinkError(ErrorCode::protocol_error, "RTDE: " + values.error);
    }
    const auto& v = *values.value;
    RtdeSample s;
    s.timestamp_s = v[0][0];
    s.tcp_pose = take<6>(v[1]);
    s.q = take<6>(v[2]);
    s.tcp_force = take<6>(v[3]);
    s.runtime_state = to_int(v[4][0]);
    s.robot_mode = to_int(v[5][0]);
    s.safety_mode = to_int(v[6][0]);
    s.progress_register = to_int(v[7][0]);
    s.consumed_register = to_int(v[8][0]);
    return s;
  }
}

void RtdeLink::discard_received(Millis timeout) {
  // Bounded: a stream that outruns the reader still ends the loop (256 KiB, ~1,000 packages).
  for (int reads = 0; reads < 64 && socket_.available() > 0; ++reads)
    socket_.read_some(buffer_, timeout);
  for (;;) {
    auto r = rtde::next_frame(buffer_);
    if (r.status != rtde::FrameStatus::complete) return;  // a malformed one: read_sample says so
    if (r.frame.type == rtde::PackageType::text_message) {
      const auto m = rtde::parse_text_message(r.frame);
      if (m.ok()) last_message_ = m.value->source + ": " + m.value->message;
    }
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(r.consumed));
  }
}

void RtdeLink::write_keepalive(std::int32_t counter, Millis timeout) {
  socket_.write(rtde::encode_data_package(input_recipe_, {{static_cast<double>(counter)}}),
                timeout);
}

void RtdeLink::close() {
  // Polite pause first is pointless on a link we are abandoning; closing ends the stream
  // server-side.
  socket_.close();
  buffer_.clear();
}

void send_program(const std::string& host, std::uint16_t port, const std::string& script,
                  Millis timeout) {
  TimedSocket s("secondary interface");
  s.connect(host, port, timeout);
  s.write(script, timeout);
  // The controller streams state packages on this port that we never read. Closing with them unread
  // would reset the connection (RST), which may discard the script before the controller has read
  // it; so end our side first and drain briefly until the controller closes or the drain time is
  // up.
  s.shutdown_send();
  const auto deadline = std::chrono::steady_clock::now() + std::min(timeout, Millis(200));
  std::vector<std::uint8_t> discard;
  try {
    while (std::chrono::steady_clock::now() < deadline) {
      discard.clear();
      s.read_some(discard, std::max(Millis(1), remaining(deadline)));
    }
  } catch (const LinkError&) {
    // End of stream or the drain time ran out: either way the script has been delivered.
  }
  s.close();
}

}  // namespace easel::robot::detail
