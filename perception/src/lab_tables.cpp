#include "easel/perception/lab_tables.hpp"

#include <future>
#include <mutex>
#include <opencv2/imgproc.hpp>

namespace easel::perception {
namespace {

std::once_flag built;

void build_once() {
  std::call_once(built, [] {
    // One pixel each way, 8-bit and float: every table the conversions use.
    cv::Mat lab;
    cv::Mat bgr;
    cv::cvtColor(cv::Mat(1, 1, CV_8UC3, cv::Scalar::all(128)), lab, cv::COLOR_BGR2Lab);
    cv::cvtColor(lab, bgr, cv::COLOR_Lab2BGR);
    cv::cvtColor(cv::Mat(1, 1, CV_32FC3, cv::Scalar::all(0.5)), lab, cv::COLOR_BGR2Lab);
    cv::cvtColor(lab, bgr, cv::COLOR_Lab2BGR);
  });
}

}  // namespace

void start_building_lab_tables() {
  // Held for the process's life: its destructor, at exit, waits for the thread.
  static const std::future<void> building = std::async(std::launch::async, build_once);
}

void await_lab_tables() {
  build_once();
}

}  // namespace easel::perception
