#include "easel/perception/guidance.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "box_cut.hpp"
#include "colour_gmm.hpp"
#include "easel/perception/colour_space.hpp"
#include "image_checks.hpp"
#include "scribble_cut.hpp"

namespace easel::perception {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument("guidance option '" + field + "' must be " + what);
}

// Smoothed CIELAB histograms of two pixel sets and the log likelihood ratio of every pixel's
// colour under them (foreground over background).
class ColourRatio {
 public:
  ColourRatio(const cv::Mat& image_bgr, int bins) : bins_(bins) {
    const cv::Mat lab = bgr_to_lab(image_bgr);
    bin_.resize(lab.total());
    const auto axis = [bins](float v, float lo, float hi) {
      const int b = static_cast<int>((v - lo) / (hi - lo) * static_cast<float>(bins));
      return std::clamp(b, 0, bins - 1);
    };
    std::size_t i = 0;
    for (int y = 0; y < lab.rows; ++y) {
      const auto* row = lab.ptr<cv::Vec3f>(y);
      for (int x = 0; x < lab.cols; ++x, ++i) {
        bin_[i] = (axis(row[x][0], 0.F, 100.F) * bins + axis(row[x][1], -128.F, 128.F)) * bins +
                  axis(row[x][2], -128.F, 128.F);
      }
    }
    size_ = image_bgr.size();
  }

  // CV_32F LLR per pixel for the non-zero pixels of `foreground` and `background` (CV_8UC1).
  [[nodiscard]] cv::Mat llr(const cv::Mat& foreground, const cv::Mat& background) const {
    const std::vector<float> f = histogram(foreground);
    const std::vector<float> b = histogram(background);
    cv::Mat out(size_, CV_32F);
    auto* o = out.ptr<float>();
    for (std::size_t i = 0; i < bin_.size(); ++i) {
      o[i] = std::log(f[bin_[i]]) - std::log(b[bin_[i]]);
    }
    return out;
  }

 private:
  // Normalised, one 3×3×3 box pass, and a floor so that an unseen colour is unlikely, not
  // impossible (the floor is one count spread over the whole histogram).
  [[nodiscard]] std::vector<float> histogram(const cv::Mat& set) const {
    const int n = bins_ * bins_ * bins_;
    std::vector<float> h(static_cast<std::size_t>(n), 0.F);
    const auto* m = set.ptr<std::uint8_t>();
    double total = 0;
    for (std::size_t i = 0; i < bin_.size(); ++i) {
      if (m[i] != 0) {
        h[bin_[i]] += 1.F;
        total += 1;
      }
    }
    box_smooth(h);
    const auto norm = static_cast<float>(std::max(1.0, total));
    const float floor = 1.F / static_cast<float>(n);
    for (auto& v : h) {
      v = v / norm + floor / norm;
    }
    return h;
  }

  // One 3×3×3 box mean (zero outside the histogram), as three 1-D passes.
  void box_smooth(std::vector<float>& h) const {
    const auto n = static_cast<std::size_t>(bins_);
    std::vector<float> t(h.size());
    for (const std::size_t stride : {n * n, n, std::size_t{1}}) {
      for (std::size_t i = 0; i < h.size(); ++i) {
        const std::size_t coord = (i / stride) % n;
        float v = h[i];
        if (coord > 0) {
          v += h[i - stride];
        }
        if (coord + 1 < n) {
          v += h[i + stride];
        }
        t[i] = v;
      }
      h.swap(t);
    }
    for (auto& v : h) {
      v /= 27.F;
    }
  }

  int bins_;
  cv::Size size_;
  std::vector<int> bin_;
};

cv::Mat disc(int radius) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

void open_in_place(cv::Mat& set, int radius) {
  if (radius > 0) {
    cv::morphologyEx(set, set, cv::MORPH_OPEN, disc(radius));
  }
}

cv::Rect clip_box(const cv::Rect& box, const cv::Size& size) {
  const cv::Rect clipped = box & cv::Rect(cv::Point(), size);
  if (clipped.empty()) {
    throw std::invalid_argument("box: " + std::to_string(box.x) + "," + std::to_string(box.y) +
                                "," + std::to_string(box.width) + "," + std::to_string(box.height) +
                                " does not overlap the " + detail::size_text(size) + " image");
  }
  if (clipped.area() == static_cast<int>(size.area())) {
    throw std::invalid_argument(
        "box: covers the whole image, so nothing is known to be background");
  }
  return clipped;
}

