#include "job_manager.hpp"

#include <algorithm>
#include <cstdio>

#include "clock.hpp"
#include "easel/pipeline/admission.hpp"
#include "easel/pipeline/job_directory.hpp"
#include "job_folders.hpp"

namespace easel::server {
namespace {

using protocol::JobState;

// What a cancel, pause or resume does to a job nobody holds; false when it changes nothing.
bool change_waiting_job(protocol::Job& j, JobRequest what) {
  switch (what) {
    case JobRequest::cancel:
      j.error =
          j.node.empty() ? "cancelled before it started" : "cancelled while it waited to resume";
      j.state = JobState::cancelled;
      return true;
    case JobRequest::pause:
      // Held in the queue; a job released by a stopped node (running) waits there too.
      if (j.state == JobState::paused) {
        return false;
      }
      j.state = JobState::paused;
      return true;
    case JobRequest::resume:
      if (j.state != JobState::paused) {
        return false;
      }
      j.state = JobState::queued;
      return true;
  }
  return false;
}

}  // namespace

JobManager::JobManager(const ServerOptions& options, JobStore& store, EventHub& hub,
                       Metrics& metrics)
    : options_(options),
      store_(store),
      records_(options, store, stage_durations_),
      events_(hub, store, records_),
      admission_(options, store, hub, records_),
      fleet_(options, store, records_, events_),
      runner_(options, {store, hub, metrics, stage_durations_, records_, events_, fleet_}) {}

JobManager::~JobManager() {
  stop();
}

void JobManager::start() {
  records_.open();
  fleet_.join();
  runner_.start();
  fleet_.start_heartbeat(
      [this](const std::string& id, JobRequest what) { act_on_request(id, what); });
}

void JobManager::stop() {
  records_.close();
  runner_.stop();
  // The leases are renewed until the last run has reached its boundary and released its job.
  fleet_.stop_heartbeat();
}

std::filesystem::path JobManager::work_dir(const std::string& id) const {
  return server::work_dir(options_, id);
}

std::optional<RerunSource> JobManager::rerun_source(const std::string& id) const {
  const auto job = get(id);
  if (!job) {
    return std::nullopt;
  }
  if (!protocol::is_terminal(job->state)) {
    throw SubmitError(409, "job-not-finished",
                      "job " + id + " is " + protocol::to_string(job->state) +
                          "; a rerun starts from a finished job");
  }
  const auto stored = store_.get(id);
  if (!stored) {
    return std::nullopt;
  }
  RerunSource source;
  const auto uploads = uploads_dir(options_, id);
  std::vector<std::string> fields = {"left", "right", "background_left", "background_right",
                                     "calibration"};
  fields.insert(fields.end(), pipeline::kGuidancePictures.begin(),
                pipeline::kGuidancePictures.end());
  for (const auto& field : fields) {
    if (!stored->inputs.contains(field)) {
      continue;
    }
    const std::string filename = stored->inputs.at(field).get<std::string>();
    try {
      source.files.push_back({field, filename, pipeline::read_file(uploads / filename)});
    } catch (const std::exception&) {
      throw SubmitError(409, "job-gone", "job " + id + "'s uploads are gone (" + filename + ")");
    }
  }
  source.params = stored->inputs.value("params", nlohmann::json::object());
  source.box = stored->inputs.value("box", std::string());
  return source;
}

SubmitResult JobManager::submit(const Submission& submission) {
  if (auto replayed = admission_.replay(submission)) {
    return *replayed;
  }
  const std::string id = admission_.admit(submission);
  runner_.job_queued();
  return {*get(id), false};
}

std::optional<protocol::Job> JobManager::stored_job(const std::string& id) const {
  auto stored = store_.get(id);
  if (!stored) {
    return std::nullopt;
  }
  return std::move(stored->job);
}

std::optional<protocol::Job> JobManager::get(const std::string& id) const {
  if (auto live = records_.get(id)) {
    return live;
  }
  // Not in memory: finished before the most recent ones (retire() persisted it first).
  return stored_job(id);
}

std::vector<protocol::Job> JobManager::list(std::size_t limit,
                                            std::optional<protocol::JobState> state) const {
  // The unfinished jobs' live view (progress, a state not yet written through) wins over the
  // stored one; a finished job's stored view is final, so the store serves the history.
  const std::map<std::string, protocol::Job> unfinished = records_.unsettled();
  std::vector<protocol::Job> out;
  if (limit == 0) {
    return out;
  }
  store_.visit_newest(state, [&](const protocol::Job& stored) {
    const auto live = unfinished.find(stored.id);
    // A stored final state is newer than a copy taken before the job ended; a final state only
    // in memory (its write failed) is newer than the row.
    const bool use_live = live != unfinished.end() && (!protocol::is_terminal(stored.state) ||
                                                       protocol::is_terminal(live->second.state));
    const protocol::Job& job = use_live ? live->second : stored;
    if (!state || job.state == *state) {
      out.push_back(job);
    }
    return out.size() < limit;
  });
  return out;
}

std::map<std::string, long> JobManager::counts_by_state() const {
  std::map<std::string, long> counts;
  for (const auto s :
       {JobState::queued, JobState::running, JobState::paused, JobState::succeeded,
        JobState::failed, JobState::cancelled, JobState::interrupted, JobState::awaiting_canvas}) {
    counts[protocol::to_string(s)] = 0;
  }
  // The store has every node's jobs; a state change is written before anyone hears of it.
  for (const auto& [name, n] : store_.count_by_state()) {
    if (counts.contains(name)) {
      counts[name] = n;
    }
  }
  return counts;
}

nlohmann::json JobManager::last_arm_state() const {
  return events_.last_arm_state();
}

protocol::NodeList JobManager::nodes() const {
  protocol::NodeList list;
  for (auto& n : store_.nodes()) {
    list.nodes.push_back({n.name, n.address, n.arm, n.heartbeat, n.name == node()});
  }
  return list;
}

std::size_t JobManager::queued() const {
  return static_cast<std::size_t>(store_.count_waiting());
}

JobActionOutcome JobManager::cancel(const std::string& id, protocol::Job& job) {
  switch (records_.cancel(id, job)) {
    case HeldAction::finished:
      return JobActionOutcome::already_finished;
    case HeldAction::requested:
      return JobActionOutcome::requested;
    default:
      return act_in_store(id, JobRequest::cancel, job);
  }
}

JobActionOutcome JobManager::pause(const std::string& id, protocol::Job& job) {
  switch (records_.pause(id, job)) {
    case HeldAction::finished:
      return JobActionOutcome::already_finished;
    case HeldAction::requested:
      return JobActionOutcome::requested;
    case HeldAction::done:
      return JobActionOutcome::done;
    default:
      return act_in_store(id, JobRequest::pause, job);
  }
}

JobActionOutcome JobManager::resume(const std::string& id, protocol::Job& job) {
  switch (records_.resume(id, job)) {
    case HeldAction::finished:
      return JobActionOutcome::already_finished;
    case HeldAction::done:
      return JobActionOutcome::done;
    case HeldAction::paused_at_checkpoint:
      break;
    default:
      return act_in_store(id, JobRequest::resume, job);
  }
  bool changed = false;
  job = records_.mutate(
      id,
      [&](protocol::Job& j) {
        if (j.state != JobState::paused) {
          return;
        }
        j.state = JobState::running;
        changed = true;
      },
      true);
  if (changed) {
    events_.publish_state(job);
  }
  job = *get(id);
  return JobActionOutcome::done;
}

void JobManager::act_on_request(const std::string& id, JobRequest what) {
  protocol::Job job;
  switch (what) {
    case JobRequest::cancel:
      (void)cancel(id, job);
      break;
    case JobRequest::pause:
      (void)pause(id, job);
      break;
    case JobRequest::resume:
      (void)resume(id, job);
      break;
  }
}

JobActionOutcome JobManager::act_in_store(const std::string& id, JobRequest what,
                                          protocol::Job& job) {
  // A holder may release the job between the two steps (its run ended): then look again.
  for (int attempt = 0; attempt < 3; ++attempt) {
    try {
      bool finished = false;
      bool changed = false;
      const auto stored = store_.change_unheld(id, [&](protocol::Job& j) {
        finished = protocol::is_terminal(j.state);
        changed = !finished && change_waiting_job(j, what);
        if (changed) {
          j.updated = rfc3339_now();
        }
        return changed;
      });
      if (!stored) {
        return JobActionOutcome::not_found;
      }
      job = *stored;
      if (finished) {
        return JobActionOutcome::already_finished;
      }
      if (changed) {
        job = events_.announce_unheld(job);
      }
      if (changed && what == JobRequest::resume) {
        runner_.job_resumed();
      }
      return JobActionOutcome::done;
    } catch (const JobNotHeld& e) {
      // Another node runs it (or this one, in the moment between its claim and its memory):
      // its holder acts at its next heartbeat.
      if (store_.request(id, e.holder(), what)) {
        job = stored_job(id).value_or(job);
        return JobActionOutcome::requested;
      }
    }
  }
  job = stored_job(id).value_or(job);
  return JobActionOutcome::requested;
}

}  // namespace easel::server
