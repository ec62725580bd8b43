// Stream traversal of a BIH for incoherent any-hit rays (ambient occlusion): all the rays of a
// batch walk the tree together as one list of (ray, segment) entries, which each node splits
// into its two children's lists, W entries at a time; at a leaf, each triangle is tested
// against W of the leaf's rays at once (Barringer & Akenine-Möller 2014, "Dynamic Ray Stream
// Traversal", for the idea). A packet of such rays keeps few lanes busy: its lanes part after a
// few nodes (4 of 16 per node step and 1.8 per leaf on the hand's occlusion rays), while a
// list's entries at a node are the rays that really reach it, as many as there are.
//
// Why the order does not matter: an any-hit ray is blocked if some leaf it reaches holds a
// triangle hit in (tmin, tmax), and which leaves it reaches is fixed by its segment clipped at
// each node on the way down. Each child's segment here is the one the scalar traversal
// (traverse_bih) computes, with the same operations; so every ray reaches the leaves that the
// scalar traversal would reach if it never stopped early, and is blocked exactly when the scalar
// query says so, though the leaves come in the tree's left-to-right order, not front to back.
// A ray leaves every list once blocked (its bound becomes -infinity).
//
// The rays are kept sorted by the axis their watertight shear maps to z, and the lists keep
// their order, so the W rays a leaf tests together mostly share one triangle test.
//
// The any-hit batch kernels (occluded_packets) are here too: coherent chunks go through
// packets, the mixed rays through the stream. Like packet_traversal.hpp, this file is included
// only by the per-ISA translation units, and everything in it is a template over the lanes.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cstdint>
#include <span>
#include <vector>

#include "packet_traversal.hpp"

namespace bihrt::simd {

/// The rays of one chunk of a stream, lane by lane: what TriangleLanes reads of a Packet.
template <class L>
struct StreamLanes {
  using F = typename L::Float;
  F origin[3], shear[3], tmin;
};

/// Where the lanes `mask` go at an inner node, each its own way: into which children, and with
/// which segments, clipped as traverse_bih clips them (moving up the axis a ray leaves the left
/// child at t_left and enters the right one at t_right; moving down it is the other way round).
template <class L>
struct ChildSegments {
  using F = typename L::Float;
  using M = typename L::Mask;
  M to_left, to_right;
  F left_near, left_far, right_near, right_far;

  /// `origin` and `inv_dir`: the lanes' rays on the node's axis; `down`: the lanes whose ray
  /// runs down it.
  ChildSegments(const BihNode& node, F origin, F inv_dir, M down, F tnear, F tfar, M mask) {
    const F t_left = L::mul(L::sub(L::broadcast(node.clip_left()), origin), inv_dir);
    const F t_right = L::mul(L::sub(L::broadcast(node.clip_right()), origin), inv_dir);
    const F near_end = widen_up<L>(L::min(L::select(down, t_right, t_left), tfar));
    const F far_start = widen_down<L>(L::max(L::select(down, t_left, t_right), tnear));
    const M visit_near = L::mask_and(mask, L::less_equal(tnear, near_end));
    const M visit_far = L::mask_and(mask, L::less_equal(far_start, tfar));
    to_left = L::mask_or(L::mask_and_not(visit_near, down), L::mask_and(visit_far, down));
    to_right = L::mask_or(L::mask_and(visit_near, down), L::mask_and_not(visit_far, down));
    left_near = L::select(down, far_start, tnear);
    left_far = L::select(down, tfar, near_end);
    right_near = L::select(down, tnear, far_start);
    right_far = L::select(down, near_end, tfar);
  }
};

template <class L>
class OcclusionStream {
 public:
  using F = typename L::Float;
  using M = typename L::Mask;
  using I = typename L::Int;
  static constexpr int W = L::kWidth;

  /// Empties the stream for a new batch.
  void clear() { staged_.clear(); }