void require_marking(const cv::Mat& marking, const cv::Size& size, const std::string& name) {
  detail::require_mask(marking, name);
  if (marking.size() != size) {
    throw std::invalid_argument(name + ": size " + detail::size_text(marking.size()) +
                                " differs from the image's " + detail::size_text(size));
  }
}

// Round-0 seeds: the colours that favour the box, away from its rim.
cv::Mat first_seeds(const cv::Mat& llr, const cv::Mat& inside, const cv::Rect& box,
                    const BoxSeedOptions& o) {
  const int inset = static_cast<int>(
      std::floor(o.inner_fraction * static_cast<double>(std::min(box.width, box.height))));
  cv::Mat inner = cv::Mat::zeros(inside.size(), CV_8UC1);
  const cv::Rect core(box.x + inset, box.y + inset, std::max(1, box.width - 2 * inset),
                      std::max(1, box.height - 2 * inset));
  inner(core).setTo(255);
  cv::Mat seeds = (llr > o.first_seed_llr) & inner;
  if (o.first_seed_erosion > 0) {
    cv::erode(seeds, seeds, disc(o.first_seed_erosion));
  }
  if (cv::countNonZero(seeds) > 0) {
    return seeds;
  }
  // Nothing stands out (an object of the surroundings' colours): the inner box's most
  // foreground-like colours, the best tenth of them.
  std::vector<float> values;
  for (int y = core.y; y < core.y + core.height; ++y) {
    for (int x = core.x; x < core.x + core.width; ++x) {
      values.push_back(llr.at<float>(y, x));
    }
  }
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(values.size() / 10),
                   values.end(), std::greater<>());
  const float cut = values[values.size() / 10];
  return (llr >= cut) & inner;
}

// Round 0's trimap from the coarse cut: its inside `band` px in from its line is sure
// foreground, the box beyond `band` px out sure background, the band between unknown. Empty when
// the cut found nothing.
cv::Mat cut_trimap(const cv::Mat& image_bgr, const cv::Mat& cut, const cv::Mat& inside,
                   const BoxSeedOptions& o) {
  if (cut.empty() || cv::countNonZero(cut) == 0) return {};
  cv::Mat core = cut.clone();
  cv::Mat reach = cut.clone();
  if (o.cut_band > 0) {
    cv::erode(cut, core, disc(o.cut_band));
    cv::dilate(cut, reach, disc(o.cut_band));
  }
  if (cv::countNonZero(core) == 0) core = cut;  // thinner than the band: the cut itself
  cv::Mat trimap(image_bgr.size(), CV_8UC1, cv::Scalar(kTrimapBackground));
  trimap.setTo(kTrimapUnknown, inside & reach);
  trimap.setTo(kTrimapForeground, core);
  return trimap;
}

void validate_cut(const BoxSeedOptions& o) {
  if (o.cut_iterations < 0 || o.cut_iterations > 20) {
    fail("box.cut_iterations", "in [0, 20]");
  }
  if (o.cut_cells < 100 || o.cut_cells > 1000000) {
    fail("box.cut_cells", "in [100, 1000000]");
  }
  if (!(o.cut_smoothness >= 0.0 && o.cut_smoothness <= 1000.0)) {
    fail("box.cut_smoothness", "in [0, 1000]");
  }
  if (o.gmm_components < 1 || o.gmm_components > detail::ColourGmm::kMaxComponents) {
    fail("box.gmm_components", "in [1, " + std::to_string(detail::ColourGmm::kMaxComponents) + "]");
  }
  if (!(o.gmm_variance_floor > 0.0 && o.gmm_variance_floor <= 1000.0)) {
    fail("box.gmm_variance_floor", "in (0, 1000]");
  }
  if (o.gmm_fit_samples < 100 || o.gmm_fit_samples > 10000000) {
    fail("box.gmm_fit_samples", "in [100, 10000000]");
  }
  if (o.cut_band < 0 || o.cut_band > 100) {
    fail("box.cut_band", "in [0, 100]");
  }
  if (!(o.select_margin >= 0.0 && o.select_margin < 1.0)) {
    fail("box.select_margin", "in [0, 1)");
  }
  if (o.energy_refits < 0 || o.energy_refits > 20) {
    fail("box.energy_refits", "in [0, 20]");
  }
}

