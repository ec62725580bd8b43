// The renderer's pixel loops (pixel_batches.hpp) compiled for the baseline instruction set, on
// the scalar path and wherever this build has no wider copy.
#include "pixel_batch_loops.hpp"

namespace bihrt::detail {

template struct PixelLoops<Isa::kScalar>;

}  // namespace bihrt::detail
