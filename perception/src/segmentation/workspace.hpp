#pragma once
// Private working state of one CIFS run, shared by the steps in this folder.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <new>
#include <opencv2/core.hpp>
#include <utility>
#include <vector>

namespace easel::perception::cifs {

enum Label : std::uint8_t { kUnknown = 0, kForeground = 1, kBackground = 2 };
inline constexpr std::uint8_t kNoState = 255;
inline constexpr float kInfinity = std::numeric_limits<float>::infinity();

[[nodiscard]] inline std::uint8_t other(std::uint8_t label) {
  return label == kForeground ? kBackground : kForeground;
}

/// A zero-initialised array from calloc: large ones come as untouched zero pages, so a 64³
/// histogram costs only the pages its colours touch (a std::vector would write all of it).
template <typename T>
class ZeroedBuffer {
 public:
  ZeroedBuffer() = default;
  explicit ZeroedBuffer(std::size_t n)
      : data_(static_cast<T*>(std::calloc(n, sizeof(T)))), size_(n) {
    if (data_ == nullptr) throw std::bad_alloc();
  }
  ZeroedBuffer(ZeroedBuffer&& o) noexcept
      : data_(std::exchange(o.data_, nullptr)), size_(o.size_) {}
  ZeroedBuffer& operator=(ZeroedBuffer&& o) noexcept {
    std::swap(data_, o.data_);
    std::swap(size_, o.size_);
    return *this;
  }
  ZeroedBuffer(const ZeroedBuffer&) = delete;
  ZeroedBuffer& operator=(const ZeroedBuffer&) = delete;
  ~ZeroedBuffer() { std::free(data_); }
  [[nodiscard]] T* data() { return data_; }
  [[nodiscard]] bool empty() const { return data_ == nullptr; }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
};

struct Workspace {
  int rows = 0;
  int cols = 0;
  const cv::Vec3f* lab = nullptr;   ///< per pixel, row-major (the caller's continuous Lab image)
  std::vector<float> edge;          ///< E(p) in [0, 1]
  std::vector<std::uint8_t> label;  ///< Label
  std::vector<std::uint8_t> state;  ///< PixelState value or kNoState
  std::vector<std::uint8_t> unknown_in_trimap;
  std::vector<int>
      unknown_pixels;             ///< indices of the trimap's unknown pixels (the only ones grown)
  std::vector<int> model_pixels;  ///< pixels feeding the colour models (empty = all)
  std::vector<int> bin;           ///< colour-histogram cell of each pixel (filled on first use)
  // Colour-model state, kept across iterations (see estimate_llr).
  ZeroedBuffer<float> hist_fg, hist_bg, llr_cache;
  ZeroedBuffer<int> llr_cache_stamp;
  std::vector<std::uint8_t> model_counted;
  double model_fg = 0, model_bg = 0;
  int llr_cache_epoch = 0;
  std::vector<float> llr;  ///< log P_F − log P_B of each pixel's colour; zero when unused
  /// Reference colour each labelled pixel hands on to the pixels grown from it: a running blend
  /// along the growth path, so a chain of small steps cannot drift across a soft boundary.
  std::vector<cv::Vec3f> reference;
  float reference_blend = 1.F;  ///< weight of the new pixel's own colour in its reference

  [[nodiscard]] int size() const { return rows * cols; }

  /// Calls f(q) for the in-image 8-neighbours of p.
  template <typename F>
  void for_each_neighbour8(int p, F&& f) const {
    const int y = p / cols;
    const int x = p - y * cols;
    for (int dy = -1; dy <= 1; ++dy) {
      const int yy = y + dy;
      if (yy < 0 || yy >= rows) continue;
      for (int dx = -1; dx <= 1; ++dx) {
        const int xx = x + dx;
        if ((dx == 0 && dy == 0) || xx < 0 || xx >= cols) continue;
        f(yy * cols + xx);
      }
    }
  }
  template <typename F>
  void for_each_neighbour4(int p, F&& f) const {
    const int y = p / cols;
    const int x = p - y * cols;
    if (y > 0) f(p - cols);
    if (y + 1 < rows) f(p + cols);
    if (x > 0) f(p - 1);
    if (x + 1 < cols) f(p + 1);
  }

  [[nodiscard]] float pair_edge(int p, int q) const { return std::max(edge[p], edge[q]); }
  /// ΔE between unlabelled p and the reference colour of labelled q.
  [[nodiscard]] float colour_distance(int p, int q) const {
    const cv::Vec3f d = lab[p] - reference[q];
    return std::sqrt(d.dot(d));
  }
  void inherit_reference(int p, int from) {
    reference[p] = (1.F - reference_blend) * reference[from] + reference_blend * lab[p];
  }
  /// How strongly the colour models speak against class c at p (0 when they favour it).
  [[nodiscard]] float against(int p, std::uint8_t c) const {
    if (llr.empty()) return 0.F;
    const float v = llr[p];
    return c == kForeground ? std::max(0.F, -v) : std::max(0.F, v);
  }
};

/// E(p): Sobel magnitude of the Gaussian-smoothed Lab image, max over channels, divided by its 99th
/// percentile and clipped to [0, 1]. `lab` is CV_32FC3.
[[nodiscard]] std::vector<float> edge_strength(const cv::Mat& lab, double sigma);

/// Smoothed Lab histograms of the labelled pixels of each class among ws.model_pixels; fills ws.llr
/// for the unknown pixels.
void estimate_llr(Workspace& ws, int bins, int smoothing);

struct LocalStep {
  float colour_threshold;  ///< ΔE
  float edge_gate;         ///< pair edge at or above blocks; +inf disables
  float ratio;
  float global_veto;  ///< reject when the colour models speak against the class by this LLR
};
/// Seeded region growing by local colour similarity; returns the number of pixels labelled.
int grow_local(Workspace& ws, const LocalStep& step);

/// Growth of frontier pixels whose colour-model LLR clearly favours the class of an unblocked
/// labelled neighbour; returns the number of pixels labelled.
int grow_global(Workspace& ws, float llr_threshold, float edge_gate);

/// Marks the still-unknown pixels next to labelled ones as edge_stop or ambiguous.
void record_stop_states(Workspace& ws, float edge_gate, float ratio);

/// Multi-cut: unknown 4-connected regions bordered by one class only, mostly across edges, whose
/// mean LLR favours the other class, are labelled as that class (state cut). Returns the regions
/// cut.
int cut_enclosed_regions(Workspace& ws, float edge_gate, float border_fraction,
                         float llr_threshold);

struct FinalPass {
  float local_weight;  ///< 1 normally, 0 in the no-local ablation
  float edge_weight;
  float global_weight;
};
/// Labels every remaining unknown pixel by a competitive flood from the labelled ones.
void resolve_remaining(Workspace& ws, const FinalPass& pass);

}  // namespace easel::perception::cifs
