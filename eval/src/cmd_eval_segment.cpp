// `easel eval segment`: CIFS against OpenCV GrabCut (and the ablations) on a folder of images with
// GT masks, on identical trimaps in the same run; or (--matting) CIFS matting against a
// fixed-erosion band and OpenCV contrib's information-flow matting, on composites with known alpha
// or (--alphas) on given images, trimaps and reference alphas, as an alpha matting benchmark has
// them.

#include <time.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "commands.hpp"
#include "easel/peers/segmentation_peers.hpp"
#include "easel/perception/guidance.hpp"
#include "easel/perception/segmentation.hpp"
#include "segment_eval_support.hpp"

namespace easel::cli {
namespace {

namespace fs = std::filesystem;
using perception::GuidanceOptions;
using perception::SegmentationOptions;

struct EvalArgs {
  std::string images, masks, alphas, json, dump, save_composites;
  std::vector<std::string> trimaps{"band:10"};
  std::vector<std::string> methods{"cifs", "grabcut"};
  std::vector<std::string> settings;
  std::string subset = "all";
  int limit = 0;
  bool matting = false;
  std::vector<double> feathers{1.0, 2.0, 3.0};
  int fixed_band_width = 3;
  int matting_radius = 10;
  bool alphamat = true;
};

struct Sample {
  std::string name;
  cv::Mat image, gt;
  cv::Mat alpha;  ///< --alphas: the reference alpha (CV_8UC1); empty otherwise
};

// CPU time of the calling thread: OpenCV runs single-threaded here (setNumThreads(1)), so this is
// the work each method does, and it is not inflated by other jobs on a shared machine as wall time
// is.
double now_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return 0;
  double s = 0;
  for (const double x : v)
    s += x;
  return s / static_cast<double>(v.size());
}

// --alphas: the reference alphas stand in for the masks (alpha >= 128 is foreground).
std::vector<Sample> load_samples(const EvalArgs& a) {
  std::map<std::string, fs::path> masks;
  for (const auto& e : fs::directory_iterator(a.alphas.empty() ? a.masks : a.alphas))
    masks[e.path().stem().string()] = e.path();
  std::vector<fs::path> images;
  for (const auto& e : fs::directory_iterator(a.images)) {
    if (e.is_regular_file()) images.push_back(e.path());
  }
  std::sort(images.begin(), images.end());
  std::vector<Sample> out;
  int index = -1;
  for (const auto& path : images) {
    const auto it = masks.find(path.stem().string());
    if (it == masks.end()) continue;
    ++index;
    if (a.subset == "even" && index % 2 != 0) continue;
    if (a.subset == "odd" && index % 2 != 1) continue;
    Sample s{path.stem().string(), cv::imread(path.string(), cv::IMREAD_COLOR),
             cv::imread(it->second.string(), cv::IMREAD_GRAYSCALE), cv::Mat()};
    if (!a.alphas.empty() && !s.gt.empty()) {
      // A new matrix for the mask: assigning the expression to s.gt would write it into the
      // buffer s.alpha shares and binarise the reference.
      s.alpha = s.gt;
      s.gt = cv::Mat((s.alpha >= 128) & 255);
    }
    if (s.image.empty() || s.gt.empty() || s.image.size() != s.gt.size()) {
      std::cerr << "easel eval segment: skipping " << s.name << " (unreadable or size mismatch)\n";
      continue;
    }
    out.push_back(std::move(s));
    if (a.limit > 0 && static_cast<int>(out.size()) >= a.limit) break;
  }
  if (out.empty()) throw std::invalid_argument("--images/--masks: no image with a matching mask");
  return out;
}

void apply_setting(GuidanceOptions& g, const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos) throw std::invalid_argument("--set expects key=value, got " + kv);
  const std::string k = kv.substr(0, eq);
  SegmentationOptions& o = g.segmentation;
  if (k == "matting_band") {
    o.matting_band = perception::matting_band_from_string(kv.substr(eq + 1));
    return;
  }
  const double v = std::stod(kv.substr(eq + 1));
  std::map<std::string, double*> d{{"edge_sigma", &o.edge_sigma},
                                   {"edge_gate", &o.edge_gate},
                                   {"edge_gate_growth", &o.edge_gate_growth},
                                   {"local_threshold", &o.local_threshold},
                                   {"local_threshold_growth", &o.local_threshold_growth},
                                   {"ambiguity_ratio", &o.ambiguity_ratio},
                                   {"global_threshold", &o.global_threshold},
                                   {"global_veto", &o.global_veto},
                                   {"reference_blend", &o.reference_blend},
                                   {"model_radius", &o.model_radius},
                                   {"stop_fraction", &o.stop_fraction},
                                   {"final_edge_weight", &o.final_edge_weight},
                                   {"final_global_weight", &o.final_global_weight},
                                   {"hole_fill_fraction", &o.hole_fill_fraction},
                                   {"cut_border_fraction", &o.cut_border_fraction},
                                   {"matting_refine_eps", &o.matting_refine_eps},
                                   {"matting_mixing_ratio", &o.matting_mixing_ratio},
                                   {"matting_mixing_min_distance", &o.matting_mixing_min_distance},
                                   {"box.seed_llr", &g.box.seed_llr},
                                   {"box.inner_fraction", &g.box.inner_fraction},
                                   {"box.llr_blur", &g.box.llr_blur},
                                   {"box.first_seed_llr", &g.box.first_seed_llr},
                                   {"box.cut_smoothness", &g.box.cut_smoothness},
                                   {"box.gmm_variance_floor", &g.box.gmm_variance_floor},
                                   {"box.select_margin", &g.box.select_margin},
                                   {"scribbles.cut_smoothness", &g.scribbles.cut_smoothness},
                                   {"scribbles.geodesic_weight", &g.scribbles.geodesic_weight}};
  std::map<std::string, int*> i{{"histogram_bins", &o.histogram_bins},
                                {"histogram_smoothing", &o.histogram_smoothing},
                                {"max_iterations", &o.max_iterations},
                                {"smoothing_radius", &o.smoothing_radius},
                                {"matting_band_dilation", &o.matting_band_dilation},
                                {"matting_probe_radius", &o.matting_probe_radius},
                                {"matting_samples", &o.matting_samples},
                                {"matting_search_radius", &o.matting_search_radius},
                                {"matting_refine_radius", &o.matting_refine_radius},
                                {"box.histogram_bins", &g.box.histogram_bins},
                                {"box.seed_opening", &g.box.seed_opening},
                                {"box.cut_margin", &g.box.cut_margin},
                                {"box.first_seed_erosion", &g.box.first_seed_erosion},
                                {"box.rounds", &g.box.rounds},
                                {"box.cut_iterations", &g.box.cut_iterations},
                                {"box.cut_cells", &g.box.cut_cells},
                                {"box.gmm_components", &g.box.gmm_components},
                                {"box.cut_band", &g.box.cut_band},
                                {"box.gmm_fit_samples", &g.box.gmm_fit_samples},
                                {"box.energy_refits", &g.box.energy_refits},
                                {"scribbles.cut_iterations", &g.scribbles.cut_iterations},
                                {"scribbles.cut_cells", &g.scribbles.cut_cells},
                                {"scribbles.gmm_components", &g.scribbles.gmm_components},
                                {"scribbles.gmm_fit_samples", &g.scribbles.gmm_fit_samples},
                                {"scribbles.cut_band", &g.scribbles.cut_band},
                                {"scribbles.refine_band", &g.scribbles.refine_band},
                                {"marking.background_max", &g.marking.background_max},
                                {"marking.foreground_min", &g.marking.foreground_min}};
  if (auto it = d.find(k); it != d.end()) {
    *it->second = v;
  } else if (auto jt = i.find(k); jt != i.end()) {
    *jt->second = static_cast<int>(v);
  } else if (k == "box.choose_by_energy") {
    g.box.choose_by_energy = v != 0;
  } else {
    throw std::invalid_argument("--set: unknown CIFS option " + k);
  }
}

