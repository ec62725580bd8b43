#include "skeleton.hpp"

#include <cassert>

namespace bihrt::builtin {

std::uint32_t Skeleton::add_bone(int parent, const Vec3& joint) {
  assert((parent < 0) == parents_.empty());
  assert(parent < static_cast<int>(parents_.size()));
  parents_.push_back(parent);
  joints_.push_back(joint);
  return static_cast<std::uint32_t>(parents_.size() - 1);
}

Pose Skeleton::rest_pose() const {
  return Pose{std::vector<Mat3>(bone_count(), Mat3::identity()), Vec3{0.0f}};
}

void Skeleton::attach(VertexRange range, std::uint32_t bone) {
  // Parts are attached in the order they were built, so influences stay parallel to vertices.
  assert(influences_.size() == range.first);
  influences_.insert(influences_.end(), range.count, Influence{bone, bone, 0.0f});
}

void Skeleton::attach_blended(VertexRange range, std::uint32_t bone, std::uint32_t parent,
                              const Vec3& axis, float blend, const std::vector<Vec3>& rest) {
  assert(influences_.size() == range.first);
  for (std::uint32_t i = range.first; i < range.first + range.count; ++i) {
    const float along = dot(rest[i] - joints_[bone], axis);
    influences_.push_back({parent, bone, smoothstep(-blend, blend, along)});
  }
}

std::vector<Vec3> Skeleton::skin(const std::vector<Vec3>& rest, const Pose& pose) const {
  assert(influences_.size() == rest.size());
  assert(pose.local.size() == bone_count());
  // Forward kinematics; parents precede children, so one pass in index order suffices.
  std::vector<Mat3> rotations(bone_count());
  std::vector<Vec3> positions(bone_count());
  for (std::size_t i = 0; i < bone_count(); ++i) {
    if (parents_[i] < 0) {
      rotations[i] = pose.local[i];
      positions[i] = joints_[i] + pose.root_offset;
      continue;
    }
    const auto p = static_cast<std::size_t>(parents_[i]);
    rotations[i] = rotations[p] * pose.local[i];
    positions[i] = positions[p] + rotations[p] * (joints_[i] - joints_[p]);
  }
  const auto transform = [&](std::uint32_t bone, const Vec3& v) {
    return rotations[bone] * (v - joints_[bone]) + positions[bone];
  };
  std::vector<Vec3> out(rest.size());
  for (std::size_t i = 0; i < rest.size(); ++i) {
    const Influence& in = influences_[i];
    out[i] = in.weight == 0.0f
                 ? transform(in.a, rest[i])
                 : lerp(transform(in.a, rest[i]), transform(in.b, rest[i]), in.weight);
  }
  return out;
}

}  // namespace bihrt::builtin
