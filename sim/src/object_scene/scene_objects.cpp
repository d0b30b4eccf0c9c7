#include "scene_objects.hpp"

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "texture.hpp"

namespace easel::sim::scene_detail {
namespace {

using Rgb = Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

const Rgb kCream(0.92, 0.86, 0.70);
const Rgb kSkin(0.93, 0.74, 0.58);

// The albedo modulated by noise: real surfaces are never one flat colour, and a stereo matcher
// needs that fine structure; the hue stays, so the object's colours remain few.
Rgb grain(const Rgb& colour, float noise, double depth) {
  return colour * (1.0 - depth / 2.0 + depth * static_cast<double>(noise));
}

double frac(double x) {
  return x - std::floor(x);
}

// A texture from colour(u, v) (texel centres, 0..1) with noise grain of `cells` cells.
cv::Mat surface(cv::Size size, double cells_x, double cells_y, double depth, std::uint32_t seed,
                const std::function<Rgb(double u, double v)>& colour) {
  const cv::Mat noise = value_noise(size, cells_x, cells_y, 5, seed);
  return paint(size, [&](int x, int y) -> Rgb {
    const double u = (x + 0.5) / size.width;
    const double v = (y + 0.5) / size.height;
    return grain(colour(u, v), noise.at<float>(y, x), depth);
  });
}

cv::Mat plain(const Rgb& colour, cv::Size size, double cells, std::uint32_t seed) {
  return surface(size, cells, cells * size.height / size.width, 0.3, seed,
                 [&](double, double) -> Rgb { return colour; });
}

Eigen::Isometry3d translation(double x, double y, double z) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

Eigen::Isometry3d turned(const Eigen::Isometry3d& pose, double angle_rad,
                         const Eigen::Vector3d& axis) {
  return pose * Eigen::AngleAxisd(angle_rad, axis);
}

UvMesh moved(const UvMesh& m, const Eigen::Isometry3d& pose) {
  UvMesh out;
  append(out, m, pose);
  return out;
}

UvMesh cylinder(double radius, double length) {
  return revolve({{0.0, 0.0}, {radius, 0.0}, {radius, length}, {0.0, length}}, 48);
}

// The six faces of a box standing on z = 0 centred on the z axis, each with the whole texture.
UvMesh box(double sx, double sy, double sz) {
  const double x = sx / 2;
  const double y = sy / 2;
  UvMesh m;
  append(m, quad({-x, -y, sz}, {sx, 0, 0}, {0, 0, -sz}));  // front (-y)
  append(m, quad({x, y, sz}, {-sx, 0, 0}, {0, 0, -sz}));   // back
  append(m, quad({x, -y, sz}, {0, sy, 0}, {0, 0, -sz}));   // +x side
  append(m, quad({-x, y, sz}, {0, -sy, 0}, {0, 0, -sz}));  // -x side
  append(m, quad({-x, y, sz}, {sx, 0, 0}, {0, -sy, 0}));   // top
  append(m, quad({-x, y, 0}, {sx, 0, 0}, {0, -sy, 0}));    // bottom
  return m;
}

std::vector<TexturedPart> vase(std::uint32_t seed) {
  constexpr double kHeight = 0.32;
  auto radius = [](double h) {
    const double belly = 0.075 * std::exp(-std::pow((h - 0.35) / 0.28, 2.0));
    const double neck = 0.028 + 0.012 * std::pow(std::max(0.0, h - 0.75) / 0.25, 2.0);
    return std::max(neck, 0.03 + belly);
  };
  std::vector<std::pair<double, double>> profile{{0.0, 0.0}};
  for (int i = 0; i <= 64; ++i)
    profile.emplace_back(radius(i / 64.0), kHeight * i / 64.0);
  profile.emplace_back(0.0, kHeight);
  // Terracotta, a blue band with cream dots, a green neck and a cream rim.
  cv::Mat texture = surface({1024, 512}, 48, 24, 0.22, seed + 41, [](double u, double v) -> Rgb {
    const double h = 1.0 - v;
    if (h > 0.28 && h < 0.46) {
      const double du = frac(u * 12.0) - 0.5;
      const double dv = (h - 0.37) / 0.05;
      return du * du * 4.0 + dv * dv < 0.5 ? kCream : Rgb(0.16, 0.28, 0.62);
    }
    if (h > 0.70 && h < 0.93) return Rgb(0.18, 0.40, 0.26);
    if (h >= 0.93) return kCream;
    return Rgb(0.78, 0.36, 0.20);
  });
  return {{revolve(profile, 96), texture}};
}

std::vector<TexturedPart> mug(std::uint32_t seed) {
  constexpr double kRadius = 0.045;
  constexpr double kHeight = 0.11;
  constexpr double kWall = 0.005;
  constexpr double kFill = 0.012;  // coffee below the rim
  const Rgb glaze(0.72, 0.10, 0.12);
  const UvMesh body = revolve({{0.0, 0.0},
                               {kRadius, 0.0},
                               {kRadius, kHeight},
                               {kRadius - kWall, kHeight},
                               {kRadius - kWall, kHeight - kFill}},
                              96);
  cv::Mat body_texture =
      surface({1024, 256}, 48, 12, 0.22, seed + 51, [&](double u, double v) -> Rgb {
        const double h = 1.0 - v;
        if (h > 0.94) return kCream;
        if (h > 0.45 && h < 0.70) {
          const double du = frac(u * 16.0) - 0.5;
          const double dv = (h - 0.575) / 0.06;
          return du * du * 6.0 + dv * dv < 0.6 ? Rgb(0.15, 0.25, 0.60) : kCream;
        }
        return glaze;
      });
  // The handle's ends sink into the body; the hole between them shows the wall behind.
  const UvMesh handle =
      moved(torus_arc(0.032, 0.0085, -1.9, 1.9, 48, 16), translation(kRadius + 0.008, 0.0, 0.058));
  return {{body, body_texture},
          {disc(kRadius - kWall, kHeight - kFill, 64),
           plain({0.24, 0.13, 0.07}, {256, 256}, 16, seed + 52)},
          {handle, plain(glaze, {256, 64}, 24, seed + 53)}};
}

std::vector<TexturedPart> ball(std::uint32_t seed) {
  constexpr double kRadius = 0.075;
  const std::array<Rgb, 6> gores{Rgb(0.85, 0.12, 0.10), Rgb(0.95, 0.80, 0.12),
                                 Rgb(0.12, 0.30, 0.75), Rgb(0.92, 0.92, 0.88),
                                 Rgb(0.15, 0.60, 0.25), Rgb(0.95, 0.50, 0.10)};
  cv::Mat texture = surface({1024, 512}, 48, 24, 0.22, seed + 61, [&](double u, double v) -> Rgb {
    if (v < 0.08 || v > 0.92) return gores[3];
    return gores[static_cast<std::size_t>(std::min(5.0, std::floor(u * 6.0)))];
  });
  return {{moved(sphere(kRadius, 96, 48), translation(0, 0, kRadius)), texture}};
}

std::vector<TexturedPart> book(std::uint32_t seed) {
  constexpr double kW = 0.16;
  constexpr double kD = 0.035;
  constexpr double kH = 0.23;
  // Turned so the page edges face the camera too: two visible faces of different texture.
  const Eigen::Isometry3d pose =
      turned(Eigen::Isometry3d::Identity(), -25.0 * kPi / 180.0, Eigen::Vector3d::UnitZ());
  const Rgb cover(0.10, 0.16, 0.42);
  const Rgb pages(0.93, 0.90, 0.80);
  const cv::Size front_size(512, 736);
  const cv::Mat letters = value_noise(front_size, 30, 60, 2, seed + 72);
  cv::Mat front = surface(front_size, 24, 34, 0.25, seed + 71, [&](double u, double v) -> Rgb {
    if (v > 0.80 && v < 0.88) return Rgb(0.78, 0.14, 0.12);
    if (u > 0.12 && u < 0.88 && v > 0.12 && v < 0.36) {
      const int x = static_cast<int>(u * front_size.width);
      const int y = static_cast<int>(v * front_size.height);
      const bool ink =
          v > 0.18 && v < 0.30 && u > 0.18 && u < 0.82 && letters.at<float>(y, x) > 0.62;
      return ink ? Rgb(0.45, 0.08, 0.06) : Rgb(0.95, 0.80, 0.20);
    }
    return cover;
  });
  const cv::Mat page_edges =
      surface({128, 736}, 4, 90, 0.35, seed + 73, [&](double, double) -> Rgb { return pages; });
  const cv::Mat plain_cover = plain(cover, {256, 368}, 24, seed + 74);
  const double x = kW / 2;
  const double y = kD / 2;
  return {{moved(quad({-x, -y, kH}, {kW, 0, 0}, {0, 0, -kH}), pose), front},
          {moved(quad({x, y, kH}, {-kW, 0, 0}, {0, 0, -kH}), pose), plain_cover},
          {moved(quad({x, -y, kH}, {0, kD, 0}, {0, 0, -kH}), pose), page_edges},
          {moved(quad({-x, y, kH}, {0, -kD, 0}, {0, 0, -kH}), pose), plain_cover},
          {moved(quad({-x, y, kH}, {kW, 0, 0}, {0, -kD, 0}), pose), page_edges},
          {moved(quad({-x, y, 0}, {kW, 0, 0}, {0, -kD, 0}), pose), page_edges}};
}

std::vector<TexturedPart> bottle(std::uint32_t seed) {
  constexpr double kHeight = 0.275;
  std::vector<std::pair<double, double>> profile{{0.0, 0.0}, {0.036, 0.0}, {0.036, 0.16}};
  for (int i = 1; i <= 12; ++i) {
    const double t = i / 12.0;
    profile.emplace_back(0.013 + 0.023 * std::cos(t * kPi / 2.0), 0.16 + 0.055 * t);
  }
  for (const auto& p : std::vector<std::pair<double, double>>{{0.013, 0.245},
                                                              {0.015, 0.245},
                                                              {0.015, 0.25},
                                                              {0.016, 0.25},
                                                              {0.016, kHeight},
                                                              {0.0, kHeight}}) {
    profile.push_back(p);
  }
  // Green glass, a white label with a red stripe and a blue logo, a red cap.
  cv::Mat texture = surface({1024, 768}, 48, 36, 0.22, seed + 81, [](double u, double v) -> Rgb {
    const double z = (1.0 - v) * kHeight;
    if (z >= 0.25) return Rgb(0.80, 0.12, 0.10);
    if (z > 0.04 && z < 0.125) {
      if (z > 0.095 && z < 0.11) return Rgb(0.80, 0.12, 0.10);
      const double du = (u - 0.5) / 0.07;
      const double dz = (z - 0.065) / 0.015;
      return du * du + dz * dz < 1.0 ? Rgb(0.12, 0.25, 0.65) : Rgb(0.94, 0.94, 0.90);
    }
    return Rgb(0.10, 0.42, 0.20);
  });
  return {{revolve(profile, 96), texture}};
}

std::vector<TexturedPart> figure(std::uint32_t seed) {
  const Eigen::Isometry3d base =
      turned(Eigen::Isometry3d::Identity(), -12.0 * kPi / 180.0, Eigen::Vector3d::UnitZ());
  const Rgb shirt(0.80, 0.15, 0.12);
  std::vector<TexturedPart> parts;
  const cv::Mat jeans = plain({0.16, 0.25, 0.50}, {256, 256}, 24, seed + 91);
  const cv::Mat shoes = plain({0.25, 0.15, 0.08}, {128, 128}, 12, seed + 92);
  const cv::Mat skin = plain(kSkin, {128, 128}, 12, seed + 93);
  for (const double side : {-1.0, 1.0}) {
    // The gap between the legs and between arm and body: holes and concavities in the mask.
    parts.push_back(
        {moved(cylinder(0.02, 0.09), base * translation(side * 0.027, 0.0, 0.02)), jeans});
    parts.push_back(
        {moved(box(0.042, 0.06, 0.02), base * translation(side * 0.027, -0.008, 0.0)), shoes});
    const Eigen::Isometry3d shoulder = turned(base * translation(side * 0.057, 0.0, 0.205),
                                              side * 160.0 * kPi / 180.0, Eigen::Vector3d::UnitY());
    parts.push_back({moved(cylinder(0.014, 0.10), shoulder),
                     surface({256, 256}, 24, 24, 0.3, seed + 94,
                             [&](double, double v) -> Rgb { return v < 0.3 ? kSkin : shirt; })});
  }
  parts.push_back({moved(box(0.10, 0.05, 0.10), base * translation(0.0, 0.0, 0.11)),
                   surface({256, 256}, 24, 24, 0.3, seed + 95, [&](double u, double v) -> Rgb {
                     if (v > 0.86) return Rgb(0.35, 0.20, 0.10);  // belt
                     const double du = u - 0.5;
                     const double dv = v - 0.4;
                     return du * du + dv * dv < 0.02 ? Rgb(0.95, 0.80, 0.15) : shirt;
                   })});
  parts.push_back({moved(cylinder(0.014, 0.02), base * translation(0.0, 0.0, 0.205)), skin});
  parts.push_back({moved(sphere(0.042, 64, 32), base * translation(0.0, 0.0, 0.262)),
                   surface({512, 256}, 24, 12, 0.25, seed + 96, [](double u, double v) -> Rgb {
                     const bool back = u < 0.25 || u > 0.75;
                     if (v < 0.33 || (back && v < 0.6)) return Rgb(0.30, 0.18, 0.08);  // hair
                     for (const double eye : {0.45, 0.55}) {
                       const double du = (u - eye) / 0.018;
                       const double dv = (v - 0.47) / 0.035;
                       if (du * du + dv * dv < 1.0) return Rgb(0.08, 0.08, 0.10);
                     }
                     if (std::abs(v - 0.62) < 0.018 && std::abs(u - 0.5) < 0.045)
                       return Rgb(0.70, 0.15, 0.15);  // mouth
                     return kSkin;
                   })});
  return parts;
}

}  // namespace

std::vector<TexturedPart> make_object(SceneObject object, std::uint32_t seed) {
  switch (object) {
    case SceneObject::vase:
      return vase(seed);
    case SceneObject::mug:
      return mug(seed);
    case SceneObject::ball:
      return ball(seed);
    case SceneObject::book:
      return book(seed);
    case SceneObject::bottle:
      return bottle(seed);
    case SceneObject::figure:
      return figure(seed);
  }
  throw std::invalid_argument("make_object: unknown SceneObject");
}

TexturedPart make_table(double near_y, double far_y, double half_width, std::uint32_t seed) {
  const double depth = far_y - near_y;
  // About 1 mm per texel: the table's nearest visible part is ~0.35 m from the camera.
  const cv::Size size(static_cast<int>(2.0 * half_width * 1000.0),
                      static_cast<int>(depth * 1000.0));
  const cv::Mat grain = value_noise(size, 2.0 * half_width * 40.0, depth * 4.0, 5, seed + 17);
  const cv::Mat fine = value_noise(size, 2.0 * half_width * 70.0, depth * 70.0, 4, seed + 29);
  cv::Mat texture = paint(size, [&](int x, int y) -> Rgb {
    const double g = grain.at<float>(y, x);
    const double f = fine.at<float>(y, x);
    return Rgb(0.42 + 0.16 * g + 0.16 * f, 0.28 + 0.10 * g + 0.10 * f, 0.16 + 0.05 * g + 0.05 * f);
  });
  return {quad({-half_width, near_y, 0.0}, {2.0 * half_width, 0.0, 0.0}, {0.0, depth, 0.0}),
          texture};
}

TexturedPart make_wall(double distance, double half_width, double z_min, double z_max,
                       std::uint32_t seed) {
  const double height = z_max - z_min;
  // ~1.5 mm per texel; a pixel covers ~2.7 mm at 1.4 m.
  const cv::Size size(static_cast<int>(2.0 * half_width / 0.0015),
                      static_cast<int>(height / 0.0015));
  const cv::Mat coarse = value_noise(size, 2.0 * half_width * 9.0, height * 9.0, 5, seed);
  const cv::Mat fine = value_noise(size, 2.0 * half_width * 60.0, height * 60.0, 3, seed + 5);
  cv::Mat texture = paint(size, [&](int x, int y) -> Rgb {
    const double n = coarse.at<float>(y, x);
    const double f = fine.at<float>(y, x);
    const double metres_x = (x + 0.5) / size.width * 2.0 * half_width;
    // Vertical stripes, bent by the noise: structure across the epipolar lines.
    const double stripes = 0.5 + 0.5 * std::sin(metres_x * 40.0 + 6.0 * n);
    const double jitter = 0.92 + 0.16 * f;
    return Rgb(0.62 + 0.25 * n, 0.58 + 0.2 * n, 0.50 + 0.12 * stripes) * jitter;
  });
  return {quad({-half_width, distance, z_max}, {2.0 * half_width, 0.0, 0.0}, {0.0, 0.0, -height}),
          texture};
}

}  // namespace easel::sim::scene_detail
