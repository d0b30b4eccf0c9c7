#pragma once
// Prints a job's progress: a redrawn progress bar on a terminal, plain lines otherwise (logs, CI).

#include <chrono>
#include <cstdio>
#include <string>

#include "easel/pipeline/observer.hpp"

namespace easel::cli {

class ProgressPrinter final : public pipeline::Observer {
 public:
  /// `tty`: whether `out` is a terminal (redraw in place) or not (one line per event).
  ProgressPrinter(std::FILE* out, bool tty) : out_(out), tty_(tty) {}
  void on_stage(const pipeline::StageEvent& e) override;
  void on_progress(const std::string& stage, double fraction, const std::string& message) override;
  void on_log(pipeline::LogLevel level, const std::string& message) override;
  /// Only `easel serve` takes posted canvas photos: a local run says what it waits for.
  void on_canvas_requested(const std::string& stage, const pipeline::CanvasRequest& r) override;

 private:
  void draw(const std::string& stage, double fraction, const std::string& message);
  void end_bar();

  std::FILE* out_;
  bool tty_;
  bool bar_visible_ = false;
  int index_ = 0;
  int count_ = 1;
  int last_percent_ = -1;
};

}  // namespace easel::cli
