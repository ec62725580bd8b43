// Naming an animation on the command line: builtin:NAME, a directory of OBJ keyframes, a
// printf pattern such as hand_%02d.obj, or a single model file (OBJ, glTF, MD2, MD3).
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/io/load_options.hpp"
#include "bihrt/result.hpp"

namespace bihrt {

struct LoadedAnimation {
  LoadedAnimation(Animation animation_, std::string label_, float view_distance_ = 1.0f)
      : animation(std::move(animation_)), label(std::move(label_)), view_distance(view_distance_) {}

  Animation animation;
  std::string label;           ///< short name for tables: "doll", "hand_%02d", ...
  float view_distance = 1.0f;  ///< default camera distance, multiple of the auto-framing one
  /// glTF: the file's animations by name ("" for an unnamed one), the index of the one played
  /// (-1: none, a still mesh) and the clip's time in seconds of each keyframe.
  std::vector<std::string> clips;
  int clip = -1;
  std::vector<float> keyframe_times;
};

/// Loads the animation named by `spec`:
///  - `builtin:NAME`: the generated built-in, with its view distance;
///  - a directory: its *.obj files in natural order of the last number in their names
///    (frame_2 before frame_10);
///  - a printf pattern with one integer conversion (hand_%02d.obj, %d, %04d): the files for
///    n = 0, 1, 2, ... (or from 1 when there is no file 0) up to the first missing one;
///  - a .obj file: a still animation of one keyframe;
///  - a .gltf or .glb file: its default scene posed at a clip's key times (bihrt/io/gltf.hpp);
///    `options` picks the clip and the sampling;
///  - a .md2 or .md3 file: its frames as keyframes (bihrt/io/md2.hpp).
/// Every keyframe must have the first one's vertex count and faces. Errors name the file and
/// line where there is one; of several bad keyframes, the first in order is reported.
/// `options.clip` and `options.keyframes` apply to glTF only; `options.max_bytes` to glTF, MD2
/// and MD3.
Result<LoadedAnimation> load_animation(std::string_view spec, const LoadOptions& options = {});

}  // namespace bihrt
