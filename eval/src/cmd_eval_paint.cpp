// `easel eval paint`: the stroke planner against the Hertzmann-1998 baseline on the same canvas
// model, at fixed stroke budgets and after each visual-feedback round, on images with ground-truth
// masks.
//
// Until the colour module lands, targets are reduced with `stand_in_kmeans_reduction` (cv::kmeans
// in Lab inside the mask). The planner takes labels + palette, so the real reducer slots in
// unchanged.

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.hpp"
#include "easel/peers/hertzmann.hpp"
#include "easel/perception/colour_space.hpp"
#include "easel/perception/orientation.hpp"
#include "easel/planning/feedback.hpp"
#include "easel/planning/stroke_planner.hpp"

namespace easel::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const std::vector<int> kBudgets{100, 200, 400, 800};

struct PaintEvalArgs {
  std::string images, masks, json;
  int limit = 0;
  int colours = 8;
  int rounds = 3;
  int budget = 800;  // strokes of the budgeted run, feedback included
  double round_share = planning::FeedbackOptions{}.max_round_share;
  double mm_per_px = 1.0;
  int median = 5;
  double max_spill = 0.25;
  double k_region = 0.5;
  std::string dump;
  bool worth_by_pixels = false;  // rank strokes by pixels painted, not by error removed
  /// Brushes of round 0, and Hertzmann's R list, so both paint with the same radii. 16 px: the
  /// masks are up to 116k px, and under a budget of 800 strokes 8 px brushes left them bare in
  /// places (docs/planning.md, "Budget").
  std::vector<double> radii_px{16.0, 8.0, 4.0, 2.0};
  std::vector<double> feedback_radii_px{8.0, 4.0, 2.0, 1.0, 0.5};
};

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct Reduced {
  cv::Mat labels;
  planning::Palette palette;
};

// Stand-in for the colour module: k-means in Lab over the masked pixels (fixed seed, k-means++).
Reduced stand_in_kmeans_reduction(const cv::Mat& bgr, const cv::Mat& mask, int k, int median) {
  cv::Mat smooth = bgr;
  if (median > 1) {
    cv::medianBlur(bgr, smooth, median);
  }
  const cv::Mat lab = perception::bgr_to_lab(smooth);
  std::vector<cv::Point> where;
  cv::findNonZero(mask, where);
  cv::Mat samples(static_cast<int>(where.size()), 3, CV_32F);
  for (std::size_t i = 0; i < where.size(); ++i) {
    const auto v = lab.at<cv::Vec3f>(where[i]);
    for (int c = 0; c < 3; ++c) {
      samples.at<float>(static_cast<int>(i), c) = v[c];
    }
  }
  cv::Mat assignment, centres;
  cv::setRNGSeed(12345);
  k = std::min(k, samples.rows);
  cv::kmeans(samples, k, assignment,
             cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 30, 0.1), 2,
             cv::KMEANS_PP_CENTERS, centres);
  Reduced r;
  r.labels = cv::Mat(mask.size(), CV_8UC1, cv::Scalar(planning::kNoLabel));
  for (std::size_t i = 0; i < where.size(); ++i) {
    r.labels.at<unsigned char>(where[i]) =
        static_cast<unsigned char>(assignment.at<int>(static_cast<int>(i)));
  }
  for (int c = 0; c < centres.rows; ++c) {
    const perception::Lab l{centres.at<float>(c, 0), centres.at<float>(c, 1),
                            centres.at<float>(c, 2)};
    const cv::Vec3b rgb = perception::lab_to_srgb(l);
    r.palette.push_back({rgb, perception::srgb_to_lab(rgb)});  // the paint is what sRGB can show
  }
  return r;
}

nlohmann::json score_json(const planning::CanvasScore& s) {
  return {{"mean_delta_e76", s.mean_delta_e76},   {"covered_percent", s.covered_percent},
          {"correct_percent", s.correct_percent}, {"outside_percent", s.outside_percent},
          {"uncovered_px", s.uncovered_px},       {"wrong_px", s.wrong_px}};
}

