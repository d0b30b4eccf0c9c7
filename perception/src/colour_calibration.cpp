#include "easel/perception/colour_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <opencv2/mcc.hpp>
#include <opencv2/mcc/ccm.hpp>
#include <sstream>
#include <vector>

#include "easel/perception/colour_space.hpp"
#include "filestorage_guard.hpp"

namespace easel::perception {
namespace {

// mcc is the one caller of OpenCV's own Lab conversion left (Easel converts with
// colour/lab_conversion.hpp). OpenCV builds its tables on the first conversion of the process
// behind an unguarded static flag, and mcc converts inside TBB workers: two of them could race into
// the build (and LeakSanitizer reported tables built in a worker as leaked). One conversion here,
// once, on the calling thread, builds them first.
void build_opencv_lab_tables() {
  static std::once_flag built;
  std::call_once(built, [] {
    cv::Mat lab;
    cv::Mat bgr;
    cv::cvtColor(cv::Mat(1, 1, CV_8UC3, cv::Scalar::all(128)), lab, cv::COLOR_BGR2Lab);
    cv::cvtColor(lab, bgr, cv::COLOR_Lab2BGR);
    cv::cvtColor(cv::Mat(1, 1, CV_32FC3, cv::Scalar::all(0.5)), lab, cv::COLOR_BGR2Lab);
    cv::cvtColor(lab, bgr, cv::COLOR_Lab2BGR);
  });
}

}  // namespace

const std::array<cv::Vec3b, 24>& colorchecker_classic_srgb() {
  // X-Rite's published sRGB values for the ColorChecker Classic (D65).
  static const std::array<cv::Vec3b, 24> reference{{
      {115, 82, 68},   {194, 150, 130}, {98, 122, 157}, {87, 108, 67},   {133, 128, 177},
      {103, 189, 170}, {214, 126, 44},  {80, 91, 166},  {193, 90, 99},   {94, 60, 108},
      {157, 188, 64},  {224, 163, 46},  {56, 61, 150},  {70, 148, 73},   {175, 54, 60},
      {231, 199, 31},  {187, 86, 149},  {8, 133, 161},  {243, 243, 242}, {200, 200, 200},
      {160, 160, 160}, {122, 122, 121}, {85, 85, 85},   {52, 52, 52},
  }};
  return reference;
}

cv::Mat draw_colour_chart(int patch_px) {
  if (patch_px < 10 || patch_px > 1000)
    throw std::invalid_argument("draw_colour_chart: patch_px must be in [10, 1000]");
  const int gap = patch_px / 5;
  const int border = patch_px / 3;
  cv::Mat chart(4 * patch_px + 3 * gap + 2 * border, 6 * patch_px + 5 * gap + 2 * border, CV_8UC3,
                cv::Scalar(22, 22, 22));
  const auto& ref = colorchecker_classic_srgb();
  for (int i = 0; i < 24; ++i) {
    const cv::Vec3b rgb = ref[static_cast<std::size_t>(i)];
    cv::rectangle(chart,
                  cv::Rect(border + (i % 6) * (patch_px + gap), border + (i / 6) * (patch_px + gap),
                           patch_px, patch_px),
                  cv::Scalar(rgb[2], rgb[1], rgb[0]), cv::FILLED);
  }
  return chart;
}

ColourChartMeasurement detect_colour_chart(const cv::Mat& bgr,
                                           const ColourChartDetectOptions& options) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw std::invalid_argument("detect_colour_chart: image must be non-empty 8-bit BGR");
  if (!(options.min_border_distance_px >= 0.0))
    throw std::invalid_argument("ColourChartDetectOptions.min_border_distance_px: must be >= 0");
  if (!(options.max_patch_stddev > 0.0))
    throw std::invalid_argument("ColourChartDetectOptions.max_patch_stddev: must be positive");

