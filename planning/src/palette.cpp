#include "easel/planning/palette.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace easel::planning {
namespace {

std::array<double, 3> triple(const nlohmann::json& c, const char* key, const std::string& where) {
  if (!c.contains(key)) throw std::invalid_argument(where + ": missing '" + key + "'");
  const auto& v = c.at(key);
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
      !v[2].is_number()) {
    throw std::invalid_argument(where + ": '" + key + "' must be an array of 3 numbers");
  }
  return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}

}  // namespace

Palette palette_from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("palette: expected a JSON object");
  if (!j.contains("colours") || !j.at("colours").is_array()) {
    throw std::invalid_argument("palette: missing array 'colours'");
  }
  Palette out;
  const auto& colours = j.at("colours");
  for (std::size_t i = 0; i < colours.size(); ++i) {
    const std::string where = "palette: colours[" + std::to_string(i) + "]";
    if (!colours[i].is_object()) throw std::invalid_argument(where + ": expected an object");
    const auto rgb = triple(colours[i], "srgb", where);
    const auto lab = triple(colours[i], "lab", where);
    PaletteColour c;
    for (int k = 0; k < 3; ++k) {
      if (!(rgb[static_cast<std::size_t>(k)] >= 0.0 && rgb[static_cast<std::size_t>(k)] <= 255.0)) {
        throw std::invalid_argument(where + ": 'srgb' values must be in [0, 255]");
      }
      c.srgb[k] = static_cast<unsigned char>(rgb[static_cast<std::size_t>(k)] + 0.5);
    }
    if (!(lab[0] >= 0.0 && lab[0] <= 100.0)) {
      throw std::invalid_argument(where + ": 'lab' L must be in [0, 100]");
    }
    c.lab = {static_cast<float>(lab[0]), static_cast<float>(lab[1]), static_cast<float>(lab[2])};
    out.push_back(c);
  }
  if (out.empty()) throw std::invalid_argument("palette: 'colours' is empty");
  return out;
}

void validate_target(const cv::Mat& labels, const cv::Mat& mask, const Palette& palette) {
  if (mask.empty() || mask.type() != CV_8UC1) {
    throw std::invalid_argument("target: mask must be a non-empty 8-bit single-channel image");
  }
  if (labels.empty() || labels.type() != CV_8UC1) {
    throw std::invalid_argument("target: labels must be a non-empty 8-bit single-channel image");
  }
  if (labels.size() != mask.size()) {
    throw std::invalid_argument("target: labels are " + std::to_string(labels.cols) + "x" +
                                std::to_string(labels.rows) + " but the mask is " +
                                std::to_string(mask.cols) + "x" + std::to_string(mask.rows));
  }
  if (palette.empty()) throw std::invalid_argument("target: palette is empty");
  if (palette.size() >= kNoLabel) {
    throw std::invalid_argument("target: palette has " + std::to_string(palette.size()) +
                                " colours; at most 254 fit in labels.png");
  }
  if (cv::countNonZero(mask) == 0)
    throw std::invalid_argument("target: mask is empty (nothing to paint)");
  int bad = 0;
  cv::Point first(-1, -1);
  int first_label = 0;
  for (int y = 0; y < mask.rows; ++y) {
    const auto* m = mask.ptr<unsigned char>(y);
    const auto* l = labels.ptr<unsigned char>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (m[x] != 0 && l[x] >= palette.size()) {
        if (bad++ == 0) first = {x, y}, first_label = l[x];
      }
    }
  }
  if (bad > 0) {
    throw std::invalid_argument(
        "target: palette/labels mismatch: " + std::to_string(bad) +
        " masked pixels have a label that is not a palette index (palette has " +
        std::to_string(palette.size()) + " colours; first at x=" + std::to_string(first.x) +
        ", y=" + std::to_string(first.y) + " with label " + std::to_string(first_label) + ")");
  }
}

cv::Mat target_lab(const cv::Mat& labels, const cv::Mat& mask, const Palette& palette,
                   const perception::Lab& paper) {
  validate_target(labels, mask, palette);
  cv::Mat out(mask.size(), CV_32FC3, cv::Scalar(paper.L, paper.a, paper.b));
  for (int y = 0; y < mask.rows; ++y) {
    const auto* m = mask.ptr<unsigned char>(y);
    const auto* l = labels.ptr<unsigned char>(y);
    auto* o = out.ptr<cv::Vec3f>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (m[x] == 0) continue;
      const auto& c = palette[l[x]].lab;
      o[x] = {c.L, c.a, c.b};
    }
  }
  return out;
}

}  // namespace easel::planning
