#include "easel/robot/rtde.hpp"

#include <gtest/gtest.h>

#include <random>

namespace easel::robot::rtde {
namespace {

Frame only_frame(const std::vector<std::uint8_t>& bytes) {
  const auto r = next_frame(bytes);
  EXPECT_EQ(r.status, FrameStatus::complete) << r.error;
  EXPECT_EQ(r.consumed, bytes.size());
  return r.frame;
}

OutputRecipe sample_recipe() {
  OutputRecipe r;
  r.id = 3;
  r.names = {"timestamp",
             "actual_q",
             "runtime_state",
             "safety_mode",
             "output_int_register_0",
             "actual_digital_input_bits"};
  r.types = {FieldType::dbl,   FieldType::vector6d, FieldType::uint32,
             FieldType::int32, FieldType::int32,    FieldType::uint64};
  return r;
}

TEST(Rtde, HeaderIsBigEndianSizeIncludingHeaderThenType) {
  const auto bytes = encode_request_protocol_version(2);
  ASSERT_EQ(bytes.size(), 5u);
  EXPECT_EQ(bytes[0], 0x00);
  EXPECT_EQ(bytes[1], 0x05);
  EXPECT_EQ(bytes[2], 'V');
  EXPECT_EQ(bytes[3], 0x00);
  EXPECT_EQ(bytes[4], 0x02);
  EXPECT_EQ(*parse_request_protocol_version(only_frame(bytes)).value, 2);
}

TEST(Rtde, SetupOutputsCarriesFrequencyAndNames) {
  const auto bytes = encode_setup_outputs(125.0, {"actual_q", "runtime_state"});
  const auto req = parse_setup_outputs_request(only_frame(bytes));
  ASSERT_TRUE(req.ok()) << req.error;
  EXPECT_EQ(req.value->frequency_hz, 125.0);
  EXPECT_EQ(req.value->names, (std::vector<std::string>{"actual_q", "runtime_state"}));
}

TEST(Rtde, SetupOutputsReplyNamesUnknownField) {
  const auto good =
      parse_setup_outputs_reply(only_frame(encode_setup_outputs_reply(1, {"VECTOR6D", "UINT32"})),
                                {"actual_q", "runtime_state"});
  ASSERT_TRUE(good.ok()) << good.error;
  EXPECT_EQ(good.value->types, (std::vector<FieldType>{FieldType::vector6d, FieldType::uint32}));
  const auto bad = parse_setup_outputs_reply(
      only_frame(encode_setup_outputs_reply(1, {"VECTOR6D", "NOT_FOUND"})),
      {"actual_q", "actual_qq"});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error.find("actual_qq"), std::string::npos);
  const auto short_list = parse_setup_outputs_reply(
      only_frame(encode_setup_outputs_reply(1, {"VECTOR6D"})), {"actual_q", "runtime_state"});
  EXPECT_FALSE(short_list.ok());
}

TEST(Rtde, SetupInputsIsTheCommaJoinedNamesAsUrsClientSendsThem) {
  // UR's rtde.py: payload = bytearray(",".join(variables), "utf-8") after the >HB header.
  const auto bytes = encode_setup_inputs({"input_int_register_24", "input_int_register_25"});
  const std::string names = "input_int_register_24,input_int_register_25";
  ASSERT_EQ(bytes.size(), 3 + names.size());
  EXPECT_EQ(bytes[0] * 256 + bytes[1], static_cast<int>(bytes.size()));
  EXPECT_EQ(bytes[2], 'I');
  EXPECT_EQ(std::string(bytes.begin() + 3, bytes.end()), names);
  const auto req = parse_setup_inputs_request(only_frame(bytes));
  ASSERT_TRUE(req.ok()) << req.error;
  EXPECT_EQ(*req.value,
            (std::vector<std::string>{"input_int_register_24", "input_int_register_25"}));
}

TEST(Rtde, SetupInputsReplyRefusesAFieldInUseOrUnknown) {
  const std::vector<std::string> names = {"input_int_register_24"};
  const auto good =
      parse_setup_inputs_reply(only_frame(encode_setup_inputs_reply(2, {"INT32"})), names);
  ASSERT_TRUE(good.ok()) << good.error;
  EXPECT_EQ(good.value->id, 2);
  EXPECT_EQ(good.value->types, std::vector<FieldType>{FieldType::int32});
  const auto in_use =
      parse_setup_inputs_reply(only_frame(encode_setup_inputs_reply(2, {"IN_USE"})), names);
  ASSERT_FALSE(in_use.ok());
  EXPECT_NE(in_use.error.find("another RTDE client already writes"), std::string::npos);
  const auto unknown =
      parse_setup_inputs_reply(only_frame(encode_setup_inputs_reply(2, {"NOT_FOUND"})), names);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error.find("input field 'input_int_register_24'"), std::string::npos);
  // An output reply is not an input reply.
  EXPECT_FALSE(
      parse_setup_inputs_reply(only_frame(encode_setup_outputs_reply(2, {"INT32"})), names).ok());
}

