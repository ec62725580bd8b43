// Rays turned field by field into lanes, for packet kernels that are not bihrt's own: Embree's
// packets (embree_trace.cpp) take their rays as one array per field. Filled lane by lane
// through scalar stores, a packet of 16 cost Embree's backend more than Embree's traversal of
// it; the transposes of bihrt's own packets (GatheredRays) do it in a few dozen instructions.
#pragma once

#include <cstdint>
#include <span>

#include "bihrt/ray.hpp"

namespace bihrt::simd {

/// The fields a Ray's first eight floats hold: origin x, y, z, direction x, y, z, tmin, tmax.
inline constexpr int kRayFields = 8;
/// The most rays one ray_fields() call takes (Embree's widest packet).
inline constexpr int kMaxRayFieldLanes = 16;

/// fields[f][k] = field f of ray rays[index[k]], for k below `count` (at most
/// kMaxRayFieldLanes), on the path active_isa() names.
void ray_fields(std::span<const Ray> rays, const std::uint32_t* index, int count,
                float* const (&fields)[kRayFields]);

}  // namespace bihrt::simd
