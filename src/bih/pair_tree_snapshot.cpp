#include "bihrt/bih/pair_tree_snapshot.hpp"

#include <tbb/parallel_for.h>

namespace bihrt {

namespace {

// Items per parallel task: a few microseconds of blending each.
constexpr std::size_t kGrain = 4096;

template <class Body>
void for_each_index(std::size_t count, Body&& body) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, kGrain), [&](const auto& range) {
    for (std::size_t i = range.begin(); i < range.end(); ++i) body(i);
  });
}

}  // namespace

void PairTreeSnapshot::take(const BlendedPlaneNodes& nodes, const BlendedTriangles& triangles,
                            const KeyframeTime& at) {
  blend_nodes(nodes);
  blend_triangles(triangles);
  at_ = at;
}

void PairTreeSnapshot::blend_nodes(const BlendedPlaneNodes& nodes) {
  tree_.nodes.resize(nodes.tree.node_slots);
  tree_.node_slots = nodes.tree.node_slots;
  tree_.node_count = nodes.tree.node_count;
  tree_.bounds = nodes.tree.bounds;
  for_each_index(tree_.node_slots, [&](std::size_t i) {
    tree_.nodes[i] = nodes.node(static_cast<std::uint32_t>(i));
  });
}

void PairTreeSnapshot::blend_triangles(const BlendedTriangles& triangles) {
  // Blending each vertex in order, then gathering three per slot, reads the keyframes once in
  // sequence; blending per slot would fetch both keyframes' copies of every vertex at random,
  // six times as many scattered reads. The blend is the same lerp, so the same floats.
  const std::size_t vertex_count = triangles.start.size();
  vertices_.resize(vertex_count);
  for_each_index(vertex_count, [&](std::size_t v) {
    vertices_[v] = lerp(triangles.start[v], triangles.end[v], triangles.t);
  });
  triangles_.resize(triangles.prim_ids.size());
  for_each_index(triangles_.size(), [&](std::size_t slot) {
    const Face& face = triangles.faces[triangles.prim_ids[slot]];
    triangles_[slot] = {vertices_[face[0]], vertices_[face[1]], vertices_[face[2]]};
  });
}

}  // namespace bihrt
