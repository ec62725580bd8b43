// The renderer's pixel loops (pixel_batches.hpp) compiled for AVX2 (8 floats a vector); only the
// region between the target pragmas uses its instructions, and the dispatcher calls into it only on
// a CPU that has them.
#include <algorithm>
#include <cmath>

#include "../simd/target_pragmas.hpp"
#include "pixel_batches.hpp"

BIHRT_TARGET_BEGIN("avx2")

#include "pixel_batch_loops.hpp"

namespace bihrt::detail {

template struct PixelLoops<Isa::kAvx2>;

}  // namespace bihrt::detail

BIHRT_TARGET_END
