#include "progress_printer.hpp"

#include <algorithm>

namespace easel::cli {

void ProgressPrinter::end_bar() {
  if (bar_visible_) {
    std::fputs("\r\033[K", out_);
    bar_visible_ = false;
  }
}

void ProgressPrinter::draw(const std::string& stage, double fraction, const std::string& message) {
  const double overall = (index_ + std::clamp(fraction, 0.0, 1.0)) / std::max(count_, 1);
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(overall * kWidth + 0.5);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, '.');
  std::fprintf(out_, "\r\033[K[%s] %3d%%  %s %s", bar.c_str(),
               static_cast<int>(overall * 100 + 0.5), stage.c_str(), message.c_str());
  std::fflush(out_);
  bar_visible_ = true;
}

void ProgressPrinter::on_stage(const pipeline::StageEvent& e) {
  index_ = e.index;
  count_ = e.count;
  last_percent_ = -1;
  using pipeline::StageStatus;
  if (e.status == StageStatus::running) {
    if (tty_) {
      draw(e.stage, 0.0, "");
    } else {
      std::fprintf(out_, "[%d/%d] %s ...\n", e.index + 1, e.count, e.stage.c_str());
    }
    return;
  }
  end_bar();
  switch (e.status) {
    case StageStatus::succeeded:
      std::fprintf(out_, "[%d/%d] %s done in %.0f ms (%zu artifacts)\n", e.index + 1, e.count,
                   e.stage.c_str(), e.ms, e.artifacts.size());
      break;
    case StageStatus::skipped:
      std::fprintf(out_, "[%d/%d] %s skipped: %s\n", e.index + 1, e.count, e.stage.c_str(),
                   e.message.c_str());
      break;
    case StageStatus::failed:
      std::fprintf(out_, "[%d/%d] %s FAILED: %s\n", e.index + 1, e.count, e.stage.c_str(),
                   e.message.c_str());
      break;
    default:
      break;
  }
  std::fflush(out_);
}

void ProgressPrinter::on_progress(const std::string& stage, double fraction,
                                  const std::string& message) {
  if (tty_) {
    draw(stage, fraction, message);
    return;
  }
  // Plain output: a line per 10 % so logs stay short.
  const int percent = static_cast<int>(fraction * 10) * 10;
  if (percent != last_percent_) {
    last_percent_ = percent;
    std::fprintf(out_, "      %s %d%% %s\n", stage.c_str(), percent, message.c_str());
  }
}

void ProgressPrinter::on_log(pipeline::LogLevel level, const std::string& message) {
  end_bar();
  std::fprintf(out_, "%s: %s\n", pipeline::to_string(level), message.c_str());
}

void ProgressPrinter::on_canvas_requested(const std::string& /*stage*/,
                                          const pipeline::CanvasRequest& r) {
  end_bar();
  std::fprintf(out_,
               "warning: %s; a local run cannot take posted photos, so the feedback loop ends "
               "after %.0f s (run the arm with ?canvas=none for the open-loop plan, or use "
               "`easel serve` and POST /v1/jobs/{id}/canvas)\n",
               r.message.c_str(), r.timeout_s);
}

}  // namespace easel::cli
