#pragma once
// The building blocks of colour reduction (ALGORITHMS.md §5.1–5.2), exposed so that the evaluation
// program and the tests can run each step on its own. reduce_colours() (colour_reduction.hpp)
// composes them.
//
// Colours are points in a 3-D space (RGB 0..255 or true-scale CIELAB) stored channel-planar
// (structure of arrays) in scan order: the layout lets every kernel process 8 pixels per AVX2
// register. All distances are Euclidean; comparisons use squared distances, which order the same
// way.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace easel::perception {

using ColourVec = std::array<float, 3>;

/// Pixel colours in scan order, one plane per channel.
struct ColourPoints {
  std::vector<float> c0, c1, c2;
  [[nodiscard]] std::size_t size() const { return c0.size(); }
  [[nodiscard]] ColourVec at(std::size_t i) const { return {c0[i], c1[i], c2[i]}; }
};

/// Builds points from a list of colours (tests and small inputs).
[[nodiscard]] ColourPoints make_colour_points(std::span<const ColourVec> colours);

enum class MdcVariant {
  kNaive,  ///< every scan recomputes each pixel's distance to every chosen centre: O(N·k²), as the
           ///< seed timed
  kCached,  ///< keeps each pixel's distance to its nearest centre and updates it with the newest:
            ///< O(N·k)
};

/// Maximum distance clustering, equation (1): c1 is the colour farthest from the probe pixel; each
/// further centre is the pixel farthest from its nearest existing centre (first such pixel in scan
/// order). Stops at k centres or when every pixel equals a centre. Both variants return identical
/// centres.
[[nodiscard]] std::vector<ColourVec> mdc_centres(const ColourPoints& points, int k,
                                                 std::size_t probe,
                                                 MdcVariant variant = MdcVariant::kCached);

/// Sub-optimal MDC, equation (3), in one raster scan after c1 (ALGORITHMS.md §5.2): a pixel farther
/// from its nearest centre than the weakest centre's radius replaces that centre; otherwise a pixel
/// at non-zero distance is added while fewer than k centres exist. Never returns more than k
/// centres. `scans` > 1 repeats the scan while the previous one still changed a centre (at most
/// that many scans): on distinct colours met once each (colour cells) a replaced colour would
/// otherwise never get the second chance its repeats give it in an image.
[[nodiscard]] std::vector<ColourVec> sub_mdc_centres(const ColourPoints& points, int k,
                                                     std::size_t probe, int scans = 1);

/// The first k distinct colours in scan order: MacQueen's start for plain K-means.
[[nodiscard]] std::vector<ColourVec> first_distinct_colours(const ColourPoints& points, int k);

enum class PassOrder {
  kForward,          ///< every pass in raster order
  kForwardBackward,  ///< raster, then reverse raster, alternating
};

enum class CountPolicy {
  kRestartAtOne,   ///< each pass restarts the running means: the centre counts as one sample
                   ///< (default)
  kRestartAtZero,  ///< each pass restarts at zero: the first member overwrites the centre
  kAccumulate,     ///< counts carry over between passes (MacQueen 1967)
};

struct OnlineKmeansOptions {
  int passes = 1;                         ///< one pass = one "iteration" of the seed
  PassOrder order = PassOrder::kForward;  ///< the seed's forward/backward trick alternates
  CountPolicy counts = CountPolicy::kRestartAtOne;
};

/// Sequential (online, MacQueen) k-means, equation (2): each pixel in turn moves its nearest centre
/// to the running mean of the pixels assigned to it. Order-dependent by definition, so it runs on
/// one thread.
void online_kmeans(const ColourPoints& points, std::vector<ColourVec>& centres,
                   const OnlineKmeansOptions& options = {});
/// The same on weighted points (colour cells: a point stands for `weights[i]` pixels of its colour,
/// met one after another): equivalent to repeating each point weights[i] times in a row (exactly
/// in real arithmetic, to rounding in float). `weights` has one finite positive entry per point
/// (std::invalid_argument otherwise).
void online_kmeans(const ColourPoints& points, std::span<const float> weights,
                   std::vector<ColourVec>& centres, const OnlineKmeansOptions& options = {});

struct LloydOptions {
  int max_iterations = 20;
  /// Stops when no centre moved more than this (in the clustering space's units).
  float tolerance = 0.05F;
};

/// Batch (Lloyd) k-means refinement; empty clusters keep their centre. Returns the iterations run.
int lloyd_kmeans(const ColourPoints& points, std::vector<ColourVec>& centres,
                 const LloydOptions& options = {});
/// The same on weighted points (each centre becomes the weighted mean of its points); `weights` as
/// for online_kmeans.
int lloyd_kmeans(const ColourPoints& points, std::span<const float> weights,
                 std::vector<ColourVec>& centres, const LloydOptions& options = {});

/// Nearest centre of every point (lowest index on ties); returns the sum of squared distances.
/// `labels` must have points.size() entries; at most 256 centres.
double assign_nearest(const ColourPoints& points, std::span<const ColourVec> centres,
                      std::span<std::uint8_t> labels);

/// Whether the kernels use AVX2 + FMA on this machine (they fall back to portable code otherwise).
[[nodiscard]] bool clustering_uses_simd();

}  // namespace easel::perception
