#include "bihrt/embree/embree_trace.hpp"

#include <algorithm>
#include <cassert>

#include "../simd/ray_fields.hpp"

namespace bihrt {

namespace {

// Embree's packet entry points per width, so that one packet loop serves all three.
template <int N>
struct Packet;
template <>
struct Packet<4> {
  using RayHit = RTCRayHit4;
  using Rays = RTCRay4;
  static void intersect(const int* valid, RTCScene s, RTCIntersectContext* c, RayHit* r) {
    rtcIntersect4(valid, s, c, r);
  }
  static void occluded(const int* valid, RTCScene s, RTCIntersectContext* c, Rays* r) {
    rtcOccluded4(valid, s, c, r);
  }
};
template <>
struct Packet<8> {
  using RayHit = RTCRayHit8;
  using Rays = RTCRay8;
  static void intersect(const int* valid, RTCScene s, RTCIntersectContext* c, RayHit* r) {
    rtcIntersect8(valid, s, c, r);
  }
  static void occluded(const int* valid, RTCScene s, RTCIntersectContext* c, Rays* r) {
    rtcOccluded8(valid, s, c, r);
  }
};
template <>
struct Packet<16> {
  using RayHit = RTCRayHit16;
  using Rays = RTCRay16;
  static void intersect(const int* valid, RTCScene s, RTCIntersectContext* c, RayHit* r) {
    rtcIntersect16(valid, s, c, r);
  }
  static void occluded(const int* valid, RTCScene s, RTCIntersectContext* c, Rays* r) {
    rtcOccluded16(valid, s, c, r);
  }
};

RTCRay to_embree(const Ray& ray, float time) {
  RTCRay r;
  r.org_x = ray.origin.x;
  r.org_y = ray.origin.y;
  r.org_z = ray.origin.z;
  r.tnear = ray.tmin;
  r.dir_x = ray.direction.x;
  r.dir_y = ray.direction.y;
  r.dir_z = ray.direction.z;
  r.time = time;
  r.tfar = ray.tmax;
  r.mask = ~0u;
  r.id = 0;
  r.flags = 0;
  return r;
}

Hit to_hit(unsigned geom_id, float tfar, unsigned prim_id, float u, float v) {
  // Choices of values rather than a branch, which a packet's lanes mispredict.
  const bool found = geom_id != RTC_INVALID_GEOMETRY_ID;
  return Hit{found ? tfar : kInfinity, found ? prim_id : kNoPrim, found ? u : 0.0f,
             found ? v : 0.0f};
}

RTCIntersectContext batch_context() {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  // A batch is a tile of neighbouring rays (the renderer's packets).
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  return context;
}

// Fills a packet with batch rays first .. first + N (or fewer at the end), returns the count.
// The fields go through bihrt's own transposes (ray_fields()), as an Embree user who filled
// packets from an array of rays would write them: lane by lane through scalar stores, a packet
// cost more than Embree's traversal of it (14% of embree-refit's frame on the hand at 800x800).
template <int N, class Rays>
int load_packet(const EmbreeRayBatch& batch, std::size_t first, Rays& rays, int* valid) {
  const int count = static_cast<int>(std::min<std::size_t>(N, batch.size() - first));
  std::uint32_t index[N];
  for (int lane = 0; lane < count; ++lane)
    index[lane] = batch.ray_index(first + static_cast<std::size_t>(lane));
  simd::ray_fields(batch.rays, index, count,
                   {rays.org_x, rays.org_y, rays.org_z, rays.dir_x, rays.dir_y, rays.dir_z,
                    rays.tnear, rays.tfar});
  for (int lane = 0; lane < N; ++lane) {
    rays.time[lane] = batch.time;
    rays.mask[lane] = ~0u;
    rays.id[lane] = static_cast<unsigned>(lane);
    rays.flags[lane] = 0;
    valid[lane] = -1;
  }
  if (!batch.times.empty())
    for (int lane = 0; lane < count; ++lane) rays.time[lane] = batch.times[index[lane]];
  // A lane past the end of the batch gets an empty segment as well as a cleared valid bit, so
  // that no kernel ever reads uninitialised floats.
  for (int lane = count; lane < N; ++lane) {
    rays.org_x[lane] = rays.org_y[lane] = rays.org_z[lane] = 0.0f;
    rays.dir_x[lane] = rays.dir_y[lane] = rays.dir_z[lane] = 1.0f;
    rays.tnear[lane] = 0.0f;
    rays.tfar[lane] = -kInfinity;
    rays.time[lane] = 0.0f;
    valid[lane] = 0;
  }
  return count;
}

template <int N>
void intersect_packets(RTCScene scene, const EmbreeRayBatch& batch, std::span<Hit> hits) {
  RTCIntersectContext context = batch_context();
  for (std::size_t first = 0; first < batch.size(); first += N) {
    typename Packet<N>::RayHit packet;
    alignas(4 * N) int valid[N];
    const int count = load_packet<N>(batch, first, packet.ray, valid);
    for (int lane = 0; lane < N; ++lane) packet.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
    Packet<N>::intersect(valid, scene, &context, &packet);
    Hit lanes[N];
    for (int lane = 0; lane < N; ++lane)
      lanes[lane] = to_hit(packet.hit.geomID[lane], packet.ray.tfar[lane], packet.hit.primID[lane],
                           packet.hit.u[lane], packet.hit.v[lane]);
    if (batch.order.empty()) {
      std::copy_n(lanes, count, hits.begin() + static_cast<std::ptrdiff_t>(first));
      continue;
    }
    for (int lane = 0; lane < count; ++lane)
      hits[batch.ray_index(first + static_cast<std::size_t>(lane))] = lanes[lane];
  }
}

template <int N>
void occluded_packets(RTCScene scene, const EmbreeRayBatch& batch,
                      std::span<std::uint8_t> occluded) {
  RTCIntersectContext context = batch_context();
  for (std::size_t first = 0; first < batch.size(); first += N) {
    typename Packet<N>::Rays packet;
    alignas(4 * N) int valid[N];
    const int count = load_packet<N>(batch, first, packet, valid);
    Packet<N>::occluded(valid, scene, &context, &packet);
    // Embree marks an occluded ray by setting its tfar to -infinity.
    for (int lane = 0; lane < count; ++lane)
      occluded[batch.ray_index(first + static_cast<std::size_t>(lane))] =
          packet.tfar[lane] == -kInfinity ? 1 : 0;
  }
}

}  // namespace

Hit embree_intersect(RTCScene scene, const Ray& ray, float time) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rayhit;
  rayhit.ray = to_embree(ray, time);
  rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rayhit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene, &context, &rayhit);
  return to_hit(rayhit.hit.geomID, rayhit.ray.tfar, rayhit.hit.primID, rayhit.hit.u, rayhit.hit.v);
}

