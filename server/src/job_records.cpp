#include "job_records.hpp"

#include <algorithm>
#include <cstdio>

namespace easel::server {

using protocol::JobState;

void merge_artifacts(protocol::Job& job, const std::vector<std::string>& names) {
  for (const auto& name : names) {
    if (std::find(job.artifacts.begin(), job.artifacts.end(), name) == job.artifacts.end()) {
      job.artifacts.push_back(name);
    }
  }
}

void JobRecords::adopt(const protocol::Job& job) {
  const std::lock_guard lock(mutex_);
  Live live;
  live.job = job;
  live.claimed = std::chrono::steady_clock::now();
  // Claimed as the server stops: back it goes.
  if (job.state == JobState::running && closed_) {
    live.control->request_cancel();
  }
  jobs_[job.id] = std::move(live);
}

void JobRecords::open() {
  const std::lock_guard lock(mutex_);
  closed_ = false;
}

void JobRecords::close() {
  const std::lock_guard lock(mutex_);
  closed_ = true;
  for (auto& [id, live] : jobs_) {
    // Also wakes a job paused at a checkpoint.
    if (!live.released && !protocol::is_terminal(live.job.state)) {
      live.control->request_cancel();
    }
  }
}

bool JobRecords::closed() const {
  const std::lock_guard lock(mutex_);
  return closed_;
}

std::optional<protocol::Job> JobRecords::get(const std::string& id) const {
  const std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) {
    return std::nullopt;
  }
  return it->second.job;
}

std::map<std::string, protocol::Job> JobRecords::unsettled() const {
  std::map<std::string, protocol::Job> out;
  const std::lock_guard lock(mutex_);
  for (const auto& [id, live] : jobs_) {
    if (!protocol::is_terminal(live.job.state) || live.unpersisted) {
      out.emplace(id, live.job);
    }
  }
  return out;
}

std::shared_ptr<pipeline::JobControl> JobRecords::control(const std::string& id) const {
  const std::lock_guard lock(mutex_);
  return jobs_.at(id).control;
}

void JobRecords::persist_or_keep(const protocol::Job& job) {
  Hold hold = Hold::keep;
  {
    const std::lock_guard lock(mutex_);
    const auto it = jobs_.find(job.id);
    if (it != jobs_.end() && it->second.lost) {
      return;
    }
    if (it != jobs_.end() && it->second.released) {
      hold = Hold::release;
    }
  }
  bool ok = true;
  try {
    store_.update(job, options_.fleet.node, hold);
  } catch (const JobNotHeld& e) {
    // Its lease ran out (this node lost the store for longer than a lease) and another node took
    // the job over: this node stops its run and writes nothing more of it.
    std::fprintf(stderr, "easel: job %s: %s; stopping it here\n", job.id.c_str(), e.what());
    const std::lock_guard lock(mutex_);
    const auto it = jobs_.find(job.id);
    if (it != jobs_.end()) {
      it->second.lost = true;
      it->second.control->request_cancel();
    }
    return;
  } catch (const std::exception& e) {
    // A full disk must not take the server down (this runs on worker threads): the job goes on
    // in memory, and stays there until a later write of it succeeds.
    ok = false;
    std::fprintf(stderr, "easel: job %s: state not persisted: %s\n", job.id.c_str(), e.what());
  }
  const std::lock_guard lock(mutex_);
  const auto it = jobs_.find(job.id);
  if (it != jobs_.end()) {
    it->second.unpersisted = !ok;
  }
}

void JobRecords::release(const std::string& id) {
  const std::lock_guard lock(mutex_);
  jobs_.at(id).released = true;
}

RunEnd JobRecords::end_run(const std::string& id) {
  const std::lock_guard lock(mutex_);
  auto& live = jobs_.at(id);
  const RunEnd end{live.lost, live.user_cancelled, closed_};
  if (live.lost) {
    jobs_.erase(id);
  }
  return end;
}

void JobRecords::retire(const std::string& id) {
  const std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  // A job whose final state is not in the store yet (its write failed) stays in memory.
  if (it == jobs_.end() || it->second.unpersisted) {
    return;
  }
  finished_.push_back(id);
  while (finished_.size() > options_.jobs.finished_jobs_in_memory) {
    jobs_.erase(finished_.front());
    finished_.pop_front();
  }
}

void JobRecords::forget(const std::string& id) {
  const std::lock_guard lock(mutex_);
  jobs_.erase(id);
}

HeldAction JobRecords::cancel(const std::string& id, protocol::Job& job) {
  const std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) {
    return HeldAction::not_held;
  }
  auto& live = it->second;
  if (protocol::is_terminal(live.job.state)) {
    job = live.job;
    return HeldAction::finished;
  }
  if (live.released) {
    return HeldAction::not_held;
  }
  // Running here: it stops at its next checkpoint.
  live.user_cancelled = true;
  live.control->request_cancel();
  job = live.job;
  return HeldAction::requested;
}

HeldAction JobRecords::pause(const std::string& id, protocol::Job& job) {
  const std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) {
    return HeldAction::not_held;
  }
  auto& live = it->second;
  job = live.job;
  if (protocol::is_terminal(live.job.state)) {
    return HeldAction::finished;
  }
  if (live.released) {
    return HeldAction::not_held;
  }
  if (live.job.state == JobState::paused) {
    return HeldAction::done;
  }
  live.control->request_pause();
  return HeldAction::requested;
}

HeldAction JobRecords::resume(const std::string& id, protocol::Job& job) {
  const std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  // Held in the queue, run by another node, or unknown.
  if (it == jobs_.end() || it->second.released) {
    return HeldAction::not_held;
  }
  auto& live = it->second;
  job = live.job;
  if (protocol::is_terminal(live.job.state)) {
    return HeldAction::finished;
  }
  // Also withdraws a pause a running job has not reached yet.
  live.control->resume();
  return live.job.state == JobState::paused ? HeldAction::paused_at_checkpoint : HeldAction::done;
}

std::vector<std::string> JobRecords::lose_unrenewed(const std::set<std::string>& held,
                                                    std::chrono::steady_clock::time_point asked) {
  std::vector<std::string> lost;
  const std::lock_guard lock(mutex_);
  for (auto& [id, live] : jobs_) {
    // A job claimed after the renewal was asked for may not be in its list yet.
    if (live.released || live.lost || live.claimed > asked || held.contains(id)) {
      continue;
    }
    if (protocol::is_terminal(live.job.state)) {
      continue;
    }
    live.lost = true;
    live.control->request_cancel();
    lost.push_back(id);
  }
  return lost;
}

}  // namespace easel::server
