// Renders Easel's bundled sample scene: a painted vase standing on a table in front of a textured
// wall, seen by an ideal rectified stereo pair, plus the same view without the vase, the
// calibration and the ground-truth mask. Everything is procedural (no outside images),
// deterministic for a given seed.
//
// Geometry (camera frame of the left camera, metres): x right, y down, z forward. The right camera
// sits at x = +baseline. Both share the intrinsics; the pair is already rectified, so disparity d =
// f·B / z.
//
//   easel_make_sample_scene --out assets/samples/vase [--width 640 --height 480 --seed 7]

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <random>

namespace {

struct Settings {
  int width = 640;
  int height = 480;
  double focal_px = 520.0;
  double baseline_m = 0.06;
  double wall_z = 1.4;    // textured wall, fronto-parallel
  double table_y = 0.16;  // horizontal table top (y down), from the camera's height
  double vase_x = -0.01;  // vase axis
  double vase_z = 0.60;
  double vase_height = 0.32;
  unsigned seed = 7;
  int supersample = 3;  // per axis
  double noise_sigma = 1.5;
};

using Vec3 = cv::Vec3d;

double hash01(int x, int y, int z, unsigned seed) {
  std::uint32_t h = static_cast<std::uint32_t>(x) * 374761393U +
                    static_cast<std::uint32_t>(y) * 668265263U +
                    static_cast<std::uint32_t>(z) * 2147483647U + seed * 2246822519U;
  h = (h ^ (h >> 13U)) * 1274126177U;
  h ^= h >> 16U;
  return static_cast<double>(h & 0xFFFFFFU) / static_cast<double>(0xFFFFFF);
}

// Smooth value noise in 2-D, several octaves: gives stereo matching texture on every surface.
double value_noise(double u, double v, unsigned seed) {
  double sum = 0.0;
  double amp = 0.5;
  double freq = 1.0;
  for (int octave = 0; octave < 5; ++octave) {
    const double x = u * freq;
    const double y = v * freq;
    const int xi = static_cast<int>(std::floor(x));
    const int yi = static_cast<int>(std::floor(y));
    const double fx = x - xi;
    const double fy = y - yi;
    const double sx = fx * fx * (3 - 2 * fx);
    const double sy = fy * fy * (3 - 2 * fy);
    const auto o = static_cast<unsigned>(octave);
    const double a = hash01(xi, yi, 0, seed + o);
    const double b = hash01(xi + 1, yi, 0, seed + o);
    const double c = hash01(xi, yi + 1, 0, seed + o);
    const double d = hash01(xi + 1, yi + 1, 0, seed + o);
    sum += amp * ((a * (1 - sx) + b * sx) * (1 - sy) + (c * (1 - sx) + d * sx) * sy);
    amp *= 0.5;
    freq *= 2.0;
  }
  return sum / 0.97;  // ~[0, 1]
}

struct Hit {
  double t = 0;
  Vec3 colour;  // linear-ish RGB in [0, 1] before shading
  Vec3 normal;
  bool vase = false;
};

class Scene {
 public:
  explicit Scene(const Settings& s) : s_(s) {}

  // Vase profile: radius as a function of height fraction h in [0, 1] (0 = foot, 1 = rim).
  [[nodiscard]] double radius(double h) const {
    const double belly = 0.075 * std::exp(-std::pow((h - 0.35) / 0.28, 2.0));
    const double neck = 0.028 + 0.012 * std::pow(std::max(0.0, h - 0.75) / 0.25, 2.0);
    return std::max(neck, 0.03 + belly);
  }

  [[nodiscard]] std::optional<Hit> trace(const Vec3& origin, const Vec3& dir,
                                         bool with_vase) const {
    std::optional<Hit> best;
    // Wall.
    if (dir[2] > 1e-9) {
      const double t = (s_.wall_z - origin[2]) / dir[2];
      const Vec3 p = origin + t * dir;
      const double n = value_noise(p[0] * 9.0, p[1] * 9.0, s_.seed);
      const double stripes = 0.5 + 0.5 * std::sin(p[0] * 40.0 + 6.0 * n);
      const Vec3 base(0.62 + 0.25 * n, 0.58 + 0.2 * n, 0.50 + 0.12 * stripes);
      best = Hit{t, base, Vec3(0, 0, -1), false};
    }
    // Table top (y = table_y, below the camera since y points down), in front of the wall.
    if (dir[1] > 1e-9) {
      const double t = (s_.table_y - origin[1]) / dir[1];
      const Vec3 p = origin + t * dir;
      if (t > 0 && p[2] < s_.wall_z && (!best || t < best->t)) {
        // Grain runs towards the wall (across the image rows), never along them: texture parallel
        // to the epipolar lines gives a stereo matcher nothing to match.
        const double grain = value_noise(p[0] * 40.0, p[2] * 4.0, s_.seed + 17);
        const double fine = value_noise(p[0] * 70.0, p[2] * 70.0, s_.seed + 29);
        const Vec3 wood(0.42 + 0.16 * grain + 0.16 * fine, 0.28 + 0.10 * grain + 0.10 * fine,
                        0.16 + 0.05 * grain + 0.05 * fine);
        best = Hit{t, wood, Vec3(0, -1, 0), false};
      }
    }
    if (with_vase) {
      if (auto v = trace_vase(origin, dir); v && (!best || v->t < best->t)) best = v;
    }
    return best;
  }

