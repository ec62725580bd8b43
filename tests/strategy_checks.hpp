// Comparing a strategy's hits with the brute-force reference, shared by the strategy tests.
#pragma once

#include <array>
#include <bit>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/bih/bih_config.hpp"
#include "bihrt/ray.hpp"
#include "bihrt/strategy.hpp"

namespace bihrt::test {

/// How a strategy's answers compared with the reference's on a set of rays.
struct Agreement {
  std::size_t rays = 0;
  std::size_t hits = 0;               ///< rays the reference hits
  std::size_t hit_miss_mismatch = 0;  ///< one hits and the other misses
  std::size_t t_mismatch = 0;         ///< both hit, t, u or v differ in any bit (see same_bits)
  std::size_t prim_mismatch = 0;      ///< other triangle, and not an exact tie
  std::size_t tie_differences = 0;    ///< other triangle at exactly the reference's t
  std::size_t occluded_mismatch = 0;  ///< any-hit answer differs from the nearest-hit answer
  std::string first_failure;          ///< description of the first mismatching ray
  std::string first_tie;              ///< description of the first tie resolved differently

  bool perfect() const {
    return hit_miss_mismatch == 0 && t_mismatch == 0 && prim_mismatch == 0 &&
           occluded_mismatch == 0;
  }
};

/// The tolerance between a BIH strategy's hit and the brute-force reference's is zero, derived
/// from the arithmetic rather than chosen: every tree and the reference run the one watertight
/// test of watertight.hpp, in the same order of operations (-ffp-contract=off), on the same
/// vertices bit for bit (blend_positions() and the leaf policies of triangle_leaf.hpp blend
/// through the same lerp()), and keep the same triangle of a tie (the lowest index). Traversal
/// only decides which triangles are tested; it never touches t, u or v. So any bit that
/// differs is a bug, and a packet path must reproduce the scalar one exactly (simd/isa.hpp).
inline bool same_bits(const Hit& a, const Hit& b) {
  static_assert(sizeof(Hit) == 16, "four 32-bit fields, no padding");
  using Words = std::array<std::uint32_t, 4>;
  return std::bit_cast<Words>(a) == std::bit_cast<Words>(b);
}

/// "prim 12 t 0.5 (0x3f000000) u ... v ...", or "a miss": for failure messages.
std::string describe_hit(const Hit& hit);
std::string describe_ray(const Ray& ray);

/// A strategy's answers to a set of rays: nearest hits, and the any-hit query (0 or 1).
struct Answers {
  std::vector<Hit> hits;
  std::vector<std::uint8_t> occluded;
};

/// `reference`'s answers to `rays`, one ray at a time, in parallel.
Answers answers_of(const Strategy& reference, std::span<const Ray> rays);

/// How many of `rays` `strategy` answers otherwise than `want` (a reference's answers_of()):
/// intersect() must give the reference's hit bit for bit, occluded() its any-hit answer, and
/// the batch calls the same as the single-ray ones. The reference's own two answers must
/// agree (occluded exactly when a nearest hit exists). The first failure is described in
/// `first`.
std::size_t count_differences_from(const Strategy& strategy, const Answers& want,
                                   std::span<const Ray> rays, std::string& first);

/// The reference's hits for `rays` on the mesh blended to `time`, in parallel.
std::vector<Hit> reference_hits(const Animation& animation, float time,
                                const std::vector<Ray>& rays);

/// Traces `rays` with `strategy` (already prepared) and compares with `expected` hits, which
/// were computed on the mesh blended to `time`. A different triangle is accepted only if it
/// lies at the same t (a tie), checked by intersecting that triangle alone.
Agreement compare_hits(const Animation& animation, float time, const Strategy& strategy,
                       const std::vector<Ray>& rays, const std::vector<Hit>& expected);

/// Every strategy that traces a BIH, by make_strategy() name.
inline constexpr std::string_view kTreeStrategies[] = {
    "eager", "lazy", "refit", "precomputed", "precomputed-sah", "auto"};

/// The BIH strategies (kTreeStrategies), each prepared at every time in turn,
/// give the reference's hits on `rays_per_time` test rays: no mismatch, no tie resolved
/// differently, and at least `min_hit_fraction` of the rays hitting (a meaningful test).
void expect_tree_strategies_match_reference(const Animation& animation,
                                            const std::vector<float>& times,
                                            std::size_t rays_per_time, float min_hit_fraction,
                                            const BihConfig& config = {});

/// Rays along -z and +z through a `side` x `side` grid over the xy extent of `animation`'s
/// union box, starting a unit beyond it: well-conditioned rays for meshes that are not.
std::vector<Ray> make_z_grid_rays(const Animation& animation, std::size_t side);

/// The BIH strategies (kTreeStrategies), each prepared at `time`, answer `rays` as brute force
/// does, bit for bit (count_differences_from). Returns how many of the rays hit.
std::size_t expect_tree_strategies_answer_as_brute_force(const Animation& animation, float time,
                                                         std::span<const Ray> rays);

}  // namespace bihrt::test
