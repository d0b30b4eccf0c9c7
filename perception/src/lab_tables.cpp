#include "easel/perception/lab_tables.hpp"

#include <mutex>
#include <opencv2/imgproc.hpp>

namespace easel::perception {
namespace {

std::once_flag built;

}  // namespace

void await_lab_tables() {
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

LabTablesInBackground::LabTablesInBackground()
    : building_(std::async(std::launch::async, await_lab_tables)) {}

LabTablesInBackground::~LabTablesInBackground() {
  building_.wait();
}

}  // namespace easel::perception