  build_opencv_lab_tables();
  const cv::Ptr<cv::mcc::CCheckerDetector> detector = cv::mcc::CCheckerDetector::create();
  bool found = false;
  try {
    found = detector->process(bgr, cv::mcc::MCC24, 1);
  } catch (const cv::Exception& e) {
    throw ColourChartNotFound(std::string("colour chart: detector failed: ") + e.what());
  }
  const cv::Ptr<cv::mcc::CChecker> checker = found ? detector->getBestColorChecker() : nullptr;
  if (!checker) {
    throw ColourChartNotFound("colour chart: no 24-patch ColorChecker (MCC24) found in the " +
                              std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) + " image");
  }

  ColourChartMeasurement m;
  const std::vector<cv::Point2f> box = checker->getBox();
  if (box.size() != 4) throw ColourChartNotFound("colour chart: detector returned no outline");
  const double d = options.min_border_distance_px;
  for (std::size_t i = 0; i < 4; ++i) {
    m.outline_px[i] = box[i];
    const cv::Point2f p = box[i];
    if (p.x < d || p.y < d || p.x > bgr.cols - 1 - d || p.y > bgr.rows - 1 - d) {
      std::ostringstream msg;
      msg << "colour chart: partly out of frame: its corner (" << p.x << ", " << p.y
          << ") is outside the " << bgr.cols << "x" << bgr.rows
          << " image; photograph the whole chart";
      throw ColourChartNotFound(msg.str());
    }
  }
  // 72 rows (patch × channel, RGB), columns: pixel count, mean, stddev, max, min.
  const cv::Mat charts = checker->getChartsRGB();
  if (charts.rows != 72 || charts.cols < 3 || charts.type() != CV_64F)
    throw ColourChartNotFound("colour chart: detector returned an unexpected patch table");
  for (int i = 0; i < 24; ++i) {
    double worst = 0.0;
    for (int k = 0; k < 3; ++k) {
      m.rgb[static_cast<std::size_t>(i)][k] = charts.at<double>(3 * i + k, 1);
      worst = std::max(worst, charts.at<double>(3 * i + k, 2));
    }
    m.stddev[static_cast<std::size_t>(i)] = worst;
    if (!(worst <= options.max_patch_stddev)) {
      throw ColourChartNotFound("colour chart: patch " + std::to_string(i + 1) +
                                " is not uniform (stddev " + std::to_string(worst) +
                                "): the detected patch grid does not fit the chart");
    }
  }
  return m;
}

void ColourModel::validate() const {
  if (!(gamma >= 0.2 && gamma <= 5.0))
    throw std::invalid_argument("ColourModel.gamma: must be in [0.2, 5]");
  for (int i = 0; i < 12; ++i) {
    if (!std::isfinite(matrix.val[i]) || std::abs(matrix.val[i]) > 1e3)
      throw std::invalid_argument("ColourModel.matrix: entries must be finite and below 1e3");
  }
}

namespace {

double linearise(double v, double gamma) {
  return v >= 0.0 ? std::pow(v, gamma) : -std::pow(-v, gamma);
}

cv::Vec3d correct_rgb01(const cv::Vec3d& rgb, const ColourModel& model) {
  const cv::Matx14d x(linearise(rgb[0], model.gamma), linearise(rgb[1], model.gamma),
                      linearise(rgb[2], model.gamma), 1.0);
  const cv::Matx13d y = x * model.matrix;
  return {linear_to_srgb(y(0)), linear_to_srgb(y(1)), linear_to_srgb(y(2))};
}

cv::Vec3b round_rgb(const cv::Vec3d& rgb255) {
  return {cv::saturate_cast<uchar>(rgb255[0]), cv::saturate_cast<uchar>(rgb255[1]),
          cv::saturate_cast<uchar>(rgb255[2])};
}

ColourDeltaE summarise(const std::array<double, 24>& de) {
  ColourDeltaE s;
  for (const double d : de) {
    s.mean += d / 24.0;
    s.max = std::max(s.max, d);
  }
  return s;
}

std::array<double, 24> delta_e_to_reference(const std::array<cv::Vec3d, 24>& rgb255) {
  std::array<double, 24> de{};
  const auto& ref = colorchecker_classic_srgb();
  for (std::size_t i = 0; i < 24; ++i)
    de[i] = delta_e2000(srgb_to_lab(round_rgb(rgb255[i])), srgb_to_lab(ref[i]));
  return de;
}

}  // namespace

