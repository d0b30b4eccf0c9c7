#include "grid_cut.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc/detail/gcgraph.hpp>

namespace easel::perception::detail {

cv::Mat potts_weights(const cv::Mat& colour, const cv::Rect& r, double smoothness, int scale) {
  const auto each_pair = [&](auto&& f) {
    for (int y = r.y; y < r.y + r.height; ++y) {
      for (int x = r.x; x < r.x + r.width; ++x) {
        for (int k = 0; k < 4; ++k) {
          const int u = x + kDx[k], v = y + kDy[k];
          if (!r.contains(cv::Point(u, v))) {
            continue;
          }
          const cv::Vec3f d = colour.at<cv::Vec3f>(y, x) - colour.at<cv::Vec3f>(v, u);
          f(x, y, k, d.dot(d));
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
  cv::Mat w(colour.size(), CV_32FC4, cv::Scalar::all(0));
  each_pair([&](int x, int y, int k, float d2) {
    const double distance = k < 2 ? 1.0 : std::sqrt(2.0);
    w.at<cv::Vec4f>(y, x)[k] =
        static_cast<float>(smoothness * scale * std::exp(-beta * d2) / distance);
  });
  return w;
}

cv::Mat cut_grid(const cv::Mat& fixed, const cv::Mat& weights, const cv::Mat& fg_cost,
                 const cv::Mat& bg_cost) {
  cv::Mat id(fixed.size(), CV_32S, cv::Scalar(-1));
  int n = 0;
  for (int i = 0; i < static_cast<int>(fixed.total()); ++i) {
    if (fixed.ptr<std::uint8_t>()[i] == kFreeCell) {
      id.ptr<int>()[i] = n++;
    }
  }
  cv::detail::GCGraph<float> graph(static_cast<unsigned>(n), static_cast<unsigned>(8 * n));
  for (int i = 0; i < n; ++i) {
    graph.addVtx();
  }
  for (int y = 0; y < fixed.rows; ++y) {
    for (int x = 0; x < fixed.cols; ++x) {
      const int me = id.at<int>(y, x);
      if (me < 0) {
        continue;
      }
      float source = bg_cost.at<float>(y, x);  // the cost of labelling it background
      float sink = fg_cost.at<float>(y, x);    // ... and foreground
      for (int k = 0; k < 4; ++k) {
        for (const int sign : {1, -1}) {
          const int u = x + sign * kDx[k], v = y + sign * kDy[k];
          if (u < 0 || v < 0 || u >= fixed.cols || v >= fixed.rows) {
            continue;
          }
          const float w =
              sign > 0 ? weights.at<cv::Vec4f>(y, x)[k] : weights.at<cv::Vec4f>(v, u)[k];
          const std::uint8_t other = fixed.at<std::uint8_t>(v, u);
          if (other == kFixedForeground) {
            source += w;
          } else if (other == kFixedBackground) {
            sink += w;
          } else if (sign > 0) {
            graph.addEdges(me, id.at<int>(v, u), w, w);
          }
        }
      }
      graph.addTermWeights(me, source, sink);
    }
  }
  graph.maxFlow();
  cv::Mat label(fixed.size(), CV_8UC1, cv::Scalar(0));
  for (int i = 0; i < static_cast<int>(fixed.total()); ++i) {
    const std::uint8_t f = fixed.ptr<std::uint8_t>()[i];
    const bool in =
        f == kFreeCell ? graph.inSourceSegment(id.ptr<int>()[i]) : f == kFixedForeground;
    label.ptr<std::uint8_t>()[i] = in ? 255 : 0;
  }
  return label;
}

double boundary_energy(const cv::Mat& label, const cv::Mat& weights) {
  double e = 0;
  for (int y = 0; y < label.rows; ++y) {
    for (int x = 0; x < label.cols; ++x) {
      const bool in = label.at<std::uint8_t>(y, x) != 0;
      for (int k = 0; k < 4; ++k) {
        const int u = x + kDx[k], v = y + kDy[k];
        if (u < 0 || u >= label.cols || v >= label.rows) {
          continue;
        }
        if ((label.at<std::uint8_t>(v, u) != 0) != in) {
          e += weights.at<cv::Vec4f>(y, x)[k];
        }
      }
    }
  }
  return e;
}

GridSamples::GridSamples(const cv::Mat& image_bgr, cv::Point origin, int scale, cv::Size grid,
                         const cv::Rect& scored, int fit_samples)
    : grid_(grid) {
  const int s = scale;
  const std::vector<int> offsets =
      s == 1 ? std::vector<int>{0} : std::vector<int>{s / 4, (3 * s) / 4};
  for (int cy = 0; cy < grid.height; ++cy) {
    for (const int oy : offsets) {
      const int y = std::min(origin.y + cy * s + oy, image_bgr.rows - 1);
      const auto* row = image_bgr.ptr<cv::Vec3b>(y);
      for (int cx = 0; cx < grid.width; ++cx) {
        for (const int ox : offsets) {
          const int x = std::min(origin.x + cx * s + ox, image_bgr.cols - 1);
          samples_.c0.push_back(row[x][0]);
          samples_.c1.push_back(row[x][1]);
          samples_.c2.push_back(row[x][2]);
          cell_.push_back(cy * grid.width + cx);
          pixel_.emplace_back(x, y);
          if (scored.contains(cv::Point(cx, cy))) {
            scored_.push_back(cell_.size() - 1);
          }
        }
      }
    }
  }
  fit_every_ = std::max<std::size_t>(
      1, samples_.size() / static_cast<std::size_t>(std::max(1, fit_samples)));
  per_sample_ = static_cast<float>(s * s) * static_cast<float>(grid.area()) /
                static_cast<float>(std::max<std::size_t>(1, samples_.size()));
}

template <typename F>
void GridSamples::split(F&& foreground, ColourPoints& fg, ColourPoints& bg) const {
  for (std::size_t i = 0; i < samples_.size(); i += fit_every_) {
    ColourPoints& to = foreground(i) ? fg : bg;
    to.c0.push_back(samples_.c0[i]);
    to.c1.push_back(samples_.c1[i]);
    to.c2.push_back(samples_.c2[i]);
  }
}

void GridSamples::split_by_cells(const cv::Mat& cells, ColourPoints& fg, ColourPoints& bg) const {
  split([&](std::size_t i) { return cells.ptr<std::uint8_t>()[cell_[i]] != 0; }, fg, bg);
}

void GridSamples::split_by_pixels(const cv::Mat& mask, ColourPoints& fg, ColourPoints& bg) const {
  split([&](std::size_t i) { return mask.at<std::uint8_t>(pixel_[i]) != 0; }, fg, bg);
}

cv::Mat GridSamples::unaries(const ColourGmm& gmm) const {
  cv::Mat cost(grid_, CV_32F, cv::Scalar(0));
  auto* c = cost.ptr<float>();
  for (const std::size_t i : scored_) {
    c[cell_[i]] += per_sample_ * static_cast<float>(gmm.neg_log_density(
                                     cv::Vec3f(samples_.c0[i], samples_.c1[i], samples_.c2[i])));
  }
  return cost;
}

double GridSamples::data_energy(const cv::Mat& mask, const ColourGmm& fg,
                                const ColourGmm& bg) const {
  double e = 0;
  for (const std::size_t i : scored_) {
    const cv::Vec3f c(samples_.c0[i], samples_.c1[i], samples_.c2[i]);
    e += per_sample_ * (mask.at<std::uint8_t>(pixel_[i]) != 0 ? fg : bg).neg_log_density(c);
  }
  return e;
}

}  // namespace easel::perception::detail
