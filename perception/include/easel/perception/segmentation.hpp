#pragma once
// CIFS: Comprehensive Iterative Foreground Segmentation (paper §II.B; reconstruction in
// docs/perception-cifs.md).
//
// From a trimap (sure background / unknown / sure foreground) the unknown pixels are labelled by an
// iterative region growing in which, in every iteration, *local* colour similarity (a pixel against
// its already-labelled neighbours) is tried before *global* similarity (a pixel against the whole
// foreground and background colour models), and edge strength gates every step. Why a pixel was or
// was not grown is kept per pixel as its state; the states decide where separate cuts are made
// (multi-cut mode) and which pixels are matted (matting mode).

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "easel/perception/trimap_labels.hpp"

namespace easel::perception {

/// How matting mode finds its band (SegmentationOptions::matting_band).
enum class MattingBand { mixing, stop_states };

enum class SegmentationMode {
  normal,     ///< one cut: the foreground connected to the sure foreground, small holes filled
  multi_cut,  ///< also edge-enclosed leftover regions cut as wholes (holes, separate parts)
  matting,    ///< normal cut, then soft alpha in a band derived from the edge/ambiguity states
};

/// Why a pixel has its label (the "state indicator" of the paper). Stored as these values in
/// SegmentationResult::state.
enum class PixelState : std::uint8_t {
  seed = 0,       ///< sure foreground or background in the trimap
  local = 1,      ///< grown because it resembles a labelled neighbour
  global = 2,     ///< grown because the colour models clearly favour one class
  edge_stop = 3,  ///< growth was blocked by an edge between it and every labelled neighbour
  ambiguous = 4,  ///< both classes were about equally close (ratio test failed)
  resolved = 5,   ///< never confident; labelled by the final competitive pass
  cut = 6,        ///< part of an edge-enclosed region labelled as a whole (multi-cut mode)
  matte = 7,      ///< in the matting band: alpha is fractional (matting mode)
  mixed = 8,  ///< in the band and colour-mixed: between its two sides, far from both (matting mode)
};

struct SegmentationOptions {
  SegmentationMode mode = SegmentationMode::normal;

  // --- Edge strength E(p) in [0, 1]: Sobel magnitude of the Lab image (max over channels) after a
  // Gaussian of `edge_sigma`, divided by its 99th percentile so the gate means the same on dull and
  // contrasty images.
  double edge_sigma = 1.0;  ///< px; suppresses JPEG and sensor noise before differentiating
  /// Pair edge max(E(p), E(q)) at or above this blocks growth between p and q. 0.5 blocks roughly
  /// the strongest few percent of edges.
  double edge_gate = 0.5;
  double edge_gate_growth = 1.15;  ///< per iteration, so late iterations may cross weaker edges

  // --- Local step: CIE76 ΔE between a pixel and a labelled 8-neighbour of a class.
  double local_threshold = 5.0;         ///< ΔE; about "just noticeably different"
  double local_threshold_growth = 1.3;  ///< per iteration
  /// A grown pixel's reference colour is this blend of its own colour and its parent's reference
  /// (1 = compare with the neighbour itself, as plain seeded region growing does).
  double reference_blend = 0.15;
  /// When both classes touch a pixel, the closer one must be this much closer (d_c < ratio ·
  /// d_other).
  double ambiguity_ratio = 0.7;

  // --- Global step: smoothed Lab histograms of the labelled pixels of each class.
  int histogram_bins = 64;      ///< per Lab axis
  int histogram_smoothing = 1;  ///< 3×3×3 box passes over the histogram
  /// Log-likelihood ratio magnitude needed to grow a pixel globally (log 2: twice as likely).
  double global_threshold = 0.6931471805599453;
  /// The local step refuses a class whose colour model is this much less likely (LLR) at the pixel.
  double global_veto = 4.0;
  /// Only labelled pixels within this distance (px) of the unknown region feed the colour models
  /// (0 = the whole image): the background far from the object says little about the band.
  double model_radius = 40.0;

  // --- Iterations.
  int max_iterations = 3;
  double stop_fraction = 0.001;  ///< stop when an iteration labels fewer than this share of unknown

  // --- Final competitive pass (pixels never confidently grown). Each leftover pixel joins the
  // class whose front reaches it at the lowest cost ΔE(p, q) + final_edge_weight · E(p, q) +
  // final_global_weight · max(0, −LLR_c(p)), in order of cost, so leftovers stay spatially
  // coherent.
  double final_edge_weight = 10.0;   ///< ΔE units per unit of edge strength
  double final_global_weight = 2.0;  ///< ΔE units per unit of log-likelihood against the class
  /// Majority filter over the unknown region after the cut (graph-free smoothing). 0 = off.
  int smoothing_radius = 0;

  double hole_fill_fraction = 0.002;  ///< normal mode fills background holes below this image share

  // --- Multi-cut mode.
  /// A leftover region bordered by only one class is cut as a whole when at least this share of its
  /// border pairs lies across an edge (E ≥ the final edge gate) or is colour-stopped.
  double cut_border_fraction = 0.8;