bool embree_occluded(RTCScene scene, const Ray& ray, float time) {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay r = to_embree(ray, time);
  rtcOccluded1(scene, &context, &r);
  return r.tfar == -kInfinity;
}

void embree_intersect(RTCScene scene, int packet_width, const EmbreeRayBatch& batch,
                      std::span<Hit> hits) {
  assert(hits.size() == batch.rays.size());
  switch (packet_width) {
    case 16:
      return intersect_packets<16>(scene, batch, hits);
    case 8:
      return intersect_packets<8>(scene, batch, hits);
    case 4:
      return intersect_packets<4>(scene, batch, hits);
    default:
      for (std::size_t i = 0; i < batch.size(); ++i) {
        const std::uint32_t index = batch.ray_index(i);
        hits[index] = embree_intersect(scene, batch.rays[index], batch.time_of(index));
      }
  }
}

void embree_occluded(RTCScene scene, int packet_width, const EmbreeRayBatch& batch,
                     std::span<std::uint8_t> occluded) {
  assert(occluded.size() == batch.rays.size());
  switch (packet_width) {
    case 16:
      return occluded_packets<16>(scene, batch, occluded);
    case 8:
      return occluded_packets<8>(scene, batch, occluded);
    case 4:
      return occluded_packets<4>(scene, batch, occluded);
    default:
      for (std::size_t i = 0; i < batch.size(); ++i) {
        const std::uint32_t index = batch.ray_index(i);
        occluded[index] = embree_occluded(scene, batch.rays[index], batch.time_of(index)) ? 1 : 0;
      }
  }
}

}  // namespace bihrt
