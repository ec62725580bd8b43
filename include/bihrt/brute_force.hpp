// The brute-force reference: every ray against every triangle, with the same watertight test
// the trees use. Slow on purpose and obviously right; every other strategy is tested against it.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/ray.hpp"
#include "bihrt/strategy.hpp"

namespace bihrt {

/// Nearest hit of the ray among the triangles `faces` over vertex `positions`. Ties in t go to
/// the lowest triangle index.
Hit intersect_brute_force(std::span<const Face> faces, std::span<const Vec3> positions,
                          const Ray& ray);

/// True if any of the triangles is hit in (tmin, tmax).
bool occluded_brute_force(std::span<const Face> faces, std::span<const Vec3> positions,
                          const Ray& ray);

/// The reference as a Strategy: blends the mesh to T and tests every triangle. A ray carrying
/// its own time is tested against the mesh blended to that time.
class BruteForceStrategy final : public Strategy {
 public:
  explicit BruteForceStrategy(const Animation& animation);

  std::string_view name() const override { return "brute-force"; }
  bool traces_own_time() const override { return true; }
  void prepare(float time) override;
  Hit intersect(const Ray& ray) const override;
  bool occluded(const Ray& ray) const override;

 private:
  std::span<const Vec3> positions_for(const Ray& ray, std::vector<Vec3>& scratch) const;

  const Animation& animation_;
  float time_ = 0.0f;
  std::vector<Vec3> positions_;
};

}  // namespace bihrt
