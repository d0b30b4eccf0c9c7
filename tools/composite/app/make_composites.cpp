// easel_make_composites: writes N stereo composites with ground truth to a folder, one sub-folder
// each (left.png right.png background_left.png background_right.png truth.png meta.json). Objects
// are any image + mask; backgrounds are empty-scene stereo pairs. A fixed seed makes the set
// reproducible.
//
//   easel_make_composites --grabcut <dir with data_GT/ boundary_GT/>
//       --background tsukuba/im3.png,tsukuba/im4.png --background teddy/im2.png,teddy/im6.png
//       --count 24 --seed 7 --out composites/

#include <CLI/CLI.hpp>
#include <algorithm>
#include <iostream>
#include <numeric>
#include <opencv2/imgcodecs.hpp>

#include "easel/composite/stereo_composite.hpp"

namespace {

struct Source {
  std::string image, mask;
};

std::pair<std::string, std::string> split_pair(const std::string& text, const std::string& option) {
  const auto comma = text.find(',');
  if (comma == std::string::npos || comma == 0 || comma + 1 == text.size()) {
    throw std::invalid_argument(option + ": expected FIRST,SECOND (got \"" + text + "\")");
  }
  return {text.substr(0, comma), text.substr(comma + 1)};
}

std::vector<Source> grabcut_objects(const std::filesystem::path& dir) {
  std::vector<Source> out;
  if (!std::filesystem::is_directory(dir / "data_GT")) {
    throw std::invalid_argument("--grabcut: " + dir.string() + " has no data_GT/ folder");
  }
  for (const auto& entry : std::filesystem::directory_iterator(dir / "data_GT")) {
    const auto mask = dir / "boundary_GT" / (entry.path().stem().string() + ".bmp");
    if (std::filesystem::exists(mask)) out.push_back({entry.path().string(), mask.string()});
  }
  std::sort(out.begin(), out.end(),
            [](const Source& a, const Source& b) { return a.image < b.image; });
  return out;
}

cv::Mat read(const std::string& path, int flags) {
  cv::Mat m = cv::imread(path, flags);
  if (m.empty()) throw std::invalid_argument("cannot read the image " + path);
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Write stereo composites (object pasted in front of an empty-scene pair) with GT"};
  std::vector<std::string> objects, backgrounds;
  std::string grabcut, out;
  int count = 24;
  unsigned seed = 7;
  easel::composite::CompositeOptions options;
  app.add_option("--object", objects, "IMAGE,MASK (mask: 0 = not object, 255 = object)");
  app.add_option("--grabcut", grabcut,
                 "GrabCut-style folder: data_GT/<name>.* + boundary_GT/<name>.bmp");
  app.add_option("--background", backgrounds, "LEFT,RIGHT of an empty-scene rectified pair")
      ->required();
  app.add_option("--count", count, "Number of composites")->check(CLI::Range(1, 10000));
  app.add_option("--seed", seed, "Random seed");
  app.add_option("--noise", options.noise_sigma, "Sensor noise sigma (grey levels)")
      ->check(CLI::Range(0.0, 50.0));
  app.add_option("--exposure-change", options.exposure_change,
                 "Scene gain relative to the empty scene drawn from [1-e, 1+e]")
      ->check(CLI::Range(0.0, 0.9));
  app.add_option(
      "--background-search", options.matcher.num_disparities,
      "Disparity search range used to measure the background's far edge (multiple of 16)");
  app.add_option("--out", out, "Output folder")->required();
  CLI11_PARSE(app, argc, argv);
  try {
    std::vector<Source> sources;
    for (const auto& o : objects) {
      const auto [image, mask] = split_pair(o, "--object");
      sources.push_back({image, mask});
    }
    if (!grabcut.empty()) {
      const auto more = grabcut_objects(grabcut);
      sources.insert(sources.end(), more.begin(), more.end());
    }
    if (sources.empty()) throw std::invalid_argument("no objects: give --object or --grabcut");
    struct Background {
      std::string left_path, right_path;
      cv::Mat left, right;
      float far_edge = 0.F;
    };
    std::vector<Background> pairs;
    for (const auto& b : backgrounds) {
      auto [l, r] = split_pair(b, "--background");
      float far_edge = 0.F;
      if (const auto comma = r.find(','); comma != std::string::npos) {
        try {
          far_edge = std::stof(r.substr(comma + 1));
        } catch (const std::exception&) {
          throw std::invalid_argument("--background: the third field must be a disparity (got \"" +
                                      r.substr(comma + 1) + "\")");
        }
        if (!(far_edge > 0.F))
          throw std::invalid_argument("--background: the disparity must be > 0");
        r = r.substr(0, comma);
      }
      pairs.push_back({l, r, read(l, cv::IMREAD_COLOR), read(r, cv::IMREAD_COLOR), far_edge});
    }
    cv::RNG rng(seed);
    std::vector<int> order(sources.size());
    std::iota(order.begin(), order.end(), 0);
    for (std::size_t i = order.size(); i > 1; --i) {
      std::swap(order[i - 1], order[static_cast<std::size_t>(rng.uniform(0, static_cast<int>(i)))]);
    }
    for (int i = 0; i < count; ++i) {
      const Source& s =
          sources[static_cast<std::size_t>(order[static_cast<std::size_t>(i) % order.size()])];
      Background& b = pairs[static_cast<std::size_t>(i) % pairs.size()];
      auto o = options;
      o.background_max_disparity = b.far_edge;  // measured once per background, then reused
      const auto c = easel::composite::make_stereo_composite(read(s.image, cv::IMREAD_COLOR),
                                                             read(s.mask, cv::IMREAD_GRAYSCALE),
                                                             b.left, b.right, o, rng);
      b.far_edge = c.background_max_disparity;
      char name[32];
      std::snprintf(name, sizeof name, "composite_%03d", i);
      easel::composite::write_composite(
          std::filesystem::path(out) / name, c,
          {{"object_image", std::filesystem::path(s.image).filename().string()},
           {"object_mask", std::filesystem::path(s.mask).filename().string()},
           {"background_left", b.left_path},
           {"background_right", b.right_path},
           {"seed", seed},
           {"index", i},
           {"noise_sigma", o.noise_sigma},
           {"exposure_change", o.exposure_change}});
      std::cout << name << ": " << std::filesystem::path(s.image).filename().string() << " on "
                << b.left_path << ", object disparity " << c.object_disparity
                << " (background far edge " << c.background_max_disparity << ")\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "easel_make_composites: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