// What a protocol gives the methods: a trimap, or a person's guidance (a box, scribbles) that
// each method turns into its own constraints. `trimap`'s unknown region is where error_band is
// scored (the box's inside; all but the scribbles).
struct Prompt {
  cv::Mat trimap;
  perception::Guidance guidance;
};

Prompt make_prompt(const std::string& protocol, const Sample& s, const GuidanceOptions& g) {
  const auto colon = protocol.find(':');
  const std::string kind = protocol.substr(0, colon);
  const std::string arg = colon == std::string::npos ? "" : protocol.substr(colon + 1);
  Prompt p;
  if (kind == "band") {
    p.trimap = segeval::band_trimap(s.gt, std::stoi(arg));
  } else if (kind == "noisy") {
    p.trimap = segeval::noisy_trimap(s.gt, static_cast<unsigned>(std::stoul(arg)));
  } else if (kind == "file") {
    for (const auto& e : fs::directory_iterator(arg)) {
      if (e.path().stem().string() == s.name) {
        p.trimap = perception::read_marking(cv::imread(e.path().string(), cv::IMREAD_UNCHANGED),
                                            e.path().string(), g.marking);
        if (p.trimap.size() != s.image.size()) {
          throw std::invalid_argument(
              "--trimap " + e.path().string() + ": size " + std::to_string(p.trimap.cols) + "x" +
              std::to_string(p.trimap.rows) + " differs from the image's " +
              std::to_string(s.image.cols) + "x" + std::to_string(s.image.rows));
        }
        return p;
      }
    }
    throw std::invalid_argument("--trimap file:" + arg + ": no trimap for " + s.name);
  } else if (kind == "box") {
    p.guidance.box = segeval::gt_box(s.gt, std::stoi(arg));
    p.trimap = cv::Mat(s.gt.size(), CV_8UC1, cv::Scalar(0));
    p.trimap(*p.guidance.box).setTo(128);
  } else if (kind == "scribbles") {
    p.guidance.scribbles = segeval::gt_scribbles(s.gt, std::stoi(arg));
    p.trimap = p.guidance.scribbles;
  } else {
    throw std::invalid_argument(
        "--trimap must be band:R, noisy:SEED, file:DIR, box:MARGIN or scribbles:EROSION (got " +
        protocol + ")");
  }
  return p;
}

