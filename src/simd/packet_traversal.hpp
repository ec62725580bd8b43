// Packet traversal of a BIH: W coherent rays (W = 8 or 16, one register of lanes) walk the
// tree together, one node fetch per packet, each lane clipping its own interval under a mask
// (the packet form of traverse_bih in traversal.hpp; Wald et al. 2001, "Interactive Rendering
// with Coherent Ray Tracing", for packets, and Wächter & Keller 2006, sec. 3, for the BIH).
//
// A packet's lanes must share the signs of their directions, which fix the near/far order at
// every node; the rays of a batch are grouped by direction octant and a group too small to pay
// for a packet is traced one ray at a time. (Incoherent any-hit rays, which need no order, go
// through the stream traversal of occlusion_stream.hpp instead.) At a leaf, each triangle is tested
// against all active lanes at once (the watertight test of watertight.hpp), once per shear axis the
// packet's lanes use; where a shadow or occlusion packet's lanes have parted and only a few
// reach a leaf of many triangles, each of those rays is tested against all of the leaf's
// triangles at once instead, a triangle per lane (cheaper_ray_by_ray).
//
// A packet may trace a scene of two trees, one after the other (a still part's and a
// strategy's own, still_part.hpp): its lanes go on to the second with their nearest hits so
// far, as a single traversal would carry them from one subtree to the next.
//
// Exactness: every lane performs, in the same order, the IEEE operations the scalar traversal
// and triangle test perform for that ray (min/max keep the scalar code's NaN rules, no fused
// multiply-add, real divisions), and the nearest hit with the lowest-index tie rule does not
// depend on the order leaves are visited in. So a packet returns the scalar path's t, prim, u
// and v bit for bit; the tests hold every path to that.
//
// Only the per-ISA translation units include this file, between their target pragmas. Every
// function and class here is a template over the lane type L, so that each ISA's copy has a
// name of its own: a plain inline function would be one symbol in both ISAs' object files, and
// the linker could keep the AVX-512 copy for a CPU that has only AVX2.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

#include "bihrt/bih/traversal.hpp"
#include "bihrt/bih/triangle_leaf.hpp"
#include "bihrt/ray.hpp"
#include "bihrt/still_part.hpp"
#include "bihrt/watertight.hpp"

namespace bihrt::simd {

/// The most trees a packet traces in turn: a still part's, and the strategy's own.
inline constexpr int kMaxTrees = 2;

/// One tree of the scene a packet traces: its node source and its leaf triangles (its box is
/// the set-up's, PacketRays::set_up).
template <class Nodes, class Triangles>
struct TreePart {
  const Nodes& nodes;
  const Triangles& triangles;
};

/// Octant groups smaller than this are traced ray by ray: a packet's node fetches and masked
/// work only pay when several lanes share them.
template <class L>
inline constexpr int kMinPacketLanes = L::kWidth / 4;

template <class L>
typename L::Float widen_up(typename L::Float t) {
  return L::add(t, L::mul(L::abs(t), L::broadcast(detail::kIntervalSlack)));
}
template <class L>
typename L::Float widen_down(typename L::Float t) {
  return L::sub(t, L::mul(L::abs(t), L::broadcast(detail::kIntervalSlack)));
}

/// One bit per lane of a packet (bit k: lane k).
using LaneBits = std::uint32_t;

/// What the set-up decided for each lane of a chunk of rays, as lane bits.
struct LaneTriage {
  LaneBits packet = 0;  ///< may join a packet
  LaneBits scalar = 0;  ///< traced one at a time (NaN or infinite fields)
  // Every other lane misses everything: a zero or non-finite direction, or a segment outside
  // the tree's box.
};

/// The first eight floats of the rows row_of(0) .. row_of(count - 1), for 1 <= count <= W, in
/// lanes by L::load_transposed: out[f] lane k holds float f of row k, and the lanes past count
/// repeat the last row.
template <class L, class RowOf>
void load_rows_transposed(int count, RowOf&& row_of, typename L::Float (&out)[8]) {
  const float* row[L::kWidth];
  for (int k = 0; k < count; ++k) row[k] = row_of(k);
  for (int k = count; k < L::kWidth; ++k) row[k] = row[count - 1];
  L::load_transposed(row, out);
}

/// Up to W rays of a batch gathered into lanes: lane k holds rays[index[k]] for k < count;
/// the lanes past count repeat the last ray and take no part.
template <class L>
struct GatheredRays {
  using F = typename L::Float;
  static constexpr int W = L::kWidth;
  F origin[3], direction[3], tmin, tmax;
  LaneBits present;  ///< the lanes that hold a ray of their own

  GatheredRays(std::span<const Ray> rays, const std::uint32_t* index, int count)
      : present((LaneBits(1) << count) - 1) {
    static_assert(W < 8 * sizeof(LaneBits), "a lane bit for every lane, and one to spare");
    // The first eight floats of a Ray are its origin, direction, tmin and tmax.
    static_assert(std::is_standard_layout_v<Ray> && offsetof(Ray, origin) == 0 &&
                  offsetof(Ray, direction) == 3 * sizeof(float) &&
                  offsetof(Ray, tmin) == 6 * sizeof(float) &&
                  offsetof(Ray, tmax) == 7 * sizeof(float));
    F fields[8];
    load_rows_transposed<L>(
        count, [&](int lane) { return &rays[index[lane]].origin.x; }, fields);
    for (int a = 0; a < 3; ++a) {
      origin[a] = fields[a];
      direction[a] = fields[3 + a];
    }
    tmin = fields[6];
    tmax = fields[7];
  }

