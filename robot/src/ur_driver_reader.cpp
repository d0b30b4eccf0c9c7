// The UR driver's reader between jobs: the RTDE stream is read from connect() to disconnect(), so
// the state is live while the arm stands idle and the controller never drops the client for not
// reading (it does after ~10 s), and a job starts on the stream it has rather than reopening it.
#include <chrono>
#include <mutex>
#include <thread>

#include "easel/robot/ur_driver.hpp"
#include "ur_driver_links.hpp"

namespace easel::robot {

void UrDriver::start_idle_reader() {
  stop_idle_reader();
  idle_reader_stop_ = false;
  idle_reader_ = std::thread([this] { idle_read_loop(); });
}

void UrDriver::stop_idle_reader() {
  idle_reader_stop_ = true;
  if (idle_reader_.joinable()) {
    idle_reader_.join();
  }
}

void UrDriver::idle_read_loop() {
  while (!idle_reader_stop_) {
    if (executing_) {  // the job reads the stream; wait for it to hand back
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    std::unique_lock lock(rtde_mutex_);
    if (executing_ || idle_reader_stop_) {
      continue;
    }
    if (rtde_stale_) {
      // Lost: reopen at most once a second (a powered-off or rebooting controller).
      if (resubscribe_rtde().ok()) {
        rtde_stale_ = false;
      } else {
        lock.unlock();
        for (int i = 0; i < 100 && !idle_reader_stop_ && !executing_; ++i) {
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
      }
      continue;
    }
    try {
      const std::uint64_t wanted = fresh_requested_;
      if (wanted > fresh_served_) {
        // The package partly received before the drop is as old as the drop: one more after it.
        links_->rtde.discard_received(options_.io_timeout);
        record_sample(links_->rtde.read_sample(options_.io_timeout));
      }
      record_sample(links_->rtde.read_sample(options_.io_timeout));
      if (wanted > fresh_served_) {
        fresh_served_ = wanted;
      }
    } catch (const detail::LinkError&) {
      rtde_stale_ = true;
    }
  }
}

}  // namespace easel::robot
