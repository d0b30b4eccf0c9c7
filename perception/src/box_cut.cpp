#include "box_cut.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/imgproc/detail/gcgraph.hpp>

#include "colour_gmm.hpp"

namespace easel::perception::detail {
namespace {

// The forward half of the 8-neighbourhood: E, S, SE, SW.
constexpr int kDx[4] = {1, 0, 1, -1};
constexpr int kDy[4] = {0, 1, 1, 1};

// The image averaged over cells of scale × scale pixels aligned with the box's corner, and the
// box in cells.
struct Grid {
  int scale = 1;
  cv::Mat colour;    ///< CV_32FC3 cell means (BGR)
  cv::Rect box;      ///< in cells
  cv::Point origin;  ///< the full-resolution pixel of cell (0, 0)'s corner
};

Grid make_grid(const cv::Mat& image_bgr, const cv::Rect& box, int cells) {
  Grid g;
  g.scale = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(box.area()) /
                                                             static_cast<double>(cells)))));
  const int s = g.scale;
  g.origin = cv::Point(box.x % s, box.y % s);
  const cv::Size cells_size((image_bgr.cols - g.origin.x) / s, (image_bgr.rows - g.origin.y) / s);
  cv::Mat f;
  image_bgr(cv::Rect(g.origin, cells_size * s)).convertTo(f, CV_32F);
  cv::resize(f, g.colour, cells_size, 0, 0, cv::INTER_AREA);
  const cv::Rect in_cells((box.x - g.origin.x) / s, (box.y - g.origin.y) / s,
                          (box.width + s - 1) / s, (box.height + s - 1) / s);
  g.box = in_cells & cv::Rect(cv::Point(), cells_size);
  return g;
}

ColorPoints points_where(const cv::Mat& colour, const cv::Mat& set) {
  ColorPoints p;
  for (int y = 0; y < colour.rows; ++y) {
    const auto* c = colour.ptr<cv::Vec3f>(y);
    const auto* m = set.ptr<std::uint8_t>(y);
    for (int x = 0; x < colour.cols; ++x) {
      if (m[x] == 0) continue;
      p.c0.push_back(c[x][0]);
      p.c1.push_back(c[x][1]);
      p.c2.push_back(c[x][2]);
    }
  }
  return p;
}

float squared(const cv::Vec3f& a, const cv::Vec3f& b) {
  const cv::Vec3f d = a - b;
  return d.dot(d);
}

// GrabCut's Potts weights γ/dist · exp(−β|Δc|²) of the box's cells to their forward neighbours
// (CV_32FC4), β = 1 / (2 ⟨|Δc|²⟩) over the same pairs; scaled by the cell's side, the length of
// boundary a cut between two cells stands for.
cv::Mat potts_weights(const Grid& g, double smoothness) {
  const cv::Rect reach(g.box.x - 1, g.box.y - 1, g.box.width + 2, g.box.height + 2);
  const cv::Rect r = reach & cv::Rect(cv::Point(), g.colour.size());
  const auto each_pair = [&](auto&& f) {
    for (int y = r.y; y < r.y + r.height; ++y) {
      for (int x = r.x; x < r.x + r.width; ++x) {
        for (int k = 0; k < 4; ++k) {
          const int u = x + kDx[k], v = y + kDy[k];
          if (!r.contains(cv::Point(u, v))) continue;
          f(x, y, k, squared(g.colour.at<cv::Vec3f>(y, x), g.colour.at<cv::Vec3f>(v, u)));
        }
      }
    }
  };
  double total = 0;
  double pairs = 0;
  each_pair([&](int, int, int, float d2) {
    total += d2;
    pairs += 1;
  });
  const double beta = total > 0 ? pairs / (2 * total) : 0.0;
  cv::Mat w(g.colour.size(), CV_32FC4, cv::Scalar::all(0));
  each_pair([&](int x, int y, int k, float d2) {
    const double distance = k < 2 ? 1.0 : std::sqrt(2.0);
    w.at<cv::Vec4f>(y, x)[k] =
        static_cast<float>(smoothness * g.scale * std::exp(-beta * d2) / distance);
  });
  return w;
}

