#include "box_cut.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/imgproc/detail/gcgraph.hpp>

#include "grid_cut.hpp"

namespace easel::perception::detail {

BoxCut::BoxCut(const cv::Mat& image_bgr, const cv::Rect& box, const BoxSeedOptions& o)
    : o_(o), image_size_(image_bgr.size()), box_(box) {
  scale_ = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(box.area()) /
                                                            static_cast<double>(o.cut_cells)))));
  const int s = scale_;
  origin_ = cv::Point(box.x % s, box.y % s);
  const cv::Size size((image_bgr.cols - origin_.x) / s, (image_bgr.rows - origin_.y) / s);
  cv::Mat f;
  image_bgr(cv::Rect(origin_, size * s)).convertTo(f, CV_32F);
  cv::resize(f, colour_, size, 0, 0, cv::INTER_AREA);
  cells_ = cv::Rect((box.x - origin_.x) / s, (box.y - origin_.y) / s, (box.width + s - 1) / s,
                    (box.height + s - 1) / s) &
           cv::Rect(cv::Point(), size);
  // The box and a one-cell rim: the rim's pairs are the box's edges to its fixed background.
  const cv::Rect reach(cells_.x - 1, cells_.y - 1, cells_.width + 2, cells_.height + 2);
  weights_ = potts_weights(colour_, reach & cv::Rect(cv::Point(), size), o.cut_smoothness, s);
  const std::vector<int> offsets =
      s == 1 ? std::vector<int>{0} : std::vector<int>{s / 4, (3 * s) / 4};
  for (int cy = 0; cy < size.height; ++cy) {
    for (const int oy : offsets) {
      const auto* row = image_bgr.ptr<cv::Vec3b>(origin_.y + cy * s + oy);
      for (int cx = 0; cx < size.width; ++cx) {
        for (const int ox : offsets) {
          const int x = origin_.x + cx * s + ox;
          samples_.c0.push_back(row[x][0]);
          samples_.c1.push_back(row[x][1]);
          samples_.c2.push_back(row[x][2]);
          sample_cell_.push_back(cy * size.width + cx);
          sample_pixel_.emplace_back(x, origin_.y + cy * s + oy);
        }
      }
    }
  }
  fit_every_ = std::max<std::size_t>(
      1, samples_.size() / static_cast<std::size_t>(std::max(1, o.gmm_fit_samples)));
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    const int cell = sample_cell_[i];
    if (cells_.contains(cv::Point(cell % size.width, cell / size.width))) box_samples_.push_back(i);
  }
  per_sample_ = static_cast<float>(s * s) * static_cast<float>(colour_.total()) /
                static_cast<float>(std::max<std::size_t>(1, samples_.size()));
}

template <typename F>
void BoxCut::split(F&& foreground, ColourPoints& fg, ColourPoints& bg) const {
  for (std::size_t i = 0; i < samples_.size(); i += fit_every_) {
    ColourPoints& to = foreground(i) ? fg : bg;
    to.c0.push_back(samples_.c0[i]);
    to.c1.push_back(samples_.c1[i]);
    to.c2.push_back(samples_.c2[i]);
  }
}

cv::Mat BoxCut::unaries(const ColourGmm& gmm) const {
  cv::Mat cost(colour_.size(), CV_32F, cv::Scalar(0));
  auto* c = cost.ptr<float>();
  for (const std::size_t i : box_samples_) {
    c[sample_cell_[i]] += per_sample_ * static_cast<float>(gmm.neg_log_density(cv::Vec3f(
                                            samples_.c0[i], samples_.c1[i], samples_.c2[i])));
  }
  return cost;
}

