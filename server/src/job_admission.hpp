#pragma once
// Admission of a job: the checks a submission passes before it is queued (parameters against the
// stages, the arm or node it asks for, the queue's room, the Idempotency-Key), its uploads written
// to the job's folder and its row inserted into the store, the queue.
//
// Lock discipline: mutex_ protects submitting_keys_ and rng_ only; it is never held while the
// store is called or another lock is taken.

#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "easel/protocol/job.hpp"
#include "easel/server/job_store.hpp"
#include "easel/server/options.hpp"
#include "event_hub.hpp"
#include "job_records.hpp"

namespace easel::server {

/// Why `arm` is not a kind of arm a job may ask for (model, sim, ur, grbl), or nullopt.
[[nodiscard]] std::optional<std::string> arm_request_problem(const std::string& arm);
/// Why `name` is not a node name (1-64 printable characters without spaces), or nullopt.
[[nodiscard]] std::optional<std::string> node_name_problem(const std::string& name);

/// Why a submission was refused; `status` is the HTTP status to answer with.
class SubmitError : public std::runtime_error {
 public:
  SubmitError(int status, std::string slug, const std::string& detail)
      : std::runtime_error(detail), status_(status), slug_(std::move(slug)) {}
  /// A refusal of one field: the 422's errors[{field, reason}].
  SubmitError(int status, std::string slug, const std::string& detail, std::string field,
              std::string reason)
      : std::runtime_error(detail),
        status_(status),
        slug_(std::move(slug)),
        field_(std::move(field)),
        reason_(std::move(reason)) {}
  [[nodiscard]] int status() const { return status_; }
  [[nodiscard]] const std::string& slug() const { return slug_; }
  [[nodiscard]] const std::string& field() const { return field_; }
  [[nodiscard]] const std::string& reason() const { return reason_; }

 private:
  int status_;
  std::string slug_;
  std::string field_;
  std::string reason_;
};

struct UploadFile {
  std::string name;  ///< form field: left, right, background_left, background_right, calibration
  std::string filename;  ///< stored as, e.g. left.png
  std::string_view bytes;
};

struct Submission {
  std::vector<UploadFile> files;
  /// The guidance box as parse_box clipped it ("x,y,width,height"); empty when none was given.
  std::string box;
  /// A rerun: the job whose finished stages this one may reuse (pipeline RunOptions::parent).
  std::string parent;
  nlohmann::json params = nlohmann::json::object();
  std::string idempotency_key;
  std::string fingerprint;
  /// The kind of arm the job asks for ("model", "sim", "ur", "grbl") and the server it asks for by
  /// name (ServerOptions::fleet.node); empty: any. Only a node that has them claims the job.
  std::string arm;
  std::string node;
  /// The stereo pair's size, which the stages check (Stage::check_image_size); 0 = not known.
  int width = 0;
  int height = 0;
};

struct SubmitResult {
  protocol::Job job;
  bool replayed = false;  ///< an earlier request with the same Idempotency-Key made this job
};

class JobAdmission {
 public:
  JobAdmission(const ServerOptions& options, JobStore& store, EventHub& hub,
               const JobRecords& records)
      : options_(options),
        store_(store),
        hub_(hub),
        records_(records),
        rng_(std::random_device{}()) {}

  /// The job an earlier request with the same Idempotency-Key made (a different request with the
  /// key is refused with SubmitError 422), or nothing.
  [[nodiscard]] std::optional<SubmitResult> replay(const Submission& submission) const;
  /// Checks the submission, writes its uploads and queues it: the new job's id. Throws
  /// SubmitError (429 queue full, 409 / 422 idempotency conflicts, 422 a bad parameter, arm or
  /// node, 503 shutting down).
  std::string admit(const Submission& submission);

 private:
  /// 422 naming `arm` or `node` when no registered node of the store could run the job.
  void check_fleet_request(const Submission& submission) const;
  /// A new job's id, when the server takes jobs and the queue has room; `key` (if any) marked in
  /// flight.
  [[nodiscard]] std::string reserve_id(const std::string& key);
  /// The uploads written to the job directory, and the job's row (not yet inserted).
  StoredJob submission_row(const std::string& id, const Submission& submission) const;
  std::string new_id();

  const ServerOptions& options_;
  JobStore& store_;
  EventHub& hub_;
  const JobRecords& records_;

  std::mutex mutex_;
  std::set<std::string> submitting_keys_;
  std::mt19937_64 rng_;
};

}  // namespace easel::server
