// Subnormal vertex coordinates as zeros, for the model readers.
//
// A mesh whose extent on an axis is subnormal makes the BIH grid's cells per unit overflow to
// infinity, and a zero offset times that is NaN (found by gltf_fuzzer: a skin whose matrices
// scale a vertex to 1e-40). The RAYS reader reads subnormal rays as zeros for the same kind of
// reason (src/io/ray_file.cpp); no model is drawn at 1e-38 units, so nothing is lost.
#pragma once

#include <cmath>

#include "bihrt/vec3.hpp"

namespace bihrt::detail {

inline float subnormal_to_zero(float value) {
  return std::fpclassify(value) == FP_SUBNORMAL ? std::copysign(0.0f, value) : value;
}

inline Vec3 subnormals_to_zero(const Vec3& v) {
  return {subnormal_to_zero(v.x), subnormal_to_zero(v.y), subnormal_to_zero(v.z)};
}

}  // namespace bihrt::detail
