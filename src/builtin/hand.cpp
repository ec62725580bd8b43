#include "bihrt/builtin/hand.hpp"

#include <array>
#include <cmath>

#include "mesh_builder.hpp"
#include "skeleton.hpp"

namespace bihrt {

namespace {

using namespace builtin;

constexpr float kDegree = kPi / 180.0f;
constexpr Vec3 kPalmNormal{0, 0, 1};

// One digit in the rest pose (the open hand), metres before scaling.
struct Digit {
  Vec3 base;                          ///< the first joint: knuckle, or the thumb's wrist joint
  Vec3 direction;                     ///< along the straight digit
  std::array<float, 3> length;        ///< bone lengths, base to tip
  float radius;                       ///< at the base; each bone tapers by `kTaper`
  Vec3 flex_axis;                     ///< turning about it by a positive angle curls to the palm
  std::array<float, 3> fist_degrees;  ///< joint bends in the fist
};

constexpr float kTaper = 0.88f;

// Index, middle, ring and little finger, then the thumb. The fingers fan out slightly; the
// thumb leaves the palm near the wrist.
std::array<Digit, 5> digits() {
  std::array<Digit, 5> d;
  const std::array<Vec3, 4> base{
      {{0.027f, 0.094f, 0}, {0.008f, 0.097f, 0}, {-0.011f, 0.093f, 0}, {-0.029f, 0.085f, 0}}};
  const std::array<float, 4> spread{0.08f, 0.0f, -0.07f, -0.16f};
  const std::array<std::array<float, 3>, 4> length{{{0.042f, 0.025f, 0.020f},
                                                    {0.046f, 0.029f, 0.021f},
                                                    {0.043f, 0.027f, 0.020f},
                                                    {0.034f, 0.020f, 0.018f}}};
  const std::array<float, 4> radius{0.0095f, 0.0098f, 0.0092f, 0.0080f};
  for (std::size_t f = 0; f < 4; ++f) {
    const Vec3 dir = normalize({spread[f], 1, 0});
    d[f] = {base[f],
            dir,
            length[f],
            radius[f],
            normalize(cross(dir, kPalmNormal)),
            {85.0f, 100.0f, 65.0f}};
  }
  const Vec3 thumb = normalize({0.55f, 0.75f, 0.35f});
  d[4] = {{0.022f, 0.018f, 0.006f},
          thumb,
          {0.042f, 0.032f, 0.026f},
          0.0135f,
          normalize(cross(thumb, {-1.0f, 0.0f, 0.5f})),
          {30.0f, 45.0f, 60.0f}};
  return d;
}

struct HandRig {
  MeshBuilder mesh;
  Skeleton bones;
  std::array<std::array<std::uint32_t, 3>, 5> digit_bones{};
  std::uint32_t palm = 0;
};

// The palm: a rounded slab, wider at the knuckles than at the wrist.
VertexRange add_palm(MeshBuilder& mesh, float s, int segments, int rings) {
  Lathe palm;
  palm.bottom = -0.012f * s;
  palm.top = 0.103f * s;
  palm.segments = segments;
  palm.depth_scale = 0.36f;
  palm.squareness = 0.55f;
  for (int i = 1; i <= rings; ++i) {
    const float u = static_cast<float>(i) / static_cast<float>(rings + 1);
    const float y = palm.bottom + (palm.top - palm.bottom) * 0.5f * (1.0f - std::cos(kPi * u));
    const float width = (0.030f + 0.013f * smoothstep(0.0f, 0.07f * s, y)) * s;
    palm.rings.push_back({y, width * std::pow(std::sin(kPi * u), 0.3f)});
  }
  return mesh.add_lathe(palm);
}

HandRig build_hand(const HandParams& p) {
  const float s = p.scale;
  HandRig rig;
  const std::uint32_t forearm = rig.bones.add_bone(-1, {0, 0, 0});
  rig.palm = rig.bones.add_bone(static_cast<int>(forearm), {0, 0, 0});

  Lathe arm;
  arm.origin = {0, -0.11f * s, 0};
  arm.bottom = -0.026f * s;
  arm.top = 0.115f * s;
  arm.rings = capsule_rings(0.09f * s, 0.03f * s, 0.025f * s, 5, 12);
  arm.segments = 2 * p.segments;
  arm.depth_scale = 0.72f;
  rig.bones.attach(rig.mesh.add_lathe(arm), forearm);
  rig.bones.attach_blended(add_palm(rig.mesh, s, p.segments * 7 / 3, 46), rig.palm, forearm,
                           {0, 1, 0}, 0.012f * s, rig.mesh.positions());

  const std::array<Digit, 5> all = digits();
  for (std::size_t f = 0; f < all.size(); ++f) {
    const Digit& d = all[f];
    std::uint32_t parent = rig.palm;
    Vec3 joint = d.base * s;
    float radius = d.radius * s;
    for (std::size_t b = 0; b < 3; ++b) {
      const std::uint32_t bone = rig.bones.add_bone(static_cast<int>(parent), joint);
      const Vec3 end = joint + d.direction * (d.length[b] * s);
      const float end_radius = radius * (b == 2 ? 0.8f : kTaper);
      rig.bones.attach_blended(
          rig.mesh.add_capsule(joint, end, radius, end_radius, p.segments, 4, 3), bone, parent,
          d.direction, 0.7f * radius, rig.mesh.positions());
      rig.digit_bones[f][b] = bone;
      parent = bone;
      joint = end;
      radius *= kTaper;
    }
    // The nail, on the back of the last bone.
    const Vec3 nail_center =
        joint - d.direction * (0.35f * d.length[2] * s) - kPalmNormal * (0.75f * radius);
    rig.bones.attach(
        rig.mesh.add_ellipsoid(nail_center, frame_along(d.direction),
                               {0.75f * radius, 0.32f * d.length[2] * s, 0.25f * radius}, 5, 12),
        parent);
  }
  return rig;
}

// The thumb's bones in the fist, as directions in the palm's frame: the metacarpal swings in
// front of the palm (opposition), the two phalanges fold across the curled index and middle
// fingers. Aiming each bone is easier to get right than composing joint angles for a thumb,
// whose joints do not share one flex axis.
constexpr std::array<Vec3, 3> kThumbFist{
    {{0.25f, 0.75f, 0.6f}, {-0.54f, 0.31f, 0.79f}, {-0.9f, 0.1f, 0.35f}}};

// The rotation turning unit vector `from` towards `to`, by share `amount` of the full angle.
Mat3 aim(const Vec3& from, const Vec3& to, float amount) {
  const Vec3 axis = cross(from, to);
  const float sine = length(axis);
  if (sine < 1e-6f) return Mat3::identity();
  return rotation(axis / sine, std::atan2(sine, dot(from, to)) * amount);
}

// The pose at closure c in [0, 1]: the fingers bend their joints towards the fist one after
// the other, index first; the thumb aims its bones at their fist directions.
Pose hand_pose(const HandRig& rig, const HandParams& p, float c) {
  Pose pose = rig.bones.rest_pose();
  const std::array<Digit, 5> all = digits();
  pose.local[rig.palm] = rotation_x(12.0f * kDegree * c * p.fist);
  for (std::size_t f = 0; f < 4; ++f) {
    const float lag = p.stagger * static_cast<float>(f) / 3.0f;
    const float closure = p.fist * smoothstep(lag, 1.0f - p.stagger + lag, c);
    for (std::size_t b = 0; b < 3; ++b)
      pose.local[rig.digit_bones[f][b]] =
          rotation(all[f].flex_axis, all[f].fist_degrees[b] * kDegree * closure);
  }
  const float thumb = p.fist * smoothstep(0.0f, 0.85f, c);
  Mat3 parent = Mat3::identity();
  for (std::size_t b = 0; b < 3; ++b) {
    const Mat3 world = aim(all[4].direction, normalize(kThumbFist[b]), thumb);
    pose.local[rig.digit_bones[4][b]] = parent.transposed() * world;
    parent = world;
  }
  return pose;
}

}  // namespace

Result<Animation> make_hand(const HandParams& p) {
  if (p.keyframes < 1) return Error{"hand: keyframes must be at least 1"};
  if (p.segments < 3) return Error{"hand: segments must be at least 3"};
  HandRig rig = build_hand(p);
  std::vector<std::vector<Vec3>> keyframes;
  for (int k = 0; k < p.keyframes; ++k) {
    const float u =
        p.keyframes > 1 ? static_cast<float>(k) / static_cast<float>(p.keyframes - 1) : 0.0f;
    const float closure = 0.5f - 0.5f * std::cos(2.0f * kPi * u);
    keyframes.push_back(rig.bones.skin(rig.mesh.positions(), hand_pose(rig, p, closure)));
  }
  return Animation::create(rig.mesh.take_faces(), std::move(keyframes));
}

}  // namespace bihrt
