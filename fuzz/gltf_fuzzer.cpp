// libFuzzer target for the glTF reader: any bytes as a .gltf text or a .glb file held in memory
// (parse_gltf, no external files), through what `bihrt` does with a file it loads, then rays
// aimed at the mesh traced by every strategy at a keyframe and between two, compared with brute
// force (agreement.hpp). The memory limit is 64 MiB, so that what a few kilobytes claim is
// refused rather than allocated. An error is a fine outcome; a crash, a hang, a sanitizer
// report or a disagreement is not.
#include <cstddef>
#include <cstdint>
#include <span>

#include "agreement.hpp"
#include "bihrt/io/gltf.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  bihrt::LoadOptions options;
  options.max_bytes = std::uint64_t(64) << 20;
  const std::span<const char> bytes(reinterpret_cast<const char*>(data), size);
  auto loaded = bihrt::parse_gltf(bytes, "fuzz.gltf", options);
  if (!loaded) return 0;
  const bihrt::Animation& animation = loaded->animation;
  // One tree per keyframe pair: past a few dozen, each input would take seconds.
  if (animation.keyframe_count() > 32) return 0;
  bihrt::fuzz::Agreement agreement(animation);
  const auto rays = bihrt::fuzz::rays_towards(animation.union_bounds());
  agreement.check(0.0f, rays);
  agreement.check(animation.duration() * 0.5f, rays);
  return 0;
}
