#include "canvas_route.hpp"

#include <boost/beast/http/field.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string_view>

#include "easel/perception/canvas_markers.hpp"
#include "easel/pipeline/canvas_photos.hpp"
#include "easel/pipeline/image_header.hpp"
#include "easel/server/multipart.hpp"

namespace easel::server {
namespace http = boost::beast::http;

namespace {

Reply invalid_photo(const std::string& instance, const std::string& slug, const std::string& title,
                    const std::string& reason) {
  auto p = protocol::make_problem(422, slug, title, "photo: " + reason);
  p.errors.push_back({"photo", reason});
  return problem_reply(p, instance);
}

Reply not_awaiting(const std::string& instance, const protocol::Job& job, const std::string& why) {
  auto p = protocol::make_problem(
      409, "not-awaiting-canvas", "Job is not awaiting a canvas photo",
      "job '" + job.id + "' is " + protocol::to_string(job.state) + ": " + why);
  return problem_reply(p, instance);
}

}  // namespace

namespace {

// The photo: the whole body (image/png, image/jpeg), or the "photo" part of a form. A refusal
// when the form is malformed or has another field.
std::optional<Reply> photo_bytes(const Request& req, const ServerOptions& options,
                                 const std::string& instance, std::string_view& photo) {
  photo = req.body();
  const std::string content_type(req[http::field::content_type]);
  if (content_type.find("multipart/form-data") == std::string::npos) {
    return std::nullopt;
  }
  std::vector<FormPart> parts;
  try {
    parts = parse_multipart(req.body(), multipart_boundary(content_type), options.jobs.multipart);
  } catch (const MultipartError& e) {
    return problem_reply(400, "bad-multipart", "Malformed multipart body", e.what(), instance);
  }
  photo = {};
  for (const auto& part : parts) {
    if (part.name != "photo") {
      auto p = protocol::make_problem(422, "invalid-input", "Invalid canvas photo",
                                      part.name + ": unknown form field (expected photo)");
      p.errors.push_back({part.name, "unknown form field (expected photo)"});
      return problem_reply(p, instance);
    }
    photo = part.body;
  }
  return std::nullopt;
}

// The photo checked (present, its header, at least the inbox's size) and decoded into `bgr`, or
// the refusal.
std::optional<Reply> decode_photo(std::string_view photo, const ServerOptions& options,
                                  const pipeline::CanvasPhotoOptions& limits,
                                  const std::string& instance, cv::Mat& bgr) {
  if (photo.empty()) {
    return invalid_photo(instance, "invalid-input", "Invalid canvas photo",
                         "is required (a PNG or JPEG body, or a form field 'photo')");
  }
  pipeline::ImageInfo info;
  try {
    info = pipeline::read_image_header(photo, options.jobs.inputs.images);
  } catch (const pipeline::ImageHeaderError& e) {
    return invalid_photo(instance, "invalid-input", "Invalid canvas photo", e.what());
  }
  if (info.width < limits.min_width || info.height < limits.min_height) {
    return invalid_photo(instance, "photo-too-small", "Canvas photo too small",
                         std::to_string(info.width) + "x" + std::to_string(info.height) +
                             " is smaller than the minimum " + std::to_string(limits.min_width) +
                             "x" + std::to_string(limits.min_height));
  }
  try {
    const cv::Mat bytes(1, static_cast<int>(photo.size()), CV_8U,
                        const_cast<char*>(photo.data()));  // imdecode only reads it
    bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    bgr.release();
  }
  if (bgr.empty()) {
    return invalid_photo(instance, "invalid-input", "Invalid canvas photo",
                         "the image data does not decode");
  }
  return std::nullopt;
}

// The decoded photo handed to the waiting paint stage: 202 once it located the canvas.
Reply offer_photo(pipeline::CanvasInbox& inbox, const cv::Mat& bgr, const protocol::Job& job,
                  const std::string& instance) {
  try {
    const pipeline::LocatedCanvasPhoto located = inbox.offer(bgr);
    Reply r = json_reply(202, {{"job", job.id},
                               {"width", bgr.cols},
                               {"height", bgr.rows},
                               {"reprojection_rms_px", located.reprojection_rms_px},
                               {"detail", "the photo was located; the job goes on with it"}});
    r.headers.emplace_back("Location", "/v1/jobs/" + job.id);
    return r;
  } catch (const perception::CanvasNotFound& e) {
    return invalid_photo(instance, "canvas-not-found", "Canvas markers not found", e.what());
  } catch (const pipeline::CanvasPhotoError& e) {
    return invalid_photo(instance, "invalid-input", "Invalid canvas photo", e.what());
  } catch (const pipeline::NoCanvasRequested&) {
    return not_awaiting(instance, job, "it stopped waiting before the photo was located");
  } catch (const cv::Exception& e) {
    return invalid_photo(instance, "invalid-input", "Invalid canvas photo", e.what());
  }
}

}  // namespace

Reply post_canvas_photo(const Request& req, const protocol::Job& job,
                        const ServerOptions& options) {
  const std::string instance = "/v1/jobs/" + job.id + "/canvas";
  pipeline::CanvasInbox* inbox = options.arm ? options.arm->canvas_inbox() : nullptr;
  if (inbox == nullptr) {
    return not_awaiting(instance, job,
                        options.arm ? "the arm '" + options.arm->spec() +
                                          "' does not take posted canvas photos (its canvas "
                                          "source is " +
                                          pipeline::to_string(options.arm->canvas_source()) + ")"
                                    : "no arm is configured (easel serve --arm)");
  }
  if (job.state != protocol::JobState::awaiting_canvas) {
    return not_awaiting(instance, job, "only a job in state awaiting-canvas takes a photo");
  }
  std::string_view photo;
  if (auto refused = photo_bytes(req, options, instance, photo)) {
    return *refused;
  }
  cv::Mat bgr;
  if (auto refused = decode_photo(photo, options, inbox->options(), instance, bgr)) {
    return *refused;
  }
  return offer_photo(*inbox, bgr, job, instance);
}

}  // namespace easel::server
