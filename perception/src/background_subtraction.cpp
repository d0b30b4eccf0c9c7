#include "easel/perception/background_subtraction.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "colour/lab_conversion.hpp"
#include "image_checks.hpp"
#include "mask_cleanup.hpp"

namespace easel::perception {
namespace {

float percentile_of_valid(const cv::Mat& values, const cv::Mat& valid, double q) {
  std::vector<float> v;
  v.reserve(static_cast<std::size_t>(cv::countNonZero(valid)));
  for (int y = 0; y < values.rows; ++y) {
    const float* d = values.ptr<float>(y);
    const unsigned char* m = valid.ptr<unsigned char>(y);
    for (int x = 0; x < values.cols; ++x) {
      if (m[x] != 0) v.push_back(d[x]);
    }
  }
  if (v.empty()) return DisparityMap::kInvalidDisparity;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// ΔE76 per pixel, both images converted a row at a time (colour/lab_conversion.hpp).
cv::Mat delta_e76(const cv::Mat& scene_bgr, const cv::Mat& background_bgr) {
  const auto cols = static_cast<std::size_t>(scene_bgr.cols);
  std::vector<float> planes(6 * cols);
  float* const l1 = planes.data();
  float* const a1 = l1 + cols;
  float* const b1 = a1 + cols;
  float* const l2 = b1 + cols;
  float* const a2 = l2 + cols;
  float* const b2 = a2 + cols;
  cv::Mat delta(scene_bgr.size(), CV_32F);
  for (int y = 0; y < scene_bgr.rows; ++y) {
    detail::bgr_to_lab_planes(scene_bgr.ptr<cv::Vec3b>(y), cols, l1, a1, b1);
    detail::bgr_to_lab_planes(background_bgr.ptr<cv::Vec3b>(y), cols, l2, a2, b2);
    auto* d = delta.ptr<float>(y);
    for (std::size_t x = 0; x < cols; ++x) {
      const float dl = l1[x] - l2[x];
      const float da = a1[x] - a2[x];
      const float db = b1[x] - b2[x];
      d[x] = std::sqrt(dl * dl + da * da + db * db);
    }
  }
  return delta;
}

}  // namespace

cv::Mat colour_change(const cv::Mat& scene_bgr, const cv::Mat& background_bgr) {
  detail::require_stereo_pair(scene_bgr, background_bgr, "scene_bgr", "background_bgr");
  if (scene_bgr.channels() != 3) {
    throw std::invalid_argument("scene_bgr: needs 3 channels (BGR), has " +
                                std::to_string(scene_bgr.channels()));
  }
  return delta_e76(scene_bgr, background_bgr);
}

BackgroundModel build_background_model(const std::vector<DisparityMap>& frames) {
  if (frames.empty()) {
    throw std::invalid_argument("background: the set of empty-scene disparities is empty");
  }
  const cv::Size size = frames.front().disparity.size();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].empty()) {
      throw std::invalid_argument("background[" + std::to_string(i) + "]: disparity is empty");
    }
    if (frames[i].disparity.size() != size) {
      throw std::invalid_argument("background[" + std::to_string(i) + "]: size " +
                                  detail::size_text(frames[i].disparity.size()) +
                                  " differs from background[0]'s " + detail::size_text(size));
    }
  }
  BackgroundModel model;
  model.frames = static_cast<int>(frames.size());
  if (frames.size() ==
      1) {  // the common case (one empty-scene pair): the median is the frame itself
    model.disparity = frames.front().disparity.clone();
    frames.front().valid.convertTo(model.validity, CV_32F, 1.0 / 255.0);
    model.disparity.setTo(DisparityMap::kInvalidDisparity, frames.front().valid == 0);
    return model;
  }
  model.disparity.create(size, CV_32F);
  model.validity.create(size, CV_32F);
  std::vector<float> samples;
  samples.reserve(frames.size());
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      samples.clear();
      for (const auto& f : frames) {
        if (f.valid.at<unsigned char>(y, x) != 0) samples.push_back(f.disparity.at<float>(y, x));
      }
      model.validity.at<float>(y, x) =
          static_cast<float>(samples.size()) / static_cast<float>(frames.size());
      if (samples.empty()) {
        model.disparity.at<float>(y, x) = DisparityMap::kInvalidDisparity;
        continue;
      }
      const auto mid = samples.begin() + static_cast<std::ptrdiff_t>(samples.size() / 2);
      std::nth_element(samples.begin(), mid, samples.end());
      model.disparity.at<float>(y, x) = *mid;
    }
  }
  return model;
}

DisparityGate disparity_gate_from_depth(const cv::Mat& Q, double z_min, double z_max) {
  if (Q.rows != 4 || Q.cols != 4) throw std::invalid_argument("Q: expected a 4x4 matrix");
  if (!(z_min > 0.0) || !(z_max > z_min)) {
    throw std::invalid_argument("workspace depth: need 0 < z_min < z_max (got " +
                                std::to_string(z_min) + ", " + std::to_string(z_max) + ")");
  }
  cv::Mat q;
  Q.convertTo(q, CV_64F);
  // stereoRectify's Q gives W = Q32·d + Q33 and Z = f / W, so d = (f / Z - Q33) / Q32.
  const double f = q.at<double>(2, 3);
  const double inv_tx = q.at<double>(3, 2);
  const double offset = q.at<double>(3, 3);
  if (f == 0.0 || inv_tx == 0.0) throw std::invalid_argument("Q: focal length or baseline is zero");
  auto disparity_at = [&](double z) { return static_cast<float>((f / z - offset) / inv_tx); };
  float a = disparity_at(z_max);
  float b = disparity_at(z_min);
  if (a > b) std::swap(a, b);
  return {a, b};
}

