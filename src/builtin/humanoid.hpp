// Humanoid: the joint layout and bone tree shared by the wooden doll and Ben, so both figures
// are posed with the same skeleton and differ only in their meshes and their motion.
//
// The figure stands on y = 0, faces +z, with its left side towards +x; the rest pose has the
// arms hanging at the sides. Proportions are those of an adult of the given height.
// Private to src/builtin.
#pragma once

#include <array>
#include <cstdint>

#include "skeleton.hpp"

namespace bihrt::builtin {

/// Bone indices of the humanoid skeleton (parents precede children). Limb bones come in
/// pairs, left then right: kUpperArm + side, with side 0 for left and 1 for right.
enum HumanBone : std::uint32_t {
  kPelvis,
  kSpine,
  kNeck,
  kHead,
  kUpperArm,
  kForearm = kUpperArm + 2,
  kHandBone = kForearm + 2,
  kThigh = kHandBone + 2,
  kShin = kThigh + 2,
  kFoot = kShin + 2,
  kHumanBoneCount = kFoot + 2,
};

/// Rest-pose positions of the joints, model space. Arrays are indexed by side.
struct HumanJoints {
  float height = 1.75f;
  Vec3 pelvis, waist, neck, skull, crown;
  std::array<Vec3, 2> shoulder, elbow, wrist, fingertip, hip, knee, ankle, toe;
};

/// The joints of an adult `height` tall.
HumanJoints human_joints(float height);
/// The skeleton of those joints, bones in HumanBone order.
Skeleton human_skeleton(const HumanJoints& joints);

/// +1 for the left side (towards +x), -1 for the right.
inline float side_sign(int side) {
  return side == 0 ? 1.0f : -1.0f;
}

/// Moves every position vertically so that the lowest one lies on y = 0: the feet stay on the
/// ground whatever the legs do.
void rest_on_ground(std::vector<Vec3>& positions);

}  // namespace bihrt::builtin