  /// Adds the lanes `lanes` of a chunk that PacketRays::set_up prepared, lane k holding ray
  /// number ray[k] of the batch.
  void add(const PacketRays<L>& chunk, LaneBits lanes, const std::uint32_t* ray) {
    for (LaneBits rest = lanes; rest != 0; rest &= rest - 1) {
      const int k = std::countr_zero(rest);
      StagedRay& s = staged_.emplace_back();
      s.ray = ray[k];
      s.shear_axis = (chunk.shear_lanes[0] >> k) & 1u   ? 0
                     : (chunk.shear_lanes[1] >> k) & 1u ? 1
                                                        : 2;
      for (int a = 0; a < 3; ++a) {
        s.origin[a] = chunk.origin[a][k];
        s.inv_dir[a] = chunk.inv_dir[a][k];
        s.shear[a] = chunk.shear[a][k];
      }
      s.tmin = chunk.tmin[k];
      s.tmax = chunk.tmax[k];
      for (int tree = 0; tree < kMaxTrees; ++tree) {
        s.tnear[tree] = chunk.tnear[tree][k];
        s.tfar[tree] = chunk.tfar[tree][k];
      }
    }
  }

  /// Lays the added rays out for traversal, sorted by shear axis. Call once all are added.
  void finish() {
    const std::size_t n = staged_.size();
    std::array<std::uint32_t, 4> start{};
    for (const StagedRay& s : staged_) ++start[s.shear_axis + 1u];
    for (int k = 1; k < 4; ++k) start[k] += start[k - 1];
    std::copy_n(start.begin() + 1, 3, axis_end_.begin());
    // Room past the end for the lanes of a last, partial chunk.
    for (auto* v :
         {&origin_[0], &origin_[1], &origin_[2], &inv_dir_[0], &inv_dir_[1], &inv_dir_[2], &bound_})
      v->resize(n + W);
    record_.resize(8 * (n + W));
    ray_.resize(n);
    for (auto& v : tnear_) v.resize(n);
    for (auto& v : tfar_) v.resize(n);
    for (const StagedRay& s : staged_) {
      const std::uint32_t slot = start[s.shear_axis]++;
      ray_[slot] = s.ray;
      float* record = &record_[8 * std::size_t(slot)];
      for (int a = 0; a < 3; ++a) {
        origin_[a][slot] = s.origin[a];
        inv_dir_[a][slot] = s.inv_dir[a];
        record[a] = s.origin[a];
        record[3 + a] = s.shear[a];
      }
      record[6] = s.tmin;
      record[7] = 0.0f;
      bound_[slot] = s.tmax;
      for (int tree = 0; tree < kMaxTrees; ++tree) {
        tnear_[tree][slot] = s.tnear[tree];
        tfar_[tree][slot] = s.tfar[tree];
      }
    }
    size_ = std::uint32_t(n);
  }

  /// Traces the rays not yet blocked through tree number `tree` of the scene (the tree whose
  /// box PacketRays::set_up clipped them to as that tree), and sets occluded[ray] for each ray
  /// it blocks.
  template <class Nodes, class Triangles>
  void trace(int tree, const TreePart<Nodes, Triangles>& part, std::span<std::uint8_t> occluded) {
    std::uint32_t count = start_list(tree);
    if (count == 0) return;
    std::uint32_t begin = 0, index = 0;
    struct Deferred {
      std::uint32_t node, begin, count;
    };
    Deferred stack[kMaxTraversalDepth];
    int top = 0;
    for (;;) {
      if (count <= std::uint32_t(W)) {
        // Few enough for one register: on from here as one packet, without the lists.
        trace_lanes(part, index, begin, count, occluded);
      } else if (const BihNode node = part.nodes.node(index); !node.is_leaf()) {
        const auto [left, right] = split(node, begin, count);
        if (left.count != 0 && right.count != 0) {
          assert(top < int(kMaxTraversalDepth));  // one deferred child per level
          stack[top++] = {node.right_child(), right.begin, right.count};
        }
        if (left.count != 0) {
          index = node.left_child();
          begin = left.begin;
          count = left.count;
          continue;
        }
        if (right.count != 0) {
          index = node.right_child();
          begin = right.begin;
          count = right.count;
          continue;
        }
      } else if (node.prim_count() > 0) {
        test_leaf(part.triangles, node.first_prim(), node.prim_count(), begin, count, occluded);
      }
      if (top == 0) return;
      const Deferred& next = stack[--top];
      index = next.node;
      begin = next.begin;
      count = next.count;
      // Lists past the resumed one belonged to subtrees already done.
      end_ = begin + count;
    }
  }

