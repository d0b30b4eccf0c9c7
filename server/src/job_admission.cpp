#include "job_admission.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "clock.hpp"
#include "easel/pipeline/admission.hpp"
#include "easel/pipeline/errors.hpp"
#include "easel/pipeline/job_directory.hpp"
#include "fleet_membership.hpp"
#include "job_folders.hpp"

namespace easel::server {
namespace {

// The same checks run_job makes, done at submission so a bad parameter is a 422, not a failed job.
// The job's parameters resolved as run_job will resolve them, and checked against the stereo
// pair's size, before the job is queued.
void validate_params(const StageFactory& factory, const Submission& submission) {
  auto stages = factory();
  (void)pipeline::configure_stages(stages, submission.params);
  if (submission.width > 0) {
    pipeline::check_image_size(stages, submission.width, submission.height);
  }
}

void check_params(const StageFactory& factory, const Submission& submission) {
  try {
    validate_params(factory, submission);
  } catch (const pipeline::ParamError& e) {
    throw SubmitError(422, "invalid-params", e.what(), "params." + e.field(), e.reason());
  } catch (const pipeline::InputError& e) {
    throw SubmitError(422, "invalid-input", e.input() + ": " + e.reason(), e.input(), e.reason());
  } catch (const std::exception& e) {
    throw SubmitError(422, "invalid-params", std::string("params: ") + e.what(), "params",
                      e.what());
  }
}

}  // namespace

std::optional<std::string> arm_request_problem(const std::string& arm) {
  for (const char* kind : {"model", "sim", "ur", "grbl"}) {
    if (arm == kind) {
      return std::nullopt;
    }
  }
  // Appended rather than "'" + ...: GCC 12 at -O3 warns falsely on that form here
  // (-Wstringop-overflow, GCC PR 105651).
  return std::string("'")
      .append(arm, 0, 64)
      .append("' is not a kind of arm (model, sim, ur or grbl)");
}

std::optional<std::string> node_name_problem(const std::string& name) {
  const bool printable =
      std::all_of(name.begin(), name.end(), [](char c) { return c > ' ' && c < 0x7f; });
  if (!name.empty() && name.size() <= 64 && printable) {
    return std::nullopt;
  }
  return "a node name is 1 to 64 printable characters without spaces";
}

std::optional<SubmitResult> JobAdmission::replay(const Submission& submission) const {
  const std::string& key = submission.idempotency_key;
  if (key.empty()) {
    return std::nullopt;
  }
  auto existing = store_.find_by_idempotency_key(key);
  if (!existing) {
    return std::nullopt;
  }
  if (existing->fingerprint != submission.fingerprint) {
    throw SubmitError(422, "idempotency-key-reused",
                      "Idempotency-Key was already used for a different request", "Idempotency-Key",
                      "already used for a different request");
  }
  auto live = records_.get(existing->job.id);
  return SubmitResult{live ? std::move(*live) : std::move(existing->job), true};
}

std::string JobAdmission::admit(const Submission& submission) {
  check_params(options_.stages, submission);
  check_fleet_request(submission);
  const std::string& key = submission.idempotency_key;
  std::string id = reserve_id(key);
  struct KeyRelease {
    JobAdmission& admission;
    const std::string& key;
    ~KeyRelease() {
      if (key.empty()) {
        return;
      }
      const std::lock_guard lock(admission.mutex_);
      admission.submitting_keys_.erase(key);
    }
  } release{*this, key};
  StoredJob stored = submission_row(id, submission);
  // The "queued" event goes out before the row exists, so no worker of any node can announce
  // "running" first.
  try {
    stored.job.last_seq =
        hub_.publish(id, protocol::JobEventData{stored.job.state, "", "", ""})->seq;
  } catch (const std::exception& e) {
    // The hub could not reserve sequence numbers in the store: watchers read the state over HTTP.
    std::fprintf(stderr, "easel: job %s: state event not sent: %s\n", id.c_str(), e.what());
  }
  store_.insert(stored);
  return id;
}

void JobAdmission::check_fleet_request(const Submission& submission) const {
  if (submission.arm.empty() && submission.node.empty()) {
    return;
  }
  // Registered nodes, stopped ones too: a job may wait for its arm's server to come back.
  const auto nodes = store_.nodes();
  std::string known;
  bool kind_found = submission.arm.empty(), node_found = submission.node.empty(), both = false;
  for (const auto& n : nodes) {
    const bool kind = submission.arm.empty() || arm_kind(n.arm) == submission.arm;
    const bool named = submission.node.empty() || n.name == submission.node;
    kind_found = kind_found || kind;
    node_found = node_found || named;
    both = both || (kind && named);
    known += (known.empty() ? "" : ", ") + n.name + " (" + arm_kind(n.arm) + ")";
  }
  if (both) {
    return;
  }
  const bool blame_node = !node_found || (kind_found && !submission.node.empty());
  const std::string field = blame_node ? "node" : "arm";
  const std::string reason =
      blame_node && !node_found ? "no server of this store is named '" + submission.node + "'"
      : blame_node ? "server '" + submission.node + "' does not paint with " + submission.arm
                   : "no server of this store paints with " + submission.arm;
  throw SubmitError(422, "no-such-arm", reason + " (servers: " + known + ")", field, reason);
}

std::string JobAdmission::reserve_id(const std::string& key) {
  // The store's queue is every node's: read outside the lock (a store round trip).
  const auto waiting = static_cast<std::size_t>(store_.count_waiting());
  if (records_.closed()) {
    throw SubmitError(503, "shutting-down", "the server is shutting down");
  }
  const std::lock_guard lock(mutex_);
  if (waiting >= options_.jobs.queue_capacity) {
    throw SubmitError(
        429, "queue-full",
        "the job queue is full (" + std::to_string(waiting) + " jobs waiting); retry later");
  }
  if (!key.empty() && !submitting_keys_.insert(key).second) {
    throw SubmitError(409, "idempotency-key-in-flight",
                      "a request with this Idempotency-Key is still being processed");
  }
  return new_id();
}

std::string JobAdmission::new_id() {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string id;
  for (int i = 0; i < 2; ++i) {
    auto v = rng_();
    for (int k = 0; k < 16; ++k, v >>= 4) {
      id.push_back(kHex[v & 0xF]);
    }
  }
  return id;
}

StoredJob JobAdmission::submission_row(const std::string& id, const Submission& submission) const {
  StoredJob stored;
  stored.job.id = id;
  stored.job.state = protocol::JobState::queued;
  stored.job.created = stored.job.updated = rfc3339_now();
  stored.idempotency_key = submission.idempotency_key;
  stored.fingerprint = submission.fingerprint;
  const auto uploads = uploads_dir(options_, id);
  std::filesystem::create_directories(uploads);
  for (const auto& f : submission.files) {
    pipeline::write_file_atomic(uploads / f.filename, std::string(f.bytes));
    stored.inputs[f.name] = f.filename;
  }
  stored.inputs["params"] = submission.params;
  if (!submission.box.empty()) {
    stored.inputs["box"] = submission.box;
  }
  if (!submission.parent.empty()) {
    stored.inputs["parent"] = submission.parent;
    stored.job.parent = submission.parent;
  }
  stored.job.requested_arm = submission.arm;
  stored.job.requested_node = submission.node;
  return stored;
}

}  // namespace easel::server
