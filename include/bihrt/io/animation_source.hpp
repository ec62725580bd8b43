// Naming an animation on the command line: builtin:NAME, a directory of OBJ keyframes, a
// printf pattern such as hand_%02d.obj, or a single model file.
#pragma once

#include <string>
#include <string_view>

#include "bihrt/animation.hpp"
#include "bihrt/result.hpp"

namespace bihrt {

struct LoadedAnimation {
  Animation animation;
  std::string label;           ///< short name for tables: "doll", "hand_%02d", ...
  float view_distance = 1.0f;  ///< default camera distance, multiple of the auto-framing one
};

/// Loads the animation named by `spec`. Errors name the file and line where there is one.
Result<LoadedAnimation> load_animation(std::string_view spec);

}  // namespace bihrt
