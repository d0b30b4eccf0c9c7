#include "segmentation/mixing_band.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "segmentation/colour_samples.hpp"

namespace easel::perception::cifs {
namespace {

// A tested pixel's alpha must lie in [kAlphaMargin, 1 − kAlphaMargin] for it to count as mixed:
// a pixel 5 % off a pure colour is noise, not mixing.
constexpr float kAlphaMargin = 0.1F;
// Mixed pixels are counted within the probe radius of a cut-line pixel (the zone they were tested
// in), the counts' median is taken along the line within this much more (px), and the band's
// radius is at least 1 and at most the probe radius.
constexpr int kMedianMargin = 2;

cv::Mat disc(int radius) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

bool is_mixed(const cv::Vec3f& c, const std::vector<cv::Vec3f>& fg,
              const std::vector<cv::Vec3f>& bg, const MixingBandOptions& o) {
  float pure2 = std::numeric_limits<float>::infinity();
  for (const auto* side : {&fg, &bg}) {
    for (const cv::Vec3f& s : *side) {
      const cv::Vec3f d = c - s;
      pure2 = std::min(pure2, d.dot(d));
    }
  }
  const auto min_distance = static_cast<float>(o.min_distance);
  if (pure2 <= min_distance * min_distance) {
    return false;
  }
  const auto ratio = static_cast<float>(o.ratio);
  const float limit2 = ratio * ratio * pure2;
  for (const cv::Vec3f& f : fg) {
    for (const cv::Vec3f& b : bg) {
      const cv::Vec3f fb = f - b;
      const float len2 = fb.dot(fb);
      if (len2 < 1.F) {
        continue;
      }
      const float a = std::clamp((c - b).dot(fb) / len2, kAlphaMargin, 1.F - kAlphaMargin);
      const cv::Vec3f r = c - (a * f + (1.F - a) * b);
      if (r.dot(r) < limit2) {
        return true;
      }
    }
  }
  return false;
}

}  // namespace

cv::Mat mixing_band(const cv::Mat& image, const cv::Mat& mask, const cv::Mat& unknown,
                    const MixingBandOptions& o, cv::Mat* mixed_out) {
  const int rows = image.rows;
  const int cols = image.cols;
  cv::Mat line(rows, cols, CV_8UC1, cv::Scalar(0));
  std::vector<cv::Point> line_pixels;
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      if (unknown.at<std::uint8_t>(y, x) == 0) {
        continue;
      }
      const std::uint8_t m = mask.at<std::uint8_t>(y, x);
      const bool on = (x > 0 && mask.at<std::uint8_t>(y, x - 1) != m) ||
                      (x + 1 < cols && mask.at<std::uint8_t>(y, x + 1) != m) ||
                      (y > 0 && mask.at<std::uint8_t>(y - 1, x) != m) ||
                      (y + 1 < rows && mask.at<std::uint8_t>(y + 1, x) != m);
      if (on) {
        line.at<std::uint8_t>(y, x) = 255;
        line_pixels.emplace_back(x, y);
      }
    }
  }
  cv::Mat probe;
  cv::dilate(line, probe, disc(o.probe_radius));

  // The mixing state of every unknown pixel near the cut.
  const std::vector<cv::Point> offsets = offsets_by_distance(o.search_radius);
  cv::Mat mixed(rows, cols, CV_8UC1, cv::Scalar(0));
  std::vector<cv::Vec3f> fg, bg;
  const auto wanted = static_cast<std::size_t>(o.samples);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      if (probe.at<std::uint8_t>(y, x) == 0 || unknown.at<std::uint8_t>(y, x) == 0) {
        continue;
      }
      nearest_samples(image, mask, probe, {x, y}, offsets, wanted, fg, bg);
      if (fg.empty() || bg.empty()) {
        continue;
      }
      if (is_mixed(cv::Vec3f(image.at<cv::Vec3b>(y, x)), fg, bg, o)) {
        mixed.at<std::uint8_t>(y, x) = 255;
      }
    }
  }

  // Mixed pixels per cut-line pixel nearby, at every cut-line pixel.
  const int count_radius = o.probe_radius;
  const int median_radius = o.probe_radius + kMedianMargin;
  cv::Mat across(rows, cols, CV_32F, cv::Scalar(-1));
  for (const cv::Point& p : line_pixels) {
    int count = 0;
    int line_count = 0;
    for (int dy = -count_radius; dy <= count_radius; ++dy) {
      for (int dx = -count_radius; dx <= count_radius; ++dx) {
        const int xx = p.x + dx;
        const int yy = p.y + dy;
        if (dx * dx + dy * dy > count_radius * count_radius || xx < 0 || yy < 0 || xx >= cols ||
            yy >= rows) {
          continue;
        }
        count += mixed.at<std::uint8_t>(yy, xx) != 0 ? 1 : 0;
        line_count += line.at<std::uint8_t>(yy, xx) != 0 ? 1 : 0;
      }
    }
    across.at<float>(p) = static_cast<float>(count) / static_cast<float>(std::max(1, line_count));
  }

  // The band: a disc around each cut-line pixel. The cut line is two pixels thick (one on each
  // side of the boundary), so mixed pixels per line pixel is about half the mixed zone's width
  // across the line; the radius is that (the median along the line) plus one pixel, a band that
  // covers the mixed zone and a pixel more on each side. (Plus one: chosen on the even-numbered
  // composites, docs/perception-cifs.md.) Where the cut runs along the trimap's boundary the line
  // is one pixel thick and the same zone reads twice as wide: the band errs wide there.
  cv::Mat band(rows, cols, CV_8UC1, cv::Scalar(0));
  std::vector<float> near;
  for (const cv::Point& p : line_pixels) {
    near.clear();
    for (int dy = -median_radius; dy <= median_radius; ++dy) {
      for (int dx = -median_radius; dx <= median_radius; ++dx) {
        const int xx = p.x + dx;
        const int yy = p.y + dy;
        if (xx < 0 || yy < 0 || xx >= cols || yy >= rows) {
          continue;
        }
        const float v = across.at<float>(yy, xx);
        if (v >= 0.F) {
          near.push_back(v);
        }
      }
    }
    const auto mid = near.begin() + static_cast<std::ptrdiff_t>(near.size() / 2);
    std::nth_element(near.begin(), mid, near.end());
    const int half_width = std::clamp(static_cast<int>(std::lround(*mid + 1.F)), 1, o.probe_radius);
    cv::circle(band, p, half_width, cv::Scalar(255), cv::FILLED);
  }
  band &= unknown != 0;
  if (mixed_out != nullptr) {
    *mixed_out = mixed;
  }
  return band;
}

}  // namespace easel::perception::cifs
