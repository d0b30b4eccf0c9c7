// POST /v1/jobs and POST /v1/jobs/{id}:rerun. The form is read, the job's images gathered from it
// and from the server's own files (a bundled sample, a capture, the rerun's parent), every input
// admitted by pipeline::admit_inputs — the rules `easel run` applies too — and only then is the job
// queued, so an accepted job fails only for reasons no check could know.

#include <algorithm>
#include <boost/beast/http/field.hpp>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "easel/core/fingerprint.hpp"
#include "easel/pipeline/admission.hpp"
#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/params.hpp"
#include "easel/server/multipart.hpp"
#include "router.hpp"
#include "samples.hpp"

namespace easel::server {
namespace http = boost::beast::http;
using pipeline::is_guidance_picture;

namespace {

Reply unprocessable(const std::string& instance, const std::string& field,
                    const std::string& reason) {
  auto p = protocol::make_problem(422, "invalid-input", "Invalid job input", field + ": " + reason);
  p.errors.push_back({field, reason});
  return problem_reply(p, instance);
}

// Idempotency-Key is a Structured Field string ("...") by the draft; a bare token is accepted too.
std::optional<std::string> idempotency_key(std::string_view raw) {
  if (raw.size() >= 2 && raw.front() == '"' && raw.back() == '"') {
    raw = raw.substr(1, raw.size() - 2);
  }
  if (raw.empty() || raw.size() > 255) {
    return std::nullopt;
  }
  for (const char c : raw) {
    if (c < 0x21 || c > 0x7e || c == '"' || c == '\\') {
      return std::nullopt;
    }
  }
  return std::string(raw);
}

bool is_image_field(std::string_view name) {
  return name == "left" || name == "right" || name == "background_left" ||
         name == "background_right" || is_guidance_picture(name);
}

}  // namespace

// What a client's form carried; the bodies point into the request.
struct SubmitForm {
  std::string idempotency_key;
  std::map<std::string, std::string_view> images;  ///< stereo, empty scene and guidance pictures
  std::optional<std::string_view> calibration;
  std::optional<nlohmann::json> params;
  std::optional<std::string> box, sample, capture, background_capture;
  std::optional<std::string> arm, node;  ///< what the job asks to be painted with (a fleet)
  std::string fingerprint_bytes;         ///< every part's name and content fingerprint