 private:
  // March along the ray inside the vase's bounding cylinder, then bisect to the surface.
  [[nodiscard]] std::optional<Hit> trace_vase(const Vec3& origin, const Vec3& dir) const {
    const double top = s_.table_y - s_.vase_height;
    auto inside = [&](const Vec3& p, double& h) {
      if (p[1] < top || p[1] > s_.table_y) return false;
      h = (s_.table_y - p[1]) / s_.vase_height;
      const double dx = p[0] - s_.vase_x;
      const double dz = p[2] - s_.vase_z;
      return dx * dx + dz * dz < radius(h) * radius(h);
    };
    const double t0 = s_.vase_z - 0.15;
    const double t1 = s_.vase_z + 0.15;
    constexpr double kStep = 0.002;
    double h = 0;
    double prev = t0 / dir[2];
    for (double z = t0; z <= t1; z += kStep * dir[2]) {
      const double t = z / dir[2];
      if (inside(origin + t * dir, h)) {
        double lo = prev;
        double hi = t;
        for (int i = 0; i < 30; ++i) {
          const double mid = 0.5 * (lo + hi);
          (inside(origin + mid * dir, h) ? hi : lo) = mid;
        }
        const Vec3 p = origin + hi * dir;
        h = std::clamp((s_.table_y - p[1]) / s_.vase_height, 0.0, 1.0);
        const double dh = 1e-3;
        const double slope = (radius(h + dh) - radius(h - dh)) / (2 * dh * s_.vase_height);
        const double dx = p[0] - s_.vase_x;
        const double dz = p[2] - s_.vase_z;
        const double rr = std::hypot(dx, dz);
        Vec3 n(dx / rr, slope,
               dz / rr);  // y component: the surface leans outwards as radius grows upwards
        n /= cv::norm(n);
        return Hit{hi, vase_colour(std::atan2(dz, dx), h), n, true};
      }
      prev = t;
    }
    return std::nullopt;
  }

  // A painted pot: terracotta body, a blue band with cream dots, a dark green neck and a cream rim.
  [[nodiscard]] Vec3 vase_colour(double angle, double h) const {
    const double grain = value_noise(angle * 8.0, h * 30.0, s_.seed + 41);
    const double jitter = 0.9 + 0.2 * grain;  // matching texture without changing the hue
    Vec3 c(0.78, 0.36, 0.20);                 // terracotta
    if (h > 0.28 && h < 0.46) {
      c = Vec3(0.16, 0.28, 0.62);  // blue band
      const double u =
          std::fmod(angle + std::numbers::pi, std::numbers::pi / 6.0) / (std::numbers::pi / 6.0);
      const double v = (h - 0.37) / 0.05;
      if (std::pow(u - 0.5, 2.0) * 4.0 + v * v < 0.5) c = Vec3(0.92, 0.86, 0.70);  // dots
    } else if (h > 0.70 && h < 0.93) {
      c = Vec3(0.18, 0.40, 0.26);  // green neck
    } else if (h >= 0.93) {
      c = Vec3(0.92, 0.86, 0.70);  // rim
    }
    return c * jitter;
  }