// The trimap of a cut: its inside `band` px in from its line sure foreground, beyond `band` px out
// sure background, the band between unknown; `t`'s sure pixels kept.
cv::Mat banded(const cv::Mat& cut, const cv::Mat& t, int band) {
  cv::Mat core = cut.clone();
  cv::Mat reach = cut.clone();
  if (band > 0) {
    cv::erode(cut, core, disc(band));
    cv::dilate(cut, reach, disc(band));
  }
  cv::Mat out(t.size(), CV_8UC1, cv::Scalar(kTrimapBackground));
  out.setTo(kTrimapUnknown, reach);
  out.setTo(kTrimapForeground, core);
  t.copyTo(out, t != kTrimapUnknown);
  return out;
}

// The scribbles' trimap `t` (sure where marked, unknown elsewhere) refined by GrabCut's energy on
// a coarse grid, its mixtures first fitted to CIFS's cut of `t`: the cut's line ± `cut_band` px
// unknown, the rest sure; `t` itself when the cut finds no object.
cv::Mat scribble_cut_trimap(const cv::Mat& image_bgr, const cv::Mat& t,
                            const GuidanceOptions& options) {
  const ScribbleCutOptions& o = options.scribbles;
  const cv::Mat cifs = segment(image_bgr, t, options.segmentation).mask;
  const cv::Mat cut = detail::ScribbleCut(image_bgr, t, o).cut(cifs);
  if (cut.empty() || cv::countNonZero(cut) == 0) {
    return t;
  }
  cv::Mat trimap = banded(cut, t, o.cut_band);
  if (cv::countNonZero(trimap == kTrimapForeground) == 0) {
    return t;
  }
  return trimap;
}

}  // namespace

void validate(const ScribbleCutOptions& o) {
  if (o.cut_iterations < 0 || o.cut_iterations > 20) {
    fail("scribbles.cut_iterations", "in [0, 20]");
  }
  if (o.cut_cells < 100 || o.cut_cells > 10000000) {
    fail("scribbles.cut_cells", "in [100, 10000000]");
  }
  if (!(o.cut_smoothness >= 0.0 && o.cut_smoothness <= 1000.0)) {
    fail("scribbles.cut_smoothness", "in [0, 1000]");
  }
  if (o.gmm_components < 1 || o.gmm_components > detail::ColourGmm::kMaxComponents) {
    fail("scribbles.gmm_components", "in [1, 16]");
  }
  if (!(o.gmm_variance_floor > 0.0 && o.gmm_variance_floor <= 1000.0)) {
    fail("scribbles.gmm_variance_floor", "in (0, 1000]");
  }
  if (o.gmm_fit_samples < 100 || o.gmm_fit_samples > 10000000) {
    fail("scribbles.gmm_fit_samples", "in [100, 10000000]");
  }
  if (o.cut_band < 0 || o.cut_band > 100) {
    fail("scribbles.cut_band", "in [0, 100]");
  }
  if (o.refine_band < 0 || o.refine_band > 200) {
    fail("scribbles.refine_band", "in [0, 200]");
  }
  if (!(o.geodesic_weight >= 0.0 && o.geodesic_weight <= 1000.0)) {
    fail("scribbles.geodesic_weight", "in [0, 1000]");
  }
}

void validate(const MarkingThresholds& t) {
  if (t.background_max < 0 || t.background_max > 254) {
    fail("background_max", "in [0, 254]");
  }
  if (t.foreground_min <= t.background_max || t.foreground_min > 255) {
    fail("foreground_min", "above background_max and at most 255");
  }
}

void validate(const BoxSeedOptions& o) {
  if (o.histogram_bins < 4 || o.histogram_bins > 64) {
    fail("box.histogram_bins", "in [4, 64]");
  }
  if (!(o.seed_llr >= 0.0 && o.seed_llr <= 20.0)) {
    fail("box.seed_llr", "in [0, 20]");
  }
  if (!(o.inner_fraction >= 0.0 && o.inner_fraction < 0.5)) {
    fail("box.inner_fraction", "in [0, 0.5)");
  }
  if (o.seed_opening < 0 || o.seed_opening > 20) {
    fail("box.seed_opening", "in [0, 20]");
  }
  if (o.cut_margin < 0 || o.cut_margin > 100) {
    fail("box.cut_margin", "in [0, 100]");
  }
  if (o.rounds < 1 || o.rounds > 10) {
    fail("box.rounds", "in [1, 10]");
  }
  if (!(o.llr_blur >= 0.0 && o.llr_blur <= 20.0)) {
    fail("box.llr_blur", "in [0, 20]");
  }
  if (!(o.first_seed_llr >= 0.0 && o.first_seed_llr <= 20.0)) {
    fail("box.first_seed_llr", "in [0, 20]");
  }
  if (o.first_seed_erosion < 0 || o.first_seed_erosion > 20) {
    fail("box.first_seed_erosion", "in [0, 20]");
  }
  validate_cut(o);
}

