// `easel calibrate`: stereo calibration from chessboard pairs, written as OpenCV FileStorage YAML.
//
//   easel calibrate --board 9x6 --square 0.025 --left 'left*.jpg' --right 'right*.jpg' --out
//   stereo.yml
//
//   easel calibrate --board 9x6 --square 0.025 --stereo v4l2:/dev/video0+v4l2:/dev/video2
//     --pairs 15 --save calib-pairs --out stereo.yml
//
// `easel calibrate colour` (cmd_calibrate_colour.cpp) is the colour-chart calibration.
//
// Pairs are matched by sorted file name. Prints the RMS reprojection error and the rectified
// epipolar error (mean |y_left − y_right| of the corners after rectification), both in pixels,
// and which regions of each image no board view reached (calibration extrapolates badly there).
//
// With --stereo the pairs come from the stereo head: frames are taken until --pairs of them show
// the whole board in both views, each kept pair differing from every earlier one (the board must
// move), and after each the coverage so far tells the user where to hold the board next.

#include <glob.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "easel/perception/stereo_calibration.hpp"
#include "easel/robot/make_camera.hpp"

namespace easel::cli {
namespace {

struct CalibrateArgs {
  std::string board = "9x6", left, right, out;
  double square = 0.025;
  double alpha = 0.0;
  std::string stereo, save;
  int pairs = 15;
  int max_frames = 600;
  int interval_ms = 200;
  double min_motion = 0.02;
  bool force = false;
};

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names)
    out.append(out.empty() ? "" : ", ").append(n);
  return out;
}

std::string coverage_text(const perception::BoardCoverage& c) {
  const auto missing = c.missing();
  const auto covered = c.views_per_cell.size() - missing.size();
  std::string text =
      std::to_string(covered) + "/" + std::to_string(c.views_per_cell.size()) + " regions";
  if (!missing.empty()) text += " (none in: " + joined(missing) + ")";
  return text;
}

// Mean distance between corresponding corners, as a fraction of the image diagonal.
double motion_between(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b,
                      cv::Size size) {
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    sum += cv::norm(a[i] - b[i]);
  return sum / static_cast<double>(a.size()) / std::hypot(size.width, size.height);
}

// Takes frames from the stereo head until enough distinct board pairs are kept.
void capture_pairs(const CalibrateArgs& a, const perception::ChessboardOptions& options,
                   std::vector<cv::Mat>& lefts, std::vector<cv::Mat>& rights) {
  if (a.pairs < options.min_pairs)
    throw std::invalid_argument("--pairs: at least " + std::to_string(options.min_pairs) +
                                " are needed");
  auto head = robot::make_stereo_camera(a.stereo);
  if (!a.save.empty()) std::filesystem::create_directories(a.save);
  std::vector<std::vector<cv::Point2f>> kept_left, kept_right;
  cv::Size size;
  int frames = 0;
  std::string stop_reason;
  while (static_cast<int>(lefts.size()) < a.pairs) {
    if (frames == a.max_frames) {
      stop_reason = "--max-frames (" + std::to_string(a.max_frames) + ") reached";
      break;
    }
    if (frames > 0 && a.interval_ms > 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(a.interval_ms));
    robot::StereoFrame frame;
    try {
      frame = head->capture();
    } catch (const robot::CameraError& e) {
      stop_reason = e.what();
      break;
    }
    ++frames;
    if (size.empty()) size = frame.left.image.size();
    const auto l = perception::find_chessboard(frame.left.image, options.inner_corners);
    const auto r = perception::find_chessboard(frame.right.image, options.inner_corners);
    if (l.empty() || r.empty()) continue;
    const bool moved = std::all_of(kept_left.begin(), kept_left.end(), [&](const auto& k) {
      return motion_between(k, l, size) >= a.min_motion;
    });
    if (!moved) continue;
    kept_left.push_back(l);
    kept_right.push_back(r);
    lefts.push_back(frame.left.image);
    rights.push_back(frame.right.image);
    if (!a.save.empty()) {
      char name[32];
      std::snprintf(name, sizeof name, "left_%02zu.png", lefts.size() - 1);
      cv::imwrite((std::filesystem::path(a.save) / name).string(), frame.left.image);
      std::snprintf(name, sizeof name, "right_%02zu.png", rights.size() - 1);
      cv::imwrite((std::filesystem::path(a.save) / name).string(), frame.right.image);
    }
    std::cout << "pair " << lefts.size() << "/" << a.pairs << " kept (frame " << frames
              << "): left " << coverage_text(perception::board_coverage(kept_left, size))
              << "; right " << coverage_text(perception::board_coverage(kept_right, size)) << "\n"
              << std::flush;
  }
  if (static_cast<int>(lefts.size()) < a.pairs) {
    std::cerr << "easel calibrate: kept " << lefts.size() << " of " << a.pairs << " pairs after "
              << frames << " frames: " << stop_reason << "\n";
    if (static_cast<int>(lefts.size()) < options.min_pairs)
      throw std::invalid_argument("--stereo " + a.stereo + ": too few board pairs (" +
                                  std::to_string(lefts.size()) + ", need " +
                                  std::to_string(options.min_pairs) + ")");
  }
}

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

