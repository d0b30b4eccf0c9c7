#pragma once
// The `job` events of state changes: numbered by the hub, their seq written to the job's record
// (JobRecords for a job this node holds, the store's row for one nobody holds). Also the newest
// arm event of any job, for GET /v1/robot.
//
// Lock discipline: arm_mutex_ protects last_arm_ only, and is never held while another lock is
// taken or the hub or the store is called.

#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

#include "easel/protocol/job.hpp"
#include "easel/server/job_store.hpp"
#include "event_hub.hpp"
#include "job_records.hpp"

namespace easel::server {

class JobEvents {
 public:
  JobEvents(EventHub& hub, JobStore& store, JobRecords& records)
      : hub_(hub), store_(store), records_(records) {}

  /// The job's state event; null (and logged) when the hub could not number it.
  FramePtr publish_job_event(const protocol::Job& job);
  /// The state event of a job this node holds, its seq written with the job (the job written
  /// anyway when there is no event).
  void publish_state(const protocol::Job& job);
  /// The job event of a change made in the store to a job nobody holds, and its last_seq.
  protocol::Job announce_unheld(const protocol::Job& job);

  /// An arm event of job `id`, kept as the newest of any job.
  FramePtr publish_arm(const std::string& id, protocol::ArmEventData arm);
  /// The newest arm event as it went out on the stream; null before the first one.
  [[nodiscard]] nlohmann::json last_arm_state() const;
  /// For the events that are not a state change (logs of a job nobody runs).
  [[nodiscard]] EventHub& hub() { return hub_; }

 private:
  EventHub& hub_;
  JobStore& store_;
  JobRecords& records_;
  mutable std::mutex arm_mutex_;
  FramePtr last_arm_;
};

}  // namespace easel::server
