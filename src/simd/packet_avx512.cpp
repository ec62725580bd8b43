// The packet kernels compiled for AVX512 (16 lanes). Only the region between the target pragmas
// uses AVX512 instructions (target_pragmas.hpp says why); the dispatcher calls into it only on
// a CPU that has them.
#include <immintrin.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "packet_kernels.hpp"
#include "target_pragmas.hpp"

BIHRT_TARGET_BEGIN("avx512f,avx512vl,avx512dq,avx512bw")

#include "lanes_avx512.hpp"
#include "occlusion_stream.hpp"
#include "packet_traversal.hpp"

namespace bihrt::simd {

#define BIHRT_INSTANTIATE_AVX512(Nodes, Triangles) \
  BIHRT_INSTANTIATE_PACKET_KERNELS_FOR(Lanes16, Nodes, Triangles)
BIHRT_FOR_EACH_TRACED_TREE(BIHRT_INSTANTIATE_AVX512)
template void ray_fields<Lanes16>(std::span<const Ray>, const std::uint32_t*, int,
                                  float* const (&)[kRayFields]);

}  // namespace bihrt::simd

BIHRT_TARGET_END