void validate(const GuidanceOptions& o) {
  validate(o.marking);
  validate(o.box);
  validate(o.scribbles);
  validate_options(o.segmentation);
}

cv::Mat read_marking(const cv::Mat& picture, const std::string& name,
                     const MarkingThresholds& thresholds) {
  validate(thresholds);
  if (picture.empty()) {
    throw std::invalid_argument(name + ": image is empty");
  }
  if (picture.depth() != CV_8U) {
    throw std::invalid_argument(name + ": must be an 8-bit picture");
  }
  cv::Mat grey;
  cv::Mat unmarked;
  switch (picture.channels()) {
    case 1:
      grey = picture;
      break;
    case 3:
      cv::cvtColor(picture, grey, cv::COLOR_BGR2GRAY);
      break;
    case 4: {
      cv::cvtColor(picture, grey, cv::COLOR_BGRA2GRAY);
      cv::Mat alpha;
      cv::extractChannel(picture, alpha, 3);
      unmarked = alpha == 0;
      break;
    }
    default:
      throw std::invalid_argument(name + ": expected 1, 3 or 4 channels, got " +
                                  std::to_string(picture.channels()));
  }
  cv::Mat out(grey.size(), CV_8UC1, cv::Scalar(kTrimapUnknown));
  out.setTo(kTrimapBackground, grey <= thresholds.background_max);
  out.setTo(kTrimapForeground, grey >= thresholds.foreground_min);
  if (!unmarked.empty()) {
    out.setTo(kTrimapUnknown, unmarked);
  }
  return out;
}

cv::Mat box_seeds(const cv::Mat& image_bgr, const cv::Rect& box, const GuidanceOptions& options) {
  validate(options);
  detail::require_8bit_image(image_bgr, "image");
  if (image_bgr.channels() != 3) {
    throw std::invalid_argument("image: must be 8-bit BGR");
  }
  const cv::Rect b = clip_box(box, image_bgr.size());
  const BoxSeedOptions& o = options.box;
  cv::Mat inside = cv::Mat::zeros(image_bgr.size(), CV_8UC1);
  inside(b).setTo(255);
  const ColourRatio ratio(image_bgr, o.histogram_bins);
  cv::Mat foreground_set = inside.clone();
  cv::Mat background_set = ~inside;
  cv::Mat cut;
  cv::Mat previous;
  std::optional<detail::BoxCut> grid;
  cv::Mat coarse;
  if (o.cut_iterations > 0) {
    grid.emplace(image_bgr, b, o);
    coarse = grid->cut();
  }
  const cv::Mat from_cut = cut_trimap(image_bgr, coarse, inside, o);
  for (int round = 0;; ++round) {
    cv::Mat llr = ratio.llr(foreground_set, background_set);
    if (o.llr_blur > 0) {
      cv::GaussianBlur(llr, llr, cv::Size(), o.llr_blur);
    }
    cv::Mat trimap(image_bgr.size(), CV_8UC1, cv::Scalar(kTrimapBackground));
    trimap.setTo(kTrimapUnknown, inside);
    if (round == 0 && !from_cut.empty() && !o.choose_by_energy) {
      trimap = from_cut;
    } else if (round == 0) {
      trimap.setTo(kTrimapForeground, first_seeds(llr, inside, b, o));
    } else {
      cv::Mat core;
      cv::erode(cut, core, disc(o.cut_margin));
      cv::Mat seeds = core & (llr > o.seed_llr);
      open_in_place(seeds, o.seed_opening);
      if (cv::countNonZero(seeds) == 0) {
        seeds = core;
      }
      cv::Mat reach;
      cv::dilate(cut, reach, disc(o.cut_margin));
      cv::Mat away = inside & ~reach & (llr < -o.seed_llr);
      open_in_place(away, o.seed_opening);
      trimap.setTo(kTrimapBackground, away);
      trimap.setTo(kTrimapForeground, seeds);
    }
    if (cv::countNonZero(trimap == kTrimapForeground) == 0) {
      // The last cut was too thin to erode: its round's seeds stand.
      if (!previous.empty()) {
        return previous;
      }
      throw std::invalid_argument("box: no part of it can be told from its surroundings");
    }
    if (round + 1 >= o.rounds) {
      if (o.choose_by_energy && !from_cut.empty() && !cut.empty() &&
          grid->energy(coarse) < (1 - o.select_margin) * grid->energy(cut)) {
        return from_cut;  // the rounds' cut lies in a worse basin of GrabCut's energy
      }
      return trimap;
    }
    previous = trimap;
    cut = segment(image_bgr, trimap, options.segmentation).mask;
    if (cv::countNonZero(cut) == 0) {
      return trimap;
    }
    foreground_set = cut & inside;
    background_set = ~cut;
  }
}

