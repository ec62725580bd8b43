// The MD2 and MD3 readers (see bihrt/io/md2.hpp). Field offsets follow id Software's released
// headers (qfiles.h of Quake II, qfiles.h of Quake III Arena).
#include <cmath>
#include <string>
#include <vector>

#include "bihrt/io/md2.hpp"
#include "binary_reader.hpp"
#include "file_bytes.hpp"
#include "subnormals.hpp"

namespace bihrt {

namespace {

using detail::ByteFields;
using detail::error_at_byte;

// z up to y up: a quarter turn about x. Subnormal coordinates become zeros (subnormals.hpp).
Vec3 y_up(float x, float y, float z) {
  return detail::subnormals_to_zero({x, z, -y});
}

std::string bytes_text(std::size_t size) {
  return std::to_string(size) + " bytes";
}

// Bytes an animation of this size holds: positions and normals per keyframe, and the faces.
double animation_bytes(double keyframes, double vertices, double triangles) {
  return keyframes * vertices * 2.0 * sizeof(Vec3) + triangles * sizeof(Face);
}

Result<Animation> finish(std::string_view file, std::vector<Face> faces,
                         std::vector<std::vector<Vec3>> keyframes) {
  auto animation = Animation::create(std::move(faces), std::move(keyframes));
  if (!animation) return error_at(std::string(file), 0, animation.error().message);
  return animation;
}

// MD2: a 68-byte header of int32 fields.
constexpr std::size_t kMd2Header = 68;
constexpr std::size_t kMd2FrameSize = 16, kMd2VertexCount = 24, kMd2TriangleCount = 32,
                      kMd2FrameCount = 40, kMd2TriangleOffset = 52, kMd2FrameOffset = 56;
constexpr std::size_t kMd2TriangleBytes = 12;     // int16 vertex[3], int16 texcoord[3]
constexpr std::size_t kMd2FrameHeaderBytes = 40;  // float scale[3], translate[3], char name[16]

// MD3: a 108-byte header, then surfaces of a 108-byte header each.
constexpr std::size_t kMd3Header = 108;
constexpr std::size_t kMd3FrameCount = 76, kMd3SurfaceCount = 84, kMd3SurfaceOffset = 100;
constexpr std::size_t kMd3SurfaceHeader = 108;
constexpr std::size_t kMd3SurfFrameCount = 72, kMd3SurfVertexCount = 80, kMd3SurfTriangleCount = 84,
                      kMd3SurfTriangleOffset = 88, kMd3SurfVertexOffset = 100, kMd3SurfEnd = 104;
constexpr std::size_t kMd3VertexBytes = 8;  // int16 x, y, z (1/64 unit), int16 packed normal

}  // namespace

Result<Animation> parse_md2(std::span<const char> bytes, std::string_view file,
                            std::uint64_t max_bytes) {
  const ByteFields in(bytes);
  if (in.size() < kMd2Header)
    return error_at_byte(file, 0, bytes_text(in.size()) + ", shorter than the 68-byte MD2 header");
  if (std::string_view(bytes.data(), 4) != "IDP2")
    return error_at_byte(file, 0, "not an MD2 file (it does not start with IDP2)");
  if (in.i32(4) != 8)
    return error_at_byte(file, 4, "MD2 version " + std::to_string(in.i32(4)) + ", expected 8");
  const std::int64_t vertices = in.i32(kMd2VertexCount), triangles = in.i32(kMd2TriangleCount),
                     frames = in.i32(kMd2FrameCount), frame_size = in.i32(kMd2FrameSize);
  if (vertices < 1)
    return error_at_byte(file, kMd2VertexCount, std::to_string(vertices) + " vertices");
  if (triangles < 1)
    return error_at_byte(file, kMd2TriangleCount, std::to_string(triangles) + " triangles");
  if (frames < 1) return error_at_byte(file, kMd2FrameCount, std::to_string(frames) + " frames");
  const std::int64_t min_frame_size = std::int64_t(kMd2FrameHeaderBytes) + 4 * vertices;
  if (frame_size < min_frame_size)
    return error_at_byte(file, kMd2FrameSize,
                         "frame size " + std::to_string(frame_size) + " is too small for " +
                             std::to_string(vertices) + " vertices (" +
                             std::to_string(min_frame_size) + " bytes)");
  const std::int64_t triangle_offset = in.i32(kMd2TriangleOffset);
  if (triangle_offset < 0 ||
      !in.holds(std::uint64_t(triangle_offset), std::uint64_t(triangles), kMd2TriangleBytes))
    return error_at_byte(file, kMd2TriangleCount,
                         std::to_string(triangles) + " triangles at byte " +
                             std::to_string(triangle_offset) + " run past the end of the file (" +
                             bytes_text(in.size()) + ")");
  const std::int64_t frame_offset = in.i32(kMd2FrameOffset);
  if (frame_offset < 0 ||
      !in.holds(std::uint64_t(frame_offset), std::uint64_t(frames), std::uint64_t(frame_size)))
    return error_at_byte(file, kMd2FrameCount,
                         std::to_string(frames) + " frames of " + std::to_string(frame_size) +
                             " bytes at byte " + std::to_string(frame_offset) +
                             " run past the end of the file (" + bytes_text(in.size()) + ")");
  const double needed = animation_bytes(double(frames), double(vertices), double(triangles));
  if (detail::over_memory_limit(needed, max_bytes))
    return error_at_byte(file, kMd2FrameCount,
                         std::to_string(frames) + " frames of " + std::to_string(vertices) +
                             " vertices " + detail::memory_limit_message(needed, max_bytes));

  std::vector<Face> faces(static_cast<std::size_t>(triangles));
  for (std::size_t t = 0; t < faces.size(); ++t) {
    for (std::size_t c = 0; c < 3; ++c) {
      const std::size_t at = std::size_t(triangle_offset) + t * kMd2TriangleBytes + 2 * c;
      const std::uint16_t index = in.u16(at);
      if (index >= vertices)
        return error_at_byte(file, at,
                             "triangle " + std::to_string(t) + ": vertex index " +
                                 std::to_string(index) + " out of range (" +
                                 std::to_string(vertices) + " vertices)");
      faces[t][c] = index;
    }
  }
  std::vector<std::vector<Vec3>> keyframes(static_cast<std::size_t>(frames));
  for (std::size_t f = 0; f < keyframes.size(); ++f) {
    const std::size_t at = std::size_t(frame_offset) + f * std::size_t(frame_size);
    float scale[3], translate[3];
    for (std::size_t c = 0; c < 3; ++c) {
      scale[c] = in.f32(at + 4 * c);
      translate[c] = in.f32(at + 12 + 4 * c);
      if (!std::isfinite(scale[c]) || !std::isfinite(translate[c]))
        return error_at_byte(file, at,
                             "frame " + std::to_string(f) + ": scale or translation not finite");
    }
    std::vector<Vec3>& positions = keyframes[f];
    positions.resize(std::size_t(vertices));
    for (std::size_t v = 0; v < positions.size(); ++v) {
      const std::size_t vertex = at + kMd2FrameHeaderBytes + 4 * v;
      float p[3];
      for (std::size_t c = 0; c < 3; ++c) p[c] = float(in.u8(vertex + c)) * scale[c] + translate[c];
      positions[v] = y_up(p[0], p[1], p[2]);
    }
  }
  return finish(file, std::move(faces), std::move(keyframes));
}

Result<Animation> parse_md3(std::span<const char> bytes, std::string_view file,
                            std::uint64_t max_bytes) {
  const ByteFields in(bytes);
  if (in.size() < kMd3Header)
    return error_at_byte(file, 0, bytes_text(in.size()) + ", shorter than the 108-byte MD3 header");
  if (std::string_view(bytes.data(), 4) != "IDP3")
    return error_at_byte(file, 0, "not an MD3 file (it does not start with IDP3)");
  if (in.i32(4) != 15)
    return error_at_byte(file, 4, "MD3 version " + std::to_string(in.i32(4)) + ", expected 15");
  const std::int64_t frames = in.i32(kMd3FrameCount), surfaces = in.i32(kMd3SurfaceCount);
  if (frames < 1) return error_at_byte(file, kMd3FrameCount, std::to_string(frames) + " frames");
  if (surfaces < 1)
    return error_at_byte(file, kMd3SurfaceCount, std::to_string(surfaces) + " surfaces");

  // First pass: every surface's header checked against the file and the totals against the
  // limit, before anything is allocated.
  struct Surface {
    std::size_t start, vertices, triangles, triangle_offset, vertex_offset;
  };
  std::vector<Surface> found;
  std::int64_t start = in.i32(kMd3SurfaceOffset);
  double total_vertices = 0, total_triangles = 0;
  for (std::int64_t s = 0; s < surfaces; ++s) {
    const std::string name = "surface " + std::to_string(s);
    if (start < 0 || !in.holds(std::uint64_t(start), 1, kMd3SurfaceHeader))
      return error_at_byte(file, s == 0 ? kMd3SurfaceOffset : found.back().start + kMd3SurfEnd,
                           name + " at byte " + std::to_string(start) +
                               " runs past the end of the file (" + bytes_text(in.size()) + ")");
    const std::size_t at = std::size_t(start);
    if (std::string_view(bytes.data() + at, 4) != "IDP3")
      return error_at_byte(file, at, name + " does not start with IDP3");
    if (in.i32(at + kMd3SurfFrameCount) != frames)
      return error_at_byte(file, at + kMd3SurfFrameCount,
                           name + " has " + std::to_string(in.i32(at + kMd3SurfFrameCount)) +
                               " frames, the model " + std::to_string(frames));
    const std::int64_t vertices = in.i32(at + kMd3SurfVertexCount),
                       triangles = in.i32(at + kMd3SurfTriangleCount),
                       triangle_offset = in.i32(at + kMd3SurfTriangleOffset),
                       vertex_offset = in.i32(at + kMd3SurfVertexOffset),
                       end = in.i32(at + kMd3SurfEnd);
    if (vertices < 1 || triangles < 1)
      return error_at_byte(file, at + kMd3SurfVertexCount,
                           name + " has " + std::to_string(vertices) + " vertices and " +
                               std::to_string(triangles) + " triangles");
    if (triangle_offset < 0 ||
        !in.holds(at + std::uint64_t(triangle_offset), std::uint64_t(triangles), 12))
      return error_at_byte(
          file, at + kMd3SurfTriangleCount,
          name + ": " + std::to_string(triangles) + " triangles run past the end of the file");
    if (vertex_offset < 0 ||
        !in.holds(at + std::uint64_t(vertex_offset),
                  std::uint64_t(vertices) * std::uint64_t(frames), kMd3VertexBytes))
      return error_at_byte(file, at + kMd3SurfVertexCount,
                           name + ": " + std::to_string(frames) + " frames of " +
                               std::to_string(vertices) + " vertices run past the end of the file");
    if (end < std::int64_t(kMd3SurfaceHeader))
      return error_at_byte(file, at + kMd3SurfEnd,
                           name + ": end offset " + std::to_string(end) + " is inside its header");
    found.push_back({at, std::size_t(vertices), std::size_t(triangles),
                     at + std::size_t(triangle_offset), at + std::size_t(vertex_offset)});
    total_vertices += double(vertices);
    total_triangles += double(triangles);
    start += end;
  }
  const double needed = animation_bytes(double(frames), total_vertices, total_triangles);
  if (detail::over_memory_limit(needed, max_bytes) || total_vertices > double(UINT32_MAX))
    return error_at_byte(file, kMd3FrameCount,
                         std::to_string(frames) + " frames of " +
                             std::to_string(std::uint64_t(total_vertices)) + " vertices " +
                             detail::memory_limit_message(needed, max_bytes));

  std::vector<Face> faces;
  faces.reserve(std::size_t(total_triangles));
  std::vector<std::vector<Vec3>> keyframes(static_cast<std::size_t>(frames));
  for (auto& positions : keyframes) positions.reserve(std::size_t(total_vertices));
  std::uint32_t first_vertex = 0;
  for (std::size_t s = 0; s < found.size(); ++s) {
    const Surface& surface = found[s];
    for (std::size_t t = 0; t < surface.triangles; ++t) {
      Face face;
      for (std::size_t c = 0; c < 3; ++c) {
        const std::size_t at = surface.triangle_offset + 12 * t + 4 * c;
        const std::int32_t index = in.i32(at);
        if (index < 0 || std::size_t(index) >= surface.vertices)
          return error_at_byte(file, at,
                               "surface " + std::to_string(s) + " triangle " + std::to_string(t) +
                                   ": vertex index " + std::to_string(index) + " out of range (" +
                                   std::to_string(surface.vertices) + " vertices)");
        face[c] = first_vertex + std::uint32_t(index);
      }
      faces.push_back(face);
    }
    for (std::size_t f = 0; f < keyframes.size(); ++f) {
      for (std::size_t v = 0; v < surface.vertices; ++v) {
        const std::size_t at = surface.vertex_offset + (f * surface.vertices + v) * kMd3VertexBytes;
        constexpr float kUnit = 1.0f / 64.0f;
        keyframes[f].push_back(y_up(float(in.i16(at)) * kUnit, float(in.i16(at + 2)) * kUnit,
                                    float(in.i16(at + 4)) * kUnit));
      }
    }
    first_vertex += std::uint32_t(surface.vertices);
  }
  return finish(file, std::move(faces), std::move(keyframes));
}

Result<Animation> read_quake_model(const std::filesystem::path& path, std::uint64_t max_bytes) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && detail::over_memory_limit(double(size), max_bytes))
    return error_at(path.string(), 0,
                    "the file " + detail::memory_limit_message(double(size), max_bytes));
  auto bytes = detail::read_file_bytes(path);
  if (!bytes) return bytes.error();
  const std::string name = path.string();
  if (bytes->size() >= 4 && std::string_view(bytes->data(), 4) == "IDP3")
    return parse_md3(*bytes, name, max_bytes);
  return parse_md2(*bytes, name, max_bytes);
}

}  // namespace bihrt
