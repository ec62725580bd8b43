#include "humanoid.hpp"

#include <limits>

namespace bihrt::builtin {

HumanJoints human_joints(float height) {
  // Heights as fractions of stature, after the usual eight-heads canon.
  const float h = height;
  HumanJoints j;
  j.height = h;
  j.pelvis = {0.0f, 0.54f * h, 0.0f};
  j.waist = {0.0f, 0.61f * h, 0.0f};
  j.neck = {0.0f, 0.835f * h, -0.01f * h};
  j.skull = {0.0f, 0.885f * h, -0.005f * h};
  j.crown = {0.0f, h, 0.0f};
  for (int side = 0; side < 2; ++side) {
    const float s = side_sign(side);
    j.shoulder[side] = {s * 0.11f * h, 0.815f * h, -0.01f * h};
    j.elbow[side] = {s * 0.125f * h, 0.63f * h, -0.02f * h};
    j.wrist[side] = {s * 0.13f * h, 0.48f * h, 0.0f};
    j.fingertip[side] = {s * 0.13f * h, 0.38f * h, 0.01f * h};
    j.hip[side] = {s * 0.055f * h, 0.52f * h, 0.0f};
    j.knee[side] = {s * 0.055f * h, 0.285f * h, 0.005f * h};
    j.ankle[side] = {s * 0.055f * h, 0.045f * h, -0.01f * h};
    j.toe[side] = {s * 0.06f * h, 0.02f * h, 0.11f * h};
  }
  return j;
}

Skeleton human_skeleton(const HumanJoints& j) {
  Skeleton skeleton;
  skeleton.add_bone(-1, j.pelvis);
  skeleton.add_bone(kPelvis, j.waist);
  skeleton.add_bone(kSpine, j.neck);
  skeleton.add_bone(kNeck, j.skull);
  for (int side = 0; side < 2; ++side) skeleton.add_bone(kSpine, j.shoulder[side]);
  for (int side = 0; side < 2; ++side) skeleton.add_bone(kUpperArm + side, j.elbow[side]);
  for (int side = 0; side < 2; ++side) skeleton.add_bone(kForearm + side, j.wrist[side]);
  for (int side = 0; side < 2; ++side) skeleton.add_bone(kPelvis, j.hip[side]);
  for (int side = 0; side < 2; ++side) skeleton.add_bone(kThigh + side, j.knee[side]);
  for (int side = 0; side < 2; ++side) skeleton.add_bone(kShin + side, j.ankle[side]);
  return skeleton;
}

void rest_on_ground(std::vector<Vec3>& positions) {
  float lowest = std::numeric_limits<float>::infinity();
  for (const Vec3& p : positions) lowest = std::min(lowest, p.y);
  for (Vec3& p : positions) p.y -= lowest;
}

}  // namespace bihrt::builtin
