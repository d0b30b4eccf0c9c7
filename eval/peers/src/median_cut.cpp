// Heckbert's median cut on a 5-bit-per-channel histogram (ALGORITHMS.md §5.5).

#include <algorithm>
#include <array>
#include <stdexcept>

#include "easel/peers/colour_peers.hpp"

namespace easel::peers {
namespace {

struct Cell {
  std::array<int, 3> q;  // 5-bit R, G, B
  long long count;
  std::array<long long, 3> sum;  // full-precision R, G, B sums
};

struct Box {
  std::vector<Cell> cells;
  long long population = 0;
  std::array<int, 3> lo{31, 31, 31}, hi{0, 0, 0};
  void shrink() {
    population = 0;
    lo = {31, 31, 31};
    hi = {0, 0, 0};
    for (const Cell& c : cells) {
      population += c.count;
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], c.q[a]);
        hi[a] = std::max(hi[a], c.q[a]);
      }
    }
  }
};

}  // namespace

QuantizedImage median_cut(const cv::Mat& bgr, int k) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw std::invalid_argument("median_cut: needs 8-bit BGR");
  if (k < 1 || k > 256) throw std::invalid_argument("median_cut: k must be in 1..256");
  std::vector<Cell> hist(32 * 32 * 32);
  for (int i = 0; i < 32 * 32 * 32; ++i)
    hist[static_cast<std::size_t>(i)] = {{i >> 10, (i >> 5) & 31, i & 31}, 0, {0, 0, 0}};
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      const int r = row[x][2], g = row[x][1], b = row[x][0];
      Cell& c = hist[static_cast<std::size_t>(((r >> 3) << 10) | ((g >> 3) << 5) | (b >> 3))];
      ++c.count;
      c.sum[0] += r;
      c.sum[1] += g;
      c.sum[2] += b;
    }
  }
  std::vector<Box> boxes(1);
  for (const Cell& c : hist) {
    if (c.count > 0) boxes[0].cells.push_back(c);
  }
  boxes[0].shrink();
  while (static_cast<int>(boxes.size()) < k) {
    // The most populous box that still holds more than one cell.
    int pick = -1;
    for (int i = 0; i < static_cast<int>(boxes.size()); ++i) {
      if (boxes[static_cast<std::size_t>(i)].cells.size() > 1 &&
          (pick < 0 || boxes[static_cast<std::size_t>(i)].population >
                           boxes[static_cast<std::size_t>(pick)].population)) {
        pick = i;
      }
    }
    if (pick < 0) break;
    Box& box = boxes[static_cast<std::size_t>(pick)];
    int axis = 0;
    for (int a = 1; a < 3; ++a) {
      if (box.hi[a] - box.lo[a] > box.hi[axis] - box.lo[axis]) axis = a;
    }
    std::sort(box.cells.begin(), box.cells.end(),
              [axis](const Cell& a, const Cell& b) { return a.q[axis] < b.q[axis]; });
    // Median by pixels, kept on a cell-value boundary so both halves are non-empty.
    long long seen = 0;
    std::size_t split = 0;
    while (split < box.cells.size() && 2 * (seen + box.cells[split].count) <= box.population) {
      seen += box.cells[split].count;
      ++split;
    }
    if (split == 0) split = 1;
    while (split < box.cells.size() && box.cells[split].q[axis] == box.cells[split - 1].q[axis])
      ++split;
    if (split == box.cells.size()) {
      split = box.cells.size() - 1;
      while (split > 0 && box.cells[split].q[axis] == box.cells[split - 1].q[axis])
        --split;
    }
    Box upper;
    upper.cells.assign(box.cells.begin() + static_cast<std::ptrdiff_t>(split), box.cells.end());
    box.cells.resize(split);
    box.shrink();
    upper.shrink();
    boxes.push_back(std::move(upper));
  }
  std::vector<perception::ColourVec> centres;
  QuantizedImage out;
  for (const Box& b : boxes) {
    std::array<long long, 3> s{0, 0, 0};
    for (const Cell& c : b.cells) {
      for (int a = 0; a < 3; ++a)
        s[a] += c.sum[a];
    }
    const auto n = static_cast<double>(b.population);
    const perception::ColourVec rgb{static_cast<float>(s[0] / n), static_cast<float>(s[1] / n),
                                    static_cast<float>(s[2] / n)};
    out.palette_bgr.emplace_back(cv::saturate_cast<uchar>(rgb[2]), cv::saturate_cast<uchar>(rgb[1]),
                                 cv::saturate_cast<uchar>(rgb[0]));
    centres.push_back({static_cast<float>(out.palette_bgr.back()[2]),
                       static_cast<float>(out.palette_bgr.back()[1]),
                       static_cast<float>(out.palette_bgr.back()[0])});
  }
  const perception::ClusteringInput in =
      perception::make_clustering_input(bgr, cv::Mat(), perception::ClusteringSpace::kRgb);
  out.labels.resize(bgr.total());
  perception::assign_nearest(in.points, centres, out.labels);
  return out;
}

}  // namespace easel::peers