nlohmann::json round_json(const planning::FeedbackRound& r) {
  return {{"round", r.round},   {"strokes", r.strokes},     {"dips", r.dips},
          {"washes", r.washes}, {"travel_mm", r.travel_mm}, {"score", score_json(r.score)}};
}

// The whole painting, feedback included, within `budget` strokes (FeedbackOptions::max_strokes).
nlohmann::json budgeted_run(const Reduced& target, const cv::Mat& mask,
                            const perception::OrientationField& field,
                            const planning::CanvasMapping& mapping, planning::FeedbackOptions fo,
                            int budget, const std::string& dump_png) {
  fo.max_strokes = budget;
  const auto fb =
      planning::paint_with_feedback(target.labels, mask, target.palette, field, mapping, fo);
  if (!dump_png.empty()) {
    cv::imwrite(dump_png, fb.canvas.to_bgr());
  }
  nlohmann::json rounds = nlohmann::json::array();
  int strokes = 0;
  double largest_share = 0.0;
  for (const auto& r : fb.rounds) {
    rounds.push_back(round_json(r));
    strokes += r.strokes;
    if (r.round > 0 && fb.rounds[0].strokes > 0) {
      largest_share =
          std::max(largest_share, static_cast<double>(r.strokes) / fb.rounds[0].strokes);
    }
  }
  return {{"budget", budget},
          {"strokes", strokes},
          {"largest_round_share", largest_share},
          {"rounds", rounds},
          {"score", score_json(fb.rounds.back().score)}};
}

