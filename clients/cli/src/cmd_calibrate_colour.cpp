// `easel calibrate colour`: a colour model from one photo of a 24-patch ColorChecker Classic.
//
//   easel calibrate colour --image chart.jpg --out colour.yml
//   easel calibrate colour --camera v4l2:/dev/video0 --save chart.png --out colour.yml
//
// Prints the CIEDE2000 difference between the chart's patches and their published values, mean
// and worst, before and after the correction. The model is what `rectify_canvas` takes as
// RectifyCanvasOptions.colour_model.

#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "easel/perception/colour_calibration.hpp"
#include "easel/robot/make_camera.hpp"

namespace easel::cli {
namespace {

struct CalibrateColourArgs {
  std::string image, camera, save, out;
  bool linear = false;
};

int run(const CalibrateColourArgs& a) {
  try {
    cv::Mat photo;
    if (!a.camera.empty()) {
      photo = robot::make_camera(a.camera)->capture().image;
      if (!a.save.empty() && !cv::imwrite(a.save, photo))
        throw std::invalid_argument("--save: cannot write " + a.save);
    } else {
      if (a.image.empty()) throw std::invalid_argument("--image or --camera is required");
      photo = cv::imread(a.image, cv::IMREAD_COLOR);
      if (photo.empty()) throw std::invalid_argument("--image: cannot read " + a.image);
    }
    perception::ColourFitOptions fit;
    fit.affine = !a.linear;
    const perception::ColourCalibration c = perception::calibrate_colour(photo, {}, fit);
    perception::write_colour_calibration(a.out, c);
    std::cout << "chart found: corners";
    for (const auto& p : c.outline_px)
      std::cout << " (" << p.x << ", " << p.y << ")";
    std::cout << "\n"
              << "delta E2000 before: mean " << c.before.mean << ", max " << c.before.max << "\n"
              << "delta E2000 after:  mean " << c.after.mean << ", max " << c.after.max << "\n"
              << "model: gamma " << c.model.gamma << (fit.affine ? ", affine" : ", linear")
              << " 3x3 in linear RGB\n"
              << "wrote " << a.out << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "easel calibrate colour: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace

void register_calibrate_colour(CLI::App& calibrate, int& exit_code) {
  auto args = std::make_shared<CalibrateColourArgs>();
  CLI::App* cmd = calibrate.add_subcommand(
      "colour", "Colour model from a photo of a 24-patch ColorChecker Classic");
  auto* image = cmd->add_option("--image", args->image, "Photo of the chart");
  auto* camera =
      cmd->add_option("--camera", args->camera, "Take the photo from this camera (robot URI)");
  camera->excludes(image);
  cmd->add_option("--save", args->save, "With --camera: also write the photo here")->needs(camera);
  cmd->add_flag("--linear", args->linear,
                "Fit a 3x3 matrix (black stays black) instead of the affine 4x3 default");
  cmd->add_option("--out", args->out, "Colour model YAML to write")->required();
  cmd->callback([args, &exit_code] { exit_code = run(*args); });
}

}  // namespace easel::cli