 private:
  struct StagedRay {
    std::uint32_t ray;
    int shear_axis;
    float origin[3], inv_dir[3], shear[3], tmin, tmax;
    float tnear[kMaxTrees], tfar[kMaxTrees];
  };
  struct List {
    std::uint32_t begin, count;
  };

  // The entries of every list: a slot (the ray's place in the stream's arrays) and its segment.
  std::vector<std::uint32_t> entry_slot_;
  std::vector<float> entry_near_, entry_far_;
  std::uint32_t end_ = 0;  // the lists in use end here

  std::vector<StagedRay> staged_;
  std::uint32_t size_ = 0;
  std::array<std::uint32_t, 3> axis_end_{};  // slots [axis_end_[k - 1], axis_end_[k]) shear k to z
  std::vector<float> origin_[3], inv_dir_[3];
  std::vector<float> record_;  // per slot: origin, shear, tmin (and a pad), for the leaf tests
  std::vector<float> bound_;   // per slot: tmax, or -infinity once blocked
  std::vector<std::uint32_t> ray_;
  std::vector<float> tnear_[kMaxTrees], tfar_[kMaxTrees];

  static M first_lanes(std::uint32_t n) {
    return L::from_bits(n >= std::uint32_t(W) ? (LaneBits(1) << W) - 1 : (LaneBits(1) << n) - 1);
  }

  // Makes room for lists up to `end` entries, with a chunk's worth to spare for full stores.
  void reserve_entries(std::uint32_t end) {
    const std::size_t needed = std::size_t(end) + W;
    if (entry_slot_.size() >= needed) return;
    const std::size_t size = std::max(needed, 2 * entry_slot_.size());
    entry_slot_.resize(size);
    entry_near_.resize(size);
    entry_far_.resize(size);
  }

  // The first list: the rays not yet blocked that reach the tree's box before their bound (as
  // TreeEntry takes a packet's lanes into a tree).
  std::uint32_t start_list(int tree) {
    reserve_entries(size_);
    std::uint32_t count = 0;
    for (std::uint32_t slot = 0; slot < size_; ++slot) {
      const float bound = bound_[slot], tnear = tnear_[tree][slot], tfar = tfar_[tree][slot];
      if (!(tnear <= tfar) || tnear > bound) continue;
      entry_slot_[count] = slot;
      entry_near_[count] = tnear;
      entry_far_[count] = tfar < bound ? tfar : bound;
      ++count;
    }
    end_ = count;
    return count;
  }

  // Appends the lanes `lanes` of (slots, tnear, tfar) to the list at `at`; returns how many.
  std::uint32_t append(std::uint32_t at, M lanes, I slots, F tnear, F tfar) {
    L::store_int_unaligned(&entry_slot_[at], L::compress_int(lanes, slots));
    L::store_unaligned(&entry_near_[at], L::compress(lanes, tnear));
    L::store_unaligned(&entry_far_[at], L::compress(lanes, tfar));
    return std::uint32_t(std::popcount(L::bits(lanes)));
  }

