#pragma once
// Checks of a job's inputs that must happen before the job is accepted (the server's 202, or
// before `easel run` touches the job directory), so an admitted job fails only for reasons no check
// could know. Each throws InputError naming the input.

#include <cstdint>
#include <map>
#include <opencv2/core/types.hpp>
#include <string>
#include <string_view>

#include "easel/pipeline/image_header.hpp"

namespace easel::pipeline {

/// An input image's header within `limits` (read_image_header) and the file complete
/// (check_image_complete). Reads no pixels.
[[nodiscard]] ImageInfo check_image_header(const std::string& name, std::string_view bytes,
                                           const ImageLimits& limits);

/// check_image_header, then the pixel data decoded once (to 8-bit BGR, then dropped) and found to
/// have the header's size. One such decode runs at a time in the process, so admission holds at
/// most one image's pixels (3 bytes each) however many requests arrive together.
[[nodiscard]] ImageInfo check_image_decodes(const std::string& name, std::string_view bytes,
                                            const ImageLimits& limits);

/// The job's images together hold at most `max_pixels` (InputLimits::max_job_pixels); the error
/// names the image that goes over (the names in map order, as `easel run` and the API list them).
void check_job_pixels(const std::map<std::string, ImageInfo>& images, std::int64_t max_pixels);

/// A guidance box, "x,y,width,height" in pixels of a `width` x `height` image: four integers,
/// width and height positive, overlapping the image and not covering all of it (then nothing
/// would be known to be background). Returns the box clipped to the image. Throws InputError
/// naming "box".
[[nodiscard]] cv::Rect parse_box(std::string_view text, int width, int height);

/// The stereo calibration as the rectify stage reads it (perception::parse_stereo_calibration),
/// for a stereo pair of `width` x `height`: unparsable text, a missing or malformed field, or
/// another image size is refused.
void check_calibration(const std::string& yaml, int width, int height);

}  // namespace easel::pipeline