nlohmann::json evaluate_one(const fs::path& image_path, const fs::path& mask_path,
                            const PaintEvalArgs& args) {
  const cv::Mat bgr = cv::imread(image_path.string(), cv::IMREAD_COLOR);
  const cv::Mat raw_mask = cv::imread(mask_path.string(), cv::IMREAD_GRAYSCALE);
  if (bgr.empty() || raw_mask.empty() || bgr.size() != raw_mask.size()) {
    throw std::runtime_error("cannot read a matching image/mask pair for " + image_path.string());
  }
  // GrabCut GT: 255 = FG, 128 = mixed boundary pixels. They belong to the object, so they are
  // painted.
  const cv::Mat mask = raw_mask >= 128;
  const Reduced target = stand_in_kmeans_reduction(bgr, mask, args.colours, args.median);

  planning::FeedbackOptions fo;
  fo.max_rounds = args.rounds;
  fo.max_round_share = args.round_share;
  fo.worth_by_error = !args.worth_by_pixels;
  fo.planner.radii_mm.clear();
  for (const double r : args.radii_px) {
    fo.planner.radii_mm.push_back(r * args.mm_per_px);
  }
  fo.planner.max_spill_fraction = args.max_spill;
  fo.planner.k_region = args.k_region;
  fo.planner.max_stroke_length_mm = fo.logistics.dip_interval_mm - 2 * fo.planner.radii_mm.front();
  fo.feedback_radii_mm.clear();
  for (const double r : args.feedback_radii_px) {
    fo.feedback_radii_mm.push_back(r * args.mm_per_px);
  }
  const planning::CanvasMapping mapping = planning::fit_image_to_canvas(
      mask.size(), mask.cols * args.mm_per_px, mask.rows * args.mm_per_px);
  const cv::Mat target_lab =
      planning::target_lab(target.labels, mask, target.palette, fo.paint.paper);

  nlohmann::json out;
  out["image"] = image_path.filename().string();
  out["size"] = {mask.cols, mask.rows};
  out["mask_px"] = cv::countNonZero(mask);

  auto t0 = Clock::now();
  perception::WindowedOrientationOptions oo;
  oo.window_radius_px = 2.0 * 8;
  const perception::WindowedOrientationField field(mask, oo);
  const double orientation_ms = ms_since(t0);
  t0 = Clock::now();
  // Ranked for the budgets as the feedback loop ranks round 0 (FeedbackOptions::worth_by_error).
  auto plan = planning::plan_strokes(
      target.labels, mask, target.palette, field, mapping, fo.planner, {},
      fo.worth_by_error ? planning::delta_e76_image(fo.paint.paper, target_lab, mask) : cv::Mat{});
  const double plan_ms = ms_since(t0);
  t0 = Clock::now();
  planning::OrderingOptions unordered = fo.ordering;
  unordered.optimise_travel = false;
  const auto raw = planning::schedule_paint(
      planning::order_strokes(plan, target.palette, unordered), mapping, fo.logistics);
  const auto ordered = planning::schedule_paint(
      planning::order_strokes(plan, target.palette, fo.ordering), mapping, fo.logistics);
  const double order_ms = ms_since(t0);
  out["ours"] = {{"strokes", plan.size()},
                 {"orientation_ms", orientation_ms},
                 {"plan_ms", plan_ms},
                 {"order_ms", order_ms},
                 {"travel_unordered_mm", raw.travel_mm},
                 {"travel_ordered_mm", ordered.travel_mm},
                 {"dips", ordered.dips},
                 {"washes", ordered.washes},
                 {"paint_length_mm", ordered.paint_length_mm}};

  t0 = Clock::now();
  planning::Canvas hz_canvas(mask.size(), mapping.mm_per_px, fo.paint);
  const cv::Mat reduced_bgr = perception::lab_to_bgr(target_lab);
  peers::HertzmannOptions ho;
  ho.radii_px = args.radii_px;
  const auto hz = peers::hertzmann_paint(reduced_bgr, mask, target.palette, mapping, fo.logistics,
                                         ho, hz_canvas);
  out["hertzmann"] = {{"strokes", hz.size()},
                      {"ms", ms_since(t0)},
                      {"full", score_json(planning::score_canvas(hz_canvas, target_lab, mask,
                                                                 fo.delta_e_threshold))}};

  nlohmann::json budgets = nlohmann::json::array();
  for (const int n : kBudgets) {
    planning::Canvas ours(mask.size(), mapping.mm_per_px, fo.paint);
    const auto sched = planning::schedule_paint(
        planning::order_strokes(planning::keep_best_strokes(plan, static_cast<std::size_t>(n)),
                                target.palette, fo.ordering),
        mapping, fo.logistics);
    planning::execute(sched, target.palette, ours);
    planning::Canvas theirs(mask.size(), mapping.mm_per_px, fo.paint);
    std::vector<planning::Stroke> first(
        hz.begin(),
        hz.begin() + std::min<std::ptrdiff_t>(n, static_cast<std::ptrdiff_t>(hz.size())));
    const auto hz_sched = peers::schedule_in_order(std::move(first), mapping, fo.logistics);
    planning::execute(hz_sched, target.palette, theirs);
    budgets.push_back(
        {{"budget", n},
         {"ours", score_json(planning::score_canvas(ours, target_lab, mask, fo.delta_e_threshold))},
         {"ours_strokes", sched.strokes.size()},
         {"ours_travel_mm", sched.travel_mm},
         {"hertzmann",
          score_json(planning::score_canvas(theirs, target_lab, mask, fo.delta_e_threshold))},
         {"hertzmann_strokes", hz_sched.strokes.size()},
         {"hertzmann_travel_mm", hz_sched.travel_mm}});
  }
  out["budgets"] = budgets;

  t0 = Clock::now();
  const auto fb = planning::paint_with_feedback(target.labels, mask, target.palette, field, mapping,
                                                fo, &ordered);
  nlohmann::json rounds = nlohmann::json::array();
  for (const auto& r : fb.rounds) {
    rounds.push_back(round_json(r));
  }
  out["feedback"] = {{"rounds", rounds}, {"ms", ms_since(t0)}};
  const fs::path d = fs::path(args.dump) / image_path.stem();
  if (!args.dump.empty()) {
    fs::create_directories(d);
  }
  out["budgeted"] = budgeted_run(target, mask, field, mapping, fo, args.budget,
                                 args.dump.empty() ? "" : (d / "budgeted.png").string());
  if (!args.dump.empty()) {
    cv::imwrite((d / "target.png").string(), reduced_bgr);
    cv::imwrite((d / "canvas.png").string(), fb.canvas.to_bgr());
    cv::imwrite((d / "hertzmann.png").string(), hz_canvas.to_bgr());
    cv::imwrite((d / "wrong.png").string(),
                planning::wrong_pixels(fb.canvas, target_lab, mask, fo.delta_e_threshold));
    cv::imwrite((d / "orientation.png").string(),
                perception::render_orientation(field, mask.size()));
  }
  return out;
}

