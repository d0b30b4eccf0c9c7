#pragma once
// Stereo composites with ground truth: a masked object (any image + mask) pasted into an
// empty-scene stereo pair as a fronto-parallel layer nearer than anything in the background.
// Produces the scene pair, the empty-scene pair (with independent sensor noise) and the
// ground-truth mask of the left view.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "easel/perception/disparity.hpp"

namespace easel::composite {

/// Ground-truth labels (the GrabCut convention): 0 background, 255 object, 128 mixed (left out of
/// scores).
constexpr unsigned char kTruthMixed = 128;

struct CompositeOptions {
  double min_scale = 0.35;  ///< object bounding box as a fraction of the largest size that fits
  double max_scale = 0.6;
  /// The object's disparity is the background's far-edge disparity (its 99.5th percentile) plus a
  /// gap drawn from [min_gap, max_gap] pixels.
  int min_gap = 4;
  int max_gap = 10;
  /// > 0: the background's far-edge disparity is given (e.g. known from its ground truth);
  /// otherwise it is measured with `matcher` (whose search range must cover the background).
  float background_max_disparity = 0.F;
  perception::DisparityOptions matcher = [] {
    perception::DisparityOptions o;
    o.num_disparities = 96;
    return o;
  }();
  /// Gaussian sensor noise (grey levels) added to each of the four images.
  double noise_sigma = 2.0;
  /// The scene's exposure differs from the empty scene's by a gain drawn from [1 − e, 1 + e] (a
  /// stress test for colour cues; 0 = same exposure).
  double exposure_change = 0.0;
};

struct StereoComposite {
  cv::Mat left, right;                        ///< scene with object, 8-bit BGR
  cv::Mat background_left, background_right;  ///< the empty scene (new noise), 8-bit BGR
  cv::Mat truth;                              ///< CV_8U 0 / 128 / 255 in the left view
  int object_disparity = 0;
  float background_max_disparity = 0.F;
  cv::Rect placement;  ///< the object's box in the left view
};

/// `object_mask`: CV_8U, 0 = not object, 255 = object, other values = partial (pasted
/// half-transparent, labelled mixed). Throws std::invalid_argument for bad inputs (named), an empty
/// mask, or a background too narrow for the object's disparity.
[[nodiscard]] StereoComposite make_stereo_composite(const cv::Mat& object_bgr,
                                                    const cv::Mat& object_mask,
                                                    const cv::Mat& background_left,
                                                    const cv::Mat& background_right,
                                                    const CompositeOptions& options, cv::RNG& rng);

/// A composite on disk: left.png right.png background_left.png background_right.png truth.png
/// meta.json.
void write_composite(const std::filesystem::path& folder, const StereoComposite& composite,
                     const nlohmann::json& provenance);
[[nodiscard]] StereoComposite read_composite(const std::filesystem::path& folder);

}  // namespace easel::composite
