#pragma once
// OpenCV's CIELAB conversion tables. OpenCV builds them on the first BGR↔Lab conversion of the
// process, 8-bit or float, whatever the image size: ~100 ms of software floating point, and not
// thread-safe (an unguarded static flag). A fresh `easel run` spent them inside its background
// stage. Every Lab conversion in Easel therefore first calls await_lab_tables(); a command that
// runs a job holds a LabTablesInBackground while it does, so the tables are built on a thread of
// their own beside the job's first stages.

#include <future>

namespace easel::perception {

/// Returns once the tables are built (building them on this thread when no one else is).
void await_lab_tables();

/// Builds the tables on a thread of its own while it lives. Its destructor waits for that thread,
/// so no conversion is left running into the process's exit.
class LabTablesInBackground {
 public:
  LabTablesInBackground();
  ~LabTablesInBackground();
  LabTablesInBackground(const LabTablesInBackground&) = delete;
  LabTablesInBackground& operator=(const LabTablesInBackground&) = delete;
  LabTablesInBackground(LabTablesInBackground&&) = delete;
  LabTablesInBackground& operator=(LabTablesInBackground&&) = delete;

 private:
  std::future<void> building_;
};

}  // namespace easel::perception
