#include "easel/perception/brush_tip.hpp"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace easel::perception {
namespace {

void check(const BrushTipOptions& o) {
  const auto& s = o.segmentation;
  if (!(s.handle_rgb[0] >= 0 && s.handle_rgb[1] >= 0 && s.handle_rgb[2] >= 0) ||
      !(s.handle_rgb[0] + s.handle_rgb[1] + s.handle_rgb[2] > 0.0)) {
    throw std::invalid_argument(
        "BrushSegmentationOptions.handle_rgb: must be non-negative, not black");
  }
  if (!(s.max_chromaticity_distance > 0.0)) {
    throw std::invalid_argument(
        "BrushSegmentationOptions.max_chromaticity_distance: must be positive");
  }
  if (s.min_pixels < 2)
    throw std::invalid_argument("BrushSegmentationOptions.min_pixels: must be >= 2");
  if (!(cv::norm(o.pointing_hint) > 0.0)) {
    throw std::invalid_argument("BrushTipOptions.pointing_hint: must not be zero");
  }
  if (!(o.handle_radius_mm >= 0.0) || !std::isfinite(o.handle_radius_mm)) {
    throw std::invalid_argument("BrushTipOptions.handle_radius_mm: must be >= 0");
  }
  if (!std::isfinite(o.handle_to_tip_mm) || !(o.calibration_unit_mm > 0.0)) {
    throw std::invalid_argument(
        "BrushTipOptions: handle_to_tip_mm must be finite and calibration_unit_mm positive");
  }
}

cv::Mat handle_mask(const cv::Mat& bgr, const BrushSegmentationOptions& s) {
  const double sum = s.handle_rgb[0] + s.handle_rgb[1] + s.handle_rgb[2];
  const cv::Vec3d ref(s.handle_rgb[2] / sum, s.handle_rgb[1] / sum, s.handle_rgb[0] / sum);  // BGR
  const double tol2 = s.max_chromaticity_distance * s.max_chromaticity_distance;
  cv::Mat mask(bgr.size(), CV_8U, cv::Scalar(0));
  for (int i = 0; i < bgr.rows; ++i) {
    const auto* p = bgr.ptr<cv::Vec3b>(i);
    auto* m = mask.ptr<uchar>(i);
    for (int j = 0; j < bgr.cols; ++j) {
      const double t = static_cast<double>(p[j][0]) + p[j][1] + p[j][2];
      if (t / 3.0 < s.min_brightness) continue;
      double d2 = 0.0;
      for (int k = 0; k < 3; ++k) {
        const double d = p[j][k] / t - ref[k];
        d2 += d * d;
      }
      if (d2 <= tol2) m[j] = 255;
    }
  }
  return mask;
}

// The point on the line (p, direction d) at image row y.
cv::Point2d at_row(const cv::Point2d& p, const cv::Vec2d& d, double y) {
  return {p.x + d[0] * (y - p.y) / d[1], y};
}

cv::Vec3d triangulate(const StereoCalibration& c, const cv::Point2d& l, const cv::Point2d& r) {
  cv::Mat X;
  cv::triangulatePoints(c.P1, c.P2, std::vector<cv::Point2d>{l}, std::vector<cv::Point2d>{r}, X);
  X.convertTo(X, CV_64F);
  const cv::Vec3d rect(X.at<double>(0) / X.at<double>(3), X.at<double>(1) / X.at<double>(3),
                       X.at<double>(2) / X.at<double>(3));
  // Rectified left frame → the left camera's own frame.
  return cv::Matx33d(c.R1).t() * rect;
}

}  // namespace

