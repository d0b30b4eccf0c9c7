#include "easel/perception/colour_reduction.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include "clustering_kernels.hpp"
#include "colour_cells.hpp"
#include "lab_conversion.hpp"
#include "point_sampling.hpp"
#include "quality_refinement.hpp"

namespace easel::perception {
namespace {

void check_image_and_mask(const cv::Mat& bgr, const cv::Mat& mask) {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    throw std::invalid_argument(
        "reduce_colours: image must be a non-empty 8-bit 3-channel (BGR) image");
  }
  if (mask.empty()) return;
  if (mask.type() != CV_8UC1) {
    throw std::invalid_argument("reduce_colours: mask must be 8-bit single-channel (got type " +
                                std::to_string(mask.type()) + ")");
  }
  if (mask.size() != bgr.size()) {
    throw std::invalid_argument("reduce_colours: mask is " + std::to_string(mask.cols) + "x" +
                                std::to_string(mask.rows) + " but the image is " +
                                std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows));
  }
}

PaletteEntry make_entry(const ColourVec& c, ClusteringSpace space) {
  PaletteEntry e;
  if (space == ClusteringSpace::kLab) {
    e.lab = {c[0], c[1], c[2]};
    e.srgb = lab_to_srgb(e.lab);
  } else {
    auto channel = [](float v) {
      return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    };
    e.srgb = {channel(c[0]), channel(c[1]), channel(c[2])};
    e.lab = srgb_to_lab(e.srgb);
  }
  return e;
}

bool clusters_cells(const ColourReductionOptions& o) {
  return o.colour_cells && (o.method == ColourReductionMethod::kSubMdcKmeans ||
                            o.method == ColourReductionMethod::kMdcKmeans ||
                            o.method == ColourReductionMethod::kKmeans);
}

// `distinct`: the points are colour cells, each met once.
std::vector<ColourVec> seed_centres(const ColourPoints& p, std::size_t probe,
                                    const ColourReductionOptions& options, bool distinct = false) {
  // Repeated scans stand in for the repeats of a colour in the image (sub_mdc_centres).
  constexpr int kCellScans = 4;
  switch (options.method) {
    case ColourReductionMethod::kSubMdcKmeans:
      return sub_mdc_centres(p, options.k, probe, distinct ? kCellScans : 1);
    case ColourReductionMethod::kMdcKmeans:
      return mdc_centres(p, options.k, probe, MdcVariant::kCached);
    case ColourReductionMethod::kMdcKmeansNaive:
      return mdc_centres(p, options.k, probe, MdcVariant::kNaive);
    case ColourReductionMethod::kKmeans:
      return first_distinct_colours(p, options.k);
    case ColourReductionMethod::kQuality:
      break;
  }
  throw std::logic_error("seed_centres: the quality mode has its own start");
}

// Weights for the batch refinement: counts raised to `exponent` (1 = plain weighted Lloyd).
std::vector<float> refinement_weights(const std::vector<float>& counts, float exponent) {
  std::vector<float> w = counts;
  if (exponent == 1.0F) return w;
  for (float& x : w) {
    // 0.75, the default, without a pow() per cell.
    x = exponent == 0.75F ? std::sqrt(x * std::sqrt(x)) : std::pow(x, exponent);
  }
  return w;
}

