#include "bihrt/builtin/doll.hpp"

#include <cmath>

#include "humanoid.hpp"
#include "mesh_builder.hpp"

namespace bihrt {

namespace {

using namespace builtin;

constexpr float kDegree = kPi / 180.0f;

// Tessellation: limbs take `segments` around, the head and body blocks more, so that the
// default of 12 gives the seed's 5,600 triangles.
struct DollDetail {
  int limb;
  int body;
};

// The wooden pieces, each attached rigidly to the bone it turns with; the ball joints ride on
// the bone below them, as on a real mannequin whose balls are part of the lower piece.
void build_doll(const HumanJoints& j, const DollDetail& d, MeshBuilder& mesh, Skeleton& bones) {
  const float h = j.height;
  const auto sphere = [&](const Vec3& c, float r, std::uint32_t bone) {
    bones.attach(mesh.add_ellipsoid(c, Mat3::identity(), Vec3{r}, 5, d.limb - 2), bone);
  };
  const auto limb = [&](const Vec3& a, const Vec3& b, float ra, float rb, std::uint32_t bone,
                        int body_rings) {
    const Vec3 dir = normalize(b - a);
    // Shortened at both ends so the ball joints show between the pieces.
    bones.attach(mesh.add_capsule(a + dir * ra, b - dir * rb, ra, rb, d.limb, 3, body_rings), bone);
  };

  bones.attach(mesh.add_ellipsoid({0, 0.935f * h, 0.005f * h}, rotation_x(-0.15f),
                                  {0.046f * h, 0.064f * h, 0.054f * h}, 14, d.body),
               kHead);
  limb(j.neck - Vec3{0, 0.02f * h, 0}, j.skull, 0.022f * h, 0.02f * h, kNeck, 2);
  bones.attach(mesh.add_ellipsoid({0, 0.75f * h, -0.01f * h}, Mat3::identity(),
                                  {0.1f * h, 0.085f * h, 0.06f * h}, 12, d.body),
               kSpine);
  bones.attach(mesh.add_ellipsoid(j.waist + Vec3{0, 0.01f * h, 0}, Mat3::identity(),
                                  {0.07f * h, 0.05f * h, 0.05f * h}, 8, d.body - 4),
               kSpine);
  bones.attach(mesh.add_ellipsoid({0, 0.55f * h, 0}, Mat3::identity(),
                                  {0.09f * h, 0.05f * h, 0.06f * h}, 10, d.body),
               kPelvis);

  for (int side = 0; side < 2; ++side) {
    const auto at = [&](std::uint32_t bone) { return bone + static_cast<std::uint32_t>(side); };
    sphere(j.shoulder[side], 0.03f * h, at(kUpperArm));
    limb(j.shoulder[side], j.elbow[side], 0.026f * h, 0.02f * h, at(kUpperArm), 2);
    sphere(j.elbow[side], 0.02f * h, at(kForearm));
    limb(j.elbow[side], j.wrist[side], 0.02f * h, 0.015f * h, at(kForearm), 2);
    sphere(j.wrist[side], 0.014f * h, at(kHandBone));
    // A mitten: thin across the palm (x), wide front to back (z).
    bones.attach(
        mesh.add_ellipsoid((j.wrist[side] + j.fingertip[side]) * 0.5f, frame_along({0, -1, 0}),
                           {0.013f * h, 0.048f * h, 0.026f * h}, 8, d.limb),
        at(kHandBone));

    sphere(j.hip[side], 0.035f * h, at(kThigh));
    limb(j.hip[side], j.knee[side], 0.036f * h, 0.026f * h, at(kThigh), 3);
    sphere(j.knee[side], 0.025f * h, at(kShin));
    limb(j.knee[side], j.ankle[side], 0.025f * h, 0.016f * h, at(kShin), 3);
    sphere(j.ankle[side], 0.017f * h, at(kFoot));
    Lathe foot;
    foot.origin = {j.ankle[side].x, 0.022f * h, 0.035f * h};
    foot.axes = frame_along({0, 0, 1});
    foot.bottom = -0.075f * h;
    foot.top = 0.075f * h;
    foot.rings = ellipsoid_rings(0.075f * h, 0.03f * h, 10);
    foot.segments = d.limb;
    foot.depth_scale = 0.7f;
    foot.squareness = 0.6f;
    bones.attach(mesh.add_lathe(foot), at(kFoot));
  }
}

// The walk: legs swing in antiphase, each knee bends while its leg swings forward, arms swing
// against the leg of their side, hips and shoulders counter-rotate. `phase` in radians.
Pose walk_pose(const DollParams& p, float phase) {
  Pose pose{std::vector<Mat3>(kHumanBoneCount, Mat3::identity()), Vec3{0.0f}};
  const float hip = p.hip_swing_degrees * kDegree, knee = p.knee_bend_degrees * kDegree;
  const float arm = p.arm_swing_degrees * kDegree;
  pose.local[kPelvis] = rotation_y(6.0f * kDegree * std::sin(phase));
  pose.local[kSpine] = rotation_y(-9.0f * kDegree * std::sin(phase)) * rotation_x(0.05f);
  pose.local[kHead] = rotation_y(4.0f * kDegree * std::sin(phase));
  for (int side = 0; side < 2; ++side) {
    const auto at = [&](std::uint32_t bone) { return bone + static_cast<std::uint32_t>(side); };
    const float s = std::sin(phase + kPi * static_cast<float>(side));
    const float c = std::cos(phase + kPi * static_cast<float>(side));
    // A negative turn about x swings a hanging limb forward (+z).
    const float thigh = -hip * s;
    const float swing = std::max(0.0f, std::cos(phase + kPi * static_cast<float>(side) - 0.4f));
    const float shin = 5.0f * kDegree + knee * swing * swing;
    pose.local[at(kThigh)] = rotation_x(thigh);
    pose.local[at(kShin)] = rotation_x(shin);
    pose.local[at(kFoot)] = rotation_x(-0.8f * (thigh + shin) + 0.1f * c);
    pose.local[at(kUpperArm)] = rotation_z(side_sign(side) * 6.0f * kDegree) * rotation_x(arm * s);
    pose.local[at(kForearm)] = rotation_x(-(12.0f + 25.0f * std::max(0.0f, -s)) * kDegree);
  }
  return pose;
}

}  // namespace

Result<Animation> make_doll(const DollParams& p) {
  if (p.keyframes < 1) return Error{"doll: keyframes must be at least 1"};
  if (p.segments < 3) return Error{"doll: segments must be at least 3"};
  const HumanJoints joints = human_joints(p.height);
  Skeleton bones = human_skeleton(joints);
  MeshBuilder mesh;
  build_doll(joints, {p.segments, p.segments + 8}, mesh, bones);

  // Each cycle is two steps, each step as long as the legs' swing spans on the ground.
  const float leg = joints.hip[0].y - joints.ankle[0].y;
  const float distance = p.walk_cycles * 4.0f * leg * std::sin(p.hip_swing_degrees * kDegree);
  std::vector<std::vector<Vec3>> keyframes;
  for (int k = 0; k < p.keyframes; ++k) {
    const float u =
        p.keyframes > 1 ? static_cast<float>(k) / static_cast<float>(p.keyframes - 1) : 0.0f;
    Pose pose = walk_pose(p, 2.0f * kPi * p.walk_cycles * u);
    pose.root_offset = {0.0f, 0.0f, distance * (u - 0.5f)};
    keyframes.push_back(bones.skin(mesh.positions(), pose));
    rest_on_ground(keyframes.back());
  }
  return Animation::create(mesh.take_faces(), std::move(keyframes));
}

}  // namespace bihrt