cv::Mat guided_trimap(const cv::Mat& image_bgr, const cv::Mat& automatic, const Guidance& guidance,
                      const GuidanceOptions& options) {
  validate(options);
  detail::require_8bit_image(image_bgr, "image");
  if (image_bgr.channels() != 3) {
    throw std::invalid_argument("image: must be 8-bit BGR");
  }
  const cv::Size size = image_bgr.size();
  cv::Mat t;
  if (!guidance.trimap.empty()) {
    require_marking(guidance.trimap, size, "trimap");
    t = guidance.trimap.clone();
  } else if (!automatic.empty()) {
    require_marking(automatic, size, "automatic trimap");
    t = automatic.clone();
  } else {
    t = cv::Mat(size, CV_8UC1, cv::Scalar(kTrimapUnknown));
  }
  std::optional<cv::Rect> box;
  if (guidance.box) {
    box = clip_box(*guidance.box, size);
    cv::Mat outside(size, CV_8UC1, cv::Scalar(255));
    outside(*box).setTo(0);
    t.setTo(kTrimapBackground, outside);
  }
  if (!guidance.scribbles.empty()) {
    require_marking(guidance.scribbles, size, "scribbles");
    t.setTo(kTrimapForeground, guidance.scribbles == kTrimapForeground);
    t.setTo(kTrimapBackground, guidance.scribbles == kTrimapBackground);
  }
  if (box && cv::countNonZero(t(*box) == kTrimapForeground) == 0) {
    // The person says the object is in the box, and nothing there says so: what the automatic
    // trimap marked inside it (all background) is not believed, the scribbles are.
    cv::Mat inside = cv::Mat::zeros(size, CV_8UC1);
    inside(*box).setTo(255);
    if (!guidance.scribbles.empty()) {
      inside &= guidance.scribbles == kTrimapUnknown;
    }
    t.setTo(kTrimapUnknown, inside);
    const cv::Mat seeds = box_seeds(image_bgr, *box, options);
    const cv::Mat open = t == kTrimapUnknown;
    t.setTo(kTrimapForeground, open & (seeds == kTrimapForeground));
    t.setTo(kTrimapBackground, open & (seeds == kTrimapBackground));
  }
  if (cv::countNonZero(t == kTrimapForeground) == 0) {
    throw std::invalid_argument(
        "guidance: nothing marks the object as sure foreground (give a box around it, or "
        "foreground scribbles on it)");
  }
  if (cv::countNonZero(t == kTrimapBackground) == 0) {
    cv::Mat frame(size, CV_8UC1, cv::Scalar(255));
    frame(cv::Rect(1, 1, std::max(0, size.width - 2), std::max(0, size.height - 2))).setTo(0);
    t.setTo(kTrimapBackground, frame & (t != kTrimapForeground));
    if (cv::countNonZero(t == kTrimapBackground) == 0) {
      throw std::invalid_argument(
          "guidance: nothing marks the background (the whole image border is marked "
          "foreground; add background scribbles)");
    }
  }
  // Scribbles alone: the only case the grid's cut was measured in (docs/perception-guidance.md);
  // a rough mask's or a person's trimap already says where the line is.
  if (!box && !guidance.scribbles.empty() && guidance.trimap.empty() && automatic.empty() &&
      options.scribbles.cut_iterations > 0) {
    return scribble_cut_trimap(image_bgr, t, options);
  }
  return t;
}

}  // namespace easel::perception
