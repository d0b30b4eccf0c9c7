#include "colour_cells.hpp"

#include <immintrin.h>

#include <algorithm>
#include <array>
#include <bit>
#include <stdexcept>

#define EASEL_AVX2 __attribute__((target("avx2")))

namespace easel::perception::detail {
namespace {

constexpr std::size_t kCells = std::size_t{1} << 18;

std::uint32_t key_of(const std::uint8_t* bgr) {
  return (static_cast<std::uint32_t>(bgr[2] >> 2) << 12) |
         (static_cast<std::uint32_t>(bgr[1] >> 2) << 6) | static_cast<std::uint32_t>(bgr[0] >> 2);
}

const std::uint8_t* pixel_at(const std::uint8_t* row, int x) {
  return row + std::ptrdiff_t{3} * x;
}

// The centre of a cell's range of levels (4q … 4q + 3) along one channel.
float centre_level(std::uint32_t key, int channel_shift) {
  return static_cast<float>(((key >> channel_shift) & 63U) * 4U) + 1.5F;
}

// Weights and mean colours of `cells` from per-cell sums {weight, R, G, B} (weighted sums). In
// double: pixel sums exceed a float's exact integers, and a flat colour must come back exactly.
template <typename T>
void set_means(ColourCells& cells, const std::vector<std::array<T, 4>>& sums) {
  const std::size_t m = sums.size();
  cells.weights.resize(m);
  cells.mean_r.resize(m);
  cells.mean_g.resize(m);
  cells.mean_b.resize(m);
  for (std::size_t i = 0; i < m; ++i) {
    const auto w = static_cast<double>(sums[i][0]);
    cells.weights[i] = static_cast<float>(w);
    cells.mean_r[i] = static_cast<float>(static_cast<double>(sums[i][1]) / w);
    cells.mean_g[i] = static_cast<float>(static_cast<double>(sums[i][2]) / w);
    cells.mean_b[i] = static_cast<float>(static_cast<double>(sums[i][3]) / w);
  }
}

class Binner {
 public:
  Binner(ColourCells& cells, std::size_t samples) : cells_(cells) {
    cells_.table.assign(kCells, 0U);
    table_ = cells_.table.data();
    const std::size_t most = std::min(samples, kCells);
    cells_.keys.reserve(most);
    sums_.reserve(most);
  }

  void sample(const std::uint8_t* bgr) {
    const std::uint32_t key = key_of(bgr);
    std::uint32_t slot = table_[key];
    if (slot == 0U) {
      cells_.keys.push_back(key);
      sums_.push_back({});
      slot = static_cast<std::uint32_t>(cells_.keys.size());
      table_[key] = slot;
    }
    std::array<std::uint64_t, 4>& s = sums_[slot - 1];
    ++s[0];
    s[1] += bgr[2];
    s[2] += bgr[1];
    s[3] += bgr[0];
  }

  // `probe` is the probe pixel (one of the samples), or null for the last sample.
  void finish(const std::uint8_t* probe) {
    if (cells_.keys.empty()) {
      throw std::invalid_argument("reduce_colours: the mask selects no pixel");
    }
    cells_.probe = probe != nullptr ? table_[key_of(probe)] - 1U : cells_.keys.size() - 1;
    set_means(cells_, sums_);
  }

