// Comparing a strategy's hits with the brute-force reference, shared by the strategy tests.
#pragma once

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
  std::size_t t_mismatch = 0;         ///< both hit, t differs by more than 1e-5 relative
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

}  // namespace bihrt::test
