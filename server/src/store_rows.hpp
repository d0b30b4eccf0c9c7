#pragma once
// What both job store backends share: the columns a StoredJob is read from, the states a starting
// server must look at, and the decoding of a row, so SQLite and PostgreSQL cannot drift apart.

#include <optional>
#include <string>

#include "easel/server/job_store.hpp"

namespace easel::server {

/// In this order: the API view (JSON text), the idempotency key, the fingerprint, the inputs.
inline constexpr const char* kStoredColumns = "doc, idempotency_key, fingerprint, inputs";
/// The stored states of the jobs not finished, as an SQL list.
inline constexpr const char* kUnfinishedStates =
    "('queued', 'running', 'paused', 'awaiting-canvas')";

/// The jobs a node may claim (JobStore::claim), given `expired` (an SQL condition: the holder's
/// lease ran out): waiting in the queue, left running by a holder that released them, or held by
/// a node whose lease expired. Paused jobs nobody holds are held back in the queue.
/// `node` and `arm` are the SQL parameters naming the claiming node and its arm's kind.
inline std::string claimable_condition(const std::string& expired, const std::string& node,
                                       const std::string& arm) {
  return std::string("state IN ") + kUnfinishedStates +
         " AND ((claimed_by IS NULL AND state <> 'paused') OR (claimed_by IS NOT NULL AND " +
         expired + ")) AND (wants_arm IS NULL OR wants_arm = " + arm +
         ") AND (wants_node IS NULL OR wants_node = " + node + ")";
}

/// A job's request as its column holds it: NULL for "any".
inline std::optional<std::string> wanted(const std::string& value) {
  return value.empty() ? std::nullopt : std::optional<std::string>(value);
}

inline StoredJob decode_stored_job(const std::string& doc, std::string idempotency_key,
                                   std::string fingerprint, const std::string& inputs) {
  StoredJob j;
  j.job = nlohmann::json::parse(doc).get<protocol::Job>();
  j.idempotency_key = std::move(idempotency_key);
  j.fingerprint = std::move(fingerprint);
  j.inputs = nlohmann::json::parse(inputs);
  return j;
}

}  // namespace easel::server

namespace easel::server {

/// A request column's text (NULL: none) as a JobRequest.
inline std::optional<JobRequest> stored_request(bool null, const std::string& text) {
  if (null || text.empty()) return std::nullopt;
  return job_request_from_string(text);
}

}  // namespace easel::server