 private:
  ColourCells& cells_;
  std::uint32_t* table_ = nullptr;
  // 64-bit: a cell of more than 16.8 M samples at level 255 would wrap 32 bits.
  std::vector<std::array<std::uint64_t, 4>> sums_;
};

// Keys of 8 consecutive BGR pixels' label cells; reads 28 bytes from p (4 past the 8th pixel).
EASEL_AVX2 inline __m256i label_keys8(const std::uint8_t* p) {
  const __m128i lo = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  const __m128i hi = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 12));
  const __m256i both = _mm256_inserti128_si256(_mm256_castsi128_si256(lo), hi, 1);
  // Each 32-bit lane gets one pixel as B | G << 8 | R << 16.
  const __m256i spread = _mm256_shuffle_epi8(
      both, _mm256_setr_epi8(0, 1, 2, -1, 3, 4, 5, -1, 6, 7, 8, -1, 9, 10, 11, -1, 0, 1, 2, -1, 3,
                             4, 5, -1, 6, 7, 8, -1, 9, 10, 11, -1));
  // The six high bits of each byte, then packed to R << 12 | G << 6 | B.
  const __m256i high = _mm256_and_si256(_mm256_srli_epi32(spread, 2), _mm256_set1_epi32(0x3F3F3F));
  return _mm256_or_si256(
      _mm256_and_si256(high, _mm256_set1_epi32(0x3F)),
      _mm256_or_si256(_mm256_and_si256(_mm256_srli_epi32(high, 2), _mm256_set1_epi32(0xFC0)),
                      _mm256_and_si256(_mm256_srli_epi32(high, 4), _mm256_set1_epi32(0x3F000))));
}

// The label table: 16 bits per cell (half the L2 footprint of 32), 0 = not labelled, kPending =
// met by the pass and queued, else 1 + the label. Padded by one entry so that the 32-bit gather of
// the last entry stays inside.
using LabelTable = std::vector<std::uint16_t>;
constexpr std::uint16_t kPendingLabel = 0xFFFFU;

// Pixels whose cell has no label yet: queued for the batch after the pass.
struct Misses {
  LabelTable& table;
  std::vector<std::uint32_t> cells;  // cells to label
  std::vector<std::size_t> pixels;   // labels to patch
  void note(std::uint32_t key, std::size_t j) {
    if (table[key] == 0U) {
      table[key] = kPendingLabel;
      cells.push_back(key);
    }
    pixels.push_back(j);
  }
};

// Whole image, no mask, continuous rows; returns where the scalar tail starts. The pass itself has
// no data-dependent branch (a block with a missed cell would mispredict and stall the gathers
// behind it): each block's miss lanes go to a byte array, and the blocks with misses are handled
// after the pass.
EASEL_AVX2 std::size_t label_flat_avx2(const std::uint8_t* px, std::size_t n, Misses& misses,
                                       std::uint8_t* labels) {
  const int* table = reinterpret_cast<const int*>(misses.table.data());
  const __m256i one = _mm256_set1_epi32(1);
  const __m256i low16 = _mm256_set1_epi32(0xFFFF);
  const __m256i not_a_label = _mm256_set1_epi32(~0xFF);
  const std::size_t blocks = n >= 10 ? (n - 10) / 8 + 1 : 0;
  std::vector<std::uint8_t> missed(blocks);
  for (std::size_t block = 0; block < blocks; ++block) {
    const std::size_t i = 8 * block;
    const __m256i k = label_keys8(px + 3 * i);
    const __m256i entry = _mm256_and_si256(_mm256_i32gather_epi32(table, k, 2), low16);
    const __m256i l = _mm256_sub_epi32(entry, one);
    const __m256i bad =
        _mm256_cmpgt_epi32(_mm256_and_si256(l, not_a_label), _mm256_setzero_si256());
    const __m256i negative = _mm256_cmpgt_epi32(_mm256_setzero_si256(), l);
    missed[block] = static_cast<std::uint8_t>(
        _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_or_si256(bad, negative))));
    __m128i packed = _mm_packus_epi32(_mm256_castsi256_si128(l), _mm256_extracti128_si256(l, 1));
    packed = _mm_packus_epi16(packed, packed);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(labels + i), packed);
  }
  // The blocks with misses, listed without a branch per block.
  std::vector<std::uint32_t> listed(blocks);
  std::size_t count = 0;
  for (std::size_t block = 0; block < blocks; ++block) {
    listed[count] = static_cast<std::uint32_t>(block);
    count += missed[block] != 0 ? 1 : 0;
  }
  for (std::size_t b = 0; b < count; ++b) {
    const std::size_t i = 8 * std::size_t{listed[b]};
    for (unsigned lanes = missed[listed[b]]; lanes != 0U; lanes &= lanes - 1U) {
      const auto lane = static_cast<std::size_t>(std::countr_zero(lanes));
      misses.note(key_of(px + 3 * (i + lane)), i + lane);
    }
  }
  return 8 * blocks;
}