  /// Whether the rays' directions have the same signs on every axis (a coherent chunk).
  bool one_octant() const {
    for (const F& d : direction) {
      const LaneBits down = L::sign_bits(d) & present;
      if (down != 0 && down != present) return false;
    }
    return true;
  }
};

/// ray_fields.hpp's ray_fields() on lanes L: W rays at a time, gathered as a packet's are.
template <class L>
void ray_fields(std::span<const Ray> rays, const std::uint32_t* index, int count,
                float* const (&fields)[kRayFields]) {
  constexpr int W = L::kWidth;
  for (int first = 0; first < count; first += W) {
    const int n = std::min(W, count - first);
    const GatheredRays<L> gathered(rays, index + first, n);
    const typename L::Float lanes[kRayFields] = {
        gathered.origin[0],    gathered.origin[1],    gathered.origin[2], gathered.direction[0],
        gathered.direction[1], gathered.direction[2], gathered.tmin,      gathered.tmax};
    if (n == W) {
      for (int f = 0; f < kRayFields; ++f) L::store_unaligned(fields[f] + first, lanes[f]);
      continue;
    }
    // The last, partial group: the fields may have room for no more (a packet of 4).
    alignas(64) float part[W];
    for (int f = 0; f < kRayFields; ++f) {
      L::store(part, lanes[f]);
      std::copy_n(part, n, fields[f] + first);
    }
  }
}

/// The rays of one chunk, lane by lane, with the per-ray constants of traversal and of the
/// watertight test: make_traversal_ray, make_watertight_ray and clip_to_box of the scalar
/// code, computed for all lanes at once with the same operations.
template <class L>
struct PacketRays {
  using F = typename L::Float;
  using M = typename L::Mask;
  static constexpr int W = L::kWidth;
  alignas(64) float origin[3][W];
  alignas(64) float inv_dir[3][W];
  alignas(64) float shear[3][W];  ///< sx, sy, sz of the watertight test
  alignas(64) float tmin[W];
  alignas(64) float tmax[W];
  alignas(64) float tnear[kMaxTrees][W];  ///< per tree, the segment clipped to its box
  alignas(64) float tfar[kMaxTrees][W];
  LaneBits downward_lanes[3];  ///< per axis, the lanes whose direction runs down it
  LaneBits shear_lanes[3];     ///< per axis k, the lanes whose shear maps k to z

  /// Sets the lanes up for `rays` and the boxes of the trees they trace, and says which lanes
  /// go how. Where no lane may join a packet, the per-lane constants stay unset.
  LaneTriage set_up(const GatheredRays<L>& rays, std::span<const BBox> boxes) {
    assert(!boxes.empty() && boxes.size() <= std::size_t(kMaxTrees));
    const LaneBits present = rays.present;
    const F infinity = L::broadcast(kInfinity), zero = L::broadcast(0.0f);
    const auto finite = [&](F x) { return L::less(L::abs(x), infinity); };
    const F* o = rays.origin;
    const F* d = rays.direction;
    F inv[3];
    M down[3];
    M finite_direction = L::from_bits(present);
    for (int a = 0; a < 3; ++a) {
      inv[a] = L::div(L::broadcast(1.0f), d[a]);
      down[a] = L::less(inv[a], zero);  // signbit(1/d) wherever d is finite
      finite_direction = L::mask_and(finite_direction, finite(d[a]));
    }
    const F t0 = rays.tmin, t1 = rays.tmax;

    // largest_axis(|d|) and the shear of make_watertight_ray, lane by lane.
    const F ax = L::abs(d[0]), ay = L::abs(d[1]), az = L::abs(d[2]);
    const M x_over_y = L::less_equal(ay, ax);
    const M onto_x = L::mask_and(x_over_y, L::less_equal(az, ax));
    const M onto_y = L::mask_and_not(L::less_equal(az, ay), x_over_y);
    const M onto_z = L::mask_and_not(L::mask_and_not(L::from_bits(present), onto_x), onto_y);
    const auto by_axis = [&](F if_x, F if_y, F if_z) {
      return L::select(onto_x, if_x, L::select(onto_y, if_y, if_z));
    };
    const F d_z = by_axis(d[0], d[1], d[2]);
    const M valid = L::mask_and(finite_direction, L::not_equal(d_z, zero));

    // clip_to_box against each tree's box.
    F near[kMaxTrees], far[kMaxTrees];
    M reaches = L::from_bits(0);
    for (std::size_t tree = 0; tree < boxes.size(); ++tree) {
      near[tree] = t0;
      far[tree] = t1;
      for (int a = 0; a < 3; ++a) {
        const F to_min = L::mul(L::sub(L::broadcast(boxes[tree].min[a]), o[a]), inv[a]);
        const F to_max = L::mul(L::sub(L::broadcast(boxes[tree].max[a]), o[a]), inv[a]);
        near[tree] = L::max(L::select(down[a], to_max, to_min), near[tree]);
        far[tree] = L::min(L::select(down[a], to_min, to_max), far[tree]);
      }
      near[tree] = widen_down<L>(near[tree]);
      far[tree] = widen_up<L>(far[tree]);
      reaches = L::mask_or(reaches, L::less_equal(near[tree], far[tree]));
    }
    // Here rather than at the top, so that no mask of it stays live across the clipping (GCC 12
    // spilled one there with a 32-bit store and reloaded it with a 64-bit load, which the CPU
    // cannot forward: 3% of a frame in the portable build).
    M finite_origin = L::mask_and(L::from_bits(present), finite(t0));
    for (int a = 0; a < 3; ++a) finite_origin = L::mask_and(finite_origin, finite(o[a]));
    LaneTriage triage;
    triage.scalar = present & ~L::bits(L::mask_and(finite_origin, L::equal(t1, t1)));
    triage.packet = present & ~triage.scalar & L::bits(L::mask_and(valid, reaches));
    // A chunk that misses the trees (background) needs nothing more: no packet will read it.
    if (triage.packet == 0) return triage;
    for (int a = 0; a < 3; ++a) {
      L::store(origin[a], o[a]);
      L::store(inv_dir[a], inv[a]);
      downward_lanes[a] = L::bits(down[a]);
    }
    L::store(tmin, t0);
    L::store(tmax, t1);
    for (std::size_t tree = 0; tree < boxes.size(); ++tree) {
      L::store(tnear[tree], near[tree]);
      L::store(tfar[tree], far[tree]);
    }
    L::store(shear[0], L::div(by_axis(d[1], d[2], d[0]), d_z));
    L::store(shear[1], L::div(by_axis(d[2], d[0], d[1]), d_z));
    L::store(shear[2], by_axis(inv[0], inv[1], inv[2]));  // 1 / d_z, already divided
    shear_lanes[0] = L::bits(onto_x);
    shear_lanes[1] = L::bits(onto_y);
    shear_lanes[2] = L::bits(onto_z);
    return triage;
  }