void read_pairs(const CalibrateArgs& a, std::vector<std::string>& left_files,
                std::vector<std::string>& right_files, std::vector<cv::Mat>& lefts,
                std::vector<cv::Mat>& rights) {
  if (a.left.empty() || a.right.empty())
    throw std::invalid_argument("--left and --right (or --stereo) are required");
  left_files = expand(a.left, "--left");
  right_files = expand(a.right, "--right");
  if (left_files.size() != right_files.size()) {
    throw std::invalid_argument("--right: " + std::to_string(right_files.size()) +
                                " files but --left has " + std::to_string(left_files.size()));
  }
  for (std::size_t i = 0; i < left_files.size(); ++i) {
    lefts.push_back(cv::imread(left_files[i], cv::IMREAD_COLOR));
    rights.push_back(cv::imread(right_files[i], cv::IMREAD_COLOR));
    if (lefts.back().empty()) throw std::invalid_argument("--left: cannot read " + left_files[i]);
    if (rights.back().empty())
      throw std::invalid_argument("--right: cannot read " + right_files[i]);
  }
}

std::string worst_pair(const perception::StereoCalibrationReport& report,
                       const std::vector<std::string>& left_files) {
  if (report.pair_errors.empty()) return "none";
  const auto worst = std::max_element(report.pair_errors.begin(), report.pair_errors.end());
  const auto k = static_cast<std::size_t>(worst - report.pair_errors.begin());
  std::ostringstream o;
  o << *worst << " px (" << left_files[static_cast<std::size_t>(report.used_pairs[k])] << ")";
  return o.str();
}

int run(const CalibrateArgs& a) {
  try {
    perception::ChessboardOptions options;
    options.inner_corners = parse_board(a.board);
    options.square_size = a.square;
    options.rectify_alpha = a.alpha;
    std::vector<std::string> left_files, right_files;
    std::vector<cv::Mat> lefts, rights;
    if (!a.stereo.empty()) {
      capture_pairs(a, options, lefts, rights);
      for (std::size_t i = 0; i < lefts.size(); ++i) {
        left_files.push_back("captured left " + std::to_string(i));
        right_files.push_back("captured right " + std::to_string(i));
      }
    } else {
      read_pairs(a, left_files, right_files, lefts, rights);
    }
    const auto report = perception::calibrate_stereo_from_chessboards(lefts, rights, options);
    for (const int i : report.rejected_pairs) {
      std::cerr << "easel calibrate: board not found in both views of pair " << left_files[i]
                << " / " << right_files[i] << "; pair skipped\n";
    }
    for (const int i : report.dropped_pairs) {
      std::cerr << "easel calibrate: pair " << left_files[i] << " / " << right_files[i]
                << " places the right camera elsewhere than the other pairs do (its views were "
                   "not taken together?); pair left out\n";
    }
    const auto& c = report.calibration;
    std::cout << "pairs used: " << report.used_pairs.size() << " of " << left_files.size() << "\n"
              << "RMS reprojection error: " << report.rms_reprojection_error << " px\n"
              << "worst pair: " << worst_pair(report, left_files) << "\n"
              << "rectified epipolar error: " << report.rectified_epipolar_error << " px\n"
              << "board coverage: left " << coverage_text(report.left_coverage) << "; right "
              << coverage_text(report.right_coverage) << "\n"
              << "focal length (left): " << c.M1.at<double>(0, 0)
              << " px, baseline: " << c.baseline() << " (square units)\n";
    const auto problems = perception::calibration_problems(report);
    for (const auto& p : problems)
      std::cerr << "easel calibrate: " << p << "\n";
    if (!problems.empty() && !a.force) {
      std::cerr << "easel calibrate: nothing written to " << a.out
                << " (--force writes an implausible calibration anyway)\n";
      return 2;
    }
    perception::write_stereo_calibration(a.out, report.calibration);
    std::cout << "wrote " << a.out << "\n";
    if (!report.left_coverage.missing().empty() || !report.right_coverage.missing().empty())
      std::cerr << "easel calibrate: warning: the board was never seen in some regions of the "
                   "image; the calibration is extrapolated there (add views with the board in "
                   "them)\n";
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
      ->check(positive_number());
  auto* left = cmd->add_option("--left", args->left, "Glob of the left images (quote it)");
  auto* right = cmd->add_option("--right", args->right, "Glob of the right images (quote it)");
  auto* stereo = cmd->add_option(
      "--stereo", args->stereo,
      "Capture from the stereo head instead: <left camera>+<right camera> or sbs:<camera> "
      "(e.g. v4l2:/dev/video0+v4l2:/dev/video2)");
  stereo->excludes(left)->excludes(right);
  cmd->add_option("--pairs", args->pairs, "With --stereo: board pairs to keep")
      ->capture_default_str()
      ->check(CLI::Range(1, 200));
  cmd->add_option("--max-frames", args->max_frames, "With --stereo: frames to try at most")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--interval-ms", args->interval_ms, "With --stereo: pause between frames")
      ->capture_default_str()
      ->check(CLI::Range(0, 60000));
  cmd->add_option("--min-motion", args->min_motion,
                  "With --stereo: how far the board must move between kept pairs (mean corner "
                  "distance / image diagonal)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--save", args->save, "With --stereo: folder to write the kept pairs to");
  cmd->add_option("--alpha", args->alpha, "Rectification alpha: 0 = valid pixels only, 1 = all")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  // Not ->required(): CLI11 would then demand it of `easel calibrate colour` as well.
  cmd->add_option("--out", args->out, "Calibration YAML to write");
  cmd->add_flag("--force", args->force,
                "Write the calibration even when it is implausible (RMS or epipolar error above "
                "2 px, a focal length outside 0.25-20x the image width)");
  register_calibrate_colour(*cmd, exit_code);
  cmd->callback([args, cmd, &exit_code] {
    if (cmd->got_subcommand("colour")) return;
    if (args->out.empty()) {
      std::cerr << "easel calibrate: --out is required\n";
      exit_code = 2;
      return;
    }
    exit_code = run(*args);
  });
}

}  // namespace easel::cli
