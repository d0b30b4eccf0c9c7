// Global colour models: Lab histograms of each class, smoothed so that colours a few bins away from
// the samples still get some probability (the band's colours are never exactly the sure ones).

#include <cmath>

#include "segmentation/workspace.hpp"

namespace easel::perception::cifs {
namespace {

int bin_of(const cv::Vec3f& c, int bins) {
  auto q = [bins](float v, float lo, float hi) {
    const int b = static_cast<int>((v - lo) / (hi - lo) * static_cast<float>(bins));
    return std::clamp(b, 0, bins - 1);
  };
  return (q(c[0], 0.F, 100.F) * bins + q(c[1], -128.F, 128.F)) * bins + q(c[2], -128.F, 128.F);
}

// One 3×3×3 box pass, separable, clamped at the cube's faces.
std::vector<double> box_smooth(const std::vector<double>& h, int bins) {
  std::vector<double> a = h;
  std::vector<double> b(h.size());
  const int strides[3] = {bins * bins, bins, 1};
  for (const int stride : strides) {
    for (int i = 0; i < static_cast<int>(a.size()); ++i) {
      const int coord = (i / stride) % bins;
      double s = a[static_cast<std::size_t>(i)];
      if (coord > 0) s += a[static_cast<std::size_t>(i - stride)];
      if (coord + 1 < bins) s += a[static_cast<std::size_t>(i + stride)];
      b[static_cast<std::size_t>(i)] = s;
    }
    std::swap(a, b);
  }
  return a;
}

}  // namespace

void estimate_llr(Workspace& ws, int bins, const std::vector<std::uint8_t>& model_pixels) {
  const std::size_t cells = static_cast<std::size_t>(bins) * bins * bins;
  std::vector<double> hf(cells, 0.0), hb(cells, 0.0);
  std::vector<int> bin(static_cast<std::size_t>(ws.size()));
  double nf = 0, nb = 0;
  for (int p = 0; p < ws.size(); ++p) {
    const int k = bin_of(ws.lab[static_cast<std::size_t>(p)], bins);
    bin[static_cast<std::size_t>(p)] = k;
    if (!model_pixels.empty() && model_pixels[static_cast<std::size_t>(p)] == 0) continue;
    const auto l = ws.label[static_cast<std::size_t>(p)];
    if (l == kForeground) {
      hf[static_cast<std::size_t>(k)] += 1;
      nf += 1;
    } else if (l == kBackground) {
      hb[static_cast<std::size_t>(k)] += 1;
      nb += 1;
    }
  }
  hf = box_smooth(hf, bins);
  hb = box_smooth(hb, bins);
  // The floor is one sample's worth of mass spread over the whole cube, so an unseen colour is
  // "unlikely" rather than "impossible" and the LLR stays bounded.
  const double ef = 1.0 / (static_cast<double>(cells) * std::max(nf, 1.0));
  const double eb = 1.0 / (static_cast<double>(cells) * std::max(nb, 1.0));
  std::vector<float> table(cells);
  for (std::size_t i = 0; i < cells; ++i) {
    const double pf = hf[i] / (27.0 * std::max(nf, 1.0)) + ef;
    const double pb = hb[i] / (27.0 * std::max(nb, 1.0)) + eb;
    table[i] = static_cast<float>(std::log(pf) - std::log(pb));
  }
  ws.llr.resize(static_cast<std::size_t>(ws.size()));
  for (int p = 0; p < ws.size(); ++p) {
    ws.llr[static_cast<std::size_t>(p)] =
        table[static_cast<std::size_t>(bin[static_cast<std::size_t>(p)])];
  }
}

}  // namespace easel::perception::cifs
