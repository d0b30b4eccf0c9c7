#include "segment_eval_support.hpp"

#include <opencv2/imgproc.hpp>
#include <random>

namespace easel::cli::segeval {
namespace {

cv::Mat disc(int radius) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

cv::Mat inner_boundary(const cv::Mat& binary) {
  cv::Mat eroded;
  cv::erode(binary, eroded, cv::getStructuringElement(cv::MORPH_CROSS, cv::Size(3, 3)),
            cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  return binary & ~eroded;
}

// Lantuéjoul's skeleton: the union over k of erode^k(X) minus its opening, with a 3×3 cross.
cv::Mat skeleton(const cv::Mat& region) {
  const cv::Mat cross = cv::getStructuringElement(cv::MORPH_CROSS, cv::Size(3, 3));
  cv::Mat skel = cv::Mat::zeros(region.size(), CV_8UC1);
  cv::Mat x = region.clone();
  while (cv::countNonZero(x) > 0) {
    cv::Mat opened;
    // Outside the image is not the region, so the skeleton lies between the object and the
    // image's edge, not along the edge.
    cv::morphologyEx(x, opened, cv::MORPH_OPEN, cross, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
                     cv::Scalar(0));
    skel |= x & ~opened;
    cv::erode(x, x, cross, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  }
  return skel;
}

}  // namespace

cv::Rect gt_box(const cv::Mat& gt, int margin) {
  const cv::Rect tight = cv::boundingRect(gt >= 128);
  const cv::Rect wide(tight.x - margin, tight.y - margin, tight.width + 2 * margin,
                      tight.height + 2 * margin);
  return wide & cv::Rect(cv::Point(), gt.size());
}

cv::Mat gt_scribbles(const cv::Mat& gt, int erosion, int width) {
  cv::Mat out(gt.size(), CV_8UC1, cv::Scalar(128));
  const int half = std::max(0, (width - 1) / 2);
  for (const int value : {0, 255}) {
    cv::Mat region;
    cv::erode(gt == value, region, disc(erosion), cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
    cv::Mat stroke = skeleton(region);
    if (half > 0) cv::dilate(stroke, stroke, disc(half));
    out.setTo(value, stroke & region);
  }
  return out;
}

cv::Mat trimap_from_mask(const cv::Mat& mask, int erode_radius, int dilate_radius) {
  const cv::Mat fg = mask != 0;
  cv::Mat sure_fg, grown;
  cv::erode(fg, sure_fg, disc(erode_radius), cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  cv::dilate(fg, grown, disc(dilate_radius));
  cv::Mat trimap(mask.size(), CV_8UC1, cv::Scalar(128));
  trimap.setTo(0, grown == 0);
  trimap.setTo(255, sure_fg != 0);
  return trimap;
}

cv::Mat band_trimap(const cv::Mat& gt, int radius) {
  cv::Mat sure_fg, grown;
  cv::erode(gt == 255, sure_fg, disc(radius), cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  cv::dilate(gt >= 128, grown, disc(radius));
  cv::Mat trimap(gt.size(), CV_8UC1, cv::Scalar(128));
  trimap.setTo(0, grown == 0);
  trimap.setTo(255, sure_fg != 0);
  return trimap;
}

cv::Mat noisy_trimap(const cv::Mat& gt, unsigned seed, const NoiseOptions& o) {
  std::mt19937 rng(seed);
  const cv::Mat fg = gt >= 128;
  // Signed distance to the GT boundary (positive inside), displaced by a smooth random field.
  cv::Mat din, dout;
  cv::distanceTransform(fg, din, cv::DIST_L2, 3);
  cv::distanceTransform(~fg, dout, cv::DIST_L2, 3);
  cv::Mat sdist = din - dout;
  const int gw = gt.cols / o.jitter_cell + 2;
  const int gh = gt.rows / o.jitter_cell + 2;
  cv::Mat coarse(gh, gw, CV_32F);
  std::uniform_real_distribution<float> u(-1.F, 1.F);
  for (int y = 0; y < gh; ++y) {
    for (int x = 0; x < gw; ++x)
      coarse.at<float>(y, x) = u(rng);
  }
  cv::Mat field;
  cv::resize(coarse, field, gt.size(), 0, 0, cv::INTER_CUBIC);
  cv::Mat noisy = (sdist + static_cast<float>(o.jitter_px) * field) > 0;
  // Spurious foreground blobs near the object and holes inside it.
  std::uniform_int_distribution<int> ux(0, gt.cols - 1), uy(0, gt.rows - 1), ur(3, 9);
  int placed = 0;
  for (int attempt = 0; attempt < 2000 && placed < o.spurious_blobs; ++attempt) {
    const int x = ux(rng), y = uy(rng);
    const float d = dout.at<float>(y, x);
    if (d < 6.F || d > 40.F) continue;
    cv::circle(noisy, {x, y}, ur(rng), cv::Scalar(255), cv::FILLED);
    ++placed;
  }
  placed = 0;
  for (int attempt = 0; attempt < 2000 && placed < o.holes; ++attempt) {
    const int x = ux(rng), y = uy(rng);
    if (din.at<float>(y, x) < 14.F) continue;
    cv::circle(noisy, {x, y}, ur(rng), cv::Scalar(0), cv::FILLED);
    ++placed;
  }
  return trimap_from_mask(noisy, o.trimap_radius, o.trimap_radius);
}

Scores score_mask(const cv::Mat& mask, const cv::Mat& gt, const cv::Mat& trimap) {
  Scores s;
  long band_n = 0, band_err = 0, all_n = 0, all_err = 0, inter = 0, uni = 0;
  for (int y = 0; y < gt.rows; ++y) {
    for (int x = 0; x < gt.cols; ++x) {
      const auto g = gt.at<std::uint8_t>(y, x);
      if (g != 0 && g != 255) continue;
      const bool truth = g == 255;
      const bool pred = mask.at<std::uint8_t>(y, x) != 0;
      ++all_n;
      all_err += truth != pred ? 1 : 0;
      if (trimap.at<std::uint8_t>(y, x) == 128) {
        ++band_n;
        band_err += truth != pred ? 1 : 0;
      }
      inter += (truth && pred) ? 1 : 0;
      uni += (truth || pred) ? 1 : 0;
    }
  }
  s.band_pixels = static_cast<int>(band_n);
  s.error_band = band_n > 0 ? static_cast<double>(band_err) / static_cast<double>(band_n) : 0.0;
  s.error_all = all_n > 0 ? static_cast<double>(all_err) / static_cast<double>(all_n) : 0.0;
  s.iou = uni > 0 ? static_cast<double>(inter) / static_cast<double>(uni) : 1.0;

  // Boundaries: of the prediction, and of GT foreground ∪ ignore (the ignore strip is the mixed
  // boundary itself, so either side of it is within tolerance).
  const cv::Mat pred_b = inner_boundary(mask != 0);
  const cv::Mat gt_b = inner_boundary(gt >= 128);
  cv::Mat d_to_gt, d_to_pred;
  cv::distanceTransform(gt_b == 0, d_to_gt, cv::DIST_L2, 3);
  cv::distanceTransform(pred_b == 0, d_to_pred, cv::DIST_L2, 3);
  long pb = 0, pb_ok = 0, gb = 0, gb_ok = 0;
  for (int y = 0; y < gt.rows; ++y) {
    for (int x = 0; x < gt.cols; ++x) {
      if (pred_b.at<std::uint8_t>(y, x) != 0) {
        ++pb;
        pb_ok += d_to_gt.at<float>(y, x) <= 2.F ? 1 : 0;
      }
      if (gt_b.at<std::uint8_t>(y, x) != 0) {
        ++gb;
        gb_ok += d_to_pred.at<float>(y, x) <= 2.F ? 1 : 0;
      }
    }
  }
  const double precision = pb > 0 ? static_cast<double>(pb_ok) / static_cast<double>(pb) : 0.0;
  const double recall = gb > 0 ? static_cast<double>(gb_ok) / static_cast<double>(gb) : 0.0;
  s.boundary_f = precision + recall > 0 ? 2 * precision * recall / (precision + recall) : 0.0;

  cv::Mat d_to_non_fg;
  cv::distanceTransform(gt == 255, d_to_non_fg, cv::DIST_L2, 3);
  long thin = 0, thin_ok = 0;
  for (int y = 0; y < gt.rows; ++y) {
    for (int x = 0; x < gt.cols; ++x) {
      if (gt.at<std::uint8_t>(y, x) == 255 && d_to_non_fg.at<float>(y, x) <= 2.F) {
        ++thin;
        thin_ok += mask.at<std::uint8_t>(y, x) != 0 ? 1 : 0;
      }
    }
  }
  s.thin_recall = thin > 0 ? static_cast<double>(thin_ok) / static_cast<double>(thin) : 1.0;
  return s;
}

cv::Mat gt_holes(const cv::Mat& gt, int min_area) {
  cv::Mat bg = gt == 0;
  cv::Mat cc, stats, centroids;
  const int n = cv::connectedComponentsWithStats(bg, cc, stats, centroids, 4, CV_32S);
  cv::Mat holes(gt.size(), CV_8UC1, cv::Scalar(0));
  for (int id = 1; id < n; ++id) {
    const int x = stats.at<int>(id, cv::CC_STAT_LEFT), y = stats.at<int>(id, cv::CC_STAT_TOP);
    const int w = stats.at<int>(id, cv::CC_STAT_WIDTH), h = stats.at<int>(id, cv::CC_STAT_HEIGHT);
    const bool touches_border = x == 0 || y == 0 || x + w == gt.cols || y + h == gt.rows;
    if (touches_border || stats.at<int>(id, cv::CC_STAT_AREA) < min_area) continue;
    holes.setTo(255, cc == id);
  }
  return holes;
}

Composite make_composite(const cv::Mat& image, const cv::Mat& gt, const cv::Mat& background,
                         double feather_sigma) {
  Composite c;
  c.binary = gt >= 128;
  cv::Mat a;
  c.binary.convertTo(a, CV_32F, 1.0 / 255.0);
  cv::GaussianBlur(a, a, cv::Size(), feather_sigma, feather_sigma, cv::BORDER_REPLICATE);
  cv::Mat bg;
  cv::resize(background, bg, image.size(), 0, 0, cv::INTER_AREA);
  cv::Mat f, b;
  image.convertTo(f, CV_32FC3);
  bg.convertTo(b, CV_32FC3);
  cv::Mat a3;
  cv::merge(std::vector<cv::Mat>{a, a, a}, a3);
  cv::Mat comp = f.mul(a3) + b.mul(cv::Scalar::all(1.0) - a3);
  comp.convertTo(c.image, CV_8UC3);
  a.convertTo(c.alpha, CV_8UC1, 255.0);
  return c;
}

AlphaScores score_alpha(const cv::Mat& alpha, const cv::Mat& truth, const cv::Mat& trimap) {
  double sad = 0, sq = 0;
  long n = 0;
  for (int y = 0; y < truth.rows; ++y) {
    for (int x = 0; x < truth.cols; ++x) {
      if (trimap.at<std::uint8_t>(y, x) != 128) continue;
      const double d = (alpha.at<std::uint8_t>(y, x) - truth.at<std::uint8_t>(y, x)) / 255.0;
      sad += std::abs(d);
      sq += d * d;
      ++n;
    }
  }
  return {sad / 1000.0, n > 0 ? sq / static_cast<double>(n) : 0.0};
}

cv::Mat fixed_band(const cv::Mat& mask, const cv::Mat& trimap, int width) {
  cv::Mat grown, shrunk;
  cv::dilate(mask, grown, disc(width));
  cv::erode(mask, shrunk, disc(width), cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  cv::Mat band = (grown != 0) & (shrunk == 0) & (trimap == 128);
  return band;
}

}  // namespace easel::cli::segeval
