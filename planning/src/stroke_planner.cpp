#include "easel/planning/stroke_planner.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace easel::planning {
namespace {

std::string num(double v) {
  std::string s = std::to_string(v);
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') {
    s.pop_back();
  }
  return s;
}

// What a footprint may cover besides the pixels it is meant for.
struct SpillRule {
  double max_spill = 0.0;  // share of the footprint; negative = no limit
  bool net_gain = false;   // instead: damage <= damage_per_gain · gain (repair, smallest radius)
  double damage_per_gain = 0.0;
};

// Pixels still to be painted (target, not yet drawn) under one footprint, with their colour.
class Coverage {
 public:
  // `rank[c]` is colour c's place in the painting order.
  // In a repair (feedback) round, pixels outside `target` are already right whatever their colour,
  // so covering any of them with another colour is spill too.
  Coverage(const cv::Mat& labels, const cv::Mat& mask, const cv::Mat& target, const cv::Mat& error,
           std::vector<int> rank, bool repair)
      : labels_(labels),
        mask_(mask),
        target_(target),
        error_(error),
        undrawn_(target.clone()),
        rank_(std::move(rank)),
        repair_(repair) {}

  void set_radius(double r) {
    offsets_.clear();
    const int ri = static_cast<int>(std::floor(r));
    for (int dy = -ri; dy <= ri; ++dy) {
      for (int dx = -ri; dx <= ri; ++dx) {
        if (dx * dx + dy * dy <= r * r) {
          offsets_.emplace_back(dx, dy);
        }
      }
    }
  }

