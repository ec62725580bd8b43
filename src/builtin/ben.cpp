#include "bihrt/builtin/ben.hpp"

#include <array>
#include <cmath>

#include "humanoid.hpp"
#include "mesh_builder.hpp"

namespace bihrt {

namespace {

using namespace builtin;

constexpr float kDegree = kPi / 180.0f;

struct BenBuild {
  const HumanJoints& j;
  int segments;
  MeshBuilder& mesh;
  Skeleton& bones;

  float h() const { return j.height; }

  // A limb from joint a (of `parent`'s child `bone`) to b, blending into the parent across
  // the joint so that it bends like flesh rather than like a hinge.
  void limb(const Vec3& a, const Vec3& b, float ra, float rb, std::uint32_t bone,
            std::uint32_t parent, int body_rings) {
    const Vec3 axis = normalize(b - a);
    bones.attach_blended(mesh.add_capsule(a, b, ra, rb, segments, 10, body_rings), bone, parent,
                         axis, 1.2f * ra, mesh.positions());
  }

  // The trunk as one lathe from the crotch to the base of the neck, blended between pelvis
  // and spine at the waist: wide hips, a narrower waist, a broad chest and shoulders.
  void torso() {
    constexpr std::array<Ring, 7> profile{{{0.47f, 0.07f},
                                           {0.52f, 0.098f},
                                           {0.61f, 0.086f},
                                           {0.70f, 0.1f},
                                           {0.78f, 0.112f},
                                           {0.82f, 0.09f},
                                           {0.845f, 0.04f}}};
    Lathe lathe;
    lathe.origin = {0, 0, -0.005f * h()};
    lathe.bottom = 0.455f * h();
    lathe.top = 0.85f * h();
    lathe.segments = 2 * segments;
    lathe.depth_scale = 0.6f;
    lathe.squareness = 0.85f;
    const int rings = 3 * segments;
    for (int i = 1; i <= rings; ++i) {
      const float y = 0.47f + 0.375f * static_cast<float>(i - 1) / static_cast<float>(rings - 1);
      std::size_t s = 0;
      while (s + 2 < profile.size() && profile[s + 1].height < y) ++s;
      const float u = smoothstep(profile[s].height, profile[s + 1].height, y);
      const float r = profile[s].radius + (profile[s + 1].radius - profile[s].radius) * u;
      lathe.rings.push_back({y * h(), r * h()});
    }
    bones.attach_blended(mesh.add_lathe(lathe), kSpine, kPelvis, {0, 1, 0}, 0.05f * h(),
                         mesh.positions());
  }

  void head() {
    const Vec3 center{0, 0.935f * h(), 0.008f * h()};
    const auto part = [&](const Vec3& c, const Mat3& axes, const Vec3& radii, int rings,
                          int around) {
      bones.attach(mesh.add_ellipsoid(c, axes, radii * h(), rings, around), kHead);
    };
    part(center, rotation_x(-0.1f), {0.05f, 0.066f, 0.058f}, segments, segments + 16);
    // Hair: a slightly larger shell pushed back and up, leaving the face bare.
    part(center + Vec3{0, 0.012f, -0.014f} * h(), rotation_x(-0.3f), {0.053f, 0.06f, 0.056f},
         segments - 10, segments + 16);
    part(center + Vec3{0, -0.01f, 0.058f} * h(), rotation_x(0.5f), {0.008f, 0.016f, 0.01f}, 10, 16);
    for (int side = 0; side < 2; ++side) {
      const float s = side_sign(side);
      part(center + Vec3{s * 0.049f, 0.0f, 0.0f} * h(), rotation_z(s * 0.15f),
           {0.006f, 0.016f, 0.011f}, 10, 16);
      part(center + Vec3{s * 0.019f, 0.012f, 0.05f} * h(), Mat3::identity(), Vec3{0.0065f}, 8, 16);
    }
  }

  // A hand hanging at the side: palm facing the body, four fingers and a thumb at the front.
  void hand(int side) {
    const auto bone = kHandBone + static_cast<std::uint32_t>(side);
    const float s = side_sign(side);
    const Vec3 wrist = j.wrist[side];
    const Vec3 down = normalize(j.fingertip[side] - wrist);
    const Mat3 axes = frame_along(down);
    bones.attach_blended(mesh.add_ellipsoid(wrist + down * (0.028f * h()), axes,
                                            Vec3{0.012f, 0.034f, 0.027f} * h(), 20, segments),
                         bone, kForearm + static_cast<std::uint32_t>(side), down, 0.012f * h(),
                         mesh.positions());
    constexpr std::array<float, 4> across{0.019f, 0.0065f, -0.0065f, -0.019f};
    constexpr std::array<float, 4> length{0.043f, 0.048f, 0.045f, 0.036f};
    for (std::size_t f = 0; f < 4; ++f) {
      const Vec3 base = wrist + down * (0.055f * h()) + axes.z * (across[f] * h());
      bones.attach(mesh.add_capsule(base, base + down * (length[f] * h()), 0.0048f * h(),
                                    0.0038f * h(), segments / 3, 5, 4),
                   bone);
    }
    const Vec3 thumb_base = wrist + down * (0.02f * h()) + axes.z * (0.022f * h());
    const Vec3 thumb_dir = normalize(down + axes.z * 0.7f - Vec3{s * 0.25f, 0, 0});
    bones.attach(mesh.add_capsule(thumb_base, thumb_base + thumb_dir * (0.042f * h()),
                                  0.0065f * h(), 0.0045f * h(), segments / 3, 5, 4),
                 bone);
  }

