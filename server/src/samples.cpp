#include "samples.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "easel/pipeline/resources.hpp"

namespace easel::server {
namespace {

namespace fs = std::filesystem;

std::optional<fs::path> samples_root() {
  try {
    return pipeline::find_resource("assets/samples");
  } catch (const std::exception&) {
    return std::nullopt;  // an installation without samples offers none
  }
}

// The file for `field` in a sample folder: <field>.png, .jpg or .jpeg (calibration: stereo.yml).
std::optional<fs::path> file_for(const fs::path& dir, const std::string& field) {
  std::vector<std::string> names;
  if (field == "calibration") {
    names = {"stereo.yml", "stereo.yaml", "calibration.yml"};
  } else {
    names = {field + ".png", field + ".jpg", field + ".jpeg"};
  }
  for (const auto& n : names) {
    std::error_code ec;
    if (fs::is_regular_file(dir / n, ec)) return dir / n;
  }
  return std::nullopt;
}

const char* const kFields[] = {"left", "right", "background_left", "background_right",
                               "calibration"};

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read sample file " + p.filename().string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string description(const fs::path& dir) {
  std::ifstream in(dir / "README.md");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto text = line.find_first_not_of("# ");
    return text == std::string::npos ? std::string() : line.substr(text);
  }
  return {};
}

}  // namespace

bool is_valid_sample_name(const std::string& name) {
  return !name.empty() && name.size() <= 64 && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

nlohmann::json list_samples() {
  nlohmann::json out = nlohmann::json::array();
  const auto root = samples_root();
  if (!root) return out;
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(*root, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && is_valid_sample_name(name) && file_for(entry.path(), "left") &&
        file_for(entry.path(), "right")) {
      names.push_back(name);
    }
  }
  std::sort(names.begin(), names.end());
  for (const auto& name : names) {
    nlohmann::json inputs = nlohmann::json::array();
    for (const char* field : kFields) {
      if (file_for(*root / name, field)) inputs.push_back(field);
    }
    out.push_back({{"name", name}, {"inputs", inputs}, {"description", description(*root / name)}});
  }
  return out;
}

std::optional<std::vector<SampleFile>> load_sample(const std::string& name) {
  if (!is_valid_sample_name(name)) return std::nullopt;
  const auto root = samples_root();
  if (!root) return std::nullopt;
  const fs::path dir = *root / name;
  if (!file_for(dir, "left") || !file_for(dir, "right")) return std::nullopt;
  std::vector<SampleFile> files;
  for (const char* field : kFields) {
    if (const auto p = file_for(dir, field)) {
      const std::string ext = p->extension().string();
      const std::string stored =
          std::string(field) == "calibration" ? "calibration.yml" : std::string(field) + ext;
      files.push_back({field, stored, read_all(*p)});
    }
  }
  return files;
}

}  // namespace easel::server
