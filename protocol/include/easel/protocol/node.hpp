#pragma once
// The servers sharing a job store, as the API shows them (GET /v1/nodes, docs/fleet.md).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace easel::protocol {

struct Node {
  std::string name;       ///< `easel serve --node`, unique among the live nodes
  std::string address;    ///< host:port its API answers on
  std::string arm;        ///< "sim", "ur", "grbl"; empty: the 2D paint model
  std::string heartbeat;  ///< RFC 3339 UTC, the store's clock
  bool self = false;      ///< the server that answered
};

struct NodeList {
  std::vector<Node> nodes;  ///< by name
};

void to_json(nlohmann::json& j, const Node& node);
/// Strict: missing or mistyped fields throw nlohmann::json::exception naming them.
void from_json(const nlohmann::json& j, Node& node);
void to_json(nlohmann::json& j, const NodeList& list);
void from_json(const nlohmann::json& j, NodeList& list);

}  // namespace easel::protocol