// A method turns a prompt into a 0/255 mask.
cv::Mat run_method(const std::string& m, const GuidanceOptions& g, const cv::Mat& image,
                   const Prompt& prompt) {
  const bool guided = !prompt.guidance.empty();
  if (m == "grabcut") {
    if (prompt.guidance.box) return peers::grabcut_box(image, *prompt.guidance.box);
    if (guided) return peers::grabcut_scribbles(image, prompt.guidance.scribbles);
    return peers::grabcut_segment(image, prompt.trimap);
  }
  SegmentationOptions o = g.segmentation;
  if (m == "cifs") {
  } else if (m == "cifs-multi") {
    o.mode = perception::SegmentationMode::multi_cut;
  } else if (m == "cifs-no-local") {
    o.use_local = false;
  } else if (m == "cifs-no-global") {
    o.use_global = false;
  } else if (m == "cifs-no-edge") {
    o.use_edge_gate = false;
  } else {
    throw std::invalid_argument(
        "--methods: unknown method " + m +
        " (cifs, cifs-multi, cifs-no-local, cifs-no-global, cifs-no-edge, grabcut)");
  }
  if (!guided) return perception::segment(image, prompt.trimap, o).mask;
  GuidanceOptions go = g;
  go.segmentation = o;
  return perception::segment(image, perception::guided_trimap(image, {}, prompt.guidance, go), o)
      .mask;
}

bool usable(const Prompt& p) {
  if (p.guidance.box) return true;
  return cv::countNonZero(p.trimap == 255) > 0 && cv::countNonZero(p.trimap == 0) > 0;
}

