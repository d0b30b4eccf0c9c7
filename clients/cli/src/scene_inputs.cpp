#include "scene_inputs.hpp"

#include <unistd.h>

#include <atomic>
#include <cctype>
#include <stdexcept>
#include <system_error>

#include "easel/pipeline/resources.hpp"

namespace easel::cli {
namespace fs = std::filesystem;

namespace {

bool is_plain_name(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (const char c : name) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u) == 0 && c != '_' && c != '-') return false;
  }
  return true;
}

std::optional<fs::path> first_existing(const fs::path& dir, const std::vector<std::string>& names) {
  for (const auto& n : names)
    if (fs::is_regular_file(dir / n)) return dir / n;
  return std::nullopt;
}

}  // namespace

pipeline::JobInputs sample_inputs(const std::string& name) {
  // A plain name can never step out of assets/samples.
  if (!is_plain_name(name))
    throw std::invalid_argument("--sample: '" + name + "' is not a sample name");
  fs::path dir;
  try {
    dir = pipeline::find_resource(fs::path("assets/samples") / name);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument("--sample: no bundled sample '" + name + "': " + e.what());
  }
  auto image = [&](const std::string& field) {
    return first_existing(dir, {field + ".jpg", field + ".png"});
  };
  const auto left = image("left");
  const auto right = image("right");
  if (!left || !right) {
    throw std::invalid_argument("--sample: no bundled sample '" + name + "' (looked in " +
                                dir.string() + ")");
  }
  pipeline::JobInputs in;
  in.left = *left;
  in.right = *right;
  in.background_left = image("background_left");
  in.background_right = image("background_right");
  in.calibration = first_existing(dir, {"stereo.yml", "stereo.yaml", "calibration.yml"});
  return in;
}

sim::SceneObject scene_from_name(const std::string& name) {
  if (name == "sample") return sim::SceneObject::vase;
  return sim::parse_scene_object(name);
}

std::string scene_names_help() {
  std::string s = "sample (the bundled sample's vase)";
  for (const auto o : sim::all_scene_objects())
    s += ", " + sim::scene_object_name(o);
  return s;
}

RenderedScene render_scene_inputs(sim::Renderer& renderer, const sim::ObjectSceneOptions& options,
                                  const fs::path& dir) {
  const sim::ObjectScene scene = sim::render_object_scene(renderer, options);
  sim::write_object_scene(scene, dir);
  RenderedScene r;
  r.inputs.left = dir / "left.jpg";
  r.inputs.right = dir / "right.jpg";
  r.inputs.background_left = dir / "background_left.jpg";
  r.inputs.background_right = dir / "background_right.jpg";
  r.inputs.calibration = dir / "stereo.yml";
  r.mask_gt = scene.mask_gt;
  return r;
}

std::string renderer_unavailable_message(const std::string& reason) {
  return "--scene renders the scene with the simulator's offscreen renderer, which is not "
         "available here: " +
         reason +
         ". Without OpenGL, run the bundled sample instead (easel run --sample vase ...) or give "
         "LEFT and RIGHT images.";
}

TemporaryFolder::TemporaryFolder(const std::string& prefix) {
  static std::atomic<unsigned> counter{0};
  const fs::path base = fs::temp_directory_path();
  for (int attempt = 0; attempt < 100; ++attempt) {
    const fs::path p = base / (prefix + "-" + std::to_string(::getpid()) + "-" +
                               std::to_string(counter.fetch_add(1)));
    if (fs::create_directory(p)) {
      path_ = p;
      return;
    }
  }
  throw std::runtime_error("cannot make a temporary folder under " + base.string());
}

TemporaryFolder::~TemporaryFolder() {
  std::error_code ignored;
  fs::remove_all(path_, ignored);
}

}  // namespace easel::cli
