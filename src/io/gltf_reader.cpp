// The glTF 2.0 reader (see bihrt/io/gltf.hpp): tinygltf parses, this file checks what tinygltf
// leaves unchecked and poses the scene at each keyframe time.
//
// Inside, a bad input throws a Failure, which parse_gltf() turns into the Error it returns: the
// checks sit deep in accessor and node code, and an exception caught at the one boundary keeps
// each of them to one line. Nothing escapes the library.
#include "tiny_gltf.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <new>
#include <string>
#include <vector>

#include "bihrt/io/gltf.hpp"
#include "binary_reader.hpp"
#include "file_bytes.hpp"
#include "subnormals.hpp"

namespace bihrt {

namespace {

namespace tg = tinygltf;
namespace fs = std::filesystem;

struct Failure {
  std::string what;
};

[[noreturn]] void fail(std::string what) {
  throw Failure{std::move(what)};
}

std::string str(std::size_t n) {
  return std::to_string(n);
}

// ---------------------------------------------------------------------------------------------
// Small double-precision transform algebra. Matrices are column-major, as glTF stores them.

struct D3 {
  double x = 0, y = 0, z = 0;
};
struct Quat {
  double x = 0, y = 0, z = 0, w = 1;
};
struct Mat4 {
  std::array<double, 16> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
};

Mat4 operator*(const Mat4& a, const Mat4& b) {
  Mat4 r;
  for (int c = 0; c < 4; ++c)
    for (int i = 0; i < 4; ++i) {
      double sum = 0;
      for (int k = 0; k < 4; ++k) sum += a.m[std::size_t(k * 4 + i)] * b.m[std::size_t(c * 4 + k)];
      r.m[std::size_t(c * 4 + i)] = sum;
    }
  return r;
}

D3 transform_point(const Mat4& a, const D3& p) {
  const auto& m = a.m;
  return {m[0] * p.x + m[4] * p.y + m[8] * p.z + m[12],
          m[1] * p.x + m[5] * p.y + m[9] * p.z + m[13],
          m[2] * p.x + m[6] * p.y + m[10] * p.z + m[14]};
}

Quat normalized(Quat q) {
  const double len = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (!(len > 0) || !std::isfinite(len)) return {};
  return {q.x / len, q.y / len, q.z / len, q.w / len};
}

// T * R * S (glTF sec. 3.5.3).
Mat4 trs_matrix(const D3& t, Quat q, const D3& s) {
  q = normalized(q);
  const double xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z;
  const double xy = q.x * q.y, xz = q.x * q.z, yz = q.y * q.z;
  const double wx = q.w * q.x, wy = q.w * q.y, wz = q.w * q.z;
  Mat4 r;
  r.m = {(1 - 2 * (yy + zz)) * s.x,
         2 * (xy + wz) * s.x,
         2 * (xz - wy) * s.x,
         0,
         2 * (xy - wz) * s.y,
         (1 - 2 * (xx + zz)) * s.y,
         2 * (yz + wx) * s.y,
         0,
         2 * (xz + wy) * s.z,
         2 * (yz - wx) * s.z,
         (1 - 2 * (xx + yy)) * s.z,
         0,
         t.x,
         t.y,
         t.z,
         1};
  return r;
}

// ---------------------------------------------------------------------------------------------
// Memory the input claims, counted before each allocation.

class Budget {
 public:
  explicit Budget(std::uint64_t limit) : limit_(limit) {}
  void take(double bytes, const std::string& what) {
    used_ += bytes;
    if (detail::over_memory_limit(used_, limit_))
      fail(what + " " + detail::memory_limit_message(used_, limit_));
  }

 private:
  std::uint64_t limit_;
  double used_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Accessors: typed, strided views into buffers (glTF sec. 3.6), checked against them.

enum class Ints { raw, normalized };

class AccessorView {
 public:
  AccessorView(const tg::Model& model, int index, const std::string& where,
               std::initializer_list<int> types, std::initializer_list<int> component_types,
               Ints ints) {
    where_ = where + " (accessor " + std::to_string(index) + ")";
    if (index < 0 || std::size_t(index) >= model.accessors.size())
      fail(where + ": accessor " + std::to_string(index) + " does not exist (" +
           str(model.accessors.size()) + " accessors)");
    const tg::Accessor& a = model.accessors[std::size_t(index)];
    if (a.sparse.isSparse) fail(where_ + ": sparse accessors are not supported");
    if (std::find(types.begin(), types.end(), a.type) == types.end())
      fail(where_ + ": element type " + std::to_string(a.type) + " is not allowed here");
    if (std::find(component_types.begin(), component_types.end(), a.componentType) ==
        component_types.end())
      fail(where_ + ": component type " + std::to_string(a.componentType) + " is not allowed here");
    if (ints == Ints::normalized && a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT &&
        !a.normalized)
      fail(where_ + ": integer components must be normalized here");
    components_ = std::size_t(tg::GetNumComponentsInType(std::uint32_t(a.type)));
    component_type_ = a.componentType;
    normalized_ = a.normalized && a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT;
    component_size_ = std::size_t(tg::GetComponentSizeInBytes(std::uint32_t(a.componentType)));
    count_ = a.count;
    if (count_ == 0) fail(where_ + ": no elements");
    if (a.bufferView < 0 || std::size_t(a.bufferView) >= model.bufferViews.size())
      fail(where_ + ": buffer view " + std::to_string(a.bufferView) +
           " does not exist (accessors without data, as Draco compression leaves them, are not "
           "supported)");
    const tg::BufferView& view = model.bufferViews[std::size_t(a.bufferView)];
    const std::string view_name = "buffer view " + std::to_string(a.bufferView);
    if (view.buffer < 0 || std::size_t(view.buffer) >= model.buffers.size())
      fail(view_name + ": buffer " + std::to_string(view.buffer) + " does not exist");
    const std::vector<unsigned char>& data = model.buffers[std::size_t(view.buffer)].data;
    if (view.byteLength > data.size() || view.byteOffset > data.size() - view.byteLength)
      fail(view_name + ": bytes " + str(view.byteOffset) + " + " + str(view.byteLength) +
           " run past the end of buffer " + std::to_string(view.buffer) + " (" + str(data.size()) +
           " bytes)");
    const std::size_t element = components_ * component_size_;
    stride_ = view.byteStride != 0 ? view.byteStride : element;
    if (stride_ < element)
      fail(view_name + ": stride " + str(stride_) + " is less than the " + str(element) +
           "-byte elements of accessor " + std::to_string(index));
    // offset + (count - 1) * stride + element <= byteLength, without overflow.
    const std::size_t length = view.byteLength;
    if (a.byteOffset > length || element > length - a.byteOffset ||
        count_ - 1 > (length - a.byteOffset - element) / stride_)
      fail(where_ + ": " + str(count_) + " elements of " + str(element) + " bytes (stride " +
           str(stride_) + ") from byte " + str(a.byteOffset) + " run past the " + str(length) +
           " bytes of " + view_name);
    base_ = data.data() + view.byteOffset + a.byteOffset;
  }