  // --- Matting mode.
  /// Where alpha is estimated. mixing: from the colour-mixing state — near the cut, a pixel whose
  /// colour lies near the segment between a foreground and a background sample (taken beyond
  /// matting_probe_radius from the cut line) and far from all of them is mixed, and the band's
  /// half-width at each cut-line pixel follows the width of the mixed zone there (narrow at sharp
  /// edges, wide at blurred ones). stop_states: the edge-stopped and ambiguous pixels connected
  /// to the cut line, dilated by matting_band_dilation (the earlier band; about a fixed width).
  MattingBand matting_band = MattingBand::mixing;
  /// mixing: the segment must pass within this fraction of the distance to the nearest sample.
  double matting_mixing_ratio = 0.5;
  /// mixing: and that distance must exceed this (8-bit RGB units).
  double matting_mixing_min_distance = 10.0;
  /// mixing: px; the tested zone around the cut line and the band's largest radius (at least 2
  /// below matting_search_radius).
  int matting_probe_radius = 6;
  int matting_band_dilation =
      2;                    ///< stop_states: px around the stopped / ambiguous pixels and the cut
  int matting_samples = 8;  ///< nearest foreground and background samples per band pixel
  int matting_search_radius = 15;  ///< px
  /// The sampled alpha is then smoothed by a guided filter (He, Sun & Tang 2010) with the grey
  /// image as guide, window (2r+1)², inside the band: sampling decides each pixel alone, and
  /// the filter gives back the local linear relation between alpha and colour that true mixing
  /// has. 0 switches it off.
  int matting_refine_radius = 2;
  double matting_refine_eps = 0.01;  ///< the filter's regulariser (alpha and guide in [0, 1])

  // --- Ablations (all true is CIFS).
  bool use_local = true;
  bool use_global = true;
  bool use_edge_gate = true;
};

struct SegmentationResult {
  cv::Mat mask;             ///< CV_8UC1, 255 foreground, 0 background
  cv::Mat alpha;            ///< CV_8UC1, 0..255; equals `mask` outside matting mode
  cv::Mat state;            ///< CV_8UC1 of PixelState values
  int iterations = 0;       ///< outer iterations run
  int unknown_pixels = 0;   ///< unknown pixels in the trimap
  int resolved_pixels = 0;  ///< of those, labelled only by the final competitive pass
};

/// Segments `image` (8-bit BGR, CV_8UC3) given `trimap` (CV_8UC1 of 0 / 128 / 255, same size).
/// Throws std::invalid_argument naming the input: wrong type or depth, size mismatch, trimap values
/// other than 0/128/255, a trimap without sure foreground or without sure background, or an
/// out-of-range option (named by its field).
[[nodiscard]] SegmentationResult segment(const cv::Mat& image, const cv::Mat& trimap,
                                         const SegmentationOptions& options = {});

/// Throws std::invalid_argument naming the first out-of-range field ("options.<field> must be
/// ...").
void validate_options(const SegmentationOptions& options);

/// Alpha of the pixels of `band` (CV_8UC1, non-zero = estimate) by colour-line sampling: for each
/// band pixel the `samples` nearest pixels of `mask` foreground and background outside the band,
/// within `search_radius`, and the pair (F, B) whose line best explains the colour. Outside the
/// band alpha is `mask`. Exposed so that evaluations can compare bands with the same estimator.
[[nodiscard]] cv::Mat estimate_alpha(const cv::Mat& image, const cv::Mat& mask, const cv::Mat& band,
                                     int samples = 8, int search_radius = 15);

/// Guided-filter refinement of `alpha` (CV_8UC1) inside `band` (non-zero = refine), with the grey
/// of `image` as guide: window (2·radius+1)², regulariser `eps`. Returns the refined alpha; outside
/// the band it is `alpha` unchanged. radius 0 returns a copy; radius in [0, 50], eps > 0, else
/// std::invalid_argument.
[[nodiscard]] cv::Mat refine_alpha(const cv::Mat& image, const cv::Mat& alpha, const cv::Mat& band,
                                   int radius = 2, double eps = 0.01);

/// The matting mode's alpha inside `band`: estimate_alpha, then refine_alpha, with the options'
/// matting fields (samples, search radius, refinement). Exposed so that evaluations compare bands
/// with the very estimator matting mode uses.
[[nodiscard]] cv::Mat matte_band(const cv::Mat& image, const cv::Mat& mask, const cv::Mat& band,
                                 const SegmentationOptions& options);

/// A colour picture of a state map (CV_8UC3) for people: seed grey, local green, global blue, edge
/// stop red, ambiguous yellow, resolved magenta, cut cyan, matte white, mixed orange; foreground
/// pixels brighter.
[[nodiscard]] cv::Mat visualize_states(const cv::Mat& state, const cv::Mat& mask);

[[nodiscard]] std::string to_string(SegmentationMode mode);
/// "normal", "multi_cut" or "matting"; throws std::invalid_argument otherwise.
[[nodiscard]] SegmentationMode segmentation_mode_from_string(const std::string& name);
[[nodiscard]] std::string to_string(MattingBand band);
/// "mixing" or "stop_states"; throws std::invalid_argument naming the accepted values.
[[nodiscard]] MattingBand matting_band_from_string(const std::string& name);

}  // namespace easel::perception