bool avx2() {
  static const bool supported = __builtin_cpu_supports("avx2") != 0;
  return supported;
}

void label_centres(const std::vector<std::uint32_t>& keys, const LevelLabeller& nearest,
                   std::vector<std::uint8_t>& out) {
  const std::size_t n = keys.size();
  std::vector<float> r(n), g(n), b(n);
  for (std::size_t i = 0; i < n; ++i) {
    r[i] = centre_level(keys[i], 12);
    g[i] = centre_level(keys[i], 6);
    b[i] = centre_level(keys[i], 0);
  }
  out.assign(n, 0);
  nearest(r.data(), g.data(), b.data(), n, out.data());
}

}  // namespace

ColourCells bin_colours(const cv::Mat& bgr, const cv::Mat& mask, std::size_t sample_step) {
  const std::size_t step = std::max<std::size_t>(sample_step, 1);
  const std::size_t centre =
      static_cast<std::size_t>(bgr.rows / 2) * static_cast<std::size_t>(bgr.cols) +
      static_cast<std::size_t>(bgr.cols / 2);
  ColourCells cells;
  const std::size_t masked =
      mask.empty() ? bgr.total() : static_cast<std::size_t>(cv::countNonZero(mask));
  Binner binner(cells, (masked + step - 1) / step);
  const std::uint8_t* probe = nullptr;
  if (mask.empty() && bgr.isContinuous()) {
    const std::uint8_t* px = bgr.ptr<std::uint8_t>(0);
    const std::size_t n = bgr.total();
    for (std::size_t i = 0; i < n; i += step) {
      binner.sample(px + 3 * i);
    }
    // The sample at or before the centre pixel, as cluster_colours() takes it (probe / step).
    probe = px + 3 * (std::min(centre, n - 1) / step * step);
  } else {
    // The probe as cluster_colours() takes it: the sample at or before the first masked pixel at
    // or after the centre (the last sample when there is none).
    std::size_t raster = 0;
    std::size_t taken = 0;
    const std::uint8_t* last_sample = nullptr;
    bool probe_found = false;
    for (int y = 0; y < bgr.rows; ++y) {
      const auto* row = bgr.ptr<std::uint8_t>(y);
      const std::uint8_t* mrow = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(y);
      for (int x = 0; x < bgr.cols; ++x, ++raster) {
        if (mrow != nullptr && mrow[x] == 0) {
          continue;
        }
        if (taken % step == 0) {
          binner.sample(pixel_at(row, x));
          last_sample = pixel_at(row, x);
        }
        if (!probe_found && raster >= centre) {
          probe = last_sample;
          probe_found = true;
        }
        ++taken;
      }
    }
  }
  binner.finish(probe);
  return cells;
}

