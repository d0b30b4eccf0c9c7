#pragma once
// The sample scenes shipped with Easel (assets/samples/<name>, found with
// pipeline::find_resource), offered as job inputs: POST /v1/jobs with the form field
// `sample=<name>` instead of uploaded images, and GET /v1/samples.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace easel::server {

/// One input file of a sample: the form field it stands for and its bytes.
struct SampleFile {
  std::string field;     ///< left, right, background_left, background_right, calibration
  std::string filename;  ///< as stored in the job's uploads, e.g. left.jpg
  std::string bytes;
};

/// Sample names are plain identifiers so they can never name another folder.
[[nodiscard]] bool is_valid_sample_name(const std::string& name);

/// Every sample found (a folder under assets/samples with at least left.* and right.*), sorted by
/// name, as {"name", "inputs": [fields], "description"} objects.
[[nodiscard]] nlohmann::json list_samples();

/// The files of sample `name`; std::nullopt when there is no such sample (or the name is not
/// valid). Throws std::runtime_error when a file of it cannot be read.
[[nodiscard]] std::optional<std::vector<SampleFile>> load_sample(const std::string& name);

}  // namespace easel::server