TEST(Rtde, DataPackageRoundTrips) {
  const auto recipe = sample_recipe();
  const std::vector<Value> values = {
      {12.5}, {0.1, -0.2, 0.3, -0.4, 0.5, 3.14159}, {2}, {3}, {-65536 * 7 - 3}, {1ull << 40}};
  const auto parsed = parse_data_package(only_frame(encode_data_package(recipe, values)), recipe);
  ASSERT_TRUE(parsed.ok()) << parsed.error;
  EXPECT_EQ(*parsed.value, values);
}

TEST(Rtde, DataPackageOfWrongSizeOrRecipeIsAnError) {
  const auto recipe = sample_recipe();
  const std::vector<Value> values = {{1}, {0, 0, 0, 0, 0, 0}, {2}, {1}, {0}, {0}};
  auto frame = only_frame(encode_data_package(recipe, values));
  frame.payload.pop_back();
  EXPECT_NE(parse_data_package(frame, recipe).error.find("data bytes"), std::string::npos);
  auto other = recipe;
  other.id = 4;
  EXPECT_NE(parse_data_package(only_frame(encode_data_package(recipe, values)), other)
                .error.find("recipe"),
            std::string::npos);
}

TEST(Rtde, TextMessageVersion2Layout) {
  const TextMessage m{"protective stop", "Controller", 1};
  const auto bytes = encode_text_message(m);
  EXPECT_EQ(bytes[3], m.message.size());
  const auto parsed = parse_text_message(only_frame(bytes));
  ASSERT_TRUE(parsed.ok()) << parsed.error;
  EXPECT_EQ(parsed.value->message, m.message);
  EXPECT_EQ(parsed.value->source, m.source);
  EXPECT_EQ(parsed.value->level, 1);
  Frame truncated = only_frame(bytes);
  truncated.payload.resize(5);
  EXPECT_FALSE(parse_text_message(truncated).ok());
}

TEST(Rtde, AcceptedRepliesAndControllerVersion) {
  EXPECT_TRUE(
      *parse_accepted(only_frame(encode_accepted(PackageType::start, true)), PackageType::start)
           .value);
  EXPECT_FALSE(
      *parse_accepted(only_frame(encode_accepted(PackageType::request_protocol_version, false)),
                      PackageType::request_protocol_version)
           .value);
  // A reply of the wrong type is an error, not a refusal.
  EXPECT_FALSE(
      parse_accepted(only_frame(encode_accepted(PackageType::pause, true)), PackageType::start)
          .ok());
  const auto v = parse_urcontrol_version(only_frame(encode_urcontrol_version({5, 12, 3, 4})));
  ASSERT_TRUE(v.ok());
  EXPECT_EQ(v.value->minor, 12u);
  EXPECT_EQ(v.value->build, 4u);
}

TEST(Rtde, FramingHandlesPartialAndBackToBackPackages) {
  auto a = encode_start();
  const auto b = encode_accepted(PackageType::start, true);
  a.insert(a.end(), b.begin(), b.end());
  for (std::size_t cut = 0; cut < 3; ++cut) {
    EXPECT_EQ(next_frame(std::span(a.data(), cut)).status, FrameStatus::need_more);
  }
  const auto first = next_frame(a);
  ASSERT_EQ(first.status, FrameStatus::complete);
  EXPECT_EQ(first.consumed, 3u);
  const auto second = next_frame(std::span(a).subspan(first.consumed));
  ASSERT_EQ(second.status, FrameStatus::complete);
  EXPECT_EQ(second.frame.type, PackageType::start);
  EXPECT_EQ(second.frame.payload.size(), 1u);
}

