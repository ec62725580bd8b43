// The bodies of PixelLoops (pixel_batches.hpp), included by each instruction set's translation
// unit inside its target region.
#pragma once

#include <algorithm>
#include <cmath>

#include "pixel_batches.hpp"

namespace bihrt::detail {

template <Isa kIsa>
void PixelLoops<kIsa>::block_directions(const PinholeCamera& camera, int x0, int y0,
                                        float (&direction)[3][kBlockPixels]) {
  // A copy, which the stores to `direction` cannot alias: the loop vectorises only so.
  const PinholeCamera local = camera;
  for (int i = 0; i < kBlockPixels; ++i) {
    const Vec3 d = local.direction(x0 + (i & 3), y0 + (i >> 2));
    direction[0][i] = d.x;
    direction[1][i] = d.y;
    direction[2][i] = d.z;
  }
}

template <Isa kIsa>
void PixelLoops<kIsa>::surface_arithmetic(const SurfaceFrame& frame, SurfaceBatch& b,
                                          std::size_t count) {
  // Copies, which the stores to the batch cannot alias: the loop vectorises only so.
  const PinholeCamera camera = *frame.camera;
  const Vec3 eye = camera.spec().eye, key_light = frame.key_light;
  const float offset = frame.offset;
  for (std::size_t i = 0; i < count; ++i) {
    const Vec3 direction = camera.direction(b.px[i], b.py[i]);
    const auto facing_eye = [&](Vec3 n) { return dot(n, direction) > 0.0f ? -n : n; };
    // Normals that cancel out (a fold in the mesh, a degenerate triangle) have no direction:
    // look at the eye instead.
    const auto or_towards_eye = [&](Vec3 n) { return dot(n, n) > 0.5f ? n : -direction; };
    const Vec3 flat =
        facing_eye(or_towards_eye(normalize(cross(lane(b.corner[1], i), lane(b.corner[2], i)))));
    const Vec3 blended = normalize((1.0f - b.u[i] - b.v[i]) * lane(b.normal[0], i) +
                                   b.u[i] * lane(b.normal[1], i) + b.v[i] * lane(b.normal[2], i));
    const Vec3 n = facing_eye(or_towards_eye(blended));
    // Offset along the geometric normal: the smooth one may point into a neighbouring triangle.
    const Vec3 point = eye + b.t[i] * direction + flat * offset;
    const Vec3 light = key_light - point;
    set_lane(b.origin, i, point);
    set_lane(b.smooth, i, n);
    set_lane(b.geometric, i, flat);
    set_lane(b.to_light, i, light);
    b.headlight[i] = std::max(0.0f, -dot(n, direction));
    b.key[i] = std::max(0.0f, dot(n, normalize(light)));
  }
}

template <Isa kIsa>
void PixelLoops<kIsa>::colour_arithmetic(ColourBatch& b, std::size_t count, bool linear_only) {
  for (std::size_t i = 0; i < count; ++i) {
    const Vec3 colour = shade({b.headlight[i], b.key[i], b.visibility[i], b.ambient_occlusion[i]});
    b.linear[0][i] = colour.x, b.linear[1][i] = colour.y, b.linear[2][i] = colour.z;
  }
  if (linear_only) return;
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < count; ++i) b.channel[c][i] = to_channel(b.linear[c][i]);
}

template <Isa kIsa>
void PixelLoops<kIsa>::occlusion_directions(OcclusionBatch& b, std::size_t count) {
  for (std::size_t i = 0; i < count; ++i)
    set_lane(b.direction, i,
             occlusion_direction(lane(b.smooth, i), lane(b.geometric, i), b.pixel[i], b.sample[i]));
}

template <Isa kIsa>
std::uint64_t PixelLoops<kIsa>::checksum_row(const std::uint32_t* prims, std::uint32_t first,
                                             std::size_t count) {
  std::uint64_t sum = 0;
  for (std::size_t i = 0; i < count; ++i) sum += pixel_checksum(first + std::uint32_t(i), prims[i]);
  return sum;
}

}  // namespace bihrt::detail
