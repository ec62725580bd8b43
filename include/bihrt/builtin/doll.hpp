// builtin:doll — an artist's wooden mannequin walking: egg-shaped head, chest and pelvis
// blocks, tapered limbs and ball joints, each piece rigid on its bone (wood does not bend).
// Stands in for the "Wood doll" of the precomputed-BIH post: about 5,600 triangles,
// 29 keyframes, one walk cycle with a moderate amount of motion.
#pragma once

#include "bihrt/animation.hpp"
#include "bihrt/result.hpp"

namespace bihrt {

struct DollParams {
  int keyframes = 29;            ///< keyframe count; the walk cycle spans all of them
  float height = 1.75f;          ///< standing height, metres
  float hip_swing_degrees = 24;  ///< thigh swing either side of vertical
  float knee_bend_degrees = 55;  ///< largest knee bend, in the swing phase
  float arm_swing_degrees = 22;  ///< upper-arm swing, opposite to the leg on its side
  float walk_cycles = 1;         ///< walk cycles over the animation (two steps each)
  int segments = 12;             ///< vertices around a limb; the head and body take more
};

/// Generates the walking doll. Errors only for keyframes < 1 or segments < 3.
Result<Animation> make_doll(const DollParams& params = {});

}  // namespace bihrt
