#include "easel/protocol/node.hpp"

namespace easel::protocol {

void to_json(nlohmann::json& j, const Node& node) {
  j = {{"name", node.name},
       {"address", node.address},
       {"arm", node.arm},
       {"heartbeat", node.heartbeat},
       {"self", node.self}};
}

void from_json(const nlohmann::json& j, Node& node) {
  node.name = j.at("name").get<std::string>();
  node.address = j.at("address").get<std::string>();
  node.arm = j.at("arm").get<std::string>();
  node.heartbeat = j.at("heartbeat").get<std::string>();
  node.self = j.at("self").get<bool>();
}

void to_json(nlohmann::json& j, const NodeList& list) {
  j = {{"nodes", list.nodes}};
}

void from_json(const nlohmann::json& j, NodeList& list) {
  list.nodes = j.at("nodes").get<std::vector<Node>>();
}

}  // namespace easel::protocol