  std::size_t count() const { return count_; }
  std::size_t components() const { return components_; }
  const std::string& where() const { return where_; }

  /// Component c of element i, converted to double (normalised integers to [-1, 1] or [0, 1]).
  double get(std::size_t i, std::size_t c) const {
    const unsigned char* p = base_ + i * stride_ + c * component_size_;
    switch (component_type_) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        const double value = load<float>(p);
        if (!std::isfinite(value)) fail(where_ + ": element " + str(i) + " is not finite");
        return value;
      }
      case TINYGLTF_COMPONENT_TYPE_BYTE:
        return normalized_ ? std::max(load<std::int8_t>(p) / 127.0, -1.0) : load<std::int8_t>(p);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return normalized_ ? load<std::uint8_t>(p) / 255.0 : load<std::uint8_t>(p);
      case TINYGLTF_COMPONENT_TYPE_SHORT:
        return normalized_ ? std::max(load<std::int16_t>(p) / 32767.0, -1.0)
                           : load<std::int16_t>(p);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        return normalized_ ? load<std::uint16_t>(p) / 65535.0 : load<std::uint16_t>(p);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        return load<std::uint32_t>(p);
      default:
        fail(where_ + ": component type " + std::to_string(component_type_) + " is not supported");
    }
  }

  /// Element i as an unsigned integer (indices, joints).
  std::uint32_t get_uint(std::size_t i, std::size_t c) const {
    return static_cast<std::uint32_t>(get(i, c));
  }

 private:
  template <class T>
  static double load(const unsigned char* p) {
    T value;
    std::memcpy(&value, p, sizeof value);
    return static_cast<double>(value);
  }

  std::string where_;
  const unsigned char* base_ = nullptr;
  std::size_t count_ = 0, components_ = 0, component_size_ = 0, stride_ = 0;
  int component_type_ = 0;
  bool normalized_ = false;
};

constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;
constexpr int kUByte = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
constexpr int kUShort = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
constexpr int kUInt = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
constexpr int kByte = TINYGLTF_COMPONENT_TYPE_BYTE;
constexpr int kShort = TINYGLTF_COMPONENT_TYPE_SHORT;

// ---------------------------------------------------------------------------------------------
// What the scene is made of, read once from the accessors.

struct PrimitiveData {
  std::vector<Vec3> positions;
  std::vector<std::vector<Vec3>> targets;  // displacement of each vertex, per morph target
  std::size_t influences = 0;              // joints per vertex: 4 per JOINTS_n set
  std::vector<std::uint32_t> joints;       // influences per vertex
  std::vector<float> weights;
  std::uint32_t joint_limit = 0;  // 1 + the largest joint index
  std::vector<Face> faces;        // into positions
};

struct MeshData {
  std::vector<PrimitiveData> primitives;
  std::size_t target_count = 0;
  std::vector<double> weights;  // default morph weights
  bool read = false;
};

struct SkinData {
  std::vector<std::size_t> joints;
  std::vector<Mat4> inverse_bind;
};

enum class Path { translation, rotation, scale, weights };
enum class Interpolation { linear, step, cubic };

struct Channel {
  std::size_t node = 0;
  Path path = Path::translation;
  Interpolation interpolation = Interpolation::linear;
  std::vector<float> times;
  std::vector<double> values;  // per key: width values (3x that for cubic: in, value, out)
  std::size_t width = 0;
};

struct NodePose {
  D3 translation;
  Quat rotation;
  D3 scale{1, 1, 1};
  bool has_matrix = false;
  Mat4 matrix;
  std::vector<double> weights;
};

struct Instance {
  std::size_t node, mesh;
  int skin;  // -1: none
};

std::vector<double> fixed_vector(const std::vector<double>& values, std::size_t size,
                                 const std::string& where) {
  if (values.size() != size)
    fail(where + ": " + str(values.size()) + " values, expected " + str(size));
  for (double v : values)
    if (!std::isfinite(v)) fail(where + ": a value is not finite");
  return values;
}

class Loader {
 public:
  Loader(const tg::Model& model, const LoadOptions& options)
      : model_(model), options_(options), budget_(options.max_bytes) {}

