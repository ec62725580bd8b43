// glTF 2.0 (.gltf with its buffers, or one .glb) as a keyframe animation: the default scene
// posed at a clip's key times, every triangle primitive of every mesh node merged into one mesh.
//
// Parsing is tinygltf's (Debian's libtinygltf-dev, compiled into the library without images);
// everything it leaves to the user is checked here: accessors against their buffer views and
// buffers, indices against vertex counts, the node hierarchy (one parent each, no cycles), key
// times (finite, not decreasing), values (finite), and the memory the animation would take
// against LoadOptions::max_bytes before it is allocated. A GLB container's header and chunks
// are checked first, and errors about them name the byte offset.
//
// Posing follows the specification (sec. 3.7 skins, 3.8 morph targets, 3.11 animations):
// node TRS (or matrix) local transforms composed down the hierarchy; channels override a node's
// translation, rotation, scale or morph weights, sampled LINEAR (rotations by slerp), STEP or
// CUBICSPLINE (Hermite with the key interval's tangents; rotations renormalised), held before
// the first key and after the last. A morphed position is the base plus the weighted target
// displacements; a skinned one is sum_i w_i * world(joint_i) * inverseBind_i * p, the mesh
// node's own transform ignored. Normals are recomputed from the posed positions; a subnormal
// posed coordinate is read as a zero (src/io/subnormals.hpp).
//
// Keyframes: by default one per key time of the clip (the sorted union over its channels'
// inputs), so the animation's time T = k is key time k; LoadOptions::keyframes = N samples N
// evenly spaced times from the first key to the last instead. A file without animations is a
// still mesh of one keyframe. Primitives of mode points or lines are left out; strips and fans
// become triangles. Not supported (an error that says so): sparse accessors, quantised
// positions, Draco compression.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/io/load_options.hpp"
#include "bihrt/result.hpp"

namespace bihrt {

struct GltfAnimation {
  Animation animation;
  /// The file's animations by name ("" where one has none), in file order.
  std::vector<std::string> clips;
  /// Index of the clip played, or -1 when the file has no animation.
  int clip = -1;
  /// The clip's time in seconds of each keyframe.
  std::vector<float> keyframe_times;
};

/// Reads a .gltf (with its external buffers, relative to its directory) or a .glb file.
Result<GltfAnimation> read_gltf(const std::filesystem::path& path, const LoadOptions& options = {});

/// Decodes glTF JSON or GLB bytes held in memory; `file_name` names them in errors. Buffers
/// must be embedded (GLB's binary chunk or data: URIs) unless `base_dir` is given, against which
/// external buffer URIs are resolved.
Result<GltfAnimation> parse_gltf(std::span<const char> bytes, std::string_view file_name,
                                 const LoadOptions& options = {},
                                 const std::filesystem::path& base_dir = {});

}  // namespace bihrt
