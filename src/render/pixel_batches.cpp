// The dispatch of the renderer's pixel loops. Only declarations of the copies are visible here
// (pixel_batches.hpp): with their bodies, the compiler would inline a copy into this baseline
// code, and the wide paths would run baseline instructions.
#include "pixel_batches.hpp"

namespace bihrt::detail {

namespace {

// Calls loops.template operator()<kIsa>() with the active path's instruction set; the baseline
// copy on the scalar path and where this build has no copy for the path.
template <class Loops>
void on_active_path(Loops&& loops) {
  switch (active_isa()) {
#ifdef BIHRT_HAVE_AVX512_KERNELS
    case Isa::kAvx512:
      return loops.template operator()<Isa::kAvx512>();
#endif
#ifdef BIHRT_HAVE_AVX2_KERNELS
    case Isa::kAvx2:
      return loops.template operator()<Isa::kAvx2>();
#endif
    default:
      return loops.template operator()<Isa::kScalar>();
  }
}

}  // namespace

void block_directions(const PinholeCamera& camera, int x0, int y0,
                      float (&direction)[3][kBlockPixels]) {
  on_active_path(
      [&]<Isa kIsa>() { PixelLoops<kIsa>::block_directions(camera, x0, y0, direction); });
}

void surface_arithmetic(const SurfaceFrame& frame, SurfaceBatch& batch, std::size_t count) {
  on_active_path([&]<Isa kIsa>() { PixelLoops<kIsa>::surface_arithmetic(frame, batch, count); });
}

void colour_arithmetic(ColourBatch& batch, std::size_t count, bool linear_only) {
  on_active_path(
      [&]<Isa kIsa>() { PixelLoops<kIsa>::colour_arithmetic(batch, count, linear_only); });
}

std::uint64_t checksum_row(const std::uint32_t* prims, std::uint32_t first, std::size_t count) {
  std::uint64_t sum = 0;
  on_active_path([&]<Isa kIsa>() { sum = PixelLoops<kIsa>::checksum_row(prims, first, count); });
  return sum;
}

}  // namespace bihrt::detail