int evaluate_masks(const EvalArgs& a, const std::vector<Sample>& samples,
                   const GuidanceOptions& base, nlohmann::json& report) {
  for (const auto& protocol : a.trimaps) {
    struct Acc {
      std::vector<double> band, all, iou, bf, thin, ms, hole_recall;
    };
    std::map<std::string, Acc> acc;
    nlohmann::json per_image = nlohmann::json::array();
    int skipped = 0;
    for (const auto& s : samples) {
      const Prompt prompt = make_prompt(protocol, s, base);
      const cv::Mat& trimap = prompt.trimap;
      if (!usable(prompt)) {
        ++skipped;
        continue;
      }
      const cv::Mat holes = segeval::gt_holes(s.gt);
      const int hole_pixels = cv::countNonZero(holes);
      nlohmann::json row = {{"image", s.name}, {"width", s.image.cols}, {"height", s.image.rows}};
      for (const auto& m : a.methods) {
        const double t0 = now_ms();
        const cv::Mat mask = run_method(m, base, s.image, prompt);
        const double ms = now_ms() - t0;
        const auto sc = segeval::score_mask(mask, s.gt, trimap);
        if (!a.dump.empty()) {
          // Error picture: red = missed foreground, blue = false foreground, grey = unknown band.
          cv::Mat vis = s.image / 2;
          vis.setTo(cv::Scalar(128, 128, 128), (trimap == 128) & (mask == (s.gt == 255)));
          vis.setTo(cv::Scalar(0, 0, 255), (s.gt == 255) & (mask == 0));
          vis.setTo(cv::Scalar(255, 0, 0), (s.gt == 0) & (mask != 0));
          fs::create_directories(a.dump);
          cv::imwrite((fs::path(a.dump) /
                       (s.name + "_" + protocol.substr(0, protocol.find(':')) + "_" + m + ".png"))
                          .string(),
                      vis);
        }
        auto& r = acc[m];
        r.band.push_back(sc.error_band);
        r.all.push_back(sc.error_all);
        r.iou.push_back(sc.iou);
        r.bf.push_back(sc.boundary_f);
        r.thin.push_back(sc.thin_recall);
        r.ms.push_back(ms);
        row[m] = {{"error_band", sc.error_band}, {"error_all", sc.error_all},     {"iou", sc.iou},
                  {"boundary_f", sc.boundary_f}, {"thin_recall", sc.thin_recall}, {"ms", ms}};
        if (hole_pixels > 0) {
          const double rec = static_cast<double>(cv::countNonZero(holes & (mask == 0))) /
                             static_cast<double>(hole_pixels);
          r.hole_recall.push_back(rec);
          row[m]["hole_recall"] = rec;
        }
      }
      per_image.push_back(row);
    }
    std::cout
        << "\n### trimap " << protocol << " (" << samples.size() - static_cast<std::size_t>(skipped)
        << " images"
        << (skipped > 0 ? ", " + std::to_string(skipped) + " skipped: no sure FG/BG" : "")
        << ")\n\n| method | error in band % | error all % | IoU | boundary F 2px | thin recall | "
           "median CPU ms | hole recall (n) |\n|---|---|---|---|---|---|---|---|\n";
    nlohmann::json summary = nlohmann::json::object();
    for (const auto& m : a.methods) {
      const auto& r = acc[m];
      std::cout << std::fixed << "| " << m << " | " << std::setprecision(2) << 100 * mean(r.band)
                << " | " << 100 * mean(r.all) << " | " << std::setprecision(4) << mean(r.iou)
                << " | " << mean(r.bf) << " | " << mean(r.thin) << " | " << std::setprecision(1)
                << median(r.ms) << " | " << std::setprecision(3) << mean(r.hole_recall) << " ("
                << r.hole_recall.size() << ") |\n";
      summary[m] = {{"error_band", mean(r.band)},
                    {"error_all", mean(r.all)},
                    {"iou", mean(r.iou)},
                    {"boundary_f", mean(r.bf)},
                    {"thin_recall", mean(r.thin)},
                    {"median_ms", median(r.ms)},
                    {"mean_ms", mean(r.ms)},
                    {"hole_recall", mean(r.hole_recall)},
                    {"hole_images", r.hole_recall.size()}};
    }
    if (acc.count("grabcut") != 0 && acc.count("cifs") != 0) {
      const double ratio = median(acc["grabcut"].ms) / std::max(1e-9, median(acc["cifs"].ms));
      std::cout << "\nmedian time GrabCut / CIFS in this run: " << std::setprecision(1) << ratio
                << "x\n";
      summary["grabcut_over_cifs_time"] = ratio;
    }
    report["protocols"][protocol] = {{"summary", summary}, {"images", per_image}};
  }
  return 0;
}

// What one matting sample is scored on: the image, its reference alpha and the trimap whose
// unknown region the scores cover.
struct MattingCase {
  segeval::Composite comp;
  cv::Mat trimap;
};

MattingCase matting_case(const EvalArgs& a, const std::vector<Sample>& samples, std::size_t i,
                         const GuidanceOptions& g) {
  const auto& s = samples[i];
  if (!s.alpha.empty()) {
    // Given images, trimaps and reference alphas (an alpha matting benchmark's layout).
    return {{s.image, s.alpha, s.gt}, make_prompt(a.trimaps.front(), s, g).trimap};
  }
  const double sigma = a.feathers[i % a.feathers.size()];
  MattingCase c;
  c.comp = segeval::make_composite(s.image, s.gt, samples[(i + 1) % samples.size()].image, sigma);
  c.trimap = segeval::trimap_from_mask(c.comp.binary, a.matting_radius, a.matting_radius);
  return c;
}