  // Splits the list [begin, begin + count) at an inner node into its children's lists, with the
  // segments traverse_bih gives each ray there. Rays blocked since the list was made drop out.
  std::pair<List, List> split(const BihNode& node, std::uint32_t begin, std::uint32_t count) {
    // The left child's list goes at end_, the right one's after room for all of them.
    reserve_entries(end_ + 2 * count + W);
    List left{end_, 0}, right{end_ + count + W, 0};
    const int axis = node.axis();
    const F zero = L::broadcast(0.0f), blocked_bound = L::broadcast(-kInfinity);
    for (std::uint32_t i = 0; i < count; i += W) {
      const I slots =
          L::select_int(first_lanes(count - i), L::load_int_unaligned(&entry_slot_[begin + i]),
                        L::broadcast_int(0));
      const M present = L::mask_and(first_lanes(count - i),
                                    L::less(blocked_bound, L::gather(bound_.data(), slots)));
      const F inv_dir = L::gather(inv_dir_[axis].data(), slots);
      const ChildSegments<L> to(node, L::gather(origin_[axis].data(), slots), inv_dir,
                                L::less(inv_dir, zero), L::load_unaligned(&entry_near_[begin + i]),
                                L::load_unaligned(&entry_far_[begin + i]), present);
      left.count += append(left.begin + left.count, to.to_left, slots, to.left_near, to.left_far);
      right.count +=
          append(right.begin + right.count, to.to_right, slots, to.right_near, to.right_far);
    }
    end_ = right.begin + right.count;
    return {left, right};
  }

  // Up to W entries of a list in lanes, with their rays' fields for the triangle test.
  struct LaneChunk {
    I slots;
    M open;  // the lanes that hold a ray not yet blocked
    F bound;
    StreamLanes<L> rays;
    M by_axis[3];  // the lanes whose shear maps axis k to z
  };

  LaneChunk load_chunk(const std::uint32_t* slot, int lanes) const {
    const M present = first_lanes(std::uint32_t(lanes));
    LaneChunk chunk;
    chunk.slots = L::select_int(present, L::load_int_unaligned(slot), L::broadcast_int(0));
    chunk.bound = L::gather(bound_.data(), chunk.slots);
    chunk.open = L::mask_and(present, L::less(L::broadcast(-kInfinity), chunk.bound));
    F fields[8];
    load_rows_transposed<L>(
        lanes, [&](int k) { return &record_[8 * std::size_t(slot[k])]; }, fields);
    for (int a = 0; a < 3; ++a) {
      chunk.rays.origin[a] = fields[a];
      chunk.rays.shear[a] = fields[3 + a];
    }
    chunk.rays.tmin = fields[6];
    const M axis_x = L::less_unsigned(chunk.slots, L::broadcast_int(axis_end_[0]));
    const M below_z = L::less_unsigned(chunk.slots, L::broadcast_int(axis_end_[1]));
    chunk.by_axis[0] = axis_x;
    chunk.by_axis[1] = L::mask_and_not(below_z, axis_x);
    chunk.by_axis[2] = L::mask_and_not(present, below_z);
    return chunk;
  }

  // The lanes of `lanes` (rays slot[lane]) whose rays hit one of the triangles first .. first +
  // count: triangle by triangle against the lanes, or, where few lanes reach a leaf of many
  // triangles, ray by ray against the triangles in lanes (cheaper_ray_by_ray decides, as for
  // a packet).
  template <class Triangles>
  M lanes_blocked(const LaneChunk& chunk, const std::uint32_t* slot, M lanes,
                  const Triangles& triangles, std::uint32_t first, std::uint32_t count) const {
    if (cheaper_ray_by_ray<L>(chunk.by_axis, lanes, count)) {
      const auto ray_hits = [&](int lane, const LeafLanes<L>& leaf) {
        const float* record = &record_[8 * std::size_t(slot[lane])];
        return ray_hits_leaf<L>(RayInLanes<L>(record, record + 3, record[6]),
                                L::broadcast(bound_[slot[lane]]), shear_axis(slot[lane]), leaf);
      };
      return L::from_bits(lanes_hitting_leaf<L>(L::bits(lanes), triangles, first, count, ray_hits));
    }
    M open = lanes, blocked = L::from_bits(0);
    const auto test = [&]<int kZ>(const LeafTriangle& tri) {
      const M group = L::mask_and(open, chunk.by_axis[kZ]);
      if (!L::any(group)) return;
      const M hit = TriangleLanes<L, kZ>(chunk.rays, tri, group, chunk.bound).hit;
      blocked = L::mask_or(blocked, hit);
      open = L::mask_and_not(open, hit);
    };
    for (std::uint32_t t = first; t < first + count && L::any(open); ++t) {
      const LeafTriangle tri = triangles(t);
      test.template operator()<0>(tri);
      test.template operator()<1>(tri);
      test.template operator()<2>(tri);
    }
    return blocked;
  }

