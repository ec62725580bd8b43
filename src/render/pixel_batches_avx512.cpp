// The renderer's pixel loops (pixel_batches.hpp) compiled for AVX-512 (16 floats a vector); only
// the region between the target pragmas uses its instructions, and the dispatcher calls into it
// only on a CPU that has them.
#include <algorithm>
#include <cmath>

#include "../simd/target_pragmas.hpp"
#include "pixel_batches.hpp"

BIHRT_TARGET_BEGIN("avx512f,avx512vl,avx512dq,avx512bw")

#include "pixel_batch_loops.hpp"

namespace bihrt::detail {

template struct PixelLoops<Isa::kAvx512>;

}  // namespace bihrt::detail

BIHRT_TARGET_END
