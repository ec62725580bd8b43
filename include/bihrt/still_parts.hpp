// Still parts apart: many animations are mostly still (a forest, and one figure flying through
// it). Their still triangles (the same vertices in every keyframe) are kept in one tree built
// once, with SAH splits since it is built once; the per-frame strategy sees only the moving
// ones. Both are traced as one scene: a ray's answer is the nearer of the two, ties going to
// the lower triangle index as everywhere else, so the hits are the whole mesh's to the bit.
// The BIH strategies trace a batch through both trees in the same packets (still_part.hpp).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/bih/bih_config.hpp"
#include "bihrt/bih/bih_tree.hpp"
#include "bihrt/bih/triangle_leaf.hpp"
#include "bihrt/result.hpp"
#include "bihrt/still_part.hpp"
#include "bihrt/strategy.hpp"

namespace bihrt {

/// The triangles of `animation` whose three vertices are bit for bit the same in every
/// keyframe, in index order (none for a single keyframe: a still mesh has no moving part).
std::vector<std::uint32_t> still_triangles(const Animation& animation);

/// The moving part of an animation as an animation of its own.
struct MovingPart {
  Animation animation;               ///< the moving triangles, over the vertices they use
  std::vector<std::uint32_t> prims;  ///< prims[i]: triangle i's index in the whole animation
};

/// The triangles of `animation` not in `still` (sorted), with only the vertices they use.
/// Errors: none moving.
Result<MovingPart> moving_part(const Animation& animation, std::span<const std::uint32_t> still);

/// A strategy over the moving part of an animation, with the still part in a tree of its own.
class StillPartsApartStrategy final : public Strategy {
 public:
  /// `still` (from still_triangles) and `moving` (moving_part of the rest) split `animation`,
  /// which must outlive the strategy; `inner` traces `moving.animation`, which the strategy
  /// keeps. The still tree is built here (setup_ms() includes it).
  StillPartsApartStrategy(const Animation& animation, std::span<const std::uint32_t> still,
                          std::unique_ptr<MovingPart> moving, std::unique_ptr<Strategy> inner,
                          const BihConfig& config);

  std::string_view name() const override { return inner_->name(); }
  void prepare(float time) override { inner_->prepare(time); }
  bool traces_own_time() const override { return inner_->traces_own_time(); }
  Hit intersect(const Ray& ray) const override;
  bool occluded(const Ray& ray) const override;
  void intersect_batch(std::span<const Ray> rays, std::span<Hit> hits) const override;
  void occluded_batch(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override;
  TraversalCounts count_traversal(std::span<const Ray> rays) const override;
  FrameCounters frame_counters() const override { return inner_->frame_counters(); }
  double setup_ms() const override { return still_build_ms_ + inner_->setup_ms(); }
  std::size_t memory_bytes() const override;
  std::string frame_note() const override { return inner_->frame_note(); }

  std::size_t still_count() const { return still_tree_.prim_ids.size(); }

 private:
  GatheredTriangles still_triangles() const { return {still_tree_.prim_ids, still_vertices_}; }
  StillPart still_part() const {
    return {still_tree_, still_triangles(), moving_->prims, is_still_};
  }

  std::unique_ptr<MovingPart> moving_;
  std::unique_ptr<Strategy> inner_;
  BihTree still_tree_;
  std::vector<TriangleVertices> still_vertices_;  // in the still tree's slot order
  std::vector<std::uint8_t> is_still_;            // per triangle of the whole mesh
  double still_build_ms_ = 0.0;
};

/// When make_strategy() sets the still part apart (BihConfig::still_parts, kAuto): at least
/// this fraction of the triangles still.
inline constexpr double kMinStillFraction = 0.5;

}  // namespace bihrt