  // The axis the watertight shear of the ray in `slot` maps to z.
  int shear_axis(std::uint32_t slot) const {
    return slot < axis_end_[0] ? 0 : slot < axis_end_[1] ? 1 : 2;
  }

  void mark_blocked(const std::uint32_t* slot, M blocked, std::span<std::uint8_t> occluded) {
    for (LaneBits rest = L::bits(blocked); rest != 0; rest &= rest - 1) {
      const std::uint32_t s = slot[std::countr_zero(rest)];
      bound_[s] = -kInfinity;
      occluded[ray_[s]] = 1;
    }
  }

  // Tests the rays of the list [begin, begin + count) against the leaf's triangles first ..
  // first + count, W rays at a time.
  template <class Triangles>
  void test_leaf(const Triangles& triangles, std::uint32_t first, std::uint32_t triangle_count,
                 std::uint32_t begin, std::uint32_t count, std::span<std::uint8_t> occluded) {
    for (std::uint32_t i = 0; i < count; i += W) {
      const std::uint32_t* slot = &entry_slot_[begin + i];
      const LaneChunk chunk = load_chunk(slot, int(std::min<std::uint32_t>(W, count - i)));
      if (!L::any(chunk.open)) continue;
      mark_blocked(slot, lanes_blocked(chunk, slot, chunk.open, triangles, first, triangle_count),
                   occluded);
    }
  }

