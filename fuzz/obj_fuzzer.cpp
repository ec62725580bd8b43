// libFuzzer target for the OBJ reader: any bytes as one OBJ keyframe, through what
// `bihrt` does with a file it loads (parse_obj, Animation::create), then rays from the six
// axis directions and a diagonal aimed at the mesh, traced by every strategy and compared with
// brute force (agreement.hpp). A parse error is a fine outcome; a crash, a hang, a sanitizer
// report or a disagreement is not.
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <utility>
#include <vector>

#include "agreement.hpp"
#include "bihrt/io/obj.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto mesh = bihrt::parse_obj(text, "fuzz.obj");
  if (!mesh) return 0;
  std::vector<std::vector<bihrt::Vec3>> keyframes;
  keyframes.push_back(std::move(mesh->positions));
  auto animation = bihrt::Animation::create(std::move(mesh->faces), std::move(keyframes));
  if (!animation) return 0;
  bihrt::fuzz::Agreement(*animation)
      .check(0.0f, bihrt::fuzz::rays_towards(animation->union_bounds()));
  return 0;
}
