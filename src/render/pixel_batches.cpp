// The dispatch of the renderer's pixel loops. Only declarations of the copies are visible here
// (pixel_batches.hpp): with their bodies, the compiler would inline a copy into this baseline
// code, and the wide paths would run baseline instructions.
#include "pixel_batches.hpp"

#include "../simd/isa_dispatch.hpp"

namespace bihrt::detail {

void block_directions(const PinholeCamera& camera, int x0, int y0,
                      float (&direction)[3][kBlockPixels]) {
  on_active_isa([&]<Isa kIsa>() { PixelLoops<kIsa>::block_directions(camera, x0, y0, direction); });
}

void surface_arithmetic(const SurfaceFrame& frame, SurfaceBatch& batch, std::size_t count) {
  on_active_isa([&]<Isa kIsa>() { PixelLoops<kIsa>::surface_arithmetic(frame, batch, count); });
}

void colour_arithmetic(ColourBatch& batch, std::size_t count, bool linear_only) {
  on_active_isa(
      [&]<Isa kIsa>() { PixelLoops<kIsa>::colour_arithmetic(batch, count, linear_only); });
}

void occlusion_directions(OcclusionBatch& batch, std::size_t count) {
  on_active_isa([&]<Isa kIsa>() { PixelLoops<kIsa>::occlusion_directions(batch, count); });
}

std::uint64_t checksum_row(const std::uint32_t* prims, std::uint32_t first, std::size_t count) {
  return on_active_isa(
      [&]<Isa kIsa>() { return PixelLoops<kIsa>::checksum_row(prims, first, count); });
}

}  // namespace bihrt::detail
