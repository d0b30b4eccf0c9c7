#pragma once
// Colour reduction of the segmented object (paper Section III; ALGORITHMS.md §5): the robot picks
// the k colours it will paint with. The seed's method is sub-MDC+K in CIELAB: sub-optimal maximum
// distance clustering for the initial centres, then one online K-means pass, then a nearest-centre
// rendering.
//
//   ColourReductionOptions opts;            // sub-MDC+K, CIELAB, k = 16
//   opts.k = 8;
//   ColourReduction r = reduce_colours(view_bgr, mask, opts);
//   r.palette[r.labels.at<uchar>(y, x)]    // the colour of pixel (x, y), when inside the mask

#include <cstddef>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "easel/perception/colour_clustering.hpp"
#include "easel/perception/colour_space.hpp"

namespace easel::perception {

enum class ColourReductionMethod {
  kSubMdcKmeans,    ///< sub-MDC + online K-means (the seed's choice)
  kMdcKmeans,       ///< exact MDC (cached, O(N·k)) + online K-means
  kMdcKmeansNaive,  ///< exact MDC recomputed per scan (O(N·k²), the seed's Table 1 timing) +
                    ///< K-means
  kKmeans,          ///< plain online K-means from the first k distinct colours
  kQuality,         ///< MDC start, batch K-means with relocation moves: lower mean error, slower
};

enum class ClusteringSpace { kRgb, kLab };

struct ColourReductionOptions {
  ColourReductionMethod method = ColourReductionMethod::kSubMdcKmeans;
  ClusteringSpace space = ClusteringSpace::kLab;
  /// Number of colours, 1..256 (1..255 with a mask: label 255 marks pixels outside it).
  int k = 16;
  /// Online K-means passes after the initial centres (the seed: 1 for the MDC methods; plain
  /// K-means is run with 1, 2 or 15). At least 1 for kKmeans, at least 0 otherwise.
  int kmeans_passes = 1;
  /// Raster order for every pass, or alternate raster / reverse raster (the seed's
  /// forward/backward).
  PassOrder order = PassOrder::kForwardBackward;
  /// The quality mode's final batch K-means iterations over every pixel (after Lloyd and relocation
  /// moves on a 1-in-8 subsample).
  int quality_iterations = 3;
  /// The one-pass methods (sub-MDC+K, MDC+K, K-means) find their centres on every sample_step-th
  /// masked pixel in scan order (1..64); every pixel is still rendered with its nearest centre.
  /// 1 = every pixel: the paper's literal method (its Tables 1–2). The default 4 makes the
  /// clustering 4× cheaper; a regular sample keeps the raster order the online pass relies on.
  int sample_step = 4;
  /// The one-pass methods cluster colour cells instead of pixels (ALGORITHMS.md §5 reads the
  /// paper per pixel; docs/perception-colour.md has the measurements). The sample's pixels are
  /// binned into cells of the sRGB cube; a cell stands for its pixels (their mean colour, their
  /// number as weight) and the cells are met in the order the sample first meets them. Coarse to
  /// fine: the method's seeds and online passes run on 8×8×8-level cells, then batch refinement
  /// (below) on those and on 4×4×4-level cells, and every pixel takes the label of its 4-level
  /// cell. The clustering then costs a histogram plus passes over the distinct cells, and no
  /// pixel is converted to CIELAB. Colours inside one 4-level cell are one colour to the
  /// clustering; an image with fewer than 2k occupied 4-level cells (a few flat colours, a
  /// low-contrast ramp) is clustered per pixel instead, and the seeds and online passes move to
  /// the 4-level cells when there are fewer than 2k 8-level ones. false = per-pixel clustering
  /// (with sample_step 1 and both refinements 0: the paper's literal method). The quality mode
  /// and the naive MDC always run per pixel.
  bool colour_cells = true;
  /// With colour_cells: batch (Lloyd) iterations on the 8-level cells after the online passes
  /// (0..1000), stopping early once no centre moves by more than 0.05.
  int coarse_refine_iterations = 20;
  /// Batch (Lloyd) iterations after the online passes (0..1000) on the 4-level cells, or on the
  /// pixel sample without colour_cells: each makes every centre the (weighted) mean of the points
  /// it is nearest to, which the online pass only approximates (its early pixels were assigned to
  /// centres that later moved). 0 = the paper's literal method.
  int refine_iterations = 2;
  /// With colour_cells, a cell of n sampled pixels weighs n^refine_weight_exponent in the batch
  /// refinement (0..1; 1 = its pixel count, plain k-means). Below 1 large flat areas pull the
  /// centres less and rare colours keep theirs (libimagequant weighs its histogram the same way):
  /// at the default 0.75 the 99th-percentile error falls and the mean error rises a little.
  float refine_weight_exponent = 0.75F;
};

struct PaletteEntry {
  Lab lab;         ///< the colour in CIELAB (true scale)
  cv::Vec3b srgb;  ///< the same colour as 8-bit sRGB (R, G, B order), clipped to the gamut
  std::size_t pixel_count = 0;  ///< pixels (inside the mask) rendered with this colour
  double share = 0.0;           ///< pixel_count / pixels inside the mask
};

struct ColourReduction {
  /// Only colours that render at least one pixel, in the order the method found them.
  std::vector<PaletteEntry> palette;
  /// CV_8UC1: palette index per pixel, kOutsideMask outside the mask.
  cv::Mat labels;
  /// CV_8UC3 BGR: every pixel in the mask replaced by its palette colour; white (unpainted canvas)
  /// outside.
  cv::Mat reduced;
  static constexpr std::uint8_t kOutsideMask = 255;
};

/// Reduces the colours of `bgr` (CV_8UC3) inside `mask` (CV_8UC1, non-zero = object; empty cv::Mat
/// = whole image). Throws std::invalid_argument naming the input or option when k is out of range,
/// the mask has the wrong size or type, or selects no pixel.
[[nodiscard]] ColourReduction reduce_colours(const cv::Mat& bgr, const cv::Mat& mask,
                                             const ColourReductionOptions& options = {});

/// The masked pixels as clustering points in the chosen space (scan order), and the probe pixel MDC
/// starts from: the first masked pixel at or after the image centre in scan order.
struct ClusteringInput {
  ColourPoints points;
  std::size_t probe = 0;
};
[[nodiscard]] ClusteringInput make_clustering_input(const cv::Mat& bgr, const cv::Mat& mask,
                                                    ClusteringSpace space);

/// The method's centres in the clustering space from per-pixel points (no rendering; ignores
/// options.colour_cells).
[[nodiscard]] std::vector<ColourVec> cluster_colours(const ClusteringInput& input,
                                                     const ColourReductionOptions& options);

/// The centres (clustering space, in the order the method found them, unused ones included) and
/// the nearest-centre label of every masked pixel in scan order: reduce_colours() without its
/// rendering, which is what the evaluation times. Same errors as reduce_colours(), except that
/// k = 256 is allowed with a mask (there is no "outside" label here).
struct ColourClustering {
  std::vector<ColourVec> centres;
  std::vector<std::uint8_t> labels;
};
[[nodiscard]] ColourClustering cluster_and_label(const cv::Mat& bgr, const cv::Mat& mask,
                                                 const ColourReductionOptions& options = {});

/// Throws std::invalid_argument naming the option when `options` is out of range.
void validate(const ColourReductionOptions& options);

[[nodiscard]] std::string to_string(ColourReductionMethod method);
[[nodiscard]] std::string to_string(ClusteringSpace space);
/// Inverse of to_string ("sub-mdc+k", "mdc+k", "mdc+k-naive", "kmeans", "quality"; "rgb", "lab").
/// Throws std::invalid_argument listing the accepted names.
[[nodiscard]] ColourReductionMethod parse_colour_reduction_method(const std::string& name);
[[nodiscard]] ClusteringSpace parse_clustering_space(const std::string& name);

struct AutoColourCountOptions {
  /// The 99th-percentile CIEDE2000 error (over the masked pixels) must be below this.
  double target_p99_delta_e2000 = 10.0;
  int min_k = 1;
  int max_k = 64;
};

struct AutoColourCount {
  int k = 0;  ///< the chosen number of colours (max_k when no k met the target)
  bool met_target = false;
  double p99_delta_e2000 = 0.0;  ///< of the returned reduction
  ColourReduction reduction;
};

/// The smallest k in [min_k, max_k] whose reduction has p99 ΔE2000 < target (options.k is ignored).
/// The error is not monotone in k for one-pass methods, so the search is a doubling bracket
/// followed by a bisection that re-checks its answer; it may therefore miss a smaller k that
/// happens to pass.
[[nodiscard]] AutoColourCount reduce_colours_auto(const cv::Mat& bgr, const cv::Mat& mask,
                                                  const ColourReductionOptions& options,
                                                  const AutoColourCountOptions& auto_options = {});

/// Per-pixel CIEDE2000 between the original and the reduced image inside the mask, 99th percentile.
[[nodiscard]] double p99_delta_e2000(const cv::Mat& original_bgr, const cv::Mat& reduced_bgr,
                                     const cv::Mat& mask);

}  // namespace easel::perception
