// What a loader may be told besides the file: which glTF clip, how to sample it, and how much
// memory an input may claim before it is refused.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace bihrt {

/// The default for LoadOptions::max_bytes: 8 GiB, a third of this project's machines' memory.
inline constexpr std::uint64_t kDefaultMaxLoadBytes = std::uint64_t(8) << 30;

struct LoadOptions {
  /// glTF: the animation to play, by name or by index; empty: the first one.
  std::string clip;
  /// glTF: sample the clip at this many evenly spaced times; 0: at its own key times (the union
  /// over its channels).
  std::size_t keyframes = 0;
  /// An input whose decoded data (buffers, keyframes, normals, faces) would need more bytes than
  /// this is refused before the memory is allocated.
  std::uint64_t max_bytes = kDefaultMaxLoadBytes;
};

}  // namespace bihrt