  /// The lanes of `lanes` that run the same way as `lane` on every axis.
  LaneBits lanes_like(LaneBits lanes, int lane) const {
    for (int a = 0; a < 3; ++a)
      lanes &= (downward_lanes[a] >> lane) & 1u ? downward_lanes[a] : ~downward_lanes[a];
    return lanes;
  }
};

/// The registers of one packet that every node and triangle test reads.
template <class L>
struct Packet {
  using F = typename L::Float;
  using M = typename L::Mask;
  F origin[3], inv_dir[3], shear[3], tmin;
  bool down[3];      ///< per axis: the packet's rays run down it (their shared sign)
  M shear_lanes[3];  ///< lanes whose watertight shear maps axis k to z
  M active;

  /// The packet of `lane_bits`, lanes that all run the same way along every axis.
  Packet(const PacketRays<L>& rays, LaneBits lane_bits) : active(L::from_bits(lane_bits)) {
    const int first = std::countr_zero(lane_bits);
    for (int a = 0; a < 3; ++a) {
      origin[a] = L::load(rays.origin[a]);
      inv_dir[a] = L::load(rays.inv_dir[a]);
      shear[a] = L::load(rays.shear[a]);
      down[a] = (rays.downward_lanes[a] >> first) & 1u;
      shear_lanes[a] = L::from_bits(rays.shear_lanes[a] & lane_bits);
    }
    tmin = L::load(rays.tmin);
  }
};

/// traverse_bih for a packet: visits front to back every leaf that the segment [tnear,
/// min(tfar, tmax)] of some lane of `lanes` may reach, calling leaf(first, count, lanes) with
/// the lanes that reach it. The leaf may lower lanes of `tmax` (nearest hits) and clear lanes
/// of `live` (any-hit lanes that are done); it returns true to stop.
template <class L, class Nodes, class LeafFn>
void traverse_packet(const Nodes& nodes, const Packet<L>& packet, typename L::Mask lanes,
                     typename L::Float tnear, typename L::Float tfar, typename L::Float& tmax,
                     typename L::Mask& live, LeafFn&& leaf) {
  using F = typename L::Float;
  using M = typename L::Mask;
  struct Entry {
    F tnear, tfar;
    M mask;
    std::uint32_t node;
  };
  Entry stack[kMaxTraversalDepth];
  int top = 0;
  std::uint32_t index = 0;
  M mask = lanes;
  // The scalar traversal widens each interval end by kIntervalSlack times its own size. A
  // plane's distance t is off by a few ulps of |t|, and only distances within the lane's
  // segment decide anything (one beyond it loses the min or max below): so one widening per
  // lane, by kIntervalSlack times the largest |t| of the segment, is as conservative, and
  // takes one add per interval end where widen_up takes three dependent operations.
  const F slack = L::mul(L::max(L::abs(tnear), L::abs(tfar)), L::broadcast(detail::kIntervalSlack));
  for (;;) {
    BihNode node = nodes.node(index);
    bool reached_leaf = true;
    while (!node.is_leaf()) {
      const int axis = node.axis();
      const F t_left =
          L::mul(L::sub(L::broadcast(node.clip_left()), packet.origin[axis]), packet.inv_dir[axis]);
      const F t_right = L::mul(L::sub(L::broadcast(node.clip_right()), packet.origin[axis]),
                               packet.inv_dir[axis]);
      const bool down = packet.down[axis];
      const std::uint32_t near_child = down ? node.right_child() : node.left_child();
      const std::uint32_t far_child = down ? node.left_child() : node.right_child();
      const F near_end = L::add(L::min(down ? t_right : t_left, tfar), slack);
      const F far_start = L::sub(L::max(down ? t_left : t_right, tnear), slack);
      const M visit_near = L::mask_and(mask, L::less_equal(tnear, near_end));
      const M visit_far = L::mask_and(mask, L::less_equal(far_start, tfar));
      if (L::any(visit_near)) {
        assert(!L::any(visit_far) || top < int(kMaxTraversalDepth));  // as in traverse_bih
        if (L::any(visit_far)) stack[top++] = {far_start, tfar, visit_far, far_child};
        index = near_child;
        tfar = near_end;
        mask = visit_near;
      } else if (L::any(visit_far)) {
        index = far_child;
        tnear = far_start;
        mask = visit_far;
      } else {
        reached_leaf = false;  // every lane passes through the gap between the children
        break;
      }
      node = nodes.node(index);
    }
    if (reached_leaf && node.prim_count() > 0 && leaf(node.first_prim(), node.prim_count(), mask))
      return;
    // Resume with the nearest pushed entry that some live lane still reaches before its hit.
    for (;;) {
      if (top == 0) return;
      const Entry& e = stack[--top];
      const M resumed = L::mask_and_not(L::mask_and(e.mask, live), L::greater(e.tnear, tmax));
      if (!L::any(resumed)) continue;
      index = e.node;
      mask = resumed;
      tnear = e.tnear;
      tfar = L::min(e.tfar, tmax);
      break;
    }
  }
}

/// One ray of a packet in every lane: the origin, shear and tmin that TriangleLanes reads (as
/// it reads a Packet's), for testing the ray against a different triangle in each lane.
template <class L>
struct RayInLanes {
  using F = typename L::Float;
  F origin[3], shear[3], tmin;

