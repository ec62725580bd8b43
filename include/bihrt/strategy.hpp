// Strategy: how an acceleration structure is made ready for each frame of an animation.
//
// Every way of tracing an animation (the eager, lazy and precomputed BIHs, the brute-force
// reference, the Embree baselines) implements this one interface, so the renderer, the bench
// and the tests treat them alike. The frame loop is:
//
//   strategy.prepare(T);               // between frames, one thread
//   ... strategy.intersect(ray) ...    // from any number of threads at once
//   strategy.frame_counters();         // after the frame, e.g. nodes the lazy tree built
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "bihrt/ray.hpp"

namespace bihrt {

struct StillPart;  // still_part.hpp

/// What a strategy did for the current frame, read after the frame's rays are traced.
struct FrameCounters {
  std::size_t nodes_built = 0;      ///< nodes constructed for this frame (lazy: only those reached)
  std::size_t nodes_total = 0;      ///< nodes of the tree in use, when known (0: not known)
  std::size_t prims_in_leaves = 0;  ///< triangles sorted into leaves built for this frame
  std::size_t prims_total = 0;      ///< triangles of the mesh
};

/// The work of tracing rays one at a time through a tree: what the tree makes a ray cost,
/// whatever path (packets, ISA) the timed tracing takes.
struct TraversalCounts {
  std::uint64_t rays = 0;       ///< rays counted; 0 when the strategy does not count
  std::uint64_t nodes = 0;      ///< tree nodes visited, inner and leaf
  std::uint64_t triangles = 0;  ///< ray/triangle tests

  TraversalCounts& operator+=(const TraversalCounts& other) {
    rays += other.rays;
    nodes += other.nodes;
    triangles += other.triangles;
    return *this;
  }
};

class Strategy {
 public:
  virtual ~Strategy() = default;

  /// The name the command line uses for it ("eager", "lazy", "precomputed", ...).
  virtual std::string_view name() const = 0;

  /// Makes the structure ready for global animation time T (keyframe units). Not thread-safe:
  /// call it between frames.
  virtual void prepare(float time) = 0;

  /// Whether a ray that carries its own time (Ray::time) meets the mesh at that time, as
  /// motion blur needs: true for the keyframe-pair trees, brute force and embree-motion. The
  /// others trace every ray against the mesh at the time they were prepared for.
  virtual bool traces_own_time() const { return false; }

  /// Nearest hit of the ray in (tmin, tmax), or a Hit with found() false. Safe to call from
  /// many threads at once after prepare().
  virtual Hit intersect(const Ray& ray) const = 0;

  /// True if anything is hit in (tmin, tmax): the any-hit query of shadow and occlusion rays.
  virtual bool occluded(const Ray& ray) const = 0;

  /// Batch forms, for implementations that trace packets. The defaults loop over the rays.
  virtual void intersect_batch(std::span<const Ray> rays, std::span<Hit> hits) const;
  virtual void occluded_batch(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const;

  /// intersect_batch over this strategy's triangles and the still ones of `still` as one scene,
  /// for a strategy over an animation's moving part (still_parts.hpp): the hits name the whole
  /// mesh's triangles. The default traces the still tree's batch and then this strategy's,
  /// each ray looking no farther than its still hit; the BIH strategies trace both trees in the
  /// same packets instead.
  virtual void intersect_batch_with(const StillPart& still, std::span<const Ray> rays,
                                    std::span<Hit> hits) const;
  /// occluded_batch over this strategy's triangles and the still ones of `still`. The default
  /// traces the still tree's batch, then this strategy's over the rays it leaves open, packed
  /// together.
  virtual void occluded_batch_with(const StillPart& still, std::span<const Ray> rays,
                                   std::span<std::uint8_t> occluded) const;

  /// Traces `rays` one at a time, as intersect() does, counting the nodes each visits and the
  /// triangles each tests (the bench's "nodes/ray" and "tris/ray"). For measurement, not for
  /// speed; strategies that are not trees return rays = 0.
  virtual TraversalCounts count_traversal(std::span<const Ray> rays) const {
    (void)rays;
    return {};
  }

  /// Counters of the frame since the last prepare().
  virtual FrameCounters frame_counters() const { return {}; }

  /// Milliseconds of one-time work done when the strategy was made (the precomputed trees).
  virtual double setup_ms() const { return 0.0; }

  /// Bytes held by the acceleration structures (0 when not known).
  virtual std::size_t memory_bytes() const { return 0; }

  /// What the strategy decided for the frame since the last prepare(), in words (auto: which
  /// strategy serves it, and why); empty for the strategies that decide nothing.
  virtual std::string frame_note() const { return {}; }
};

}  // namespace bihrt
