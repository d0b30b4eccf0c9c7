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

// The decoded image in its place in `loaded` (guidance pictures as the trimap stage reads them).
void decode_into(LoadedInputs& loaded, const std::string& name, std::string& bytes,
                 const ImageInfo& header, nlohmann::json& description) {
  cv::Mat m = decode_image(name, bytes, header, description);
  if (is_guidance_picture(name)) {
    cv::Mat g = read_guidance_picture(name, m);
    (name == "mask"     ? loaded.mask
     : name == "trimap" ? loaded.trimap
                        : loaded.scribbles) = std::move(g);
    return;
  }
  if (header.format == ImageFormat::png && description["conversions"].empty()) {
    loaded.uploaded_png[name] = std::move(bytes);  // ingest stores it as it came; read no further
  }
  (name == "left"              ? loaded.left
   : name == "right"           ? loaded.right
   : name == "background_left" ? loaded.background_left
                               : loaded.background_right) = std::move(m);
}

// The input files read, within limits.max_file_bytes each, by input name.
struct InputFiles {
  std::map<std::string, std::filesystem::path> paths;
  std::map<std::string, std::string> bytes;
  std::string calibration_yaml;  ///< empty when not given
};

InputFiles read_input_files(const JobInputs& inputs, const InputLimits& limits) {
  InputFiles files;
  auto add = [&](const std::string& name, const std::optional<std::filesystem::path>& path) {
    if (!path) {
      return;
    }
    files.bytes[name] = read_bounded(name, *path, limits);
    files.paths[name] = *path;
  };
  add("left", inputs.left);
  add("right", inputs.right);
  add("background_left", inputs.background_left);
  add("background_right", inputs.background_right);
  add("scribbles", inputs.guidance.scribbles);
  add("trimap", inputs.guidance.trimap);
  add("mask", inputs.guidance.mask);
  if (inputs.calibration) {
    files.calibration_yaml = read_bounded("calibration", *inputs.calibration, limits);
  }
  return files;
}

}  // namespace

LoadedInputs load_inputs(const JobInputs& inputs, const InputLimits& limits) {
  InputFiles files = read_input_files(inputs, limits);
  // The path as given, in every refusal: `easel run`'s user named the file (the server's worker
  // meets none of these, admission having checked the same).
  const auto in_file = [&](const InputError& e) {
    const auto path = files.paths.find(e.input());
    if (path == files.paths.end()) {
      return e;
    }
    return InputError(e.input(), path->second.string() + ": " + e.reason());
  };
  InputBytes bytes;
  for (const auto& [name, content] : files.bytes) {
    bytes.images[name] = {content, false};  // decoded below, once
  }
  if (inputs.calibration) {
    bytes.calibration = files.calibration_yaml;
  }
  if (inputs.guidance.box) {
    bytes.box = *inputs.guidance.box;
  }
  AdmittedInputs admitted;
  try {
    admitted = admit_inputs(bytes, limits);
  } catch (const InputError& e) {
    throw in_file(e);
  }

  LoadedInputs loaded;
  loaded.description = nlohmann::json::object();
  for (auto& [name, content] : files.bytes) {
    // The file's name only: a job's record does not expose where its inputs were kept.
    nlohmann::json d = {{"file", files.paths.at(name).filename().string()},
                        {"bytes", content.size()},
                        {"fingerprint", core::fingerprint(content)}};
    try {
      decode_into(loaded, name, content, admitted.images.at(name), d);
    } catch (const InputError& e) {
      throw in_file(e);
    }
    loaded.description[name] = d;
  }
  if (admitted.box) {
    const cv::Rect& b = *admitted.box;
    loaded.box = b;
    loaded.description["box"] = {{"box", {b.x, b.y, b.width, b.height}},
                                 {"fingerprint", box_text(b)}};
  }
  if (inputs.calibration) {
    loaded.calibration_yaml = files.calibration_yaml;
    loaded.description["calibration"] = {
        {"file", inputs.calibration->filename().string()},
        {"bytes", loaded.calibration_yaml.size()},
        {"fingerprint", core::fingerprint(loaded.calibration_yaml)}};
  }
  return loaded;
}

}  // namespace easel::pipeline::detail
