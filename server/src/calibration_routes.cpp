#include "calibration_routes.hpp"

#include <boost/beast/http/field.hpp>
#include <charconv>
#include <cstdio>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "easel/core/json_reader.hpp"
#include "easel/core/query.hpp"
#include "easel/perception/canvas_markers.hpp"
#include "easel/perception/colour_calibration.hpp"
#include "easel/perception/stereo_calibration.hpp"
#include "easel/pipeline/image_header.hpp"
#include "easel/server/multipart.hpp"

namespace easel::server {
namespace http = boost::beast::http;

namespace {

// A failed calibration: 422 naming the part (field) and why.
Reply refused(const std::string& instance, const std::string& field, const std::string& reason) {
  auto p = protocol::make_problem(422, "calibration-failed", "Calibration failed",
                                  field + ": " + reason);
  p.errors.push_back({field, reason});
  return problem_reply(p, instance);
}

struct BadPart : std::invalid_argument {
  BadPart(std::string f, const std::string& reason)
      : std::invalid_argument(reason), field(std::move(f)) {}
  std::string field;
};

cv::Mat decode(const FormPart& part, const CalibrationLimits& limits) {
  pipeline::ImageLimits image_limits;
  image_limits.max_width = limits.max_image_side;
  image_limits.max_height = limits.max_image_side;
  image_limits.max_pixels = limits.max_image_pixels;
  try {
    (void)pipeline::read_image_header(part.body, image_limits);
  } catch (const pipeline::ImageHeaderError& e) {
    throw BadPart(part.name, e.what());
  }
  const cv::Mat bytes(1, static_cast<int>(part.body.size()), CV_8U,
                      const_cast<char*>(part.body.data()));
  cv::Mat image = cv::imdecode(bytes, cv::IMREAD_COLOR);
  if (image.empty()) {
    throw BadPart(part.name, "the image does not decode");
  }
  return image;
}

nlohmann::json parse_options(const FormPart* part) {
  if (part == nullptr) {
    return nlohmann::json::object();
  }
  nlohmann::json j;
  try {
    j = core::read_json(part->body, {.max_bytes = 64 * 1024, .max_depth = 4});
  } catch (const core::JsonError& e) {
    throw BadPart("options", std::string("must be a JSON object: ") + e.what());
  }
  if (!j.is_object()) {
    throw BadPart("options", "must be a JSON object");
  }
  return j;
}

void only_keys(const nlohmann::json& j, std::initializer_list<const char*> keys) {
  for (const auto& [key, value] : j.items()) {
    bool known = false;
    for (const char* k : keys) {
      known = known || key == k;
    }
    if (!known) {
      throw BadPart("options." + key, "unknown option");
    }
  }
}

nlohmann::json coverage_json(const perception::BoardCoverage& c) {
  return {{"grid", {c.grid.width, c.grid.height}},
          {"views_per_cell", c.views_per_cell},
          {"covered_fraction", c.covered_fraction()},
          {"missing", c.missing()}};
}

struct Calibrated {
  nlohmann::json summary;
  std::string file_name;
  std::string file;
};

// The options part and the chessboard pairs "left_<i>" / "right_<i>" of a stereo calibration.
struct StereoParts {
  const FormPart* options = nullptr;
  std::map<int, const FormPart*> lefts, rights;
};

StereoParts stereo_parts(const std::vector<FormPart>& parts, const CalibrationLimits& limits) {
  StereoParts sorted;
  const FormPart*& options_part = sorted.options;
  auto& lefts = sorted.lefts;
  auto& rights = sorted.rights;
  for (const auto& part : parts) {
    if (part.name == "options") {
      options_part = &part;
      continue;
    }
    const bool left = part.name.starts_with("left_");
    if (!left && !part.name.starts_with("right_")) {
      throw BadPart(part.name, "unknown part (expected options, left_<i>, right_<i>)");
    }
    const std::string digits = part.name.substr(left ? 5 : 6);
    int index = -1;
    const auto [p, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), index);
    if (digits.empty() || ec != std::errc() || p != digits.data() + digits.size() || index < 0 ||
        index >= limits.max_stereo_pairs) {
      throw BadPart(part.name,
                    "the pair index must be 0.." + std::to_string(limits.max_stereo_pairs - 1));
    }
    (left ? lefts : rights)[index] = &part;
  }
  if (options_part == nullptr) {
    throw BadPart("options", "missing (JSON with board and square)");
  }
  return sorted;
}

perception::ChessboardOptions chessboard_options(const nlohmann::json& o) {
  perception::ChessboardOptions options;
  if (!o.contains("board") || !o["board"].is_array() || o["board"].size() != 2 ||
      !o["board"][0].is_number_integer() || !o["board"][1].is_number_integer()) {
    throw BadPart("options.board", "must be [cols, rows] of inner corners");
  }
  options.inner_corners = {o["board"][0].get<int>(), o["board"][1].get<int>()};
  if (options.inner_corners.width < 2 || options.inner_corners.height < 2 ||
      options.inner_corners.width > 100 || options.inner_corners.height > 100) {
    throw BadPart("options.board", "each count must be in [2, 100]");
  }
  if (!o.contains("square") || !o["square"].is_number() || !(o["square"].get<double>() > 0.0)) {
    throw BadPart("options.square", "must be a positive number (the baseline's unit)");
  }
  options.square_size = o["square"].get<double>();
  if (o.contains("alpha")) {
    if (!o["alpha"].is_number() || o["alpha"].get<double>() < 0.0 || o["alpha"].get<double>() > 1) {
      throw BadPart("options.alpha", "must be a number in [0, 1]");
    }
    options.rectify_alpha = o["alpha"].get<double>();
  }

  return options;
}

// The pairs decoded, each left with its right, all of one size.
struct StereoPairs {
  std::vector<cv::Mat> left_images, right_images;
  std::vector<int> indices;
};

StereoPairs decode_pairs(const StereoParts& sorted, const CalibrationLimits& limits) {
  const auto& lefts = sorted.lefts;
  const auto& rights = sorted.rights;
  StereoPairs decoded;
  auto& left_images = decoded.left_images;
  auto& right_images = decoded.right_images;
  auto& indices = decoded.indices;
  for (const auto& [i, part] : lefts) {
    if (!rights.contains(i)) {
      throw BadPart("right_" + std::to_string(i),
                    "missing (left_" + std::to_string(i) + " has no partner)");
    }
    left_images.push_back(decode(*part, limits));
    right_images.push_back(decode(*rights.at(i), limits));
    indices.push_back(i);
  }
  for (const auto& [i, part] : rights) {
    if (!lefts.contains(i)) {
      throw BadPart("left_" + std::to_string(i),
                    "missing (right_" + std::to_string(i) + " has no partner)");
    }
  }
  if (left_images.empty()) {
    throw BadPart("left_0", "no chessboard pairs were sent");
  }
  const cv::Size size = left_images.front().size();
  for (std::size_t k = 0; k < left_images.size(); ++k) {
    const std::string n = std::to_string(indices[k]);
    if (left_images[k].size() != size) {
      throw BadPart("left_" + n, "differs in size from left_0");
    }
    if (right_images[k].size() != size) {
      throw BadPart("right_" + n, "differs in size from left_0");
    }
  }
  return decoded;
}

// Which pairs show no whole board in a view, named before calibrating so that a failure for too
// few pairs says which ones to retake.
std::vector<std::string> pairs_without_board(const StereoPairs& pairs, cv::Size inner_corners) {
  const auto& left_images = pairs.left_images;
  const auto& right_images = pairs.right_images;
  const auto& indices = pairs.indices;
  std::vector<std::string> no_board;
  for (std::size_t k = 0; k < left_images.size(); ++k) {
    const std::string n = std::to_string(indices[k]);
    if (perception::find_chessboard(left_images[k], inner_corners).empty()) {
      no_board.push_back("left_" + n);
    } else if (perception::find_chessboard(right_images[k], inner_corners).empty()) {
      no_board.push_back("right_" + n);
    }
  }
  return no_board;
}

Calibrated stereo(const std::vector<FormPart>& parts, const CalibrationLimits& limits) {
  const StereoParts sorted = stereo_parts(parts, limits);
  const nlohmann::json o = parse_options(sorted.options);
  only_keys(o, {"board", "square", "alpha", "force"});
  if (o.contains("force") && !o["force"].is_boolean()) {
    throw BadPart("options.force", "must be true or false");
  }
  const bool force = o.value("force", false);
  const perception::ChessboardOptions options = chessboard_options(o);
  const StereoPairs pairs = decode_pairs(sorted, limits);
  const auto& left_images = pairs.left_images;
  const auto& right_images = pairs.right_images;
  const auto& indices = pairs.indices;
  const cv::Size size = left_images.front().size();
  const std::vector<std::string> no_board = pairs_without_board(pairs, options.inner_corners);
  perception::StereoCalibrationReport report;
  try {
    report = perception::calibrate_stereo_from_chessboards(left_images, right_images, options);
  } catch (const std::invalid_argument& e) {
    std::string where;
    for (const auto& n : no_board) {
      where += (where.empty() ? "" : ", ") + n;
    }
    throw BadPart(
        no_board.empty() ? "options" : no_board.front(),
        std::string(e.what()) + (where.empty() ? "" : " (no whole board found in: " + where + ")"));
  }
  // An implausible calibration is not stored: a job rectified with it would paint nonsense.
  const auto problems = perception::calibration_problems(report);
  if (!problems.empty() && !force) {
    std::string all;
    for (const auto& p : problems) {
      all += (all.empty() ? "" : "; ") + p;
    }
    throw BadPart("options", all + " (options.force stores it anyway)");
  }
  std::vector<std::string> dropped;  // the pairs' part names
  for (const int k : report.dropped_pairs) {
    dropped.push_back("left_" + std::to_string(indices[static_cast<std::size_t>(k)]));
  }
  nlohmann::json summary = {{"rms_reprojection_px", report.rms_reprojection_error},
                            {"pair_errors_px", report.pair_errors},
                            {"pairs_dropped", dropped},
                            {"problems", problems},
                            {"epipolar_error_px", report.rectified_epipolar_error},
                            {"image_size", {size.width, size.height}},
                            {"pairs_used", report.used_pairs.size()},
                            {"pairs_without_board", no_board},
                            {"left_coverage", coverage_json(report.left_coverage)},
                            {"right_coverage", coverage_json(report.right_coverage)},
                            {"focal_px", report.calibration.M1.at<double>(0, 0)},
                            {"baseline", report.calibration.baseline()},
                            {"board", {options.inner_corners.width, options.inner_corners.height}},
                            {"square", options.square_size}};
  return {summary, "stereo.yml", perception::format_stereo_calibration(report.calibration)};
}

const FormPart* image_part(const std::vector<FormPart>& parts, const FormPart*& options) {
  const FormPart* image = nullptr;
  for (const auto& part : parts) {
    if (part.name == "image") {
      image = &part;
    } else if (part.name == "options") {
      options = &part;
    } else {
      throw BadPart(part.name, "unknown part (expected image and options)");
    }
  }
  if (image == nullptr) {
    throw BadPart("image", "missing");
  }
  return image;
}

Calibrated colour(const std::vector<FormPart>& parts, const CalibrationLimits& limits) {
  const FormPart* options_part = nullptr;
  const FormPart* image = image_part(parts, options_part);
  const nlohmann::json o = parse_options(options_part);
  only_keys(o, {"affine"});
  perception::ColourFitOptions fit;
  if (o.contains("affine")) {
    if (!o["affine"].is_boolean()) {
      throw BadPart("options.affine", "must be true or false");
    }
    fit.affine = o["affine"].get<bool>();
  }
  const cv::Mat photo = decode(*image, limits);
  perception::ColourCalibration c;
  try {
    c = perception::calibrate_colour(photo, {}, fit);
  } catch (const perception::ColourChartNotFound& e) {
    throw BadPart("image", e.what());
  }
  nlohmann::json outline = nlohmann::json::array();
  for (const auto& p : c.outline_px) {
    outline.push_back({p.x, p.y});
  }
  const nlohmann::json summary = {{"delta_e2000",
                                   {{"before", {{"mean", c.before.mean}, {"max", c.before.max}}},
                                    {"after", {{"mean", c.after.mean}, {"max", c.after.max}}}}},
                                  {"gamma", c.model.gamma},
                                  {"affine", fit.affine},
                                  {"chart_outline_px", outline},
                                  {"image_size", {photo.cols, photo.rows}}};
  return {summary, "colour.yml", perception::format_colour_calibration(c)};
}

Calibrated canvas(const std::vector<FormPart>& parts, const CalibrationLimits& limits) {
  const FormPart* options_part = nullptr;
  const FormPart* image = image_part(parts, options_part);
  const nlohmann::json o = parse_options(options_part);
  only_keys(o, {"camera"});
  std::optional<perception::CameraModel> camera;
  if (o.contains("camera")) {
    const auto& c = o["camera"];
    if (!c.is_object() || !c.contains("K") || !c["K"].is_array() || c["K"].size() != 9) {
      throw BadPart("options.camera.K", "must be 9 numbers (row-major 3x3)");
    }
    perception::CameraModel m;
    for (int i = 0; i < 9; ++i) {
      if (!c["K"][static_cast<std::size_t>(i)].is_number()) {
        throw BadPart("options.camera.K", "must be 9 numbers (row-major 3x3)");
      }
      m.K.val[i] = c["K"][static_cast<std::size_t>(i)].get<double>();
    }
    if (c.contains("distortion")) {
      if (!c["distortion"].is_array() || c["distortion"].size() > 14) {
        throw BadPart("options.camera.distortion", "must be at most 14 numbers");
      }
      for (const auto& d : c["distortion"]) {
        if (!d.is_number()) {
          throw BadPart("options.camera.distortion", "must be numbers");
        }
        m.distortion.push_back(d.get<double>());
      }
    }
    camera = m;
  }
  const cv::Mat photo = decode(*image, limits);
  perception::CanvasLocation loc;
  try {
    loc = perception::locate_canvas(photo, {}, camera);
  } catch (const perception::CanvasNotFound& e) {
    throw BadPart("image", e.what());
  } catch (const std::invalid_argument& e) {
    throw BadPart(camera ? "options.camera" : "image", e.what());
  }
  nlohmann::json corners = nlohmann::json::array();
  for (const auto& p : loc.canvas_corners_px) {
    corners.push_back({p.x, p.y});
  }
  nlohmann::json h = nlohmann::json::array();
  for (int i = 0; i < 9; ++i) {
    h.push_back(loc.image_to_canvas.val[i]);
  }
  nlohmann::json summary = {{"marker_reprojection_rms_px", loc.reprojection_rms_px},
                            {"canvas_corners_px", corners},
                            {"image_to_canvas_mm", h},
                            {"image_size", {photo.cols, photo.rows}},
                            {"pose", nullptr}};
  if (loc.pose) {
    nlohmann::json R = nlohmann::json::array();
    for (int i = 0; i < 9; ++i) {
      R.push_back(loc.pose->R_camera_canvas.val[i]);
    }
    const auto& t = loc.pose->t_camera_canvas_mm;
    summary["pose"] = {{"R_camera_canvas", R},
                       {"t_camera_canvas_mm", {t[0], t[1], t[2]}},
                       {"reprojection_rms_px", loc.pose->reprojection_rms_px}};
  }
  return {summary, "canvas.json", summary.dump(2)};
}

nlohmann::json record_json(const CalibrationRecord& r) {
  return {{"id", r.id},
          {"kind", r.kind},
          {"created", r.created},
          {"summary", r.summary},
          {"file_name", r.file_name},
          {"file_url", "/v1/calibrations/" + std::to_string(r.id) + "/file"}};
}

}  // namespace