  // The subtree at node `index` for a list of W entries or fewer, as one packet whose lanes
  // may run different ways (each lane takes its own near and far child, left before right).
  template <class Nodes, class Triangles>
  void trace_lanes(const TreePart<Nodes, Triangles>& part, std::uint32_t index, std::uint32_t begin,
                   std::uint32_t count, std::span<std::uint8_t> occluded) {
    const std::uint32_t* slot = &entry_slot_[begin];
    const LaneChunk chunk = load_chunk(slot, int(count));
    M open = chunk.open;
    if (!L::any(open)) return;
    F inv_dir[3];
    M down[3];
    for (int a = 0; a < 3; ++a) {
      inv_dir[a] = L::gather(inv_dir_[a].data(), chunk.slots);
      down[a] = L::less(inv_dir[a], L::broadcast(0.0f));
    }
    struct Entry {
      F tnear, tfar;
      M mask;
      std::uint32_t node;
    };
    Entry stack[kMaxTraversalDepth];
    int top = 0;
    F tnear = L::load_unaligned(&entry_near_[begin]), tfar = L::load_unaligned(&entry_far_[begin]);
    M mask = open, blocked = L::from_bits(0);
    for (;;) {
      BihNode node = part.nodes.node(index);
      bool reached_leaf = true;
      while (!node.is_leaf()) {
        const int axis = node.axis();
        const ChildSegments<L> to(node, chunk.rays.origin[axis], inv_dir[axis], down[axis], tnear,
                                  tfar, mask);
        if (L::any(to.to_left)) {
          if (L::any(to.to_right)) {
            assert(top < int(kMaxTraversalDepth));
            stack[top++] = {to.right_near, to.right_far, to.to_right, node.right_child()};
          }
          index = node.left_child();
          tnear = to.left_near;
          tfar = to.left_far;
          mask = to.to_left;
        } else if (L::any(to.to_right)) {
          index = node.right_child();
          tnear = to.right_near;
          tfar = to.right_far;
          mask = to.to_right;
        } else {
          reached_leaf = false;  // every lane passes through the gap between the children
          break;
        }
        node = part.nodes.node(index);
      }
      if (reached_leaf && node.prim_count() > 0) {
        const M hit = lanes_blocked(chunk, slot, L::mask_and(mask, open), part.triangles,
                                    node.first_prim(), node.prim_count());
        blocked = L::mask_or(blocked, hit);
        open = L::mask_and_not(open, hit);
        if (!L::any(open)) break;
      }
      // Resume with the last pushed entry that an open lane still reaches.
      bool resumed = false;
      while (top > 0 && !resumed) {
        const Entry& e = stack[--top];
        mask = L::mask_and(e.mask, open);
        if (!L::any(mask)) continue;
        index = e.node;
        tnear = e.tnear;
        tfar = e.tfar;
        resumed = true;
      }
      if (!resumed) break;
    }
    mark_blocked(slot, blocked, occluded);
  }
};

/// trace_mixed for any-hit queries: the rays as one stream (occlusion_stream.hpp) through each
/// tree of the scene in turn; no packet needs its lanes to share their signs.
template <class L, class Tracer, class... Parts>
void trace_stream(std::span<const Ray> rays, std::span<std::uint8_t> occluded,
                  std::span<const std::uint32_t> mixed, Tracer& tracer, const Parts&... parts) {
  constexpr auto W = std::uint32_t(L::kWidth);
  thread_local OcclusionStream<L> stream;
  stream.clear();
  for (std::uint32_t first = 0; first < mixed.size(); first += W) {
    const int count = int(std::min<std::size_t>(W, mixed.size() - first));
    const std::uint32_t* index = mixed.data() + first;
    const LaneBits lanes = tracer.triage(GatheredRays<L>(rays, index, count), index, count);
    for (int lane = 0; lane < count; ++lane)
      occluded[index[lane]] = ((lanes >> lane) & 1u) ? 0 : tracer.answers()[lane];
    stream.add(tracer.chunk(), lanes, index);
  }
  stream.finish();
  int tree = 0;
  (stream.trace(tree++, parts, occluded), ...);
}

/// occluded_triangles over a batch, in packets where the rays allow.
template <class L, class Nodes, class Triangles>
void occluded_packets(const Nodes& nodes, const BBox& bounds, const Triangles& triangles,
                      std::span<const Ray> rays, std::span<std::uint8_t> occluded) {
  const TreePart<Nodes, Triangles> tree{nodes, triangles};
  trace_in_packets<L>(
      rays, occluded, std::span(&bounds, 1), std::uint8_t{0},
      [&](const PacketRays<L>& chunk, LaneBits lanes, std::uint8_t* out) {
        trace_any<L>(chunk, lanes, out, tree);
      },
      [&](const Ray& ray) {
        return std::uint8_t(occluded_triangles(nodes, bounds, triangles, ray) ? 1 : 0);
      },
      [&](std::span<const std::uint32_t> mixed, auto& tracer) {
        trace_stream<L>(rays, occluded, mixed, tracer, tree);
      });
}

/// occluded_after_still (still_part.hpp) over a batch, in packets where the rays allow: the
/// lanes that the still tree leaves open go on to the given one.
template <class L, class Nodes, class Triangles>
void occluded_packets(const StillPart& still, const Nodes& nodes, const BBox& bounds,
                      const Triangles& triangles, std::span<const Ray> rays,
                      std::span<std::uint8_t> occluded) {
  const TreePart<BihTree, GatheredTriangles> first{still.tree, still.triangles};
  const TreePart<Nodes, Triangles> second{nodes, triangles};
  const BBox boxes[] = {still.tree.bounds, bounds};
  trace_in_packets<L>(
      rays, occluded, boxes, std::uint8_t{0},
      [&](const PacketRays<L>& chunk, LaneBits lanes, std::uint8_t* out) {
        trace_any<L>(chunk, lanes, out, first, second);
      },
      [&](const Ray& ray) {
        return std::uint8_t(occluded_after_still(still, nodes, bounds, triangles, ray) ? 1 : 0);
      },
      [&](std::span<const std::uint32_t> mixed, auto& tracer) {
        trace_stream<L>(rays, occluded, mixed, tracer, first, second);
      });
}

}  // namespace bihrt::simd
