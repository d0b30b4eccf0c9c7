#include "easel/sim/object_scene.hpp"

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "scene_objects.hpp"

namespace easel::sim {
namespace {

constexpr std::uint32_t kObjectId = 1;
constexpr std::uint32_t kTableId = 2;
constexpr std::uint32_t kWallId = 3;

struct NamedObject {
  SceneObject object;
  const char* name;
  const char* description;
};

const std::vector<NamedObject>& catalogue() {
  static const std::vector<NamedObject> list{
      {SceneObject::vase, "vase",
       "painted vase of revolution: terracotta, blue band with cream dots, green neck (the "
       "sample)"},
      {SceneObject::mug, "mug",
       "red mug with a dotted band and a handle whose hole shows the wall (a hole in the mask)"},
      {SceneObject::ball, "ball", "six-colour beach ball touching the table at one point"},
      {SceneObject::book, "book",
       "standing book turned 25 degrees: blue cover with a title block, cream page edges"},
      {SceneObject::bottle, "bottle", "green bottle with a label and a red cap (a thin neck)"},
      {SceneObject::figure, "figure",
       "toy figure: legs and arms apart from the body (gaps and concavities in the mask)"},
  };
  return list;
}

const NamedObject& entry(SceneObject object) {
  for (const auto& e : catalogue())
    if (e.object == object) return e;
  throw std::invalid_argument("SceneObject: unknown value");
}

// Sensor noise drawn per image: independent between the views, like a camera's.
cv::Mat with_noise(const cv::Mat& bgr, double sigma, std::uint64_t seed) {
  if (sigma <= 0.0) return bgr;
  cv::Mat noise(bgr.size(), CV_32FC3);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, sigma);
  cv::Mat f;
  bgr.convertTo(f, CV_32FC3);
  cv::Mat out;
  cv::Mat(f + noise).convertTo(out, CV_8UC3);
  return out;
}

cv::Mat downsample(const cv::Mat& image, int factor) {
  if (factor == 1) return image;
  cv::Mat out;
  cv::resize(image, out, cv::Size(image.cols / factor, image.rows / factor), 0, 0, cv::INTER_AREA);
  return out;
}

StereoHead head_for(const ObjectSceneOptions& o, int supersample) {
  StereoHead head;
  const double f = o.focal_px * o.width / 640.0 * supersample;
  // Pixel centres at integers: sample s of pixel x lies at x·n + s with n samples per pixel.
  const double cx = ((o.width - 1) / 2.0 + 0.5) * supersample - 0.5;
  const double cy = ((o.height - 1) / 2.0 + 0.5) * supersample - 0.5;
  head.intrinsics = {o.width * supersample, o.height * supersample, f, f, cx, cy};
  const Eigen::Vector3d eye(0.0, 0.0, o.eye_height_m);
  head.left_pose = look_at(eye, eye + Eigen::Vector3d::UnitY());
  head.baseline_m = o.baseline_m;
  return head;
}

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("ObjectSceneOptions." + message);
}

}  // namespace

const std::vector<SceneObject>& all_scene_objects() {
  static const std::vector<SceneObject> list = [] {
    std::vector<SceneObject> v;
    for (const auto& e : catalogue())
      v.push_back(e.object);
    return v;
  }();
  return list;
}

std::string scene_object_name(SceneObject object) {
  return entry(object).name;
}

std::string scene_object_description(SceneObject object) {
  return entry(object).description;
}

SceneObject parse_scene_object(const std::string& name) {
  std::string known;
  for (const auto& e : catalogue()) {
    if (name == e.name) return e.object;
    known += (known.empty() ? "" : ", ") + std::string(e.name);
  }
  throw std::invalid_argument("unknown scene object '" + name + "' (known: " + known + ")");
}

