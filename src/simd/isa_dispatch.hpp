// Calling the copy of a function that was compiled for the active instruction set.
#pragma once

#include "bihrt/simd/isa.hpp"

namespace bihrt::detail {

/// fn.template operator()<kIsa>() with kIsa the set of the active path (active_isa()), or
/// Isa::kScalar on the scalar path and on paths this build has no copies for (which
/// set_active_isa() refuses). The copies for AVX2 and AVX-512 exist where the build defines
/// BIHRT_HAVE_AVX2_KERNELS and BIHRT_HAVE_AVX512_KERNELS.
template <class Fn>
decltype(auto) on_active_isa(Fn&& fn) {
  switch (active_isa()) {
#ifdef BIHRT_HAVE_AVX512_KERNELS
    case Isa::kAvx512:
      return fn.template operator()<Isa::kAvx512>();
#endif
#ifdef BIHRT_HAVE_AVX2_KERNELS
    case Isa::kAvx2:
      return fn.template operator()<Isa::kAvx2>();
#endif
    default:
      return fn.template operator()<Isa::kScalar>();
  }
}

}  // namespace bihrt::detail
