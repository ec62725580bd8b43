// Front-to-back traversal of a BIH (Wächter & Keller 2006, sec. 3): the ray interval is clipped
// against each node's two planes, the near child is visited first, the far one is pushed with
// its own interval, and a pushed entry is dropped once a hit nearer than its start is found.
//
// Traversal knows nothing of triangles or time: a leaf callback intersects whatever the leaf's
// ids mean (a blended triangle, a triangle blended to the ray's own time). It also knows
// nothing of how nodes come to be: `nodes.node(i)` may hand out a stored node, build it on the
// spot (the lazy tree) or blend its planes to a time (a keyframe-pair tree), and it is taken
// by value.
#pragma once

#include <cassert>
#include <cmath>
#include <cstdint>

#include "bihrt/bbox.hpp"
#include "bihrt/bih/bih_node.hpp"
#include "bihrt/ray.hpp"

namespace bihrt {

/// Deepest tree the fixed-size traversal stack supports (BihConfig::max_depth must not exceed it).
inline constexpr std::uint32_t kMaxTraversalDepth = 64;

namespace detail {

// Plane distances are rounded; an interval end that is off by an ulp could drop a node that a
// triangle on its clip plane lies in. Widening every interval by a few ulps keeps the
// traversal conservative (Ize 2013, "Robust BVH Ray Traversal", makes the same argument).
inline constexpr float kIntervalSlack = 4.0f * 1.1920929e-7f;
inline float widen_up(float t) {
  return t + std::fabs(t) * kIntervalSlack;
}
inline float widen_down(float t) {
  return t - std::fabs(t) * kIntervalSlack;
}

/// Per-ray constants of traversal.
struct TraversalRay {
  float origin[3];
  float inv_dir[3];
  bool negative[3];
};

inline TraversalRay make_traversal_ray(const Ray& ray) {
  TraversalRay r;
  for (int a = 0; a < 3; ++a) {
    r.origin[a] = ray.origin[a];
    // 1/0 gives an infinity of the zero's sign; deciding the order from that same sign keeps
    // (plane - origin) * inv_dir consistent for axis-parallel rays, and a NaN from 0 * inf
    // (origin exactly on the plane) falls out of the comparisons below as "visit".
    r.inv_dir[a] = 1.0f / ray.direction[a];
    r.negative[a] = std::signbit(r.inv_dir[a]);
  }
  return r;
}

/// Clips [tmin, tmax] against the box; false when the ray misses it.
inline bool clip_to_box(const TraversalRay& r, const BBox& box, float& tmin, float& tmax) {
  for (int a = 0; a < 3; ++a) {
    float t0 = (box.min[a] - r.origin[a]) * r.inv_dir[a];
    float t1 = (box.max[a] - r.origin[a]) * r.inv_dir[a];
    if (r.negative[a]) std::swap(t0, t1);
    // Written so that a NaN bound leaves the interval as it is.
    tmin = t0 > tmin ? t0 : tmin;
    tmax = t1 < tmax ? t1 : tmax;
  }
  tmin = widen_down(tmin);
  tmax = widen_up(tmax);
  return tmin <= tmax;
}

}  // namespace detail

/// Visits, front to back, the leaves the ray segment [ray.tmin, tmax] may hit. For each leaf
/// `leaf(first, count, tmax)` is called with the leaf's range in the tree's id array; it may
/// lower tmax to the nearest hit so far (later nodes beyond it are skipped) and returns true
/// to stop at once (any-hit queries).
template <class NodeSource, class LeafFn>
void traverse_bih(const NodeSource& nodes, const BBox& bounds, const Ray& ray, float& tmax,
                  LeafFn&& leaf) {
  using detail::widen_down;
  using detail::widen_up;
  const detail::TraversalRay r = detail::make_traversal_ray(ray);
  float tnear = ray.tmin, tfar = tmax;
  if (!detail::clip_to_box(r, bounds, tnear, tfar)) return;

  struct Entry {
    std::uint32_t node;
    float tnear, tfar;
  };
  Entry stack[kMaxTraversalDepth];
  int top = 0;
  std::uint32_t index = 0;
  for (;;) {
    BihNode node = nodes.node(index);
    bool reached_leaf = true;
    while (!node.is_leaf()) {
      const int axis = node.axis();
      const float t_left = (node.clip_left() - r.origin[axis]) * r.inv_dir[axis];
      const float t_right = (node.clip_right() - r.origin[axis]) * r.inv_dir[axis];
      // Moving up the axis the ray leaves the left child at t_left and enters the right one at
      // t_right; moving down it is the other way round.
      const bool down = r.negative[axis];
      const std::uint32_t near_child = down ? node.right_child() : node.left_child();
      const std::uint32_t far_child = down ? node.left_child() : node.right_child();
      const float t_leave_near = down ? t_right : t_left;
      const float t_enter_far = down ? t_left : t_right;
      // `x < y ? x : y` keeps the second operand when the first is NaN: conservative.
      const float near_end = widen_up(t_leave_near < tfar ? t_leave_near : tfar);
      const float far_start = widen_down(t_enter_far > tnear ? t_enter_far : tnear);
      const bool visit_near = tnear <= near_end;
      const bool visit_far = far_start <= tfar;
      if (visit_near) {
        // One push per level at most, and an empty-space cut pushes nothing (its empty side is
        // never entered): a build within BihConfig::max_depth fits the stack.
        assert(!visit_far || top < int(kMaxTraversalDepth));
        if (visit_far) stack[top++] = {far_child, far_start, tfar};
        index = near_child;
        tfar = near_end;
      } else if (visit_far) {
        index = far_child;
        tnear = far_start;
      } else {
        reached_leaf = false;  // the ray passes through the gap between the children
        break;
      }
      node = nodes.node(index);
    }
    if (reached_leaf && leaf(node.first_prim(), node.prim_count(), tmax)) return;
    // Resume with the nearest pushed entry that still starts before the nearest hit.
    for (;;) {
      if (top == 0) return;
      const Entry& e = stack[--top];
      if (e.tnear > tmax) continue;
      index = e.node;
      tnear = e.tnear;
      tfar = e.tfar < tmax ? e.tfar : tmax;
      break;
    }
  }
}

}  // namespace bihrt