double mean_of(const nlohmann::json& results,
               const std::function<double(const nlohmann::json&)>& f) {
  double s = 0.0;
  for (const auto& r : results) {
    s += f(r);
  }
  return results.empty() ? 0.0 : s / static_cast<double>(results.size());
}

void print_budgeted(const nlohmann::json& results, std::ostream& os) {
  if (results.empty()) {
    return;
  }
  const auto budget = results[0]["budgeted"]["budget"].get<int>();
  os << "\n### Budget of " << budget << " strokes, feedback included (mean)\n\n"
     << "| round | strokes | ΔE76 | covered % |\n|---|---|---|---|\n";
  std::size_t most_rounds = 0;
  for (const auto& r : results) {
    most_rounds = std::max(most_rounds, r["budgeted"]["rounds"].size());
  }
  for (std::size_t k = 0; k < most_rounds; ++k) {
    const auto at = [&](const nlohmann::json& r) -> const nlohmann::json& {
      const auto& rr = r["budgeted"]["rounds"];
      return rr[std::min(k, rr.size() - 1)];
    };
    os << "| " << k << " | "
       << mean_of(results,
                  [&](const auto& r) {
                    return k < r["budgeted"]["rounds"].size()
                               ? at(r)["strokes"].template get<double>()
                               : 0.0;
                  })
       << " | "
       << mean_of(results,
                  [&](const auto& r) {
                    return at(r)["score"]["mean_delta_e76"].template get<double>();
                  })
       << " | "
       << mean_of(results,
                  [&](const auto& r) {
                    return at(r)["score"]["covered_percent"].template get<double>();
                  })
       << " |\n";
  }
  int within = 0, most_strokes = 0;
  double worst = 0.0, largest_share = 0.0;
  for (const auto& r : results) {
    const double de = r["budgeted"]["score"]["mean_delta_e76"].get<double>();
    within += de <= 3.0;
    worst = std::max(worst, de);
    most_strokes = std::max(most_strokes, r["budgeted"]["strokes"].get<int>());
    largest_share = std::max(largest_share, r["budgeted"]["largest_round_share"].get<double>());
  }
  os << "\nΔE76 ≤ 3.0 on " << within << "/" << results.size() << " images (worst " << worst
     << "); most strokes on an image " << most_strokes << "; largest feedback round "
     << largest_share << " × round 0\n";
}