// The cell front end (colour_cells.hpp), coarse to fine: the same steps as cluster_colours() — the
// method's seeds and its online passes on 8-level cells, batch refinement there, then on the
// 4-level cells, whose table labels the pixels. Empty when the image has too few colours for cells
// (fewer than 2k occupied 4-level cells): the cells would merge colours the palette has room to
// keep apart, so the pixels are clustered.
std::optional<ColourClustering> cluster_cells(const cv::Mat& bgr, const cv::Mat& mask,
                                              const ColourReductionOptions& options) {
  detail::ColourCells fine =
      detail::bin_colours(bgr, mask, static_cast<std::size_t>(options.sample_step));
  const std::size_t enough = 2 * static_cast<std::size_t>(options.k);
  if (fine.keys.size() < enough) return std::nullopt;
  // The seeds and the online pass need room too: on few coarse cells they run on the fine ones.
  detail::ColourCells coarse_cells = detail::coarsen(fine);
  const bool two_levels = coarse_cells.keys.size() >= enough;
  const detail::ColourCells& coarse = two_levels ? coarse_cells : fine;
  const bool lab = options.space == ClusteringSpace::kLab;
  auto to_points = [lab](const float* r, const float* g, const float* b, std::size_t n) {
    ColourPoints p{std::vector<float>(n), std::vector<float>(n), std::vector<float>(n)};
    if (lab) {
      detail::srgb_levels_to_lab_planes(r, g, b, n, p.c0.data(), p.c1.data(), p.c2.data());
    } else {
      std::copy_n(r, n, p.c0.begin());
      std::copy_n(g, n, p.c1.begin());
      std::copy_n(b, n, p.c2.begin());
    }
    return p;
  };
  auto points_of = [&](const detail::ColourCells& c) {
    return to_points(c.mean_r.data(), c.mean_g.data(), c.mean_b.data(), c.keys.size());
  };
  const ColourPoints fine_points = points_of(fine);
  const ColourPoints coarse_points = two_levels ? points_of(coarse) : fine_points;

  ColourClustering out;
  out.centres = seed_centres(coarse_points, coarse.probe, options, true);
  OnlineKmeansOptions online;
  online.passes = options.kmeans_passes;
  online.order = options.order;
  if (online.passes > 0) online_kmeans(coarse_points, coarse.weights, out.centres, online);
  auto refine = [&](const ColourPoints& points, const std::vector<float>& counts, int iterations,
                    float tolerance) {
    if (iterations == 0) return;
    LloydOptions lloyd;
    lloyd.max_iterations = iterations;
    lloyd.tolerance = tolerance;
    lloyd_kmeans(points, refinement_weights(counts, options.refine_weight_exponent), out.centres,
                 lloyd);
  };
  refine(coarse_points, coarse.weights, options.coarse_refine_iterations, 0.05F);
  refine(fine_points, fine.weights, options.refine_iterations, 0.0F);

  const detail::CentreTable table(out.centres, static_cast<int>(out.centres.size()));
  std::vector<std::uint8_t> sampled_labels(fine.keys.size());
  detail::kernels().nearest_range(fine_points, 0, fine.keys.size(), table, sampled_labels.data(),
                                  nullptr);
  out.labels = detail::label_pixels(
      bgr, mask, fine, sampled_labels,
      [&](const float* r, const float* g, const float* b, std::size_t n, std::uint8_t* labels) {
        const ColourPoints q = to_points(r, g, b, n);
        detail::kernels().nearest_range(q, 0, n, table, labels, nullptr);
      });
  return out;
}

}  // namespace

void validate(const ColourReductionOptions& o) {
  if (o.k < 1 || o.k > 256) {
    throw std::invalid_argument("colour reduction option k must be in 1..256 (got " +
                                std::to_string(o.k) + ")");
  }
  const int min_passes = o.method == ColourReductionMethod::kKmeans ? 1 : 0;
  if (o.kmeans_passes < min_passes || o.kmeans_passes > 1000) {
    throw std::invalid_argument("colour reduction option kmeans_passes must be in " +
                                std::to_string(min_passes) + "..1000 for " + to_string(o.method) +
                                " (got " + std::to_string(o.kmeans_passes) + ")");
  }
  if (o.quality_iterations < 0 || o.quality_iterations > 1000) {
    throw std::invalid_argument(
        "colour reduction option quality_iterations must be in 0..1000 (got " +
        std::to_string(o.quality_iterations) + ")");
  }
  if (o.sample_step < 1 || o.sample_step > 64) {
    throw std::invalid_argument("colour reduction option sample_step must be in 1..64 (got " +
                                std::to_string(o.sample_step) + ")");
  }
  if (o.coarse_refine_iterations < 0 || o.coarse_refine_iterations > 1000) {
    throw std::invalid_argument(
        "colour reduction option coarse_refine_iterations must be in 0..1000 (got " +
        std::to_string(o.coarse_refine_iterations) + ")");
  }
  if (!(o.refine_weight_exponent >= 0.0F && o.refine_weight_exponent <= 1.0F)) {
    throw std::invalid_argument(
        "colour reduction option refine_weight_exponent must be in 0..1 (got " +
        std::to_string(o.refine_weight_exponent) + ")");
  }
  if (o.refine_iterations < 0 || o.refine_iterations > 1000) {
    throw std::invalid_argument(
        "colour reduction option refine_iterations must be in 0..1000 (got " +
        std::to_string(o.refine_iterations) + ")");
  }
}

