#include "glb_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace easel::sim::detail {
namespace {

constexpr int kFloat = 5126;
constexpr int kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;

const char* type_name(int components) {
  switch (components) {
    case 1:
      return "SCALAR";
    case 2:
      return "VEC2";
    case 3:
      return "VEC3";
    case 4:
      return "VEC4";
    default:
      throw std::logic_error("glb: unsupported component count " + std::to_string(components));
  }
}

void append_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    out.push_back(static_cast<std::uint8_t>((v >> (8 * i)) & 0xffu));
}

}  // namespace

int GlbBuilder::add_array(const std::string& key, nlohmann::json value) {
  auto& array = json_[key];
  if (array.is_null()) array = nlohmann::json::array();
  array.push_back(std::move(value));
  return static_cast<int>(array.size()) - 1;
}

int GlbBuilder::add_view(const void* data, std::size_t bytes, Target target) {
  // Every view starts 4-byte aligned: floats and uint32 require it.
  while (bin_.size() % 4 != 0)
    bin_.push_back(0);
  const std::size_t offset = bin_.size();
  bin_.resize(offset + bytes);
  if (bytes > 0) std::memcpy(bin_.data() + offset, data, bytes);
  nlohmann::json view = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}};
  if (target == Target::vertices) view["target"] = kArrayBuffer;
  if (target == Target::indices) view["target"] = kElementArrayBuffer;
  return add_array("bufferViews", std::move(view));
}

int GlbBuilder::add_floats(const std::vector<float>& values, int components, Target target) {
  if (values.empty() || values.size() % static_cast<std::size_t>(components) != 0) {
    throw std::logic_error("glb: accessor of " + std::to_string(values.size()) +
                           " floats is not a whole number of " + type_name(components));
  }
  std::vector<float> lo(static_cast<std::size_t>(components), std::numeric_limits<float>::max());
  std::vector<float> hi(static_cast<std::size_t>(components), std::numeric_limits<float>::lowest());
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) throw std::logic_error("glb: non-finite accessor value");
    const std::size_t c = i % static_cast<std::size_t>(components);
    lo[c] = std::min(lo[c], values[i]);
    hi[c] = std::max(hi[c], values[i]);
  }
  const int view = add_view(values.data(), values.size() * sizeof(float), target);
  return add_array("accessors", {{"bufferView", view},
                                 {"componentType", kFloat},
                                 {"count", values.size() / static_cast<std::size_t>(components)},
                                 {"type", type_name(components)},
                                 {"min", lo},
                                 {"max", hi}});
}

int GlbBuilder::add_indices(const std::vector<std::uint32_t>& indices) {
  if (indices.empty()) throw std::logic_error("glb: empty index accessor");
  const auto [lo, hi] = std::minmax_element(indices.begin(), indices.end());
  const int view =
      add_view(indices.data(), indices.size() * sizeof(std::uint32_t), Target::indices);
  return add_array("accessors", {{"bufferView", view},
                                 {"componentType", kUnsignedInt},
                                 {"count", indices.size()},
                                 {"type", "SCALAR"},
                                 {"min", {*lo}},
                                 {"max", {*hi}}});
}

int GlbBuilder::add_image(const std::vector<std::uint8_t>& encoded, const std::string& mime_type) {
  const int view = add_view(encoded.data(), encoded.size(), Target::none);
  return add_array("images", {{"bufferView", view}, {"mimeType", mime_type}});
}

int GlbBuilder::add_mesh(const std::string& name, const TriangleMesh& mesh, int material,
                         const std::vector<Eigen::Vector2f>& uv) {
  std::vector<std::uint32_t> indices;
  indices.reserve(mesh.triangles.size() * 3);
  const auto n = static_cast<int>(mesh.vertices.size());
  for (const auto& t : mesh.triangles) {
    if (t.minCoeff() < 0 || t.maxCoeff() >= n) {
      throw std::invalid_argument("mesh '" + name + "': triangle index outside its " +
                                  std::to_string(n) + " vertices");
    }
    // Triangles with a repeated corner draw nothing; the validator reports them.
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    for (int k = 0; k < 3; ++k)
      indices.push_back(static_cast<std::uint32_t>(t[k]));
  }
  if (indices.empty()) throw std::invalid_argument("mesh '" + name + "': no triangles");
  std::vector<float> positions;
  positions.reserve(mesh.vertices.size() * 3);
  for (const auto& v : mesh.vertices) {
    if (!v.allFinite()) throw std::invalid_argument("mesh '" + name + "': non-finite vertex");
    for (int k = 0; k < 3; ++k)
      positions.push_back(static_cast<float>(v[k]));
  }
  nlohmann::json attributes = {{"POSITION", add_floats(positions, 3, Target::vertices)}};
  if (!uv.empty()) {
    if (uv.size() != mesh.vertices.size()) {
      throw std::logic_error("mesh '" + name + "': one texture coordinate per vertex expected");
    }
    std::vector<float> flat;
    for (const auto& t : uv) {
      flat.push_back(t.x());
      flat.push_back(t.y());
    }
    attributes["TEXCOORD_0"] = add_floats(flat, 2, Target::vertices);
  }
  nlohmann::json primitive = {{"attributes", attributes}, {"indices", add_indices(indices)}};
  if (material >= 0) primitive["material"] = material;
  return add_array("meshes", {{"name", name}, {"primitives", {primitive}}});
}

int GlbBuilder::add_material(nlohmann::json material) {
  return add_array("materials", std::move(material));
}

int GlbBuilder::add_node(nlohmann::json node) {
  return add_array("nodes", std::move(node));
}

std::vector<std::uint8_t> GlbBuilder::finish() {
  while (bin_.size() % 4 != 0)
    bin_.push_back(0);
  if (!bin_.empty()) json_["buffers"] = nlohmann::json::array({{{"byteLength", bin_.size()}}});
  std::string text = json_.dump();
  while (text.size() % 4 != 0)
    text.push_back(' ');

  std::vector<std::uint8_t> out;
  const std::size_t total = 12 + 8 + text.size() + (bin_.empty() ? 0 : 8 + bin_.size());
  if (total > std::numeric_limits<std::uint32_t>::max()) {
    throw std::length_error("glb: " + std::to_string(total) + " bytes exceed the 4 GiB GLB limit");
  }
  out.reserve(total);
  append_u32(out, 0x46546C67u);  // "glTF"
  append_u32(out, 2);
  append_u32(out, static_cast<std::uint32_t>(total));
  append_u32(out, static_cast<std::uint32_t>(text.size()));
  append_u32(out, 0x4E4F534Au);  // "JSON"
  out.insert(out.end(), text.begin(), text.end());
  if (!bin_.empty()) {
    append_u32(out, static_cast<std::uint32_t>(bin_.size()));
    append_u32(out, 0x004E4942u);  // "BIN\0"
    out.insert(out.end(), bin_.begin(), bin_.end());
  }
  return out;
}

void set_trs(nlohmann::json& node, const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d t = pose.translation();
  const Eigen::Quaterniond q(pose.rotation());
  if (t.norm() > 0.0) node["translation"] = {t.x(), t.y(), t.z()};
  if (std::abs(q.w()) < 1.0 - 1e-15) {
    const Eigen::Quaterniond n = q.normalized();
    node["rotation"] = {n.x(), n.y(), n.z(), n.w()};
  }
}

}  // namespace easel::sim::detail