  RayInLanes(const PacketRays<L>& rays, int lane) : tmin(L::broadcast(rays.tmin[lane])) {
    for (int a = 0; a < 3; ++a) {
      origin[a] = L::broadcast(rays.origin[a][lane]);
      shear[a] = L::broadcast(rays.shear[a][lane]);
    }
  }
  /// The ray of the given origin, shear (sx, sy, sz) and tmin.
  RayInLanes(const float* ray_origin, const float* ray_shear, float ray_tmin)
      : tmin(L::broadcast(ray_tmin)) {
    for (int a = 0; a < 3; ++a) {
      origin[a] = L::broadcast(ray_origin[a]);
      shear[a] = L::broadcast(ray_shear[a]);
    }
  }
};

/// Up to W triangles of one leaf, a triangle per lane (the lanes past them zero and left out):
/// for testing one ray against all of them at once.
template <class L>
struct LeafLanes {
  using F = typename L::Float;
  using M = typename L::Mask;
  F coordinates[3][3];  ///< [vertex a, b, c][axis]: lane k has the leaf's triangle k
  M present;            ///< the lanes that hold a triangle

  template <class Triangles>
  LeafLanes(const Triangles& triangles, std::uint32_t first, int count)
      : present(L::from_bits((LaneBits(1) << count) - 1)) {
    alignas(64) float gathered[3][3][L::kWidth];
    for (int k = 0; k < count; ++k) {
      const LeafTriangle tri = triangles(first + std::uint32_t(k));
      const Vec3* const vertices[3] = {&tri.a, &tri.b, &tri.c};
      for (int v = 0; v < 3; ++v)
        for (int a = 0; a < 3; ++a) gathered[v][a][k] = (*vertices[v])[a];
    }
    for (int v = 0; v < 3; ++v)
      for (int a = 0; a < 3; ++a) coordinates[v][a] = L::load_masked(gathered[v][a], present);
  }

  /// A frame's triangles, which lie in slot order: their first eight floats by the transposes
  /// of GatheredRays, the ninth one by one. Through the array above, scalar stores that the
  /// vector loads could not forward, building the lanes was a tenth of Ben's frames with
  /// ambient occlusion at 200x200, where few rays reach each leaf.
  LeafLanes(const GatheredTriangles& triangles, std::uint32_t first, int count)
      : present(L::from_bits((LaneBits(1) << count) - 1)) {
    static_assert(sizeof(TriangleVertices) == 9 * sizeof(float) &&
                  std::is_standard_layout_v<TriangleVertices> && sizeof(Vec3) == 3 * sizeof(float));
    const TriangleVertices* tri = triangles.vertices.data() + first;
    F fields[8];
    load_rows_transposed<L>(
        count, [&](int k) { return &tri[k].a.x; }, fields);
    alignas(64) float last[L::kWidth] = {};
    for (int k = 0; k < count; ++k) last[k] = tri[k].c.z;
    for (int f = 0; f < 8; ++f) coordinates[f / 3][f % 3] = fields[f];
    coordinates[2][2] = L::load(last);
  }
};

/// Coordinate `axis` of vertex `vertex` (0, 1, 2: a, b, c) of each lane's triangle: the same
/// triangle in every lane, or a leaf's triangle per lane.
template <class L>
typename L::Float vertex_lanes(const LeafTriangle& tri, int vertex, int axis) {
  const Vec3& v = vertex == 0 ? tri.a : vertex == 1 ? tri.b : tri.c;
  return L::broadcast(v[axis]);
}
template <class L>
typename L::Float vertex_lanes(const LeafLanes<L>& leaf, int vertex, int axis) {
  return leaf.coordinates[vertex][axis];
}

/// Triangles against rays, lane by lane: one triangle against the lanes `mask` of a packet
/// whose lanes there all shear axis kZ to z, or one such ray against a triangle per lane.
/// intersect_triangle_permuted<kZ> of watertight.hpp in each lane. Returns the lanes hit in
/// (tmin, bound), with the hit's t and its barycentric numerators wb, wc and determinant.
template <class L, int kZ>
struct TriangleLanes {
  using F = typename L::Float;
  using M = typename L::Mask;
  M hit;
  F t, wb, wc, det;