// One max-flow over the box's cells; cells outside the box are fixed background, so a Potts edge
// to one adds to the cell's cost of being foreground. Returns the box's cells, 255 = foreground.
cv::Mat BoxCut::cut_cells(const cv::Mat& fg_cost, const cv::Mat& bg_cost) const {
  const cv::Rect& b = cells_;
  cv::detail::GCGraph<float> graph(static_cast<unsigned>(b.area()),
                                   static_cast<unsigned>(8 * b.area()));
  for (int i = 0; i < b.area(); ++i)
    graph.addVtx();
  const auto id = [&](int x, int y) { return (y - b.y) * b.width + (x - b.x); };
  for (int y = b.y; y < b.y + b.height; ++y) {
    for (int x = b.x; x < b.x + b.width; ++x) {
      // The cost of labelling it background, and of labelling it foreground.
      const float source = bg_cost.at<float>(y, x);
      float sink = fg_cost.at<float>(y, x);
      for (int k = 0; k < 4; ++k) {
        for (const int sign : {1, -1}) {
          const int u = x + sign * kDx[k], v = y + sign * kDy[k];
          if (u < 0 || v < 0 || u >= weights_.cols || v >= weights_.rows) continue;
          const float w =
              sign > 0 ? weights_.at<cv::Vec4f>(y, x)[k] : weights_.at<cv::Vec4f>(v, u)[k];
          if (b.contains(cv::Point(u, v))) {
            if (sign > 0) graph.addEdges(id(x, y), id(u, v), w, w);
          } else {
            sink += w;
          }
        }
      }
      graph.addTermWeights(id(x, y), source, sink);
    }
  }
  graph.maxFlow();
  cv::Mat cells(b.size(), CV_8UC1);
  for (int i = 0; i < b.area(); ++i) {
    cells.at<std::uint8_t>(i / b.width, i % b.width) = graph.inSourceSegment(i) ? 255 : 0;
  }
  return cells;
}

cv::Mat BoxCut::cut() const {
  cv::Mat label(colour_.size(), CV_8UC1, cv::Scalar(0));  // 255 = foreground
  label(cells_).setTo(255);
  if (static_cast<int>(colour_.total()) - cells_.area() < 4 * o_.gmm_components) return {};
  ColourGmm fg(o_.gmm_components, o_.gmm_variance_floor);
  ColourGmm bg(o_.gmm_components, o_.gmm_variance_floor);
  for (int i = 0; i < o_.cut_iterations; ++i) {
    ColourPoints f, b;
    split([&](std::size_t k) { return label.ptr<std::uint8_t>()[sample_cell_[k]] != 0; }, f, b);
    if (f.size() == 0) break;
    if (i == 0) {
      fg.initialise(f);
      bg.initialise(b);
    } else {
      fg.refit(f);
      bg.refit(b);
    }
    cut_cells(unaries(fg), unaries(bg)).copyTo(label(cells_));
  }
  cv::Mat up;
  cv::resize(label, up, label.size() * scale_, 0, 0, cv::INTER_NEAREST);
  cv::Mat mask(image_size_, CV_8UC1, cv::Scalar(0));
  const cv::Rect placed = cv::Rect(origin_, up.size()) & box_;
  up(placed - origin_).copyTo(mask(placed));
  return mask;
}

// The box's cells of a full-resolution mask, by majority; the rest background.
cv::Mat BoxCut::cells_of(const cv::Mat& mask) const {
  cv::Mat f;
  mask(cv::Rect(origin_, colour_.size() * scale_)).convertTo(f, CV_32F);
  cv::Mat small;
  cv::resize(f, small, colour_.size(), 0, 0, cv::INTER_AREA);
  cv::Mat label(colour_.size(), CV_8UC1, cv::Scalar(0));
  label(cells_).setTo(255, small(cells_) > 127.5);
  return label;
}

double BoxCut::energy(const cv::Mat& mask) const {
  const cv::Mat label = cells_of(mask);
  ColourGmm fg(o_.gmm_components, o_.gmm_variance_floor);
  ColourGmm bg(o_.gmm_components, o_.gmm_variance_floor);
  ColourPoints f, b;
  split([&](std::size_t k) { return mask.at<std::uint8_t>(sample_pixel_[k]) != 0; }, f, b);
  fg.initialise(f);
  bg.initialise(b);
  for (int i = 0; i < o_.energy_refits; ++i) {
    fg.refit(f);
    bg.refit(b);
  }
  // Each of the box's samples under its own side's mixture (the side the fit gave it), so a
  // boundary cell is not charged for its other side's pixels; the Potts term on the cells.
  double e = 0;
  for (const std::size_t i : box_samples_) {
    const cv::Vec3f c(samples_.c0[i], samples_.c1[i], samples_.c2[i]);
    e += per_sample_ * (mask.at<std::uint8_t>(sample_pixel_[i]) != 0 ? fg : bg).neg_log_density(c);
  }
  for (int y = 0; y < colour_.rows; ++y) {
    for (int x = 0; x < colour_.cols; ++x) {
      const bool in = label.at<std::uint8_t>(y, x) != 0;
      for (int k = 0; k < 4; ++k) {
        const int u = x + kDx[k], v = y + kDy[k];
        if (u < 0 || v < 0 || u >= label.cols || v >= label.rows) continue;
        if ((label.at<std::uint8_t>(v, u) != 0) != in) e += weights_.at<cv::Vec4f>(y, x)[k];
      }
    }
  }
  return e;
}

}  // namespace easel::perception::detail