cv::Vec3d apply_colour_model(const cv::Vec3d& bgr, const ColourModel& model) {
  const cv::Vec3d rgb = correct_rgb01(cv::Vec3d(bgr[2], bgr[1], bgr[0]) / 255.0, model);
  return cv::Vec3d(rgb[2], rgb[1], rgb[0]) * 255.0;
}

cv::Mat apply_colour_model(const cv::Mat& bgr8, const ColourModel& model) {
  if (bgr8.empty() || bgr8.type() != CV_8UC3)
    throw std::invalid_argument("apply_colour_model: image must be non-empty 8-bit BGR");
  model.validate();
  // Linearisation per 8-bit level, the matrix per pixel, companding through a fine table.
  std::array<double, 256> lin{};
  for (int v = 0; v < 256; ++v)
    lin[static_cast<std::size_t>(v)] = linearise(v / 255.0, model.gamma);
  constexpr int kSteps = 4096;
  std::array<uchar, kSteps + 1> encode{};
  for (int i = 0; i <= kSteps; ++i) {
    encode[static_cast<std::size_t>(i)] =
        cv::saturate_cast<uchar>(255.0 * linear_to_srgb(static_cast<double>(i) / kSteps));
  }
  const cv::Matx43d& M = model.matrix;
  cv::Mat out(bgr8.size(), CV_8UC3);
  for (int r = 0; r < bgr8.rows; ++r) {
    const auto* src = bgr8.ptr<cv::Vec3b>(r);
    auto* dst = out.ptr<cv::Vec3b>(r);
    for (int c = 0; c < bgr8.cols; ++c) {
      const double x[3] = {lin[src[c][2]], lin[src[c][1]], lin[src[c][0]]};  // RGB
      for (int k = 0; k < 3; ++k) {
        const double y = x[0] * M(0, k) + x[1] * M(1, k) + x[2] * M(2, k) + M(3, k);
        const double t = std::clamp(y, 0.0, 1.0) * kSteps;
        dst[c][2 - k] = encode[static_cast<std::size_t>(std::lround(t))];
      }
    }
  }
  return out;
}

