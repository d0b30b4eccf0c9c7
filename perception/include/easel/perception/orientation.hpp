#pragma once
// Orientation field of an object for stroke planning (the seed's Section IV-A, ALGORITHMS.md §6.3).
//
// Only the gradient of the foreground/background boundary is used: image texture gradients are too
// noisy to guide a brush. Each boundary pixel q contributes its gradient orientation θ_q with
// weight w_q = ‖∇‖ (eq. 4). Orientation is axial (θ and θ + π are the same stroke direction), so
// contributions are averaged as doubled-angle vectors w_q (cos 2θ_q, sin 2θ_q); averaging raw
// angles would let the two sides of a thin part cancel into a wrong direction.
//
// The windowed field interpolates with a compactly supported linear ("tent") RBF φ(d) = max(0, 1 −
// d/R) of fixed radius R₀, evaluated only where a brush is. Where the window holds no boundary data
// it grows (R ← γ·R) until it does, so the interior takes the orientation of the nearest boundary
// instead of being bent by the whole image, as a global RBF would. The global variant is kept for
// comparison.

#include <opencv2/core.hpp>
#include <vector>

namespace easel::perception {

/// One boundary pixel and its contribution to the field.
struct BoundarySample {
  cv::Point2f position;
  float weight = 0.F;  ///< gradient magnitude of the smoothed mask (mask scaled to [0, 1])
  cv::Vec2f doubled;   ///< weight · (cos 2θ, sin 2θ), θ = gradient angle
};

struct BoundarySampleOptions {
  double smoothing_sigma_px = 1.5;  ///< Gaussian blur of the mask before Sobel (σ_o)
};

/// Boundary pixels (N4 morphological gradient of the mask, nonzero = foreground) with their
/// gradients. Throws std::invalid_argument when the mask is empty or not 8-bit single-channel.
[[nodiscard]] std::vector<BoundarySample> boundary_samples(
    const cv::Mat& mask, const BoundarySampleOptions& options = {});

/// The field's answer at one point.
struct OrientationSample {
  double gradient_angle = 0.0;    ///< θ in (−π/2, π/2], the axial gradient orientation
  cv::Point2d tangent{1.0, 0.0};  ///< stroke direction along the boundary: (−sin θ, cos θ)
  double confidence = 0.0;  ///< ‖Σφu‖ / Σφw in [0, 1]; low where orientations disagree
  double window_radius_px = 0.0;  ///< radius of the window that found data (windowed field)
  bool valid = false;             ///< false when no boundary data was found at all
};

/// What the stroke planner needs: an orientation at a brush position.
class OrientationField {
 public:
  virtual ~OrientationField() = default;
  [[nodiscard]] virtual OrientationSample at(cv::Point2d point_px) const = 0;
};

struct WindowedOrientationOptions {
  BoundarySampleOptions samples;
  double window_radius_px = 16.0;     ///< R₀; 2–3 × the brush radius is a good start
  double window_growth = 2.0;         ///< γ_R, > 1
  double max_window_radius_px = 0.0;  ///< cap on the grown window; 0 = the image diagonal
  double min_weight = 1e-6;           ///< ε_w: below this Σφw the window is "empty" and grows
};

/// Throws std::invalid_argument naming the field.
void validate(const WindowedOrientationOptions& options);

class WindowedOrientationField final : public OrientationField {
 public:
  /// Throws std::invalid_argument for an empty or non-8-bit mask, a mask with no boundary, or bad
  /// options.
  explicit WindowedOrientationField(const cv::Mat& mask,
                                    const WindowedOrientationOptions& options = {});

  [[nodiscard]] OrientationSample at(cv::Point2d point_px) const override;
  [[nodiscard]] const std::vector<BoundarySample>& samples() const { return samples_; }
  [[nodiscard]] cv::Size image_size() const { return size_; }

 private:
  // Samples bucketed in square cells of side R₀, so a window visits only nearby cells. Windows that
  // have grown to many cells use each cell's aggregate (summed contributions at their weighted
  // centroid): far data only needs to be roughly located, and the grown window is what makes
  // interior queries costly.
  struct Cell {
    int first = 0;  // index range in samples_ (sorted by cell)
    int count = 0;
    cv::Point2d centroid;
    cv::Vec2d doubled_sum;
    double weight_sum = 0.0;
  };
  void accumulate(cv::Point2d p, double radius, cv::Vec2d& s, double& w) const;

  WindowedOrientationOptions options_;
  cv::Size size_;
  std::vector<BoundarySample> samples_;
  double cell_px_ = 0.0;
  int cells_x_ = 0;
  int cells_y_ = 0;
  std::vector<Cell> cells_;
  double max_radius_ = 0.0;
};

struct GlobalRbfOrientationOptions {
  BoundarySampleOptions samples;
  int max_centres =
      1000;  ///< every s-th boundary sample is a centre so that at most this many remain
};

/// Exact global interpolation (Hays & Essa style) of the doubled-angle vectors with the
/// polyharmonic kernel φ(r) = r plus a linear polynomial. Solved once, O(M³); every point depends
/// on every centre.
class GlobalRbfOrientationField final : public OrientationField {
 public:
  explicit GlobalRbfOrientationField(const cv::Mat& mask,
                                     const GlobalRbfOrientationOptions& options = {});
  [[nodiscard]] OrientationSample at(cv::Point2d point_px) const override;
  [[nodiscard]] int centre_count() const { return static_cast<int>(centres_.size()); }

 private:
  std::vector<cv::Point2d> centres_;
  std::vector<cv::Vec2d> lambda_;  // RBF coefficients for (u_x, u_y)
  cv::Vec2d poly_[3];              // constant, x, y terms
};

/// Fig. 10 rendering: θ of the field, (−π/2, π/2] scaled to 0..255 (8-bit, one channel). A picture
/// for people: the field is evaluated every `step` pixels (and on the last row and column) and the
/// doubled-angle vectors (cos 2θ, sin 2θ) interpolated bilinearly between, so opposite directions
/// blend as the same axis; a pixel whose nearest grid sample has no data stays 0. `step` 1
/// evaluates every pixel (the planner's values exactly); the default costs 1/16 of that.
[[nodiscard]] cv::Mat render_orientation(const OrientationField& field, cv::Size size,
                                         int step = 4);

/// Fig. 10a: θ at the boundary pixels only (same scaling), 0 elsewhere.
[[nodiscard]] cv::Mat render_boundary_orientation(const std::vector<BoundarySample>& samples,
                                                  cv::Size size);

/// Angle between two axial directions (lines), in [0, π/2].
[[nodiscard]] double axial_angle_difference(double a, double b);

}  // namespace easel::perception
