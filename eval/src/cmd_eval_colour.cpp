// `easel eval colour`: Easel's colour reduction methods and the peers on a folder of images, in the
// same run. Prints the seed's Table 1 (time) and Table 2 (Lab MSE at 16 colours) layouts plus every
// metric per k and clustering space, and writes JSON.
//
// Protocol (ALGORITHMS.md §5.4): each image is rotated to landscape and centre-cropped to 640×480.
// Every method is timed on one thread from the same 8-bit BGR image to its palette and per-pixel
// labels: for the CIELAB methods that includes the BGR→Lab conversion; converting a Lab palette to
// sRGB for display is not timed. Errors are measured in CIELAB (exact conversion) between the
// original and the rendered 8-bit image: MSE = mean ΔE76², mean and 99th-percentile CIEDE2000, max
// ΔE76, and RGB PSNR.

#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>
#include <tuple>

#include "commands.hpp"
#include "easel/peers/colour_peers.hpp"
#include "easel/perception/colour_reduction.hpp"

namespace easel::cli {
namespace {

using perception::ClusteringSpace;
using perception::ColourReductionMethod;

// CPU time of this thread: the machine is shared, and wall time would charge other processes' work
// to whichever method happens to be running.
double thread_cpu_ms() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

struct EvalColourArgs {
  std::string images;
  std::string ks = "4,16,64";
  std::string spaces = "rgb,lab";
  std::string methods = "all";
  std::string json;
  int repeat = 3;
  int limit = 0;
  bool upscale = false;
};

/// What a timed run returns. Easel's methods return their centres in the clustering space; they are
/// converted to a display (8-bit sRGB) palette after the timer stops.
struct Output {
  peers::QuantizedImage q;
  std::vector<perception::ColourVec> centres;
  ClusteringSpace space = ClusteringSpace::kRgb;
};

struct Method {
  std::string name;
  bool rgb_only = false;
  std::function<Output(const cv::Mat&, int, ClusteringSpace)> run;
};

Output run_easel(const cv::Mat& bgr, const perception::ColourReductionOptions& o) {
  perception::ColourClustering c = perception::cluster_and_label(bgr, cv::Mat(), o);
  Output out;
  out.centres = std::move(c.centres);
  out.space = o.space;
  out.q.labels = std::move(c.labels);
  return out;
}

void to_display_palette(Output& out) {
  if (out.centres.empty()) return;
  out.q.palette_bgr.clear();
  for (const auto& c : out.centres) {
    if (out.space == ClusteringSpace::kLab) {
      const cv::Vec3b rgb = perception::lab_to_srgb({c[0], c[1], c[2]});
      out.q.palette_bgr.emplace_back(rgb[2], rgb[1], rgb[0]);
    } else {
      out.q.palette_bgr.emplace_back(cv::saturate_cast<uchar>(c[2]), cv::saturate_cast<uchar>(c[1]),
                                     cv::saturate_cast<uchar>(c[0]));
    }
  }
}

Output peer(peers::QuantizedImage q) {
  Output o;
  o.q = std::move(q);
  return o;
}

std::vector<Method> all_methods() {
  std::vector<Method> m;
  // The paper's rows (Tables 1-2) run the literal methods: every pixel, no batch refinement.
  auto easel = [&](const std::string& name, ColourReductionMethod method, int passes,
                   perception::PassOrder order, bool literal = true) {
    m.push_back({name, false, [=](const cv::Mat& bgr, int k, ClusteringSpace space) {
                   perception::ColourReductionOptions o;
                   o.method = method;
                   o.k = k;
                   o.space = space;
                   o.kmeans_passes = passes;
                   o.order = order;
                   if (literal) {
                     o.sample_step = 1;
                     o.refine_iterations = 0;
                     o.colour_cells = false;
                   }
                   return run_easel(bgr, o);
                 }});
  };
  using perception::PassOrder;
  easel("kmeans-1", ColourReductionMethod::kKmeans, 1, PassOrder::kForward);
  easel("kmeans-2", ColourReductionMethod::kKmeans, 2, PassOrder::kForward);
  easel("kmeans-2fb", ColourReductionMethod::kKmeans, 2, PassOrder::kForwardBackward);
  easel("kmeans-15", ColourReductionMethod::kKmeans, 15, PassOrder::kForward);
  easel("kmeans-15fb", ColourReductionMethod::kKmeans, 15, PassOrder::kForwardBackward);
  easel("mdc", ColourReductionMethod::kMdcKmeans, 0, PassOrder::kForward);
  easel("mdc+k", ColourReductionMethod::kMdcKmeans, 1, PassOrder::kForward);
  easel("mdc+k-naive", ColourReductionMethod::kMdcKmeansNaive, 1, PassOrder::kForward);
  easel("sub-mdc+k-paper", ColourReductionMethod::kSubMdcKmeans, 1, PassOrder::kForward);
  // The library's defaults: colour cells of a 1-in-4 sample, coarse to fine (colour_reduction.hpp).
  easel("sub-mdc+k", ColourReductionMethod::kSubMdcKmeans, 1, PassOrder::kForward, false);
  easel("mdc+k-fast", ColourReductionMethod::kMdcKmeans, 1, PassOrder::kForward, false);
  easel("quality", ColourReductionMethod::kQuality, 1, PassOrder::kForward);
  m.push_back({"kmeans++", false, [](const cv::Mat& bgr, int k, ClusteringSpace s) {
                 return peer(peers::opencv_kmeans(bgr, k, s, 15));
               }});
  m.push_back({"median-cut", true, [](const cv::Mat& bgr, int k, ClusteringSpace) {
                 return peer(peers::median_cut(bgr, k));
               }});
  m.push_back({"wu", true, [](const cv::Mat& bgr, int k, ClusteringSpace) {
                 return peer(peers::wu_quantize(bgr, k, false));
               }});
  m.push_back({"wu-nn", true, [](const cv::Mat& bgr, int k, ClusteringSpace) {
                 return peer(peers::wu_quantize(bgr, k, true));
               }});
  for (int speed : {1, 0, 10}) {
    const std::string name = speed == 0 ? "liq-default" : "liq-s" + std::to_string(speed);
    m.push_back({name, true, [speed](const cv::Mat& bgr, int k, ClusteringSpace) {
                   return peer(peers::libimagequant_quantize(bgr, k, speed));
                 }});
  }
  return m;
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

/// Landscape, centre 640×480 crop (the seed's image size). With `upscale`, a smaller image is first
/// enlarged (bicubic) just enough to cover 640×480, so that sets of smaller photographs can serve
/// as held-out data; otherwise it is skipped.
cv::Mat prepare(const cv::Mat& img, bool upscale) {
  if (img.empty()) return {};
  cv::Mat landscape = img;
  if (img.rows > img.cols) cv::rotate(img, landscape, cv::ROTATE_90_CLOCKWISE);
  if (upscale && (landscape.cols < 640 || landscape.rows < 480)) {
    const double scale = std::max(640.0 / landscape.cols, 480.0 / landscape.rows);
    cv::Mat larger;
    cv::resize(landscape, larger,
               cv::Size(std::max(640, static_cast<int>(std::ceil(landscape.cols * scale))),
                        std::max(480, static_cast<int>(std::ceil(landscape.rows * scale)))),
               0, 0, cv::INTER_CUBIC);
    landscape = larger;
  }
  if (landscape.cols < 640 || landscape.rows < 480) return {};
  const cv::Rect crop((landscape.cols - 640) / 2, (landscape.rows - 480) / 2, 640, 480);
  return landscape(crop).clone();
}

struct Metrics {
  double mse_lab = 0, mean_de2000 = 0, p99_de2000 = 0, p99_de76 = 0, max_de76 = 0, psnr_rgb = 0,
         ms = 0;
  std::size_t colours = 0;
};

Metrics measure(const cv::Mat& bgr, const perception::ColourPoints& lab,
                const peers::QuantizedImage& q) {
  Metrics m;
  // Exact Lab of every palette colour (as rendered, 8-bit).
  cv::Mat pal(1, static_cast<int>(q.palette_bgr.size()), CV_8UC3);
  for (std::size_t i = 0; i < q.palette_bgr.size(); ++i)
    pal.at<cv::Vec3b>(0, static_cast<int>(i)) = q.palette_bgr[i];
  const perception::ColourPoints pl =
      perception::make_clustering_input(pal, cv::Mat(), ClusteringSpace::kLab).points;
  std::vector<double> de2000(lab.size());
  std::vector<double> de76(lab.size());
  std::set<std::uint8_t> used;
  double se = 0, rgb_se = 0;
  std::size_t i = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x, ++i) {
      const std::uint8_t l = q.labels[i];
      used.insert(l);
      const perception::Lab a{lab.c0[i], lab.c1[i], lab.c2[i]};
      const perception::Lab b{pl.c0[l], pl.c1[l], pl.c2[l]};
      const double d76 = perception::delta_e76(a, b);
      de76[i] = d76;
      se += d76 * d76;
      m.max_de76 = std::max(m.max_de76, d76);
      de2000[i] = perception::delta_e2000(a, b);
      for (int c = 0; c < 3; ++c) {
        const double d = static_cast<double>(row[x][c]) - q.palette_bgr[l][c];
        rgb_se += d * d;
      }
    }
  }
  const auto n = static_cast<double>(lab.size());
  m.mse_lab = se / n;
  double sum = 0;
  for (double d : de2000)
    sum += d;
  m.mean_de2000 = sum / n;
  const auto rank = static_cast<std::ptrdiff_t>(0.99 * (n - 1));
  std::nth_element(de2000.begin(), de2000.begin() + rank, de2000.end());
  m.p99_de2000 = de2000[static_cast<std::size_t>(rank)];
  std::nth_element(de76.begin(), de76.begin() + rank, de76.end());
  m.p99_de76 = de76[static_cast<std::size_t>(rank)];
  const double rgb_mse = rgb_se / (3 * n);
  m.psnr_rgb = rgb_mse > 0 ? 10 * std::log10(255.0 * 255.0 / rgb_mse) : 99.0;
  m.colours = used.size();
  return m;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::string fmt(double v, int precision = 1) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << v;
  return s.str();
}

struct Key {
  std::string method;
  std::string space;
  int k;
  bool operator<(const Key& o) const {
    return std::tie(method, space, k) < std::tie(o.method, o.space, o.k);
  }
};

Metrics mean_metrics(const std::vector<Metrics>& v, std::size_t first_n = 0) {
  Metrics m;
  const std::size_t n = first_n == 0 ? v.size() : std::min(first_n, v.size());
  for (std::size_t i = 0; i < n; ++i) {
    m.mse_lab += v[i].mse_lab / n;
    m.mean_de2000 += v[i].mean_de2000 / n;
    m.p99_de2000 += v[i].p99_de2000 / n;
    m.p99_de76 += v[i].p99_de76 / n;
    m.max_de76 += v[i].max_de76 / n;
    m.psnr_rgb += v[i].psnr_rgb / n;
    m.ms += v[i].ms / n;
    m.colours += v[i].colours;
  }
  m.colours = n > 0 ? m.colours / n : 0;
  return m;
}

nlohmann::json to_json(const Metrics& m) {
  return {{"mse_lab", m.mse_lab},
          {"mean_de2000", m.mean_de2000},
          {"p99_de2000", m.p99_de2000},
          {"p99_de76", m.p99_de76},
          {"max_de76", m.max_de76},
          {"psnr_rgb", m.psnr_rgb},
          {"ms", m.ms},
          {"colours", m.colours}};
}

void report(const std::map<Key, std::vector<Metrics>>& results, const nlohmann::json& per_image,
            const std::vector<std::string>& images, double lab_ms, const EvalColourArgs& args,
            const std::vector<Method>& methods, const std::vector<ClusteringSpace>& spaces,
            const std::vector<int>& ks) {
  std::map<Key, Metrics> mean;
  for (const auto& [key, v] : results)
    mean[key] = mean_metrics(v);
  auto find = [&](const std::string& method, const std::string& space, int k) -> const Metrics* {
    auto it = mean.find({method, space, k});
    return it == mean.end() ? nullptr : &it->second;
  };
  std::cout << "# Colour reduction on " << images.size()
            << " images (640x480 centre crops), one thread\n\n"
            << "Timed region (thread CPU time, median of runs): 8-bit BGR image -> palette + "
               "per-pixel labels (CIELAB methods include the "
               "BGR->Lab conversion, "
            << fmt(lab_ms, 2)
            << " ms per image here). Errors in CIELAB "
               "against the rendered 8-bit image; MSE = mean dE76^2. Means over the images.\n\n";
  for (int k : ks) {
    std::cout << "## k = " << k
              << "\n\n| method | space | Lab MSE | mean dE00 | p99 dE00 | p99 dE76 | max dE76 | "
                 "PSNR dB | colours | ms |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- "
                 "| --- |\n";
    for (const Method& method : methods) {
      for (ClusteringSpace space : spaces) {
        const Metrics* m = find(method.name, perception::to_string(space), k);
        if (m == nullptr) continue;
        std::cout << "| " << method.name << " | " << perception::to_string(space) << " | "
                  << fmt(m->mse_lab) << " | " << fmt(m->mean_de2000, 2) << " | "
                  << fmt(m->p99_de2000, 2) << " | " << fmt(m->p99_de76, 1) << " | "
                  << fmt(m->max_de76) << " | " << fmt(m->psnr_rgb, 2) << " | " << m->colours
                  << " | " << fmt(m->ms, 2) << " |\n";
      }
    }
    std::cout << "\n";
  }
  auto cell = [&](const std::string& method, const std::string& space, int k, bool time) {
    const Metrics* m = find(method, space, k);
    if (m == nullptr) return std::string("-");
    return time ? fmt(m->ms, 2) : fmt(m->mse_lab);
  };
  std::cout << "## Table 1 layout: time per image (ms; the seed's seconds on a 1.8 GHz laptop in "
               "brackets)\n\n"
               "| method | complexity | space | 16 colours | 64 colours |\n| --- | --- | --- | --- "
               "| --- |\n";
  const struct {
    const char* method;
    const char* label;
    const char* complexity;
    const char* seed16;
    const char* seed64;
  } t1[] = {{"kmeans-15", "K-means (15 iterations)", "O(N k i)", "2.33", "7.64"},
            {"mdc+k-naive", "MDC+K (naive MDC)", "O(N k^2) + O(N k)", "1.21", "15.83"},
            {"sub-mdc+k-paper", "sub-MDC+K", "O(N k) + O(N k)", "0.29", "1.03"},
            {"mdc+k", "MDC+K (cached MDC)", "O(N k) + O(N k)", "-", "-"},
            {"sub-mdc+k", "sub-MDC+K, library default (colour cells of a 1-in-4 sample)",
             "O(N) + O(M k i), M cells", "-", "-"}};
  for (const auto& row : t1) {
    for (ClusteringSpace space : spaces) {
      const std::string sp = perception::to_string(space);
      std::cout << "| " << row.label << " | " << row.complexity << " | " << sp << " | "
                << cell(row.method, sp, 16, true) << " [" << row.seed16 << " s] | "
                << cell(row.method, sp, 64, true) << " [" << row.seed64 << " s] |\n";
    }
  }
  std::cout
      << "\n## Table 2 layout: Lab MSE, 16 colours (the seed's 20-image values in brackets)\n\n"
         "| method | clustering in RGB | clustering in CIELAB |\n| --- | --- | --- |\n";
  const struct {
    const char* method;
    const char* label;
    const char* seed_rgb;
    const char* seed_lab;
  } t2[] = {{"kmeans-1", "K-means, 1 iteration", "168.581", "115.223"},
            {"kmeans-2", "K-means, 2 iterations", "131.606", "90.499"},
            {"kmeans-2fb", "K-means, 2 iterations forward-backward", "110.640", "67.156"},
            {"kmeans-15", "K-means, 15 iterations", "95.913", "70.699"},
            {"kmeans-15fb", "K-means, 15 iterations forward-backward", "86.895", "60.762"},
            {"mdc+k", "MDC+K", "84.769", "62.345"},
            {"sub-mdc+k-paper", "sub-MDC+K", "87.626", "63.718"},
            {"sub-mdc+k", "sub-MDC+K, library default (colour cells of a 1-in-4 sample)", "-", "-"},
            {"mdc+k-fast", "MDC+K, library default (colour cells of a 1-in-4 sample)", "-", "-"},
            {"mdc", "MDC only (no K-means)", "-", "-"},
            {"quality", "quality mode (MDC + batch K-means)", "-", "-"},
            {"kmeans++", "OpenCV k-means++, 15 iterations", "-", "-"},
            {"median-cut", "median cut (Heckbert)", "-", "-"},
            {"wu", "Wu (box mapping)", "-", "-"},
            {"wu-nn", "Wu (nearest-colour mapping)", "-", "-"},
            {"liq-s1", "libimagequant speed 1", "-", "-"},
            {"liq-default", "libimagequant default speed (4)", "-", "-"},
            {"liq-s10", "libimagequant speed 10", "-", "-"}};
  for (const auto& row : t2) {
    if (find(row.method, "rgb", 16) == nullptr && find(row.method, "lab", 16) == nullptr) continue;
    std::cout << "| " << row.label << " | " << cell(row.method, "rgb", 16, false) << " ["
              << row.seed_rgb << "] | " << cell(row.method, "lab", 16, false) << " ["
              << row.seed_lab << "] |\n";
  }
  if (images.size() > 20) {
    std::cout << "\nTable 2 over the first 20 images only (RGB / CIELAB): ";
    for (const char* m : {"kmeans-1", "kmeans-2", "kmeans-2fb", "kmeans-15", "kmeans-15fb", "mdc+k",
                          "sub-mdc+k-paper"}) {
      auto r = results.find({m, "rgb", 16});
      auto l = results.find({m, "lab", 16});
      std::cout << m << " "
                << (r == results.end() ? std::string("-")
                                       : fmt(mean_metrics(r->second, 20).mse_lab))
                << " / "
                << (l == results.end() ? std::string("-")
                                       : fmt(mean_metrics(l->second, 20).mse_lab))
                << "; ";
    }
    std::cout << "\n";
  }

  nlohmann::json acceptance = nlohmann::json::object();
  const Metrics* sub16 = find("sub-mdc+k", "lab", 16);
  const Metrics* sub64 = find("sub-mdc+k", "lab", 64);
  const Metrics* q16 = find("quality", "lab", 16);
  const Metrics* liq = find("liq-default", "rgb", 16);
  const Metrics* wu = find("wu", "rgb", 16);
  std::cout << "\n## Acceptance figures (same run)\n\n";
  if (sub16 != nullptr) {
    std::cout << "- sub-MDC+K, CIELAB, k=16: Lab MSE " << fmt(sub16->mse_lab) << ", p99 dE00 "
              << fmt(sub16->p99_de2000, 2) << ", " << fmt(sub16->ms, 2) << " ms per image";
    acceptance["sub_mdc_lab_16"] = to_json(*sub16);
    if (liq != nullptr) {
      std::cout << "; libimagequant default is " << fmt(liq->ms / sub16->ms) << "x slower (p99 "
                << fmt(liq->p99_de2000, 2) << ")";
      acceptance["speedup_vs_libimagequant_default"] = liq->ms / sub16->ms;
    }
    if (wu != nullptr) {
      std::cout << "; time / Wu = " << fmt(sub16->ms / wu->ms, 2) << " (Wu p99 "
                << fmt(wu->p99_de2000, 2) << ")";
      acceptance["time_ratio_vs_wu"] = sub16->ms / wu->ms;
    }
    if (const Metrics* kpp = find("kmeans++", "lab", 16)) {
      std::cout << "; k-means++ (Lab) p99 " << fmt(kpp->p99_de2000, 2);
    }
    std::cout << "\n";
  }
  if (sub64 != nullptr) {
    std::cout << "- sub-MDC+K, CIELAB, k=64: " << fmt(sub64->ms, 2) << " ms per image\n";
    acceptance["sub_mdc_lab_64"] = to_json(*sub64);
  }
  if (q16 != nullptr) {
    std::cout << "- quality mode, CIELAB, k=16: Lab MSE " << fmt(q16->mse_lab) << ", p99 dE00 "
              << fmt(q16->p99_de2000, 2) << ", " << fmt(q16->ms, 2) << " ms per image\n";
    acceptance["quality_lab_16"] = to_json(*q16);
  }
  if (!args.json.empty()) {
    nlohmann::json summary = nlohmann::json::array();
    for (const auto& [key, v] : results) {
      nlohmann::json row = to_json(mean_metrics(v));
      row["method"] = key.method;
      row["space"] = key.space;
      row["k"] = key.k;
      if (v.size() > 20) row["first_20"] = to_json(mean_metrics(v, 20));
      summary.push_back(row);
    }
    const nlohmann::json out = {{"images", images},
                                {"protocol",
                                 "640x480 centre crop, portrait rotated; one thread; timed from "
                                 "the 8-bit BGR image to palette + labels (Lab conversion "
                                 "included for CIELAB methods)"},
                                {"lab_conversion_ms", lab_ms},
                                {"simd", perception::clustering_uses_simd()},
                                {"repeat", args.repeat},
                                {"summary", summary},
                                {"acceptance", acceptance},
                                {"per_image", per_image}};
    std::ofstream f(args.json);
    if (!f) throw std::runtime_error("--json: cannot write " + args.json);
    f << out.dump(1) << "\n";
  }
}

int run_eval_colour(const EvalColourArgs& args) {
  // One thread for every method and peer: OpenCV's parallel_for and libimagequant's OpenMP.
  ::setenv("OMP_NUM_THREADS", "1", 1);
  cv::setNumThreads(1);
  // Keep freed memory in the heap: otherwise every multi-megabyte buffer of every method comes back
  // from the kernel as fresh pages, and on this VM the page faults cost more than most of the
  // methods.
  ::mallopt(M_MMAP_THRESHOLD, 256 << 20);
  ::mallopt(M_TRIM_THRESHOLD, 512 << 20);
  std::vector<int> ks;
  for (const auto& s : split_list(args.ks)) {
    const int k = std::stoi(s);
    if (k < 2 || k > 256)
      throw std::invalid_argument("--k: values must be in 2..256 (got " + s + ")");
    ks.push_back(k);
  }
  std::vector<ClusteringSpace> spaces;
  for (const auto& s : split_list(args.spaces))
    spaces.push_back(perception::parse_clustering_space(s));
  std::vector<Method> methods = all_methods();
  if (args.methods != "all") {
    std::vector<Method> chosen;
    for (const auto& name : split_list(args.methods)) {
      auto it = std::find_if(methods.begin(), methods.end(),
                             [&](const Method& m) { return m.name == name; });
      if (it == methods.end()) {
        std::string known;
        for (const auto& m : methods)
          known += " " + m.name;
        throw std::invalid_argument("--methods: unknown method '" + name + "' (known:" + known +
                                    ")");
      }
      chosen.push_back(*it);
    }
    methods = chosen;
  }
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(args.images)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (args.limit > 0 && files.size() > static_cast<std::size_t>(args.limit))
    files.resize(static_cast<std::size_t>(args.limit));
  if (files.empty())
    throw std::invalid_argument("--images: no PNG or JPEG files in " + args.images);

  nlohmann::json per_image = nlohmann::json::array();
  std::map<Key, std::vector<Metrics>> results;
  std::vector<double> lab_conversion_ms;
  std::vector<std::string> used_images;
  for (const auto& file : files) {
    const cv::Mat img = prepare(cv::imread(file.string(), cv::IMREAD_COLOR), args.upscale);
    if (img.empty()) {
      std::cerr << "easel eval colour: skipping " << file.filename().string()
                << " (smaller than 640x480 or unreadable)\n";
      continue;
    }
    used_images.push_back(file.filename().string());
    const perception::ColourPoints lab =
        perception::make_clustering_input(img, cv::Mat(), ClusteringSpace::kLab).points;
    {
      std::vector<double> t;
      for (int r = 0; r < std::max(1, args.repeat); ++r) {
        const double t0 = thread_cpu_ms();
        const auto in = perception::make_clustering_input(img, cv::Mat(), ClusteringSpace::kLab);
        t.push_back(thread_cpu_ms() - t0);
      }
      lab_conversion_ms.push_back(median(t));
    }
    for (const Method& method : methods) {
      for (ClusteringSpace space : spaces) {
        if (method.rgb_only && space != ClusteringSpace::kRgb) continue;
        for (int k : ks) {
          std::vector<double> times;
          Output out;
          for (int r = 0; r < std::max(1, args.repeat); ++r) {
            const double t0 = thread_cpu_ms();
            out = method.run(img, k, space);
            times.push_back(thread_cpu_ms() - t0);
            if (times.back() > 300.0) break;  // slow methods: one run is precise enough
          }
          to_display_palette(out);
          Metrics m = measure(img, lab, out.q);
          m.ms = median(times);
          results[{method.name, perception::to_string(space), k}].push_back(m);
          per_image.push_back({{"image", used_images.back()},
                               {"method", method.name},
                               {"space", perception::to_string(space)},
                               {"k", k},
                               {"mse_lab", m.mse_lab},
                               {"mean_de2000", m.mean_de2000},
                               {"p99_de2000", m.p99_de2000},
                               {"p99_de76", m.p99_de76},
                               {"max_de76", m.max_de76},
                               {"psnr_rgb", m.psnr_rgb},
                               {"ms", m.ms},
                               {"colours", m.colours}});
        }
      }
    }
    std::cerr << "easel eval colour: " << used_images.back() << " done\n";
  }
  if (used_images.empty()) throw std::invalid_argument("--images: no usable image");
  report(results, per_image, used_images, median(lab_conversion_ms), args, methods, spaces, ks);
  return 0;
}

}  // namespace

