// libFuzzer target for the RAYS file reader: any bytes decoded as `bihrt trace` decodes its
// --rays file (decode_rays), and every ray, whatever its values (NaN, infinities, zero or
// denormal directions, tmin above tmax), traced through every strategy over a small moving mesh
// and compared with brute force (agreement.hpp). A size error is a fine outcome; a crash, a
// hang, a sanitizer report or a disagreement is not.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "agreement.hpp"
#include "bihrt/io/ray_file.hpp"

namespace {

// A 12x12 grid of quads around the origin in the z = 0 plane, rippling over 3 keyframes, and
// a copy of its first triangle (a tie every tree must break to the lower index): enough
// triangles for inner nodes, few enough that brute force keeps the fuzzer fast.
bihrt::Animation rippling_grid() {
  constexpr std::uint32_t n = 12;
  std::vector<bihrt::Face> faces;
  for (std::uint32_t y = 0; y < n; ++y)
    for (std::uint32_t x = 0; x < n; ++x) {
      const std::uint32_t v = y * (n + 1) + x;
      faces.push_back({v, v + 1, v + n + 2});
      faces.push_back({v, v + n + 2, v + n + 1});
    }
  faces.push_back(faces.front());
  std::vector<std::vector<bihrt::Vec3>> keyframes(3);
  for (std::size_t k = 0; k < keyframes.size(); ++k)
    for (std::uint32_t y = 0; y <= n; ++y)
      for (std::uint32_t x = 0; x <= n; ++x) {
        const float u = float(x) / n - 0.5f, v = float(y) / n - 0.5f;
        keyframes[k].push_back({u, v, 0.1f * std::sin(6.0f * u + float(k))});
      }
  return std::move(bihrt::Animation::create(std::move(faces), std::move(keyframes))).value();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bihrt::Animation animation = rippling_grid();
  static bihrt::fuzz::Agreement agreement(animation);
  auto rays = bihrt::decode_rays(std::span(reinterpret_cast<const char*>(data), size), "fuzz.bin");
  if (!rays) return 0;
  agreement.check(0.5f, *rays);
  return 0;
}
