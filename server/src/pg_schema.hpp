#pragma once
// The PostgreSQL job store's schema, as numbered migrations applied at start (docs/fleet.md has
// the tables). The table schema_version lists those applied; migration N runs in a transaction
// that holds an advisory transaction lock, so servers starting together against a new database
// apply each migration exactly once, and none sees a half-made schema.

#include <span>

#include "pg_connection.hpp"

namespace easel::server::pg {

struct Migration {
  int version;              ///< 1, 2, …: its place in the list
  const char* description;  ///< stored beside the version, for whoever reads the table
  const char* sql;          ///< one or more statements
};

/// Every migration this program knows, oldest first.
[[nodiscard]] std::span<const Migration> migrations();

/// Applies the migrations of `list` the database lacks and returns its version afterwards.
/// Throws StoreError when the database is at a version newer than `list` knows (written by a
/// newer easel: this one would misread it), QueryError when a migration fails (it is rolled back).
int migrate(Connection& c, std::span<const Migration> list = migrations());

}  // namespace easel::server::pg
