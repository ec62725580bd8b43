#include "bihrt/bih/bih_tree.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <atomic>
#include <cassert>

#include "bihrt/bih/global_grid.hpp"
#include "bihrt/bih/node_split.hpp"
#include "partition_build.hpp"
#include "sorted_build.hpp"

namespace bihrt {

namespace {

/// SortedBuild's source over an array of refs whose keys are set.
class RefSource {
 public:
  RefSource(std::span<const PrimRef> refs, BihTree& tree) : refs_(refs), tree_(tree) {}

  PrimRef ref(std::uint32_t index) const { return refs_[index]; }
  void prefetch(std::uint32_t index) const { __builtin_prefetch(&refs_[index]); }
  BBox fill_slot(std::uint32_t slot, std::uint32_t index) {
    const PrimRef& ref = refs_[index];
    tree_.prim_ids[slot] = ref.prim;
    return {ref.lo, ref.hi};
  }
  void fill_slots_by_id(std::uint32_t, std::uint32_t) {}

 private:
  std::span<const PrimRef> refs_;
  BihTree& tree_;
};

}  // namespace

void build_bih(std::span<PrimRef> refs, const BihConfig& config, BihTree& tree,
               BihBuildScratch& scratch) {
  assert(refs.size() <= BihNode::kMaxIndex / 2);
  detail::start_tree(refs.size(), bounds_of(refs), config, tree);
  if (refs.empty()) return;
  const GlobalGrid grid(tree.bounds);
  if (config.heuristic == SplitHeuristic::kGlobal) {
    // One pass sets each ref's key and makes its sort item.
    scratch.items.resize(refs.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, refs.size(), 8192), [&](const auto& r) {
      for (std::size_t i = r.begin(); i < r.end(); ++i) {
        refs[i].key = grid.key(refs[i]);
        scratch.items[i] = detail::keyed_index(refs[i].key, std::uint32_t(i));
      }
    });
    RefSource source(refs, tree);
    detail::sort_and_build(scratch, source, config, grid, tree);
    return;
  }
  assign_keys(refs, grid);
  scratch.node_facts.resize(std::max<std::size_t>(scratch.node_facts.size(), 1));
  scratch.node_facts[0].height = NodeFacts::kUnknown;  // partitioned: nothing known
  std::atomic<std::uint32_t> node_slots{1};
  tree.node_count = detail::PartitionBuild(refs, detail::HeuristicSplitter{config, grid},
                                           config.parallel_threshold, tree, node_slots)
                        .build(0, root_task(refs, tree.bounds));
  tree.node_slots = node_slots.load();
}

void build_bih(std::span<PrimRef> refs, const BihConfig& config, BihTree& tree) {
  BihBuildScratch scratch;
  build_bih(refs, config, tree, scratch);
}

}  // namespace bihrt