  /// `rays`: a Packet<L>, or a RayInLanes<L>; `tri`: a LeafTriangle, or a LeafLanes<L>.
  // Always inlined: GCC's budget may otherwise leave it a call in the any-hit kernel, whose
  // vector arguments and results then pass through memory (12% slower occlusion rays).
  template <class Rays, class Triangle>
  [[gnu::always_inline]] TriangleLanes(const Rays& rays, const Triangle& tri, M mask, F bound) {
    constexpr int kX = (kZ + 1) % 3, kY = (kX + 1) % 3;
    const F sx = rays.shear[0], sy = rays.shear[1], sz = rays.shear[2];
    // Relative to each lane's origin, then sheared (sec. 3 of Woop et al.).
    const auto coordinate = [&](int vertex, int axis) {
      return L::sub(vertex_lanes<L>(tri, vertex, axis), rays.origin[axis]);
    };
    const F az = coordinate(0, kZ), bz = coordinate(1, kZ), cz = coordinate(2, kZ);
    const F ax = L::sub(coordinate(0, kX), L::mul(sx, az));
    const F ay = L::sub(coordinate(0, kY), L::mul(sy, az));
    const F bx = L::sub(coordinate(1, kX), L::mul(sx, bz));
    const F by = L::sub(coordinate(1, kY), L::mul(sy, bz));
    const F cx = L::sub(coordinate(2, kX), L::mul(sx, cz));
    const F cy = L::sub(coordinate(2, kY), L::mul(sy, cz));
    F wa = L::sub(L::mul(cx, by), L::mul(cy, bx));
    wb = L::sub(L::mul(ax, cy), L::mul(ay, cx));
    wc = L::sub(L::mul(bx, ay), L::mul(by, ax));
    const F zero = L::broadcast(0.0f);
    const M some_zero = L::mask_and(
        mask, L::mask_or(L::mask_or(L::equal(wa, zero), L::equal(wb, zero)), L::equal(wc, zero)));
    if (L::any(some_zero)) redo_in_double(some_zero, ax, ay, bx, by, cx, cy, wa, wb, wc);
    const M negative =
        L::mask_or(L::mask_or(L::less(wa, zero), L::less(wb, zero)), L::less(wc, zero));
    const M positive =
        L::mask_or(L::mask_or(L::greater(wa, zero), L::greater(wb, zero)), L::greater(wc, zero));
    det = L::add(L::add(wa, wb), wc);
    const M outside = L::mask_or(L::mask_and(negative, positive), L::equal(det, zero));
    const M inside = L::mask_and_not(mask, outside);
    // Most tests end here, every lane outside an edge: skip the division and its latency.
    if (!L::any(inside)) {
      hit = inside;
      t = zero;
      return;
    }
    t = L::div(L::add(L::add(L::mul(wa, L::mul(sz, az)), L::mul(wb, L::mul(sz, bz))),
                      L::mul(wc, L::mul(sz, cz))),
               det);
    hit = L::mask_and(inside, L::mask_and(L::greater(t, rays.tmin), L::less(t, bound)));
  }

 private:
  // A weight of exactly zero may be a rounding artefact: the scalar test redoes all three in
  // double precision (sec. 4 of the paper), and so does each such lane here.
  static void redo_in_double(M lanes, F ax, F ay, F bx, F by, F cx, F cy, F& wa, F& wb, F& wc) {
    alignas(64) float v[9][L::kWidth];
    const F in[9] = {ax, ay, bx, by, cx, cy, wa, wb, wc};
    for (int i = 0; i < 9; ++i) L::store(v[i], in[i]);
    for (LaneBits rest = L::bits(lanes); rest != 0; rest &= rest - 1) {
      const int k = std::countr_zero(rest);
      const double dax = v[0][k], day = v[1][k], dbx = v[2][k], dby = v[3][k], dcx = v[4][k],
                   dcy = v[5][k];
      v[6][k] = static_cast<float>(dcx * dby - dcy * dbx);
      v[7][k] = static_cast<float>(dax * dcy - day * dcx);
      v[8][k] = static_cast<float>(dbx * day - dby * dax);
    }
    wa = L::load(v[6]);
    wb = L::load(v[7]);
    wc = L::load(v[8]);
  }
};

/// Calls body.template operator()<kZ>(lanes) for each shear axis some lane of `mask` uses.
template <class L, class Body>
void for_each_shear_axis(const Packet<L>& packet, typename L::Mask mask, Body&& body) {
  const typename L::Mask x = L::mask_and(mask, packet.shear_lanes[0]);
  const typename L::Mask y = L::mask_and(mask, packet.shear_lanes[1]);
  const typename L::Mask z = L::mask_and(mask, packet.shear_lanes[2]);
  if (L::any(x)) body.template operator()<0>(x);
  if (L::any(y)) body.template operator()<1>(y);
  if (L::any(z)) body.template operator()<2>(z);
}

/// Whether `ray`, whose watertight shear maps axis `shear_axis` to z, hits one of `leaf`'s
/// triangles in (tmin, bound).
template <class L>
bool ray_hits_leaf(const RayInLanes<L>& ray, typename L::Float bound, int shear_axis,
                   const LeafLanes<L>& leaf) {
  const auto hits = [&]<int kZ>() {
    return L::any(TriangleLanes<L, kZ>(ray, leaf, leaf.present, bound).hit);
  };
  if (shear_axis == 0) return hits.template operator()<0>();
  if (shear_axis == 1) return hits.template operator()<1>();
  return hits.template operator()<2>();
}

/// The lanes of `open` whose rays hit one of the leaf's triangles first .. first + count,
/// found ray by ray: ray_hits(lane, leaf) tests the lane's ray against a LeafLanes of up to W
/// of the triangles at once.
template <class L, class Triangles, class RayHits>
LaneBits lanes_hitting_leaf(LaneBits open, const Triangles& triangles, std::uint32_t first,
                            std::uint32_t count, RayHits&& ray_hits) {
  constexpr auto W = std::uint32_t(L::kWidth);
  LaneBits hit = 0;
  for (std::uint32_t done = 0; done < count && open != 0; done += W) {
    const LeafLanes<L> leaf(triangles, first + done, int(std::min(W, count - done)));
    for (LaneBits rest = open; rest != 0; rest &= rest - 1) {
      const int lane = std::countr_zero(rest);
      if (ray_hits(lane, leaf)) hit |= LaneBits(1) << lane;
    }
    open &= ~hit;
  }
  return hit;
}

/// Leaves of fewer triangles than this are always tested triangle by triangle: a packet's
/// tests of successive triangles are independent and overlap in the pipeline, and at leaves of
/// up to 4 triangles that beat putting them in lanes first (`trace_bench`'s occlusion rays on
/// eager trees, 200x200 and 800x800, when the global heuristic's leaves held at most 4).
inline constexpr std::uint32_t kRayByRayMinTriangles = 5;

/// Whether the lanes `lanes` test a leaf of `count` triangles in fewer steps ray by ray (each
/// ray against up to W triangles at once, after one pass that puts the triangles in lanes)
/// than triangle by triangle (each against all the lanes, once per shear axis they use, of the
/// lanes of axis k in shear_lanes[k]): where a packet's lanes have parted, one or two of them
/// reach a leaf.
template <class L>
bool cheaper_ray_by_ray(const typename L::Mask (&shear_lanes)[3], typename L::Mask lanes,
                        std::uint32_t count) {
  if (count < kRayByRayMinTriangles) return false;
  std::uint32_t axes = 0;
  for (const typename L::Mask& axis_lanes : shear_lanes)
    axes += L::any(L::mask_and(lanes, axis_lanes)) ? 1 : 0;
  const auto rays = std::uint32_t(std::popcount(L::bits(lanes)));
  const std::uint32_t chunks = (count + L::kWidth - 1) / L::kWidth;
  // A test of one ray against a triangle per lane counts as two packet tests: it stands alone,
  // where a packet's tests overlap.
  return 2 * rays * chunks < count * axes;
}

/// The lanes of `packet` that reach tree `tree` of the scene before `limit`, and their
/// segments in it: where a lane's nearest hit so far lies before the tree's box it skips the
/// tree, and its segment ends there (as a resumed stack entry's does in traverse_packet).
template <class L>
struct TreeEntry {
  using F = typename L::Float;
  using M = typename L::Mask;
  M lanes;
  F tnear, tfar;

