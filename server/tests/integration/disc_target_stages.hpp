#pragma once
// A job that starts from a painted target instead of images: a stage that writes what segment and
// colours would leave (the two-colour disc of tests/support), then the real orientation, plan and
// paint stages. For the tests that paint on an arm.

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "easel/pipeline/stage.hpp"
#include "easel/server/options.hpp"
#include "easel/testing/disc_target.hpp"

namespace easel::server::testing {

class DiscTargetStage final : public pipeline::Stage {
 public:
  [[nodiscard]] std::string name() const override { return "target"; }
  nlohmann::json configure(const nlohmann::json&) override { return nlohmann::json::object(); }
  void run(pipeline::StageContext& ctx) override {
    const auto target = easel::testing::disc_target();
    ctx.write_image("mask.png", target.mask);
    ctx.write_image("labels.png", target.labels);
    ctx.write_json("palette.json", target.palette);
  }
};

inline StageFactory disc_target_painting_stages() {
  return [] {
    pipeline::StageList list;
    list.push_back(std::make_unique<DiscTargetStage>());
    for (auto& s : pipeline::default_stages()) {
      if (s->name() == "orientation" || s->name() == "plan" || s->name() == "paint") {
        list.push_back(std::move(s));
      }
    }
    return list;
  };
}

}  // namespace easel::server::testing
