// builtin:hand — a right hand, palm towards +z and fingers up, closing into a fist and
// opening again: a palm, four fingers of three phalanges, a thumb of three bones (metacarpal
// included) and a stub of forearm, skinned so that the knuckles bend smoothly.
// Stands in for the "Hand" of the precomputed-BIH post: about 15,800 triangles, 44 keyframes.
#pragma once

#include "bihrt/animation.hpp"
#include "bihrt/result.hpp"

namespace bihrt {

struct HandParams {
  int keyframes = 44;     ///< keyframe count; open, fist at the middle keyframe, open again
  float scale = 1.0f;     ///< 1 is an adult hand (19 cm wrist to fingertip), in metres
  float fist = 1.0f;      ///< how far the fingers close: 0 not at all, 1 a full fist
  float stagger = 0.12f;  ///< the little finger lags the index by this share of the motion
  int segments = 24;      ///< vertices around a finger; the palm and forearm take more
};

/// Generates the hand. Errors only for keyframes < 1 or segments < 3.
Result<Animation> make_hand(const HandParams& params = {});

}  // namespace bihrt
