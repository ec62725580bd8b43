// The lazy tree's buckets (key_buckets.hpp) against what they stand in for: every split they
// read from their table must be the split that partitioning the node's refs makes, the same
// child ranges, planes, key bits, boxes and regions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "bihrt/bih/global_grid.hpp"
#include "bihrt/bih/key_buckets.hpp"
#include "bihrt/bih/node_split.hpp"
#include "bihrt/bih/prim_ref.hpp"
#include "test_scenes.hpp"

namespace bihrt {
namespace {

void expect_same_task(const NodeTask& got, const NodeTask& want) {
  EXPECT_EQ(got.begin, want.begin);
  EXPECT_EQ(got.end, want.end);
  EXPECT_EQ(got.key_or, want.key_or);
  EXPECT_EQ(got.key_and, want.key_and);
  EXPECT_EQ(got.region, want.region);
  EXPECT_EQ(got.depth, want.depth);
  EXPECT_EQ(got.box, want.box);
}

struct KeyedRefs {
  std::vector<PrimRef> refs;
  GlobalGrid grid;
  NodeTask root;
};

KeyedRefs keyed_refs(std::span<const Face> faces, std::span<const Vec3> positions) {
  KeyedRefs keyed;
  make_prim_refs(faces, positions, keyed.refs);
  const BBox bounds = bounds_of(keyed.refs);
  keyed.grid = GlobalGrid(bounds);
  assign_keys(keyed.refs, keyed.grid);
  keyed.root = root_task(keyed.refs, bounds);
  return keyed;
}

KeyedRefs keyed_refs(const Animation& animation) {
  return keyed_refs(animation.faces(), animation.keyframe(0));
}

/// Compares the buckets' split of every node they split below `task` with a partition of
/// `partitioned` (the layout's copy); returns how many nodes it compared.
int compare_splits(const KeyBuckets& buckets, std::vector<PrimRef>& partitioned,
                   const GlobalGrid& grid, const NodeTask& task) {
  // Leaves of one triangle: every split the buckets can make is compared.
  BihConfig config;
  config.max_leaf_size = 1;
  if (task.size() <= config.max_leaf_size || !buckets.splits(task)) return 0;
  const NodeSplit read = buckets.split(task, grid);
  const NodeSplit made = split_node(partitioned, task, config, grid);
  EXPECT_FALSE(read.is_leaf);
  EXPECT_FALSE(made.is_leaf);
  EXPECT_EQ(read.axis, made.axis);
  EXPECT_EQ(read.clip_left, made.clip_left);
  EXPECT_EQ(read.clip_right, made.clip_right);
  expect_same_task(read.left, made.left);
  expect_same_task(read.right, made.right);
  return 1 + compare_splits(buckets, partitioned, grid, made.left) +
         compare_splits(buckets, partitioned, grid, made.right);
}

/// A soup whose vertices include, every few triangles, NaN, far-off and duplicated ones, as the
/// fuzzers' meshes do. (Vertices near the largest float would leave every key equal, and the
/// buckets would decline: the second test.)
std::vector<Vec3> extreme_positions(const Animation& soup) {
  std::vector<Vec3> positions(soup.keyframe(0).begin(), soup.keyframe(0).end());
  for (std::size_t i = 0; i < positions.size(); i += 37) positions[i].x = std::nanf("");
  for (std::size_t i = 5; i < positions.size(); i += 53) positions[i].y = 8.0f;
  for (std::size_t i = 9; i < positions.size(); i += 41) positions[i] = positions[i - 3];
  return positions;
}

TEST(KeyBuckets, EverySplitTheyReadIsTheSplitAPartitionMakes) {
  const Animation extreme_soup = test::make_triangle_soup(3000, 1, 0.0f, 9);
  const std::vector<Vec3> extreme = extreme_positions(extreme_soup);
  const Animation soups[] = {test::make_triangle_soup(1500, 1, 0.0f, 5),
                             test::make_triangle_soup(20000, 1, 0.0f, 5)};
  for (int which = 0; which < 3; ++which) {
    SCOPED_TRACE(which);
    KeyedRefs keyed =
        which < 2 ? keyed_refs(soups[which]) : keyed_refs(extreme_soup.faces(), extreme);
    KeyBuckets buckets;
    std::vector<PrimRef> laid_out(keyed.refs.size());
    ASSERT_TRUE(buckets.lay_out(keyed.refs, keyed.root, laid_out));
    EXPECT_GT(buckets.bits(), 4);

    // The layout holds every ref once, each bucket's in input order.
    std::vector<std::uint32_t> prims;
    for (const PrimRef& r : laid_out) prims.push_back(r.prim);
    std::sort(prims.begin(), prims.end());
    for (std::uint32_t i = 0; i < prims.size(); ++i) ASSERT_EQ(prims[i], i);

    const int compared = compare_splits(buckets, laid_out, keyed.grid, keyed.root);
    // A node per split of the buckets' bits, at least one per level of them.
    EXPECT_GE(compared, (1 << 4) - 1);
  }
}

TEST(KeyBuckets, DeclineFewRefsAndKeysThatAreAllEqual) {
  KeyBuckets buckets;
  KeyedRefs few = keyed_refs(test::make_triangle_soup(10, 1, 0.0f, 5));
  std::vector<PrimRef> out(few.refs.size());
  EXPECT_FALSE(buckets.lay_out(few.refs, few.root, out));
  EXPECT_FALSE(buckets.splits(few.root));

  // One triangle 2,000 times: every key equal, nothing to split on.
  KeyedRefs one = keyed_refs(test::make_triangle_soup(1, 1, 0.0f, 5));
  std::vector<PrimRef> copies(2000, one.refs[0]);
  for (std::uint32_t i = 0; i < copies.size(); ++i) copies[i].prim = i;
  const NodeTask root = root_task(copies, one.root.region);
  out.resize(copies.size());
  EXPECT_FALSE(buckets.lay_out(copies, root, out));
  EXPECT_FALSE(buckets.splits(root));
}

}  // namespace
}  // namespace bihrt
