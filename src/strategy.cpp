#include "bihrt/strategy.hpp"

#include <cassert>
#include <vector>

#include "bihrt/bih/batch_trace.hpp"
#include "bihrt/next_float.hpp"
#include "bihrt/still_part.hpp"

namespace bihrt {

void Strategy::intersect_batch(std::span<const Ray> rays, std::span<Hit> hits) const {
  assert(rays.size() == hits.size());
  for (std::size_t i = 0; i < rays.size(); ++i) hits[i] = intersect(rays[i]);
}

void Strategy::occluded_batch(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const {
  assert(rays.size() == occluded.size());
  for (std::size_t i = 0; i < rays.size(); ++i) occluded[i] = this->occluded(rays[i]) ? 1 : 0;
}

void Strategy::intersect_batch_with(const StillPart& still, std::span<const Ray> rays,
                                    std::span<Hit> hits) const {
  assert(rays.size() == hits.size());
  struct Scratch {
    std::vector<Hit> still_hits;
    std::vector<Ray> rays;
  };
  thread_local Scratch scratch;
  scratch.still_hits.resize(rays.size());
  intersect_triangles_batch(still.tree, still.tree.bounds, still.triangles, rays,
                            std::span<Hit>(scratch.still_hits));
  // Up to and including the still hit's t, so that a tie there still goes to the lower index.
  scratch.rays.assign(rays.begin(), rays.end());
  for (std::size_t i = 0; i < rays.size(); ++i)
    if (scratch.still_hits[i].found())
      scratch.rays[i].tmax = next_float_up(scratch.still_hits[i].t);
  intersect_batch(scratch.rays, hits);
  for (std::size_t i = 0; i < rays.size(); ++i)
    hits[i] = nearer(scratch.still_hits[i], still.in_whole_mesh(hits[i]));
}

void Strategy::occluded_batch_with(const StillPart& still, std::span<const Ray> rays,
                                   std::span<std::uint8_t> occluded) const {
  assert(rays.size() == occluded.size());
  occluded_triangles_batch(still.tree, still.tree.bounds, still.triangles, rays, occluded);
  struct Scratch {
    std::vector<Ray> rays;
    std::vector<std::uint32_t> open;  // index of each of `rays` in the batch
    std::vector<std::uint8_t> occluded;
  };
  thread_local Scratch scratch;
  scratch.rays.clear();
  scratch.open.clear();
  for (std::size_t i = 0; i < rays.size(); ++i)
    if (!occluded[i]) {
      scratch.open.push_back(static_cast<std::uint32_t>(i));
      scratch.rays.push_back(rays[i]);
    }
  if (scratch.open.empty()) return;
  scratch.occluded.resize(scratch.open.size());
  occluded_batch(scratch.rays, scratch.occluded);
  for (std::size_t k = 0; k < scratch.open.size(); ++k)
    occluded[scratch.open[k]] = scratch.occluded[k];
}

}  // namespace bihrt
