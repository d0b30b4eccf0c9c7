#include "inputs.hpp"

#include <cstdint>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "easel/core/fingerprint.hpp"
#include "easel/pipeline/admission.hpp"
#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/image_header.hpp"
#include "easel/pipeline/job_directory.hpp"

namespace easel::pipeline::detail {
namespace {

std::string read_bounded(const std::string& name, const std::filesystem::path& path,
                         const InputLimits& limits) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw InputError(name, "file not found: " + path.string());
  }
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(name, "not a regular file: " + path.string());
  }
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) {
    throw InputError(name, "cannot read " + path.string() + ": " + ec.message());
  }
  if (size == 0) {
    throw InputError(name, "file is empty: " + path.string());
  }
  if (size > limits.max_file_bytes) {
    throw InputError(name, "file is " + std::to_string(size) + " bytes, more than the limit of " +
                               std::to_string(limits.max_file_bytes));
  }
  try {
    return read_file(path);
  } catch (const std::exception& e) {
    throw InputError(name, e.what());
  }
}

// Decodes to 8-bit BGR; `header` has passed check_image_header, so a PNG or JPEG claiming too
// many pixels (a decompression bomb), a cut JPEG or any other format never reaches a decoder. Grey
// images are replicated to three channels and an alpha channel is dropped; 16-bit images are
// scaled to 8 bits (value / 257). Anything else is refused. The conversion is recorded.
cv::Mat decode_image(const std::string& name, const std::string& bytes, const ImageInfo& header,
                     nlohmann::json& description) {
  const std::vector<unsigned char> buf(bytes.begin(), bytes.end());
  cv::Mat raw;
  try {
    raw = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw InputError(name, "cannot decode the image: " + e.err);
  }
  if (raw.empty()) {
    throw InputError(name, "the image data cannot be decoded");
  }
  if (raw.cols != header.width || raw.rows != header.height) {
    // A decoder that disagrees with the header would bypass the limits checked on it.
    throw InputError(name, "decodes to " + std::to_string(raw.cols) + "x" +
                               std::to_string(raw.rows) + ", not the header's " +
                               std::to_string(header.width) + "x" + std::to_string(header.height));
  }
  std::vector<std::string> conversions;
  if (raw.depth() == CV_16U) {
    raw.convertTo(raw, CV_8U, 1.0 / 257.0);
    conversions.emplace_back("16-bit scaled to 8-bit");
  } else if (raw.depth() != CV_8U) {
    throw InputError(name, "unsupported pixel depth (only 8-bit and 16-bit integer images)");
  }
  cv::Mat bgr;
  switch (raw.channels()) {
    case 1:
      cv::cvtColor(raw, bgr, cv::COLOR_GRAY2BGR);
      conversions.emplace_back("grey replicated to BGR");
      break;
    case 3:
      bgr = raw;
      break;
    case 4:
      cv::cvtColor(raw, bgr, cv::COLOR_BGRA2BGR);
      conversions.emplace_back("alpha dropped");
      break;
    default:
      throw InputError(name, "unsupported number of channels: " + std::to_string(raw.channels()));
  }
  description["conversions"] = conversions;
  description["width"] = bgr.cols;
  description["height"] = bgr.rows;
  return bgr;
}

}  // namespace

LoadedInputs load_inputs(const JobInputs& inputs, const InputLimits& limits) {
  if (inputs.background_left.has_value() != inputs.background_right.has_value()) {
    throw InputError(inputs.background_left ? "background_right" : "background_left",
                     "the empty-scene pair needs both background_left and background_right");
  }
  struct File {
    std::string bytes;
    std::filesystem::path path;
    ImageInfo header;
  };
  // Every header and the job's pixel budget before any decoder allocates.
  std::map<std::string, File> files;
  std::map<std::string, ImageInfo> headers;
  // The path as given, in every refusal: `easel run`'s user named the file (the server's worker
  // meets none of these, admission having checked the same).
  const auto in_file = [](const InputError& e, const std::filesystem::path& path) {
    return InputError(e.input(), path.string() + ": " + e.reason());
  };
  auto add = [&](const std::string& name, const std::filesystem::path& path) {
    File f{read_bounded(name, path, limits), path, {}};
    try {
      f.header = check_image_header(name, f.bytes, limits.images);
    } catch (const InputError& e) {
      throw in_file(e, path);
    }
    headers[name] = f.header;
    files.emplace(name, std::move(f));
  };
  add("left", inputs.left);
  add("right", inputs.right);
  if (inputs.background_left) {
    add("background_left", *inputs.background_left);
    add("background_right", *inputs.background_right);
  }
  const GuidanceInputs& g = inputs.guidance;
  if (g.scribbles) {
    add("scribbles", *g.scribbles);
  }
  if (g.trimap) {
    add("trimap", *g.trimap);
  }
  if (g.mask) {
    add("mask", *g.mask);
  }
  for (const auto& [name, header] : headers) {
    const ImageInfo& left = headers.at("left");
    if (header.width != left.width || header.height != left.height) {
      throw InputError(name, "size " + std::to_string(header.width) + "x" +
                                 std::to_string(header.height) + " differs from left's " +
                                 std::to_string(left.width) + "x" + std::to_string(left.height));
    }
  }
  check_job_pixels(headers, limits.max_job_pixels);

  LoadedInputs loaded;
  loaded.description = nlohmann::json::object();
  for (auto& [name, f] : files) {
    // The file's name only: a job's record does not expose where its inputs were kept.
    nlohmann::json d = {{"file", f.path.filename().string()},
                        {"bytes", f.bytes.size()},
                        {"fingerprint", core::fingerprint(f.bytes)}};
    cv::Mat m;
    try {
      m = decode_image(name, f.bytes, f.header, d);
    } catch (const InputError& e) {
      throw in_file(e, f.path);
    }
    if (f.header.format == ImageFormat::png && d["conversions"].empty() &&
        !is_guidance_picture(name)) {
      loaded.uploaded_png[name] = std::move(f.bytes);  // read no further here
    }
    loaded.description[name] = d;
    if (is_guidance_picture(name)) {
      try {
        cv::Mat g = read_guidance_picture(name, m);
        (name == "mask"     ? loaded.mask
         : name == "trimap" ? loaded.trimap
                            : loaded.scribbles) = std::move(g);
      } catch (const InputError& e) {
        throw in_file(e, f.path);
      }
      continue;
    }
    (name == "left"              ? loaded.left
     : name == "right"           ? loaded.right
     : name == "background_left" ? loaded.background_left
                                 : loaded.background_right) = std::move(m);
  }
  if (g.box) {
    loaded.box = parse_box(*g.box, loaded.left.cols, loaded.left.rows);
    const cv::Rect& b = *loaded.box;
    loaded.description["box"] = {{"box", {b.x, b.y, b.width, b.height}},
                                 {"fingerprint", box_text(b)}};
  }
  if (inputs.calibration) {
    loaded.calibration_yaml = read_bounded("calibration", *inputs.calibration, limits);
    check_calibration(loaded.calibration_yaml, loaded.left.cols, loaded.left.rows);
    loaded.description["calibration"] = {
        {"file", inputs.calibration->filename().string()},
        {"bytes", loaded.calibration_yaml.size()},
        {"fingerprint", core::fingerprint(loaded.calibration_yaml)}};
  }
  return loaded;
}

}  // namespace easel::pipeline::detail
