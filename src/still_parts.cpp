#include "bihrt/still_parts.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>

#include "bihrt/bih/batch_trace.hpp"
#include "bihrt/bih/empty_space_cuts.hpp"
#include "bihrt/bih/prim_ref.hpp"
#include "bihrt/bih/traversal_counts.hpp"

namespace bihrt {

namespace {

bool same_bits(const Vec3& a, const Vec3& b) {
  return std::bit_cast<std::uint32_t>(a.x) == std::bit_cast<std::uint32_t>(b.x) &&
         std::bit_cast<std::uint32_t>(a.y) == std::bit_cast<std::uint32_t>(b.y) &&
         std::bit_cast<std::uint32_t>(a.z) == std::bit_cast<std::uint32_t>(b.z);
}

}  // namespace

std::vector<std::uint32_t> still_triangles(const Animation& animation) {
  const std::size_t vertices = animation.vertex_count();
  std::vector<std::uint8_t> still_vertex(vertices, animation.keyframe_count() > 1 ? 1 : 0);
  const auto first = animation.keyframe(0);
  for (std::size_t k = 1; k < animation.keyframe_count(); ++k) {
    const auto positions = animation.keyframe(k);
    for (std::size_t v = 0; v < vertices; ++v)
      if (still_vertex[v] && !same_bits(positions[v], first[v])) still_vertex[v] = 0;
  }
  std::vector<std::uint32_t> still;
  const auto faces = animation.faces();
  for (std::size_t i = 0; i < faces.size(); ++i)
    if (still_vertex[faces[i][0]] && still_vertex[faces[i][1]] && still_vertex[faces[i][2]])
      still.push_back(static_cast<std::uint32_t>(i));
  return still;
}

Result<MovingPart> moving_part(const Animation& animation, std::span<const std::uint32_t> still) {
  const auto faces = animation.faces();
  constexpr std::uint32_t kUnused = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> vertex_index(animation.vertex_count(), kUnused);
  std::vector<std::uint32_t> used;  // old index of each new vertex
  std::vector<Face> moving_faces;
  std::vector<std::uint32_t> prims;
  std::size_t next_still = 0;
  for (std::uint32_t i = 0; i < faces.size(); ++i) {
    if (next_still < still.size() && still[next_still] == i) {
      ++next_still;
      continue;
    }
    Face face;
    for (int c = 0; c < 3; ++c) {
      std::uint32_t& index = vertex_index[faces[i][c]];
      if (index == kUnused) {
        index = static_cast<std::uint32_t>(used.size());
        used.push_back(faces[i][c]);
      }
      face[c] = index;
    }
    moving_faces.push_back(face);
    prims.push_back(i);
  }
  if (moving_faces.empty()) return Error{"no triangle of the animation moves"};
  std::vector<std::vector<Vec3>> keyframes(animation.keyframe_count());
  std::vector<std::vector<Vec3>> normals(animation.keyframe_count());
  for (std::size_t k = 0; k < keyframes.size(); ++k)
    for (const std::uint32_t v : used) {
      keyframes[k].push_back(animation.keyframe(k)[v]);
      normals[k].push_back(animation.keyframe_normals(k)[v]);
    }
  auto part = Animation::create(std::move(moving_faces), std::move(keyframes), std::move(normals));
  if (!part) return part.error();
  return MovingPart{std::move(part).value(), std::move(prims)};
}

StillPartsApartStrategy::StillPartsApartStrategy(const Animation& animation,
                                                 std::span<const std::uint32_t> still,
                                                 std::unique_ptr<MovingPart> moving,
                                                 std::unique_ptr<Strategy> inner,
                                                 const BihConfig& config)
    : moving_(std::move(moving)), inner_(std::move(inner)) {
  const auto start = std::chrono::steady_clock::now();
  const auto faces = animation.faces();
  const auto positions = animation.keyframe(0);
  std::vector<PrimRef> refs;
  refs.reserve(still.size());
  for (const std::uint32_t prim : still) refs.push_back(triangle_ref(faces[prim], positions, prim));
  // Built once, so worth the surface area heuristic's better tree.
  BihConfig sah = config;
  sah.heuristic = SplitHeuristic::kSah;
  build_bih(refs, sah, still_tree_);
  still_vertices_.resize(still_tree_.prim_ids.size());
  for (std::size_t slot = 0; slot < still_vertices_.size(); ++slot) {
    const Face& f = faces[still_tree_.prim_ids[slot]];
    still_vertices_[slot] = {positions[f[0]], positions[f[1]], positions[f[2]]};
  }
  EmptySpaceCutScratch cut_scratch;
  add_empty_space_cuts(still_tree_, still_vertices_, config.cuts, cut_scratch);
  still_tree_.nodes.resize(still_tree_.node_slots);
  still_tree_.nodes.shrink_to_fit();
  is_still_.assign(animation.triangle_count(), 0);
  for (const std::uint32_t prim : still) is_still_[prim] = 1;
  still_build_ms_ =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

Hit StillPartsApartStrategy::intersect(const Ray& ray) const {
  const Hit still = intersect_triangles(still_tree_, still_tree_.bounds, still_triangles(), ray);
  return nearer(still, still_part().in_whole_mesh(inner_->intersect(ray)));
}

bool StillPartsApartStrategy::occluded(const Ray& ray) const {
  return occluded_triangles(still_tree_, still_tree_.bounds, still_triangles(), ray) ||
         inner_->occluded(ray);
}

void StillPartsApartStrategy::intersect_batch(std::span<const Ray> rays,
                                              std::span<Hit> hits) const {
  inner_->intersect_batch_with(still_part(), rays, hits);
}

void StillPartsApartStrategy::occluded_batch(std::span<const Ray> rays,
                                             std::span<std::uint8_t> occluded) const {
  inner_->occluded_batch_with(still_part(), rays, occluded);
}

TraversalCounts StillPartsApartStrategy::count_traversal(std::span<const Ray> rays) const {
  TraversalCounts counts = inner_->count_traversal(rays);
  const TraversalCounts still =
      count_rays(still_tree_, still_tree_.bounds, still_triangles(), rays);
  counts.nodes += still.nodes;
  counts.triangles += still.triangles;
  return counts;
}

std::size_t StillPartsApartStrategy::memory_bytes() const {
  return inner_->memory_bytes() + still_tree_.memory_bytes() +
         still_vertices_.size() * sizeof(TriangleVertices) + is_still_.size();
}

}  // namespace bihrt
