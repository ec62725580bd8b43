// Tracing a committed Embree scene with bihrt's Ray and Hit: single rays through
// rtcIntersect1/rtcOccluded1, batches through Embree's native packets (rtcIntersect16/8/4 and
// rtcOccluded16/8/4, a valid mask switching off the lanes past the end of the batch).
//
// Embree's u, v weigh the triangle's second and third vertex, as Hit's do, and its t is in
// units of the (unnormalised) direction, as ours is, so results map field for field.
// All functions are thread-safe on a committed scene: each call has its own context.
#pragma once

#include <embree3/rtcore.h>

#include <cstddef>
#include <cstdint>
#include <span>

#include "bihrt/ray.hpp"

namespace bihrt {

/// Nearest hit of the ray in the scene. `time` is Embree's ray time in [0, 1], which only
/// motion-blurred geometry reads.
Hit embree_intersect(RTCScene scene, const Ray& ray, float time);
/// True if the scene has any hit in (ray.tmin, ray.tmax).
bool embree_occluded(RTCScene scene, const Ray& ray, float time);

/// The rays of one packet run: rays[order[i]] for i < size() (all rays in turn if `order` is
/// empty), ray r at Embree time times[r] (the one `time` if `times` is empty). Results go to
/// the position of the ray in `rays`, so a run over a subset leaves the other results alone.
struct EmbreeRayBatch {
  std::span<const Ray> rays;
  std::span<const std::uint32_t> order = {};
  std::span<const float> times = {};
  float time = 0.0f;

  std::size_t size() const { return order.empty() ? rays.size() : order.size(); }
  std::uint32_t ray_index(std::size_t i) const {
    return order.empty() ? static_cast<std::uint32_t>(i) : order[i];
  }
  float time_of(std::uint32_t ray) const { return times.empty() ? time : times[ray]; }
};

/// The batch in packets of `packet_width` rays (16, 8 or 4; anything else traces ray by ray),
/// into hits[ray index]. `hits` has rays.size() elements.
void embree_intersect(RTCScene scene, int packet_width, const EmbreeRayBatch& batch,
                      std::span<Hit> hits);
/// Likewise for the any-hit query: occluded[ray index] = 1 if blocked, else 0.
void embree_occluded(RTCScene scene, int packet_width, const EmbreeRayBatch& batch,
                     std::span<std::uint8_t> occluded);

}  // namespace bihrt
