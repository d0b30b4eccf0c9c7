// `easel eval stereo`: the stereo front end against ground truth.
//   --middlebury DIR: Middlebury-style pairs with GT disparity → bad-1 / bad-2 (raw and with
//   invalid
//     pixels filled), invalid share and time, for each matcher (ALGORITHMS.md §2.4 protocol: GT = 0
//     ignored, a 10-pixel border ignored, invalid outputs count as bad unless filled).
//   --composites DIR: folders written by easel_make_composites → rough-mask IoU and trimap purity.

#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "commands.hpp"
#include "easel/perception/background_subtraction.hpp"
#include "easel/perception/disparity.hpp"
#include "easel/perception/stereo_metrics.hpp"
#include "easel/perception/trimap.hpp"

namespace easel::cli {
namespace {

namespace p = perception;
using Clock = std::chrono::steady_clock;

struct Scene {
  std::string name, left, right, truth;
  double scale = 1.0;  ///< GT value / scale = disparity in pixels
  int num_disparities = 64;
};

// The Middlebury 2001/2003 layouts (file names and GT scale from the Middlebury pages).
const std::vector<Scene>& known_scenes() {
  static const std::vector<Scene> scenes = {
      {"tsukuba", "im3.png", "im4.png", "disp3.pgm", 16.0, 16},
      {"venus", "im2.png", "im6.png", "disp2.pgm", 8.0, 32},
      {"teddy", "im2.png", "im6.png", "disp2.png", 4.0, 64},
      {"cones", "im2.png", "im6.png", "disp2.png", 4.0, 64},
  };
  return scenes;
}

Scene parse_scene(const std::string& text) {
  std::vector<std::string> f;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');)
    f.push_back(item);
  if (f.size() != 6) {
    throw std::invalid_argument(
        "--scene: expected NAME,LEFT,RIGHT,GT,SCALE,NUM_DISPARITIES (got \"" + text + "\")");
  }
  Scene s{f[0], f[1], f[2], f[3], std::stod(f[4]), std::stoi(f[5])};
  if (!(s.scale > 0.0)) throw std::invalid_argument("--scene " + s.name + ": SCALE must be > 0");
  return s;
}

cv::Mat read_image(const std::filesystem::path& path, int flags) {
  cv::Mat m = cv::imread(path.string(), flags);
  if (m.empty()) throw std::invalid_argument("cannot read the image " + path.string());
  return m;
}

p::DisparityOptions table_options(p::StereoMatcher matcher, int num_disparities) {
  p::DisparityOptions o;  // ALGORITHMS.md §2.4: block 5, P1 = 8·3·25, P2 = 32·3·25, uniqueness 10,
  o.matcher = matcher;  // speckle 100/2, disp12MaxDiff 1, preFilterCap 63; BM with block 15
  o.num_disparities = num_disparities;
  o.block_size = matcher == p::StereoMatcher::bm ? 15 : 5;
  if (matcher != p::StereoMatcher::bm) {
    o.p1 = 8 * 3 * 25;
    o.p2 = 32 * 3 * 25;
  }
  return o;
}

std::string fixed(double v, int digits = 2) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

nlohmann::json eval_middlebury(const std::filesystem::path& dir, std::vector<Scene> scenes,
                               const std::vector<p::StereoMatcher>& matchers, std::string& md) {
  nlohmann::json out = nlohmann::json::array();
  md += "## Middlebury (GT = 0 and a 10-px border ignored; invalid = bad unless filled)\n\n";
  md +=
      "| scene | matcher | bad1 % | bad1 fill % | bad2 % | bad2 fill % | invalid % (image / "
      "scored) | ms |\n";
  md += "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& s : scenes) {
    const auto folder = dir / s.name;
    if (!std::filesystem::exists(folder / s.left)) {
      std::cerr << "easel eval stereo: skipping " << s.name << " (no " << (folder / s.left).string()
                << ")\n";
      continue;
    }
    const cv::Mat left = read_image(folder / s.left, cv::IMREAD_COLOR);
    const cv::Mat right = read_image(folder / s.right, cv::IMREAD_COLOR);
    cv::Mat truth = read_image(folder / s.truth, cv::IMREAD_UNCHANGED);
    if (truth.channels() != 1 || truth.size() != left.size()) {
      throw std::invalid_argument(s.name +
                                  ": GT must be one channel and the size of the left image");
    }
    for (const auto m : matchers) {
      const auto o = table_options(m, s.num_disparities);
      const auto t0 = Clock::now();
      const auto map = p::compute_disparity(left, right, o);
      const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      const auto raw = p::bad_pixel_rates(map, truth, s.scale, 10);
      const auto filled = p::bad_pixel_rates(p::fill_invalid_disparity(map), truth, s.scale, 10);
      const double invalid = 100.0 * map.invalid_fraction();
      out.push_back({{"scene", s.name},
                     {"matcher", p::to_string(m)},
                     {"num_disparities", s.num_disparities},
                     {"bad1", raw.bad1},
                     {"bad1_fill", filled.bad1},
                     {"bad2", raw.bad2},
                     {"bad2_fill", filled.bad2},
                     {"invalid_percent", invalid},
                     {"invalid_percent_scored", raw.invalid},
                     {"ms", ms}});
      md += "| " + s.name + " | " + p::to_string(m) + " | " + fixed(raw.bad1) + " | " +
            fixed(filled.bad1) + " | " + fixed(raw.bad2) + " | " + fixed(filled.bad2) + " | " +
            fixed(invalid, 1) + " / " + fixed(raw.invalid, 1) + " | " + fixed(ms, 1) + " |\n";
    }
  }
  return out;
}

struct Variant {
  std::string name;
  p::BackgroundSubtractionOptions options;
};

struct Tally {
  double iou_sum = 0;
  long fg_sure = 0, fg_pure = 0, bg_sure = 0, bg_pure = 0;
  double unknown_sum = 0, worst_fg = 100, worst_bg = 100, worst_iou = 1;
  int n = 0, failures = 0;
};

nlohmann::json eval_composites(const std::filesystem::path& dir, p::StereoMatcher matcher,
                               std::string& md) {
  std::vector<std::filesystem::path> folders;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.is_directory() && std::filesystem::exists(e.path() / "truth.png"))
      folders.push_back(e.path());
  }
  std::sort(folders.begin(), folders.end());
  if (folders.empty())
    throw std::invalid_argument("--composites: no composite folders in " + dir.string());

  std::vector<Variant> variants(4);
  variants[0].name = "default";
  variants[1].name = "disparity only (no colour cue, no veto)";
  variants[1].options.colour_cue = false;
  variants[1].options.colour_veto = false;
  variants[2].name = "no colour veto";
  variants[2].options.colour_veto = false;
  variants[3].name = "with hole filling";
  variants[3].options.fill_holes = true;
  std::vector<Tally> tallies(variants.size());
  nlohmann::json rows = nlohmann::json::array();
  double ms_total = 0;
  for (const auto& folder : folders) {
    const cv::Mat left = read_image(folder / "left.png", cv::IMREAD_COLOR);
    const cv::Mat right = read_image(folder / "right.png", cv::IMREAD_COLOR);
    const cv::Mat bl = read_image(folder / "background_left.png", cv::IMREAD_COLOR);
    const cv::Mat br = read_image(folder / "background_right.png", cv::IMREAD_COLOR);
    const cv::Mat truth = read_image(folder / "truth.png", cv::IMREAD_GRAYSCALE);
    nlohmann::json meta = nlohmann::json::parse(std::ifstream(folder / "meta.json"));
    const int d_obj = meta.at("object_disparity").get<int>();
    p::DisparityOptions o;
    o.matcher = matcher;
    // The search range a calibrated rig sets from its nearest workspace depth.
    o.num_disparities = ((d_obj + 8 + 15) / 16) * 16;
    const auto t0 = Clock::now();
    const auto scene = p::compute_disparity(left, right, o);
    const auto background = p::build_background_model({p::compute_disparity(bl, br, o)});
    const double ms_disp = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    ms_total += ms_disp;
    const cv::Mat scored = truth != 128;
    const cv::Mat fg = truth == 255;
    const cv::Mat bg = truth == 0;
    nlohmann::json row = {{"composite", folder.filename().string()},
                          {"object", meta.value("object_image", "")},
                          {"background", std::filesystem::path(meta.value("background_left", ""))
                                             .parent_path()
                                             .filename()
                                             .string()},
                          {"object_disparity", d_obj},
                          {"num_disparities", o.num_disparities},
                          {"disparity_ms", ms_disp}};
    for (std::size_t v = 0; v < variants.size(); ++v) {
      Tally& t = tallies[v];
      ++t.n;
      nlohmann::json r;
      try {
        const auto result =
            p::subtract_background(scene, background, left, bl, variants[v].options);
        const cv::Mat mask = result.mask > 0;
        const double inter = cv::countNonZero(mask & fg & scored);
        const double uni = cv::countNonZero((mask | fg) & scored);
        const double iou = uni > 0 ? inter / uni : 0.0;
        const auto trimap = p::make_trimap(result.mask);
        const cv::Mat sure_fg = (trimap.labels == p::kTrimapForeground) & scored;
        const cv::Mat sure_bg = (trimap.labels == p::kTrimapBackground) & scored;
        const long nf = cv::countNonZero(sure_fg), pf = cv::countNonZero(sure_fg & fg);
        const long nb = cv::countNonZero(sure_bg), pb = cv::countNonZero(sure_bg & bg);
        const double fg_purity =
            nf > 0 ? 100.0 * static_cast<double>(pf) / static_cast<double>(nf) : 0.0;
        const double bg_purity =
            nb > 0 ? 100.0 * static_cast<double>(pb) / static_cast<double>(nb) : 0.0;
        t.iou_sum += iou;
        t.fg_sure += nf;
        t.fg_pure += pf;
        t.bg_sure += nb;
        t.bg_pure += pb;
        t.unknown_sum += trimap.share(p::kTrimapUnknown);
        t.worst_iou = std::min(t.worst_iou, iou);
        t.worst_fg = std::min(t.worst_fg, fg_purity);
        t.worst_bg = std::min(t.worst_bg, bg_purity);
        r = {{"iou", iou},
             {"sure_fg_purity", fg_purity},
             {"sure_bg_purity", bg_purity},
             {"unknown_share", trimap.share(p::kTrimapUnknown)}};
      } catch (const std::exception& e) {
        ++t.failures;
        t.worst_iou = 0;
        r = {{"error", e.what()}, {"iou", 0.0}};
      }
      row[variants[v].name] = r;
    }
    rows.push_back(row);
  }
  md += "\n## Composites (" + std::to_string(folders.size()) + "; matcher " +
        p::to_string(matcher) + "; GT mixed band left out)\n\n";
  md +=
      "| variant | mean IoU | worst IoU | sure-FG purity % (pooled / worst) | sure-BG purity % "
      "(pooled / worst) | unknown share % | failures |\n";
  md += "| --- | --- | --- | --- | --- | --- | --- |\n";
  nlohmann::json summary = nlohmann::json::object();
  for (std::size_t v = 0; v < variants.size(); ++v) {
    const Tally& t = tallies[v];
    const double fgp = t.fg_sure > 0
                           ? 100.0 * static_cast<double>(t.fg_pure) / static_cast<double>(t.fg_sure)
                           : 0.0;
    const double bgp = t.bg_sure > 0
                           ? 100.0 * static_cast<double>(t.bg_pure) / static_cast<double>(t.bg_sure)
                           : 0.0;
    summary[variants[v].name] = {{"mean_iou", t.iou_sum / t.n},
                                 {"worst_iou", t.worst_iou},
                                 {"sure_fg_purity_pooled", fgp},
                                 {"sure_fg_purity_worst", t.worst_fg},
                                 {"sure_bg_purity_pooled", bgp},
                                 {"sure_bg_purity_worst", t.worst_bg},
                                 {"unknown_share_mean", t.unknown_sum / t.n},
                                 {"failures", t.failures}};
    md += "| " + variants[v].name + " | " + fixed(t.iou_sum / t.n, 4) + " | " +
          fixed(t.worst_iou, 4) + " | " + fixed(fgp, 3) + " / " + fixed(t.worst_fg, 3) + " | " +
          fixed(bgp, 3) + " / " + fixed(t.worst_bg, 3) + " | " +
          fixed(100.0 * t.unknown_sum / t.n, 1) + " | " + std::to_string(t.failures) + " |\n";
  }
  md += "\nDisparity (scene + empty scene) took " +
        fixed(ms_total / static_cast<double>(folders.size()), 1) +
        " ms per composite on average.\n";
  return {{"summary", summary}, {"composites", rows}};
}

