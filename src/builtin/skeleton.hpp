// Skeleton: bones in a tree, posed by per-bone rotations and applied to a mesh by linear-blend
// skinning (Magnenat-Thalmann et al. 1988), which is how the built-in figures move.
//
// Each bone rotates about a joint whose rest-pose position is given in model space; the rest
// pose has every bone unrotated, so a vertex's rest position is also its model-space position
// and the skinning transform of bone i is v -> R_i (v - joint_i) + P_i, with R_i and P_i the
// bone's posed rotation and joint position. A vertex follows one bone, or blends two (a limb
// and its parent) so that a joint bends smoothly instead of creasing.
// Private to src/builtin.
#pragma once

#include <cstdint>
#include <vector>

#include "mesh_builder.hpp"

namespace bihrt::builtin {

/// The bones a vertex follows: (1 - weight) of bone `a` plus `weight` of bone `b`.
struct Influence {
  std::uint32_t a = 0;
  std::uint32_t b = 0;
  float weight = 0.0f;
};

/// Per-bone rotations relative to the parent bone, plus a model-space offset of the root.
struct Pose {
  std::vector<Mat3> local;
  Vec3 root_offset{0.0f};
};

class Skeleton {
 public:
  /// Adds a bone rotating about `joint` (rest position, model space), child of `parent`
  /// (-1 for the root, which must be the first bone). Returns its index.
  std::uint32_t add_bone(int parent, const Vec3& joint);
  std::size_t bone_count() const { return parents_.size(); }
  const Vec3& joint(std::uint32_t bone) const { return joints_[bone]; }

  /// The rest pose: every rotation the identity.
  Pose rest_pose() const;

  /// Makes every vertex of `range` follow `bone` rigidly.
  void attach(VertexRange range, std::uint32_t bone);
  /// Makes the vertices of `range` follow `bone`, blending into `parent` near the joint of
  /// `bone`: the blend weight goes from 0 at `blend` before the joint to 1 at `blend` after it,
  /// measured along the unit direction `axis` (pointing from the parent into the bone).
  void attach_blended(VertexRange range, std::uint32_t bone, std::uint32_t parent, const Vec3& axis,
                      float blend, const std::vector<Vec3>& rest);

  /// Model-space positions of the rest-pose vertices `rest` under `pose`.
  std::vector<Vec3> skin(const std::vector<Vec3>& rest, const Pose& pose) const;

 private:
  std::vector<int> parents_;
  std::vector<Vec3> joints_;
  std::vector<Influence> influences_;  ///< one per vertex attached so far
};

}  // namespace bihrt::builtin
