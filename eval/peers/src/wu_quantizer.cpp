// Wu's colour quantizer, written from the algorithm's description (ALGORITHMS.md §5.5): a 33³ table
// of count, per-channel sums and sum of squares over 5-bit cells, made cumulative so that any box's
// moments are an 8-term inclusion–exclusion; then repeatedly cut the box with the largest variance
// at the plane that maximises the children's summed ‖mean‖²·weight.

#include <array>
#include <stdexcept>
#include <string>

#include "easel/peers/colour_peers.hpp"

namespace easel::peers {
namespace {

constexpr int kSide = 33;
constexpr int kCells = kSide * kSide * kSide;

inline int cell(int r, int g, int b) {
  return (r * kSide + g) * kSide + b;
}

struct Moments {
  std::vector<long long> w, r, g, b;
  std::vector<double> m2;
  Moments() : w(kCells), r(kCells), g(kCells), b(kCells), m2(kCells) {}
};

struct Box {
  int r0, r1, g0, g1, b0, b1;  // lower bounds exclusive, upper inclusive
  int volume() const { return (r1 - r0) * (g1 - g0) * (b1 - b0); }
};

template <typename T>
T volume(const Box& c, const std::vector<T>& m) {
  return m[cell(c.r1, c.g1, c.b1)] - m[cell(c.r1, c.g1, c.b0)] - m[cell(c.r1, c.g0, c.b1)] +
         m[cell(c.r1, c.g0, c.b0)] - m[cell(c.r0, c.g1, c.b1)] + m[cell(c.r0, c.g1, c.b0)] +
         m[cell(c.r0, c.g0, c.b1)] - m[cell(c.r0, c.g0, c.b0)];
}

// A box's moment on the low side of the plane `dir = pos` is bottom(dir) + top(dir, pos).
template <typename T>
T bottom(const Box& c, int dir, const std::vector<T>& m) {
  switch (dir) {
    case 0:
      return -m[cell(c.r0, c.g1, c.b1)] + m[cell(c.r0, c.g1, c.b0)] + m[cell(c.r0, c.g0, c.b1)] -
             m[cell(c.r0, c.g0, c.b0)];
    case 1:
      return -m[cell(c.r1, c.g0, c.b1)] + m[cell(c.r1, c.g0, c.b0)] + m[cell(c.r0, c.g0, c.b1)] -
             m[cell(c.r0, c.g0, c.b0)];
    default:
      return -m[cell(c.r1, c.g1, c.b0)] + m[cell(c.r1, c.g0, c.b0)] + m[cell(c.r0, c.g1, c.b0)] -
             m[cell(c.r0, c.g0, c.b0)];
  }
}

template <typename T>
T top(const Box& c, int dir, int pos, const std::vector<T>& m) {
  switch (dir) {
    case 0:
      return m[cell(pos, c.g1, c.b1)] - m[cell(pos, c.g1, c.b0)] - m[cell(pos, c.g0, c.b1)] +
             m[cell(pos, c.g0, c.b0)];
    case 1:
      return m[cell(c.r1, pos, c.b1)] - m[cell(c.r1, pos, c.b0)] - m[cell(c.r0, pos, c.b1)] +
             m[cell(c.r0, pos, c.b0)];
    default:
      return m[cell(c.r1, c.g1, pos)] - m[cell(c.r1, c.g0, pos)] - m[cell(c.r0, c.g1, pos)] +
             m[cell(c.r0, c.g0, pos)];
  }
}

double variance(const Box& c, const Moments& m) {
  const double dr = static_cast<double>(volume(c, m.r));
  const double dg = static_cast<double>(volume(c, m.g));
  const double db = static_cast<double>(volume(c, m.b));
  const double w = static_cast<double>(volume(c, m.w));
  return volume(c, m.m2) - (dr * dr + dg * dg + db * db) / w;
}

struct BestCut {
  double score = 0.0;
  int position = -1;
};

BestCut maximize(const Box& c, int dir, int first, int last, const Moments& m, long long whole_r,
                 long long whole_g, long long whole_b, long long whole_w) {
  const long long base_r = bottom(c, dir, m.r);
  const long long base_g = bottom(c, dir, m.g);
  const long long base_b = bottom(c, dir, m.b);
  const long long base_w = bottom(c, dir, m.w);
  BestCut best;
  for (int i = first; i < last; ++i) {
    const long long hr = base_r + top(c, dir, i, m.r);
    const long long hg = base_g + top(c, dir, i, m.g);
    const long long hb = base_b + top(c, dir, i, m.b);
    const long long hw = base_w + top(c, dir, i, m.w);
    if (hw == 0) continue;
    const long long rw = whole_w - hw;
    if (rw == 0) continue;
    const double lo = (static_cast<double>(hr) * hr + static_cast<double>(hg) * hg +
                       static_cast<double>(hb) * hb) /
                      static_cast<double>(hw);
    const double rr = static_cast<double>(whole_r - hr);
    const double rg = static_cast<double>(whole_g - hg);
    const double rb = static_cast<double>(whole_b - hb);
    const double hi = (rr * rr + rg * rg + rb * rb) / static_cast<double>(rw);
    if (lo + hi > best.score) best = {lo + hi, i};
  }
  return best;
}

bool cut(Box& a, Box& b, const Moments& m) {
  const long long wr = volume(a, m.r);
  const long long wg = volume(a, m.g);
  const long long wb = volume(a, m.b);
  const long long ww = volume(a, m.w);
  const BestCut cr = maximize(a, 0, a.r0 + 1, a.r1, m, wr, wg, wb, ww);
  const BestCut cg = maximize(a, 1, a.g0 + 1, a.g1, m, wr, wg, wb, ww);
  const BestCut cb = maximize(a, 2, a.b0 + 1, a.b1, m, wr, wg, wb, ww);
  int dir = 2;
  if (cr.score >= cg.score && cr.score >= cb.score) {
    dir = 0;
    if (cr.position < 0) return false;  // the box cannot be split
  } else if (cg.score >= cr.score && cg.score >= cb.score) {
    dir = 1;
  }
  b = a;
  if (dir == 0) {
    b.r0 = a.r1 = cr.position;
  } else if (dir == 1) {
    b.g0 = a.g1 = cg.position;
  } else {
    b.b0 = a.b1 = cb.position;
  }
  return true;
}

}  // namespace

QuantizedImage wu_quantize(const cv::Mat& bgr, int k, bool nearest_remap) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw std::invalid_argument("wu_quantize: needs 8-bit BGR");
  if (k < 1 || k > 256) throw std::invalid_argument("wu_quantize: k must be in 1..256");
  Moments m;
  QuantizedImage out;
  out.labels.resize(bgr.total());
  std::vector<int> pixel_cell(bgr.total());
  // Squares of 0..255 once, so the histogram loop is adds and lookups.
  std::array<int, 256> sq{};
  for (int i = 0; i < 256; ++i)
    sq[static_cast<std::size_t>(i)] = i * i;
  std::size_t p = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* row = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x, ++p) {
      const int b = row[x][0], g = row[x][1], r = row[x][2];
      const int c = cell((r >> 3) + 1, (g >> 3) + 1, (b >> 3) + 1);
      pixel_cell[p] = c;
      ++m.w[c];
      m.r[c] += r;
      m.g[c] += g;
      m.b[c] += b;
      m.m2[c] += sq[r] + sq[g] + sq[b];
    }
  }
  // Cumulative moments: m[r][g][b] = sum over all cells ≤ (r, g, b).
  for (int r = 1; r < kSide; ++r) {
    std::array<long long, kSide> aw{}, ar{}, ag{}, ab{};
    std::array<double, kSide> a2{};
    for (int g = 1; g < kSide; ++g) {
      long long lw = 0, lr = 0, lg = 0, lb = 0;
      double l2 = 0;
      for (int b = 1; b < kSide; ++b) {
        const int c = cell(r, g, b);
        lw += m.w[c];
        lr += m.r[c];
        lg += m.g[c];
        lb += m.b[c];
        l2 += m.m2[c];
        aw[b] += lw;
        ar[b] += lr;
        ag[b] += lg;
        ab[b] += lb;
        a2[b] += l2;
        const int below = cell(r - 1, g, b);
        m.w[c] = m.w[below] + aw[b];
        m.r[c] = m.r[below] + ar[b];
        m.g[c] = m.g[below] + ag[b];
        m.b[c] = m.b[below] + ab[b];
        m.m2[c] = m.m2[below] + a2[b];
      }
    }
  }
  std::vector<Box> boxes(static_cast<std::size_t>(k));
  std::vector<double> var(static_cast<std::size_t>(k), 0.0);
  boxes[0] = {0, 32, 0, 32, 0, 32};
  int count = 1;
  int next = 0;
  for (int i = 1; i < k; ++i) {
    if (cut(boxes[static_cast<std::size_t>(next)], boxes[static_cast<std::size_t>(i)], m)) {
      var[static_cast<std::size_t>(next)] = boxes[static_cast<std::size_t>(next)].volume() > 1
                                                ? variance(boxes[static_cast<std::size_t>(next)], m)
                                                : 0.0;
      var[static_cast<std::size_t>(i)] = boxes[static_cast<std::size_t>(i)].volume() > 1
                                             ? variance(boxes[static_cast<std::size_t>(i)], m)
                                             : 0.0;
      count = i + 1;
    } else {
      var[static_cast<std::size_t>(next)] = 0.0;  // this box cannot be split; try another
      --i;
    }
    next = 0;
    double best = var[0];
    for (int j = 1; j <= i; ++j) {
      if (var[static_cast<std::size_t>(j)] > best) {
        best = var[static_cast<std::size_t>(j)];
        next = j;
      }
    }
    if (best <= 0.0) break;
  }
  std::vector<std::uint8_t> tag(kCells, 0);
  for (int i = 0; i < count; ++i) {
    const Box& c = boxes[static_cast<std::size_t>(i)];
    const long long w = volume(c, m.w);
    cv::Vec3b colour(0, 0, 0);
    if (w > 0) {
      colour = {static_cast<uchar>((volume(c, m.b) + w / 2) / w),
                static_cast<uchar>((volume(c, m.g) + w / 2) / w),
                static_cast<uchar>((volume(c, m.r) + w / 2) / w)};
    }
    out.palette_bgr.push_back(colour);
    for (int r = c.r0 + 1; r <= c.r1; ++r) {
      for (int g = c.g0 + 1; g <= c.g1; ++g) {
        for (int b = c.b0 + 1; b <= c.b1; ++b)
          tag[static_cast<std::size_t>(cell(r, g, b))] = static_cast<std::uint8_t>(i);
      }
    }
  }
  if (!nearest_remap) {
    for (std::size_t i = 0; i < pixel_cell.size(); ++i)
      out.labels[i] = tag[static_cast<std::size_t>(pixel_cell[i])];
    return out;
  }
  const perception::ClusteringInput in =
      perception::make_clustering_input(bgr, cv::Mat(), perception::ClusteringSpace::kRgb);
  std::vector<perception::ColourVec> centres;
  for (const auto& c : out.palette_bgr) {
    centres.push_back(
        {static_cast<float>(c[2]), static_cast<float>(c[1]), static_cast<float>(c[0])});
  }
  perception::assign_nearest(in.points, centres, out.labels);
  return out;
}

}  // namespace easel::peers