void validate(const ObjectSceneOptions& o) {
  require(o.width >= 64 && o.width <= 4096, "width: must be in 64..4096");
  require(o.height >= 48 && o.height <= 4096, "height: must be in 48..4096");
  require(std::isfinite(o.focal_px) && o.focal_px > 0.0, "focal_px: must be positive");
  require(std::isfinite(o.baseline_m) && o.baseline_m > 0.0 && o.baseline_m < 1.0,
          "baseline_m: must be in (0, 1) m");
  require(std::isfinite(o.eye_height_m) && o.eye_height_m > 0.0 && o.eye_height_m < 1.0,
          "eye_height_m: must be in (0, 1) m");
  require(std::isfinite(o.object_distance_m) && o.object_distance_m > 0.2,
          "object_distance_m: must exceed 0.2 m");
  require(std::isfinite(o.object_offset_m) && std::abs(o.object_offset_m) < 0.5,
          "object_offset_m: must be within ±0.5 m");
  require(std::isfinite(o.wall_distance_m) && o.wall_distance_m > o.object_distance_m + 0.2 &&
              o.wall_distance_m < 10.0,
          "wall_distance_m: must lie 0.2 m or more behind the object and within 10 m");
  require(o.supersample >= 1 && o.supersample <= 4, "supersample: must be in 1..4");
  require(std::isfinite(o.noise_sigma) && o.noise_sigma >= 0.0 && o.noise_sigma <= 50.0,
          "noise_sigma: must be in [0, 50]");
}

ObjectScene render_object_scene(Renderer& renderer, const ObjectSceneOptions& o) {
  validate(o);
  const int n = o.supersample;
  const StereoHead big = head_for(o, n);

  const auto wall = scene_detail::make_wall(o.wall_distance_m, 1.5, -0.1, 1.3, o.seed);
  const auto table = scene_detail::make_table(0.05, o.wall_distance_m, 1.0, o.seed);
  std::vector<int> handles{
      renderer.add_textured_mesh(wall.geometry.mesh, wall.geometry.uv, wall.texture, kWallId),
      renderer.add_textured_mesh(table.geometry.mesh, table.geometry.uv, table.texture, kTableId)};
  std::vector<int> object_handles;
  Eigen::Isometry3d place = Eigen::Isometry3d::Identity();
  place.translation() = Eigen::Vector3d(o.object_offset_m, o.object_distance_m, 0.0);
  for (const auto& part : scene_detail::make_object(o.object, o.seed)) {
    object_handles.push_back(renderer.add_textured_mesh(part.geometry.mesh, part.geometry.uv,
                                                        part.texture, kObjectId, place));
  }
  auto set_object_visible = [&](bool visible) {
    for (const int h : object_handles)
      renderer.set_visible(h, visible);
  };

  ObjectScene scene;
  const StereoFrames with = render_stereo(renderer, big);
  set_object_visible(false);
  const StereoFrames without = render_stereo(renderer, big);
  for (const int h : handles)
    renderer.set_visible(h, false);

  const std::uint64_t noise_seed = static_cast<std::uint64_t>(o.seed) * 4 + 1;
  scene.left = with_noise(downsample(with.left.bgr, n), o.noise_sigma, noise_seed);
  scene.right = with_noise(downsample(with.right.bgr, n), o.noise_sigma, noise_seed + 1);
  scene.background_left =
      with_noise(downsample(without.left.bgr, n), o.noise_sigma, noise_seed + 2);
  scene.background_right =
      with_noise(downsample(without.right.bgr, n), o.noise_sigma, noise_seed + 3);
  cv::Mat coverage;
  cv::Mat(with.left.ids == static_cast<int>(kObjectId)).convertTo(coverage, CV_32F, 1.0 / 255.0);
  scene.mask_gt = downsample(coverage, n) > 0.5;

  scene.head = head_for(o, 1);
  scene.calibration = scene.head.calibration();
  return scene;
}

void write_object_scene(const ObjectScene& scene, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  const std::vector<int> jpeg{cv::IMWRITE_JPEG_QUALITY, 95};
  auto write = [&](const std::string& name, const cv::Mat& image) {
    const auto path = dir / name;
    const bool is_jpeg = path.extension() == ".jpg";
    if (!cv::imwrite(path.string(), image, is_jpeg ? jpeg : std::vector<int>{})) {
      throw std::runtime_error("write_object_scene: cannot write " + path.string());
    }
  };
  write("left.jpg", scene.left);
  write("right.jpg", scene.right);
  write("background_left.jpg", scene.background_left);
  write("background_right.jpg", scene.background_right);
  write("mask_gt.png", scene.mask_gt);
  perception::write_stereo_calibration(dir / "stereo.yml", scene.calibration);
}

}  // namespace easel::sim