  TreeEntry(const PacketRays<L>& rays, int tree, M active, F limit)
      : tnear(L::load(rays.tnear[tree])), tfar(L::load(rays.tfar[tree])) {
    lanes =
        L::mask_and_not(L::mask_and(active, L::less_equal(tnear, tfar)), L::greater(tnear, limit));
    tfar = L::min(tfar, limit);
  }
};

/// The nearest hit of each lane of a packet so far (intersect_triangles of triangle_leaf.hpp,
/// lane by lane), through as many trees as it traces.
template <class L>
class NearestLanes {
 public:
  using F = typename L::Float;
  using M = typename L::Mask;
  using I = typename L::Int;

  explicit NearestLanes(const PacketRays<L>& rays)
      : nearest_(L::load(rays.tmax)),
        bound_(nearest_),
        prim_(L::broadcast_int(kNoPrim)),
        wb_(L::broadcast(0.0f)),
        wc_(wb_),
        det_(L::broadcast(1.0f)) {}

  /// Takes the hits of the lanes of `packet` in tree number `tree` of the scene.
  template <class Nodes, class Triangles>
  void trace(const Packet<L>& packet, const PacketRays<L>& rays, int tree,
             const TreePart<Nodes, Triangles>& part) {
    const TreeEntry<L> entry(rays, tree, packet.active, nearest_);
    if (!L::any(entry.lanes)) return;
    M live = packet.active;
    traverse_packet<L>(part.nodes, packet, entry.lanes, entry.tnear, entry.tfar, nearest_, live,
                       [&](std::uint32_t first, std::uint32_t count, M mask) {
                         for (std::uint32_t slot = first; slot < first + count; ++slot) {
                           const LeafTriangle tri = part.triangles(slot);
                           for_each_shear_axis<L>(packet, mask, [&]<int kZ>(M group) {
                             take<kZ>(packet, tri, group);
                           });
                         }
                         return false;
                       });
  }

  /// The lanes' answers into hits[lane]; u and v are divided out here, once (the same
  /// division the scalar test performs at the hit).
  void store(LaneBits lanes, Hit* hits) const {
    alignas(64) float t_out[L::kWidth], u_out[L::kWidth], v_out[L::kWidth];
    alignas(64) std::uint32_t prim_out[L::kWidth];
    L::store(t_out, nearest_);
    L::store(u_out, L::div(wb_, det_));
    L::store(v_out, L::div(wc_, det_));
    L::store_int(prim_out, prim_);
    for (LaneBits rest = lanes; rest != 0; rest &= rest - 1) {
      const int lane = std::countr_zero(rest);
      hits[lane] = prim_out[lane] == kNoPrim
                       ? Hit{}
                       : Hit{t_out[lane], prim_out[lane], u_out[lane], v_out[lane]};
    }
  }

 private:
  // Always inlined, as TriangleLanes is.
  template <int kZ>
  [[gnu::always_inline]] void take(const Packet<L>& packet, const LeafTriangle& tri, M group) {
    const TriangleLanes<L, kZ> test(packet, tri, group, bound_);
    const I tri_prim = L::broadcast_int(tri.prim);
    const M better = L::mask_and(
        test.hit, L::mask_or(L::less(test.t, nearest_), L::less_unsigned(tri_prim, prim_)));
    if (!L::any(better)) return;
    nearest_ = L::select(better, test.t, nearest_);
    bound_ = L::select(better, L::next_up(test.t), bound_);
    prim_ = L::select_int(better, tri_prim, prim_);
    wb_ = L::select(better, test.wb, wb_);
    wc_ = L::select(better, test.wc, wc_);
    det_ = L::select(better, test.det, det_);
  }