void register_eval_colour(CLI::App& eval, int& exit_code) {
  auto args = std::make_shared<EvalColourArgs>();
  CLI::App* cmd = eval.add_subcommand("colour",
                                      "Colour reduction (MDC+K, sub-MDC+K, K-means) against Wu, "
                                      "median cut, k-means++ and libimagequant");
  cmd->add_option("--images", args->images, "Folder of PNG/JPEG images (centre-cropped to 640x480)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--k", args->ks, "Numbers of colours, comma-separated")->capture_default_str();
  cmd->add_option("--space", args->spaces, "Clustering spaces: rgb,lab")->capture_default_str();
  cmd->add_option("--methods", args->methods, "Methods and peers, comma-separated, or all")
      ->capture_default_str();
  cmd->add_option("--json", args->json, "Write per-image results and the summary here");
  cmd->add_option("--repeat", args->repeat, "Timed runs per method and image (median reported)")
      ->capture_default_str()
      ->check(CLI::Range(1, 50));
  cmd->add_flag("--upscale", args->upscale,
                "Enlarge images smaller than 640x480 (bicubic) instead of skipping them");
  cmd->add_option("--limit", args->limit, "Use only the first N images (0 = all)")
      ->check(non_negative_number());
  cmd->callback([args, &exit_code] {
    try {
      exit_code = run_eval_colour(*args);
    } catch (const std::exception& e) {
      std::cerr << "easel eval colour: " << e.what() << "\n";
      exit_code = 2;
    }
  });
}

}  // namespace easel::cli
