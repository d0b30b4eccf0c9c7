#include "easel/perception/depth_foreground.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>

#include "mask_cleanup.hpp"

namespace easel::perception {
namespace {

struct Sample {
  float x, y, d;
};

std::vector<Sample> grid_samples(const DisparityMap& scene, int step) {
  std::vector<Sample> samples;
  for (int y = step / 2; y < scene.disparity.rows; y += step) {
    const float* d = scene.disparity.ptr<float>(y);
    const unsigned char* v = scene.valid.ptr<unsigned char>(y);
    for (int x = step / 2; x < scene.disparity.cols; x += step) {
      if (v[x] != 0) {
        samples.push_back({static_cast<float>(x), static_cast<float>(y), d[x]});
      }
    }
  }
  return samples;
}

// Least squares d = a·x + b·y + c over the samples selected by `use`; false when degenerate.
template <typename Use>
bool fit_plane(const std::vector<Sample>& samples, Use use, SupportPlane& plane) {
  cv::Matx33d ata = cv::Matx33d::zeros();
  cv::Vec3d atb(0.0, 0.0, 0.0);
  int n = 0;
  for (const auto& s : samples) {
    if (!use(s)) {
      continue;
    }
    const cv::Vec3d row(s.x, s.y, 1.0);
    ata += row * row.t();
    atb += row * static_cast<double>(s.d);
    ++n;
  }
  if (n < 3) {
    return false;
  }
  cv::Vec3d p;
  if (!cv::solve(ata, atb, p, cv::DECOMP_CHOLESKY)) {
    return false;
  }
  plane.a = p[0];
  plane.b = p[1];
  plane.c = p[2];
  return std::isfinite(plane.a) && std::isfinite(plane.b) && std::isfinite(plane.c);
}

bool plane_through(const Sample& p, const Sample& q, const Sample& r, SupportPlane& plane) {
  const cv::Matx33d m(p.x, p.y, 1.0, q.x, q.y, 1.0, r.x, r.y, 1.0);
  if (std::abs(cv::determinant(m)) < 1e-6) {
    return false;
  }
  cv::Vec3d sol;
  if (!cv::solve(m, cv::Vec3d(p.d, q.d, r.d), sol, cv::DECOMP_LU)) {
    return false;
  }
  plane.a = sol[0];
  plane.b = sol[1];
  plane.c = sol[2];
  return true;
}

int count_inliers(const std::vector<Sample>& samples, const std::vector<char>& free,
                  const SupportPlane& plane, float tolerance) {
  int n = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto& s = samples[i];
    if (free[i] != 0 && std::abs(s.d - plane.disparity_at(s.x, s.y)) <= tolerance) {
      ++n;
    }
  }
  return n;
}

// The plane with the most free samples within the tolerance, refined by least squares on them.
std::optional<SupportPlane> best_plane(const std::vector<Sample>& samples,
                                       const std::vector<char>& free, std::mt19937& rng,
                                       const DepthForegroundOptions& o) {
  std::vector<std::size_t> pool;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (free[i] != 0) {
      pool.push_back(i);
    }
  }
  if (pool.size() < 3) {
    return std::nullopt;
  }
  std::uniform_int_distribution<std::size_t> pick(0, pool.size() - 1);
  SupportPlane best;
  int best_count = -1;
  for (int it = 0; it < o.ransac_iterations; ++it) {
    SupportPlane h;
    if (!plane_through(samples[pool[pick(rng)]], samples[pool[pick(rng)]], samples[pool[pick(rng)]],
                       h)) {
      continue;
    }
    const int count = count_inliers(samples, free, h, o.plane_tolerance);
    if (count > best_count) {
      best_count = count;
      best = h;
    }
  }
  if (best_count < 3) {
    return std::nullopt;
  }
  SupportPlane refined = best;
  const auto near_best = [&](const Sample& s) {
    return std::abs(s.d - best.disparity_at(s.x, s.y)) <= o.plane_tolerance;
  };
  if (!fit_plane(samples, near_best, refined)) {
    return best;
  }
  // The refit is kept only if it holds at least as many free samples as the hypothesis.
  return count_inliers(samples, free, refined, o.plane_tolerance) >= best_count ? refined : best;
}

