#include "box_cut.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace easel::perception::detail {

BoxCut::BoxCut(const cv::Mat& image_bgr, const cv::Rect& box, const BoxSeedOptions& o)
    : o_(o), image_size_(image_bgr.size()), box_(box) {
  scale_ = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(box.area()) /
                                                            static_cast<double>(o.cut_cells)))));
  const int s = scale_;
  origin_ = cv::Point(box.x % s, box.y % s);
  const cv::Size size((image_bgr.cols - origin_.x) / s, (image_bgr.rows - origin_.y) / s);
  cv::Mat f;
  image_bgr(cv::Rect(origin_, size * s)).convertTo(f, CV_32F);
  cv::resize(f, colour_, size, 0, 0, cv::INTER_AREA);
  cells_ = cv::Rect((box.x - origin_.x) / s, (box.y - origin_.y) / s, (box.width + s - 1) / s,
                    (box.height + s - 1) / s) &
           cv::Rect(cv::Point(), size);
  // The box and a one-cell rim: the rim's pairs are the box's edges to its fixed background.
  const cv::Rect reach(cells_.x - 1, cells_.y - 1, cells_.width + 2, cells_.height + 2);
  weights_ = potts_weights(colour_, reach & cv::Rect(cv::Point(), size), o.cut_smoothness, s);
  fixed_ = cv::Mat(size, CV_8UC1, cv::Scalar(kFixedBackground));
  fixed_(cells_).setTo(kFreeCell);
  samples_ = GridSamples(image_bgr, origin_, s, size, cells_, o.gmm_fit_samples);
}

cv::Mat BoxCut::cut() const {
  cv::Mat label(colour_.size(), CV_8UC1, cv::Scalar(0));  // 255 = foreground
  label(cells_).setTo(255);
  if (static_cast<int>(colour_.total()) - cells_.area() < 4 * o_.gmm_components) return {};
  ColourGmm fg(o_.gmm_components, o_.gmm_variance_floor);
  ColourGmm bg(o_.gmm_components, o_.gmm_variance_floor);
  for (int i = 0; i < o_.cut_iterations; ++i) {
    ColourPoints f, b;
    samples_.split_by_cells(label, f, b);
    if (f.size() == 0) break;
    if (i == 0) {
      fg.initialise(f);
      bg.initialise(b);
    } else {
      fg.refit(f);
      bg.refit(b);
    }
    // Cells outside the box are fixed background, so a Potts edge to one adds to the cell's
    // cost of being foreground.
    label = cut_grid(fixed_, weights_, samples_.unaries(fg), samples_.unaries(bg));
  }
  cv::Mat up;
  cv::resize(label, up, label.size() * scale_, 0, 0, cv::INTER_NEAREST);
  cv::Mat mask(image_size_, CV_8UC1, cv::Scalar(0));
  const cv::Rect placed = cv::Rect(origin_, up.size()) & box_;
  up(placed - origin_).copyTo(mask(placed));
  return mask;
}

// The box's cells of a full-resolution mask, by majority; the rest background.
cv::Mat BoxCut::cells_of(const cv::Mat& mask) const {
  cv::Mat f;
  mask(cv::Rect(origin_, colour_.size() * scale_)).convertTo(f, CV_32F);
  cv::Mat small;
  cv::resize(f, small, colour_.size(), 0, 0, cv::INTER_AREA);
  cv::Mat label(colour_.size(), CV_8UC1, cv::Scalar(0));
  label(cells_).setTo(255, small(cells_) > 127.5);
  return label;
}

double BoxCut::energy(const cv::Mat& mask) const {
  const cv::Mat label = cells_of(mask);
  ColourGmm fg(o_.gmm_components, o_.gmm_variance_floor);
  ColourGmm bg(o_.gmm_components, o_.gmm_variance_floor);
  ColourPoints f, b;
  samples_.split_by_pixels(mask, f, b);
  fg.initialise(f);
  bg.initialise(b);
  for (int i = 0; i < o_.energy_refits; ++i) {
    fg.refit(f);
    bg.refit(b);
  }
  // Each of the box's samples under its own side's mixture (the side the fit gave it), so a
  // boundary cell is not charged for its other side's pixels; the Potts term on the cells.
  return samples_.data_energy(mask, fg, bg) + boundary_energy(label, weights_);
}

}  // namespace easel::perception::detail