  GltfAnimation load() {
    // Required extensions that change no geometry (materials, textures) are fine; any other
    // (Draco, mesh quantisation, ...) would be misread.
    for (const std::string& extension : model_.extensionsRequired)
      if (extension.rfind("KHR_materials", 0) != 0 && extension.rfind("KHR_texture", 0) != 0 &&
          extension.rfind("EXT_texture", 0) != 0)
        fail("requires extension " + extension + ", which this reader does not support");
    check_hierarchy();
    read_nodes();
    pick_clip();
    collect_instances();
    const std::vector<float> times = keyframe_times();

    const double vertex_bytes = double(vertex_count_) * 2.0 * sizeof(Vec3);
    budget_.take(double(times.size()) * vertex_bytes + double(face_count_) * sizeof(Face),
                 str(times.size()) + " keyframes of " + str(vertex_count_) + " vertices");
    std::vector<Face> faces;
    faces.reserve(face_count_);
    std::uint32_t offset = 0;
    for (const Instance& instance : instances_)
      for (const PrimitiveData& primitive : meshes_[instance.mesh].primitives) {
        for (const Face& f : primitive.faces)
          faces.push_back({f[0] + offset, f[1] + offset, f[2] + offset});
        offset += std::uint32_t(primitive.positions.size());
      }
    std::vector<std::vector<Vec3>> keyframes;
    keyframes.reserve(times.size());
    for (float time : times) keyframes.push_back(pose(time));

    auto animation = Animation::create(std::move(faces), std::move(keyframes));
    if (!animation) fail(animation.error().message);
    GltfAnimation result{std::move(animation).value(), {}, clip_, times};
    for (const tg::Animation& a : model_.animations) result.clips.push_back(a.name);
    return result;
  }

 private:
  // Parents, and an order in which every parent comes before its children; a node that is
  // the child of two nodes, or part of a cycle, is an error.
  void check_hierarchy() {
    const std::size_t n = model_.nodes.size();
    parent_.assign(n, -1);
    for (std::size_t i = 0; i < n; ++i)
      for (int child : model_.nodes[i].children) {
        if (child < 0 || std::size_t(child) >= n)
          fail("nodes[" + str(i) + "]: child " + std::to_string(child) + " does not exist (" +
               str(n) + " nodes)");
        if (parent_[std::size_t(child)] != -1)
          fail("nodes[" + str(i) + "]: child " + std::to_string(child) + " already has parent " +
               std::to_string(parent_[std::size_t(child)]));
        parent_[std::size_t(child)] = int(i);
      }
    for (std::size_t i = 0; i < n; ++i)
      if (parent_[i] == -1) order_.push_back(i);
    for (std::size_t k = 0; k < order_.size(); ++k)
      for (int child : model_.nodes[order_[k]].children) order_.push_back(std::size_t(child));
    if (order_.size() != n) {
      std::vector<bool> seen(n);
      for (std::size_t i : order_) seen[i] = true;
      const auto cyclic = std::size_t(std::find(seen.begin(), seen.end(), false) - seen.begin());
      fail("nodes[" + str(cyclic) + "]: its ancestors form a cycle");
    }
  }

  void read_nodes() {
    rest_.resize(model_.nodes.size());
    for (std::size_t i = 0; i < model_.nodes.size(); ++i) {
      const tg::Node& node = model_.nodes[i];
      const std::string where = "nodes[" + str(i) + "]";
      NodePose& pose = rest_[i];
      if (!node.matrix.empty()) {
        const auto m = fixed_vector(node.matrix, 16, where + ".matrix");
        pose.has_matrix = true;
        std::copy(m.begin(), m.end(), pose.matrix.m.begin());
      }
      if (!node.translation.empty()) {
        const auto t = fixed_vector(node.translation, 3, where + ".translation");
        pose.translation = {t[0], t[1], t[2]};
      }
      if (!node.rotation.empty()) {
        const auto r = fixed_vector(node.rotation, 4, where + ".rotation");
        pose.rotation = {r[0], r[1], r[2], r[3]};
      }
      if (!node.scale.empty()) {
        const auto s = fixed_vector(node.scale, 3, where + ".scale");
        pose.scale = {s[0], s[1], s[2]};
      }
      if (node.mesh >= 0 && std::size_t(node.mesh) >= model_.meshes.size())
        fail(where + ": mesh " + std::to_string(node.mesh) + " does not exist (" +
             str(model_.meshes.size()) + " meshes)");
      if (node.skin >= 0 && std::size_t(node.skin) >= model_.skins.size())
        fail(where + ": skin " + std::to_string(node.skin) + " does not exist (" +
             str(model_.skins.size()) + " skins)");
    }
  }

  void pick_clip() {
    const auto& animations = model_.animations;
    if (animations.empty()) {
      if (!options_.clip.empty()) fail("--clip " + options_.clip + ": the file has no animations");
      return;
    }
    clip_ = 0;
    if (!options_.clip.empty()) {
      const auto named =
          std::find_if(animations.begin(), animations.end(),
                       [&](const tg::Animation& a) { return a.name == options_.clip; });
      if (named != animations.end()) {
        clip_ = int(named - animations.begin());
      } else {
        const std::string& text = options_.clip;
        const bool number = text.size() < 9 && std::all_of(text.begin(), text.end(), [](char c) {
                              return c >= '0' && c <= '9';
                            });
        if (!number || std::stoul(text) >= animations.size()) {
          std::string names;
          for (std::size_t i = 0; i < animations.size(); ++i)
            names += (i ? ", " : "") + str(i) +
                     (animations[i].name.empty() ? "" : " " + animations[i].name);
          fail("--clip " + text + ": no such animation (the file has " + names + ")");
        }
        clip_ = int(std::stoul(text));
      }
    }
    const tg::Animation& animation = animations[std::size_t(clip_)];
    const std::string where = "animations[" + std::to_string(clip_) + "]";
    for (std::size_t c = 0; c < animation.channels.size(); ++c)
      read_channel(animation, c, where + ".channels[" + str(c) + "]");
    if (channels_.empty()) fail(where + ": no channels that animate a node");
  }

