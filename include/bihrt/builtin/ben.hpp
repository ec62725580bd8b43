// builtin:ben — a densely tessellated standing person in a slow idle: breathing, a shift of
// weight, a turn of the head and one arm lifting into a small wave. One smoothly skinned
// figure (torso, neck, head with nose, ears and hair, arms, hands with fingers, legs, feet).
// Stands in for the "Ben" of the precomputed-BIH post: about 78,000 triangles, 30 keyframes,
// and little change between successive keyframes, so that trees built once per keyframe pair
// stay tight; the post views it from afar, where building the tree dominates.
#pragma once

#include "bihrt/animation.hpp"
#include "bihrt/result.hpp"

namespace bihrt {

struct BenParams {
  int keyframes = 30;            ///< keyframe count; the idle loop spans all of them
  float height = 1.75f;          ///< standing height, metres
  float wave_amount = 1.0f;      ///< how high the right arm lifts: 0 not at all, 1 to the chest
  float head_turn_degrees = 20;  ///< largest turn of the head either way
  int segments = 42;             ///< vertices around a limb; the torso and head take more
};

/// Generates Ben. Errors only for keyframes < 1 or segments < 6.
Result<Animation> make_ben(const BenParams& params = {});

}  // namespace bihrt