void validate(const BackgroundSubtractionOptions& o) {
  auto fail = [](const std::string& field, const std::string& what) {
    throw std::invalid_argument("background option '" + field + "' must be " + what);
  };
  if (!(o.margin >= 0.F)) fail("margin", ">= 0");
  if (!(o.min_background_validity >= 0.0 && o.min_background_validity <= 1.0)) {
    fail("min_background_validity", "in [0, 1]");
  }
  if (o.unseen_gate && !(o.unseen_gate->max_disparity > o.unseen_gate->min_disparity)) {
    fail("unseen_gate", "a range with max_disparity > min_disparity");
  }
  if (!(o.min_delta_e > 0.0)) fail("min_delta_e", "> 0");
  if (!(o.veto_delta_e >= 0.0)) fail("veto_delta_e", ">= 0");
  if (o.open_iterations < 0 || o.open_iterations > 50) fail("open_iterations", "in [0, 50]");
  if (o.close_iterations < 0 || o.close_iterations > 50) fail("close_iterations", "in [0, 50]");
  if (!(o.min_component_fraction >= 0.0 && o.min_component_fraction < 1.0)) {
    fail("min_component_fraction", "in [0, 1)");
  }
}

double BackgroundSubtractionResult::foreground_fraction() const {
  return mask.empty()
             ? 0.0
             : static_cast<double>(cv::countNonZero(mask)) / static_cast<double>(mask.total());
}

BackgroundSubtractionResult subtract_background(const DisparityMap& scene,
                                                const BackgroundModel& background,
                                                const cv::Mat& scene_bgr,
                                                const cv::Mat& background_bgr,
                                                const BackgroundSubtractionOptions& options) {
  validate(options);
  if (scene.empty()) throw std::invalid_argument("scene disparity: map is empty");
  if (background.disparity.empty() || background.validity.empty()) {
    throw std::invalid_argument("background: model is empty (no empty-scene disparity)");
  }
  const cv::Size size = scene.disparity.size();
  if (background.disparity.size() != size) {
    throw std::invalid_argument("background: size " +
                                detail::size_text(background.disparity.size()) +
                                " differs from the scene disparity's " + detail::size_text(size));
  }
  if (cv::countNonZero(scene.valid) == 0) {
    throw std::invalid_argument(
        "scene disparity: invalid everywhere (textureless or unrectified images, or "
        "num_disparities "
        "too small for the scene); there is nothing to compare with the background");
  }
  const bool uses_colour = options.colour_cue || options.colour_veto;
  if (uses_colour) {
    detail::require_stereo_pair(scene_bgr, background_bgr, "scene image", "background image");
    if (scene_bgr.channels() != 3 || scene_bgr.size() != size) {
      throw std::invalid_argument("scene image: the colour cue and veto need a BGR image of size " +
                                  detail::size_text(size));
    }
  }

  const cv::Mat seen = background.validity >= options.min_background_validity;
  BackgroundSubtractionResult result;
  if (options.unseen_gate) {
    result.gate_used = *options.unseen_gate;
  } else {
    const cv::Mat background_valid = background.validity > 0.F;
    const float far_edge = percentile_of_valid(background.disparity, background_valid, 0.99);
    if (far_edge == DisparityMap::kInvalidDisparity) {
      throw std::invalid_argument(
          "background: the empty-scene disparity is invalid everywhere; give a workspace depth "
          "gate "
          "(unseen_gate) or a textured background");
    }
    result.gate_used = {far_edge + options.margin, 1e9F};
  }

  const cv::Mat nearer =
      scene.valid & seen & ((scene.disparity - background.disparity) > options.margin);
  {
    cv::Mat gap;
    cv::absdiff(scene.disparity, background.disparity, gap);
    result.background_depth = scene.valid & seen & (gap <= options.margin);
  }
  const cv::Mat gated = scene.valid & ~seen & (scene.disparity >= result.gate_used.min_disparity) &
                        (scene.disparity <= result.gate_used.max_disparity);
  cv::Mat evidence = nearer | gated;
  result.foreground_depth = evidence.clone();
  cv::Mat delta_e;
  if (uses_colour) delta_e = delta_e76(scene_bgr, background_bgr);
  if (options.colour_veto) {
    const cv::Mat unchanged = evidence & (delta_e < options.veto_delta_e);
    result.pixels_vetoed = cv::countNonZero(unchanged);
    evidence &= ~unchanged;
  }
  result.pixels_nearer = cv::countNonZero(nearer & evidence);
  result.pixels_gated = cv::countNonZero(gated & evidence);
  if (options.colour_cue) {
    const cv::Mat changed = ~scene.valid & (delta_e > options.min_delta_e);
    result.pixels_colour = cv::countNonZero(changed);
    evidence |= changed;
  }

  detail::open_and_close(evidence, options.open_iterations, options.close_iterations);
  const auto components = detail::label_components(evidence);
  const double min_area = options.min_component_fraction * static_cast<double>(evidence.total());
  std::vector<char> keep(static_cast<std::size_t>(components.count()), 0);
  for (int i = 1; i < components.count(); ++i) {
    if (components.areas[static_cast<std::size_t>(i)] >= min_area) {
      keep[static_cast<std::size_t>(i)] = 1;
      ++result.components_kept;
    }
  }
  if (result.components_kept == 0) {
    throw NoForegroundError(
        "background subtraction found no object: " + std::to_string(cv::countNonZero(evidence)) +
        " pixels were nearer than the background by more than " + std::to_string(options.margin) +
        " px, none in a component of at least " + std::to_string(static_cast<int>(min_area)) +
        " pixels (min_component_fraction)");
  }
  result.mask = detail::mask_of(components, keep);
  if (options.fill_holes) detail::fill_enclosed_holes(result.mask);
  return result;
}

}  // namespace easel::perception