std::vector<std::uint8_t> label_pixels(const cv::Mat& bgr, const cv::Mat& mask, ColourCells& cells,
                                       const std::vector<std::uint8_t>& sampled_labels,
                                       const LevelLabeller& nearest) {
  cells.table = {};  // the binning's table is no longer needed
  LabelTable table(kCells + 1, 0U);
  for (std::size_t i = 0; i < cells.keys.size(); ++i) {
    table[cells.keys[i]] = static_cast<std::uint16_t>(sampled_labels[i] + 1U);
  }
  const std::size_t n =
      mask.empty() ? bgr.total() : static_cast<std::size_t>(cv::countNonZero(mask));
  std::vector<std::uint8_t> labels(n);
  Misses misses{table, {}, {}};
  misses.pixels.reserve(n / 16);
  if (mask.empty() && bgr.isContinuous()) {
    const std::uint8_t* px = bgr.ptr<std::uint8_t>(0);
    std::size_t i = avx2() ? label_flat_avx2(px, n, misses, labels.data()) : 0;
    for (; i < n; ++i) {
      const std::uint32_t key = key_of(px + 3 * i);
      const std::uint32_t v = table[key];
      if (v == 0U || v == kPendingLabel) {
        misses.note(key, i);
      } else {
        labels[i] = static_cast<std::uint8_t>(v - 1U);
      }
    }
  } else {
    std::size_t j = 0;
    for (int y = 0; y < bgr.rows; ++y) {
      const auto* row = bgr.ptr<std::uint8_t>(y);
      const std::uint8_t* mrow = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(y);
      for (int x = 0; x < bgr.cols; ++x) {
        if (mrow != nullptr && mrow[x] == 0) {
          continue;
        }
        const std::uint32_t key = key_of(pixel_at(row, x));
        const std::uint32_t v = table[key];
        if (v == 0U || v == kPendingLabel) {
          misses.note(key, j);
        } else {
          labels[j] = static_cast<std::uint8_t>(v - 1U);
        }
        ++j;
      }
    }
  }
  if (misses.pixels.empty()) {
    return labels;
  }

  std::vector<std::uint8_t> found;
  label_centres(misses.cells, nearest, found);
  for (std::size_t i = 0; i < misses.cells.size(); ++i) {
    table[misses.cells[i]] = static_cast<std::uint16_t>(found[i] + 1U);
  }
  // The missed pixels' colours again, to find their cells: one more look at a few pixels.
  if (mask.empty() && bgr.isContinuous()) {
    const std::uint8_t* px = bgr.ptr<std::uint8_t>(0);
    for (const std::size_t i : misses.pixels) {
      labels[i] = static_cast<std::uint8_t>(table[key_of(px + 3 * i)] - 1U);
    }
  } else {
    std::size_t j = 0;
    std::size_t next = 0;
    for (int y = 0; y < bgr.rows && next < misses.pixels.size(); ++y) {
      const auto* row = bgr.ptr<std::uint8_t>(y);
      const std::uint8_t* mrow = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(y);
      for (int x = 0; x < bgr.cols && next < misses.pixels.size(); ++x) {
        if (mrow != nullptr && mrow[x] == 0) {
          continue;
        }
        if (j == misses.pixels[next]) {
          labels[j] = static_cast<std::uint8_t>(table[key_of(pixel_at(row, x))] - 1U);
          ++next;
        }
        ++j;
      }
    }
  }
  return labels;
}

ColourCells coarsen(const ColourCells& fine) {
  // 5-bit keys (R << 10 | G << 5 | B) index a 2^15 slot table.
  std::vector<std::uint32_t> slot(std::size_t{1} << 15, 0U);
  ColourCells coarse;
  std::vector<std::array<double, 4>> sums;  // weight, weighted R, G, B
  for (std::size_t i = 0; i < fine.keys.size(); ++i) {
    const std::uint32_t k = fine.keys[i];
    const std::uint32_t key = ((k >> 13) << 10) | (((k >> 7) & 31U) << 5) | ((k >> 1) & 31U);
    std::uint32_t& s = slot[key];
    if (s == 0U) {
      coarse.keys.push_back(key);
      sums.push_back({0.0, 0.0, 0.0, 0.0});
      s = static_cast<std::uint32_t>(coarse.keys.size());
    }
    const double w = fine.weights[i];
    sums[s - 1][0] += w;
    sums[s - 1][1] += w * fine.mean_r[i];
    sums[s - 1][2] += w * fine.mean_g[i];
    sums[s - 1][3] += w * fine.mean_b[i];
    if (i == fine.probe) {
      coarse.probe = s - 1;
    }
  }
  set_means(coarse, sums);
  return coarse;
}

}  // namespace easel::perception::detail
