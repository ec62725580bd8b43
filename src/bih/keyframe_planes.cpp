#include "bihrt/bih/keyframe_planes.hpp"

#include <array>

#include "bihrt/bbox.hpp"

namespace bihrt {

namespace {

struct KeyframeBoxes {
  BBox first, second;
};

class PlaneFitter {
 public:
  PlaneFitter(BihTree& tree, std::span<const Face> faces, const VertexBounds& first,
              const VertexBounds& second, std::vector<SecondKeyframePlanes>& second_planes)
      : tree_(tree), faces_(faces), first_(first), second_(second), second_planes_(second_planes) {}

  // The boxes of the subtree's triangles at both keyframes; sets its inner nodes' planes.
  KeyframeBoxes fit(std::uint32_t index) {
    BihNode& node = tree_.nodes[index];
    if (node.is_leaf()) return leaf_boxes(node);
    const KeyframeBoxes left = fit(node.left_child());
    const KeyframeBoxes right = fit(node.right_child());
    const int axis = node.axis();
    // An empty child's box is empty: its plane comes out infinite, as a cut's must.
    node = BihNode::inner(axis, node.left_child(), left.first.max[axis], right.first.min[axis]);
    second_planes_[index] = {left.second.max[axis], right.second.min[axis]};
    return {BBox(left.first).extend(right.first), BBox(left.second).extend(right.second)};
  }

 private:
  KeyframeBoxes leaf_boxes(const BihNode& leaf) const {
    KeyframeBoxes boxes;
    for (std::uint32_t slot = leaf.first_prim(); slot < leaf.first_prim() + leaf.prim_count();
         ++slot) {
      const Face& face = faces_[tree_.prim_ids[slot]];
      boxes.first.extend(first_.triangle_box(face));
      boxes.second.extend(second_.triangle_box(face));
    }
    return boxes;
  }

  BihTree& tree_;
  std::span<const Face> faces_;
  VertexBounds first_, second_;
  std::vector<SecondKeyframePlanes>& second_planes_;
};

}  // namespace

void fit_keyframe_planes(BihTree& tree, std::span<const Face> faces, const VertexBounds& first,
                         const VertexBounds& second,
                         std::vector<SecondKeyframePlanes>& second_planes) {
  second_planes.assign(tree.node_slots, {});
  if (tree.node_count == 0) return;
  PlaneFitter(tree, faces, first, second, second_planes).fit(0);
}

}  // namespace bihrt
