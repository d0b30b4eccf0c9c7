// A bundled sample as a job: POST /v1/jobs with sample=<name> takes the inputs from
// assets/samples/<name>; GET /v1/samples lists them.

#include "server_fixture.hpp"

namespace easel::server::testing {
namespace {

HttpResult submit_fields(std::uint16_t port, const std::vector<FormField>& fields) {
  auto [type, body] = multipart(fields);
  return http_request(port, "POST", "/v1/jobs", body, {{"Content-Type", type}});
}

TEST_F(ServerTest, SamplesAreListed) {
  start();
  const auto r = http_request(port_, "GET", "/v1/samples");
  ASSERT_EQ(r.status, 200) << r.body;
  const auto samples = r.json().at("samples");
  const auto vase = std::find_if(samples.begin(), samples.end(),
                                 [](const nlohmann::json& s) { return s.at("name") == "vase"; });
  ASSERT_NE(vase, samples.end()) << r.body;
  EXPECT_EQ(vase->at("inputs"), (nlohmann::json{"left", "right", "background_left",
                                                "background_right", "calibration"}));
  EXPECT_FALSE(vase->at("description").get<std::string>().empty());
  EXPECT_EQ(http_request(port_, "POST", "/v1/samples").status, 405);
}

TEST_F(ServerTest, ASampleRunsAsAJobWithItsImagesAndCalibration) {
  start();
  const auto sub =
      submit_fields(port_, {{"sample", "vase", "", ""},
                            {"params", R"({"sketch": {"steps": 2}})", "application/json", ""}});
  ASSERT_EQ(sub.status, 202) << sub.body;
  const std::string id = sub.json().at("id");
  const auto job = wait_for_state(port_, id, "succeeded");
  ASSERT_EQ(job.at("state"), "succeeded") << job.dump();
  const auto artifacts = job.at("artifacts");
  for (const char* name : {"left.png", "right.png", "background_left.png", "background_right.png",
                           "calibration.yml"}) {
    EXPECT_NE(std::find(artifacts.begin(), artifacts.end(), name), artifacts.end()) << name;
  }
  const auto manifest =
      http_request(port_, "GET", "/v1/jobs/" + id + "/artifacts/manifest.json").json();
  EXPECT_EQ(manifest.at("inputs").at("left").at("width"), 640) << manifest.at("inputs").dump();
  EXPECT_EQ(manifest.at("parameters").at("sketch").at("steps"), 2);
}

TEST_F(ServerTest, BadSampleRequestsName422TheField) {
  start();
  for (const std::string name : {"no-such-sample", "../vase", "vase/../vase", "Vase", "", "a b"}) {
    const auto r = submit_fields(port_, {{"sample", name, "", ""}});
    EXPECT_EQ(r.status, 422) << name << ": " << r.body;
    EXPECT_EQ(r.header("content-type"), "application/problem+json");
    EXPECT_EQ(r.json().at("errors").at(0).at("field"), "sample") << name;
  }
  const auto unknown = submit_fields(port_, {{"sample", "nope", "", ""}});
  EXPECT_NE(unknown.json().at("detail").get<std::string>().find("available: "), std::string::npos);
  const auto both = submit_fields(port_, {{"left", synthetic_png(64, 48, 1), "image/png", "l.png"},
                                          {"sample", "vase", "", ""}});
  EXPECT_EQ(both.status, 422);
  EXPECT_EQ(both.json().at("errors").at(0).at("field"), "sample");
  const auto bad_params = submit_fields(
      port_, {{"sample", "vase", "", ""}, {"params", R"({"nope": {}})", "application/json", ""}});
  EXPECT_EQ(bad_params.status, 422);
  EXPECT_EQ(http_request(port_, "GET", "/v1/jobs").json().at("jobs").size(), 0U);
}

}  // namespace
}  // namespace easel::server::testing
