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
cv::Mat geodesic(const cv::Mat& colour, const cv::Mat& seed, float colour_scale) {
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
      const float next = dist + colour_scale * std::sqrt(c.dot(c)) + 1.F;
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
    : o_(o), image_size_(image_bgr.size()), trimap_(trimap), image_(image_bgr) {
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
    cv::Mat df = geodesic(colour_, fixed_ == kFixedForeground, static_cast<float>(o.x_geo_colour));
    cv::Mat db = geodesic(colour_, fixed_ == kFixedBackground, static_cast<float>(o.x_geo_colour));
    nearer_fg_ = df < db;
    if (o.x_geo_power != 1.0) {
      const float big = 1e30F;
      df.setTo(big, df > big);
      db.setTo(big, db > big);
      cv::Mat dfs = df / 100.F, dbs = db / 100.F;
      cv::pow(dfs, o.x_geo_power, df);
      cv::pow(dbs, o.x_geo_power, db);
    }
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
    if (i == 0 && o_.x_start > 0) {
      cv::Mat up;
      cv::resize(nearer_fg_, up, nearer_fg_.size() * scale_, 0, 0, cv::INTER_NEAREST);
      cv::Mat geo = up(cv::Rect(cv::Point(), image_size_));
      cv::Mat m = o_.x_start == 1   ? geo
                  : o_.x_start == 2 ? (geo & (start != 0))
                                    : (geo | (start != 0));
      samples_.split_by_pixels(m, f, b);
    } else if (i == 0) {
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
  if (o_.x_refine <= 0) {
    return finish(label);
  }
  if (o_.x_refit) {
    ColourPoints f, b;
    samples_.split_by_cells(label, f, b);
    fg.refit(f);
    bg.refit(b);
  }
  cv::Mat m = restore(refine(finish(label), fg, bg));
  for (int i = 1; i < o_.x_refine_iters; ++i) {
    ColourPoints f, b;
    samples_.split_by_pixels(m, f, b);
    fg.refit(f);
    bg.refit(b);
    m = restore(refine(m, fg, bg));
  }
  return m;
}

// EXPERIMENT: a pixel-level cut in a band around the coarse cut's line.
cv::Mat ScribbleCut::refine(const cv::Mat& coarse, const ColourGmm& fg, const ColourGmm& bg) const {
  const cv::Mat disc = cv::getStructuringElement(
      cv::MORPH_ELLIPSE, cv::Size(2 * o_.x_refine + 1, 2 * o_.x_refine + 1));
  cv::Mat inner, outer;
  cv::erode(coarse, inner, disc);
  cv::dilate(coarse, outer, disc);
  cv::Mat fixed(image_size_, CV_8UC1, cv::Scalar(kFixedBackground));
  fixed.setTo(kFreeCell, outer);
  fixed.setTo(kFixedForeground, inner);
  fixed.setTo(kFixedForeground, trimap_ == kTrimapForeground);
  fixed.setTo(kFixedBackground, trimap_ == kTrimapBackground);
  cv::Mat f;
  image_.convertTo(f, CV_32F);
  const cv::Mat weights = potts_weights(f, cv::Rect(cv::Point(), image_size_),
                                        o_.cut_smoothness * o_.x_refine_gamma, 1);
  cv::Mat pf, pb;
  if (!prior_fg_.empty()) {
    cv::resize(prior_fg_, pf, prior_fg_.size() * scale_, 0, 0, cv::INTER_LINEAR);
    cv::resize(prior_bg_, pb, prior_bg_.size() * scale_, 0, 0, cv::INTER_LINEAR);
    const double per_pixel = o_.x_refine_lean / (scale_ * scale_);
    pf = pf(cv::Rect(cv::Point(), image_size_)) * per_pixel;
    pb = pb(cv::Rect(cv::Point(), image_size_)) * per_pixel;
  }
  cv::Mat fc(image_size_, CV_32F, cv::Scalar(0)), bc(image_size_, CV_32F, cv::Scalar(0));
  for (int y = 0; y < image_size_.height; ++y) {
    for (int x = 0; x < image_size_.width; ++x) {
      if (fixed.at<std::uint8_t>(y, x) != kFreeCell) continue;
      const cv::Vec3f c = f.at<cv::Vec3f>(y, x);
      fc.at<float>(y, x) = static_cast<float>(fg.neg_log_density(c));
      bc.at<float>(y, x) = static_cast<float>(bg.neg_log_density(c));
      if (!pf.empty()) {
        fc.at<float>(y, x) += pf.at<float>(y, x);
        bc.at<float>(y, x) += pb.at<float>(y, x);
      }
    }
  }
  return cut_grid(fixed, weights, fc, bc);
}

cv::Mat ScribbleCut::restore(const cv::Mat& full) const {
  cv::Mat mask = full.clone();
  mask.setTo(255, trimap_ == kTrimapForeground);
  mask.setTo(0, trimap_ == kTrimapBackground);
  return marked_components(mask);
}

cv::Mat ScribbleCut::with_prior(const cv::Mat& cost, const cv::Mat& prior) {
  return prior.empty() ? cost : cv::Mat(cost + prior);
}

cv::Mat ScribbleCut::finish(const cv::Mat& label) const {
  cv::Mat up;
  cv::resize(label, up, label.size() * scale_, 0, 0, cv::INTER_NEAREST);
  cv::Mat mask = up(cv::Rect(cv::Point(), image_size_)).clone();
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
