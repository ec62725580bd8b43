#include "bihrt/bih/sub_intervals.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <cmath>
#include <limits>
#include <utility>

namespace bihrt {

namespace {

constexpr std::size_t kGrain = 4096;

// Each coordinate of lerp(a, b, t) is within 3 ulps of |a| + |b| of the exact blend (the
// rounding of 1 - t, of both products and of their sum), at the end's t and at the traced
// time's alike; rounding the padded value costs one more. 8 ulps cover the 7 with room.
constexpr float kRelativePad = 8.0f * std::numeric_limits<float>::epsilon();

float pad_of(float a, float b) {
  return a == b ? 0.0f : (std::fabs(a) + std::fabs(b)) * kRelativePad;  // lerp keeps a == b
}

struct AreaSums {
  double union_area = 0.0, end_area = 0.0;
  AreaSums operator+(const AreaSums& o) const {
    return {union_area + o.union_area, end_area + o.end_area};
  }
};

BBox triangle_box(const Face& f, std::span<const Vec3> p) {
  return BBox::of_point(p[f[0]]).extend(p[f[1]]).extend(p[f[2]]);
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

double union_area_ratio(std::span<const Face> faces, std::span<const Vec3> start,
                        std::span<const Vec3> end, std::uint32_t count) {
  std::vector<Vec3> first(start.begin(), start.end()), second(start.size());
  AreaSums sums;
  for (std::uint32_t s = 0; s < count; ++s) {
    const float t = float(s + 1) / float(count);
    for (std::size_t i = 0; i < start.size(); ++i) second[i] = lerp(start[i], end[i], t);
    sums = sums + tbb::parallel_reduce(
                      tbb::blocked_range<std::size_t>(0, faces.size(), kGrain), AreaSums{},
                      [&](const auto& r, AreaSums sum) {
                        for (std::size_t i = r.begin(); i < r.end(); ++i) {
                          const BBox a = triangle_box(faces[i], first);
                          const BBox b = triangle_box(faces[i], second);
                          sum.union_area += double(united(a, b).half_area());
                          sum.end_area += 0.5 * (double(a.half_area()) + double(b.half_area()));
                        }
                        return sum;
                      },
                      std::plus<>());
    std::swap(first, second);
  }
  return sums.end_area > 0.0 ? sums.union_area / sums.end_area : 1.0;
}

std::uint32_t choose_sub_intervals(std::span<const Face> faces, std::span<const Vec3> start,
                                   std::span<const Vec3> end) {
  for (std::uint32_t count = 1; count < kMaxSubIntervals; count *= 2)
    if (union_area_ratio(faces, start, end, count) <= kMaxUnionAreaRatio) return count;
  return kMaxSubIntervals;
}

}  // namespace bihrt