  Settings s_;
};

cv::Mat render(const Scene& scene, const Settings& s, double camera_x, bool with_vase,
               cv::Mat* mask, std::mt19937& rng) {
  cv::Mat img(s.height, s.width, CV_8UC3);
  if (mask != nullptr) *mask = cv::Mat::zeros(s.height, s.width, CV_8UC1);
  const Vec3 light = cv::normalize(Vec3(-0.5, -0.8, -0.6));
  const double cx = (s.width - 1) / 2.0;
  const double cy = (s.height - 1) / 2.0;
  std::normal_distribution<double> noise(0.0, s.noise_sigma);
  const int ss = s.supersample;
  for (int y = 0; y < s.height; ++y) {
    for (int x = 0; x < s.width; ++x) {
      Vec3 acc(0, 0, 0);
      int vase_samples = 0;
      for (int sy = 0; sy < ss; ++sy) {
        for (int sx = 0; sx < ss; ++sx) {
          const double u = x + (sx + 0.5) / ss - 0.5;
          const double v = y + (sy + 0.5) / ss - 0.5;
          const Vec3 dir = cv::normalize(Vec3((u - cx) / s.focal_px, (v - cy) / s.focal_px, 1.0));
          const auto hit = scene.trace(Vec3(camera_x, 0, 0), dir, with_vase);
          if (!hit) continue;
          const double diffuse = std::max(0.0, -hit->normal.dot(light));
          acc += hit->colour * (0.40 + 0.65 * diffuse);
          vase_samples += hit->vase ? 1 : 0;
        }
      }
      acc /= static_cast<double>(ss * ss);
      auto to8 = [&](double c) {
        return cv::saturate_cast<unsigned char>(
            255.0 * std::pow(std::clamp(c, 0.0, 1.0), 1.0 / 1.1) + noise(rng));
      };
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(to8(acc[2]), to8(acc[1]), to8(acc[0]));
      if (mask != nullptr && 2 * vase_samples > ss * ss) mask->at<unsigned char>(y, x) = 255;
    }
  }
  return img;
}

void write_calibration(const std::filesystem::path& path, const Settings& s) {
  const double cx = (s.width - 1) / 2.0;
  const double cy = (s.height - 1) / 2.0;
  const cv::Mat m = (cv::Mat_<double>(3, 3) << s.focal_px, 0, cx, 0, s.focal_px, cy, 0, 0, 1);
  const cv::Mat d = cv::Mat::zeros(1, 5, CV_64F);
  const cv::Mat r = cv::Mat::eye(3, 3, CV_64F);
  const cv::Mat t = (cv::Mat_<double>(3, 1) << -s.baseline_m, 0, 0);
  cv::Mat p1 = cv::Mat::zeros(3, 4, CV_64F);
  m.copyTo(p1(cv::Rect(0, 0, 3, 3)));
  cv::Mat p2 = p1.clone();
  p2.at<double>(0, 3) = -s.focal_px * s.baseline_m;
  const cv::Mat q = (cv::Mat_<double>(4, 4) << 1, 0, 0, -cx, 0, 1, 0, -cy, 0, 0, 0, s.focal_px, 0,
                     0, 1.0 / s.baseline_m, 0);
  cv::FileStorage fs(path.string(), cv::FileStorage::WRITE);
  fs << "image_width" << s.width << "image_height" << s.height;
  fs << "M1" << m << "D1" << d << "M2" << m << "D2" << d;
  fs << "R" << r << "T" << t << "R1" << r << "R2" << r << "P1" << p1 << "P2" << p2 << "Q" << q;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Render Easel's bundled sample stereo scene (vase on a table)"};
  Settings s;
  std::string out;
  app.add_option("--out", out, "Output folder")->required();
  app.add_option("--width", s.width, "Image width")->check(CLI::Range(64, 4096));
  app.add_option("--height", s.height, "Image height")->check(CLI::Range(48, 4096));
  app.add_option("--seed", s.seed, "Texture and noise seed");
  CLI11_PARSE(app, argc, argv);
  s.focal_px = 520.0 * s.width / 640.0;

  const std::filesystem::path dir(out);
  std::filesystem::create_directories(dir);
  const Scene scene(s);
  std::mt19937 rng(s.seed);
  cv::Mat mask;
  const std::vector<int> jpeg = {cv::IMWRITE_JPEG_QUALITY, 95};
  cv::imwrite((dir / "left.jpg").string(), render(scene, s, 0.0, true, &mask, rng), jpeg);
  cv::imwrite((dir / "right.jpg").string(), render(scene, s, s.baseline_m, true, nullptr, rng),
              jpeg);
  cv::imwrite((dir / "background_left.jpg").string(), render(scene, s, 0.0, false, nullptr, rng),
              jpeg);
  cv::imwrite((dir / "background_right.jpg").string(),
              render(scene, s, s.baseline_m, false, nullptr, rng), jpeg);
  cv::imwrite((dir / "mask_gt.png").string(), mask);
  write_calibration(dir / "stereo.yml", s);
  std::cout << "wrote the sample scene to " << dir << " (vase covers " << cv::countNonZero(mask)
            << " pixels; disparity " << s.focal_px * s.baseline_m / s.vase_z
            << " px at the vase axis, " << s.focal_px * s.baseline_m / s.wall_z
            << " px at the wall)\n";
  return 0;
}