void print_summary(const nlohmann::json& results, int rounds, std::ostream& os) {
  os << std::fixed << std::setprecision(2);
  os << "\n### Stroke budgets (mean over " << results.size() << " images)\n\n"
     << "| budget | ΔE76 ours | ΔE76 Hertzmann | covered % ours | covered % Hertzmann | outside % "
        "ours | "
        "outside % Hertzmann | travel mm ours | travel mm Hertzmann | ours better on |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t b = 0; b < kBudgets.size(); ++b) {
    auto at = [&](const char* who, const char* what) {
      return mean_of(results, [&](const auto& r) {
        return r["budgets"][b][who][what].template get<double>();
      });
    };
    int wins = 0;
    for (const auto& r : results) {
      wins += r["budgets"][b]["ours"]["mean_delta_e76"].get<double>() <
              r["budgets"][b]["hertzmann"]["mean_delta_e76"].get<double>();
    }
    os << "| " << kBudgets[b] << " | " << at("ours", "mean_delta_e76") << " | "
       << at("hertzmann", "mean_delta_e76") << " | " << at("ours", "covered_percent") << " | "
       << at("hertzmann", "covered_percent") << " | " << at("ours", "outside_percent") << " | "
       << at("hertzmann", "outside_percent") << " | "
       << mean_of(results,
                  [&](const auto& r) {
                    return r["budgets"][b]["ours_travel_mm"].template get<double>();
                  })
       << " | "
       << mean_of(results,
                  [&](const auto& r) {
                    return r["budgets"][b]["hertzmann_travel_mm"].template get<double>();
                  })
       << " | " << wins << "/" << results.size() << " |\n";
  }
  os << "\n### Whole plan and feedback rounds (mean)\n\n"
     << "| round | strokes | ΔE76 | covered % | correct % | outside % | uncovered px | max ΔE76 "
        "over images | "
        "min covered % |\n|---|---|---|---|---|---|---|---|---|\n";
  for (int k = 0; k <= rounds; ++k) {
    const auto has = [&](const nlohmann::json& r) {
      return static_cast<int>(r["feedback"]["rounds"].size()) > k;
    };
    auto last = [&](const nlohmann::json& r) -> const nlohmann::json& {
      const auto& rr = r["feedback"]["rounds"];
      return rr[std::min<std::size_t>(static_cast<std::size_t>(k), rr.size() - 1)];
    };
    double max_de = 0.0, min_cov = 100.0;
    for (const auto& r : results) {
      max_de = std::max(max_de, last(r)["score"]["mean_delta_e76"].get<double>());
      min_cov = std::min(min_cov, last(r)["score"]["covered_percent"].get<double>());
    }
    os << "| " << k << " | "
       << mean_of(results,
                  [&](const auto& r) {
                    return has(r) ? last(r)["strokes"].template get<double>() : 0.0;
                  })
       << " | "
       << mean_of(results,
                  [&](const auto& r) {
                    return last(r)["score"]["mean_delta_e76"].template get<double>();
                  })
       << " | "
       << mean_of(results,
                  [&](const auto& r) {
                    return last(r)["score"]["covered_percent"].template get<double>();
                  })
       << " | "
       << mean_of(results,
                  [&](const auto& r) {
                    return last(r)["score"]["correct_percent"].template get<double>();
                  })
       << " | "
       << mean_of(results,
                  [&](const auto& r) {
                    return last(r)["score"]["outside_percent"].template get<double>();
                  })
       << " | "
       << mean_of(results,
                  [&](const auto& r) {
                    return last(r)["score"]["uncovered_px"].template get<double>();
                  })
       << " | " << max_de << " | " << min_cov << " |\n";
  }
  print_budgeted(results, os);
  int halving = 0;
  for (const auto& r : results) {
    const auto& rr = r["feedback"]["rounds"];
    bool ok = true;
    for (std::size_t k = 1; k < rr.size(); ++k) {
      const int before = rr[k - 1]["score"]["uncovered_px"].get<int>();
      const int after = rr[k]["score"]["uncovered_px"].get<int>();
      ok = ok && (before == 0 || 2 * after <= before);
    }
    halving += ok;
  }
  os << "\nImages where every round at least halved the uncovered area: " << halving << "/"
     << results.size() << "\n";
  const double raw = mean_of(results, [](const auto& r) {
    return r["ours"]["travel_unordered_mm"].template get<double>();
  });
  const double ord = mean_of(
      results, [](const auto& r) { return r["ours"]["travel_ordered_mm"].template get<double>(); });
  os << "\n### Ordering and logistics (whole plan, mean)\n\n"
     << "travel unordered " << raw << " mm → ordered " << ord << " mm (−"
     << 100.0 * (1.0 - ord / raw) << " %); dips "
     << mean_of(results, [](const auto& r) { return r["ours"]["dips"].template get<double>(); })
     << ", washes "
     << mean_of(results, [](const auto& r) { return r["ours"]["washes"].template get<double>(); })
     << ", strokes "
     << mean_of(results, [](const auto& r) { return r["ours"]["strokes"].template get<double>(); })
     << " (Hertzmann "
     << mean_of(results,
                [](const auto& r) { return r["hertzmann"]["strokes"].template get<double>(); })
     << ")\n"
     << "time: orientation "
     << mean_of(results,
                [](const auto& r) { return r["ours"]["orientation_ms"].template get<double>(); })
     << " ms + planning "
     << mean_of(results, [](const auto& r) { return r["ours"]["plan_ms"].template get<double>(); })
     << " ms + ordering "
     << mean_of(results, [](const auto& r) { return r["ours"]["order_ms"].template get<double>(); })
     << " ms; Hertzmann (plan + paint) "
     << mean_of(results, [](const auto& r) { return r["hertzmann"]["ms"].template get<double>(); })
     << " ms\n";
}

