#pragma once
// A minimal glTF 2.0 binary (GLB) writer: one buffer, one buffer view per accessor, min/max on
// every accessor, nothing the Khronos validator would flag (no extensions, no unused objects as
// long as the caller references what it adds).

#include <Eigen/Geometry>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "easel/sim/mesh.hpp"

namespace easel::sim::detail {

class GlbBuilder {
 public:
  enum class Target { none, vertices, indices };

  /// Float accessor of `components` per element (1 = SCALAR, 2 = VEC2, 3 = VEC3, 4 = VEC4).
  int add_floats(const std::vector<float>& values, int components, Target target);
  int add_indices(const std::vector<std::uint32_t>& indices);
  /// Embeds an encoded image (e.g. PNG) and returns its image index.
  int add_image(const std::vector<std::uint8_t>& encoded, const std::string& mime_type);

  /// A triangle mesh with one primitive; POSITION (+ TEXCOORD_0 when `uv` is given).
  int add_mesh(const std::string& name, const TriangleMesh& mesh, int material,
               const std::vector<Eigen::Vector2f>& uv = {});
  int add_material(nlohmann::json material);
  int add_node(nlohmann::json node);
  nlohmann::json& node(int index) { return json_["nodes"][static_cast<std::size_t>(index)]; }
  nlohmann::json& root() { return json_; }

  /// The GLB container: header, JSON chunk, BIN chunk.
  [[nodiscard]] std::vector<std::uint8_t> finish();

 private:
  int add_view(const void* data, std::size_t bytes, Target target);
  int add_array(const std::string& key, nlohmann::json value);

  nlohmann::json json_ = nlohmann::json::object();
  std::vector<std::uint8_t> bin_;
};

/// glTF node TRS fields of a rigid transform (rotation as x, y, z, w).
void set_trs(nlohmann::json& node, const Eigen::Isometry3d& pose);

}  // namespace easel::sim::detail