std::optional<std::int64_t> parse_calibration_id(std::string_view s) {
  std::int64_t v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || p != s.data() + s.size() || v <= 0) {
    return std::nullopt;
  }
  return v;
}

CalibrationRoutes::CalibrationRoutes(const std::filesystem::path& data_dir,
                                     std::shared_ptr<pipeline::Arm> arm, CalibrationLimits limits)
    : limits_(limits), arm_(std::move(arm)) {
  std::filesystem::create_directories(data_dir);
  store_ = std::make_unique<CalibrationStore>(data_dir / "easel.db");
  if (!arm_) {
    return;
  }
  if (const auto latest = store_->latest("colour")) {
    try {
      const auto colour = store_->get(latest->id);  // latest() leaves the file out
      if (!colour) {
        throw std::runtime_error("the record is gone");
      }
      arm_->set_canvas_colour_model(perception::parse_colour_calibration(colour->file).model);
    } catch (const std::exception& e) {
      // A record the server itself wrote should parse; if not, the photos go uncorrected.
      std::fprintf(stderr, "easel: colour calibration %lld not applied: %s\n",
                   static_cast<long long>(latest->id), e.what());
    }
  }
}

nlohmann::json CalibrationRoutes::latest() const {
  nlohmann::json out = nlohmann::json::object();
  for (const char* kind : {"stereo", "colour", "canvas"}) {
    const auto r = store_->latest(kind);
    out[kind] = r ? record_json(*r) : nlohmann::json(nullptr);
  }
  return out;
}