ColourCalibration fit_colour_model(const std::array<cv::Vec3d, 24>& measured_rgb,
                                   const ColourFitOptions& options) {
  if (!(options.gamma_min >= 0.2 && options.gamma_max <= 5.0 &&
        options.gamma_min <= options.gamma_max))
    throw std::invalid_argument(
        "ColourFitOptions.gamma_min/gamma_max: need 0.2 <= gamma_min <= gamma_max <= 5");
  if (!(options.gamma_step > 0.0) ||
      (options.gamma_max - options.gamma_min) / options.gamma_step > 200.0)
    throw std::invalid_argument("ColourFitOptions.gamma_step: must be positive, at most 200 steps");
  if (!(options.saturation_threshold > 0.0 && options.saturation_threshold <= 1.0))
    throw std::invalid_argument("ColourFitOptions.saturation_threshold: must be in (0, 1]");

  cv::Mat src(24, 1, CV_64FC3);
  cv::Mat dst(24, 1, CV_64FC3);
  const auto& ref = colorchecker_classic_srgb();
  for (int i = 0; i < 24; ++i) {
    const cv::Vec3d v = measured_rgb[static_cast<std::size_t>(i)];
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(v[k]) || v[k] < 0.0 || v[k] > 255.0)
        throw std::invalid_argument("fit_colour_model: measured patch " + std::to_string(i + 1) +
                                    " must be finite RGB in [0, 255]");
    }
    src.at<cv::Vec3d>(i) = v / 255.0;
    const cv::Vec3b r = ref[static_cast<std::size_t>(i)];
    dst.at<cv::Vec3d>(i) = cv::Vec3d(r[0], r[1], r[2]) / 255.0;
  }

  double best_loss = std::numeric_limits<double>::infinity();
  ColourModel best;
  const auto try_gamma = [&](double gamma) {
    cv::ccm::ColorCorrectionModel ccm(src, dst, cv::ccm::COLOR_SPACE_sRGB);
    ccm.setCCM_TYPE(options.affine ? cv::ccm::CCM_4x3 : cv::ccm::CCM_3x3);
    ccm.setLinear(cv::ccm::LINEARIZATION_GAMMA);
    ccm.setLinearGamma(gamma);
    ccm.setSaturatedThreshold(0.0, options.saturation_threshold);
    try {
      ccm.run();
    } catch (const cv::Exception& e) {
      throw std::invalid_argument(std::string("fit_colour_model: the fit failed (are most "
                                              "patches clipped?): ") +
                                  e.what());
    }
    const double loss = ccm.getLoss();
    if (!(loss < best_loss)) return;
    const cv::Mat m = ccm.getCCM();
    if (m.type() != CV_64F || m.cols != 3 || (m.rows != 3 && m.rows != 4)) return;
    best_loss = loss;
    best.gamma = gamma;
    best.matrix = cv::Matx43d::zeros();
    for (int r = 0; r < m.rows; ++r)
      for (int c = 0; c < 3; ++c)
        best.matrix(r, c) = m.at<double>(r, c);
  };
  // Every other grid point first, then the two neighbours of the best: the loss is smooth in
  // gamma, and this halves the number of (slow, downhill-simplex) ccm fits.
  const int steps = static_cast<int>(
      std::floor((options.gamma_max - options.gamma_min) / options.gamma_step + 1e-9));
  for (int s = 0; s <= steps; s += 2)
    try_gamma(options.gamma_min + s * options.gamma_step);
  if (std::isfinite(best_loss)) {
    const double coarse = best.gamma;
    for (const double g : {coarse - options.gamma_step, coarse + options.gamma_step}) {
      if (g >= options.gamma_min - 1e-9 && g <= options.gamma_max + 1e-9) try_gamma(g);
    }
  }
  if (!std::isfinite(best_loss))
    throw std::invalid_argument("fit_colour_model: no gamma of the grid gave a finite fit");
  best.validate();

  ColourCalibration out;
  out.model = best;
  out.before = summarise(delta_e_to_reference(measured_rgb));
  std::array<cv::Vec3d, 24> corrected;
  for (std::size_t i = 0; i < 24; ++i)
    corrected[i] = correct_rgb01(measured_rgb[i] / 255.0, best) * 255.0;
  out.delta_e_after = delta_e_to_reference(corrected);
  out.after = summarise(out.delta_e_after);
  return out;
}

ColourCalibration calibrate_colour(const cv::Mat& bgr, const ColourChartDetectOptions& detect,
                                   const ColourFitOptions& fit) {
  const ColourChartMeasurement m = detect_colour_chart(bgr, detect);
  ColourCalibration c = fit_colour_model(m.rgb, fit);
  c.outline_px = m.outline_px;
  return c;
}

std::string format_colour_calibration(const ColourCalibration& calibration) {
  calibration.model.validate();
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "kind"
     << "easel-colour-model";
  fs << "version" << 1;
  fs << "gamma" << calibration.model.gamma;
  fs << "matrix" << cv::Mat(calibration.model.matrix);
  fs << "delta_e2000_before_mean" << calibration.before.mean;
  fs << "delta_e2000_before_max" << calibration.before.max;
  fs << "delta_e2000_after_mean" << calibration.after.mean;
  fs << "delta_e2000_after_max" << calibration.after.max;
  std::vector<cv::Point2f> outline(calibration.outline_px.begin(), calibration.outline_px.end());
  fs << "chart_outline_px" << cv::Mat(outline).reshape(1, 4);
  return fs.releaseAndGetString();
}