void score_plane(const std::vector<Sample>& samples, const DepthForegroundOptions& o,
                 SupportPlane& plane) {
  int inliers = 0;
  int behind = 0;
  for (const auto& s : samples) {
    const double gap = s.d - plane.disparity_at(s.x, s.y);
    if (std::abs(gap) <= o.plane_tolerance) {
      ++inliers;
    }
    const double expected = plane.disparity_at(s.x, s.y);
    if (expected > 0.0 && s.d < (1.0 - o.behind_depth_ratio) * expected &&
        gap < -static_cast<double>(std::max(o.margin, o.plane_tolerance))) {
      ++behind;
    }
  }
  const auto n = static_cast<double>(samples.size());
  plane.inlier_fraction = inliers / n;
  plane.behind_fraction = behind / n;
}

// Up to max_planes supports. A large plane that fails the "nothing behind it" test (an object's
// face) is set aside, not accepted, and the search goes on among the remaining samples.
std::vector<SupportPlane> find_support_planes(const std::vector<Sample>& samples,
                                              const DepthForegroundOptions& o) {
  std::vector<SupportPlane> planes;
  std::vector<char> free(samples.size(), 1);
  std::mt19937 rng(o.seed);
  const int attempts = 2 * o.max_planes + 1;
  for (int attempt = 0; attempt < attempts && static_cast<int>(planes.size()) < o.max_planes;
       ++attempt) {
    auto plane = best_plane(samples, free, rng, o);
    if (!plane) {
      break;
    }
    score_plane(samples, o, *plane);
    int taken = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const auto& s = samples[i];
      if (free[i] != 0 && std::abs(s.d - plane->disparity_at(s.x, s.y)) <= o.plane_tolerance) {
        free[i] = 0;
        ++taken;
      }
    }
    if (static_cast<double>(taken) < o.min_plane_fraction * static_cast<double>(samples.size())) {
      break;  // the best remaining plane is small: the rest is objects and clutter
    }
    if (plane->behind_fraction <= o.max_behind_ratio * plane->inlier_fraction) {
      planes.push_back(*plane);
    }
  }
  return planes;
}

struct Evidence {
  cv::Mat in_front, support;
};

Evidence classify_pixels(const DisparityMap& scene, const std::vector<SupportPlane>& planes,
                         const DepthForegroundOptions& o) {
  Evidence e{cv::Mat::zeros(scene.disparity.size(), CV_8U),
             cv::Mat::zeros(scene.disparity.size(), CV_8U)};
  for (int y = 0; y < scene.disparity.rows; ++y) {
    const float* d = scene.disparity.ptr<float>(y);
    const unsigned char* v = scene.valid.ptr<unsigned char>(y);
    unsigned char* front = e.in_front.ptr<unsigned char>(y);
    unsigned char* on = e.support.ptr<unsigned char>(y);
    for (int x = 0; x < scene.disparity.cols; ++x) {
      if (v[x] == 0) {
        continue;
      }
      bool in_front_of_all = true;
      for (const auto& p : planes) {
        const double gap = d[x] - p.disparity_at(x, y);
        if (std::abs(gap) <= o.plane_tolerance) {
          on[x] = 255;
        }
        if (gap <= o.margin) {
          in_front_of_all = false;
        }
      }
      if (o.gate && (d[x] < o.gate->min_disparity || d[x] > o.gate->max_disparity)) {
        in_front_of_all = false;
      }
      if (in_front_of_all) {
        front[x] = 255;
      }
    }
  }
  return e;
}

// Mean absolute difference (all channels) between the left window at (x, y) and the right window
// at (x − d, y), the right image sampled linearly between columns; < 0 when out of the image.
double match_cost(const cv::Mat& left, const cv::Mat& right, int x, int y, double d, int radius) {
  const double xr = x - d;
  const int x0 = static_cast<int>(std::floor(xr));
  const double t = xr - x0;
  if (x - radius < 0 || x + radius >= left.cols || y - radius < 0 || y + radius >= left.rows ||
      x0 - radius < 0 || x0 + 1 + radius >= right.cols) {
    return -1.0;
  }
  double sum = 0.0;
  for (int dy = -radius; dy <= radius; ++dy) {
    const auto* l = left.ptr<cv::Vec3b>(y + dy);
    const auto* r = right.ptr<cv::Vec3b>(y + dy);
    for (int dx = -radius; dx <= radius; ++dx) {
      const auto& a = r[x0 + dx];
      const auto& b = r[x0 + dx + 1];
      for (int c = 0; c < 3; ++c) {
        sum += std::abs(l[x + dx][c] - ((1.0 - t) * a[c] + t * b[c]));
      }
    }
  }
  const int n = (2 * radius + 1) * (2 * radius + 1) * 3;
  return sum / n;
}

