#include "bihrt/bih/frame_build.hpp"

#include <algorithm>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "key_sort.hpp"
#include "scratch_growth.hpp"
#include "sorted_build.hpp"

namespace bihrt {

namespace {

constexpr std::size_t kGrain = 8192;

BBox box_of(const TriangleVertices& v) {
  return BBox::of_point(v.a).extend(v.b).extend(v.c);
}

TriangleVertices vertices_of(const Face& f, std::span<const Vec3> positions) {
  return {positions[f[0]], positions[f[1]], positions[f[2]]};
}

/// The vertices of the triangle in leaf slot `slot` of `tree`, at the frame's positions.
TriangleVertices slot_vertices(std::span<const Face> faces, std::span<const Vec3> positions,
                               const BihTree& tree, std::uint32_t slot) {
  return vertices_of(faces[tree.prim_ids[slot]], positions);
}

/// The ref of triangle `index` with its key: the one definition eager's and lazy's builds
/// share, which keeps their trees equal node for node. Always inlined: as a call, each ref went
/// through memory, and eager, which keeps only the key, still stored the whole box.
[[gnu::always_inline]] inline PrimRef keyed_triangle_ref(std::span<const Face> faces,
                                                         const BlendedFrame& frame,
                                                         std::uint32_t index) {
  PrimRef ref = triangle_ref(faces[index], frame.positions, index);
  ref.key = frame.grid.key(ref);
  return ref;
}

/// The box of the triangles, for meshes with vertices that belong to no triangle.
BBox triangle_bounds(std::span<const Face> faces, std::span<const Vec3> positions) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, faces.size(), kGrain), BBox{},
      [&](const auto& r, BBox box) {
        for (std::size_t i = r.begin(); i < r.end(); ++i)
          box.extend(box_of(vertices_of(faces[i], positions)));
        return box;
      },
      [](BBox a, const BBox& b) { return a.extend(b); });
}

/// SortedBuild's source straight from the frame's mesh: a leaf slot gets the triangle's id and
/// its three vertices, and the box comes from those vertices.
class FrameSource {
 public:
  FrameSource(std::span<const Face> faces, const BlendedFrame& frame, BihTree& tree,
              std::span<TriangleVertices> triangles)
      : faces_(faces), frame_(frame), tree_(tree), triangles_(triangles) {}

  PrimRef ref(std::uint32_t index) const { return keyed_triangle_ref(faces_, frame_, index); }
  void prefetch(std::uint32_t index) const {
    const Face& f = faces_[index];
    __builtin_prefetch(&f);
  }
  BBox fill_slot(std::uint32_t slot, std::uint32_t index) {
    tree_.prim_ids[slot] = index;
    triangles_[slot] = vertices_of(faces_[index], frame_.positions);
    return box_of(triangles_[slot]);
  }
  void fill_slots_by_id(std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t slot = begin; slot < end; ++slot)
      triangles_[slot] = slot_vertices(faces_, frame_.positions, tree_, slot);
  }

 private:
  std::span<const Face> faces_;
  const BlendedFrame& frame_;
  BihTree& tree_;
  std::span<TriangleVertices> triangles_;
};

/// Any other heuristic: refs, the general build, then the triangles in leaf order.
void build_from_refs(std::span<const Face> faces, const BlendedFrame& frame,
                     const BihConfig& config, BihTree& tree, BihBuildScratch& scratch,
                     std::vector<TriangleVertices>& triangles) {
  std::vector<PrimRef> refs;
  make_prim_refs(faces, frame.positions, refs);
  build_bih(refs, config, tree, scratch);
  triangles.resize(tree.prim_ids.size());
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, triangles.size(), kGrain), [&](const auto& r) {
        for (std::size_t i = r.begin(); i < r.end(); ++i)
          triangles[i] = slot_vertices(faces, frame.positions, tree, std::uint32_t(i));
      });
}

