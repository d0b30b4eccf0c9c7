#pragma once
// Reads back what SessionRecorder writes, for the tests: the GLB's JSON, float accessors, and the
// Khronos validator run on a file.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "easel/testing/test_support.hpp"

namespace easel::sim::test {

struct Glb {
  nlohmann::json json;
  std::vector<std::uint8_t> bin;

  [[nodiscard]] std::vector<float> floats(int accessor) const {
    const auto& a = json["accessors"][static_cast<std::size_t>(accessor)];
    if (a["componentType"] != 5126) throw std::runtime_error("accessor is not float");
    const auto& v = json["bufferViews"][a["bufferView"].get<std::size_t>()];
    const std::string type = a["type"];
    const std::size_t per = type == "SCALAR" ? 1 : type == "VEC2" ? 2 : type == "VEC3" ? 3 : 4;
    std::vector<float> out(a["count"].get<std::size_t>() * per);
    std::memcpy(out.data(), bin.data() + v["byteOffset"].get<std::size_t>(), out.size() * 4);
    return out;
  }
  /// An index accessor (unsigned short or unsigned int) as 32-bit indices.
  [[nodiscard]] std::vector<std::uint32_t> indices(int accessor) const {
    const auto& a = json["accessors"][static_cast<std::size_t>(accessor)];
    const auto& v = json["bufferViews"][a["bufferView"].get<std::size_t>()];
    const std::size_t count = a["count"].get<std::size_t>();
    const std::uint8_t* at = bin.data() + v["byteOffset"].get<std::size_t>();
    std::vector<std::uint32_t> out(count);
    if (a["componentType"] == 5125) {
      std::memcpy(out.data(), at, count * 4);
    } else if (a["componentType"] == 5123) {
      for (std::size_t i = 0; i < count; ++i)
        out[i] = static_cast<std::uint32_t>(at[2 * i] | (at[2 * i + 1] << 8));
    } else {
      throw std::runtime_error("accessor is not an index accessor");
    }
    return out;
  }
  [[nodiscard]] int node_named(const std::string& name) const {
    for (std::size_t i = 0; i < json["nodes"].size(); ++i)
      if (json["nodes"][i].contains("name") && json["nodes"][i].at("name") == name)
        return static_cast<int>(i);
    return -1;
  }
  /// The session animation's channel of `node` and `path` ("translation", "rotation", "scale"), as
  /// {sampler input accessor, output accessor, interpolation}; -1 when there is none.
  struct Channel {
    int input = -1;
    int output = -1;
    std::string interpolation;
  };
  [[nodiscard]] Channel channel(int node, const std::string& path) const {
    const auto& anim = json["animations"][0];
    for (const auto& c : anim["channels"]) {
      if (c["target"]["node"] == node && c["target"]["path"] == path) {
        const auto& s = anim["samplers"][c["sampler"].get<std::size_t>()];
        Channel out{s["input"].get<int>(), s["output"].get<int>(), "LINEAR"};
        if (s.contains("interpolation")) out.interpolation = s["interpolation"].get<std::string>();
        return out;
      }
    }
    return {};
  }
};

inline std::uint32_t read_u32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return static_cast<std::uint32_t>(b.at(at)) | (static_cast<std::uint32_t>(b.at(at + 1)) << 8) |
         (static_cast<std::uint32_t>(b.at(at + 2)) << 16) |
         (static_cast<std::uint32_t>(b.at(at + 3)) << 24);
}

/// The whole file (tests only: files are small).
inline std::vector<std::uint8_t> read_bytes(const std::filesystem::path& file) {
  std::vector<std::uint8_t> out(std::filesystem::file_size(file));
  std::FILE* f = std::fopen(file.c_str(), "rb");
  if (f == nullptr) throw std::runtime_error("cannot open " + file.string());
  const std::size_t got = std::fread(out.data(), 1, out.size(), f);
  std::fclose(f);
  if (got != out.size()) throw std::runtime_error("short read of " + file.string());
  return out;
}

inline std::string read_text(const std::filesystem::path& file) {
  const auto b = read_bytes(file);
  return {b.begin(), b.end()};
}

inline Glb parse_glb(const std::vector<std::uint8_t>& bytes) {
  if (bytes.size() < 20 || read_u32(bytes, 0) != 0x46546C67u) throw std::runtime_error("not GLB");
  if (read_u32(bytes, 8) != bytes.size()) throw std::runtime_error("GLB length field is wrong");
  const std::uint32_t json_len = read_u32(bytes, 12);
  if (read_u32(bytes, 16) != 0x4E4F534Au) throw std::runtime_error("first chunk is not JSON");
  Glb g;
  g.json = nlohmann::json::parse(bytes.begin() + 20, bytes.begin() + 20 + json_len);
  const std::size_t bin_at = 20 + json_len;
  if (bin_at < bytes.size()) {
    const std::uint32_t bin_len = read_u32(bytes, bin_at);
    if (read_u32(bytes, bin_at + 4) != 0x004E4942u) throw std::runtime_error("no BIN chunk");
    g.bin.assign(bytes.begin() + static_cast<std::ptrdiff_t>(bin_at + 8),
                 bytes.begin() + static_cast<std::ptrdiff_t>(bin_at + 8 + bin_len));
  }
  return g;
}

/// Runs tools/gltf-validate on `file`: 0 = no errors, 1 = errors, 77 = validator not installed.
inline int run_gltf_validator(const std::filesystem::path& file,
                              const std::filesystem::path& report) {
  const auto script = easel::testing::source_dir() / "tools" / "gltf-validate" / "validate.sh";
  // Appended piece by piece: GCC 12 reports a false -Wrestrict on a chain of operator+.
  std::string cmd = "'";
  cmd += script.string();
  cmd += "' --strict '";
  cmd += file.string();
  cmd += "' > '";
  cmd += report.string();
  cmd += "' 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace easel::sim::test