  void read_channel(const tg::Animation& animation, std::size_t index, const std::string& where) {
    const tg::AnimationChannel& source = animation.channels[index];
    Channel channel;
    if (source.target_node < 0) return;  // sec. 3.11: ignored when undefined
    if (std::size_t(source.target_node) >= model_.nodes.size())
      fail(where + ": node " + std::to_string(source.target_node) + " does not exist");
    channel.node = std::size_t(source.target_node);
    const std::string& path = source.target_path;
    if (path == "translation")
      channel.path = Path::translation;
    else if (path == "rotation")
      channel.path = Path::rotation;
    else if (path == "scale")
      channel.path = Path::scale;
    else if (path == "weights")
      channel.path = Path::weights;
    else
      return;  // paths of extensions
    if (channel.path != Path::weights && rest_[channel.node].has_matrix)
      fail(where + ": animates the " + path + " of node " + str(channel.node) +
           ", which has a matrix");
    if (source.sampler < 0 || std::size_t(source.sampler) >= animation.samplers.size())
      fail(where + ": sampler " + std::to_string(source.sampler) + " does not exist");
    const tg::AnimationSampler& sampler = animation.samplers[std::size_t(source.sampler)];
    const std::string sampler_where = where + " sampler " + std::to_string(source.sampler);
    if (sampler.interpolation == "LINEAR" || sampler.interpolation.empty())
      channel.interpolation = Interpolation::linear;
    else if (sampler.interpolation == "STEP")
      channel.interpolation = Interpolation::step;
    else if (sampler.interpolation == "CUBICSPLINE")
      channel.interpolation = Interpolation::cubic;
    else
      fail(sampler_where + ": interpolation " + sampler.interpolation + " is not supported");

    const AccessorView input(model_, sampler.input, sampler_where + " input",
                             {TINYGLTF_TYPE_SCALAR}, {kFloat}, Ints::raw);
    budget_.take(double(input.count()) * sizeof(float), input.where());
    channel.times.resize(input.count());
    for (std::size_t k = 0; k < input.count(); ++k) {
      channel.times[k] = float(input.get(k, 0));
      if (k > 0 && channel.times[k] < channel.times[k - 1])
        fail(input.where() + ": key time " + str(k) + " is before the one ahead of it");
    }

    const bool rotation = channel.path == Path::rotation;
    std::size_t width = 3;
    if (rotation) width = 4;
    if (channel.path == Path::weights) {
      const tg::Node& node = model_.nodes[channel.node];
      width = node.mesh >= 0 ? mesh(std::size_t(node.mesh)).target_count : 0;
      if (width == 0) fail(where + ": animates the weights of a node without morph targets");
    }
    const AccessorView output =
        channel.path == Path::weights
            ? AccessorView(model_, sampler.output, sampler_where + " output",
                           {TINYGLTF_TYPE_SCALAR}, {kFloat, kByte, kUByte, kShort, kUShort},
                           Ints::normalized)
        : rotation
            ? AccessorView(model_, sampler.output, sampler_where + " output", {TINYGLTF_TYPE_VEC4},
                           {kFloat, kByte, kUByte, kShort, kUShort}, Ints::normalized)
            : AccessorView(model_, sampler.output, sampler_where + " output", {TINYGLTF_TYPE_VEC3},
                           {kFloat}, Ints::raw);
    const std::size_t per_key = (channel.interpolation == Interpolation::cubic ? 3 : 1) *
                                (channel.path == Path::weights ? width : 1);
    if (input.count() > output.count() / per_key || output.count() % per_key != 0 ||
        output.count() / per_key != input.count())
      fail(output.where() + ": " + str(output.count()) + " elements for " + str(input.count()) +
           " key times, expected " + str(input.count()) + " x " + str(per_key));
    budget_.take(double(output.count()) * double(output.components()) * sizeof(double),
                 output.where());
    channel.width = width;
    channel.values.reserve(output.count() * output.components());
    for (std::size_t i = 0; i < output.count(); ++i)
      for (std::size_t c = 0; c < output.components(); ++c)
        channel.values.push_back(output.get(i, c));
    channels_.push_back(std::move(channel));
  }

  const MeshData& mesh(std::size_t index) {
    if (meshes_.size() != model_.meshes.size()) meshes_.resize(model_.meshes.size());
    MeshData& data = meshes_[index];
    if (data.read) return data;
    data.read = true;
    const tg::Mesh& source = model_.meshes[index];
    const std::string where = "meshes[" + str(index) + "]";
    bool first = true;
    for (std::size_t p = 0; p < source.primitives.size(); ++p) {
      const tg::Primitive& primitive = source.primitives[p];
      const std::string at = where + ".primitives[" + str(p) + "]";
      if (first) data.target_count = primitive.targets.size();
      first = false;
      if (primitive.targets.size() != data.target_count)
        fail(at + ": " + str(primitive.targets.size()) + " morph targets, primitive 0 has " +
             str(data.target_count));
      const int mode = primitive.mode < 0 ? TINYGLTF_MODE_TRIANGLES : primitive.mode;
      if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
          mode != TINYGLTF_MODE_TRIANGLE_FAN)
        continue;  // points and lines have no surface to hit
      data.primitives.push_back(read_primitive(primitive, mode, at));
    }
    if (!source.weights.empty())
      data.weights = fixed_vector(source.weights, data.target_count, where + ".weights");
    else
      data.weights.assign(data.target_count, 0.0);
    return data;
  }

