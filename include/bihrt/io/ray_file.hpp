// The binary ray and hit files of `bihrt trace`, so that any program can drive a batch query.
//
// RAYS: little-endian float32 records of 8 values, ox oy oz dx dy dz tmin tmax (32 bytes; the
// direction need not be normalised, t is in units of its length).
// HITS: one 16-byte record per ray, float32 t, uint32 prim, float32 u, float32 v, where u and v
// are the barycentrics of the triangle's second and third vertex; a miss is t = +inf and
// prim = 0xFFFFFFFF (u = v = 0).
#pragma once

#include <filesystem>
#include <span>
#include <string_view>
#include <vector>

#include "bihrt/ray.hpp"
#include "bihrt/result.hpp"

namespace bihrt {

inline constexpr std::size_t kRayRecordBytes = 32;
inline constexpr std::size_t kHitRecordBytes = 16;

/// Reads a RAYS file (as decode_rays). Errors: missing or unreadable file, a size that is not a
/// multiple of 32.
Result<std::vector<Ray>> read_ray_file(const std::filesystem::path& path);

/// Decodes the bytes of a RAYS file held in memory; `file_name` only names them in the error
/// (a size that is not a multiple of 32). Values are taken as they are, NaN included, except
/// that a subnormal origin or direction component is read as a zero of its sign: traversal and
/// the triangle test would round it differently (src/io/ray_file.cpp).
Result<std::vector<Ray>> decode_rays(std::span<const char> bytes, std::string_view file_name);

/// Writes a HITS file atomically (whole or not at all).
Result<void> write_hit_file(const std::filesystem::path& path, std::span<const Hit> hits);

/// The same formats in memory, for tests and for programs that embed bihrt.
std::vector<char> encode_rays(std::span<const Ray> rays);
std::vector<Hit> decode_hits(std::span<const char> bytes);

}  // namespace bihrt