  // Counts undrawn pixels of `colour` under the footprint, stopping as soon as the count exceeds
  // `enough`: the planner only asks "more than th_region?", and most footprints answer early.
  [[nodiscard]] int count(cv::Point2d p, int colour, double enough) const {
    const cv::Point c(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
    int n = 0;
    for (const auto& o : offsets_) {
      const int x = c.x + o.x, y = c.y + o.y;
      if (x < 0 || y < 0 || x >= labels_.cols || y >= labels_.rows) {
        continue;
      }
      if (undrawn_.at<unsigned char>(y, x) != 0 && labels_.at<unsigned char>(y, x) == colour) {
        if (++n > enough) {
          return n;
        }
      }
    }
    return n;
  }

  // Whether the footprint stays within the spill budget: pixels outside the image or the mask, or
  // of a colour painted before `colour`, would be covered by this paint.
  [[nodiscard]] bool spill_ok(cv::Point2d p, int colour, double max_spill) const {
    if (max_spill < 0.0) {
      return true;
    }
    const cv::Point c(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
    const double allowed = max_spill * static_cast<double>(offsets_.size());
    const int own = rank_[static_cast<std::size_t>(colour)];
    int n = 0;
    for (const auto& o : offsets_) {
      const int x = c.x + o.x, y = c.y + o.y;
      bool spilt = x < 0 || y < 0 || x >= labels_.cols || y >= labels_.rows ||
                   mask_.at<unsigned char>(y, x) == 0;
      if (!spilt) {
        const int label = labels_.at<unsigned char>(y, x);
        spilt = rank_[static_cast<std::size_t>(label)] < own ||
                (repair_ && label != colour && target_.at<unsigned char>(y, x) == 0);
      }
      if (spilt && ++n > allowed) {
        return false;
      }
    }
    return true;
  }

  // The net-gain rule of a repair plan's smallest radius: the right pixels of other colours (and
  // the pixels outside the mask) the footprint would cover, against the wrong pixels of its own
  // colour it repaints.
  [[nodiscard]] bool gain_outweighs_damage(cv::Point2d p, int colour,
                                           double damage_per_gain) const {
    const cv::Point c(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
    int gain = 0;
    int damage = 0;
    for (const auto& o : offsets_) {
      const int x = c.x + o.x, y = c.y + o.y;
      if (x < 0 || y < 0 || x >= labels_.cols || y >= labels_.rows ||
          mask_.at<unsigned char>(y, x) == 0) {
        ++damage;
        continue;
      }
      const int label = labels_.at<unsigned char>(y, x);
      if (label == colour) {
        if (undrawn_.at<unsigned char>(y, x) != 0) {
          ++gain;
        }
      } else if (target_.at<unsigned char>(y, x) == 0) {
        ++damage;
      }
    }
    return static_cast<double>(damage) <= damage_per_gain * static_cast<double>(gain);
  }

  // Whether a footprint may be painted: the spill budget (or none for the exempt radius), and in a
  // repair plan's smallest radius the net-gain rule.
  [[nodiscard]] bool footprint_ok(cv::Point2d p, int colour, const SpillRule& rule) const {
    if (rule.net_gain) {
      return gain_outweighs_damage(p, colour, rule.damage_per_gain);
    }
    return spill_ok(p, colour, rule.max_spill);
  }

  int mark(cv::Point2d p, int colour) {
    const cv::Point c(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
    int n = 0;
    for (const auto& o : offsets_) {
      const int x = c.x + o.x, y = c.y + o.y;
      if (x < 0 || y < 0 || x >= labels_.cols || y >= labels_.rows) {
        continue;
      }
      auto& u = undrawn_.at<unsigned char>(y, x);
      if (u != 0 && labels_.at<unsigned char>(y, x) == colour) {
        u = 0;
        ++n;
        marked_.emplace_back(x, y);
        marked_error_ += error_.empty() ? 1.0 : error_.at<float>(y, x);
      }
    }
    return n;
  }

  // What the pixels marked since the last commit or undo are worth (their error, or their count).
  [[nodiscard]] double marked_worth() const { return marked_error_; }
  // The pixels marked since the last call are kept (a stroke worth painting) or given back.
  void commit() {
    marked_.clear();
    marked_error_ = 0.0;
  }
  void undo() {
    for (const auto& p : marked_) {
      undrawn_.at<unsigned char>(p) = 255;
    }
    commit();
  }

  [[nodiscard]] bool undrawn(int x, int y) const { return undrawn_.at<unsigned char>(y, x) != 0; }
  [[nodiscard]] int label(int x, int y) const { return labels_.at<unsigned char>(y, x); }

 private:
  const cv::Mat& labels_;
  const cv::Mat& mask_;
  const cv::Mat& target_;
  const cv::Mat& error_;
  cv::Mat undrawn_;
  std::vector<int> rank_;
  bool repair_ = false;
  std::vector<cv::Point> offsets_;
  std::vector<cv::Point> marked_;
  double marked_error_ = 0.0;
};

bool inside(cv::Point2d p, cv::Size s) {
  return p.x >= 0 && p.y >= 0 && p.x <= s.width - 1 && p.y <= s.height - 1;
}

// Grows a stroke from its start in one direction while each next footprint holds more than
// th_region.
void extend(std::vector<cv::Point2d>& pts, cv::Point2d start, cv::Point2d first_dir, int colour,
            double step, double threshold, const SpillRule& spill, double& length,
            double max_length, const perception::OrientationField& field, Coverage& cov,
            cv::Size size, int& gain, cv::Point2d* first_step) {
  cv::Point2d x = start;
  cv::Point2d prev = first_dir;
  while (length + step <= max_length) {
    const auto o = field.at(x);
    cv::Point2d t = o.valid ? o.tangent : prev;
    if (t.dot(prev) < 0) {
      t = -t;
    }
    const cv::Point2d cand = x + step * t;
    if (!inside(cand, size)) {
      break;
    }
    if (cov.count(cand, colour, threshold) <= threshold) {
      break;
    }
    if (!cov.footprint_ok(cand, colour, spill)) {
      break;
    }
    gain += cov.mark(cand, colour);
    if (first_step != nullptr && pts.empty()) {
      *first_step = t;
    }
    pts.push_back(cand);
    length += step;
    prev = t;
    x = cand;
  }
}

void plan_outlines(const cv::Mat& labels, const cv::Mat& target, double r, double step,
                   double threshold, double max_length, Coverage& cov, std::vector<Stroke>& out) {
  // Brush centres one radius inside the boundary, so the footprint's edge runs along the boundary.
  const int k = 2 * static_cast<int>(std::lround(r)) + 1;
  cv::Mat inner;
  cv::erode(target, inner, cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k}));
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(inner, contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  cov.set_radius(r);
  for (const auto& contour : contours) {
    // Resample the closed contour at the stroke step.
    std::vector<cv::Point2d> samples;
    double since = step;
    for (std::size_t i = 0; i <= contour.size(); ++i) {
      const cv::Point2d p(contour[i % contour.size()]);
      if (i > 0) {
        since += cv::norm(p - cv::Point2d(contour[i - 1]));
      }
      if (since >= step) {
        samples.push_back(p);
        since = 0.0;
      }
    }
    Stroke current;
    auto flush = [&]() {
      if (current.points.size() >= 2 || current.gain_px > threshold) {
        out.push_back(current);
      }
      current = Stroke{};
    };
    for (const auto& p : samples) {
      const int c = labels.at<unsigned char>(static_cast<int>(p.y), static_cast<int>(p.x));
      const bool breaks = !current.points.empty() &&
                          (c != current.colour || path_length(current.points) + step > max_length);
      if (breaks) {
        flush();
      }
      if (current.points.empty()) {
        current.colour = c;
        current.radius_px = r;
        current.kind = StrokeKind::outline;
      }
      current.points.push_back(p);
      const double before = cov.marked_worth();
      current.gain_px += cov.mark(p, c);
      current.worth += cov.marked_worth() - before;
    }
    if (!current.points.empty()) {
      flush();
    }
  }
}

}  // namespace

void validate(const StrokePlannerOptions& o, const CanvasMapping& mapping) {
  validate(mapping);
  if (!(o.k_region > 0.0 && o.k_region < std::numbers::pi)) {
    throw std::invalid_argument(
        "planner: k_region must be in (0, pi) because pi*r^2 is the whole "
        "footprint (got " +
        num(o.k_region) + ")");
  }
  if (o.radii_mm.empty()) {
    throw std::invalid_argument("planner: radii_mm is empty");
  }
  const double canvas_min = std::min(mapping.canvas_width_mm, mapping.canvas_height_mm);
  for (std::size_t i = 0; i < o.radii_mm.size(); ++i) {
    const double r = o.radii_mm[i];
    const std::string field = "planner: radii_mm[" + std::to_string(i) + "] = " + num(r);
    if (!(r > 0.0)) {
      throw std::invalid_argument(field + " must be positive");
    }
    if (2 * r > canvas_min) {
      throw std::invalid_argument(
          field + ": the brush (diameter " + num(2 * r) + " mm) is larger than the canvas (" +
          num(mapping.canvas_width_mm) + " x " + num(mapping.canvas_height_mm) + " mm)");
    }
    if (i > 0 && !(r < o.radii_mm[i - 1])) {
      throw std::invalid_argument(field + ": radii must be strictly decreasing (large to small)");
    }
  }
  if (!(o.step_factor > 0.0 && o.step_factor <= 2.0)) {
    throw std::invalid_argument("planner: step_factor must be in (0, 2]");
  }
  if (!(o.start_spacing_factor > 0.0 && o.start_spacing_factor <= 2.0)) {
    throw std::invalid_argument("planner: start_spacing_factor must be in (0, 2]");
  }
  if (!(o.max_stroke_length_mm > 0.0)) {
    throw std::invalid_argument("planner: max_stroke_length_mm must be positive");
  }
  if (!(o.max_spill_fraction >= 0.0 && o.max_spill_fraction <= 1.0)) {
    throw std::invalid_argument("planner: max_spill_fraction must be in [0, 1]");
  }
  if (!(o.repair_damage_per_gain >= 0.0 && o.repair_damage_per_gain < 1.0)) {
    throw std::invalid_argument("planner: repair_damage_per_gain must be in [0, 1)");
  }
  if (!(o.min_gain_mm2 >= 0.0)) {
    throw std::invalid_argument("planner: min_gain_mm2 must be >= 0");
  }
  if (!(o.outline_radius_mm >= 0.0) || 2 * o.outline_radius_mm > canvas_min) {
    throw std::invalid_argument("planner: outline_radius_mm must be >= 0 and fit on the canvas");
  }
}

std::vector<Stroke> plan_strokes(const cv::Mat& labels, const cv::Mat& mask, const Palette& palette,
                                 const perception::OrientationField& orientation,
                                 const CanvasMapping& mapping, const StrokePlannerOptions& options,
                                 const cv::Mat& todo, const cv::Mat& error) {
  validate_target(labels, mask, palette);
  validate(options, mapping);
  if (mapping.image_size != mask.size()) {
    throw std::invalid_argument("planner: the canvas mapping is for a different image size");
  }
  cv::Mat target = mask > 0;
  if (!todo.empty()) {
    if (todo.size() != mask.size() || todo.type() != CV_8UC1) {
      throw std::invalid_argument(
          "planner: todo must be an 8-bit single-channel image of the mask's size");
    }
    target &= (todo > 0);
  }
  if (!error.empty() && (error.size() != mask.size() || error.type() != CV_32FC1)) {
    throw std::invalid_argument("planner: error must be a float image of the mask's size");
  }
  const bool whole_mask = todo.empty();
  std::vector<int> rank(256, -1);  // labels outside the palette never occur inside the mask
  const auto sequence = colour_sequence(palette, options.colour_order);
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    rank[static_cast<std::size_t>(sequence[i])] = static_cast<int>(i);
  }
  const cv::Mat inside_mask = mask > 0;
  Coverage cov(labels, inside_mask, target, error, rank, !todo.empty());
  std::vector<Stroke> strokes;
  const double max_length = mapping.to_px(options.max_stroke_length_mm);
  const double min_gain_px = options.min_gain_mm2 / (mapping.mm_per_px * mapping.mm_per_px);

  if (options.outline && whole_mask) {
    const double r = mapping.to_px(options.outline_radius_mm > 0.0 ? options.outline_radius_mm
                                                                   : options.radii_mm.back());
    plan_outlines(labels, target, r, options.step_factor * r, options.k_region * r * r, max_length,
                  cov, strokes);
    cov.commit();
  }

  for (std::size_t ri = 0; ri < options.radii_mm.size(); ++ri) {
    const double r = mapping.to_px(options.radii_mm[ri]);
    const bool smallest = ri + 1 == options.radii_mm.size();
    SpillRule spill{smallest ? -1.0 : options.max_spill_fraction, smallest && !whole_mask,
                    options.repair_damage_per_gain};
    const double threshold = options.k_region * r * r;
    const double step = std::max(0.5, options.step_factor * r);
    const int spacing =
        std::max(1, static_cast<int>(std::lround(options.start_spacing_factor * r)));
    cov.set_radius(r);
    for (int y = 0; y < labels.rows; y += spacing) {
      for (int x = 0; x < labels.cols; x += spacing) {
        if (!cov.undrawn(x, y)) {
          continue;
        }
        const int colour = cov.label(x, y);
        const cv::Point2d start(x, y);
        if (cov.count(start, colour, threshold) <= threshold) {
          continue;
        }
        if (!cov.footprint_ok(start, colour, spill)) {
          continue;
        }
        Stroke s;
        s.colour = colour;
        s.radius_px = r;
        s.gain_px = cov.mark(start, colour);
        const auto o = orientation.at(start);
        const cv::Point2d t0 = o.valid ? o.tangent : cv::Point2d(1.0, 0.0);
        double length = 0.0;
        std::vector<cv::Point2d> forward, backward;
        cv::Point2d first = t0;
        extend(forward, start, t0, colour, step, threshold, spill, length, max_length, orientation,
               cov, labels.size(), s.gain_px, &first);
        extend(backward, start, -first, colour, step, threshold, spill, length, max_length,
               orientation, cov, labels.size(), s.gain_px, nullptr);
        if (s.gain_px < min_gain_px) {  // not worth a touch-down: its pixels stay to be painted
          cov.undo();
          continue;
        }
        s.worth = cov.marked_worth();
        cov.commit();
        s.points.assign(backward.rbegin(), backward.rend());
        s.points.push_back(start);
        s.points.insert(s.points.end(), forward.begin(), forward.end());
        strokes.push_back(std::move(s));
      }
    }
  }
  return strokes;
}

std::vector<Stroke> keep_best_strokes(std::vector<Stroke> strokes, std::size_t n) {
  if (strokes.size() <= n) {
    return strokes;
  }
  std::vector<std::size_t> order(strokes.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    order[i] = i;
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return strokes[a].worth > strokes[b].worth;
  });
  order.resize(n);
  std::sort(order.begin(), order.end());
  std::vector<Stroke> kept;
  kept.reserve(n);
  for (const std::size_t i : order) {
    kept.push_back(std::move(strokes[i]));
  }
  return kept;
}

}  // namespace easel::planning
