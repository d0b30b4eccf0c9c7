#include "stages/planning_inputs.hpp"

#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace easel::pipeline::stages::detail {
namespace {

cv::Mat read_grey(const JobDirectory& dir, const char* name) {
  const cv::Mat m = dir.read_image(name);
  if (m.empty()) throw std::invalid_argument(std::string(name) + ": cannot be read");
  if (m.type() != CV_8UC1) {
    throw std::invalid_argument(std::string(name) + ": must be an 8-bit single-channel PNG");
  }
  return m;
}

}  // namespace

cv::Mat read_mask(const JobDirectory& dir) {
  return read_grey(dir, "mask.png");
}

PaintTarget read_paint_target(const JobDirectory& dir) {
  PaintTarget t;
  t.mask = read_mask(dir);
  t.labels = read_grey(dir, "labels.png");
  try {
    t.palette = planning::palette_from_json(dir.read_json("palette.json"));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("palette.json: ") + e.what());
  }
  planning::validate_target(t.labels, t.mask, t.palette);
  return t;
}

bool has_all(const JobDirectory& dir, std::initializer_list<const char*> names,
             std::string& reason) {
  for (const char* n : names) {
    if (!dir.has(n)) {
      reason = std::string("needs ") + n + ", which no earlier stage wrote";
      return false;
    }
  }
  return true;
}

}  // namespace easel::pipeline::stages::detail