BrushHandle2D detect_brush_handle(const cv::Mat& bgr, const BrushTipOptions& options) {
  check(options);
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    throw std::invalid_argument("detect_brush_handle: image must be 8-bit BGR");
  }
  const cv::Mat all = handle_mask(bgr, options.segmentation);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(all, labels, stats, centroids, 8, CV_32S);
  int best = 0, best_area = 0;
  for (int k = 1; k < n; ++k) {
    const int area = stats.at<int>(k, cv::CC_STAT_AREA);
    if (area > best_area) {
      best = k;
      best_area = area;
    }
  }
  if (best_area < options.segmentation.min_pixels) {
    throw BrushNotFound(
        "detect_brush_handle: no brush handle in the image (largest handle-coloured "
        "region " +
        std::to_string(best_area) + " px, need " + std::to_string(options.segmentation.min_pixels) +
        ")");
  }
  BrushHandle2D h;
  h.mask = labels == best;
  h.pixels = best_area;
  std::vector<cv::Point> points;
  cv::findNonZero(h.mask, points);
  cv::Mat data(static_cast<int>(points.size()), 2, CV_64F);
  for (std::size_t i = 0; i < points.size(); ++i) {
    data.at<double>(static_cast<int>(i), 0) = points[i].x;
    data.at<double>(static_cast<int>(i), 1) = points[i].y;
  }
  const cv::PCA pca(data, cv::noArray(), cv::PCA::DATA_AS_ROW, 2);
  h.centroid = {pca.mean.at<double>(0), pca.mean.at<double>(1)};
  cv::Vec2d axis(pca.eigenvectors.at<double>(0, 0), pca.eigenvectors.at<double>(0, 1));
  axis /= cv::norm(axis);
  if (axis.dot(options.pointing_hint) < 0.0) axis = -axis;
  h.axis = axis;
  h.width_px = 4.0 * std::sqrt(std::max(0.0, pca.eigenvalues.at<double>(1)));
  double t_min = 0.0, t_max = 0.0;
  for (const auto& p : points) {
    const double t = (p.x - h.centroid.x) * axis[0] + (p.y - h.centroid.y) * axis[1];
    t_min = std::min(t_min, t);
    t_max = std::max(t_max, t);
  }
  // PCA over the whole region is pulled by its ends (a flange hiding part of the handle, the end
  // face's ellipse). Refit the axis as the line through the mid-points across the handle, slice by
  // slice, in the middle 70 % of its length.
  const cv::Vec2d normal(-axis[1], axis[0]);
  const int slices = static_cast<int>(std::ceil(t_max - t_min)) + 1;
  std::vector<double> sum(static_cast<std::size_t>(slices), 0.0), count(sum.size(), 0.0);
  for (const auto& p : points) {
    const cv::Vec2d d(p.x - h.centroid.x, p.y - h.centroid.y);
    const auto k = static_cast<std::size_t>(std::lround(d.dot(axis) - t_min));
    sum[k] += d.dot(normal);
    count[k] += 1.0;
  }
  double sw = 0, st = 0, ss = 0, stt = 0, sts = 0;
  for (int k = 0; k < slices; ++k) {
    const double t = t_min + k;
    if (count[static_cast<std::size_t>(k)] == 0.0 || t < t_min + 0.15 * (t_max - t_min) ||
        t > t_max - 0.15 * (t_max - t_min)) {
      continue;
    }
    const double m = sum[static_cast<std::size_t>(k)] / count[static_cast<std::size_t>(k)];
    sw += 1;
    st += t;
    ss += m;
    stt += t * t;
    sts += t * m;
  }
  if (sw >= 3 && sw * stt - st * st > 0.0) {
    const double slope = (sw * sts - st * ss) / (sw * stt - st * st);
    const double offset = (ss - slope * st) / sw;
    h.centroid += cv::Point2d(normal[0], normal[1]) * offset;
    axis = cv::normalize(axis + normal * slope);
    h.axis = axis;
    t_min = t_max = 0.0;
    for (const auto& p : points) {
      const double t = (p.x - h.centroid.x) * axis[0] + (p.y - h.centroid.y) * axis[1];
      t_min = std::min(t_min, t);
      t_max = std::max(t_max, t);
    }
  }
  // The silhouette ends half a pixel beyond the last pixel centre inside it.
  h.end_px = h.centroid + cv::Point2d(axis[0], axis[1]) * (t_max + 0.5);
  h.start_px = h.centroid + cv::Point2d(axis[0], axis[1]) * (t_min - 0.5);
  return h;
}

cv::Point2d brush_tip_px(const BrushHandle2D& handle, double tip_offset_px) {
  return handle.end_px + cv::Point2d(handle.axis[0], handle.axis[1]) * tip_offset_px;
}

BrushTip3D locate_brush_tip(const cv::Mat& left_bgr, const cv::Mat& right_bgr,
                            const StereoCalibration& calibration, const BrushTipOptions& options) {
  check(options);
  require_image_size(calibration, left_bgr.size(), "locate_brush_tip: left image");
  require_image_size(calibration, right_bgr.size(), "locate_brush_tip: right image");
  const RectifiedPair pair =
      rectify_pair(left_bgr, right_bgr, make_rectification_maps(calibration));
  BrushTip3D out;
  out.left = detect_brush_handle(pair.left, options);
  out.right = detect_brush_handle(pair.right, options);
  // Rows are epipolar lines: pair the ends by row along each view's axis line, unless the axis
  // runs along the rows, where that pairing is ill-conditioned.
  const auto pair_ends = [&](const cv::Point2d& l, const cv::Point2d& r) {
    if (std::abs(out.left.axis[1]) < 0.3 || std::abs(out.right.axis[1]) < 0.3) {
      return triangulate(calibration, l, r);
    }
    const double y = 0.5 * (l.y + r.y);
    return triangulate(calibration, at_row(l, out.left.axis, y), at_row(r, out.right.axis, y));
  };
  out.handle_end = pair_ends(out.left.end_px, out.right.end_px);
  const cv::Vec3d start = pair_ends(out.left.start_px, out.right.start_px);
  const cv::Vec3d along = out.handle_end - start;
  if (!(cv::norm(along) > 0.0)) {
    throw BrushNotFound("locate_brush_tip: the handle's two ends triangulate to one point");
  }
  out.axis = along / cv::norm(along);
  // The end face's rim, not its centre, ends the silhouette (see handle_radius_mm): seen from the
  // middle of the two cameras.
  const cv::Vec3d right_centre = -(cv::Matx33d(calibration.R).t() * cv::Vec3d(calibration.T));
  cv::Vec3d to_eye = 0.5 * right_centre - out.handle_end;
  to_eye /= cv::norm(to_eye);
  const double along_axis = std::abs(to_eye.dot(out.axis));
  const double across = std::sqrt(std::max(1e-12, 1.0 - along_axis * along_axis));
  out.handle_end -=
      out.axis * (options.handle_radius_mm / options.calibration_unit_mm * along_axis / across);
  out.tip = out.handle_end + out.axis * (options.handle_to_tip_mm / options.calibration_unit_mm);
  return out;
}

}  // namespace easel::perception
