#include "bihrt/builtin/fairy.hpp"

#include <array>
#include <cmath>

#include "mesh_builder.hpp"
#include "skeleton.hpp"

namespace bihrt {

namespace {

using namespace builtin;

// Gentle hills, around y = 0.
float ground_height(float x, float z) {
  return 0.5f * std::sin(0.21f * x + 0.4f) * std::cos(0.17f * z - 0.3f) +
         0.25f * std::sin(0.43f * x + 0.37f * z);
}

// A cone with a flat base, its base centred at `base`: a conifer's tier of branches.
VertexRange add_cone(MeshBuilder& mesh, const Vec3& base, float radius, float height, int segments,
                     int rings) {
  Lathe cone;
  cone.origin = base;
  cone.bottom = 0.0f;
  cone.top = height;
  cone.segments = segments;
  cone.rings.push_back({0.0f, radius});  // the rim, above the base's pole
  for (int i = 1; i < rings; ++i) {
    const float u = static_cast<float>(i) / static_cast<float>(rings);
    // Slightly concave, so the tier droops like branches under their own weight.
    cone.rings.push_back({height * u, radius * (1.0f - u) * (1.0f - 0.25f * u)});
  }
  cone.rings.front().height = 0.02f * height;
  return mesh.add_lathe(cone);
}

void add_conifer(MeshBuilder& mesh, Rng& rng, const Vec3& at, float height) {
  const float trunk = 0.018f * height + 0.08f;
  mesh.add_capsule(at - Vec3{0, 0.3f, 0}, at + Vec3{0, 0.45f * height, 0}, trunk, 0.5f * trunk, 12,
                   3, 4);
  constexpr int kTiers = 4;
  for (int t = 0; t < kTiers; ++t) {
    const float u = static_cast<float>(t) / kTiers;
    const float radius = (0.34f - 0.2f * u) * height * rng.uniform(0.9f, 1.1f);
    const Vec3 base = at + Vec3{0, (0.2f + 0.18f * static_cast<float>(t)) * height, 0};
    add_cone(mesh, base, radius, (0.42f - 0.07f * u) * height, 28, 10);
  }
}

void add_broadleaf(MeshBuilder& mesh, Rng& rng, const Vec3& at, float height) {
  const float trunk = 0.03f * height + 0.1f;
  const Vec3 fork = at + Vec3{0, 0.45f * height, 0};
  mesh.add_capsule(at - Vec3{0, 0.3f, 0}, fork, trunk, 0.7f * trunk, 14, 3, 6);
  const Vec3 crown = at + Vec3{0, 0.68f * height, 0};
  constexpr int kBranches = 3;
  const float turn = rng.uniform(0.0f, 2.0f * kPi);
  for (int b = 0; b < kBranches; ++b) {
    const float angle = turn + 2.0f * kPi * static_cast<float>(b) / kBranches;
    const Vec3 tip = crown + Vec3{std::cos(angle), 0.5f, std::sin(angle)} * (0.2f * height);
    mesh.add_capsule(fork - Vec3{0, 0.3f, 0}, tip, 0.55f * trunk, 0.25f * trunk, 8, 2, 4);
  }
  // The canopy: overlapping blobs of leaves around the crown.
  constexpr int kBlobs = 6;
  for (int b = 0; b < kBlobs; ++b) {
    const float angle = turn + 2.0f * kPi * (static_cast<float>(b) + 0.5f) / (kBlobs - 1);
    const float spread = b == 0 ? 0.0f : 0.2f * height;
    const Vec3 center = crown + Vec3{spread * std::cos(angle), (b == 0 ? 0.12f : 0.0f) * height,
                                     spread * std::sin(angle)};
    const float r = height * rng.uniform(0.17f, 0.22f);
    mesh.add_ellipsoid(center, rotation_y(angle), {r, 0.8f * r, 0.9f * r}, 12, 20);
  }
}

// A plant and where it stands, for swaying it.
struct Plant {
  VertexRange range;
  Vec3 base;
  float height;
  float phase;  ///< of its swaying; the plant is still if `sways` is false
  bool sways;
};

// A fern: fronds leaning out from the base like a shuttlecock.
void add_fern(MeshBuilder& mesh, Rng& rng, const Vec3& at, float height) {
  constexpr int kFronds = 5;
  const float turn = rng.uniform(0.0f, 2.0f * kPi);
  for (int f = 0; f < kFronds; ++f) {
    const float angle = turn + 2.0f * kPi * static_cast<float>(f) / kFronds;
    const Vec3 out{std::cos(angle), 0.0f, std::sin(angle)};
    const Vec3 dir = normalize(out * 0.8f + Vec3{0, 1, 0});
    // A flat, pointed leaf: wide across (x column horizontal), thin through.
    Lathe frond;
    frond.origin = at;
    frond.axes = frame_along(dir, cross(Vec3{0, 1, 0}, out));
    frond.bottom = 0.0f;
    frond.top = height;
    frond.segments = 6;
    frond.depth_scale = 0.15f;
    for (int i = 1; i <= 8; ++i) {
      const float u = static_cast<float>(i) / 9.0f;
      frond.rings.push_back({height * u, 0.12f * height * std::sin(kPi * u)});
    }
    mesh.add_lathe(frond);
  }
}

void add_flower(MeshBuilder& mesh, Rng& rng, const Vec3& at, float height) {
  const Vec3 top = at + Vec3{rng.uniform(-0.1f, 0.1f), height, rng.uniform(-0.1f, 0.1f)};
  mesh.add_capsule(at, top, 0.012f, 0.01f, 6, 2, 4);
  mesh.add_ellipsoid(top, Mat3::identity(), {0.07f, 0.035f, 0.07f}, 6, 12);
}

struct Forest {
  MeshBuilder mesh;
  std::vector<Plant> plants;
};

// Points at least `spacing` apart in the square of half-size `half`, by rejection sampling
// (a dart throw; deterministic because the generator is).
std::vector<Vec3> scatter(Rng& rng, int count, float half, float spacing,
                          const std::vector<Vec3>& avoid, float avoid_spacing) {
  std::vector<Vec3> points;
  const auto far_from = [](const std::vector<Vec3>& others, const Vec3& p, float d) {
    for (const Vec3& o : others)
      if ((o.x - p.x) * (o.x - p.x) + (o.z - p.z) * (o.z - p.z) < d * d) return false;
    return true;
  };
  for (int attempt = 0; attempt < 200 * count && static_cast<int>(points.size()) < count;
       ++attempt) {
    Vec3 p{rng.uniform(-half, half), 0.0f, rng.uniform(-half, half)};
    if (!far_from(points, p, spacing) || !far_from(avoid, p, avoid_spacing)) continue;
    p.y = ground_height(p.x, p.z);
    points.push_back(p);
  }
  return points;
}

Forest build_forest(const FairyParams& p) {
  Forest forest;
  Rng rng(p.seed);
  const float half = 0.5f * p.forest_size;
  forest.mesh.add_terrain(-half, half, -half, half, p.terrain_cells, p.terrain_cells,
                          ground_height);
  const std::vector<Vec3> trees = scatter(rng, p.trees, 0.9f * half, 0.09f * p.forest_size, {}, 0);
  for (const Vec3& at : trees) {
    const float height = rng.uniform(6.0f, 11.0f);
    if (rng.below(2) == 0)
      add_conifer(forest.mesh, rng, at, height);
    else
      add_broadleaf(forest.mesh, rng, at, height);
  }
  const std::vector<Vec3> spots = scatter(rng, p.plants, 0.95f * half, 0.5f, trees, 1.2f);
  for (const Vec3& at : spots) {
    const std::uint32_t first = forest.mesh.vertex_count();
    const bool fern = rng.below(3) != 0;
    const float height = fern ? rng.uniform(0.5f, 1.1f) : rng.uniform(0.3f, 0.6f);
    if (fern)
      add_fern(forest.mesh, rng, at, height);
    else
      add_flower(forest.mesh, rng, at, height);
    const float phase = rng.uniform(0.0f, 2.0f * kPi);
    const bool sways = rng.uniform() < p.swaying_share;
    forest.plants.push_back(
        {{first, forest.mesh.vertex_count() - first}, at, height, phase, sways});
  }
  return forest;
}

// The fairy, built at the origin facing +z, with its wings on bones so they can flap.
struct FairyRig {
  MeshBuilder mesh;
  Skeleton bones;
  std::array<std::uint32_t, 2> wings{};  ///< left (+x) and right
};

FairyRig build_fairy(float h) {
  FairyRig rig;
  const std::uint32_t body = rig.bones.add_bone(-1, {0, 0, 0});
  MeshBuilder& m = rig.mesh;
  const auto rigid = [&](VertexRange r, std::uint32_t bone) { rig.bones.attach(r, bone); };
  rigid(m.add_ellipsoid(Vec3{0, 0.36f, 0} * h, Mat3::identity(), Vec3{0.1f} * h, 12, 16), body);
  rigid(m.add_ellipsoid(Vec3{0, 0.39f, -0.02f} * h, Mat3::identity(), Vec3{0.11f, 0.1f, 0.11f} * h,
                        10, 16),
        body);
  rigid(m.add_ellipsoid(Vec3{0, 0.15f, 0} * h, Mat3::identity(), Vec3{0.07f, 0.12f, 0.05f} * h, 12,
                        16),
        body);
  Lathe dress;
  dress.origin = Vec3{0, -0.2f, 0} * h;
  dress.bottom = 0.0f;
  dress.top = 0.27f * h;
  dress.segments = 20;
  for (int i = 0; i < 8; ++i) {
    const float u = static_cast<float>(i) / 7.0f;
    dress.rings.push_back({0.25f * h * u, (0.16f - 0.1f * u) * h});
  }
  rigid(m.add_lathe(dress), body);
  for (int side = 0; side < 2; ++side) {
    const float s = side == 0 ? 1.0f : -1.0f;
    rigid(m.add_capsule(Vec3{s * 0.08f, 0.24f, 0} * h, Vec3{s * 0.2f, 0.06f, 0.04f} * h, 0.02f * h,
                        0.016f * h, 8, 3, 2),
          body);
    rigid(m.add_capsule(Vec3{s * 0.04f, -0.18f, 0} * h, Vec3{s * 0.05f, -0.48f, -0.02f} * h,
                        0.025f * h, 0.018f * h, 8, 3, 2),
          body);
  }
  // Wings: thin veined ovals on the back, an upper and a lower pair, each pair on one bone.
  for (int side = 0; side < 2; ++side) {
    const float s = side == 0 ? 1.0f : -1.0f;
    const Vec3 root = Vec3{s * 0.03f, 0.2f, -0.06f} * h;
    rig.wings[side] = rig.bones.add_bone(static_cast<int>(body), root);
    const std::array<Vec3, 2> span{{normalize({s, 0.7f, -0.15f}), normalize({s, -0.5f, -0.15f})}};
    const std::array<float, 2> size{0.3f, 0.2f};
    for (std::size_t w = 0; w < 2; ++w) {
      const Vec3 center = root + span[w] * (size[w] * h);
      rigid(m.add_ellipsoid(center, frame_along(span[w], {0, 0, 1}),
                            Vec3{0.012f, size[w], 0.45f * size[w]} * h, 10, 16),
            rig.wings[side]);
    }
  }
  return rig;
}

// The flight: a Lissajous figure over the forest, fast enough that the fairy covers a large
// part of the scene between keyframes, rising and dipping between the trees.
Vec3 flight_point(const FairyParams& p, float u) {
  const float turn = 2.0f * kPi * u;
  return {p.flight_radius * std::sin(3.0f * turn + 0.4f), 2.3f + 1.0f * std::sin(5.0f * turn),
          p.flight_radius * std::sin(2.0f * turn)};
}

Pose fairy_pose(const FairyRig& rig, const FairyParams& p, int k) {
  const float u =
      p.keyframes > 1 ? static_cast<float>(k) / static_cast<float>(p.keyframes - 1) : 0.0f;
  const float du = 0.01f;
  const Vec3 velocity = flight_point(p, u + du) - flight_point(p, u - du);
  Pose pose = rig.bones.rest_pose();
  // Face the direction of flight and lean into it.
  pose.local[0] = rotation_y(std::atan2(velocity.x, velocity.z)) * rotation_x(0.6f);
  pose.root_offset = flight_point(p, u);
  // Wings beat once per keyframe pair: up on even keyframes, down on odd ones.
  const float beat = (k % 2 == 0 ? 0.6f : -0.5f);
  pose.local[rig.wings[0]] = rotation_z(beat);
  pose.local[rig.wings[1]] = rotation_z(-beat);
  return pose;
}

// Bends a plant's vertices with the wind: the higher a vertex above the plant's base, the
// further it moves, quadratically, as a stalk bends.
void sway(std::vector<Vec3>& positions, const Plant& plant, float u) {
  const float gust = 0.12f * plant.height * std::sin(2.0f * kPi * 3.0f * u + plant.phase);
  const Vec3 wind = Vec3{0.8f, 0.0f, 0.6f} * gust;
  for (std::uint32_t i = plant.range.first; i < plant.range.first + plant.range.count; ++i) {
    const float rise = std::max(0.0f, positions[i].y - plant.base.y) / plant.height;
    positions[i] += wind * (rise * rise);
  }
}

}  // namespace

Result<Animation> make_fairy(const FairyParams& p) {
  if (p.keyframes < 1) return Error{"fairy: keyframes must be at least 1"};
  if (!(p.forest_size > 0.0f)) return Error{"fairy: forest_size must be positive"};
  if (p.terrain_cells < 1) return Error{"fairy: terrain_cells must be at least 1"};
  Forest forest = build_forest(p);
  const FairyRig fairy = build_fairy(p.fairy_height);
  const VertexRange fairy_range = forest.mesh.append(fairy.mesh);

  std::vector<std::vector<Vec3>> keyframes;
  keyframes.reserve(static_cast<std::size_t>(p.keyframes));
  for (int k = 0; k < p.keyframes; ++k) {
    const float u =
        p.keyframes > 1 ? static_cast<float>(k) / static_cast<float>(p.keyframes - 1) : 0.0f;
    std::vector<Vec3> positions = forest.mesh.positions();
    for (const Plant& plant : forest.plants)
      if (plant.sways) sway(positions, plant, u);
    const std::vector<Vec3> flying =
        fairy.bones.skin(fairy.mesh.positions(), fairy_pose(fairy, p, k));
    std::copy(flying.begin(), flying.end(), positions.begin() + fairy_range.first);
    keyframes.push_back(std::move(positions));
  }
  return Animation::create(forest.mesh.take_faces(), std::move(keyframes));
}

}  // namespace bihrt