int photometric_veto(cv::Mat& evidence, const DisparityMap& scene,
                     const std::vector<SupportPlane>& planes, const cv::Mat& left,
                     const cv::Mat& right, const DepthForegroundOptions& o) {
  const int radius = o.veto_window / 2;
  int vetoed = 0;
  for (int y = 0; y < evidence.rows; ++y) {
    unsigned char* e = evidence.ptr<unsigned char>(y);
    const float* d = scene.disparity.ptr<float>(y);
    for (int x = 0; x < evidence.cols; ++x) {
      if (e[x] == 0) {
        continue;
      }
      const double own = match_cost(left, right, x, y, d[x], radius);
      if (own < o.veto_min_cost) {
        continue;
      }
      for (const auto& p : planes) {
        const double dp = p.disparity_at(x, y);
        if (dp <= 0.0) {
          continue;
        }
        const double support = match_cost(left, right, x, y, dp, radius);
        if (support >= 0.0 && support < o.veto_ratio * own) {
          e[x] = 0;
          ++vetoed;
          break;
        }
      }
    }
  }
  return vetoed;
}

float median_disparity(const DisparityMap& scene, const cv::Mat& labels, int label) {
  std::vector<float> values;
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const float* d = scene.disparity.ptr<float>(y);
    const unsigned char* v = scene.valid.ptr<unsigned char>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (l[x] == label && v[x] != 0) {
        values.push_back(d[x]);
      }
    }
  }
  if (values.empty()) {
    return 0.F;
  }
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

}  // namespace

void validate(const DepthForegroundOptions& o) {
  auto fail = [](const std::string& field, const std::string& what) {
    throw std::invalid_argument("depth foreground option '" + field + "' must be " + what);
  };
  if (o.max_planes < 0 || o.max_planes > 8) {
    fail("max_planes", "in [0, 8]");
  }
  if (!(o.plane_tolerance > 0.F)) {
    fail("plane_tolerance", "> 0");
  }
  if (!(o.min_plane_fraction > 0.0 && o.min_plane_fraction < 1.0)) {
    fail("min_plane_fraction", "in (0, 1)");
  }
  if (!(o.behind_depth_ratio > 0.0 && o.behind_depth_ratio < 1.0)) {
    fail("behind_depth_ratio", "in (0, 1)");
  }
  if (!(o.max_behind_ratio >= 0.0 && o.max_behind_ratio <= 10.0)) {
    fail("max_behind_ratio", "in [0, 10]");
  }
  if (!(o.margin >= 0.F)) {
    fail("margin", ">= 0");
  }
  if (o.ransac_iterations < 1 || o.ransac_iterations > 100000) {
    fail("ransac_iterations", "in [1, 100000]");
  }
  if (o.sample_step < 1 || o.sample_step > 64) {
    fail("sample_step", "in [1, 64]");
  }
  if (o.gate && !(o.gate->max_disparity > o.gate->min_disparity)) {
    fail("gate", "a range with max_disparity > min_disparity");
  }
  if (o.open_iterations < 0 || o.open_iterations > 50) {
    fail("open_iterations", "in [0, 50]");
  }
  if (o.close_iterations < 0 || o.close_iterations > 50) {
    fail("close_iterations", "in [0, 50]");
  }
  if (!(o.min_component_fraction >= 0.0 && o.min_component_fraction < 1.0)) {
    fail("min_component_fraction", "in [0, 1)");
  }
  if (!(o.component_depth_ratio > 0.0 && o.component_depth_ratio <= 1.0)) {
    fail("component_depth_ratio", "in (0, 1]");
  }
  if (o.veto_window < 1 || o.veto_window > 31 || o.veto_window % 2 == 0) {
    fail("veto_window", "odd, in [1, 31]");
  }
  if (!(o.veto_ratio > 0.0 && o.veto_ratio <= 1.0)) {
    fail("veto_ratio", "in (0, 1]");
  }
  if (!(o.veto_min_cost >= 0.0)) {
    fail("veto_min_cost", ">= 0");
  }
}

double DepthForegroundResult::foreground_fraction() const {
  return mask.empty()
             ? 0.0
             : static_cast<double>(cv::countNonZero(mask)) / static_cast<double>(mask.total());
}

