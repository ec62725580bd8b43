// libFuzzer target for the MD2 and MD3 readers: any bytes as a model held in memory (parse_md3
// for bytes starting IDP3, parse_md2 otherwise, as read_quake_model chooses), then rays aimed
// at the mesh traced by every strategy at a keyframe and between two, compared with brute force
// (agreement.hpp). The memory limit is 64 MiB. An error is a fine outcome; a crash, a hang, a
// sanitizer report or a disagreement is not.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "agreement.hpp"
#include "bihrt/io/md2.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr std::uint64_t kMaxBytes = std::uint64_t(64) << 20;
  const std::span<const char> bytes(reinterpret_cast<const char*>(data), size);
  const bool md3 = size >= 4 && std::string_view(bytes.data(), 4) == "IDP3";
  auto animation = md3 ? bihrt::parse_md3(bytes, "fuzz.md3", kMaxBytes)
                       : bihrt::parse_md2(bytes, "fuzz.md2", kMaxBytes);
  if (!animation) return 0;
  if (animation->keyframe_count() > 32) return 0;
  bihrt::fuzz::Agreement agreement(*animation);
  const auto rays = bihrt::fuzz::rays_towards(animation->union_bounds());
  agreement.check(0.0f, rays);
  agreement.check(animation->duration() * 0.5f, rays);
  return 0;
}