// --save-composites DIR: the composites in a matting benchmark's layout (DIR/images,
// DIR/trimaps, DIR/alphas, the same stem), so that `--alphas` can be run on them.
void save_composite(const std::string& dir, const std::string& name, const MattingCase& c) {
  for (const auto& [sub, picture] : {std::pair<std::string, const cv::Mat&>{"images", c.comp.image},
                                     {"trimaps", c.trimap},
                                     {"alphas", c.comp.alpha}}) {
    const fs::path folder = fs::path(dir) / sub;
    fs::create_directories(folder);
    const std::string path = (folder / (name + ".png")).string();
    if (!cv::imwrite(path, picture))
      throw std::runtime_error("--save-composites: cannot write " + path);
  }
}

int evaluate_matting(const EvalArgs& a, const std::vector<Sample>& samples,
                     const GuidanceOptions& g, nlohmann::json& report) {
  struct Acc {
    std::vector<double> sad, mse, ms;
  };
  std::map<std::string, Acc> acc;
  std::vector<std::string> order{"cifs-state-band", "cifs-stop-band", "cifs-fixed-band",
                                 "alphamat"};
  nlohmann::json per_image = nlohmann::json::array();
  int skipped = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto& s = samples[i];
    const MattingCase c = matting_case(a, samples, i, g);
    if (!usable(Prompt{c.trimap, {}})) {
      ++skipped;
      continue;
    }
    if (!a.save_composites.empty()) save_composite(a.save_composites, s.name, c);
    nlohmann::json row = {{"image", s.name}, {"unknown_pixels", cv::countNonZero(c.trimap == 128)}};
    if (s.alpha.empty()) row["feather_sigma"] = a.feathers[i % a.feathers.size()];
    auto record = [&](const std::string& m, const cv::Mat& alpha, double ms) {
      const auto sc = segeval::score_alpha(alpha, c.comp.alpha, c.trimap);
      acc[m].sad.push_back(sc.sad);
      acc[m].mse.push_back(sc.mse);
      acc[m].ms.push_back(ms);
      row[m] = {{"sad", sc.sad}, {"mse", sc.mse}, {"ms", ms}};
    };
    const cv::Mat& image = c.comp.image;
    SegmentationOptions o = g.segmentation;
    o.mode = perception::SegmentationMode::matting;
    double t0 = now_ms();
    const auto r = perception::segment(image, c.trimap, o);
    record("cifs-state-band", r.alpha, now_ms() - t0);
    // The other state band (the stopped / ambiguous pixels), unless --set chose it already.
    if (o.matting_band != perception::MattingBand::stop_states) {
      SegmentationOptions stops = o;
      stops.matting_band = perception::MattingBand::stop_states;
      t0 = now_ms();
      const auto rs = perception::segment(image, c.trimap, stops);
      record("cifs-stop-band", rs.alpha, now_ms() - t0);
    }
    // Same cut and same estimator, band from a fixed number of erosions/dilations of the cut.
    o.mode = perception::SegmentationMode::normal;
    t0 = now_ms();
    const auto cut = perception::segment(image, c.trimap, o);
    const cv::Mat band = segeval::fixed_band(cut.mask, c.trimap, a.fixed_band_width);
    record("cifs-fixed-band", perception::matte_band(image, cut.mask, band, o), now_ms() - t0);
    if (a.alphamat) {
      t0 = now_ms();
      const cv::Mat am = peers::alphamat_alpha(image, c.trimap);
      record("alphamat", am, now_ms() - t0);
    }
    per_image.push_back(row);
  }
  std::cout << "\n### matting on "
            << (a.alphas.empty() ? "composites (trimap r = " + std::to_string(a.matting_radius)
                                 : "given trimaps (" + a.trimaps.front() + ", alphas " + a.alphas)
            << ", fixed band ±" << a.fixed_band_width << " px; " << per_image.size() << " images"
            << (skipped > 0 ? ", " + std::to_string(skipped) + " skipped: no sure FG/BG" : "")
            << ")\n\n| method | SAD (×1000, mean) | MSE (mean) | median CPU ms |\n"
            << "|---|---|---|---|\n";
  nlohmann::json summary = nlohmann::json::object();
  for (const auto& m : order) {
    if (acc.count(m) == 0) continue;
    const auto& r = acc[m];
    std::cout << std::fixed << "| " << m << " | " << std::setprecision(3) << mean(r.sad) << " | "
              << std::setprecision(5) << mean(r.mse) << " | " << std::setprecision(1)
              << median(r.ms) << " |\n";
    summary[m] = {{"sad", mean(r.sad)}, {"mse", mean(r.mse)}, {"median_ms", median(r.ms)}};
  }
  report["matting"] = {{"summary", summary}, {"images", per_image}, {"skipped", skipped}};
  return 0;
}

