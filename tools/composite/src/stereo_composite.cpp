#include "easel/composite/stereo_composite.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace easel::composite {
namespace {

void require_bgr(const cv::Mat& m, const std::string& name) {
  if (m.empty() || m.type() != CV_8UC3) {
    throw std::invalid_argument(name + ": expected a non-empty 8-bit BGR image");
  }
}

float far_edge(const perception::DisparityMap& map) {
  std::vector<float> v;
  for (int y = 0; y < map.disparity.rows; ++y) {
    for (int x = 0; x < map.disparity.cols; ++x) {
      if (map.valid.at<unsigned char>(y, x) != 0) v.push_back(map.disparity.at<float>(y, x));
    }
  }
  if (v.empty()) {
    throw std::invalid_argument("background: no valid disparity to place the object in front of");
  }
  const auto k = static_cast<std::size_t>(0.995 * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

cv::Mat with_noise(const cv::Mat& bgr, double sigma, cv::RNG& rng) {
  if (sigma <= 0.0) return bgr.clone();
  cv::Mat noise(bgr.size(), CV_32FC3);
  rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(sigma));
  cv::Mat f;
  bgr.convertTo(f, CV_32FC3);
  f += noise;
  cv::Mat out;
  f.convertTo(out, CV_8UC3);
  return out;
}

// Pastes `object` with per-pixel opacity `alpha` (CV_32F, 0..1) into `image` with its top-left at
// `at`.
void paste(cv::Mat& image, const cv::Mat& object, const cv::Mat& alpha, cv::Point at) {
  for (int y = 0; y < object.rows; ++y) {
    for (int x = 0; x < object.cols; ++x) {
      const float a = alpha.at<float>(y, x);
      if (a <= 0.F) continue;
      auto& dst = image.at<cv::Vec3b>(y + at.y, x + at.x);
      const auto& src = object.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) {
        dst[c] = cv::saturate_cast<unsigned char>(a * src[c] + (1.F - a) * dst[c]);
      }
    }
  }
}

}  // namespace

StereoComposite make_stereo_composite(const cv::Mat& object_bgr, const cv::Mat& object_mask,
                                      const cv::Mat& background_left,
                                      const cv::Mat& background_right,
                                      const CompositeOptions& options, cv::RNG& rng) {
  require_bgr(object_bgr, "object");
  require_bgr(background_left, "background_left");
  require_bgr(background_right, "background_right");
  if (object_mask.type() != CV_8UC1 || object_mask.size() != object_bgr.size()) {
    throw std::invalid_argument(
        "object_mask: expected an 8-bit one-channel mask of the object's size");
  }
  if (background_right.size() != background_left.size()) {
    throw std::invalid_argument("background_right: size differs from background_left's");
  }
  if (!(options.min_scale > 0.0 && options.max_scale >= options.min_scale &&
        options.max_scale <= 1.0)) {
    throw std::invalid_argument("scale: need 0 < min_scale <= max_scale <= 1");
  }
  if (!(options.exposure_change >= 0.0 && options.exposure_change < 1.0)) {
    throw std::invalid_argument("exposure_change: must be in [0, 1)");
  }
  if (options.min_gap < 1 || options.max_gap < options.min_gap) {
    throw std::invalid_argument("gap: need 1 <= min_gap <= max_gap");
  }
  const cv::Rect box = cv::boundingRect(object_mask > 0);
  if (box.area() == 0) throw std::invalid_argument("object_mask: has no object pixel");

  StereoComposite c;
  c.background_max_disparity = options.background_max_disparity > 0.F
                                   ? options.background_max_disparity
                                   : far_edge(perception::compute_disparity(
                                         background_left, background_right, options.matcher));
  c.object_disparity = static_cast<int>(std::ceil(c.background_max_disparity)) +
                       rng.uniform(options.min_gap, options.max_gap + 1);

  const cv::Size bg = background_left.size();
  const int usable_width = bg.width - c.object_disparity;
  if (usable_width < bg.width / 3) {
    throw std::invalid_argument("background_left: " + std::to_string(bg.width) +
                                " pixels wide leaves too little room for an object at disparity " +
                                std::to_string(c.object_disparity));
  }
  const double fit = std::min(static_cast<double>(usable_width) / box.width,
                              static_cast<double>(bg.height) / box.height);
  const double scale = fit * rng.uniform(options.min_scale, options.max_scale);
  const cv::Size size(std::max(8, static_cast<int>(box.width * scale)),
                      std::max(8, static_cast<int>(box.height * scale)));
  cv::Mat object, alpha;
  cv::resize(object_bgr(box), object, size, 0, 0, cv::INTER_AREA);
  cv::Mat alpha_full;
  // Partial labels (GrabCut's 128 band) are pasted half transparent.
  object_mask(box).convertTo(alpha_full, CV_32F, 1.0 / 255.0);
  cv::resize(alpha_full, alpha, size, 0, 0, cv::INTER_AREA);

  const int x = rng.uniform(c.object_disparity, bg.width - size.width + 1);
  const int y = rng.uniform(0, bg.height - size.height + 1);
  c.placement = {x, y, size.width, size.height};

  c.left = background_left.clone();
  c.right = background_right.clone();
  paste(c.left, object, alpha, {x, y});
  paste(c.right, object, alpha, {x - c.object_disparity, y});
  if (options.exposure_change > 0.0) {
    const double gain = rng.uniform(1.0 - options.exposure_change, 1.0 + options.exposure_change);
    c.left.convertTo(c.left, CV_8UC3, gain);
    c.right.convertTo(c.right, CV_8UC3, gain);
  }
  c.left = with_noise(c.left, options.noise_sigma, rng);
  c.right = with_noise(c.right, options.noise_sigma, rng);
  c.background_left = with_noise(background_left, options.noise_sigma, rng);
  c.background_right = with_noise(background_right, options.noise_sigma, rng);

  c.truth = cv::Mat::zeros(bg, CV_8U);
  cv::Mat truth_box = c.truth(c.placement);
  for (int yy = 0; yy < size.height; ++yy) {
    for (int xx = 0; xx < size.width; ++xx) {
      const float a = alpha.at<float>(yy, xx);
      truth_box.at<unsigned char>(yy, xx) = a >= 0.95F ? 255 : (a <= 0.05F ? 0 : kTruthMixed);
    }
  }
  return c;
}

