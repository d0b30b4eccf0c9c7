// `easel calibrate`: stereo calibration from chessboard pairs, written as OpenCV FileStorage YAML.
//
//   easel calibrate --board 9x6 --square 0.025 --left 'left*.jpg' --right 'right*.jpg' --out
//   stereo.yml
//
// Pairs are matched by sorted file name. Prints the RMS reprojection error and the rectified
// epipolar error (mean |y_left − y_right| of the corners after rectification), both in pixels.

#include <glob.h>

#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "easel/perception/stereo_calibration.hpp"

namespace easel::cli {
namespace {

struct CalibrateArgs {
  std::string board = "9x6", left, right, out;
  double square = 0.025;
  double alpha = 0.0;
};

std::vector<std::string> expand(const std::string& pattern, const std::string& option) {
  glob_t g{};
  const int rc = ::glob(pattern.c_str(), 0, nullptr, &g);
  std::vector<std::string> files;
  if (rc == 0) {
    for (std::size_t i = 0; i < g.gl_pathc; ++i)
      files.emplace_back(g.gl_pathv[i]);
  }
  ::globfree(&g);
  if (files.empty()) throw std::invalid_argument(option + ": no file matches '" + pattern + "'");
  return files;  // glob sorts
}

// COLSxROWS with 1-3 digits each. Parsed by hand: std::regex trips GCC 12's -Wmaybe-uninitialized
// under the sanitizer build.
cv::Size parse_board(const std::string& text) {
  const auto x = text.find('x');
  auto digits = [](const std::string& part) {
    return !part.empty() && part.size() <= 3 &&
           part.find_first_not_of("0123456789") == std::string::npos;
  };
  if (x == std::string::npos || !digits(text.substr(0, x)) || !digits(text.substr(x + 1))) {
    throw std::invalid_argument("--board: expected COLSxROWS of inner corners, e.g. 9x6 (got \"" +
                                text + "\")");
  }
  return {std::stoi(text.substr(0, x)), std::stoi(text.substr(x + 1))};
}

int run(const CalibrateArgs& a) {
  try {
    perception::ChessboardOptions options;
    options.inner_corners = parse_board(a.board);
    options.square_size = a.square;
    options.rectify_alpha = a.alpha;
    const auto left_files = expand(a.left, "--left");
    const auto right_files = expand(a.right, "--right");
    if (left_files.size() != right_files.size()) {
      throw std::invalid_argument("--right: " + std::to_string(right_files.size()) +
                                  " files but --left has " + std::to_string(left_files.size()));
    }
    std::vector<cv::Mat> lefts, rights;
    for (std::size_t i = 0; i < left_files.size(); ++i) {
      lefts.push_back(cv::imread(left_files[i], cv::IMREAD_COLOR));
      rights.push_back(cv::imread(right_files[i], cv::IMREAD_COLOR));
      if (lefts.back().empty()) throw std::invalid_argument("--left: cannot read " + left_files[i]);
      if (rights.back().empty())
        throw std::invalid_argument("--right: cannot read " + right_files[i]);
    }
    const auto report = perception::calibrate_stereo_from_chessboards(lefts, rights, options);
    perception::write_stereo_calibration(a.out, report.calibration);
    for (const int i : report.rejected_pairs) {
      std::cerr << "easel calibrate: board not found in both views of pair " << left_files[i]
                << " / " << right_files[i] << "; pair skipped\n";
    }
    const auto& c = report.calibration;
    std::cout << "pairs used: " << report.used_pairs.size() << " of " << left_files.size() << "\n"
              << "RMS reprojection error: " << report.rms_reprojection_error << " px\n"
              << "rectified epipolar error: " << report.rectified_epipolar_error << " px\n"
              << "focal length (left): " << c.M1.at<double>(0, 0)
              << " px, baseline: " << c.baseline() << " (square units)\n"
              << "wrote " << a.out << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "easel calibrate: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace

void register_calibrate(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app.add_subcommand("calibrate", "Stereo calibration from chessboard pairs");
  cmd->add_option("--board", args->board, "Inner corners per row x per column")
      ->capture_default_str();
  cmd->add_option("--square", args->square, "Square size (the unit of the baseline)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--left", args->left, "Glob of the left images (quote it)")->required();
  cmd->add_option("--right", args->right, "Glob of the right images (quote it)")->required();
  cmd->add_option("--alpha", args->alpha, "Rectification alpha: 0 = valid pixels only, 1 = all")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--out", args->out, "Calibration YAML to write")->required();
  cmd->callback([args, &exit_code] { exit_code = run(*args); });
}

}  // namespace easel::cli
