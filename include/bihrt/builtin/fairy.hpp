// builtin:fairy — a still forest (rolling ground, conifers and broad-leaved trees with trunks,
// branches and canopies, ferns and flowers) through which a small winged fairy darts far and
// fast, flapping its wings, while some of the plants sway in the wind.
// Stands in for the "Fairy" of the precomputed-BIH post: about 174,000 triangles, 21
// keyframes, and so much motion of a few triangles between keyframes that trees built once
// per keyframe pair fit the fairy badly; most triangles do not move at all.
#pragma once

#include <cstdint>

#include "bihrt/animation.hpp"
#include "bihrt/result.hpp"

namespace bihrt {

struct FairyParams {
  int keyframes = 21;           ///< keyframe count; the flight spans all of them
  float forest_size = 40.0f;    ///< side of the square of ground, metres
  int terrain_cells = 128;      ///< ground cells along each side (2 triangles each)
  int trees = 35;               ///< tree count, conifers and broad-leaved trees mixed
  int plants = 80;              ///< ferns and flowers on the ground
  float swaying_share = 0.6f;   ///< share of the plants that sway in the wind
  float fairy_height = 0.8f;    ///< the fairy, head to toe, metres
  float flight_radius = 15.0f;  ///< half the extent of the fairy's path across the forest
  std::uint64_t seed = 2008;    ///< places the trees and plants
};

/// Generates the forest and the fairy. Errors only for keyframes < 1, a non-positive size or
/// fewer than one terrain cell.
Result<Animation> make_fairy(const FairyParams& params = {});

}  // namespace bihrt