Reply CalibrationRoutes::list(const std::string& query, const std::string& instance) const {
  std::size_t limit = 100;
  std::map<std::string, std::string> q;
  if (auto bad = read_query(query, instance, q)) {
    return *bad;
  }
  for (const auto& [key, value] : q) {
    std::size_t v = 0;
    const auto [p, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
    if (key != "limit" || value.empty() || ec != std::errc() || p != value.data() + value.size() ||
        v == 0 || v > 1000) {
      return problem_reply(400, "bad-query", "Bad query string",
                           "the only parameter is limit, an integer in [1, 1000]", instance);
    }
    limit = v;
  }
  nlohmann::json list = nlohmann::json::array();
  for (const auto& r : store_->list(limit)) {
    list.push_back(record_json(r));
  }
  return json_reply(200, {{"calibrations", list}});
}

Reply CalibrationRoutes::record(std::int64_t id, const std::string& instance) const {
  const auto record = store_->get(id);
  if (!record) {
    return not_found(instance, "no calibration " + std::to_string(id));
  }
  return json_reply(200, record_json(*record));
}

Reply CalibrationRoutes::file(std::int64_t id, const std::string& instance) const {
  const auto record = store_->get(id);
  if (!record) {
    return not_found(instance, "no calibration " + std::to_string(id));
  }
  Reply r;
  r.content_type = record->file_name.ends_with(".json") ? "application/json" : "application/yaml";
  r.body = record->file;
  r.headers.emplace_back("Content-Disposition",
                         "attachment; filename=\"" + record->file_name + "\"");
  return r;
}

Reply CalibrationRoutes::calibrate(const Request& req, const std::string& kind,
                                   const std::string& instance) const {
  std::vector<FormPart> parts;
  try {
    const auto boundary = multipart_boundary(req[http::field::content_type]);
    MultipartLimits mlimits;
    mlimits.max_parts = static_cast<std::size_t>(2 * limits_.max_stereo_pairs + 1);
    parts = parse_multipart(req.body(), boundary, mlimits);
  } catch (const MultipartError& e) {
    return problem_reply(400, "bad-multipart", "Bad multipart body", e.what(), instance);
  }
  const std::unique_lock lock(running_, std::try_to_lock);
  if (!lock.owns_lock()) {
    Reply r = problem_reply(503, "calibration-busy", "A calibration is running",
                            "one calibration runs at a time; retry shortly", instance);
    r.headers.emplace_back("Retry-After", "2");
    return r;
  }
  Calibrated c;
  try {
    c = kind == "stereo"   ? stereo(parts, limits_)
        : kind == "colour" ? colour(parts, limits_)
                           : canvas(parts, limits_);
  } catch (const BadPart& e) {
    return refused(instance, e.field, e.what());
  } catch (const std::invalid_argument& e) {
    return refused(instance, kind, e.what());
  }
  const CalibrationRecord record = store_->insert(kind, c.summary, c.file_name, c.file);
  if (kind == "colour" && arm_) {
    arm_->set_canvas_colour_model(perception::parse_colour_calibration(c.file).model);
  }
  Reply r = json_reply(201, record_json(record));
  r.headers.emplace_back("Location", "/v1/calibrations/" + std::to_string(record.id));
  return r;
}

}  // namespace easel::server
