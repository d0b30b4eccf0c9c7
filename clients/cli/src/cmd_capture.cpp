// `easel capture`: one stereo pair from the studio's cameras, written as the files `easel run`
// and `easel submit` take.
//
//   easel capture --stereo v4l2:/dev/video0+v4l2:/dev/video2 --out scene
//   easel capture --stereo sbs:v4l2:/dev/video0 --background --out scene
//
// writes scene/left.png + scene/right.png (or background_left.png + background_right.png for the
// empty scene). The cameras are opened, warmed up and checked before anything is written, so an
// absent or busy device leaves no half-written pair.

#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "easel/robot/make_camera.hpp"

namespace easel::cli {
namespace {

struct CaptureArgs {
  std::string stereo, out;
  bool background = false;
};

int run_capture(const CaptureArgs& a) {
  try {
    auto head = robot::make_stereo_camera(a.stereo);
    const robot::StereoFrame frame = head->capture();
    if (frame.left.image.size() != frame.right.image.size())
      throw std::invalid_argument(
          "--stereo " + a.stereo + ": left view is " + std::to_string(frame.left.image.cols) + "x" +
          std::to_string(frame.left.image.rows) + " but right view is " +
          std::to_string(frame.right.image.cols) + "x" + std::to_string(frame.right.image.rows));
    const std::filesystem::path dir(a.out);
    std::filesystem::create_directories(dir);
    const std::string prefix = a.background ? "background_" : "";
    const auto left = dir / (prefix + "left.png");
    const auto right = dir / (prefix + "right.png");
    if (!cv::imwrite(left.string(), frame.left.image) ||
        !cv::imwrite(right.string(), frame.right.image))
      throw std::runtime_error("--out " + a.out + ": cannot write the images");
    std::cout << "captured " << frame.left.image.cols << "x" << frame.left.image.rows << " from "
              << head->describe() << " (skew " << frame.skew.count() / 1000.0 << " ms)\n"
              << "wrote " << left.string() << " and " << right.string() << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "easel capture: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace

void register_capture(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<CaptureArgs>();
  CLI::App* cmd = app.add_subcommand("capture", "Take a stereo pair from the studio's cameras");
  cmd->add_option("--stereo", args->stereo,
                  "The stereo head: <left camera>+<right camera> or sbs:<camera>; a camera is "
                  "v4l2:/dev/videoN[?width=&height=&fps=&fourcc=&exposure=&wb=], video:PATH or "
                  "dir:PATH")
      ->required();
  cmd->add_option("--out", args->out, "Folder to write the pair to")->required();
  cmd->add_flag("--background", args->background,
                "This is the empty scene: write background_left.png and background_right.png");
  cmd->callback([args, &exit_code] { exit_code = run_capture(*args); });
}

}  // namespace easel::cli