void write_colour_calibration(const std::filesystem::path& path,
                              const ColourCalibration& calibration) {
  const std::string text = format_colour_calibration(calibration);
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::invalid_argument("colour calibration: cannot write " + path.string());
  out << text;
  if (!out.flush())
    throw std::invalid_argument("colour calibration: cannot write " + path.string());
}

namespace {

double read_number(const cv::FileStorage& fs, const char* key, bool required, double fallback) {
  const cv::FileNode n = fs[key];
  if (n.empty()) {
    if (required)
      throw std::invalid_argument(std::string("colour calibration: missing field '") + key + "'");
    return fallback;
  }
  if (!n.isReal() && !n.isInt())
    throw std::invalid_argument(std::string("colour calibration: field '") + key +
                                "' must be a number");
  const double v = static_cast<double>(n);
  if (!std::isfinite(v))
    throw std::invalid_argument(std::string("colour calibration: field '") + key +
                                "' must be finite");
  return v;
}

ColourCalibration read_fields(const cv::FileStorage& fs) {
  const cv::FileNode kind = fs["kind"];
  if (kind.empty() || !kind.isString() || static_cast<std::string>(kind) != "easel-colour-model")
    throw std::invalid_argument(
        "colour calibration: field 'kind' must be \"easel-colour-model\" (not a colour model "
        "file)");
  if (read_number(fs, "version", true, 0) != 1)
    throw std::invalid_argument("colour calibration: field 'version' must be 1");
  ColourCalibration c;
  c.model.gamma = read_number(fs, "gamma", true, 0);
  const cv::FileNode mnode = fs["matrix"];
  if (mnode.empty()) throw std::invalid_argument("colour calibration: missing field 'matrix'");
  if (!mnode.isMap())
    throw std::invalid_argument("colour calibration: field 'matrix' must be an OpenCV matrix");
  cv::Mat m;
  mnode >> m;
  if (m.rows != 4 || m.cols != 3 || m.channels() != 1)
    throw std::invalid_argument("colour calibration: field 'matrix' must be 4x3");
  m.convertTo(m, CV_64F);
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 3; ++k)
      c.model.matrix(r, k) = m.at<double>(r, k);
  try {
    c.model.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("colour calibration: ") + e.what());
  }
  c.before.mean = read_number(fs, "delta_e2000_before_mean", false, 0);
  c.before.max = read_number(fs, "delta_e2000_before_max", false, 0);
  c.after.mean = read_number(fs, "delta_e2000_after_mean", false, 0);
  c.after.max = read_number(fs, "delta_e2000_after_max", false, 0);
  return c;
}

}  // namespace

ColourCalibration parse_colour_calibration(const std::string& text) {
  try {
    detail::check_filestorage_text(text);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("colour ") + e.what());
  }
  cv::FileStorage fs;
  try {
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  } catch (const cv::Exception& e) {
    throw std::invalid_argument(std::string("colour calibration: cannot parse: ") + e.what());
  } catch (const std::length_error& e) {
    throw std::invalid_argument(std::string("colour calibration: cannot parse: ") + e.what());
  }
  if (!fs.isOpened())
    throw std::invalid_argument("colour calibration: not an OpenCV FileStorage file");
  if (!fs.root().isMap())
    throw std::invalid_argument("colour calibration: the top level must be a map");
  try {
    return read_fields(fs);
  } catch (const cv::Exception& e) {
    throw std::invalid_argument(std::string("colour calibration: malformed field: ") + e.what());
  } catch (const std::length_error& e) {
    throw std::invalid_argument(std::string("colour calibration: malformed field: ") + e.what());
  }
}

ColourCalibration read_colour_calibration(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument("colour calibration: cannot read " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return parse_colour_calibration(text.str());
}

}  // namespace easel::perception
