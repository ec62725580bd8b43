// The renderer's arithmetic per pixel over batches of plain floats: the directions of a 4x4
// block's primary rays, the surface points of a batch of hits, their colours, the directions of
// a batch of ambient occlusion rays, the checksum of a row's ids.
//
// Written as loops the compiler vectorises, and compiled once per instruction set (the bodies
// in pixel_batch_loops.hpp, included by pixel_batches_baseline.cpp, and by
// pixel_batches_avx2.cpp and pixel_batches_avx512.cpp under target pragmas), so that the
// portable build runs them as wide as the CPU allows, on the path active_isa() names
// (pixel_batches.cpp dispatches). Every copy computes the same floats: no
// contraction, and square roots and divisions are IEEE's in every width.
#pragma once

#include <cstddef>
#include <cstdint>

#include "bihrt/render/camera.hpp"
#include "bihrt/render/renderer.hpp"
#include "bihrt/render/shading.hpp"
#include "bihrt/simd/isa.hpp"
#include "bihrt/vec3.hpp"

namespace bihrt::detail {

inline constexpr std::size_t kPixelBatch = 32;
inline constexpr int kBlockPixels = 16;

/// One coordinate per array, lane i holding pixel i of the batch.
using BatchVectors = float[3][kPixelBatch];

/// Lane i of `vectors`.
inline Vec3 lane(const BatchVectors& vectors, std::size_t i) {
  return {vectors[0][i], vectors[1][i], vectors[2][i]};
}
inline void set_lane(BatchVectors& vectors, std::size_t i, const Vec3& value) {
  vectors[0][i] = value.x, vectors[1][i] = value.y, vectors[2][i] = value.z;
}

/// A batch of hits' surface points: what Renderer::surface_points gathers hit by hit (in),
/// and what the arithmetic of a surface point gives back (out).
struct SurfaceBatch {
  // In.
  int px[kPixelBatch], py[kPixelBatch];
  float u[kPixelBatch], v[kPixelBatch], t[kPixelBatch];
  BatchVectors corner[3];  ///< c0, c1 - c0, c2 - c0
  BatchVectors normal[3];  ///< the corners' normals
  // Out.
  BatchVectors origin, smooth, geometric, to_light;
  float headlight[kPixelBatch], key[kPixelBatch];
};

/// What every surface point of a frame shares.
struct SurfaceFrame {
  const PinholeCamera* camera = nullptr;
  Vec3 key_light;
  float offset = 0.0f;  ///< along the geometric normal
};

/// A batch of shading terms in (ShadingTerms' fields), its 8-bit colour channels out.
struct ColourBatch {
  float headlight[kPixelBatch], key[kPixelBatch], visibility[kPixelBatch],
      ambient_occlusion[kPixelBatch];
  float linear[3][kPixelBatch];
  std::uint8_t channel[3][kPixelBatch];
};

/// A batch of ambient occlusion rays: each one's surface and sample in, occlusion_direction()
/// out.
struct OcclusionBatch {
  // In.
  BatchVectors smooth, geometric;
  std::uint32_t pixel[kPixelBatch], sample[kPixelBatch];
  // Out.
  BatchVectors direction;
};

/// PinholeCamera::direction() of the 16 pixels [x0, x0 + 4) x [y0, y0 + 4), row by row.
void block_directions(const PinholeCamera& camera, int x0, int y0,
                      float (&direction)[3][kBlockPixels]);
/// The out fields of the first `count` points of `batch`.
void surface_arithmetic(const SurfaceFrame& frame, SurfaceBatch& batch, std::size_t count);
/// shade() of the first `count` terms into `linear`, and, unless `linear_only`, to_rgb8() of
/// those into `channel`.
void colour_arithmetic(ColourBatch& batch, std::size_t count, bool linear_only);

/// The directions of the first `count` rays of `batch`.
void occlusion_directions(OcclusionBatch& batch, std::size_t count);
/// The sum of pixel_checksum(first + i, prims[i]) for i < count: one row of a tile.
std::uint64_t checksum_row(const std::uint32_t* prims, std::uint32_t first, std::size_t count);

/// Each instruction set's copy of the four (a template over the set only to give each copy a
/// name of its own).
template <Isa kIsa>
struct PixelLoops {
  static void block_directions(const PinholeCamera& camera, int x0, int y0,
                               float (&direction)[3][kBlockPixels]);
  static void surface_arithmetic(const SurfaceFrame& frame, SurfaceBatch& batch, std::size_t count);
  static void colour_arithmetic(ColourBatch& batch, std::size_t count, bool linear_only);
  static void occlusion_directions(OcclusionBatch& batch, std::size_t count);
  static std::uint64_t checksum_row(const std::uint32_t* prims, std::uint32_t first,
                                    std::size_t count);
};

}  // namespace bihrt::detail