ClusteringInput make_clustering_input(const cv::Mat& bgr, const cv::Mat& mask,
                                      ClusteringSpace space) {
  check_image_and_mask(bgr, mask);
  const std::size_t centre_index =
      static_cast<std::size_t>(bgr.rows / 2) * static_cast<std::size_t>(bgr.cols) +
      static_cast<std::size_t>(bgr.cols / 2);
  const std::size_t n =
      mask.empty() ? bgr.total() : static_cast<std::size_t>(cv::countNonZero(mask));
  if (n == 0) throw std::invalid_argument("reduce_colours: the mask selects no pixel");
  ClusteringInput in;
  ColourPoints& p = in.points;
  p.c0.reserve(n);
  p.c1.reserve(n);
  p.c2.reserve(n);
  // Pixels are converted a cache-sized chunk at a time and appended: the planes are written once,
  // with no zero-filling pass and no full-size copy of the gathered pixels.
  constexpr std::size_t kChunk = 1024;
  std::array<cv::Vec3b, kChunk> gathered;
  alignas(32) std::array<float, kChunk> q0, q1, q2;
  auto append = [&](const cv::Vec3b* px, std::size_t count) {
    if (space == ClusteringSpace::kLab) {
      detail::bgr_to_lab_planes(px, count, q0.data(), q1.data(), q2.data());
    } else {
      for (std::size_t j = 0; j < count; ++j) {
        q0[j] = px[j][2];
        q1[j] = px[j][1];
        q2[j] = px[j][0];
      }
    }
    p.c0.insert(p.c0.end(), q0.begin(), q0.begin() + static_cast<std::ptrdiff_t>(count));
    p.c1.insert(p.c1.end(), q1.begin(), q1.begin() + static_cast<std::ptrdiff_t>(count));
    p.c2.insert(p.c2.end(), q2.begin(), q2.begin() + static_cast<std::ptrdiff_t>(count));
  };
  bool probe_set = false;
  if (mask.empty()) {
    for (int y = 0; y < bgr.rows; ++y) {
      const auto* row = bgr.ptr<cv::Vec3b>(y);
      for (std::size_t x = 0; x < static_cast<std::size_t>(bgr.cols); x += kChunk)
        append(row + x, std::min(kChunk, static_cast<std::size_t>(bgr.cols) - x));
    }
    in.probe = centre_index;
    probe_set = true;
  } else {
    std::size_t raster = 0;
    std::size_t pending = 0;
    std::size_t taken = 0;
    for (int y = 0; y < bgr.rows; ++y) {
      const auto* row = bgr.ptr<cv::Vec3b>(y);
      const auto* mrow = mask.ptr<std::uint8_t>(y);
      for (int x = 0; x < bgr.cols; ++x, ++raster) {
        if (mrow[x] == 0) continue;
        if (!probe_set && raster >= centre_index) {
          in.probe = taken;
          probe_set = true;
        }
        gathered[pending++] = row[x];
        ++taken;
        if (pending == kChunk) {
          append(gathered.data(), pending);
          pending = 0;
        }
      }
    }
    append(gathered.data(), pending);
  }
  if (!probe_set) in.probe = n - 1;
  return in;
}

std::vector<ColourVec> cluster_colours(const ClusteringInput& input,
                                       const ColourReductionOptions& options) {
  validate(options);
  if (options.method == ColourReductionMethod::kQuality) {
    // MDC's extreme colours are found as well on the sample the refinement starts on.
    const ColourPoints sample = detail::quality_sample(input.points);
    std::vector<ColourVec> centres =
        mdc_centres(sample, options.k, std::min(input.probe / 8, sample.size() - 1));
    detail::refine_for_quality(input.points, sample, centres, options.quality_iterations);
    return centres;
  }
  const auto step = static_cast<std::size_t>(options.sample_step);
  const ColourPoints sampled = step > 1 ? detail::every_nth(input.points, step) : ColourPoints{};
  const ColourPoints& p = step > 1 ? sampled : input.points;
  const std::size_t probe = std::min(input.probe / step, p.size() - 1);
  std::vector<ColourVec> centres = seed_centres(p, probe, options);
  OnlineKmeansOptions online;
  online.passes = options.kmeans_passes;
  online.order = options.order;
  if (online.passes > 0) online_kmeans(p, centres, online);
  if (options.refine_iterations > 0) {
    LloydOptions lloyd;
    lloyd.max_iterations = options.refine_iterations;
    lloyd.tolerance = 0.0F;
    lloyd_kmeans(p, centres, lloyd);
  }
  return centres;
}

