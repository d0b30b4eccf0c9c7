#include "job_events.hpp"

#include <cstdio>

namespace easel::server {

FramePtr JobEvents::publish_job_event(const protocol::Job& job) {
  try {
    return hub_.publish(
        job.id, protocol::JobEventData{job.state, job.error, job.alarm, job.nothing_painted});
  } catch (const std::exception& e) {
    // The hub could not reserve sequence numbers in the store: no event goes out (watchers
    // read the state over HTTP), the state change itself stands.
    std::fprintf(stderr, "easel: job %s: state event not sent: %s\n", job.id.c_str(), e.what());
    return nullptr;
  }
}

void JobEvents::publish_state(const protocol::Job& job) {
  const FramePtr frame = publish_job_event(job);
  if (!frame) {
    records_.persist_or_keep(job);
    return;
  }
  records_.mutate(
      job.id, [&](protocol::Job& j) { j.last_seq = frame->seq; }, true);
}

protocol::Job JobEvents::announce_unheld(const protocol::Job& job) {
  const FramePtr frame = publish_job_event(job);
  if (!frame) {
    return job;
  }
  try {
    if (auto now = store_.change_unheld(job.id, [&](protocol::Job& j) {
          if (j.last_seq >= frame->seq) {
            return false;
          }
          j.last_seq = frame->seq;
          return true;
        })) {
      return *now;
    }
  } catch (const std::exception&) {
    // Claimed meanwhile (a resumed job): its holder writes its own events' numbers.
  }
  return job;
}

FramePtr JobEvents::publish_arm(const std::string& id, protocol::ArmEventData arm) {
  auto frame = hub_.publish_arm(id, std::move(arm));
  const std::lock_guard lock(arm_mutex_);
  last_arm_ = frame;
  return frame;
}

nlohmann::json JobEvents::last_arm_state() const {
  FramePtr frame;
  {
    const std::lock_guard lock(arm_mutex_);
    frame = last_arm_;
  }
  return frame ? nlohmann::json::parse(*frame->text) : nlohmann::json();
}

}  // namespace easel::server