  void foot(int side) {
    Lathe foot;
    foot.origin = {j.ankle[side].x, 0.024f * h(), 0.035f * h()};
    foot.axes = frame_along({0, 0, 1});
    foot.bottom = -0.078f * h();
    foot.top = 0.078f * h();
    foot.rings = ellipsoid_rings(0.078f * h(), 0.031f * h(), 32);
    foot.segments = segments;
    foot.depth_scale = 0.75f;
    foot.squareness = 0.7f;
    bones.attach_blended(mesh.add_lathe(foot), kFoot + static_cast<std::uint32_t>(side),
                         kShin + static_cast<std::uint32_t>(side), {0, -1, 0}, 0.02f * h(),
                         mesh.positions());
  }

  void build() {
    torso();
    limb(j.neck - Vec3{0, 0.03f * h(), 0}, j.skull, 0.032f * h(), 0.03f * h(), kNeck, kSpine, 6);
    head();
    for (int side = 0; side < 2; ++side) {
      const auto at = [&](std::uint32_t b) { return b + static_cast<std::uint32_t>(side); };
      limb(j.shoulder[side], j.elbow[side], 0.035f * h(), 0.027f * h(), at(kUpperArm), kSpine, 28);
      limb(j.elbow[side], j.wrist[side], 0.027f * h(), 0.018f * h(), at(kForearm), at(kUpperArm),
           28);
      hand(side);
      limb(j.hip[side], j.knee[side], 0.05f * h(), 0.033f * h(), at(kThigh), kPelvis, 28);
      limb(j.knee[side], j.ankle[side], 0.033f * h(), 0.02f * h(), at(kShin), at(kThigh), 28);
      foot(side);
    }
  }
};

// The idle at phase in [0, 2 pi): everything moves slowly and comes back where it started.
Pose idle_pose(const BenParams& p, float phase) {
  Pose pose{std::vector<Mat3>(kHumanBoneCount, Mat3::identity()), Vec3{0.0f}};
  const float sway = 1.5f * kDegree * std::sin(phase);
  const float lift = p.wave_amount * (0.5f - 0.5f * std::cos(phase));
  pose.local[kPelvis] = rotation_z(sway);
  pose.local[kSpine] = rotation_z(-1.5f * sway) * rotation_x(1.2f * kDegree * std::sin(2 * phase));
  pose.local[kNeck] = rotation_x(3.0f * kDegree * std::sin(phase));
  pose.local[kHead] = rotation_y(p.head_turn_degrees * kDegree * std::sin(phase));
  for (int side = 0; side < 2; ++side) {
    const auto at = [&](std::uint32_t b) { return b + static_cast<std::uint32_t>(side); };
    pose.local[at(kThigh)] = rotation_z(-sway);  // the legs stay upright under the hips
  }
  // The right arm lifts forward and bends until the hand is before the chest, then waves.
  const std::uint32_t right = 1;
  pose.local[kUpperArm + right] =
      rotation_z(-8.0f * kDegree * lift) * rotation_x(-35.0f * kDegree * lift);
  pose.local[kForearm + right] = rotation_x(-75.0f * kDegree * lift);
  pose.local[kHandBone + right] = rotation_z(20.0f * kDegree * lift * std::sin(3 * phase));
  pose.local[kUpperArm] = rotation_x(-4.0f * kDegree * std::sin(phase));
  pose.local[kForearm] = rotation_x(-6.0f * kDegree * (1.0f + std::sin(phase)));
  return pose;
}

}  // namespace

Result<Animation> make_ben(const BenParams& p) {
  if (p.keyframes < 1) return Error{"ben: keyframes must be at least 1"};
  if (p.segments < 6) return Error{"ben: segments must be at least 6"};
  const HumanJoints joints = human_joints(p.height);
  Skeleton bones = human_skeleton(joints);
  MeshBuilder mesh;
  BenBuild{joints, p.segments, mesh, bones}.build();
  std::vector<std::vector<Vec3>> keyframes;
  for (int k = 0; k < p.keyframes; ++k) {
    const float u =
        p.keyframes > 1 ? static_cast<float>(k) / static_cast<float>(p.keyframes - 1) : 0.0f;
    keyframes.push_back(bones.skin(mesh.positions(), idle_pose(p, 2.0f * kPi * u)));
    rest_on_ground(keyframes.back());
  }
  return Animation::create(mesh.take_faces(), std::move(keyframes));
}

}  // namespace bihrt
