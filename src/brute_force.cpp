#include "bihrt/brute_force.hpp"

#include "bihrt/watertight.hpp"

namespace bihrt {

Hit intersect_brute_force(std::span<const Face> faces, std::span<const Vec3> positions,
                          const Ray& ray) {
  const WatertightRay w = make_watertight_ray(ray);
  Hit hit;
  hit.t = ray.tmax;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const Face& f = faces[i];
    TriangleHit th;
    if (intersect_triangle(w, positions[f[0]], positions[f[1]], positions[f[2]], ray.tmin, hit.t,
                           th))
      hit = {th.t, static_cast<std::uint32_t>(i), th.u, th.v};
  }
  if (!hit.found()) hit.t = kInfinity;
  return hit;
}

bool occluded_brute_force(std::span<const Face> faces, std::span<const Vec3> positions,
                          const Ray& ray) {
  const WatertightRay w = make_watertight_ray(ray);
  TriangleHit th;
  for (const Face& f : faces)
    if (intersect_triangle(w, positions[f[0]], positions[f[1]], positions[f[2]], ray.tmin, ray.tmax,
                           th))
      return true;
  return false;
}

BruteForceStrategy::BruteForceStrategy(const Animation& animation)
    : animation_(animation), positions_(animation.vertex_count()) {
  prepare(0.0f);
}

void BruteForceStrategy::prepare(float time) {
  time_ = time;
  animation_.blend_positions(time, positions_);
}

std::span<const Vec3> BruteForceStrategy::positions_for(const Ray& ray,
                                                        std::vector<Vec3>& scratch) const {
  if (!ray.has_own_time() || ray.time == time_) return positions_;
  scratch.resize(animation_.vertex_count());
  animation_.blend_positions(ray.time, scratch);
  return scratch;
}

Hit BruteForceStrategy::intersect(const Ray& ray) const {
  std::vector<Vec3> scratch;
  return intersect_brute_force(animation_.faces(), positions_for(ray, scratch), ray);
}

bool BruteForceStrategy::occluded(const Ray& ray) const {
  std::vector<Vec3> scratch;
  return occluded_brute_force(animation_.faces(), positions_for(ray, scratch), ray);
}

}  // namespace bihrt
