// What the model fuzz targets check once an input has parsed: every BIH strategy traces the rays to
// the brute-force reference's hit, t and triangle bit for bit (README: "Every strategy returns
// the same nearest hit as the brute-force reference"), through both the one-ray and the batch
// entry points. A disagreement aborts, which libFuzzer reports as a crash with its input.
//
// Held to that only where it is meant to hold: coordinates (vertices, ray origins and
// directions) that are zero or of magnitude 2^-32 to 2^32. Beyond that the triangle test's
// products leave the normal floats (a direction of 1e36 gives t near 1e-38, whose weights and
// distances lose their precision in subnormals) and the trees' slack of a few ulps no longer
// covers the difference; the fuzzer found trees missing a nearer triangle there. Such inputs
// are still traced by every strategy, so a crash or sanitizer report still fails.
//
// Nor where brute force's nearest hit is not on its triangle's box: for a sliver triangle seen
// from far along its length the test's t rounds badly (the fuzzer found t = 21.3 for a ray
// whose line crosses the triangle at t = -11.6, 17 units outside the triangle's box). A tree
// rightly culls such a triangle when the ray misses every box around it, and reaches it, to
// the same answer, whenever the ray segment up to the hit meets the triangle's own box.
#pragma once

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/bih/bih_config.hpp"
#include "bihrt/bih/traversal.hpp"
#include "bihrt/brute_force.hpp"
#include "bihrt/ray.hpp"
#include "bihrt/strategies.hpp"

namespace bihrt::fuzz {

/// Zero, or a magnitude in [2^-32, 2^32].
inline bool comparable(float value) {
  const float magnitude = std::fabs(value);
  return magnitude == 0.0f || (magnitude >= 0x1p-32f && magnitude <= 0x1p32f);
}
inline bool comparable(const Vec3& v) {
  return comparable(v.x) && comparable(v.y) && comparable(v.z);
}
inline bool comparable(const Ray& ray) {
  return comparable(ray.origin) && comparable(ray.direction);
}
inline bool comparable(const Animation& animation) {
  for (std::size_t k = 0; k < animation.keyframe_count(); ++k)
    for (const Vec3& v : animation.keyframe(k))
      if (!comparable(v)) return false;
  return true;
}

inline bool same_hit(const Hit& a, const Hit& b) {
  return a.prim == b.prim && std::bit_cast<std::uint32_t>(a.t) == std::bit_cast<std::uint32_t>(b.t);
}

[[noreturn]] inline void disagree(std::string_view strategy, std::string_view entry,
                                  std::size_t ray, const Hit& got, const Hit& want) {
  std::fprintf(stderr, "%.*s %.*s: ray %zu hit prim %u at t = %a, brute force prim %u at %a\n",
               int(strategy.size()), strategy.data(), int(entry.size()), entry.data(), ray,
               got.prim, double(got.t), want.prim, double(want.t));
  std::abort();
}

/// Every strategy but brute force over one animation, made once (the precomputed ones build a
/// tree per keyframe pair), and the brute-force reference they are held to.
class Agreement {
 public:
  explicit Agreement(const Animation& animation)
      : animation_(animation),
        reference_(animation),
        compare_(comparable(animation)),
        positions_(animation.vertex_count()) {
    // A fuzzer's meshes are small: under the default leaves of up to 16 triangles most would
    // be a leaf or two. The leaf size goes by the triangle count instead, so that inputs
    // build deep trees (bucket splits, partitions, cuts) as well as the default's; and the
    // nodes that split get cuts, as under the defaults.
    const std::uint32_t leaf_sizes[] = {1, 2, 4, default_max_leaf_size()};
    BihConfig config;
    config.max_leaf_size = leaf_sizes[animation.triangle_count() % std::size(leaf_sizes)];
    config.cuts.min_triangles = cut_min_triangles_above_leaves(config.max_leaf_size);
    for (std::string_view name : strategy_names()) {
      if (name == "brute-force") continue;
      auto strategy = make_strategy(name, animation, config);
      if (!strategy) std::abort();  // every listed name makes a strategy with this config
      strategies_.push_back(std::move(strategy).value());
    }
  }

  /// Traces `rays` at `time` through every strategy and aborts at the first hit (or
  /// occlusion answer) of a comparable ray that differs from brute force's.
  void check(float time, std::span<const Ray> rays) {
    reference_.prepare(time);
    animation_.blend_positions(time, positions_);
    want_.resize(rays.size());
    for (std::size_t i = 0; i < rays.size(); ++i) want_[i] = reference_.intersect(rays[i]);
    batch_.resize(rays.size());
    occluded_.resize(rays.size());
    for (const auto& strategy : strategies_) {
      strategy->prepare(time);
      strategy->intersect_batch(rays, batch_);
      strategy->occluded_batch(rays, occluded_);
      for (std::size_t i = 0; i < rays.size(); ++i) {
        const Hit one = strategy->intersect(rays[i]);
        if (!compare_ || !comparable(rays[i]) || !on_its_triangle_box(rays[i], want_[i])) continue;
        if (!same_hit(one, want_[i])) disagree(strategy->name(), "intersect", i, one, want_[i]);
        if (!same_hit(batch_[i], want_[i]))
          disagree(strategy->name(), "intersect_batch", i, batch_[i], want_[i]);
        if ((occluded_[i] != 0) != want_[i].found())
          disagree(strategy->name(), "occluded_batch", i, Hit{}, want_[i]);
      }
    }
  }

 private:
  /// Whether the segment of `ray` up to `hit` meets the box of the triangle hit (true for a
  /// miss), with the slack the trees' own interval clipping has.
  bool on_its_triangle_box(const Ray& ray, const Hit& hit) const {
    if (!hit.found()) return true;
    BBox box;
    for (std::uint32_t vertex : animation_.faces()[hit.prim]) box.extend(positions_[vertex]);
    float tnear = ray.tmin, tfar = hit.t;
    return detail::clip_to_box(detail::make_traversal_ray(ray), box, tnear, tfar);
  }

  const Animation& animation_;
  BruteForceStrategy reference_;
  bool compare_;
  std::vector<std::unique_ptr<Strategy>> strategies_;
  std::vector<Vec3> positions_;
  std::vector<Hit> want_, batch_;
  std::vector<std::uint8_t> occluded_;
};

/// Rays from outside a mesh's box towards its centre along the six axis directions and a
/// diagonal, and one from the centre outwards.
inline std::vector<Ray> rays_towards(const BBox& box) {
  const Vec3 centre = box.center();
  const float reach = box.diagonal() + 1.0f;
  const Vec3 directions[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0},          {0, -1, 0},
                             {0, 0, 1}, {0, 0, -1}, {0.3f, -0.5f, 0.8f}};
  std::vector<Ray> rays;
  for (const Vec3& d : directions) rays.push_back({centre - d * reach, d});
  rays.push_back({centre, {0.6f, 0.7f, -0.2f}});
  return rays;
}

}  // namespace bihrt::fuzz