  F nearest_;
  F bound_;  // nearest, or the float above it once a hit is found (to see ties)
  I prim_;
  // The nearest hit's barycentric numerators and determinant: u and v are divided out once,
  // at the end.
  F wb_, wc_, det_;
};

/// The nearest hits of one packet through the trees of a scene, in turn.
template <class L, class... Parts>
void trace_nearest(const PacketRays<L>& rays, LaneBits lanes, Hit* hits, const Parts&... parts) {
  const Packet<L> packet(rays, lanes);
  NearestLanes<L> nearest(rays);
  int tree = 0;
  (nearest.trace(packet, rays, tree++, parts), ...);
  nearest.store(lanes, hits);
}

/// Any-hit answers of one packet through the trees of a scene (occluded_triangles, lane by
/// lane): a lane leaves the packet at its first hit, and the packet stops when no lane is left.
template <class L, class... Parts>
void trace_any(const PacketRays<L>& rays, LaneBits lanes, std::uint8_t* occluded,
               const Parts&... parts) {
  using F = typename L::Float;
  using M = typename L::Mask;
  const Packet<L> packet(rays, lanes);
  F tmax = L::load(rays.tmax);
  M live = packet.active;
  int tree = 0;
  const auto trace_tree = [&](const auto& part) {
    const TreeEntry<L> entry(rays, tree++, live, tmax);
    if (!L::any(entry.lanes)) return;
    traverse_packet<L>(
        part.nodes, packet, entry.lanes, entry.tnear, entry.tfar, tmax, live,
        [&](std::uint32_t first, std::uint32_t count, M mask) {
          const M reaching = L::mask_and(mask, live);
          if (cheaper_ray_by_ray<L>(packet.shear_lanes, reaching, count)) {
            const auto ray_hits = [&](int lane, const LeafLanes<L>& leaf) {
              const int axis = (rays.shear_lanes[0] >> lane) & 1u   ? 0
                               : (rays.shear_lanes[1] >> lane) & 1u ? 1
                                                                    : 2;
              return ray_hits_leaf<L>(RayInLanes<L>(rays, lane), L::broadcast(rays.tmax[lane]),
                                      axis, leaf);
            };
            live = L::mask_and_not(
                live, L::from_bits(lanes_hitting_leaf<L>(L::bits(reaching), part.triangles, first,
                                                         count, ray_hits)));
            return !L::any(live);
          }
          for (std::uint32_t slot = first; slot < first + count; ++slot) {
            const LeafTriangle tri = part.triangles(slot);
            for_each_shear_axis<L>(packet, L::mask_and(mask, live), [&]<int kZ>(M group) {
              const TriangleLanes<L, kZ> test(packet, tri, group, tmax);
              live = L::mask_and_not(live, test.hit);
            });
            if (!L::any(L::mask_and(mask, live))) break;
          }
          return !L::any(live);
        });
  };
  (trace_tree(parts), ...);
  const LaneBits blocked = lanes & ~L::bits(live);
  for (LaneBits rest = lanes; rest != 0; rest &= rest - 1) {
    const int lane = std::countr_zero(rest);
    occluded[lane] = (blocked >> lane) & 1u;
  }
}

/// Rays of a batch put in an order that keeps each direction octant together (a stable
/// counting sort of their indices), so that incoherent rays still fill packets whose lanes
/// share their signs. (A template over L only to give each ISA's copy a name of its own: see
/// the top of this file.)
template <class L>
class OctantOrder {
 public:
  /// The indices `indices`, octant by octant; runs()[k] .. runs()[k + 1] is octant k's.
  std::span<const std::uint32_t> sort(std::span<const Ray> rays,
                                      std::span<const std::uint32_t> indices) {
    keys_.resize(indices.size());
    runs_.fill(0);
    for (std::size_t i = 0; i < indices.size(); ++i) {
      keys_[i] = octant_of(rays[indices[i]].direction);
      ++runs_[keys_[i] + 1u];
    }
    for (std::size_t k = 1; k < runs_.size(); ++k) runs_[k] += runs_[k - 1];
    std::array<std::uint32_t, 8> next;
    std::copy_n(runs_.begin(), 8, next.begin());
    sorted_.resize(indices.size());
    for (std::size_t i = 0; i < indices.size(); ++i) sorted_[next[keys_[i]]++] = indices[i];
    return sorted_;
  }
  const std::array<std::uint32_t, 9>& runs() const { return runs_; }

 private:
  std::vector<std::uint32_t> sorted_;
  std::vector<std::uint8_t> keys_;
  std::array<std::uint32_t, 9> runs_{};

  static std::uint8_t octant_of(const Vec3& d) {
    return std::uint8_t(std::signbit(d.x) | std::signbit(d.y) << 1 | std::signbit(d.z) << 2);
  }
};

/// Traces chunks of up to W rays of a batch: within a chunk, the lanes that share their signs
/// form a packet, and groups too small for one are traced one ray at a time.
/// trace_packet(chunk, lanes, out) answers the lanes of a packet into out[lane], trace_single(ray)
/// one ray; lanes that miss every tree's box in `boxes` get `miss`.
template <class L, class Out, class PacketFn, class SingleFn>
class ChunkTracer {
 public:
  ChunkTracer(std::span<const Ray> rays, std::span<const BBox> boxes, Out miss,
              PacketFn& trace_packet, SingleFn& trace_single)
      : rays_(rays),
        boxes_(boxes),
        miss_(miss),
        trace_packet_(trace_packet),
        trace_single_(trace_single) {}

  /// Answers the rays rays[index[lane]], lane < count, into answers()[lane].
  void trace(const GatheredRays<L>& gathered, const std::uint32_t* index, int count) {
    LaneTriage triage = chunk_.set_up(gathered, boxes_);
    for (LaneBits lanes = triage.packet; lanes != 0;) {
      const LaneBits group = chunk_.lanes_like(lanes, std::countr_zero(lanes));
      lanes &= ~group;
      if (std::popcount(group) >= kMinPacketLanes<L>)
        trace_packet_(chunk_, group, answers_);
      else
        triage.scalar |= group;
    }
    answer_outside_packets(triage, index, count);
  }

  /// Sets the chunk up and answers only its lanes that cannot join a packet: the ones that
  /// miss (with `miss`) and the ones traced singly. Returns the others, which chunk() holds.
  LaneBits triage(const GatheredRays<L>& gathered, const std::uint32_t* index, int count) {
    const LaneTriage triage = chunk_.set_up(gathered, boxes_);
    answer_outside_packets(triage, index, count);
    return triage.packet;
  }

  const PacketRays<L>& chunk() const { return chunk_; }
  const Out* answers() const { return answers_; }