  PrimitiveData read_primitive(const tg::Primitive& primitive, int mode, const std::string& at) {
    PrimitiveData data;
    const auto position = primitive.attributes.find("POSITION");
    if (position == primitive.attributes.end()) fail(at + ": no POSITION attribute");
    const AccessorView positions(model_, position->second, at + ".attributes.POSITION",
                                 {TINYGLTF_TYPE_VEC3}, {kFloat}, Ints::raw);
    const std::size_t n = positions.count();
    if (n > std::numeric_limits<std::uint32_t>::max())
      fail(positions.where() + ": " + str(n) + " vertices");
    budget_.take(double(n) * sizeof(Vec3) * double(1 + primitive.targets.size()),
                 positions.where());
    data.positions.resize(n);
    for (std::size_t v = 0; v < n; ++v)
      data.positions[v] =
          Vec3(float(positions.get(v, 0)), float(positions.get(v, 1)), float(positions.get(v, 2)));
    for (std::size_t t = 0; t < primitive.targets.size(); ++t) {
      std::vector<Vec3>& displacement = data.targets.emplace_back(n);
      const auto target = primitive.targets[t].find("POSITION");
      if (target == primitive.targets[t].end()) continue;
      const AccessorView view(model_, target->second, at + ".targets[" + str(t) + "].POSITION",
                              {TINYGLTF_TYPE_VEC3}, {kFloat}, Ints::raw);
      if (view.count() != n)
        fail(view.where() + ": " + str(view.count()) + " elements, POSITION has " + str(n));
      for (std::size_t v = 0; v < n; ++v)
        displacement[v] = Vec3(float(view.get(v, 0)), float(view.get(v, 1)), float(view.get(v, 2)));
    }
    read_skin_attributes(primitive, at, n, data);
    read_faces(primitive, mode, at, n, data);
    return data;
  }

  void read_skin_attributes(const tg::Primitive& primitive, const std::string& at, std::size_t n,
                            PrimitiveData& data) {
    std::size_t sets = 0;
    while (primitive.attributes.count("JOINTS_" + str(sets)) != 0) ++sets;
    if (sets == 0) return;
    data.influences = 4 * sets;
    budget_.take(double(n) * double(data.influences) * 8.0, at + " joints and weights");
    data.joints.resize(n * data.influences);
    data.weights.resize(n * data.influences);
    for (std::size_t s = 0; s < sets; ++s) {
      const std::string joints_name = "JOINTS_" + str(s), weights_name = "WEIGHTS_" + str(s);
      const auto weights = primitive.attributes.find(weights_name);
      if (weights == primitive.attributes.end())
        fail(at + ": " + joints_name + " without " + weights_name);
      const AccessorView joint_view(model_, primitive.attributes.at(joints_name),
                                    at + ".attributes." + joints_name, {TINYGLTF_TYPE_VEC4},
                                    {kUByte, kUShort}, Ints::raw);
      const AccessorView weight_view(model_, weights->second, at + ".attributes." + weights_name,
                                     {TINYGLTF_TYPE_VEC4}, {kFloat, kUByte, kUShort},
                                     Ints::normalized);
      for (const AccessorView* view : {&joint_view, &weight_view})
        if (view->count() != n)
          fail(view->where() + ": " + str(view->count()) + " elements, POSITION has " + str(n));
      for (std::size_t v = 0; v < n; ++v)
        for (std::size_t c = 0; c < 4; ++c) {
          const std::size_t slot = v * data.influences + 4 * s + c;
          data.joints[slot] = joint_view.get_uint(v, c);
          data.weights[slot] = float(weight_view.get(v, c));
          if (data.weights[slot] != 0.0f)
            data.joint_limit = std::max(data.joint_limit, data.joints[slot] + 1);
        }
    }
  }