/// Appends the subtree at `index` to `order`: its leaves to `order.leaves` in the tree's order,
/// its inner nodes to `order.inner` in post-order.
void append_subtree(const BihTree& tree, std::uint32_t index, RefitOrder& order) {
  const BihNode node = tree.nodes[index];
  if (node.is_leaf()) {
    order.leaves.push_back(index);
    return;
  }
  append_subtree(tree, node.left_child(), order);
  append_subtree(tree, node.right_child(), order);
  order.inner.push_back(index);
}

/// The subtree at `index`, `depth` levels down, into `order`: one task at kTaskDepth, the
/// nodes above it into `top`.
void order_subtree(const BihTree& tree, std::uint32_t index, std::uint32_t depth,
                   RefitOrder& order) {
  const BihNode node = tree.nodes[index];
  if (depth == RefitOrder::kTaskDepth) {
    RefitOrder::Task task;
    task.leaves.begin = std::uint32_t(order.leaves.size());
    task.inner.begin = std::uint32_t(order.inner.size());
    append_subtree(tree, index, order);
    task.leaves.end = std::uint32_t(order.leaves.size());
    task.inner.end = std::uint32_t(order.inner.size());
    std::stable_partition(order.leaves.begin() + task.leaves.begin, order.leaves.end(),
                          [&](std::uint32_t leaf) { return tree.nodes[leaf].prim_count() == 0; });
    order.tasks.push_back(task);
    return;
  }
  if (!node.is_leaf()) {
    order_subtree(tree, node.left_child(), depth + 1, order);
    order_subtree(tree, node.right_child(), depth + 1, order);
  }
  order.top.push_back(index);
}

/// The RefitOrder of `tree`, whose leaf slots hold triangles of `faces`.
void make_refit_order(const BihTree& tree, std::span<const Face> faces, RefitOrder& order) {
  order_subtree(tree, 0, 0, order);
  order.slot_faces.resize(tree.prim_ids.size());
  for (std::size_t slot = 0; slot < tree.prim_ids.size(); ++slot)
    order.slot_faces[slot] = faces[tree.prim_ids[slot]];
}

/// One node of refit_frame_bih()'s sweeps, its children already refitted.
class Refit {
 public:
  Refit(std::span<const Face> slot_faces, const BlendedFrame& frame, BihTree& tree,
        std::span<TriangleVertices> triangles, std::span<NodeFacts> facts, bool regather)
      : slot_faces_(slot_faces),
        frame_(frame),
        tree_(tree),
        triangles_(triangles),
        facts_(facts),
        regather_(regather) {}

  /// Refits node `index` from its children's facts (or a leaf from its triangles), leaves its
  /// own facts, and returns its term of the looseness sum (refit_frame_bih()).
  double node(std::uint32_t index) {
    const BihNode node = tree_.nodes[index];
    return node.is_leaf() ? leaf(index, node) : inner(index, node);
  }

  /// One task of the order: its leaves, then its inner nodes. Returns the sum of their terms.
  double task(const RefitOrder& order, const RefitOrder::Task& task) {
    double looseness = 0.0;
    for (std::uint32_t i = task.leaves.begin; i < task.leaves.end; ++i) {
      const std::uint32_t index = order.leaves[i];
      looseness += leaf(index, tree_.nodes[index]);
    }
    for (std::uint32_t i = task.inner.begin; i < task.inner.end; ++i) {
      const std::uint32_t index = order.inner[i];
      looseness += inner(index, tree_.nodes[index]);
    }
    return looseness;
  }

  /// node() over `indices` in turn: the sum of their terms.
  double sweep(std::span<const std::uint32_t> indices) {
    double looseness = 0.0;
    for (const std::uint32_t index : indices) looseness += node(index);
    return looseness;
  }

 private:
  double inner(std::uint32_t index, const BihNode& node) {
    const NodeFacts& left = facts_[node.left_child()];
    const NodeFacts& right = facts_[node.right_child()];
    const int axis = node.axis();
    tree_.nodes[index] =
        BihNode::inner(axis, node.left_child(), left.box.max[axis], right.box.min[axis]);
    // A cut (empty_space_cuts.hpp) has its kept child's box: counting it would make the
    // measure depend on how many cuts the last frame made, when it is meant to tell how far
    // the built tree has loosened.
    const bool cut = node.is_cut();
    NodeFacts& facts = facts_[index];
    facts = {united(left.box, right.box), left.triangles + right.triangles,
             std::max(left.height, right.height) + (cut ? 0 : 1)};
    return cut ? 0.0 : facts.box.half_area();
  }

