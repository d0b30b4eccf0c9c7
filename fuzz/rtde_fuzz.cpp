// The RTDE byte stream from a UR controller: frames split off the front of the input, each handed
// to every decoder. An 'O' reply that parses becomes the recipe later 'U' packages are decoded
// with, as the driver does. The decoders report errors as values, so nothing may throw.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "easel/robot/rtde.hpp"

namespace rtde = easel::robot::rtde;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::vector<std::string> names = {
      "timestamp",  "actual_TCP_pose", "actual_q",      "actual_TCP_force",
      "robot_mode", "safety_mode",     "runtime_state", "output_int_register_24"};
  std::span<const std::uint8_t> bytes(data, size);
  std::optional<rtde::OutputRecipe> recipe;
  while (!bytes.empty()) {
    const auto r = rtde::next_frame(bytes);
    if (r.status != rtde::FrameStatus::complete) break;
    if (r.consumed < rtde::kHeaderSize || r.consumed > bytes.size() ||
        r.frame.payload.size() != r.consumed - rtde::kHeaderSize) {
      __builtin_trap();
    }
    bytes = bytes.subspan(r.consumed);
    const rtde::Frame& f = r.frame;
    (void)rtde::parse_accepted(f, f.type);
    (void)rtde::parse_urcontrol_version(f);
    (void)rtde::parse_text_message(f);
    (void)rtde::parse_request_protocol_version(f);
    (void)rtde::parse_setup_outputs_request(f);
    if (auto reply = rtde::parse_setup_outputs_reply(f, names); reply.ok()) {
      if (reply.value->types.size() != names.size()) __builtin_trap();
      recipe = *reply.value;
    }
    if (recipe) {
      const auto values = rtde::parse_data_package(f, *recipe);
      if (values.ok() && values.value->size() != recipe->types.size()) __builtin_trap();
    }
  }
  return 0;
}