void write_composite(const std::filesystem::path& folder, const StereoComposite& c,
                     const nlohmann::json& provenance) {
  std::filesystem::create_directories(folder);
  auto save = [&](const std::string& name, const cv::Mat& m) {
    if (!cv::imwrite((folder / name).string(), m)) {
      throw std::runtime_error("cannot write " + (folder / name).string());
    }
  };
  save("left.png", c.left);
  save("right.png", c.right);
  save("background_left.png", c.background_left);
  save("background_right.png", c.background_right);
  save("truth.png", c.truth);
  nlohmann::json meta = provenance;
  meta["object_disparity"] = c.object_disparity;
  meta["background_max_disparity"] = c.background_max_disparity;
  meta["placement"] = {c.placement.x, c.placement.y, c.placement.width, c.placement.height};
  std::ofstream(folder / "meta.json") << meta.dump(2) << "\n";
}

StereoComposite read_composite(const std::filesystem::path& folder) {
  auto load = [&](const std::string& name, int flags) {
    cv::Mat m = cv::imread((folder / name).string(), flags);
    if (m.empty())
      throw std::invalid_argument("composite: cannot read " + (folder / name).string());
    return m;
  };
  StereoComposite c;
  c.left = load("left.png", cv::IMREAD_COLOR);
  c.right = load("right.png", cv::IMREAD_COLOR);
  c.background_left = load("background_left.png", cv::IMREAD_COLOR);
  c.background_right = load("background_right.png", cv::IMREAD_COLOR);
  c.truth = load("truth.png", cv::IMREAD_GRAYSCALE);
  std::ifstream in(folder / "meta.json");
  if (!in) throw std::invalid_argument("composite: cannot read " + (folder / "meta.json").string());
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(in);
    c.object_disparity = meta.at("object_disparity").get<int>();
    c.background_max_disparity = meta.at("background_max_disparity").get<float>();
    const auto p = meta.at("placement");
    c.placement = {p.at(0).get<int>(), p.at(1).get<int>(), p.at(2).get<int>(), p.at(3).get<int>()};
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument("composite: " + (folder / "meta.json").string() + ": " + e.what());
  }
  return c;
}

}  // namespace easel::composite