int run_eval_paint(const PaintEvalArgs& args) {
  std::vector<fs::path> images;
  for (const auto& e : fs::directory_iterator(args.images)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    if (ext == ".jpg" || ext == ".png" || ext == ".bmp" || ext == ".jpeg") {
      images.push_back(e.path());
    }
  }
  std::sort(images.begin(), images.end());
  if (args.limit > 0 && static_cast<int>(images.size()) > args.limit) {
    images.resize(static_cast<std::size_t>(args.limit));
  }
  nlohmann::json results = nlohmann::json::array();
  for (const auto& img : images) {
    fs::path mask;
    for (const char* ext : {".bmp", ".png"}) {
      const fs::path candidate = fs::path(args.masks) / (img.stem().string() + ext);
      if (fs::exists(candidate)) {
        mask = candidate;
      }
    }
    if (mask.empty()) {
      std::cerr << "eval paint: no mask for " << img.filename() << ", skipped\n";
      continue;
    }
    results.push_back(evaluate_one(img, mask, args));
    std::cerr << "eval paint: " << img.filename().string() << " done\n";
  }
  if (results.empty()) {
    std::cerr << "eval paint: no image/mask pairs found\n";
    return 1;
  }
  print_summary(results, args.rounds, std::cout);
  if (!args.json.empty()) {
    std::ofstream(args.json) << nlohmann::json{{"images", results}}.dump(1) << "\n";
  }
  return 0;
}

}  // namespace

void register_eval_paint(CLI::App& eval, int& exit_code) {
  auto args = std::make_shared<PaintEvalArgs>();
  CLI::App* cmd = eval.add_subcommand(
      "paint", "Stroke planner + feedback vs Hertzmann 1998 on the canvas model");
  cmd->add_option("--images", args->images, "Folder of target images")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--masks", args->masks,
                  "Folder of masks with the same stems (GrabCut GT: 255 FG, 128 mixed)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--json", args->json, "Write the per-image results here");
  cmd->add_option("--dump", args->dump,
                  "Write target, canvases and residual images per image here");
  cmd->add_option("--budget", args->budget,
                  "Strokes of the budgeted run, feedback rounds included (default 800)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--round-share", args->round_share,
                  "Largest feedback round as a share of round 0 (0 = no limit; default 0.5)")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_flag("--worth-by-pixels", args->worth_by_pixels,
                "Rank strokes for budgets by the pixels they paint, not by the ΔE76 they remove");
  cmd->add_option("--limit", args->limit, "Evaluate only the first N images (0 = all)")
      ->check(non_negative_number());
  cmd->add_option("--colours", args->colours, "Colours of the stand-in reduction")
      ->check(CLI::Range(2, 64));
  cmd->add_option("--rounds", args->rounds, "Feedback rounds after the open-loop plan")
      ->check(CLI::Range(0, 10));
  cmd->add_option("--max-spill", args->max_spill, "Planner max_spill_fraction")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--k-region", args->k_region, "Planner k_region");
  cmd->add_option("--median", args->median,
                  "Median filter before the stand-in reduction (1 = none)")
      ->check(CLI::Range(1, 15));
  cmd->add_option("--radii-px", args->radii_px,
                  "Brush radii of round 0 and of the Hertzmann baseline (large to small; default "
                  "16 8 4 2)");
  cmd->add_option("--feedback-radii-px", args->feedback_radii_px,
                  "Brush radii of the feedback rounds");
  cmd->add_option("--mm-per-px", args->mm_per_px, "Canvas scale (brushes are --radii-px px)")
      ->check(positive_number());
  cmd->callback([args, &exit_code]() {
    try {
      exit_code = run_eval_paint(*args);
    } catch (const std::exception& e) {
      std::cerr << "easel eval paint: " << e.what() << "\n";
      exit_code = 2;
    }
  });
}

}  // namespace easel::cli