 private:
  // Answers the lanes that take no packet: `miss` for those that are neither in one nor traced
  // singly, trace_single for the latter.
  void answer_outside_packets(const LaneTriage& triage, const std::uint32_t* index, int count) {
    const LaneBits traced = triage.scalar | triage.packet;
    for (int lane = 0; lane < count; ++lane)
      if (!((traced >> lane) & 1u)) answers_[lane] = miss_;
    for (LaneBits rest = triage.scalar; rest != 0; rest &= rest - 1) {
      const int lane = std::countr_zero(rest);
      answers_[lane] = trace_single_(rays_[index[lane]]);
    }
  }

  std::span<const Ray> rays_;
  std::span<const BBox> boxes_;
  Out miss_;
  PacketFn& trace_packet_;
  SingleFn& trace_single_;
  PacketRays<L> chunk_;
  Out answers_[L::kWidth];
};

/// The packet driver of both queries. The batch is read in chunks of W consecutive rays; a
/// chunk whose rays share their direction signs (primary and shadow rays, mostly) is traced
/// where it lies (ChunkTracer), and the indices of the rays of the other chunks, once most
/// chunks are such, of all the rest, go to trace_mixed(indices, tracer) at the end.
template <class L, class Out, class PacketFn, class SingleFn, class MixedFn>
void trace_in_packets(std::span<const Ray> rays, std::span<Out> answers,
                      std::span<const BBox> boxes, Out miss, PacketFn&& trace_packet,
                      SingleFn&& trace_single, MixedFn&& trace_mixed) {
  constexpr int W = L::kWidth;
  ChunkTracer<L, Out, std::remove_reference_t<PacketFn>, std::remove_reference_t<SingleFn>> tracer(
      rays, boxes, miss, trace_packet, trace_single);
  thread_local std::vector<std::uint32_t> mixed;
  mixed.clear();
  const auto add_mixed = [&](std::size_t first, int count) {
    for (int k = 0; k < count; ++k) mixed.push_back(std::uint32_t(first) + std::uint32_t(k));
  };
  // Once most chunks have mixed signs the batch is incoherent: set the rest aside unread.
  std::size_t chunks = 0, mixed_chunks = 0;
  for (std::size_t first = 0; first < rays.size(); first += W) {
    const int count = int(std::min<std::size_t>(W, rays.size() - first));
    ++chunks;
    if (mixed_chunks >= 2 && 2 * mixed_chunks > chunks) {
      add_mixed(first, count);
      continue;
    }
    std::uint32_t index[W];
    for (int lane = 0; lane < W; ++lane) index[lane] = std::uint32_t(first) + std::uint32_t(lane);
    const GatheredRays<L> gathered(rays, index, count);
    if (gathered.one_octant()) {
      tracer.trace(gathered, index, count);
      std::copy_n(tracer.answers(), count, answers.begin() + std::ptrdiff_t(first));
    } else {
      ++mixed_chunks;
      add_mixed(first, count);
    }
  }
  if (!mixed.empty()) trace_mixed(std::span<const std::uint32_t>(mixed), tracer);
}

/// trace_mixed for nearest hits: the rays in packets of one direction octant each.
template <class L, class Out, class Tracer>
void trace_by_octant(std::span<const Ray> rays, std::span<Out> answers,
                     std::span<const std::uint32_t> mixed, Tracer& tracer) {
  constexpr auto W = std::uint32_t(L::kWidth);
  thread_local OctantOrder<L> order;
  const std::span<const std::uint32_t> sorted = order.sort(rays, mixed);
  for (std::size_t octant = 0; octant < 8; ++octant)
    for (std::uint32_t first = order.runs()[octant]; first < order.runs()[octant + 1]; first += W) {
      const int count = int(std::min(W, order.runs()[octant + 1] - first));
      const std::uint32_t* index = sorted.data() + first;
      tracer.trace(GatheredRays<L>(rays, index, count), index, count);
      for (int lane = 0; lane < count; ++lane) answers[index[lane]] = tracer.answers()[lane];
    }
}

/// intersect_triangles over a batch, in packets where the rays allow.
template <class L, class Nodes, class Triangles>
void intersect_packets(const Nodes& nodes, const BBox& bounds, const Triangles& triangles,
                       std::span<const Ray> rays, std::span<Hit> hits) {
  const TreePart<Nodes, Triangles> tree{nodes, triangles};
  trace_in_packets<L>(
      rays, hits, std::span(&bounds, 1), Hit{},
      [&](const PacketRays<L>& chunk, LaneBits lanes, Hit* out) {
        trace_nearest<L>(chunk, lanes, out, tree);
      },
      [&](const Ray& ray) { return intersect_triangles(nodes, bounds, triangles, ray); },
      [&](std::span<const std::uint32_t> mixed, auto& tracer) {
        trace_by_octant<L>(rays, hits, mixed, tracer);
      });
}

/// intersect_after_still (still_part.hpp) over a batch, in packets where the rays allow: each
/// packet traces the still tree, then the given one.
template <class L, class Nodes, class Triangles>
void intersect_packets(const StillPart& still, const Nodes& nodes, const BBox& bounds,
                       const Triangles& triangles, std::span<const Ray> rays, std::span<Hit> hits) {
  const RenamedTriangles<Triangles> renamed{triangles, still.moving_names};
  const TreePart<BihTree, GatheredTriangles> first{still.tree, still.triangles};
  const TreePart<Nodes, RenamedTriangles<Triangles>> second{nodes, renamed};
  const BBox boxes[] = {still.tree.bounds, bounds};
  trace_in_packets<L>(
      rays, hits, boxes, Hit{},
      [&](const PacketRays<L>& chunk, LaneBits lanes, Hit* out) {
        trace_nearest<L>(chunk, lanes, out, first, second);
      },
      [&](const Ray& ray) { return intersect_after_still(still, nodes, bounds, triangles, ray); },
      [&](std::span<const std::uint32_t> mixed, auto& tracer) {
        trace_by_octant<L>(rays, hits, mixed, tracer);
      });
}

}  // namespace bihrt::simd