  double leaf(std::uint32_t index, const BihNode& node) {
    BBox box;
    for (std::uint32_t slot = node.first_prim(); slot < node.first_prim() + node.prim_count();
         ++slot) {
      if (regather_) triangles_[slot] = vertices_of(slot_faces_[slot], frame_.positions);
      box.extend(box_of(triangles_[slot]));
    }
    facts_[index] = {box, node.prim_count(), 0};
    return double(node.prim_count()) * box.half_area();
  }

  std::span<const Face> slot_faces_;
  const BlendedFrame& frame_;
  BihTree& tree_;
  std::span<TriangleVertices> triangles_;
  std::span<NodeFacts> facts_;
  bool regather_;
};

}  // namespace

void BlendedFrame::blend(const Animation& animation, float time) {
  positions.resize(animation.vertex_count());
  bounds = animation.blend_positions(time, positions);
  if (!animation.uses_every_vertex()) bounds = triangle_bounds(animation.faces(), positions);
  grid = GlobalGrid(bounds);
}

RefsSummary make_keyed_prim_refs(std::span<const Face> faces, const BlendedFrame& frame,
                                 std::vector<PrimRef>& out) {
  out.resize(faces.size());
  // Unions, ORs and ANDs come out the same in any order: the summary does not depend on how
  // the range is split among the threads.
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, faces.size(), kGrain), RefsSummary{},
      [&](const auto& r, RefsSummary summary) {
        for (std::size_t i = r.begin(); i < r.end(); ++i)
          summary.add(out[i] = keyed_triangle_ref(faces, frame, std::uint32_t(i)));
        return summary;
      },
      [](RefsSummary a, const RefsSummary& b) { return a.merge(b); });
}

void build_frame_bih(std::span<const Face> faces, const BlendedFrame& frame,
                     const BihConfig& config, BihTree& tree, BihBuildScratch& scratch,
                     std::vector<TriangleVertices>& triangles) {
  if (config.heuristic != SplitHeuristic::kGlobal)
    return build_from_refs(faces, frame, config, tree, scratch, triangles);
  detail::start_tree(faces.size(), frame.bounds, config, tree);
  triangles.resize(faces.size());
  if (faces.empty()) return;
  // The only pass over the triangles before the leaves: one key each.
  scratch.items.resize(faces.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, faces.size(), kGrain), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      const auto index = std::uint32_t(i);
      scratch.items[i] = detail::keyed_index(keyed_triangle_ref(faces, frame, index).key, index);
    }
  });
  FrameSource source(faces, frame, tree, triangles);
  detail::sort_and_build(scratch, source, config, frame.grid, tree);
}

double refit_frame_bih(std::span<const Face> faces, const BlendedFrame& frame, BihTree& tree,
                       std::span<TriangleVertices> triangles, BihBuildScratch& scratch,
                       bool regather, RefitOrder* order) {
  tree.bounds = frame.bounds;
  if (tree.prim_ids.empty()) return 0.0;
  detail::grow_with_headroom(scratch.node_facts, tree.node_slots);
  RefitOrder own_order;
  if (order == nullptr) order = &own_order;
  if (order->empty()) make_refit_order(tree, faces, *order);
  Refit refit(order->slot_faces, frame, tree, triangles, scratch.node_facts, regather);
  // Each task's sum apart, then added in order: the same looseness in every run.
  std::vector<double> task_sums(order->tasks.size());
  tbb::parallel_for(std::size_t(0), order->tasks.size(),
                    [&](std::size_t k) { task_sums[k] = refit.task(*order, order->tasks[k]); });
  double looseness = 0.0;
  for (const double sum : task_sums) looseness += sum;
  looseness += refit.sweep(order->top);
  const double root_area = scratch.node_facts[0].box.half_area();
  return root_area > 0.0 ? looseness / root_area : 0.0;
}

}  // namespace bihrt
