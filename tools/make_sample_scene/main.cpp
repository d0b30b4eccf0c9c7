// Renders one of Easel's object scenes (sim/object_scene.hpp) into a sample folder: the stereo
// pair, the empty-scene pair, the ground-truth mask and the calibration. The bundled sample
// assets/samples/vase is this tool's output for the vase with the default seed:
//
//   easel_make_sample_scene --out assets/samples/vase [--object vase --seed 7]

#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "easel/sim/object_scene.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Render one of Easel's object scenes (default: the bundled vase sample)"};
  std::string out;
  std::string object = "vase";
  easel::sim::ObjectSceneOptions options;
  app.add_option("--out", out, "Output folder")->required();
  app.add_option("--object", object, "Which object")->capture_default_str();
  app.add_option("--seed", options.seed, "Texture and noise seed")->capture_default_str();
  app.add_option("--width", options.width, "Image width")->capture_default_str();
  app.add_option("--supersample", options.supersample, "Samples per pixel along each axis")
      ->capture_default_str();
  app.add_option("--height", options.height, "Image height")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    options.object = easel::sim::parse_scene_object(object);
    easel::sim::Renderer renderer;
    const auto scene = easel::sim::render_object_scene(renderer, options);
    easel::sim::write_object_scene(scene, out);
    const double f = scene.calibration.rectified_focal_length();
    std::cout << "wrote the " << object << " scene to " << out << " ("
              << cv::countNonZero(scene.mask_gt) << " object pixels; disparity "
              << f * options.baseline_m / options.object_distance_m << " px at the object axis, "
              << f * options.baseline_m / options.wall_distance_m << " px at the wall)\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "easel_make_sample_scene: " << e.what() << "\n";
    return 1;
  }
}
