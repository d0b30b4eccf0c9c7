#include "fleet_membership.hpp"

#include <cstdio>
#include <set>
#include <vector>

#include "clock.hpp"
#include "easel/pipeline/job_directory.hpp"
#include "job_folders.hpp"

namespace easel::server {

using protocol::JobState;

std::string arm_kind(const std::string& arm) {
  return arm.empty() ? "model" : arm;
}

std::string FleetMembership::own_arm() const {
  return options_.arm ? options_.arm->driver_name() : "";
}

void FleetMembership::join() {
  const auto& fleet = options_.fleet;
  store_.register_node({node(), fleet.home, fleet.address, own_arm(), ""}, fleet.lease);
  recover_own_jobs();
}

void FleetMembership::recover_own_jobs() {
  (void)store_.release_held(node());
  // The jobs this node ran when it stopped (it released them then, or it was killed): they carry
  // its name. Jobs that never ran wait in the queue either way.
  for (auto& stored : store_.unfinished()) {
    const protocol::Job& job = stored.job;
    if (job.node != node()) {
      continue;
    }
    if (!options_.resume_interrupted_jobs) {
      const std::string was = protocol::to_string(job.state);
      bool changed = false;
      try {
        const auto now = store_.change_unheld(job.id, [&](protocol::Job& j) {
          if (protocol::is_terminal(j.state)) {
            return false;
          }
          j.error = "the server stopped while the job was " + was + "; it was not resumed";
          j.state = JobState::interrupted;
          merge_artifacts(j, pipeline::finished_artifacts(work_dir(options_, j.id)));
          j.updated = rfc3339_now();
          changed = true;
          return true;
        });
        if (now && changed) {
          (void)events_.announce_unheld(*now);
        }
      } catch (const JobNotHeld&) {
        // Another node took it meanwhile: it is that node's now.
      }
    } else if (job.state == JobState::paused) {
      events_.hub().publish(job.id, protocol::LogEventData{"info",
                                                           "paused when the server stopped; it "
                                                           "stays paused until resumed"});
    }
  }
}

std::optional<Claim> FleetMembership::claim(std::string& last_error) {
  try {
    auto claim = store_.claim(node(), arm_kind(own_arm()), options_.fleet.lease);
    last_error.clear();
    return claim;
  } catch (const std::exception& e) {
    // The store is unreachable: said once, tried again at the next poll.
    if (e.what() != last_error) {
      std::fprintf(stderr, "easel: cannot claim jobs: %s\n", e.what());
    }
    last_error = e.what();
    return std::nullopt;
  }
}

std::optional<Settlement> FleetMembership::settlement(const Claim& claim, bool ran_before) const {
  std::string why = not_resumable(claim);
  if (claim.request == JobRequest::cancel) {
    return Settlement{JobState::cancelled, "cancelled while its node had it"};
  }
  if (claim.job.job.state == JobState::paused || claim.request == JobRequest::pause) {
    return Settlement{JobState::paused, ""};  // held in the queue again, by nobody
  }
  if (ran_before && !why.empty()) {
    return Settlement{JobState::interrupted, why};
  }
  return std::nullopt;
}

std::string FleetMembership::not_resumable(const Claim& claim) const {
  const protocol::Job& job = claim.job.job;
  if (!options_.resume_interrupted_jobs) {
    return std::string("the server stopped while the job was ") + protocol::to_string(job.state) +
           "; it was not resumed";
  }
  if (claim.taken_from.empty() || job.stage != "paint") {
    return {};
  }
  // The canvas is physical: strokes painted on a real arm are not on another arm's canvas, and a
  // simulated canvas is not a real one.
  std::string theirs;
  for (const auto& n : store_.nodes()) {
    if (n.name == claim.taken_from) {
      theirs = n.arm;
    }
  }
  const std::string mine = own_arm();
  const auto real = [](const std::string& kind) { return !kind.empty() && kind != "sim"; };
  if (!real(theirs) && !real(mine)) {
    return {};
  }
  return "node '" + claim.taken_from +
         "' stopped while the job was painting with a real arm; a canvas is physical, so the job "
         "is not resumed on another arm: rerun it with a new canvas";
}

void FleetMembership::start_heartbeat(RequestHandler on_request) {
  on_request_ = std::move(on_request);
  {
    const std::lock_guard lock(mutex_);
    beating_ = true;
  }
  heartbeat_ = std::thread([this] { heartbeat_loop(); });
}

void FleetMembership::stop_heartbeat() {
  {
    const std::lock_guard lock(mutex_);
    beating_ = false;
  }
  beat_wake_.notify_all();
  if (heartbeat_.joinable()) {
    heartbeat_.join();
  }
}

void FleetMembership::heartbeat_loop() {
  std::string last_error;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      beat_wake_.wait_for(lock, options_.fleet.heartbeat, [this] { return !beating_; });
      if (!beating_) {
        return;
      }
    }
    const auto asked = std::chrono::steady_clock::now();
    try {
      const Renewal renewal = store_.renew(node(), options_.fleet.lease);
      last_error.clear();
      apply_renewal(renewal, asked);
    } catch (const std::exception& e) {
      if (e.what() != last_error) {
        std::fprintf(stderr, "easel: cannot renew leases: %s\n", e.what());
      }
      last_error = e.what();
    }
  }
}

void FleetMembership::apply_renewal(const Renewal& renewal,
                                    std::chrono::steady_clock::time_point asked) {
  const std::set<std::string> held(renewal.held.begin(), renewal.held.end());
  for (const auto& id : records_.lose_unrenewed(held, asked)) {
    std::fprintf(stderr,
                 "easel: job %s: its lease expired and another node took it over; stopping it "
                 "here\n",
                 id.c_str());
  }
  for (const auto& [id, what] : renewal.requests) {
    on_request_(id, what);
  }
}

}  // namespace easel::server
