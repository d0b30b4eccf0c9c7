#pragma once
// Pausing and cancelling a running job from another thread. The thread that runs the job calls
// checkpoint-style functions at safe points (between stages, and inside long stages between
// strokes); a controller (the server, a signal handler's flag) asks for a pause, a resume or a
// cancel. A pause takes effect at the next safe point: the job thread then blocks there, holding
// everything it has computed, until it is resumed or cancelled.
//
//   pipeline::JobControl control;
//   RunOptions run; run.control = &control;        // run_job checks it between stages
//   ... from another thread: control.request_pause(); control.resume(); control.request_cancel();
//   ... inside a stage: ctx.checkpoint();          // waits while paused, throws JobCancelled

#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <string>

namespace easel::pipeline {

/// Thrown at a checkpoint of a cancelled job. run_job records the job as cancelled (not failed).
class JobCancelled : public std::runtime_error {
 public:
  explicit JobCancelled(const std::string& where) : std::runtime_error("cancelled " + where) {}
};

class JobControl {
 public:
  /// Asks the job to pause at its next checkpoint. Returns false when it was already asked to
  /// pause (or already paused), true when this call changed anything.
  bool request_pause();
  /// Lets a paused job go on (or withdraws a pause not reached yet). Returns false when it was not
  /// paused.
  bool resume();
  /// Asks the job to stop at its next checkpoint; wakes it when paused. Irrevocable.
  void request_cancel();

  /// A pause was asked for and not withdrawn (the job may not have reached a checkpoint yet).
  [[nodiscard]] bool paused() const;
  [[nodiscard]] bool cancelled() const;
  /// The job thread is blocked in wait_while_paused() right now.
  [[nodiscard]] bool waiting() const;

  /// Blocks while paused. Returns true when the job may go on, false when it was cancelled (also
  /// when cancelled before the call).
  bool wait_while_paused();

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  bool pause_ = false;
  bool cancel_ = false;
  bool waiting_ = false;
};

}  // namespace easel::pipeline
