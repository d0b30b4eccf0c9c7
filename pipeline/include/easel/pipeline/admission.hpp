#pragma once
// Checks of a job's inputs that must happen before the job is accepted (the server's 202, or
// before `easel run` touches the job directory), so an admitted job fails only for reasons no check
// could know. Each throws InputError naming the input.

#include <array>
#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "easel/pipeline/image_header.hpp"

namespace easel::pipeline {

/// Limits applied to every input file before it is decoded.
struct InputLimits {
  std::uintmax_t max_file_bytes = 64ULL << 20;  ///< 64 MiB
  ImageLimits images;  ///< width, height and pixels, read from the image header (PNG or JPEG)
  /// All of a job's images together (a pair, or four with the empty scene): four phone-camera
  /// pictures of 4000x3000, or a pair of 24 MP.
  std::int64_t max_job_pixels = 48'000'000;
};

/// An input image's header within `limits` (read_image_header) and the file complete
/// (check_image_complete). Reads no pixels.
[[nodiscard]] ImageInfo check_image_header(const std::string& name, std::string_view bytes,
                                           const ImageLimits& limits);

/// check_image_header, then the pixel data decoded once (to 8-bit BGR, then dropped) and found to
/// have the header's size. One such decode runs at a time in the process, so admission holds at
/// most one image's pixels (3 bytes each) however many requests arrive together.
[[nodiscard]] ImageInfo check_image_decodes(const std::string& name, std::string_view bytes,
                                            const ImageLimits& limits);

/// A guidance picture (JobInputs::guidance: "scribbles", "trimap" or "mask"), decoded to 8-bit
/// BGR, as the trimap stage reads it: trimap values (perception::read_marking) for scribbles and
/// a trimap, 0 / 255 for a mask. A trimap or mask that marks no foreground, or scribbles that mark
/// nothing, are refused (InputError naming `name`).
[[nodiscard]] cv::Mat read_guidance_picture(const std::string& name, const cv::Mat& bgr);

/// check_image_decodes for a guidance picture, then read_guidance_picture on its pixels.
[[nodiscard]] ImageInfo check_guidance_decodes(const std::string& name, std::string_view bytes,
                                               const ImageLimits& limits);

/// The job's images together hold at most `max_pixels` (InputLimits::max_job_pixels); the error
/// names the image that goes over (the names in map order, as `easel run` and the API list them).
void check_job_pixels(const std::map<std::string, ImageInfo>& images, std::int64_t max_pixels);

/// The guidance pictures a job may carry (JobInputs::guidance), by input / form-field name.
inline constexpr std::array<std::string_view, 3> kGuidancePictures = {"scribbles", "trimap",
                                                                      "mask"};
[[nodiscard]] bool is_guidance_picture(std::string_view name);

/// "x,y,width,height": a box as parse_box reads it.
[[nodiscard]] std::string box_text(const cv::Rect& box);

/// A guidance box, "x,y,width,height" in pixels of a `width` x `height` image: four integers,
/// width and height positive, overlapping the image and not covering all of it (then nothing
/// would be known to be background). Returns the box clipped to the image. Throws InputError
/// naming "box".
[[nodiscard]] cv::Rect parse_box(std::string_view text, int width, int height);

/// The stereo calibration as the rectify stage reads it (perception::parse_stereo_calibration),
/// for a stereo pair of `width` x `height`: unparsable text, a missing or malformed field, or
/// another image size is refused.
void check_calibration(const std::string& yaml, int width, int height);

/// One image of a job, as bytes.
struct ImageBytes {
  std::string_view bytes;
  /// Decode the pixels during admission (and drop them), so that a picture that cannot be decoded
  /// is refused before the job is queued. A caller that decodes the image itself right after
  /// (load_inputs) or that stored it itself (the server's samples and captures) says false.
  bool check_decodes = true;
};

/// A job's inputs in memory, as a client, a sample, a capture or `easel run` gives them.
struct InputBytes {
  /// By input name: left, right, background_left, background_right, and the guidance pictures.
  std::map<std::string, ImageBytes> images;
  std::optional<std::string_view> calibration;  ///< the stereo calibration's OpenCV YAML
  std::optional<std::string_view> box;          ///< the guidance box's text (parse_box)
};

/// What admission learnt of a job's inputs.
struct AdmittedInputs {
  std::map<std::string, ImageInfo> images;  ///< every image's header, by input name
  int width = 0;                            ///< the stereo pair's size, which every image has
  int height = 0;
  std::optional<cv::Rect> box;  ///< the guidance box clipped to the image
};

/// Every rule a job's inputs must meet before the job is accepted, in one place (the server before
/// its 202, `easel run` before it touches the job directory): left and right present, the empty
/// scene as a pair, every header within `limits.images`, every image left's size, the job's pixel
/// budget, the decodes asked for (guidance pictures read as the trimap stage reads them), the box
/// on the image and the calibration for this size. Throws InputError naming the first input that
/// breaks a rule.
[[nodiscard]] AdmittedInputs admit_inputs(const InputBytes& inputs, const InputLimits& limits);

}  // namespace easel::pipeline
