#include "bihrt/bih/sub_intervals.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <cmath>
#include <limits>

namespace bihrt {

namespace {

constexpr std::size_t kGrain = 4096;

// Each coordinate of lerp(a, b, t) is within 1.5 epsilon times |a| + |b| of the exact blend
// (the rounding of 1 - t, of both products and of their sum), at the end's t and at a traced
// ray's time alike, and rounding the padded value costs half an epsilon more: 8 cover the 3.5
// with room.
constexpr float kRelativePad = 8.0f * std::numeric_limits<float>::epsilon();

float pad_of(float a, float b) {
  return a == b ? 0.0f : (std::fabs(a) + std::fabs(b)) * kRelativePad;  // lerp keeps a == b
}

}  // namespace

void sub_interval_end(std::span<const Vec3> start, std::span<const Vec3> end, float t,
                      SubIntervalEnd& out) {
  out.lo.resize(start.size());
  out.hi.resize(start.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, start.size(), kGrain), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      const Vec3 blended = lerp(start[i], end[i], t);
      const Vec3 pad{pad_of(start[i].x, end[i].x), pad_of(start[i].y, end[i].y),
                     pad_of(start[i].z, end[i].z)};
      out.lo[i] = blended - pad;
      out.hi[i] = blended + pad;
    }
  });
}

}  // namespace bihrt
