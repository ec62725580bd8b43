#include "bihrt/builtin/builtin_animations.hpp"

#include <array>
#include <string>

#include "bihrt/builtin/ben.hpp"
#include "bihrt/builtin/doll.hpp"
#include "bihrt/builtin/fairy.hpp"
#include "bihrt/builtin/hand.hpp"

namespace bihrt {

namespace {

// The counts are those of the post's table; each generator's defaults are tuned to them.
constexpr std::array<BuiltinAnimationInfo, 4> kBuiltins{{
    {"doll", "wooden mannequin walking (5,600 triangles, 29 keyframes)", 5600, 29, 1.0f},
    {"hand", "hand closing into a fist and opening (15,800 triangles, 44 keyframes)", 15800, 44,
     1.0f},
    {"ben", "dense figure in a slow idle, seen from afar (78,000 triangles, 30 keyframes)", 78000,
     30, 4.0f},
    {"fairy", "forest with a fairy darting through it (174,000 triangles, 21 keyframes)", 174000,
     21, 1.0f},
}};

// Parallel to kBuiltins.
using Generator = Result<Animation> (*)();
constexpr std::array<Generator, 4> kGenerators{
    [] { return make_doll(); }, [] { return make_hand(); }, [] { return make_ben(); },
    [] { return make_fairy(); }};

}  // namespace

std::span<const BuiltinAnimationInfo> builtin_animations() {
  return kBuiltins;
}

const BuiltinAnimationInfo* find_builtin_animation(std::string_view name) {
  for (const BuiltinAnimationInfo& info : kBuiltins)
    if (info.name == name) return &info;
  return nullptr;
}

Result<Animation> make_builtin_animation(std::string_view name) {
  const BuiltinAnimationInfo* info = find_builtin_animation(name);
  if (info == nullptr) {
    std::string known;
    for (const BuiltinAnimationInfo& b : kBuiltins)
      known += (known.empty() ? "" : ", ") + std::string(b.name);
    return Error{"unknown built-in animation '" + std::string(name) + "' (known: " + known + ")"};
  }
  return kGenerators[static_cast<std::size_t>(info - kBuiltins.data())]();
}

}  // namespace bihrt
