#pragma once
// What both job store backends share: the columns a StoredJob is read from, the states a starting
// server must look at, and the decoding of a row, so SQLite and PostgreSQL cannot drift apart.

#include <string>

#include "easel/server/job_store.hpp"

namespace easel::server {

/// In this order: the API view (JSON text), the idempotency key, the fingerprint, the inputs.
inline constexpr const char* kStoredColumns = "doc, idempotency_key, fingerprint, inputs";
/// The stored states of the jobs not finished, as an SQL list.
inline constexpr const char* kUnfinishedStates =
    "('queued', 'running', 'paused', 'awaiting-canvas')";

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