struct Args {
  std::string middlebury, composites, json, markdown;
  std::vector<std::string> scenes, matchers{"sgbm", "sgbm_hh", "sgbm_3way", "bm"};
  std::string composite_matcher = "sgbm_3way";
};

int run(const Args& a) {
  try {
    if (a.middlebury.empty() && a.composites.empty()) {
      throw std::invalid_argument("give --middlebury DIR and/or --composites DIR");
    }
    std::string md = "# easel eval stereo\n\n";
    nlohmann::json report = nlohmann::json::object();
    if (!a.middlebury.empty()) {
      std::vector<Scene> scenes = known_scenes();
      for (const auto& s : a.scenes)
        scenes.push_back(parse_scene(s));
      std::vector<p::StereoMatcher> matchers;
      for (const auto& m : a.matchers)
        matchers.push_back(p::parse_stereo_matcher(m, "--matchers"));
      report["middlebury"] = eval_middlebury(a.middlebury, scenes, matchers, md);
    }
    if (!a.composites.empty()) {
      report["composites"] = eval_composites(
          a.composites, p::parse_stereo_matcher(a.composite_matcher, "--composite-matcher"), md);
    }
    std::cout << md;
    if (!a.json.empty()) std::ofstream(a.json) << report.dump(2) << "\n";
    if (!a.markdown.empty()) std::ofstream(a.markdown) << md;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "easel eval stereo: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace

void register_eval_stereo(CLI::App& eval, int& exit_code) {
  auto args = std::make_shared<Args>();
  CLI::App* cmd =
      eval.add_subcommand("stereo", "Disparity on Middlebury; rough mask and trimap on composites");
  cmd->add_option("--middlebury", args->middlebury,
                  "Folder of scene folders (tsukuba, venus, teddy, cones, ...)");
  cmd->add_option("--scene", args->scenes, "Extra scene: NAME,LEFT,RIGHT,GT,SCALE,NUM_DISPARITIES");
  cmd->add_option("--matchers", args->matchers, "Matchers for Middlebury")->delimiter(',');
  cmd->add_option("--composites", args->composites, "Folder written by easel_make_composites");
  cmd->add_option("--composite-matcher", args->composite_matcher, "Matcher for the composites");
  cmd->add_option("--json", args->json, "Write the results as JSON");
  cmd->add_option("--markdown", args->markdown, "Write the Markdown tables");
  cmd->callback([args, &exit_code] { exit_code = run(*args); });
}

}  // namespace easel::cli
