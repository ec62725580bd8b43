// EmbreeScene: one Embree scene holding one triangle geometry, the unit every Embree baseline
// builds. Its vertex positions come from one buffer per time step: one step for a mesh that the
// caller rewrites and re-commits each frame, two for Embree's linear motion blur between two
// keyframes (rtcSetGeometryTimeStepCount(3)).
#pragma once

#include <embree3/rtcore.h>

#include <cstddef>
#include <memory>
#include <span>

#include "bihrt/animation.hpp"
#include "bihrt/embree/embree_device.hpp"
#include "bihrt/result.hpp"
#include "bihrt/vec3.hpp"

namespace bihrt {

/// How Embree builds a scene, in Embree's own terms (rtcSetSceneFlags(3),
/// rtcSetSceneBuildQuality(3), rtcSetGeometryBuildQuality(3)).
struct EmbreeBuildConfig {
  /// DYNAMIC tells Embree the scene is committed again every frame.
  RTCSceneFlags scene_flags = RTC_SCENE_FLAG_NONE;
  /// LOW builds a two-level structure and is the only mode that honours the geometry quality.
  RTCBuildQuality scene_quality = RTC_BUILD_QUALITY_MEDIUM;
  /// Under a LOW scene: LOW is the Morton builder, MEDIUM binned SAH, REFIT an SAH build on the
  /// first commit and a refit of its boxes on every later one.
  RTCBuildQuality geometry_quality = RTC_BUILD_QUALITY_MEDIUM;
};

/// Embree's recommendation for a deforming mesh rebuilt each frame: its fastest builder.
inline constexpr EmbreeBuildConfig kEmbreeRebuild{RTC_SCENE_FLAG_DYNAMIC, RTC_BUILD_QUALITY_LOW,
                                                  RTC_BUILD_QUALITY_LOW};
/// A deforming mesh whose topology never changes: build once, then refit.
inline constexpr EmbreeBuildConfig kEmbreeRefit{RTC_SCENE_FLAG_DYNAMIC, RTC_BUILD_QUALITY_LOW,
                                                RTC_BUILD_QUALITY_REFIT};
/// A scene built once and traced for long: Embree's default SAH build.
inline constexpr EmbreeBuildConfig kEmbreeStatic{};

/// Releases an Embree object when the last bihrt owner lets go of it.
struct EmbreeRelease {
  void operator()(RTCSceneTy* scene) const { rtcReleaseScene(scene); }
  void operator()(RTCGeometryTy* geometry) const { rtcReleaseGeometry(geometry); }
  void operator()(RTCBufferTy* buffer) const { rtcReleaseBuffer(buffer); }
};
using EmbreeSceneHandle = std::unique_ptr<RTCSceneTy, EmbreeRelease>;
using EmbreeGeometryHandle = std::unique_ptr<RTCGeometryTy, EmbreeRelease>;
using EmbreeBufferHandle = std::unique_ptr<RTCBufferTy, EmbreeRelease>;

/// An Embree-owned copy of the triangles' indices, which any number of scenes may share.
Result<EmbreeBufferHandle> make_index_buffer(const EmbreeDevice& device,
                                             std::span<const Face> faces);
/// An Embree-owned, padded copy of one set of vertex positions.
Result<EmbreeBufferHandle> make_vertex_buffer(const EmbreeDevice& device,
                                              std::span<const Vec3> positions);
/// An Embree view of positions the caller owns and rewrites. Embree reads vertices with 16-byte
/// loads, so `storage` must hold one element more than the vertex count it describes.
Result<EmbreeBufferHandle> make_shared_vertex_buffer(const EmbreeDevice& device,
                                                     std::span<Vec3> storage);

class EmbreeScene {
 public:
  /// A committed scene of `triangle_count` triangles indexed by `indices` over `vertex_count`
  /// vertices, whose positions at time step s are `time_steps[s]` (one step: a still mesh; two:
  /// linear motion over the ray time [0, 1]). The scene keeps its own references to the buffers.
  static Result<EmbreeScene> create(const EmbreeDevice& device, const EmbreeBuildConfig& config,
                                    RTCBuffer indices, std::size_t triangle_count,
                                    std::span<const RTCBuffer> time_steps,
                                    std::size_t vertex_count);

  /// Tells Embree that the positions of time step 0 changed and commits the scene again: a
  /// rebuild or a refit, as the build config says.
  Result<void> commit_moved_vertices(const EmbreeDevice& device);

  RTCScene handle() const { return scene_.get(); }

 private:
  EmbreeScene(EmbreeSceneHandle scene, EmbreeGeometryHandle geometry)
      : scene_(std::move(scene)), geometry_(std::move(geometry)) {}

  EmbreeSceneHandle scene_;
  EmbreeGeometryHandle geometry_;
};

}  // namespace bihrt