int run_eval(const EvalArgs& a) {
  try {
    GuidanceOptions base;
    for (const auto& kv : a.settings)
      apply_setting(base, kv);
    perception::validate(base);
    if (a.subset != "all" && a.subset != "even" && a.subset != "odd") {
      throw std::invalid_argument("--subset must be all, even or odd");
    }
    if (a.masks.empty() && a.alphas.empty()) {
      throw std::invalid_argument("--masks (or, with --matting, --alphas) is required");
    }
    if (!a.alphas.empty() &&
        (!a.matting || a.trimaps.size() != 1 || a.trimaps.front().rfind("file:", 0) != 0)) {
      throw std::invalid_argument(
          "--alphas goes with --matting and one --trimap file:DIR (the trimaps the alphas are "
          "scored in)");
    }
    if (!a.save_composites.empty() && (!a.matting || !a.alphas.empty())) {
      throw std::invalid_argument(
          "--save-composites goes with --matting on composites (no --alphas)");
    }
    // One thread for every method, as in ALGORITHMS.md §4.4, so times compare algorithms.
    cv::setNumThreads(1);
    const auto samples = load_samples(a);
    nlohmann::json report = {{"images", a.images}, {"subset", a.subset}, {"settings", a.settings}};
    const int rc = a.matting ? evaluate_matting(a, samples, base, report)
                             : evaluate_masks(a, samples, base, report);
    if (!a.json.empty()) {
      std::ofstream out(a.json);
      out << report.dump(2) << "\n";
      if (!out) throw std::runtime_error("--json: cannot write " + a.json);
    }
    return rc;
  } catch (const std::exception& e) {
    std::cerr << "easel eval segment: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace

void register_eval_segment(CLI::App& eval, int& exit_code) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* cmd =
      eval.add_subcommand("segment", "CIFS foreground segmentation against GrabCut and ablations");
  cmd->add_option("--images", a->images, "Folder of images")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--masks", a->masks, "Folder of GT masks (same stem; 0 BG, 255 FG, 128 ignore)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--alphas", a->alphas,
                  "With --matting and --trimap file:DIR: folder of reference alphas (same stem) "
                  "to score matting on the given images and trimaps instead of composites")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--trimap", a->trimaps,
                  "Trimap protocols: band:R, noisy:SEED, file:DIR, box:MARGIN, scribbles:EROSION "
                  "(comma list)")
      ->delimiter(',');
  cmd->add_option(
         "--methods", a->methods,
         "cifs, cifs-multi, cifs-no-local, cifs-no-global, cifs-no-edge, grabcut (comma list)")
      ->delimiter(',');
  cmd->add_option("--set", a->settings, "CIFS option override key=value (repeatable)");
  cmd->add_option("--subset", a->subset,
                  "all, even or odd images (sorted by name): tune on one half");
  cmd->add_option("--limit", a->limit, "Use at most this many images");
  cmd->add_option("--json", a->json, "Write per-image and mean figures here");
  cmd->add_option("--dump", a->dump,
                  "Write an error picture per image and method into this folder");
  cmd->add_flag("--matting", a->matting,
                "Matting evaluation instead: SAD (thousands, alpha in [0, 1]) and MSE over the "
                "trimap's unknown region, on composites with known alpha or (--alphas) on given "
                "images, trimaps and alphas");
  cmd->add_option("--feather", a->feathers, "Feather sigmas (px) cycled over the composites")
      ->delimiter(',');
  cmd->add_option("--fixed-band", a->fixed_band_width, "Half-width (px) of the fixed-erosion band");
  cmd->add_option("--matting-trimap", a->matting_radius,
                  "Erosion/dilation radius of the matting trimap");
  cmd->add_flag("!--no-alphamat", a->alphamat, "Skip the alphamat peer (slow)");
  cmd->add_option("--save-composites", a->save_composites,
                  "With --matting on composites: also write them as DIR/images, DIR/trimaps and "
                  "DIR/alphas, the layout --alphas reads");
  cmd->callback([a, &exit_code] { exit_code = run_eval(*a); });
}

}  // namespace easel::cli
