#include "mask_cleanup.hpp"

#include <opencv2/imgproc.hpp>

namespace easel::perception::detail {

void open_and_close(cv::Mat& mask, int open_iterations, int close_iterations) {
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  if (open_iterations > 0) {
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, kernel, {-1, -1}, open_iterations);
  }
  if (close_iterations > 0) {
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, kernel, {-1, -1}, close_iterations);
  }
}

void fill_enclosed_holes(cv::Mat& mask) {
  cv::Mat labels;
  const int n = cv::connectedComponents(~mask, labels, 4, CV_32S);
  std::vector<char> touches_border(static_cast<std::size_t>(n), 0);
  const int last_row = labels.rows - 1;
  const int last_col = labels.cols - 1;
  for (int x = 0; x <= last_col; ++x) {
    touches_border[static_cast<std::size_t>(labels.at<int>(0, x))] = 1;
    touches_border[static_cast<std::size_t>(labels.at<int>(last_row, x))] = 1;
  }
  for (int y = 0; y <= last_row; ++y) {
    touches_border[static_cast<std::size_t>(labels.at<int>(y, 0))] = 1;
    touches_border[static_cast<std::size_t>(labels.at<int>(y, last_col))] = 1;
  }
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    unsigned char* m = mask.ptr<unsigned char>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (m[x] == 0 && touches_border[static_cast<std::size_t>(l[x])] == 0) {
        m[x] = 255;
      }
    }
  }
}

MaskComponents label_components(const cv::Mat& mask) {
  MaskComponents c;
  cv::Mat stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, c.labels, stats, centroids, 8, CV_32S);
  c.areas.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    c.areas[static_cast<std::size_t>(i)] = stats.at<int>(i, cv::CC_STAT_AREA);
  }
  return c;
}

cv::Mat mask_of(const MaskComponents& components, const std::vector<char>& keep) {
  cv::Mat mask(components.labels.size(), CV_8U);
  for (int y = 0; y < mask.rows; ++y) {
    const int* l = components.labels.ptr<int>(y);
    unsigned char* m = mask.ptr<unsigned char>(y);
    for (int x = 0; x < mask.cols; ++x) {
      m[x] = keep[static_cast<std::size_t>(l[x])] != 0 ? 255 : 0;
    }
  }
  return mask;
}

}  // namespace easel::perception::detail