TEST(Rtde, MalformedHeadersAreRejectedWithReasons) {
  const std::vector<std::uint8_t> tiny{0x00, 0x02, 'U'};
  EXPECT_NE(next_frame(tiny).error.find("smaller"), std::string::npos);
  const std::vector<std::uint8_t> huge{0xff, 0xff, 'U'};
  EXPECT_NE(next_frame(huge).error.find("exceeds"), std::string::npos);
  const std::vector<std::uint8_t> unknown{0x00, 0x03, 'Z'};
  EXPECT_NE(next_frame(unknown).error.find("unknown"), std::string::npos);
}

// Fuzz: random bytes and mutated valid packages through the framer and every decoder. The
// properties: no crash or sanitizer report, `consumed` never exceeds the input, and complete frames
// re-encode to exactly the bytes they came from.
TEST(Rtde, FuzzedInputNeverBreaksTheParser) {
  std::mt19937 rng(20261213);
  std::uniform_int_distribution<int> byte(0, 255);
  const auto recipe = sample_recipe();
  const std::vector<std::vector<std::uint8_t>> seeds = {
      encode_request_protocol_version(2),
      encode_setup_outputs_reply(3, {"DOUBLE", "VECTOR6D", "UINT32", "INT32", "INT32", "UINT64"}),
      encode_text_message({"hello", "src", 2}),
      encode_data_package(recipe, {{1}, {1, 2, 3, 4, 5, 6}, {2}, {1}, {5}, {9}}),
      encode_urcontrol_version({5, 1, 2, 3}),
  };
  int complete = 0;
  for (int iter = 0; iter < 60000; ++iter) {
    std::vector<std::uint8_t> input;
    if (iter % 2 == 0) {
      input.resize(static_cast<std::size_t>(byte(rng) % 64));
      for (auto& b : input)
        b = static_cast<std::uint8_t>(byte(rng));
      // Keep the size field plausible often enough to reach the payload decoders.
      if (input.size() >= 3 && iter % 4 == 0) {
        input[0] = 0;
        input[1] = static_cast<std::uint8_t>(input.size());
        input[2] = "VvMUOISP"[byte(rng) % 8];
      }
    } else {
      input = seeds[static_cast<std::size_t>(iter / 2) % seeds.size()];
      const int flips = 1 + byte(rng) % 4;
      for (int f = 0; f < flips; ++f)
        input[static_cast<std::size_t>(byte(rng)) % input.size()] =
            static_cast<std::uint8_t>(byte(rng));
      if (byte(rng) % 3 == 0)
        input.resize(static_cast<std::size_t>(byte(rng)) % (input.size() + 1));
    }
    std::span<const std::uint8_t> rest(input);
    for (int guard = 0; guard < 100 && !rest.empty(); ++guard) {
      const auto r = next_frame(rest);
      if (r.status != FrameStatus::complete) break;
      ASSERT_LE(r.consumed, rest.size());
      ASSERT_GE(r.consumed, kHeaderSize);
      ASSERT_EQ(encode_frame(r.frame.type, r.frame.payload),
                std::vector<std::uint8_t>(rest.begin(),
                                          rest.begin() + static_cast<std::ptrdiff_t>(r.consumed)));
      ++complete;
      (void)parse_accepted(r.frame, r.frame.type);
      (void)parse_urcontrol_version(r.frame);
      (void)parse_setup_outputs_reply(r.frame, recipe.names);
      (void)parse_text_message(r.frame);
      (void)parse_data_package(r.frame, recipe);
      (void)parse_request_protocol_version(r.frame);
      (void)parse_setup_outputs_request(r.frame);
      rest = rest.subspan(r.consumed);
    }
  }
  EXPECT_GT(complete, 1000);  // the fuzzer did reach the decoders
}

}  // namespace
}  // namespace easel::robot::rtde