  void read_faces(const tg::Primitive& primitive, int mode, const std::string& at, std::size_t n,
                  PrimitiveData& data) {
    std::vector<std::uint32_t> corners;
    if (primitive.indices >= 0) {
      const AccessorView indices(model_, primitive.indices, at + ".indices", {TINYGLTF_TYPE_SCALAR},
                                 {kUByte, kUShort, kUInt}, Ints::raw);
      budget_.take(double(indices.count()) * 8.0, indices.where());
      corners.resize(indices.count());
      for (std::size_t i = 0; i < corners.size(); ++i) {
        corners[i] = indices.get_uint(i, 0);
        if (corners[i] >= n)
          fail(indices.where() + ": index " + str(i) + " is " + str(corners[i]) +
               ", out of range (" + str(n) + " vertices)");
      }
    } else {
      budget_.take(double(n) * 8.0, at + " vertices");
      corners.resize(n);
      for (std::size_t i = 0; i < n; ++i) corners[i] = std::uint32_t(i);
    }
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      if (corners.size() % 3 != 0)
        fail(at + ": " + str(corners.size()) + " corners, not a multiple of 3");
      for (std::size_t i = 0; i < corners.size(); i += 3)
        data.faces.push_back({corners[i], corners[i + 1], corners[i + 2]});
    } else {
      if (corners.size() < 3) fail(at + ": " + str(corners.size()) + " corners, fewer than 3");
      for (std::size_t i = 0; i + 2 < corners.size(); ++i) {
        if (mode == TINYGLTF_MODE_TRIANGLE_FAN)
          data.faces.push_back({corners[i + 1], corners[i + 2], corners[0]});
        else if (i % 2 == 0)
          data.faces.push_back({corners[i], corners[i + 1], corners[i + 2]});
        else
          data.faces.push_back({corners[i + 1], corners[i], corners[i + 2]});
      }
    }
  }

  const SkinData& skin(std::size_t index) {
    if (skins_.size() != model_.skins.size()) skins_.resize(model_.skins.size());
    if (skin_read_.size() != model_.skins.size()) skin_read_.resize(model_.skins.size());
    SkinData& data = skins_[index];
    if (skin_read_[index]) return data;
    skin_read_[index] = true;
    const tg::Skin& source = model_.skins[index];
    const std::string where = "skins[" + str(index) + "]";
    if (source.joints.empty()) fail(where + ": no joints");
    for (int joint : source.joints) {
      if (joint < 0 || std::size_t(joint) >= model_.nodes.size())
        fail(where + ": joint node " + std::to_string(joint) + " does not exist");
      data.joints.push_back(std::size_t(joint));
    }
    data.inverse_bind.resize(data.joints.size());
    if (source.inverseBindMatrices >= 0) {
      const AccessorView view(model_, source.inverseBindMatrices, where + ".inverseBindMatrices",
                              {TINYGLTF_TYPE_MAT4}, {kFloat}, Ints::raw);
      if (view.count() < data.joints.size())
        fail(view.where() + ": " + str(view.count()) + " matrices for " + str(data.joints.size()) +
             " joints");
      for (std::size_t j = 0; j < data.joints.size(); ++j)
        for (std::size_t e = 0; e < 16; ++e) data.inverse_bind[j].m[e] = view.get(j, e);
    }
    return data;
  }

  // The mesh nodes of the scene shown, parents before children.
  void collect_instances() {
    std::vector<std::size_t> roots;
    if (!model_.scenes.empty()) {
      const int scene = model_.defaultScene >= 0 ? model_.defaultScene : 0;
      if (std::size_t(scene) >= model_.scenes.size())
        fail("scene " + std::to_string(scene) + " does not exist");
      for (int node : model_.scenes[std::size_t(scene)].nodes) {
        if (node < 0 || std::size_t(node) >= model_.nodes.size())
          fail("scenes[" + std::to_string(scene) + "]: node " + std::to_string(node) +
               " does not exist");
        if (parent_[std::size_t(node)] != -1)
          fail("scenes[" + std::to_string(scene) + "]: node " + std::to_string(node) +
               " is not a root (its parent is node " + std::to_string(parent_[std::size_t(node)]) +
               ")");
        roots.push_back(std::size_t(node));
      }
    } else {
      for (std::size_t i = 0; i < model_.nodes.size(); ++i)
        if (parent_[i] == -1) roots.push_back(i);
    }
    // Depth first, children in their order, as the file lists them: a node's triangles come
    // right after its parent's. Each node has one parent at most, so none is met twice.
    std::vector<bool> listed(model_.nodes.size());
    std::vector<std::size_t> shown, stack;
    for (auto root = roots.rbegin(); root != roots.rend(); ++root) stack.push_back(*root);
    while (!stack.empty()) {
      const std::size_t node = stack.back();
      stack.pop_back();
      if (listed[node]) continue;  // a root listed twice
      listed[node] = true;
      shown.push_back(node);
      const std::vector<int>& children = model_.nodes[node].children;
      for (auto child = children.rbegin(); child != children.rend(); ++child)
        stack.push_back(std::size_t(*child));
    }

    double vertices = 0, faces = 0;
    for (std::size_t node : shown) {
      const tg::Node& source = model_.nodes[node];
      if (source.mesh < 0) continue;
      const MeshData& data = mesh(std::size_t(source.mesh));
      if (!source.weights.empty())
        rest_[node].weights =
            fixed_vector(source.weights, data.target_count, "nodes[" + str(node) + "].weights");
      else
        rest_[node].weights = data.weights;
      if (source.skin >= 0) {
        const SkinData& joints = skin(std::size_t(source.skin));
        for (const PrimitiveData& primitive : data.primitives)
          if (primitive.joint_limit > joints.joints.size())
            fail("nodes[" + str(node) + "]: mesh " + std::to_string(source.mesh) +
                 " refers to joint " + str(primitive.joint_limit - 1) + " of skin " +
                 std::to_string(source.skin) + ", which has " + str(joints.joints.size()));
      }
      instances_.push_back({node, std::size_t(source.mesh), source.skin});
      for (const PrimitiveData& primitive : data.primitives) {
        vertices += double(primitive.positions.size());
        faces += double(primitive.faces.size());
      }
      budget_.take(double(data.primitives.size()) * 64.0, "the instances of mesh nodes");
      if (vertices > double(std::numeric_limits<std::uint32_t>::max()))
        fail("the scene has more than 2^32 vertices");
    }
    vertex_count_ = std::size_t(vertices);
    face_count_ = std::size_t(faces);
    if (face_count_ == 0) fail("the scene has no triangles");
  }

  std::vector<float> keyframe_times() {
    if (channels_.empty()) return {0.0f};
    std::vector<float> keys;
    for (const Channel& channel : channels_)
      keys.insert(keys.end(), channel.times.begin(), channel.times.end());
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    if (options_.keyframes == 0) return keys;
    const double first = keys.front(), last = keys.back();
    budget_.take(double(options_.keyframes) * sizeof(float), "--keyframes");
    std::vector<float> times(options_.keyframes);
    for (std::size_t k = 0; k < times.size(); ++k)
      times[k] = times.size() == 1
                     ? float(first)
                     : float(first + (last - first) * double(k) / double(times.size() - 1));
    return times;
  }

  // The value of a channel at `time`, into out[0 .. width).
  static void sample(const Channel& channel, double time, double* out) {
    const std::size_t keys = channel.times.size(), w = channel.width;
    const bool cubic = channel.interpolation == Interpolation::cubic;
    // Key k's value starts here; a cubic key holds its in-tangent, value and out-tangent.
    const auto value = [&](std::size_t k) { return &channel.values[(cubic ? 3 * k + 1 : k) * w]; };
    const auto after = std::upper_bound(channel.times.begin(), channel.times.end(), float(time));
    if (after == channel.times.begin() || after == channel.times.end()) {
      const double* v = value(after == channel.times.begin() ? 0 : keys - 1);
      std::copy(v, v + w, out);
      return;
    }
    const std::size_t k = std::size_t(after - channel.times.begin()) - 1;
    const double t0 = channel.times[k], t1 = channel.times[k + 1], dt = t1 - t0;
    const double s = dt > 0 ? (time - t0) / dt : 0.0;
    const double* a = value(k);
    const double* b = value(k + 1);
    if (channel.interpolation == Interpolation::step) {
      std::copy(a, a + w, out);
    } else if (cubic) {
      const double* out_tangent = a + w;  // b_k
      const double* in_tangent = b - w;   // a_{k+1}
      const double s2 = s * s, s3 = s2 * s;
      for (std::size_t c = 0; c < w; ++c)
        out[c] = (2 * s3 - 3 * s2 + 1) * a[c] + dt * (s3 - 2 * s2 + s) * out_tangent[c] +
                 (-2 * s3 + 3 * s2) * b[c] + dt * (s3 - s2) * in_tangent[c];
    } else if (channel.path == Path::rotation) {
      // Spherical linear interpolation along the shorter arc (glTF appendix C).
      double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
      const double sign = d < 0 ? -1.0 : 1.0;
      d = std::min(std::abs(d), 1.0);
      const double angle = std::acos(d);
      double wa = 1 - s, wb = s;
      if (angle > 1e-9) {
        wa = std::sin(angle * (1 - s)) / std::sin(angle);
        wb = std::sin(angle * s) / std::sin(angle);
      }
      for (std::size_t c = 0; c < 4; ++c) out[c] = wa * a[c] + sign * wb * b[c];
    } else {
      for (std::size_t c = 0; c < w; ++c) out[c] = (1 - s) * a[c] + s * b[c];
    }
  }

  std::vector<Vec3> pose(float time) {
    std::vector<NodePose> poses = rest_;
    double value[4];
    for (const Channel& channel : channels_) {
      NodePose& pose = poses[channel.node];
      if (channel.path == Path::weights) {
        pose.weights.resize(channel.width);
        sample(channel, time, pose.weights.data());
        continue;
      }
      sample(channel, time, value);
      if (channel.path == Path::translation) pose.translation = {value[0], value[1], value[2]};
      if (channel.path == Path::rotation) pose.rotation = {value[0], value[1], value[2], value[3]};
      if (channel.path == Path::scale) pose.scale = {value[0], value[1], value[2]};
    }
    std::vector<Mat4> world(poses.size());
    for (std::size_t node : order_) {
      const NodePose& pose = poses[node];
      const Mat4 local =
          pose.has_matrix ? pose.matrix : trs_matrix(pose.translation, pose.rotation, pose.scale);
      world[node] = parent_[node] >= 0 ? world[std::size_t(parent_[node])] * local : local;
    }

    std::vector<Vec3> positions(vertex_count_);
    std::size_t out = 0;
    std::vector<Mat4> joints;
    for (const Instance& instance : instances_) {
      const std::vector<double>& weights = poses[instance.node].weights;
      if (instance.skin >= 0) {
        const SkinData& data = skins_[std::size_t(instance.skin)];
        joints.resize(data.joints.size());
        for (std::size_t j = 0; j < joints.size(); ++j)
          joints[j] = world[data.joints[j]] * data.inverse_bind[j];
      }
      for (const PrimitiveData& primitive : meshes_[instance.mesh].primitives) {
        for (std::size_t v = 0; v < primitive.positions.size(); ++v) {
          const Vec3 base = primitive.positions[v];
          D3 p{base.x, base.y, base.z};
          for (std::size_t t = 0; t < primitive.targets.size(); ++t) {
            const Vec3 d = primitive.targets[t][v];
            p.x += weights[t] * d.x;
            p.y += weights[t] * d.y;
            p.z += weights[t] * d.z;
          }
          D3 q;
          if (instance.skin >= 0 && primitive.influences > 0) {
            for (std::size_t i = 0; i < primitive.influences; ++i) {
              const double w = primitive.weights[v * primitive.influences + i];
              if (w == 0) continue;
              const D3 moved =
                  transform_point(joints[primitive.joints[v * primitive.influences + i]], p);
              q.x += w * moved.x;
              q.y += w * moved.y;
              q.z += w * moved.z;
            }
          } else {
            q = transform_point(world[instance.node], p);
          }
          positions[out++] = detail::subnormals_to_zero(Vec3(float(q.x), float(q.y), float(q.z)));
        }
      }
    }
    return positions;
  }

  const tg::Model& model_;
  const LoadOptions& options_;
  Budget budget_;
  std::vector<int> parent_;
  std::vector<std::size_t> order_;
  std::vector<NodePose> rest_;
  std::vector<MeshData> meshes_;
  std::vector<SkinData> skins_;
  std::vector<bool> skin_read_;
  std::vector<Channel> channels_;
  std::vector<Instance> instances_;
  std::size_t vertex_count_ = 0, face_count_ = 0;
  int clip_ = -1;
};