  [[nodiscard]] bool new_guidance() const {
    return box || std::any_of(images.begin(), images.end(),
                              [](const auto& image) { return is_guidance_picture(image.first); });
  }
  /// The first uploaded file that is not guidance (it excludes a sample or a capture), or "".
  [[nodiscard]] std::string stereo_upload() const {
    for (const auto& [name, bytes] : images) {
      if (!is_guidance_picture(name)) {
        return name;
      }
    }
    return calibration ? "calibration" : "";
  }
};

namespace {

// One form part into `form`; a reply when the part is refused.
std::optional<Reply> read_part(const FormPart& part, const std::string& parent,
                               const std::string& instance, const JobLimits& limits,
                               SubmitForm& form) {
  form.fingerprint_bytes += part.name + '\0' + core::fingerprint(part.body) + '\0';
  if (!parent.empty() && part.name != "params" && part.name != "box" && part.name != "arm" &&
      part.name != "node" && !is_guidance_picture(part.name)) {
    return unprocessable(instance, part.name,
                         "a rerun takes the images and calibration of job " + parent +
                             "; send only params, box, scribbles, trimap, mask, arm and node");
  }
  // Each name comes once: parse_multipart refuses a repeated one.
  if (is_image_field(part.name)) {
    form.images[part.name] = part.body;
  } else if (part.name == "calibration") {
    if (part.body.size() > limits.max_calibration_bytes) {
      return unprocessable(instance, "calibration", "larger than the calibration limit");
    }
    if (part.body.find('\0') != std::string_view::npos || part.body.empty()) {
      return unprocessable(instance, "calibration", "must be OpenCV YAML text");
    }
    form.calibration = part.body;
  } else if (part.name == "params") {
    if (part.body.size() > limits.max_params_bytes) {
      return unprocessable(instance, "params", "larger than the params limit");
    }
    try {
      form.params = pipeline::parse_params(part.body, limits.max_params_bytes);
    } catch (const pipeline::ParamError& e) {
      return unprocessable(instance, "params", e.reason());
    }
  } else if (part.name == "box") {
    form.box = std::string(part.body.substr(0, 65));  // parse_box refuses anything longer than 64
  } else if (part.name == "sample") {
    form.sample = std::string(part.body);
  } else if (part.name == "capture") {
    form.capture = std::string(part.body);
  } else if (part.name == "background_capture") {
    form.background_capture = std::string(part.body);
  } else if (part.name == "arm" || part.name == "node") {
    const std::string value(part.body.substr(0, 65));
    if (auto why = part.name == "arm" ? arm_request_problem(value) : node_name_problem(value)) {
      return unprocessable(instance, part.name, *why);
    }
    (part.name == "arm" ? form.arm : form.node) = value;
  } else {
    return unprocessable(instance, part.name,
                         "unknown form field (expected left, right, background_left, "
                         "background_right, calibration, params, sample, capture, "
                         "background_capture, box, scribbles, trimap, mask, arm, node)");
  }
  return std::nullopt;
}

// The request's form into `form`; a reply when the request is refused. A rerun may send nothing.
std::optional<Reply> read_form(const Request& req, const std::string& parent,
                               const std::string& instance, const JobLimits& limits,
                               SubmitForm& form) {
  if (const auto raw = req["Idempotency-Key"]; !raw.empty()) {
    const auto key = idempotency_key(raw);
    if (!key) {
      return problem_reply(400, "bad-idempotency-key", "Invalid Idempotency-Key",
                           "Idempotency-Key must be 1-255 visible ASCII characters", instance);
    }
    form.idempotency_key = *key;
  }
  if (!parent.empty() && req.body().empty()) {
    return std::nullopt;  // a rerun that changes nothing
  }
  const std::string content_type(req[http::field::content_type]);
  std::vector<FormPart> parts;
  try {
    const std::string boundary = multipart_boundary(content_type);
    parts = parse_multipart(req.body(), boundary, limits.multipart);
  } catch (const MultipartError& e) {
    if (content_type.find("multipart/form-data") == std::string::npos) {
      return problem_reply(415, "unsupported-media-type", "Unsupported media type",
                           instance + " takes multipart/form-data", instance);
    }
    return problem_reply(400, "bad-multipart", "Malformed multipart body", e.what(), instance);
  }
  for (const auto& part : parts) {
    if (auto refused = read_part(part, parent, instance, limits, form)) {
      return refused;
    }
  }
  return std::nullopt;
}

}  // namespace

Reply Router::submit(const Request& req, const std::string& parent) const {
  const std::string instance = parent.empty() ? "/v1/jobs" : "/v1/jobs/" + parent + ":rerun";
  SubmitForm form;
  if (auto refused = read_form(req, parent, instance, options_.jobs, form)) {
    return *refused;
  }
  Submission sub;
  sub.idempotency_key = form.idempotency_key;
  if (form.params) {
    sub.params = *form.params;
  }
  // The server's own files: a bundled sample, a capture or the rerun's parent. `sub` points into
  // them, so they live until the job is queued.
  std::vector<SampleFile> own_files;
  if (auto refused = add_own_files(form, parent, instance, sub, own_files)) {
    return *refused;
  }
  if (auto refused = admit(form, own_files, instance, sub)) {
    return *refused;
  }
  sub.arm = form.arm.value_or("");
  sub.node = form.node.value_or("");
  sub.fingerprint = core::fingerprint(form.fingerprint_bytes);
  return queue(sub, instance);
}

std::optional<Reply> Router::add_own_files(const SubmitForm& form, const std::string& parent,
                                           const std::string& instance, Submission& sub,
                                           std::vector<SampleFile>& files) const {
  if (!parent.empty()) {
    return add_rerun_source(parent, instance, form.new_guidance(), form.params.has_value(), sub,
                            files);
  }
  const std::string uploaded = form.stereo_upload();
  if (form.sample) {
    if (!uploaded.empty()) {
      return unprocessable(
          instance, "sample",
          "give either a sample or uploaded images, not both (" + uploaded + " was uploaded too)");
    }
    return add_sample(*form.sample, instance, files);
  }
  if (form.background_capture && !form.capture) {
    return unprocessable(instance, "background_capture", "is given without a capture");
  }
  if (!form.capture) {
    return std::nullopt;
  }
  if (!uploaded.empty()) {
    return unprocessable(instance, "capture",
                         "give either a capture, a sample or uploaded images, not several");
  }
  for (const bool background : {false, true}) {
    const auto& id = background ? form.background_capture : form.capture;
    if (!id) {
      continue;
    }
    const char* field = background ? "background_capture" : "capture";
    std::optional<std::vector<SampleFile>> capture;
    try {
      if (captures_ != nullptr) {
        capture = captures_->job_files(*id, background);
      }
    } catch (const std::exception& e) {
      return problem_reply(500, "internal", "Internal error", e.what(), instance);
    }
    if (!capture) {
      return unprocessable(instance, field, "no capture '" + *id + "' (see GET /v1/captures)");
    }
    for (auto& f : *capture) {
      files.push_back(std::move(f));
    }
  }
  return std::nullopt;
}

std::optional<Reply> Router::add_sample(const std::string& name, const std::string& instance,
                                        std::vector<SampleFile>& files) const {
  if (!is_valid_sample_name(name)) {
    return unprocessable(instance, "sample",
                         "must be a sample name of [a-z0-9_-], at most 64 characters");
  }
  try {
    auto loaded = load_sample(name);
    if (!loaded) {
      std::string known;
      for (const auto& item : list_samples()) {
        known += (known.empty() ? "" : ", ") + item.at("name").get<std::string>();
      }
      return unprocessable(
          instance, "sample",
          "no sample named '" + name + "' (available: " + (known.empty() ? "none" : known) + ")");
    }
    files = std::move(*loaded);
  } catch (const std::exception& e) {
    return problem_reply(500, "internal", "Internal error", e.what(), instance);
  }
  return std::nullopt;
}

std::optional<Reply> Router::add_rerun_source(const std::string& parent,
                                              const std::string& instance, bool new_guidance,
                                              bool new_params, Submission& sub,
                                              std::vector<SampleFile>& files) const {
  std::optional<RerunSource> source;
  try {
    source = jobs_.rerun_source(parent);
  } catch (const SubmitError& e) {
    return problem_reply(e.status(), e.slug(), "Cannot rerun the job", e.what(), instance);
  }
  if (!source) {
    return not_found(instance, "no job '" + parent + "'");
  }
  for (auto& f : source->files) {
    if (new_guidance && is_guidance_picture(f.field)) {
      continue;
    }
    files.push_back(std::move(f));
  }
  nlohmann::json params = source->params;
  if (new_params) {
    params.merge_patch(sub.params);
  }
  sub.params = std::move(params);
  if (!new_guidance) {
    sub.box = source->box;
  }
  sub.parent = parent;
  return std::nullopt;
}

std::optional<Reply> Router::admit(const SubmitForm& form, const std::vector<SampleFile>& own_files,
                                   const std::string& instance, Submission& sub) const {
  pipeline::InputBytes inputs;
  for (const auto& f : own_files) {
    if (f.field == "calibration") {
      inputs.calibration = f.bytes;
    } else {
      inputs.images[f.field] = {f.bytes, false};  // the server's own files, decoded by the job
    }
  }
  for (const auto& [name, bytes] : form.images) {
    inputs.images[name] = {bytes, true};
  }
  if (form.calibration) {
    inputs.calibration = *form.calibration;
  }
  if (form.box) {
    inputs.box = *form.box;
  } else if (!sub.box.empty()) {
    inputs.box = sub.box;  // the rerun's parent's
  }
  pipeline::AdmittedInputs admitted;
  try {
    admitted = pipeline::admit_inputs(inputs, options_.jobs.inputs);
  } catch (const pipeline::InputError& e) {
    return unprocessable(instance, e.input(), e.reason());
  }
  for (const auto& f : own_files) {
    sub.files.push_back({f.field, f.filename, f.bytes});
  }
  for (const auto& [name, bytes] : form.images) {
    const bool png = admitted.images.at(name).format == pipeline::ImageFormat::png;
    sub.files.push_back({name, name + (png ? ".png" : ".jpg"), bytes});
  }
  if (form.calibration) {
    sub.files.push_back({"calibration", "calibration.yml", *form.calibration});
  }
  sub.box = admitted.box ? pipeline::box_text(*admitted.box) : std::string();
  sub.width = admitted.width;
  sub.height = admitted.height;
  return std::nullopt;
}

Reply Router::queue(const Submission& sub, const std::string& instance) const {
  try {
    const auto result = jobs_.submit(sub);
    Reply r = json_reply(202, result.job);
    r.headers.emplace_back("Location", "/v1/jobs/" + result.job.id);
    if (result.replayed) {
      r.headers.emplace_back("Idempotent-Replayed", "true");
    }
    return r;
  } catch (const SubmitError& e) {
    auto p = protocol::make_problem(e.status(), e.slug(),
                                    e.status() == 429   ? "Too many jobs"
                                    : e.status() == 503 ? "Service unavailable"
                                                        : "Cannot accept the job",
                                    e.what());
    if (!e.field().empty()) {
      p.errors.push_back({e.field(), e.reason()});
    }
    Reply r = problem_reply(p, instance);
    if (e.status() == 429 || e.status() == 503) {
      r.headers.emplace_back("Retry-After", std::to_string(options_.jobs.retry_after.count()));
    }
    return r;
  } catch (const std::exception& e) {
    return problem_reply(500, "internal", "Internal error", e.what(), instance);
  }
}

}  // namespace easel::server
