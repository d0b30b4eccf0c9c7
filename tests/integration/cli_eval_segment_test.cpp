// `easel eval segment --matting` end to end on folders the test makes: matting against given
// reference alphas in given (alphamat-style) trimaps, the same figures as on the composites the
// eval makes itself, and bad inputs named.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "cli_support.hpp"
#include "easel/testing/test_support.hpp"

namespace {

namespace fs = std::filesystem;
using easel::testing::cli::Outcome;
using easel::testing::cli::run_cli;

// A textured background with a soft-edged disc of another colour composited over it, and the
// disc's alpha.
struct Picture {
  cv::Mat image, alpha;
};

Picture picture(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> any(0, 255);
  cv::Mat bg(72, 96, CV_8UC3);
  cv::randu(bg, cv::Scalar(20, 90, 40), cv::Scalar(60, 140, 80));
  cv::GaussianBlur(bg, bg, cv::Size(5, 5), 1.5);
  cv::Mat hard(bg.size(), CV_8UC1, cv::Scalar(0));
  cv::circle(hard, {40 + any(rng) % 16, 30 + any(rng) % 12}, 18 + any(rng) % 6, cv::Scalar(255),
             cv::FILLED);
  cv::Mat a;
  hard.convertTo(a, CV_32F, 1.0 / 255.0);
  cv::GaussianBlur(a, a, cv::Size(), 1.5);
  const cv::Vec3f fg(200.F, static_cast<float>(40 + any(rng) % 40), 210.F);
  Picture p{cv::Mat(bg.size(), CV_8UC3), cv::Mat()};
  for (int y = 0; y < bg.rows; ++y) {
    for (int x = 0; x < bg.cols; ++x) {
      const float w = a.at<float>(y, x);
      const cv::Vec3b b = bg.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) {
        p.image.at<cv::Vec3b>(y, x)[c] =
            cv::saturate_cast<std::uint8_t>(w * fg[c] + (1 - w) * b[c]);
      }
    }
  }
  a.convertTo(p.alpha, CV_8UC1, 255.0);
  return p;
}

// An alphamat-style trimap: unknown where the alpha is fractional or near the edge, its grey
// noisy (114..142), and the sure values off by a few levels, as a resampled export has them.
cv::Mat alphamat_trimap(const cv::Mat& alpha, unsigned seed) {
  cv::Mat fg = alpha >= 250, bg = alpha <= 5;
  const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7));
  cv::erode(fg, fg, disc);
  cv::erode(bg, bg, disc);
  cv::Mat noise(alpha.size(), CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 29);
  cv::Mat t = noise + 114;
  t.setTo(0, bg);
  cv::Mat high = 255 - noise / 4;
  high.copyTo(t, fg);
  cv::Mat low = noise / 4;
  low.copyTo(t, bg);
  return t;
}

struct Set {
  fs::path images, trimaps, alphas;
};

