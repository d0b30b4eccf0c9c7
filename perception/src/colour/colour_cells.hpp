#pragma once
// Colour cells: the front end that makes the one-pass methods cost a histogram instead of a
// per-pixel clustering (ColourReductionOptions::colour_cells).
//
// Every 8-bit colour falls in one of 2^18 cells of 4×4×4 sRGB levels (the six high bits of R, G
// and B). Clustering: the sample's pixels (every step-th masked pixel in scan order) are binned;
// each cell stands for its sampled pixels — their mean colour, their number as weight — and the
// cells are listed in the order the sample first meets them (the raster order the online pass
// relies on, repeats merged). Labelling: every pixel takes its cell's label from a table, filled
// for the sampled cells (at their mean) before the pass and, for the few pixels whose cell the
// sample never met (at the cell's centre), in one batch after it. A pixel is thus labelled as if
// it had its cell's colour: it can only get another centre than its own nearest when it lies
// within a cell's width (3 levels per channel) of the boundary between two centres. (5-bit cells
// cost a quarter of the clustering but, measured on Kodak, 6–8 % more Lab MSE.)

#include <cstddef>
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

namespace easel::perception::detail {

struct ColourCells {
  /// Cells the sample meets, in the order it first meets them (key = R << 12 | G << 6 | B of the
  /// six high bits); per cell the number of sampled pixels in it and their mean sRGB levels.
  std::vector<std::uint32_t> keys;
  std::vector<float> weights;
  std::vector<float> mean_r, mean_g, mean_b;
  /// Index into `keys` of the probe cell: that of the sample at or before the first masked pixel
  /// at or after the image centre in scan order (the probe cluster_colours() takes; the last sample
  /// when no masked pixel is at or after the centre).
  std::size_t probe = 0;
  /// 2^18 entries (bin_colours only): 1 + the index into `keys` of each sampled cell, 0 elsewhere.
  std::vector<std::uint32_t> table;
};

/// Bins the sample of the masked pixels (all pixels when `mask` is empty; the caller has validated
/// both). Throws std::invalid_argument when the mask selects no pixel.
[[nodiscard]] ColourCells bin_colours(const cv::Mat& bgr, const cv::Mat& mask,
                                      std::size_t sample_step);

/// Labels `n` colours given as sRGB levels (planes R, G, B): the clustering's nearest centre.
using LevelLabeller = std::function<void(const float* r, const float* g, const float* b,
                                         std::size_t n, std::uint8_t* labels)>;

/// The same cells merged 2×2×2 into cells of 8×8×8 levels (5-bit keys; in the order the fine
/// cells first meet them; no table).
[[nodiscard]] ColourCells coarsen(const ColourCells& fine);

/// The label of every masked pixel in scan order through the cells: `sampled_labels` holds the
/// labels of cells.keys; `nearest` labels the cells only unsampled pixels fall in. Uses up
/// cells.table.
[[nodiscard]] std::vector<std::uint8_t> label_pixels(
    const cv::Mat& bgr, const cv::Mat& mask, ColourCells& cells,
    const std::vector<std::uint8_t>& sampled_labels, const LevelLabeller& nearest);

}  // namespace easel::perception::detail
