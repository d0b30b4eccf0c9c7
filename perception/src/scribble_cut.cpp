#include "scribble_cut.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <queue>
#include <utility>

#include "easel/perception/trimap_labels.hpp"
#include "grid_cut.hpp"

namespace easel::perception::detail {
namespace {

// Per cell, whether any pixel of `set` (CV_8UC1 0/255) lies in it.
cv::Mat any_in_cells(const cv::Mat& set, int scale, const cv::Size& grid) {
  cv::Mat padded;
  cv::copyMakeBorder(set, padded, 0, grid.height * scale - set.rows, 0,
                     grid.width * scale - set.cols, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat f;
  padded.convertTo(f, CV_32F);  // a float mean: one pixel in a large cell does not round to 0
  cv::Mat cells;
  cv::resize(f, cells, grid, 0, 0, cv::INTER_AREA);
  return cells > 0;
}

// Geodesic distance over the grid from the cells where `seed` is non-zero: a step to an
// 8-neighbour costs its colour difference (BGR) plus one, so a flat region is crossed cheaply
// and an edge dearly (Bai and Sapiro 2007).
cv::Mat geodesic(const cv::Mat& colour, const cv::Mat& seed) {
  cv::Mat d(colour.size(), CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
  using Item = std::pair<float, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (int i = 0; i < static_cast<int>(colour.total()); ++i) {
    if (seed.ptr<std::uint8_t>()[i] != 0) {
      d.ptr<float>()[i] = 0;
      queue.emplace(0.F, i);
    }
  }
  while (!queue.empty()) {
    const auto [dist, i] = queue.top();
    queue.pop();
    if (dist > d.ptr<float>()[i]) {
      continue;
    }
    const int x = i % colour.cols, y = i / colour.cols;
    for (int k = 0; k < 8; ++k) {
      const int u = x + (k < 4 ? kDx[k] : -kDx[k - 4]), v = y + (k < 4 ? kDy[k] : -kDy[k - 4]);
      if (u < 0 || v < 0 || u >= colour.cols || v >= colour.rows) {
        continue;
      }
      const cv::Vec3f c = colour.at<cv::Vec3f>(y, x) - colour.at<cv::Vec3f>(v, u);
      const float next = dist + std::sqrt(c.dot(c)) + 1.F;
      float& there = d.at<float>(v, u);
      if (next < there) {
        there = next;
        queue.emplace(next, v * colour.cols + u);
      }
    }
  }
  return d;
}

}  // namespace

ScribbleCut::ScribbleCut(const cv::Mat& image_bgr, const cv::Mat& trimap,
                         const ScribbleCutOptions& o)
    : o_(o), image_size_(image_bgr.size()), image_(image_bgr), trimap_(trimap) {
  scale_ = std::max(1, static_cast<int>(std::ceil(
                           std::sqrt(static_cast<double>(image_size_.area()) / o.cut_cells))));
  const int s = scale_;
  const cv::Size grid((image_bgr.cols + s - 1) / s, (image_bgr.rows + s - 1) / s);
  cv::Mat padded;
  cv::copyMakeBorder(image_bgr, padded, 0, grid.height * s - image_bgr.rows, 0,
                     grid.width * s - image_bgr.cols, cv::BORDER_REPLICATE);
  cv::Mat f;
  padded.convertTo(f, CV_32F);
  cv::resize(f, colour_, grid, 0, 0, cv::INTER_AREA);
  weights_ = potts_weights(colour_, cv::Rect(cv::Point(), colour_.size()), o.cut_smoothness, s);
  const cv::Mat fg = any_in_cells(trimap == kTrimapForeground, s, grid);
  const cv::Mat bg = any_in_cells(trimap == kTrimapBackground, s, grid);
  fixed_ = cv::Mat(grid, CV_8UC1, cv::Scalar(kFreeCell));
  fixed_.setTo(kFixedForeground, fg & ~bg);
  fixed_.setTo(kFixedBackground, bg & ~fg);
  if (o.geodesic_weight > 0) {
    // A cell geodesically nearer the foreground strokes than the background ones leans
    // foreground: D_f / (D_f + D_b) of the weight against it, D_b / (D_f + D_b) against
    // background (Price, Morse and Cohen 2010's geodesic graph cut, simplified).
    const cv::Mat df = geodesic(colour_, fixed_ == kFixedForeground);
    const cv::Mat db = geodesic(colour_, fixed_ == kFixedBackground);
    const cv::Mat sum = df + db + 1e-3F;
    const double w = o.geodesic_weight * s * s;
    prior_fg_ = w * df / sum;
    prior_bg_ = w * db / sum;
    prior_fg_.setTo(0, prior_fg_ != prior_fg_);  // unreachable from one side: no lean
    prior_bg_.setTo(0, prior_bg_ != prior_bg_);
  }
  samples_ =
      GridSamples(image_bgr, cv::Point(), s, grid, cv::Rect(cv::Point(), grid), o.gmm_fit_samples);
}

cv::Mat ScribbleCut::cut(const cv::Mat& start) const {
  ColourGmm fg(o_.gmm_components, o_.gmm_variance_floor);
  ColourGmm bg(o_.gmm_components, o_.gmm_variance_floor);
  cv::Mat label;
  for (int i = 0; i < o_.cut_iterations; ++i) {
    ColourPoints f, b;
    if (i == 0) {
      samples_.split_by_pixels(start, f, b);
    } else {
      samples_.split_by_cells(label, f, b);
    }
    const std::size_t least = 4 * static_cast<std::size_t>(o_.gmm_components);
    if (f.size() < least || b.size() < least) {
      break;
    }
    if (i == 0) {
      fg.initialise(f);
      bg.initialise(b);
    } else {
      fg.refit(f);
      bg.refit(b);
    }
    label = cut_grid(fixed_, weights_, with_prior(samples_.unaries(fg), prior_fg_),
                     with_prior(samples_.unaries(bg), prior_bg_));
  }
  if (label.empty()) {
    return {};
  }
  cv::Mat up;
  cv::resize(label, up, label.size() * scale_, 0, 0, cv::INTER_NEAREST);
  const cv::Mat coarse = restore(up(cv::Rect(cv::Point(), image_size_)));
  return o_.refine_band > 0 ? restore(refine(coarse, fg, bg)) : coarse;
}

// A grid's cell places the line only to within its side (3-4 px), and CIFS, given a wide band
// around such a line, draws its own from seeds grown inward and outward; a cut over single
// pixels near the line, with the grid's mixtures and lean, lands it on the edge first, so CIFS
// needs only a narrow band.
cv::Mat ScribbleCut::refine(const cv::Mat& coarse, const ColourGmm& fg, const ColourGmm& bg) const {
  const int r = o_.refine_band;
  const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
  cv::Mat inner, outer;
  cv::erode(coarse, inner, disc);
  cv::dilate(coarse, outer, disc);
  cv::Mat fixed(image_size_, CV_8UC1, cv::Scalar(kFixedBackground));
  fixed.setTo(kFreeCell, outer);
  fixed.setTo(kFixedForeground, inner);
  // The grid's fixed cells stay fixed, not only their scribbled pixels: a stroke claims its
  // cell there, and freeing the rest of the cell let a small hole around a background stroke
  // fill (hole recall on GrabCut-50's scribbles:5 0.74 against 0.84 with the cells fixed).
  cv::Mat cells;
  cv::resize(fixed_, cells, fixed_.size() * scale_, 0, 0, cv::INTER_NEAREST);
  cells = cells(cv::Rect(cv::Point(), image_size_));
  fixed.setTo(kFixedForeground, cells == kFixedForeground);
  fixed.setTo(kFixedBackground, cells == kFixedBackground);
  fixed.setTo(kFixedForeground, trimap_ == kTrimapForeground);
  fixed.setTo(kFixedBackground, trimap_ == kTrimapBackground);
  const cv::Mat free = fixed == kFreeCell;
  if (cv::countNonZero(free) == 0) {
    return coarse;
  }
  // The free pixels and their neighbours: the only pairs the cut weighs.
  const cv::Rect box = cv::boundingRect(free);
  const cv::Rect reach = cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2) &
                         cv::Rect(cv::Point(), image_size_);
  cv::Mat colour;
  image_(reach).convertTo(colour, CV_32F);
  cv::Mat weights(image_size_, CV_32FC4, cv::Scalar::all(0));
  potts_weights(colour, cv::Rect(cv::Point(), reach.size()), o_.cut_smoothness, 1)
      .copyTo(weights(reach));
  return cut_grid(fixed, weights, pixel_costs(colour, fixed(reach), fg, prior_fg_, reach),
                  pixel_costs(colour, fixed(reach), bg, prior_bg_, reach));
}

// Per pixel of `reach` that `fixed` leaves free: −log density under `gmm` plus the lean (the
// cell's, interpolated, per pixel); zero elsewhere. CV_32F of the image.
cv::Mat ScribbleCut::pixel_costs(const cv::Mat& colour, const cv::Mat& fixed, const ColourGmm& gmm,
                                 const cv::Mat& prior, const cv::Rect& reach) const {
  cv::Mat lean;
  if (!prior.empty()) {
    cv::resize(prior, lean, prior.size() * scale_, 0, 0, cv::INTER_LINEAR);
    lean = lean(reach) / static_cast<double>(scale_ * scale_);
  }
  cv::Mat cost(image_size_, CV_32F, cv::Scalar(0));
  for (int y = 0; y < reach.height; ++y) {
    const auto* c = colour.ptr<cv::Vec3f>(y);
    const auto* f = fixed.ptr<std::uint8_t>(y);
    auto* out = cost.ptr<float>(reach.y + y) + reach.x;
    for (int x = 0; x < reach.width; ++x) {
      if (f[x] == kFreeCell) {
        out[x] = static_cast<float>(gmm.neg_log_density(c[x])) +
                 (lean.empty() ? 0.F : lean.at<float>(y, x));
      }
    }
  }
  return cost;
}

cv::Mat ScribbleCut::with_prior(const cv::Mat& cost, const cv::Mat& prior) {
  return prior.empty() ? cost : cv::Mat(cost + prior);
}

cv::Mat ScribbleCut::restore(const cv::Mat& labels) const {
  cv::Mat mask = labels.clone();
  mask.setTo(255, trimap_ == kTrimapForeground);
  mask.setTo(0, trimap_ == kTrimapBackground);
  return marked_components(mask);
}

// Only the foreground components holding sure foreground: the colours of another thing beyond
// the background strokes (a second person's jeans) say "object", the person did not (as CIFS
// keeps only the components of its seeds).
cv::Mat ScribbleCut::marked_components(const cv::Mat& mask) const {
  cv::Mat labels;
  const int n = cv::connectedComponents(mask, labels, 8, CV_32S);
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(n), 0);
  for (int y = 0; y < mask.rows; ++y) {
    const auto* t = trimap_.ptr<std::uint8_t>(y);
    const auto* l = labels.ptr<int>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (t[x] == kTrimapForeground) {
        keep[static_cast<std::size_t>(l[x])] = 1;
      }
    }
  }
  keep[0] = 0;
  cv::Mat out(mask.size(), CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < mask.rows; ++y) {
    const auto* l = labels.ptr<int>(y);
    auto* o = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (keep[static_cast<std::size_t>(l[x])] != 0) {
        o[x] = 255;
      }
    }
  }
  return out;
}

}  // namespace easel::perception::detail
