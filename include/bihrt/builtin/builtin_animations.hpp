// The built-in animations: deterministic procedural stand-ins for the four animations of the
// precomputed-BIH post's table (Wood doll, Hand, Ben, Fairy), matched in triangle count,
// keyframe count and character of motion, so its findings can be reproduced without downloads.
// Each generator's parameters are documented in its own header beside this one.
#pragma once

#include <span>
#include <string_view>

#include "bihrt/animation.hpp"
#include "bihrt/result.hpp"

namespace bihrt {

struct BuiltinAnimationInfo {
  std::string_view name;         ///< as in builtin:NAME
  std::string_view description;  ///< one line for --help and `bihrt info`
  std::size_t target_triangles;  ///< the seed animation's triangle count
  std::size_t keyframes;         ///< the seed animation's keyframe count
  /// Default camera distance as a multiple of the auto-framing distance: the seed shows Ben
  /// from afar, so that few rays hit and building the tree is the bottleneck.
  float view_distance = 1.0f;
};

/// All built-ins, in the order of the seed's table (doll, hand, ben, fairy).
std::span<const BuiltinAnimationInfo> builtin_animations();

/// The info of builtin NAME, or nullptr.
const BuiltinAnimationInfo* find_builtin_animation(std::string_view name);

/// Generates builtin NAME (without the "builtin:" prefix). Deterministic: the same bytes on
/// every run and machine. An unknown name is an error listing the known ones.
Result<Animation> make_builtin_animation(std::string_view name);

}  // namespace bihrt
