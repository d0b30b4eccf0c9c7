#pragma once
// A Gaussian mixture over colours with full covariances, as GrabCut's colour models (Rother,
// Kolmogorov and Blake 2004; OpenCV's grabcut.cpp): started by k-means, then each refit assigns
// every sample to its most likely component and re-estimates the components from their samples.
// Broad where histograms are sharp: a colour the object shares with a little of its surroundings
// stays near neutral instead of being claimed by the side that has more of it.

#include <opencv2/core.hpp>
#include <vector>

#include "easel/perception/colour_clustering.hpp"

namespace easel::perception::detail {

class ColourGmm {
 public:
  static constexpr int kMaxComponents = 16;
  /// `components` in [1, kMaxComponents]; `variance_floor` is added to every covariance's diagonal
  /// (squared colour units), so that a flat region's component is not a spike no other colour can
  /// reach.
  ColourGmm(int components, double variance_floor);

  /// k-means on `points` (max-distance start, Lloyd refinement: colour_clustering.hpp), then one
  /// fit. Fewer distinct colours than components leave the extra components empty.
  void initialise(const ColourPoints& points);
  /// GrabCut's iteration: each point to its most likely component, then the fit.
  void refit(const ColourPoints& points);

  /// −log of the mixture's density at `colour` (its constant (2π)^{3/2} left out, as GrabCut's).
  [[nodiscard]] double neg_log_density(const cv::Vec3f& colour) const;

 private:
  struct Component {
    float log_weight = 0;  ///< log(weight) − ½ log det Σ
    cv::Vec3f mean;
    float a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0;  ///< Σ⁻¹'s upper triangle
  };
  void fit(const ColourPoints& points, const std::vector<std::uint8_t>& labels);
  [[nodiscard]] static float log_term(const Component& c, const cv::Vec3f& colour);

  int components_;
  double variance_floor_;
  std::vector<Component> fitted_;  ///< only the components that have samples
};

}  // namespace easel::perception::detail