// One max-flow over the box's cells; cells outside the box are fixed background, so a Potts edge
// to one adds to the cell's cost of being foreground. Returns the box's cells, 255 = foreground.
cv::Mat cut_cells(const Grid& g, const cv::Mat& weights, const ColourGmm& fg, const ColourGmm& bg) {
  const cv::Rect& b = g.box;
  const double area = static_cast<double>(g.scale) * g.scale;
  cv::detail::GCGraph<double> graph(static_cast<unsigned>(b.area()),
                                    static_cast<unsigned>(8 * b.area()));
  for (int i = 0; i < b.area(); ++i)
    graph.addVtx();
  const auto id = [&](int x, int y) { return (y - b.y) * b.width + (x - b.x); };
  for (int y = b.y; y < b.y + b.height; ++y) {
    for (int x = b.x; x < b.x + b.width; ++x) {
      const cv::Vec3f& c = g.colour.at<cv::Vec3f>(y, x);
      const double source = area * bg.neg_log_density(c);  // the cost of labelling it background
      double sink = area * fg.neg_log_density(c);
      for (int k = 0; k < 4; ++k) {
        for (const int sign : {1, -1}) {
          const int u = x + sign * kDx[k], v = y + sign * kDy[k];
          if (u < 0 || v < 0 || u >= weights.cols || v >= weights.rows) continue;
          const double w =
              sign > 0 ? weights.at<cv::Vec4f>(y, x)[k] : weights.at<cv::Vec4f>(v, u)[k];
          if (b.contains(cv::Point(u, v))) {
            if (sign > 0) graph.addEdges(id(x, y), id(u, v), w, w);
          } else {
            sink += w;
          }
        }
      }
      // Only the difference matters to the cut; keeping both non-negative is GCGraph's contract.
      const double lower = std::min(source, sink);
      graph.addTermWeights(id(x, y), source - lower, sink - lower);
    }
  }
  graph.maxFlow();
  cv::Mat cells(b.size(), CV_8UC1);
  for (int i = 0; i < b.area(); ++i) {
    cells.at<std::uint8_t>(i / b.width, i % b.width) = graph.inSourceSegment(i) ? 255 : 0;
  }
  return cells;
}

// The box's cells of a full-resolution mask, by majority.
cv::Mat cells_of(const Grid& g, const cv::Mat& mask) {
  cv::Mat f;
  const int s = g.scale;
  mask(cv::Rect(g.origin, g.colour.size() * s)).convertTo(f, CV_32F);
  cv::Mat small;
  cv::resize(f, small, g.colour.size(), 0, 0, cv::INTER_AREA);
  cv::Mat label(g.colour.size(), CV_8UC1, cv::Scalar(0));
  label(g.box).setTo(255, small(g.box) > 127.5);
  return label;
}

// GrabCut's energy of a labelling with mixtures fitted to that labelling itself: how well the
// labelling separates the colours, plus the contrast-weighted length of its boundary.
double energy(const Grid& g, const cv::Mat& weights, const cv::Mat& label,
              const BoxSeedOptions& o) {
  ColourGmm fg(o.gmm_components, o.gmm_variance_floor);
  ColourGmm bg(o.gmm_components, o.gmm_variance_floor);
  const ColorPoints f = points_where(g.colour, label);
  const ColorPoints b = points_where(g.colour, ~label);
  fg.initialise(f);
  bg.initialise(b);
  for (int i = 0; i < o.energy_refits; ++i) {
    fg.refit(f);
    bg.refit(b);
  }
  const double area = static_cast<double>(g.scale) * g.scale;
  double e = 0;
  for (int y = 0; y < g.colour.rows; ++y) {
    for (int x = 0; x < g.colour.cols; ++x) {
      const cv::Vec3f& c = g.colour.at<cv::Vec3f>(y, x);
      const bool in = label.at<std::uint8_t>(y, x) != 0;
      e += area * (in ? fg : bg).neg_log_density(c);
      for (int k = 0; k < 4; ++k) {
        const int u = x + kDx[k], v = y + kDy[k];
        if (u < 0 || v < 0 || u >= label.cols || v >= label.rows) continue;
        if ((label.at<std::uint8_t>(v, u) != 0) != in) e += weights.at<cv::Vec4f>(y, x)[k];
      }
    }
  }
  return e;
}

}  // namespace

double box_cut_energy(const cv::Mat& image_bgr, const cv::Rect& box, const cv::Mat& mask,
                      const BoxSeedOptions& o) {
  const Grid g = make_grid(image_bgr, box, o.cut_cells);
  return energy(g, potts_weights(g, o.cut_smoothness), cells_of(g, mask), o);
}

cv::Mat coarse_box_cut(const cv::Mat& image_bgr, const cv::Rect& box, const BoxSeedOptions& o) {
  const Grid g = make_grid(image_bgr, box, o.cut_cells);
  cv::Mat label(g.colour.size(), CV_8UC1, cv::Scalar(0));  // 255 = foreground
  label(g.box).setTo(255);
  if (static_cast<int>(g.colour.total()) - g.box.area() < 4 * o.gmm_components) return {};
  const cv::Mat weights = potts_weights(g, o.cut_smoothness);
  ColourGmm fg(o.gmm_components, o.gmm_variance_floor);
  ColourGmm bg(o.gmm_components, o.gmm_variance_floor);
  for (int i = 0; i < o.cut_iterations; ++i) {
    const ColorPoints f = points_where(g.colour, label);
    if (f.size() == 0) break;
    const ColorPoints b = points_where(g.colour, ~label);
    if (i == 0) {
      fg.initialise(f);
      bg.initialise(b);
    } else {
      fg.refit(f);
      bg.refit(b);
    }
    cut_cells(g, weights, fg, bg).copyTo(label(g.box));
  }
  cv::Mat up;
  const int s = g.scale;
  cv::resize(label, up, label.size() * s, 0, 0, cv::INTER_NEAREST);
  cv::Mat mask(image_bgr.size(), CV_8UC1, cv::Scalar(0));
  const cv::Rect placed = cv::Rect(g.origin, up.size()) & box;
  up(placed - g.origin).copyTo(mask(placed));
  return mask;
}

}  // namespace easel::perception::detail
