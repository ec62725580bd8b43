#include "bihrt/io/ray_file.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "bihrt/io/atomic_file.hpp"
#include "file_bytes.hpp"

namespace bihrt {

namespace {

// The files are little-endian whatever the machine; these convert one 32-bit word.
std::uint32_t from_little(std::uint32_t word) {
  if constexpr (std::endian::native == std::endian::little) return word;
  return ((word & 0xFFu) << 24) | ((word & 0xFF00u) << 8) | ((word >> 8) & 0xFF00u) | (word >> 24);
}
std::uint32_t to_little(std::uint32_t word) {
  return from_little(word);
}

float load_float(const char* bytes) {
  std::uint32_t word;
  std::memcpy(&word, bytes, 4);
  return std::bit_cast<float>(from_little(word));
}
std::uint32_t load_word(const char* bytes) {
  std::uint32_t word;
  std::memcpy(&word, bytes, 4);
  return from_little(word);
}
void store_word(char* bytes, std::uint32_t word) {
  word = to_little(word);
  std::memcpy(bytes, &word, 4);
}
void store_float(char* bytes, float value) {
  store_word(bytes, std::bit_cast<std::uint32_t>(value));
}

// Subnormal coordinates are read as zeros of their sign ("denormals are zero", as renderers
// run their floating-point units). Found by fuzz/ray_file_fuzzer.cpp, two ways for the trees to
// miss what brute force hit: a subnormal direction component has no float reciprocal (1/d
// overflows), so traversal took the ray as parallel to that axis while the triangle test
// followed its slope into a box; and a subnormal origin offset from a vertex gives the triangle
// test weights that round to zero in float (a hit on the edge) where the traversal's plane
// distances, exact there, ruled the triangle's node out.
float coordinate(const char* bytes) {
  const float value = load_float(bytes);
  return std::fpclassify(value) == FP_SUBNORMAL ? std::copysign(0.0f, value) : value;
}

}  // namespace

Result<std::vector<Ray>> read_ray_file(const std::filesystem::path& path) {
  auto read = detail::read_file_bytes(path);
  if (!read) return read.error();
  return decode_rays(*read, path.string());
}

Result<std::vector<Ray>> decode_rays(std::span<const char> bytes, std::string_view file_name) {
  if (bytes.size() % kRayRecordBytes != 0)
    return error_at(std::string(file_name), 0,
                    "size " + std::to_string(bytes.size()) +
                        " bytes is not a multiple of 32 (8 float32 per ray: ox oy oz dx dy dz "
                        "tmin tmax)");
  std::vector<Ray> rays(bytes.size() / kRayRecordBytes);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const char* r = bytes.data() + i * kRayRecordBytes;
    rays[i].origin = {coordinate(r), coordinate(r + 4), coordinate(r + 8)};
    rays[i].direction = {coordinate(r + 12), coordinate(r + 16), coordinate(r + 20)};
    rays[i].tmin = load_float(r + 24);
    rays[i].tmax = load_float(r + 28);
  }
  return rays;
}

std::vector<char> encode_rays(std::span<const Ray> rays) {
  std::vector<char> bytes(rays.size() * kRayRecordBytes);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    char* r = bytes.data() + i * kRayRecordBytes;
    const float values[8] = {rays[i].origin.x,    rays[i].origin.y,    rays[i].origin.z,
                             rays[i].direction.x, rays[i].direction.y, rays[i].direction.z,
                             rays[i].tmin,        rays[i].tmax};
    for (int v = 0; v < 8; ++v) store_float(r + 4 * v, values[v]);
  }
  return bytes;
}

Result<void> write_hit_file(const std::filesystem::path& path, std::span<const Hit> hits) {
  std::string bytes(hits.size() * kHitRecordBytes, '\0');
  for (std::size_t i = 0; i < hits.size(); ++i) {
    char* h = bytes.data() + i * kHitRecordBytes;
    const bool found = hits[i].found();
    store_float(h, found ? hits[i].t : kInfinity);
    store_word(h + 4, hits[i].prim);
    store_float(h + 8, found ? hits[i].u : 0.0f);
    store_float(h + 12, found ? hits[i].v : 0.0f);
  }
  return write_file_atomically(path, bytes);
}

std::vector<Hit> decode_hits(std::span<const char> bytes) {
  std::vector<Hit> hits(bytes.size() / kHitRecordBytes);
  for (std::size_t i = 0; i < hits.size(); ++i) {
    const char* h = bytes.data() + i * kHitRecordBytes;
    hits[i] = {load_float(h), load_word(h + 4), load_float(h + 8), load_float(h + 12)};
  }
  return hits;
}

}  // namespace bihrt
