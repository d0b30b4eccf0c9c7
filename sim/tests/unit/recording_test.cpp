#include "easel/sim/recording.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "glb_reader.hpp"
#include "test_trajectories.hpp"

namespace easel::sim {
namespace {

struct DefaultStudio {
  Scene scene = load_scene(test::default_scene_file());
  Arm arm = load_arm(scene);
};

const DefaultStudio& studio_assets() {
  static const DefaultStudio s;
  return s;
}

Eigen::VectorXd wave(const Arm& arm, double t) {
  Eigen::VectorXd q = arm.home;
  for (int i = 0; i < q.size(); ++i)
    q[i] += 0.2 * std::sin(1.3 * t + i);
  return q;
}

// A kinematic session: the arm waving for `seconds` at `hz`, and `strokes` short strokes spread
// over the canvas at even times.
SessionRecorder waving_session(double seconds, double hz, int strokes, RecorderOptions o = {}) {
  const auto& s = studio_assets();
  SessionRecorder r(s.scene, s.arm, o);
  for (int k = 0; k <= static_cast<int>(seconds * hz); ++k)
    r.add_state(k / hz, wave(s.arm, k / hz));
  for (int i = 0; i < strokes; ++i) {
    const double x = 20.0 + 360.0 * ((i * 37) % 101) / 100.0;
    const double y = 20.0 + 260.0 * ((i * 53) % 97) / 96.0;
    r.add_stroke(seconds * (i + 1) / (strokes + 1),
                 {{x, y, 0.0}, {x + 15.0, y + 4.0, 0.0}, {x + 30.0, y, 0.0}}, 4.0,
                 Eigen::Vector3d(0.1 * (i % 10), 0.5, 0.9), i);
  }
  return r;
}

int visual_count(const Arm& arm) {
  int n = 0;
  for (const auto& l : arm.model.links)
    n += static_cast<int>(l.visuals.size());
  return n;
}

TEST(Recording, OneNodePerVisualMeshOfTheArm) {
  const test::Glb g = test::parse_glb(waving_session(2.0, 10.0, 0).to_glb_bytes());
  int visual_nodes = 0;
  for (const auto& n : g.json["nodes"]) {
    if (n.contains("name") && n.at("name").get<std::string>().starts_with("visual_")) {
      EXPECT_TRUE(n.contains("mesh")) << n.dump();
      ++visual_nodes;
    }
  }
  EXPECT_EQ(visual_nodes, visual_count(studio_assets().arm));
  EXPECT_GT(visual_nodes, 5);
  EXPECT_GE(g.node_named("table"), 0);
  EXPECT_GE(g.node_named("canvas"), 0);
  EXPECT_GE(g.node_named("water_cup"), 0);
  EXPECT_GE(g.node_named("paint_pot_0"), 0);
}

TEST(Recording, StrokesNodeHasOneStepAppearingChildPerStroke) {
  const SessionRecorder r = waving_session(4.0, 10.0, 7);
  const test::Glb g = test::parse_glb(r.to_glb_bytes());
  const auto& meta = g.json["asset"]["extras"]["easel"];
  EXPECT_EQ(meta["format"], "easel-recording/1");
  EXPECT_EQ(meta["strokes_executed"], 7);
  EXPECT_DOUBLE_EQ(meta["duration_s"].get<double>(), 4.0);
  ASSERT_EQ(g.json["animations"].size(), 1u);
  EXPECT_EQ(g.json["animations"][0]["name"], "session");

  const int strokes = g.node_named("strokes");
  ASSERT_GE(strokes, 0);
  const auto& top = g.json["scenes"][0]["nodes"];
  EXPECT_NE(std::find(top.begin(), top.end(), strokes), top.end()) << "strokes is a top-level node";
  const auto& children = g.json["nodes"][static_cast<std::size_t>(strokes)]["children"];
  ASSERT_EQ(children.size(), 7u);
  for (std::size_t i = 0; i < children.size(); ++i) {
    const int node = children[i];
    EXPECT_EQ(g.json["nodes"][static_cast<std::size_t>(node)]["name"],
              "stroke_" + std::to_string(i));
    const auto ch = g.channel(node, "scale");
    ASSERT_GE(ch.input, 0) << i;
    EXPECT_EQ(ch.interpolation, "STEP");
    const auto times = g.floats(ch.input);
    const auto scales = g.floats(ch.output);
    ASSERT_EQ(times.size(), 2u);
    EXPECT_EQ(times[0], 0.0f);
    EXPECT_FLOAT_EQ(times[1], static_cast<float>(r.strokes()[i].time_s));
    EXPECT_EQ(scales, (std::vector<float>{0, 0, 0, 1, 1, 1}));
  }
}

TEST(Recording, AnimationTimesIncreaseAndAccessorBoundsAreExact) {
  const test::Glb g = test::parse_glb(waving_session(3.0, 10.0, 3).to_glb_bytes());
  for (const auto& s : g.json["animations"][0]["samplers"]) {
    const auto t = g.floats(s["input"]);
    for (std::size_t i = 1; i < t.size(); ++i)
      ASSERT_LT(t[i - 1], t[i]) << "sampler input " << s["input"];
  }
  for (std::size_t a = 0; a < g.json["accessors"].size(); ++a) {
    const auto& acc = g.json["accessors"][a];
    if (acc["componentType"] != 5126) continue;
    const auto v = g.floats(static_cast<int>(a));
    const std::size_t per = acc["min"].size();
    for (std::size_t c = 0; c < per; ++c) {
      float lo = v[c], hi = v[c];
      for (std::size_t i = c; i < v.size(); i += per) {
        ASSERT_TRUE(std::isfinite(v[i]));
        lo = std::min(lo, v[i]);
        hi = std::max(hi, v[i]);
      }
      EXPECT_EQ(acc["min"][c].get<float>(), lo) << "accessor " << a;
      EXPECT_EQ(acc["max"][c].get<float>(), hi) << "accessor " << a;
    }
  }
  EXPECT_FALSE(g.json.contains("extensionsUsed"));
}

TEST(Recording, LinkAnimationHasAtLeastThirtyKeysPerSecondAndStillRunsCollapse) {
  // States 0.5 s apart are filled in to >= 30 Hz.
  const auto& s = studio_assets();
  const test::Glb moving = test::parse_glb(waving_session(3.0, 2.0, 0).to_glb_bytes());
  const int flange = moving.node_named("link_flange_link");
  ASSERT_GE(flange, 0);
  const auto times = moving.floats(moving.channel(flange, "rotation").input);
  EXPECT_GE(times.size(), 90u);
  for (std::size_t i = 1; i < times.size(); ++i)
    EXPECT_LE(times[i] - times[i - 1], 1.0f / 30.0f + 1e-5f);

  // An arm that holds still for 10 s at 10 Hz needs two keys.
  SessionRecorder still(s.scene, s.arm);
  for (int k = 0; k <= 100; ++k)
    still.add_state(0.1 * k, s.arm.home);
  const test::Glb g = test::parse_glb(still.to_glb_bytes());
  EXPECT_EQ(g.floats(g.channel(g.node_named("link_flange_link"), "rotation").input).size(), 2u);
  // The base never moves: no channel.
  EXPECT_LT(g.channel(g.node_named("link_base_link"), "rotation").input, 0);
}

Eigen::Isometry3d node_pose(const nlohmann::json& n) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  if (n.contains("translation"))
    p.translation() =
        Eigen::Vector3d(n["translation"][0], n["translation"][1], n["translation"][2]);
  if (n.contains("rotation"))
    p.linear() =
        Eigen::Quaterniond(n["rotation"][3], n["rotation"][0], n["rotation"][1], n["rotation"][2])
            .toRotationMatrix();
  return p;
}

TEST(Recording, FinalLinkPoseEqualsForwardKinematicsOfTheLastState) {
  const auto& s = studio_assets();
  const double end = 2.35;
  const test::Glb g = test::parse_glb(waving_session(end, 20.0, 0).to_glb_bytes());
  const Eigen::VectorXd q = wave(s.arm, std::floor(end * 20.0) / 20.0);
  // The flange is moved by the chain's last joint: its frame is the chain's last joint frame.
  const auto frames = s.arm.chain.frames(q);
  const Eigen::Isometry3d expected_world =
      s.arm.base_pose * frames[static_cast<std::size_t>(s.arm.chain.dof() - 1)];
  const auto& flange_link =
      s.arm.model.links[static_cast<std::size_t>(s.arm.chain.joints().back().child_link)];
  const int node = g.node_named("link_" + flange_link.name);
  ASSERT_GE(node, 0);
  const auto t = g.floats(g.channel(node, "translation").output);
  const auto r = g.floats(g.channel(node, "rotation").output);
  Eigen::Isometry3d last = Eigen::Isometry3d::Identity();
  last.translation() = Eigen::Vector3d(t[t.size() - 3], t[t.size() - 2], t[t.size() - 1]);
  last.linear() =
      Eigen::Quaterniond(r[r.size() - 1], r[r.size() - 4], r[r.size() - 3], r[r.size() - 2])
          .normalized()
          .toRotationMatrix();
  const Eigen::Isometry3d studio =
      node_pose(g.json["nodes"][static_cast<std::size_t>(g.node_named("studio"))]);
  const Eigen::Isometry3d arm =
      node_pose(g.json["nodes"][static_cast<std::size_t>(g.node_named("arm"))]);
  const Eigen::Isometry3d got_world = studio.inverse() * studio * arm * last;
  EXPECT_LT((got_world.translation() - expected_world.translation()).norm(), 1e-6);
  EXPECT_LT(Eigen::AngleAxisd(got_world.rotation().transpose() * expected_world.rotation()).angle(),
            1e-5);
  // And the studio node turns z-up into glTF's y-up.
  EXPECT_LT((studio.linear() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitY()).norm(), 1e-12);
}

TEST(Recording, RibbonLiesOnTheCanvasAlongTheStroke) {
  const auto& s = studio_assets();
  SessionRecorder r(s.scene, s.arm);
  r.add_state(0.0, s.arm.home);
  r.add_stroke(0.0, {{100.0, 50.0, -1.0}, {200.0, 50.0, -1.0}}, 6.0, Eigen::Vector3d(1, 0, 0));
  const test::Glb g = test::parse_glb(r.to_glb_bytes());
  const auto& node = g.json["nodes"][static_cast<std::size_t>(g.node_named("stroke_0"))];
  const auto& prim = g.json["meshes"][node["mesh"].get<std::size_t>()]["primitives"][0];
  const auto& pos = g.json["accessors"][prim["attributes"]["POSITION"].get<std::size_t>()];
  // Canvas frame metres: x 0.097..0.203 (round ends half a width past the path's ends), y
  // 0.047..0.053, 0.3 mm above (canvas z points into it).
  // The caps' polygons have the discs' area, so they reach 1 % further (40 µm here).
  EXPECT_NEAR(pos["min"][0].get<double>(), 0.097, 1e-4);
  EXPECT_NEAR(pos["max"][0].get<double>(), 0.203, 1e-4);
  EXPECT_NEAR(pos["min"][1].get<double>(), 0.047, 1e-4);
  EXPECT_NEAR(pos["max"][1].get<double>(), 0.053, 1e-4);
  EXPECT_NEAR(pos["min"][2].get<double>(), -0.0003, 1e-7);
  const Eigen::Isometry3d placed = node_pose(node);
  EXPECT_LT((placed.matrix() - s.scene.canvas.pose.matrix()).norm(), 1e-6);
}

TEST(Recording, CanvasImageIsAnEmbeddedPngThatAppearsAtTheEnd) {
  SessionRecorder r = waving_session(2.0, 10.0, 2);
  cv::Mat canvas(300, 400, CV_8UC3, cv::Scalar(240, 240, 240));
  cv::circle(canvas, {200, 150}, 60, cv::Scalar(20, 30, 200), -1);
  r.set_canvas_image(canvas);
  const test::Glb g = test::parse_glb(r.to_glb_bytes());
  ASSERT_EQ(g.json["images"].size(), 1u);
  EXPECT_EQ(g.json["images"][0]["mimeType"], "image/png");
  const auto& view = g.json["bufferViews"][g.json["images"][0]["bufferView"].get<std::size_t>()];
  const std::size_t at = view["byteOffset"];
  EXPECT_EQ(g.bin[at + 1], 'P');
  EXPECT_EQ(g.bin[at + 2], 'N');
  const auto ch = g.channel(g.node_named("canvas_image"), "scale");
  ASSERT_GE(ch.input, 0);
  EXPECT_FLOAT_EQ(g.floats(ch.input).back(), 2.0f);
  EXPECT_THROW(r.set_canvas_image(cv::Mat()), std::invalid_argument);
  EXPECT_THROW(r.set_canvas_image(cv::Mat(4, 4, CV_32FC3)), std::invalid_argument);
}

void expect_invalid(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one mentioning '" << needle << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Recording, BadInputIsAClearError) {
  const auto& s = studio_assets();
  SessionRecorder r(s.scene, s.arm);
  expect_invalid([&] { (void)r.to_glb_bytes(); }, "no state");
  expect_invalid([&] { r.add_state(0.0, Eigen::VectorXd::Zero(3)); }, "expected 6 values");
  Eigen::VectorXd nan = s.arm.home;
  nan[2] = std::nan("");
  expect_invalid([&] { r.add_state(0.0, nan); }, "non-finite");
  expect_invalid([&] { r.add_state(-1.0, s.arm.home); }, "t_s");
  r.add_state(1.0, s.arm.home);
  expect_invalid([&] { r.add_state(0.5, s.arm.home); }, "before the previous state");
  const Eigen::Vector3d red(1, 0, 0);
  expect_invalid([&] { r.add_stroke(1.0, {}, 2.0, red); }, "canvas_polyline_mm is empty");
  expect_invalid(
      [&] {
        r.add_stroke(1.0, {{0, 0, 0}, {std::nan(""), 0, 0}}, 2.0, red);
      },
      "canvas_polyline_mm[1]");
  expect_invalid([&] { r.add_stroke(1.0, {{0, 0, 0}}, 0.0, red); }, "width_mm");
  expect_invalid([&] { r.add_stroke(1.0, {{0, 0, 0}}, 2.0, Eigen::Vector3d(1.5, 0, 0)); }, "rgb");
  RecordedStroke mismatched;
  mismatched.time_s = 1.0;
  mismatched.path_mm = {{0, 0, 0}, {5, 0, 0}};
  mismatched.width_mm = 2.0;
  mismatched.radius_mm = {1.0};
  expect_invalid([&] { r.add_stroke(mismatched); }, "radius_mm has 1 values for 2 path points");
  mismatched.radius_mm = {1.0, -1.0};
  expect_invalid([&] { r.add_stroke(mismatched); }, "radius_mm values must be positive");
  r.add_stroke(1.0, {{0, 0, 0}}, 2.0, red);
  expect_invalid([&] { r.add_stroke(0.5, {{0, 0, 0}}, 2.0, red); }, "painting order");
  RecorderOptions bad;
  bad.sample_hz = -1.0;
  expect_invalid([&] { SessionRecorder(s.scene, s.arm, bad); }, "RecorderOptions.sample_hz");
  RecorderOptions coarse;
  coarse.tessellation.segments = 2;
  expect_invalid([&] { SessionRecorder(s.scene, s.arm, coarse); }, "segments");
}

TEST(Recording, ValidatesWithZeroErrorsAndWarnings) {
  const easel::testing::ScratchDir dir("easel-recording");
  SessionRecorder r = waving_session(3.0, 10.0, 5);
  r.set_canvas_image(cv::Mat(300, 400, CV_8UC3, cv::Scalar(200, 220, 240)));
  r.write_glb(dir / "recording.glb");
  const int rc = test::run_gltf_validator(dir / "recording.glb", dir / "report.json");
  if (rc == 77) GTEST_SKIP() << "glTF validator not installed (scripts/install-deps)";
  EXPECT_EQ(rc, 0) << test::read_text(dir / "report.json");
}

TEST(Recording, FourHundredStrokeSessionValidatesAndCountsItsStrokes) {
  const easel::testing::ScratchDir dir("easel-recording");
  const SessionRecorder r = waving_session(600.0, 10.0, 400);
  r.write_glb(dir / "recording.glb");
  const test::Glb g = test::parse_glb(test::read_bytes(dir / "recording.glb"));
  EXPECT_EQ(g.json["asset"]["extras"]["easel"]["strokes_executed"], 400);
  EXPECT_EQ(g.json["nodes"][static_cast<std::size_t>(g.node_named("strokes"))]["children"].size(),
            400u);
  const int rc = test::run_gltf_validator(dir / "recording.glb", dir / "report.json");
  if (rc == 77) GTEST_SKIP() << "glTF validator not installed (scripts/install-deps)";
  EXPECT_EQ(rc, 0) << test::read_text(dir / "report.json");
}

}  // namespace
}  // namespace easel::sim
