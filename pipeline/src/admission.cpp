#include "easel/pipeline/admission.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

#include "easel/perception/guidance.hpp"
#include "easel/perception/stereo_calibration.hpp"
#include "easel/pipeline/errors.hpp"

namespace easel::pipeline {

ImageInfo check_image_header(const std::string& name, std::string_view bytes,
                             const ImageLimits& limits) {
  try {
    const ImageInfo info = read_image_header(bytes, limits);
    check_image_complete(bytes, info.format);
    return info;
  } catch (const ImageHeaderError& e) {
    throw InputError(name, e.what());
  }
}

namespace {

// check_image_header, then the pixels decoded to 8-bit BGR and found to have the header's size.
cv::Mat decode_checked(const std::string& name, std::string_view bytes, const ImageLimits& limits,
                       ImageInfo& info) {
  info = check_image_header(name, bytes, limits);
  // The decoders allocate the whole picture; one at a time bounds admission's memory.
  static std::mutex one_decode;
  const std::lock_guard lock(one_decode);
  const cv::Mat buf(1, static_cast<int>(bytes.size()), CV_8U,
                    const_cast<char*>(bytes.data()));  // NOLINT(*-const-cast): imdecode reads only
  cv::Mat decoded;
  try {
    decoded = cv::imdecode(buf, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw InputError(name, "cannot decode the image: " + e.err);
  }
  if (decoded.empty()) {
    throw InputError(name, "the image data cannot be decoded");
  }
  if (decoded.cols != info.width || decoded.rows != info.height) {
    throw InputError(name, "decodes to " + std::to_string(decoded.cols) + "x" +
                               std::to_string(decoded.rows) + ", not the header's " +
                               std::to_string(info.width) + "x" + std::to_string(info.height));
  }
  return decoded;
}

}  // namespace

ImageInfo check_image_decodes(const std::string& name, std::string_view bytes,
                              const ImageLimits& limits) {
  ImageInfo info;
  (void)decode_checked(name, bytes, limits, info);
  return info;
}

cv::Mat read_guidance_picture(const std::string& name, const cv::Mat& bgr) {
  if (name == "mask") {
    cv::Mat grey;
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
    cv::Mat mask = grey > 127;
    if (cv::countNonZero(mask) == 0) {
      throw InputError(name, "marks no foreground (no pixel above 127)");
    }
    return mask;
  }
  if (name != "scribbles" && name != "trimap") {
    throw std::invalid_argument("read_guidance_picture: not a guidance picture: " + name);
  }
  cv::Mat marking = perception::read_marking(bgr, name);
  const perception::MarkingThresholds t;
  if (name == "trimap" && cv::countNonZero(marking == perception::kTrimapForeground) == 0) {
    throw InputError(name, "marks no sure foreground (no pixel at or above " +
                               std::to_string(t.foreground_min) + ")");
  }
  if (name == "scribbles" && cv::countNonZero(marking != perception::kTrimapUnknown) == 0) {
    throw InputError(name, "marks nothing (no pixel at or below " +
                               std::to_string(t.background_max) + " or at or above " +
                               std::to_string(t.foreground_min) + ")");
  }
  return marking;
}

ImageInfo check_guidance_decodes(const std::string& name, std::string_view bytes,
                                 const ImageLimits& limits) {
  ImageInfo info;
  const cv::Mat bgr = decode_checked(name, bytes, limits, info);
  (void)read_guidance_picture(name, bgr);
  return info;
}

void check_job_pixels(const std::map<std::string, ImageInfo>& images, std::int64_t max_pixels) {
  std::int64_t total = 0;
  for (const auto& [name, info] : images) {
    total += static_cast<std::int64_t>(info.width) * info.height;
    if (total > max_pixels) {
      throw InputError(name, "the job's images hold " + std::to_string(total) +
                                 " pixels up to this one, more than the per-job budget of " +
                                 std::to_string(max_pixels) + " (" + std::to_string(images.size()) +
                                 " images of " + std::to_string(info.width) + "x" +
                                 std::to_string(info.height) + ")");
    }
  }
}

bool is_guidance_picture(std::string_view name) {
  return std::find(kGuidancePictures.begin(), kGuidancePictures.end(), name) !=
         kGuidancePictures.end();
}

std::string box_text(const cv::Rect& box) {
  return std::to_string(box.x) + "," + std::to_string(box.y) + "," + std::to_string(box.width) +
         "," + std::to_string(box.height);
}

cv::Rect parse_box(std::string_view text, int width, int height) {
  const auto refuse = [&](const std::string& why) {
    throw InputError("box", "'" + std::string(text.substr(0, 64)) + "': " + why);
  };
  if (text.size() > 64) {
    refuse("longer than 64 characters");
  }
  std::array<int, 4> v{};
  std::size_t at = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const char* first = text.data() + at;
    const char* last = text.data() + text.size();
    const auto [end, ec] = std::from_chars(first, last, v[i]);
    if (ec != std::errc() || end == first) {
      refuse("expected four integers x,y,width,height");
    }
    at = static_cast<std::size_t>(end - text.data());
    if (i + 1 < v.size()) {
      if (at >= text.size() || text[at] != ',') {
        refuse("expected four integers x,y,width,height");
      }
      ++at;
    }
  }
  if (at != text.size()) {
    refuse("expected four integers x,y,width,height");
  }
  if (v[2] <= 0 || v[3] <= 0) {
    refuse("width and height must be positive");
  }
  const cv::Rect image(0, 0, width, height);
  const cv::Rect box = cv::Rect(v[0], v[1], v[2], v[3]) & image;
  if (box.empty()) {
    refuse("does not overlap the " + std::to_string(width) + "x" + std::to_string(height) +
           " image");
  }
  if (box == image) {
    refuse("covers the whole image, so nothing is known to be background");
  }
  return box;
}

void check_calibration(const std::string& yaml, int width, int height) {
  try {
    const auto calibration = perception::parse_stereo_calibration(yaml);
    perception::require_image_size(calibration, cv::Size(width, height), "the stereo pair");
  } catch (const std::invalid_argument& e) {
    std::string reason = e.what();
    // parse_stereo_calibration's messages start with the input's name; InputError adds it again.
    if (reason.rfind("calibration: ", 0) == 0) {
      reason = reason.substr(13);
    }
    throw InputError("calibration", reason);
  }
}

namespace {

std::string size_text(const ImageInfo& info) {
  return std::to_string(info.width) + "x" + std::to_string(info.height);
}

// The images present as the pipeline needs them, before any header is read.
void check_image_set(const std::map<std::string, ImageBytes>& images) {
  for (const auto& [name, image] : images) {
    if (name != "left" && name != "right" && name != "background_left" &&
        name != "background_right" && !is_guidance_picture(name)) {
      throw InputError(name,
                       "is not an input image (expected left, right, background_left, "
                       "background_right, scribbles, trimap or mask)");
    }
  }
  for (const char* required : {"left", "right"}) {
    if (!images.contains(required)) {
      throw InputError(required, "is required");
    }
  }
  const bool left = images.contains("background_left");
  if (left != images.contains("background_right")) {
    throw InputError(left ? "background_right" : "background_left",
                     "the empty-scene pair needs both background_left and background_right");
  }
}

}  // namespace

AdmittedInputs admit_inputs(const InputBytes& inputs, const InputLimits& limits) {
  check_image_set(inputs.images);
  AdmittedInputs admitted;
  // Every header and the job's pixel budget before any decoder allocates.
  for (const auto& [name, image] : inputs.images) {
    admitted.images[name] = check_image_header(name, image.bytes, limits.images);
  }
  const ImageInfo& left = admitted.images.at("left");
  for (const auto& [name, info] : admitted.images) {
    if (info.width != left.width || info.height != left.height) {
      throw InputError(name, "is " + size_text(info) + " but left is " + size_text(left));
    }
  }
  check_job_pixels(admitted.images, limits.max_job_pixels);
  for (const auto& [name, image] : inputs.images) {
    if (!image.check_decodes) {
      continue;
    }
    (void)(is_guidance_picture(name) ? check_guidance_decodes(name, image.bytes, limits.images)
                                     : check_image_decodes(name, image.bytes, limits.images));
  }
  admitted.width = left.width;
  admitted.height = left.height;
  if (inputs.box) {
    admitted.box = parse_box(*inputs.box, left.width, left.height);
  }
  if (inputs.calibration) {
    check_calibration(std::string(*inputs.calibration), left.width, left.height);
  }
  return admitted;
}

}  // namespace easel::pipeline