// ---------------------------------------------------------------------------------------------
// The container: GLB's header and chunks (glTF sec. 4.4), checked before tinygltf sees them.

constexpr std::uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr std::uint32_t kChunkJson = 0x4E4F534A, kChunkBin = 0x004E4942;

// The JSON chunk of a GLB file, or an error naming the byte at fault.
std::string_view check_glb(std::span<const char> bytes, std::string_view file) {
  const detail::ByteFields in(bytes);
  const auto at = [&](std::uint64_t offset, const std::string& what) {
    fail(detail::error_at_byte(file, offset, what).message);
  };
  if (in.size() < 20) at(0, str(in.size()) + " bytes, too short for a GLB header and chunk");
  if (in.u32(4) != 2) at(4, "GLB version " + std::to_string(in.u32(4)) + ", expected 2");
  const std::uint64_t length = in.u32(8);
  if (length != in.size())
    at(8, "the header gives a length of " + std::to_string(length) + " bytes, the file has " +
              str(in.size()));
  const std::uint64_t json_length = in.u32(12);
  if (in.u32(16) != kChunkJson) at(16, "the first chunk is not JSON");
  if (json_length == 0 || json_length > length - 20)
    at(12, "JSON chunk of " + std::to_string(json_length) + " bytes, " + str(length - 20) +
               " left in the file");
  const std::uint64_t bin = 20 + json_length;
  if (bin < length) {
    if (length - bin < 8) at(bin, "a chunk header needs 8 bytes, " + str(length - bin) + " left");
    const std::uint64_t bin_length = in.u32(bin);
    if (in.u32(bin + 4) != kChunkBin) at(bin + 4, "the second chunk is not BIN");
    if (bin_length > length - bin - 8)
      at(bin, "BIN chunk of " + std::to_string(bin_length) + " bytes, " + str(length - bin - 8) +
                  " left in the file");
  }
  return {bytes.data() + 20, json_length};
}

