// Wavefront OBJ keyframes: reading one OBJ per keyframe (the layout of the Utah 3D Animation
// Repository and of mesh-deformation data sets) and writing an Animation back as such a
// sequence.
//
// The reader is a single pass of pointer scanning over one buffer holding the whole file, with
// std::from_chars for every number, so that loading a long keyframe sequence is bound by the
// disk rather than by tokenising (bench/obj_parse_bench.cpp measures it).
//
// What is read: `v` (x y z; a w or vertex colours after them are checked as numbers and
// dropped), `f` polygons in every index form (i, i/j, i//k, i/j/k; negative indices count back
// from the last vertex read so far), fan-triangulated around their first corner. `vt` and `vn`
// are counted so that face references to them are range-checked, but their values are not
// kept. Every other statement (o, g, s, usemtl, mtllib, l, p, comments, keywords this reader does
// not know) is ignored, as are blank lines, CRLF line endings and trailing whitespace; a `\` at
// the end of a line joins it with the next.
//
// Normals: vertex normals are always recomputed from the positions by Animation::create, never
// taken from `vn`. OBJ normals belong to face corners, not vertices, and the keyframes of one
// animation must share one per-vertex normal layout to be blended; recomputing gives every
// keyframe normals consistent with its own positions. Topology comes from the position indices.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/result.hpp"
#include "bihrt/vec3.hpp"

namespace bihrt {

/// One OBJ file: positions and fan-triangulated faces (0-based position indices).
struct ObjMesh {
  std::vector<Vec3> positions;
  std::vector<Face> faces;
  /// The 1-based line of the `f` statement each triangle came from, so that a keyframe whose
  /// faces differ from the first one can be reported at the line that differs.
  std::vector<std::uint32_t> face_lines;
};

/// Parses OBJ text held in memory. `file_name` only names the text in error messages
/// ("FILE:LINE: what"): a bad number, an index of 0 or out of range, a face with fewer than
/// 3 vertices, a vertex with fewer than 3 coordinates, a coordinate that is not finite.
Result<ObjMesh> parse_obj(std::string_view text, std::string_view file_name);

/// Reads the whole file into one buffer and parses it.
Result<ObjMesh> read_obj(const std::filesystem::path& path);

/// The OBJ text of one keyframe: `v` lines with the shortest decimal form that reads back as
/// the same float (std::to_chars), then `f` lines with 1-based indices.
std::string format_obj(const Animation& animation, std::size_t keyframe);

/// Writes DIR/frame_0000.obj, frame_0001.obj, ... (one per keyframe, creating DIR if needed),
/// each through an AtomicFile. On an error the frames this call has already written are
/// removed again, so a failed export leaves neither a partial file nor a partial sequence.
/// Older frame_NNNN.obj files beyond the last keyframe are removed after a successful write,
/// so that loading DIR back gives exactly this animation.
Result<void> write_obj_sequence(const Animation& animation, const std::filesystem::path& dir);

/// The name of keyframe k in a sequence written by write_obj_sequence ("frame_0007.obj").
std::string obj_sequence_file_name(std::size_t keyframe);

}  // namespace bihrt