DepthForegroundResult find_foreground_from_depth(const DisparityMap& scene,
                                                 const DepthForegroundOptions& options,
                                                 const cv::Mat& left_bgr,
                                                 const cv::Mat& right_bgr) {
  validate(options);
  if (scene.empty()) {
    throw std::invalid_argument("scene disparity: map is empty");
  }
  const bool veto = options.photometric_veto && !left_bgr.empty() && !right_bgr.empty();
  if (veto) {
    for (const auto* image : {&left_bgr, &right_bgr}) {
      if (image->type() != CV_8UC3 || image->size() != scene.disparity.size()) {
        throw std::invalid_argument(
            std::string(image == &left_bgr ? "left" : "right") +
            " image: the photometric veto needs the rectified pair as 8-bit BGR of the "
            "disparity's size " +
            std::to_string(scene.disparity.cols) + "x" + std::to_string(scene.disparity.rows));
      }
    }
  }
  const auto samples = grid_samples(scene, options.sample_step);
  if (samples.size() < 3) {
    throw std::invalid_argument(
        "scene disparity: (almost) invalid everywhere (textureless or unrectified images, or "
        "num_disparities too small for the scene); depth alone cannot find the object");
  }
  DepthForegroundResult result;
  result.planes = find_support_planes(samples, options);
  auto evidence = classify_pixels(scene, result.planes, options);
  result.support = evidence.support;
  result.foreground_depth = evidence.in_front.clone();
  result.pixels_in_front = cv::countNonZero(evidence.in_front);
  if (veto) {
    result.pixels_vetoed =
        photometric_veto(evidence.in_front, scene, result.planes, left_bgr, right_bgr, options);
  }
  detail::open_and_close(evidence.in_front, options.open_iterations, options.close_iterations);

  const auto components = detail::label_components(evidence.in_front);
  const double min_area =
      options.min_component_fraction * static_cast<double>(evidence.in_front.total());
  std::vector<float> depth(static_cast<std::size_t>(components.count()), -1.F);
  for (int i = 1; i < components.count(); ++i) {
    if (components.areas[static_cast<std::size_t>(i)] >= min_area) {
      depth[static_cast<std::size_t>(i)] = median_disparity(scene, components.labels, i);
    }
  }
  const float nearest = *std::max_element(depth.begin(), depth.end());
  if (nearest <= 0.F) {
    throw NoForegroundError(
        "depth-only foreground found no object: " + std::to_string(result.pixels_in_front) +
        " pixels stood in front of the " + std::to_string(result.planes.size()) +
        " support plane(s) by more than " + std::to_string(options.margin) +
        " px, none in a component of at least " + std::to_string(static_cast<int>(min_area)) +
        " pixels (min_component_fraction)");
  }
  std::vector<char> keep(depth.size(), 0);
  for (std::size_t i = 1; i < depth.size(); ++i) {
    if (depth[i] > 0.F && depth[i] >= options.component_depth_ratio * nearest) {
      keep[i] = 1;
      ++result.components_kept;
    }
  }
  result.nearest_disparity = nearest;
  result.mask = detail::mask_of(components, keep);
  if (options.fill_holes) {
    detail::fill_enclosed_holes(result.mask);
  }
  return result;
}

cv::Mat render_support_planes(const DisparityMap& scene, const DepthForegroundResult& result) {
  static const std::array<cv::Vec3b, 4> kColours = {cv::Vec3b(180, 120, 60),
                                                    cv::Vec3b(60, 150, 200), cv::Vec3b(90, 170, 90),
                                                    cv::Vec3b(170, 90, 170)};
  cv::Mat picture(scene.disparity.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  for (int y = 0; y < picture.rows; ++y) {
    const float* d = scene.disparity.ptr<float>(y);
    const unsigned char* v = scene.valid.ptr<unsigned char>(y);
    const unsigned char* m = result.mask.empty() ? nullptr : result.mask.ptr<unsigned char>(y);
    auto* out = picture.ptr<cv::Vec3b>(y);
    for (int x = 0; x < picture.cols; ++x) {
      if (m != nullptr && m[x] != 0) {
        out[x] = cv::Vec3b(255, 255, 255);
        continue;
      }
      if (v[x] == 0) {
        continue;
      }
      out[x] = cv::Vec3b(110, 110, 110);  // valid, on no support: clutter or the object's fringe
      if (result.support.at<unsigned char>(y, x) == 0) {
        continue;
      }
      std::size_t nearest = 0;
      double best = 1e300;
      for (std::size_t i = 0; i < result.planes.size(); ++i) {
        const double gap = std::abs(d[x] - result.planes[i].disparity_at(x, y));
        if (gap < best) {
          best = gap;
          nearest = i;
        }
      }
      out[x] = kColours[nearest % kColours.size()];
    }
  }
  return picture;
}

}  // namespace easel::perception