// tinygltf turns JSON into its values recursively: nesting deeper than any glTF needs is
// refused first, so that no input can run the stack out.
void check_json_depth(std::string_view json, std::size_t first_byte, std::string_view file) {
  constexpr int kMaxDepth = 64;
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < json.size(); ++i) {
    const char c = json[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxDepth)
        fail(detail::error_at_byte(
                 file, first_byte + i,
                 "JSON nested deeper than " + std::to_string(kMaxDepth) + " levels")
                 .message);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

// tinygltf's file access: external buffers only, each checked against the limit before it is
// read; from memory (no base directory), none at all.
struct FileAccess {
  bool allowed;
  std::uint64_t max_bytes;
};

bool file_exists(const std::string& path, void* user) {
  std::error_code ec;
  return static_cast<FileAccess*>(user)->allowed && fs::is_regular_file(path, ec);
}

std::string expand_path(const std::string& path, void*) {
  return path;
}

bool read_whole_file(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                     void* user) {
  const FileAccess& access = *static_cast<FileAccess*>(user);
  if (!access.allowed) {
    *err += "external file " + path + " is not read when glTF is decoded from memory";
    return false;
  }
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && detail::over_memory_limit(double(size), access.max_bytes)) {
    *err += path + ": " + detail::memory_limit_message(double(size), access.max_bytes);
    return false;
  }
  auto bytes = detail::read_file_bytes(path);
  if (!bytes) {
    *err += bytes.error().message;
    return false;
  }
  out->assign(bytes->begin(), bytes->end());
  return true;
}

bool write_whole_file(std::string* err, const std::string&, const std::vector<unsigned char>&,
                      void*) {
  *err += "bihrt writes no glTF files";
  return false;
}

// Images are not decoded: their bytes are dropped.
bool skip_image(tg::Image*, const int, std::string*, std::string*, int, int, const unsigned char*,
                int, void*) {
  return true;
}

// tinygltf's messages span lines; an Error is one.
std::string one_line(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  return text;
}

}  // namespace

Result<GltfAnimation> parse_gltf(std::span<const char> bytes, std::string_view file_name,
                                 const LoadOptions& options, const fs::path& base_dir) {
  const std::string file(file_name);
  try {
    if (bytes.size() > std::numeric_limits<std::uint32_t>::max())
      fail(file + ": larger than 4 GiB, which tinygltf cannot read");
    const bool binary = bytes.size() >= 4 && detail::ByteFields(bytes).u32(0) == kGlbMagic;
    if (binary)
      check_json_depth(check_glb(bytes, file), 20, file);
    else
      check_json_depth({bytes.data(), bytes.size()}, 0, file);

    FileAccess access{!base_dir.empty(), options.max_bytes};
    tg::TinyGLTF parser;
    parser.SetFsCallbacks(
        {&file_exists, &expand_path, &read_whole_file, &write_whole_file, &access});
    parser.SetImageLoader(&skip_image, nullptr);
    tg::Model model;
    std::string err, warn;
    const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
    const auto size = static_cast<unsigned int>(bytes.size());
    const std::string dir = base_dir.string();
    const bool parsed =
        binary ? parser.LoadBinaryFromMemory(&model, &err, &warn, data, size, dir)
               : parser.LoadASCIIFromString(&model, &err, &warn, bytes.data(), size, dir);
    if (!parsed) fail(file + ": " + one_line(err.empty() ? "not a glTF file" : err));
    return Loader(model, options).load();
  } catch (const Failure& failure) {
    if (failure.what.rfind(file + ":", 0) == 0) return Error{failure.what};
    return error_at(file, 0, failure.what);
  } catch (const std::bad_alloc&) {
    return error_at(file, 0, "out of memory while parsing");
  } catch (const std::exception& e) {
    return error_at(file, 0, one_line(e.what()));
  }
}

Result<GltfAnimation> read_gltf(const fs::path& path, const LoadOptions& options) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && detail::over_memory_limit(double(size), options.max_bytes))
    return error_at(path.string(), 0,
                    "the file " + detail::memory_limit_message(double(size), options.max_bytes));
  auto bytes = detail::read_file_bytes(path);
  if (!bytes) return bytes.error();
  fs::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  return parse_gltf(*bytes, path.string(), options, dir);
}

}  // namespace bihrt