Set write_set(const fs::path& root, bool inverted_alphas = false) {
  const Set s{root / "images", root / "trimaps", root / "alphas"};
  for (const auto& d : {s.images, s.trimaps, s.alphas})
    fs::create_directories(d);
  for (unsigned i = 0; i < 3; ++i) {
    const Picture p = picture(10 + i);
    const std::string name = "GT0" + std::to_string(i + 1) + ".png";
    cv::imwrite((s.images / name).string(), p.image);
    cv::imwrite((s.trimaps / name).string(), alphamat_trimap(p.alpha, i));
    cv::imwrite((s.alphas / name).string(), inverted_alphas ? 255 - p.alpha : p.alpha);
  }
  return s;
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

std::string given(const Set& s, const fs::path& json) {
  return "eval segment --matting --no-alphamat --images " + s.images.string() +
         " --trimap file:" + s.trimaps.string() + " --alphas " + s.alphas.string() + " --json " +
         json.string();
}

TEST(CliEvalSegment, MattesGivenAlphamatStyleTrimapsAndScoresThemAgainstGivenAlphas) {
  const easel::testing::ScratchDir tmp;
  const Set set = write_set(tmp / "set");
  const Outcome o = run_cli(given(set, tmp / "m.json"));
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("given trimaps"), std::string::npos) << o.output;
  const auto m = read_json(tmp / "m.json")["matting"];
  ASSERT_EQ(m["images"].size(), 3U) << m.dump();
  for (const auto& row : m["images"]) {
    const std::string name = row["image"].get<std::string>();
    // The noisy grey read as unknown: every pixel of the trimap's grey band is scored.
    const cv::Mat t = cv::imread((set.trimaps / (name + ".png")).string(), cv::IMREAD_GRAYSCALE);
    EXPECT_EQ(row["unknown_pixels"].get<int>(), cv::countNonZero((t >= 64) & (t <= 191))) << name;
    for (const char* method : {"cifs-state-band", "cifs-stop-band", "cifs-fixed-band"}) {
      const double sad = row[method]["sad"].get<double>();
      const double mse = row[method]["mse"].get<double>();
      EXPECT_GT(sad, 0.0) << name << " " << method;
      // A soft disc over a plain texture is easy (measured about 0.005).
      EXPECT_LT(mse, 0.02) << name << " " << method;
      EXPECT_LE(mse * row["unknown_pixels"].get<double>(), 1000.0 * sad + 1e-9) << method;
    }
  }
  // Against the wrong references (inverted alphas) the same mattes score far worse: the scores
  // are against the given alphas, not against anything the eval makes.
  const Set wrong = write_set(tmp / "wrong", true);
  const Outcome w = run_cli(given(wrong, tmp / "w.json"));
  ASSERT_EQ(w.exit_code, 0) << w.output;
  const auto ws = read_json(tmp / "w.json")["matting"]["summary"];
  for (const char* method : {"cifs-state-band", "cifs-fixed-band"}) {
    EXPECT_GT(ws[method]["sad"].get<double>(), 5 * m["summary"][method]["sad"].get<double>())
        << method;
  }
}

// The composites the eval makes, written out with --save-composites and read back with --alphas,
// give the same figures: one scoring for both.
TEST(CliEvalSegment, SavedCompositesScoreTheSameAsGivenOnes) {
  const easel::testing::ScratchDir tmp;
  const Set set = write_set(tmp / "set");
  const fs::path masks = tmp / "masks";
  fs::create_directories(masks);
  for (const auto& e : fs::directory_iterator(set.alphas)) {
    cv::imwrite((masks / e.path().filename()).string(),
                (cv::imread(e.path().string(), cv::IMREAD_GRAYSCALE) >= 128) & 255);
  }
  const fs::path out = tmp / "composites";
  Outcome o = run_cli("eval segment --matting --no-alphamat --matting-trimap 4 --images " +
                      set.images.string() + " --masks " + masks.string() + " --save-composites " +
                      out.string() + " --json " + (tmp / "c.json").string());
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const Set saved{out / "images", out / "trimaps", out / "alphas"};
  o = run_cli(given(saved, tmp / "g.json"));
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const auto c = read_json(tmp / "c.json")["matting"]["summary"];
  const auto g = read_json(tmp / "g.json")["matting"]["summary"];
  for (const char* method : {"cifs-state-band", "cifs-stop-band", "cifs-fixed-band"}) {
    EXPECT_GT(c[method]["sad"].get<double>(), 0.0) << method;
    EXPECT_NEAR(g[method]["sad"].get<double>(), c[method]["sad"].get<double>(), 1e-12) << method;
    EXPECT_NEAR(g[method]["mse"].get<double>(), c[method]["mse"].get<double>(), 1e-12) << method;
  }
}

TEST(CliEvalSegment, BadMattingInputsAreNamed) {
  const easel::testing::ScratchDir tmp;
  const Set set = write_set(tmp / "set");
  Outcome o = run_cli("eval segment --images " + set.images.string() + " --alphas " +
                      set.alphas.string() + " --trimap file:" + set.trimaps.string());
  EXPECT_NE(o.exit_code, 0);
  EXPECT_NE(o.output.find("--alphas goes with --matting"), std::string::npos) << o.output;
  // A trimap of another size than its image.
  cv::imwrite((set.trimaps / "GT02.png").string(), cv::Mat(10, 10, CV_8UC1, cv::Scalar(128)));
  o = run_cli(given(set, tmp / "x.json"));
  EXPECT_NE(o.exit_code, 0);
  EXPECT_NE(o.output.find("GT02.png: size 10x10 differs"), std::string::npos) << o.output;
  // An image without a trimap.
  fs::remove(set.trimaps / "GT02.png");
  o = run_cli(given(set, tmp / "x.json"));
  EXPECT_NE(o.exit_code, 0);
  EXPECT_NE(o.output.find("no trimap for GT02"), std::string::npos) << o.output;
}

}  // namespace
