// Small glTF files written by the tests: a builder of one buffer, its accessors, and the JSON
// around them, as .gltf text (data: URI or external .bin) or as .glb bytes.
#pragma once

#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace bihrt::test {

inline std::string base64(const std::string& bytes) {
  static constexpr char kDigits[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = unsigned(std::uint8_t(bytes[i])) << 16 |
                       unsigned(std::uint8_t(bytes[i + 1])) << 8 | std::uint8_t(bytes[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out += kDigits[(v >> s) & 63];
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = unsigned(std::uint8_t(bytes[i])) << 16;
    out += kDigits[(v >> 18) & 63];
    out += kDigits[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const unsigned v = unsigned(std::uint8_t(bytes[i])) << 16 | unsigned(std::uint8_t(bytes[i + 1]))
                                                                    << 8;
    out += kDigits[(v >> 18) & 63];
    out += kDigits[(v >> 12) & 63];
    out += kDigits[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

class GltfFile {
 public:
  GltfFile() {
    json["asset"] = {{"version", "2.0"}};
    json["scenes"] = nlohmann::json::array({{{"nodes", nlohmann::json::array()}}});
    json["scene"] = 0;
    json["nodes"] = nlohmann::json::array();
    json["meshes"] = nlohmann::json::array();
    json["accessors"] = nlohmann::json::array();
    json["bufferViews"] = nlohmann::json::array();
  }

  /// An accessor over new bytes of the buffer holding `values` as `component` (5121 ubyte,
  /// 5123 ushort, 5125 uint, 5126 float), `type` ("SCALAR", "VEC3", ...).
  template <class T>
  int add_accessor(const std::vector<T>& values, int component, const std::string& type,
                   std::size_t components) {
    while (bin.size() % 4 != 0) bin.push_back('\0');
    const std::size_t offset = bin.size();
    bin.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
    json["bufferViews"].push_back(
        {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size() * sizeof(T)}});
    json["accessors"].push_back({{"bufferView", json["bufferViews"].size() - 1},
                                 {"componentType", component},
                                 {"type", type},
                                 {"count", values.size() / components}});
    return int(json["accessors"].size() - 1);
  }
  int floats(const std::vector<float>& values, const std::string& type, std::size_t components) {
    return add_accessor(values, 5126, type, components);
  }

  /// A node (added to the scene's roots when `root`), returning its index.
  int add_node(nlohmann::json node, bool root) {
    json["nodes"].push_back(std::move(node));
    const int index = int(json["nodes"].size() - 1);
    if (root) json["scenes"][0]["nodes"].push_back(index);
    return index;
  }
  int add_mesh(nlohmann::json mesh) {
    json["meshes"].push_back(std::move(mesh));
    return int(json["meshes"].size() - 1);
  }

  /// Adds a sampler and a channel to animation `clip` (created, with `name`, when new).
  void animate(std::size_t clip, int node, const std::string& path, const std::vector<float>& times,
               const std::vector<float>& values, std::size_t components,
               const std::string& interpolation = "LINEAR", const std::string& name = "") {
    if (!json.contains("animations")) json["animations"] = nlohmann::json::array();
    while (json["animations"].size() <= clip)
      json["animations"].push_back(
          {{"channels", nlohmann::json::array()}, {"samplers", nlohmann::json::array()}});
    nlohmann::json& animation = json["animations"][clip];
    if (!name.empty()) animation["name"] = name;
    const int input = floats(times, "SCALAR", 1);
    const char* type = components == 4 ? "VEC4" : components == 3 ? "VEC3" : "SCALAR";
    const int output = floats(values, type, components);
    animation["samplers"].push_back(
        {{"input", input}, {"output", output}, {"interpolation", interpolation}});
    animation["channels"].push_back({{"sampler", animation["samplers"].size() - 1},
                                     {"target", {{"node", node}, {"path", path}}}});
  }

  /// The .gltf text, its buffer embedded as a data: URI (or named `uri`, for an external file).
  std::string gltf(const std::string& uri = "") const {
    nlohmann::json doc = json;
    doc["buffers"] = {
        {{"byteLength", bin.size()},
         {"uri", uri.empty() ? "data:application/octet-stream;base64," + base64(bin) : uri}}};
    return doc.dump();
  }

  /// The .glb bytes: header, JSON chunk, BIN chunk.
  std::string glb() const {
    nlohmann::json doc = json;
    doc["buffers"] = {{{"byteLength", bin.size()}}};
    std::string text = doc.dump();
    while (text.size() % 4 != 0) text.push_back(' ');
    std::string payload = bin;
    while (payload.size() % 4 != 0) payload.push_back('\0');
    std::string out;
    const auto u32 = [&out](std::uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
    out += "glTF";
    u32(2);
    u32(std::uint32_t(12 + 8 + text.size() + 8 + payload.size()));
    u32(std::uint32_t(text.size()));
    u32(0x4E4F534A);
    out += text;
    u32(std::uint32_t(payload.size()));
    u32(0x004E4942);
    out += payload;
    return out;
  }

  nlohmann::json json;
  std::string bin;
};

}  // namespace bihrt::test
