// The Intel Embree 3 baselines: the three ways Embree's documentation offers for a deforming
// mesh, each behind bihrt's Strategy interface so that the renderer and the bench compare them
// with the BIH strategies ray for ray.
//
//   embree-rebuild  one dynamic scene, rebuilt from the blended mesh every frame with Embree's
//                   fastest (Morton) builder: the counterpart of the eager BIH.
//   embree-refit    the same scene built once with SAH, then only its boxes refitted per frame.
//   embree-motion   one scene per keyframe pair with two time steps, built once up front; rays
//                   carry the local time of their pair: the counterpart of the precomputed
//                   keyframe-pair BIHs.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bihrt/animation.hpp"
#include "bihrt/embree/embree_device.hpp"
#include "bihrt/embree/embree_scene.hpp"
#include "bihrt/result.hpp"
#include "bihrt/strategy.hpp"

namespace bihrt {

/// The names make_embree_strategy() knows: embree-rebuild, embree-refit, embree-motion.
std::span<const std::string_view> embree_strategy_names();

/// An Embree strategy over `animation`, which must outlive it. Unlike make_strategy(), the
/// strategy is already prepared for time 0. Errors: an unknown name (listing the known ones),
/// or Embree failing (no usable device, out of memory).
Result<std::unique_ptr<Strategy>> make_embree_strategy(std::string_view name,
                                                       const Animation& animation);

/// What the Embree baselines run on, for benchmark headers (EmbreeDevice::description()), or
/// why they cannot run.
std::string embree_description();

/// embree-rebuild and embree-refit: one single-time scene over a vertex buffer that prepare(T)
/// fills with the mesh blended to T before committing the scene again. Like the eager BIH it
/// serves only the time it was prepared for; a ray's own time is ignored.
class EmbreeDeformingStrategy final : public Strategy {
 public:
  enum class Update { rebuild, refit };

  static Result<std::unique_ptr<EmbreeDeformingStrategy>> create(const Animation& animation,
                                                                 Update update);

  std::string_view name() const override;
  void prepare(float time) override;
  Hit intersect(const Ray& ray) const override;
  bool occluded(const Ray& ray) const override;
  void intersect_batch(std::span<const Ray> rays, std::span<Hit> hits) const override;
  void occluded_batch(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override;

  /// The outcome of the last prepare(): an Error if Embree failed to commit (out of memory),
  /// in which case tracing finds nothing until a later prepare() succeeds.
  const Result<void>& prepare_status() const { return prepare_status_; }

 private:
  EmbreeDeformingStrategy(const Animation& animation, const EmbreeDevice& device, Update update,
                          std::vector<Vec3> positions, EmbreeBufferHandle indices,
                          EmbreeBufferHandle vertices, EmbreeScene scene);
  void blend_into_vertex_buffer(float time);

  const Animation& animation_;
  const EmbreeDevice& device_;
  Update update_;
  std::vector<Vec3> positions_;  // vertex_count() + 1: Embree's 16-byte loads read past the end
  EmbreeBufferHandle indices_;
  EmbreeBufferHandle vertices_;  // Embree's view of positions_
  EmbreeScene scene_;
  Result<void> prepare_status_;
};

/// embree-motion: for each keyframe pair (k, k+1) a scene whose triangles move linearly from
/// keyframe k (time step 0) to k+1 (time step 1), all built in create(). A ray is traced in the
/// scene of its pair at its local time in the pair; a ray without its own time sees the time
/// given to prepare(), which does nothing else.
class EmbreeMotionStrategy final : public Strategy {
 public:
  /// Builds the scenes of all pairs with `config` (by default Embree's SAH build, as a
  /// structure built once and traced for the whole animation warrants).
  static Result<std::unique_ptr<EmbreeMotionStrategy>> create(
      const Animation& animation, const EmbreeBuildConfig& config = kEmbreeStatic);

  std::string_view name() const override { return "embree-motion"; }
  bool traces_own_time() const override { return true; }
  void prepare(float time) override { prepared_ = animation_.locate(time); }
  Hit intersect(const Ray& ray) const override;
  bool occluded(const Ray& ray) const override;
  void intersect_batch(std::span<const Ray> rays, std::span<Hit> hits) const override;
  void occluded_batch(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const override;

  /// Wall time of the one-time build of all pairs' scenes in create(), in milliseconds.
  double setup_ms() const override { return setup_ms_; }

 private:
  EmbreeMotionStrategy(const Animation& animation, const EmbreeDevice& device);
  KeyframeTime time_of(const Ray& ray) const {
    return ray.has_own_time() ? animation_.locate(ray.time) : prepared_;
  }
  template <class Out, class Trace>
  void trace_grouped_by_pair(std::span<const Ray> rays, std::span<Out> results,
                             const Trace& trace) const;

  const Animation& animation_;
  const EmbreeDevice& device_;
  EmbreeBufferHandle indices_;
  std::vector<EmbreeBufferHandle> keyframes_;  // shared by the two pairs each one ends/starts
  std::vector<EmbreeScene> scenes_;            // one per keyframe pair
  KeyframeTime prepared_;
  double setup_ms_ = 0.0;
};

}  // namespace bihrt