ColourClustering cluster_and_label(const cv::Mat& bgr, const cv::Mat& mask,
                                   const ColourReductionOptions& options) {
  validate(options);
  check_image_and_mask(bgr, mask);
  if (clusters_cells(options)) {
    if (std::optional<ColourClustering> c = cluster_cells(bgr, mask, options)) return *std::move(c);
  }
  const ClusteringInput input = make_clustering_input(bgr, mask, options.space);
  ColourClustering out;
  out.centres = cluster_colours(input, options);
  std::vector<std::uint8_t> labels(input.points.size());
  assign_nearest(input.points, out.centres, labels);
  out.labels = std::move(labels);
  return out;
}

ColourReduction reduce_colours(const cv::Mat& bgr, const cv::Mat& mask,
                               const ColourReductionOptions& options) {
  validate(options);
  check_image_and_mask(bgr, mask);
  if (!mask.empty() && options.k > 255) {
    throw std::invalid_argument(
        "colour reduction option k must be at most 255 with a mask (label 255 marks outside; got " +
        std::to_string(options.k) + ")");
  }
  const ColourClustering clustering = cluster_and_label(bgr, mask, options);
  const std::vector<ColourVec>& centres = clustering.centres;
  const std::vector<std::uint8_t>& labels = clustering.labels;

  std::vector<std::size_t> counts(centres.size(), 0);
  for (std::uint8_t l : labels)
    ++counts[l];
  // Unused centres are dropped: the robot has no use for a paint it never applies.
  std::vector<std::uint8_t> remap(centres.size(), 0);
  ColourReduction r;
  for (std::size_t m = 0; m < centres.size(); ++m) {
    if (counts[m] == 0) continue;
    remap[m] = static_cast<std::uint8_t>(r.palette.size());
    PaletteEntry e = make_entry(centres[m], options.space);
    e.pixel_count = counts[m];
    e.share = static_cast<double>(counts[m]) / static_cast<double>(labels.size());
    r.palette.push_back(e);
  }

  r.labels = cv::Mat(bgr.size(), CV_8UC1, cv::Scalar(ColourReduction::kOutsideMask));
  r.reduced = cv::Mat(bgr.size(), CV_8UC3, cv::Scalar::all(255));
  std::size_t i = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    const std::uint8_t* mrow = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(y);
    auto* lrow = r.labels.ptr<std::uint8_t>(y);
    auto* orow = r.reduced.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      if (mrow != nullptr && mrow[x] == 0) continue;
      const std::uint8_t l = remap[labels[i++]];
      lrow[x] = l;
      const cv::Vec3b& rgb = r.palette[l].srgb;
      orow[x] = {rgb[2], rgb[1], rgb[0]};
    }
  }
  return r;
}

std::string to_string(ColourReductionMethod method) {
  switch (method) {
    case ColourReductionMethod::kSubMdcKmeans:
      return "sub-mdc+k";
    case ColourReductionMethod::kMdcKmeans:
      return "mdc+k";
    case ColourReductionMethod::kMdcKmeansNaive:
      return "mdc+k-naive";
    case ColourReductionMethod::kKmeans:
      return "kmeans";
    case ColourReductionMethod::kQuality:
      return "quality";
  }
  return "?";
}

std::string to_string(ClusteringSpace space) {
  return space == ClusteringSpace::kLab ? "lab" : "rgb";
}

ColourReductionMethod parse_colour_reduction_method(const std::string& name) {
  for (auto m : {ColourReductionMethod::kSubMdcKmeans, ColourReductionMethod::kMdcKmeans,
                 ColourReductionMethod::kMdcKmeansNaive, ColourReductionMethod::kKmeans,
                 ColourReductionMethod::kQuality}) {
    if (to_string(m) == name) return m;
  }
  throw std::invalid_argument("unknown colour reduction method '" + name +
                              "' (expected sub-mdc+k, mdc+k, mdc+k-naive, kmeans or quality)");
}

ClusteringSpace parse_clustering_space(const std::string& name) {
  if (name == "lab") return ClusteringSpace::kLab;
  if (name == "rgb") return ClusteringSpace::kRgb;
  throw std::invalid_argument("unknown clustering space '" + name + "' (expected rgb or lab)");
}

}  // namespace easel::perception
