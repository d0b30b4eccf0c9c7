#include "box_cut.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/imgproc/detail/gcgraph.hpp>

namespace easel::perception::detail {
namespace {

constexpr int kDx[4] = {1, 0, 1, -1};
constexpr int kDy[4] = {0, 1, 1, 1};

float squared(const cv::Vec3f& a, const cv::Vec3f& b) {
  const cv::Vec3f d = a - b;
  return d.dot(d);
}

}  // namespace

BoxCutGrid make_box_grid(const cv::Mat& image_bgr, const cv::Rect& box, int scale,
                         double smoothness) {
  BoxCutGrid g;
  g.scale = scale;
  g.box = box;
  const int cw = (box.width + scale - 1) / scale, ch = (box.height + scale - 1) / scale;
  g.cells = cv::Rect(1, 1, cw, ch);
  const int cols = cw + 2, rows = ch + 2;
  cv::Mat sum(rows, cols, CV_32FC3, cv::Scalar::all(0));
  cv::Mat count(rows, cols, CV_32F, cv::Scalar(0));
  const cv::Rect outer = cv::Rect(box.x - scale, box.y - scale, cols * scale, rows * scale) &
                         cv::Rect(cv::Point(), image_bgr.size());
  for (int y = outer.y; y < outer.y + outer.height; ++y) {
    const auto* row = image_bgr.ptr<cv::Vec3b>(y);
    const int cy = (y - box.y + scale) / scale;
    auto* s = sum.ptr<cv::Vec3f>(cy);
    auto* n = count.ptr<float>(cy);
    for (int x = outer.x; x < outer.x + outer.width; ++x) {
      const int cx = (x - box.x + scale) / scale;
      s[cx] += cv::Vec3f(row[x][0], row[x][1], row[x][2]);
      n[cx] += 1.F;
    }
  }
  g.colour = cv::Mat(rows, cols, CV_32FC3, cv::Scalar::all(0));
  g.valid = count > 0;
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      const float n = count.at<float>(y, x);
      if (n > 0) g.colour.at<cv::Vec3f>(y, x) = sum.at<cv::Vec3f>(y, x) / n;
    }
  }
  const auto each_pair = [&](auto&& f) {
    for (int y = 0; y < rows; ++y) {
      for (int x = 0; x < cols; ++x) {
        if (g.valid.at<std::uint8_t>(y, x) == 0) continue;
        for (int k = 0; k < 4; ++k) {
          const int u = x + kDx[k], v = y + kDy[k];
          if (u < 0 || u >= cols || v >= rows || g.valid.at<std::uint8_t>(v, u) == 0) continue;
          f(x, y, k, squared(g.colour.at<cv::Vec3f>(y, x), g.colour.at<cv::Vec3f>(v, u)));
        }
      }
    }
  };
  double total = 0;
  long pairs = 0;
  each_pair([&](int, int, int, float d2) {
    total += d2;
    ++pairs;
  });
  const double beta = total > 0 ? static_cast<double>(pairs) / (2 * total) : 0.0;
  g.weights = cv::Mat(rows, cols, CV_32FC4, cv::Scalar::all(0));
  each_pair([&](int x, int y, int k, float d2) {
    const double distance = k < 2 ? 1.0 : std::sqrt(2.0);
    g.weights.at<cv::Vec4f>(y, x)[k] =
        static_cast<float>(smoothness * scale * std::exp(-beta * d2) / distance);
  });
  return g;
}

cv::Mat box_cut(const BoxCutGrid& g, const cv::Mat& llr, cv::Size image_size) {
  const cv::Rect& c = g.cells;
  const int s = g.scale;
  cv::Mat sums(c.size(), CV_32F, cv::Scalar(0));
  for (int y = g.box.y; y < g.box.y + g.box.height; ++y) {
    const auto* row = llr.ptr<float>(y);
    auto* out = sums.ptr<float>((y - g.box.y) / s);
    for (int x = g.box.x; x < g.box.x + g.box.width; ++x) {
      out[(x - g.box.x) / s] += row[x];
    }
  }
  cv::detail::GCGraph<float> graph(static_cast<unsigned>(c.area()),
                                   static_cast<unsigned>(8 * c.area()));
  for (int i = 0; i < c.area(); ++i) {
    graph.addVtx();
  }
  const auto id = [&](int x, int y) { return (y - c.y) * c.width + (x - c.x); };
  for (int y = c.y; y < c.y + c.height; ++y) {
    for (int x = c.x; x < c.x + c.width; ++x) {
      const float u = sums.at<float>(y - c.y, x - c.x);
      const float source = std::max(0.F, u);
      float sink = std::max(0.F, -u);
      for (int k = 0; k < 4; ++k) {
        for (const int sign : {1, -1}) {
          const int u2 = x + sign * kDx[k], v2 = y + sign * kDy[k];
          if (u2 < 0 || v2 < 0 || u2 >= g.weights.cols || v2 >= g.weights.rows) continue;
          const float w =
              sign > 0 ? g.weights.at<cv::Vec4f>(y, x)[k] : g.weights.at<cv::Vec4f>(v2, u2)[k];
          if (c.contains(cv::Point(u2, v2))) {
            if (sign > 0) graph.addEdges(id(x, y), id(u2, v2), w, w);
          } else {
            sink += w;
          }
        }
      }
      graph.addTermWeights(id(x, y), source, sink);
    }
  }
  graph.maxFlow();
  cv::Mat cells(c.size(), CV_8UC1);
  for (int y = 0; y < c.height; ++y) {
    for (int x = 0; x < c.width; ++x) {
      cells.at<std::uint8_t>(y, x) = graph.inSourceSegment(y * c.width + x) ? 255 : 0;
    }
  }
  cv::Mat mask(image_size, CV_8UC1, cv::Scalar(0));
  cv::Mat up;
  cv::resize(cells, up, cv::Size(c.width * s, c.height * s), 0, 0, cv::INTER_NEAREST);
  up(cv::Rect(0, 0, g.box.width, g.box.height)).copyTo(mask(g.box));
  return mask;
}

}  // namespace easel::perception::detail
