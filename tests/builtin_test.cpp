#include "bihrt/builtin/builtin_animations.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <string>
#include <utility>

#include "../src/builtin/mesh_builder.hpp"

namespace bihrt {
namespace {

// Each built-in is generated once per test binary: fairy takes a noticeable fraction of a
// second, and every test below only reads the result.
const Animation& generated(std::string_view name) {
  static std::map<std::string, Animation, std::less<>> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    Result<Animation> made = make_builtin_animation(name);
    EXPECT_TRUE(made.ok()) << (made.ok() ? "" : made.error().message);
    it = cache.emplace(std::string(name), std::move(made).value()).first;
  }
  return it->second;
}

std::vector<std::string> names() {
  std::vector<std::string> out;
  for (const BuiltinAnimationInfo& info : builtin_animations()) out.emplace_back(info.name);
  return out;
}

class Builtin : public testing::TestWithParam<std::string> {
 protected:
  const BuiltinAnimationInfo& info() const { return *find_builtin_animation(GetParam()); }
  const Animation& animation() const { return generated(GetParam()); }
};

TEST_P(Builtin, MatchesTheSeedsTriangleAndKeyframeCounts) {
  const double target = static_cast<double>(info().target_triangles);
  EXPECT_NEAR(static_cast<double>(animation().triangle_count()), target, 0.02 * target);
  EXPECT_EQ(animation().keyframe_count(), info().keyframes);
}

TEST_P(Builtin, TrianglesAreNotDegenerate) {
  const Animation& a = animation();
  for (const Face& f : a.faces()) {
    ASSERT_NE(f[0], f[1]);
    ASSERT_NE(f[1], f[2]);
    ASSERT_NE(f[2], f[0]);
    const auto p = a.keyframe(0);
    ASSERT_GT(length(cross(p[f[1]] - p[f[0]], p[f[2]] - p[f[0]])), 0.0f);
  }
}

TEST_P(Builtin, GeneratesTheSameBytesTwice) {
  Result<Animation> again = make_builtin_animation(GetParam());
  ASSERT_TRUE(again.ok());
  const Animation& a = animation();
  const Animation& b = *again;
  ASSERT_EQ(a.vertex_count(), b.vertex_count());
  ASSERT_EQ(a.triangle_count(), b.triangle_count());
  ASSERT_EQ(a.keyframe_count(), b.keyframe_count());
  EXPECT_EQ(std::memcmp(a.faces().data(), b.faces().data(), a.faces().size_bytes()), 0);
  for (std::size_t k = 0; k < a.keyframe_count(); ++k)
    ASSERT_EQ(std::memcmp(a.keyframe(k).data(), b.keyframe(k).data(), a.keyframe(k).size_bytes()),
              0)
        << "keyframe " << k;
}

TEST_P(Builtin, Moves) {
  EXPECT_GT(animation().motion_stats().max_step, 0.0);
}

INSTANTIATE_TEST_SUITE_P(All, Builtin, testing::ValuesIn(names()),
                         [](const auto& param) { return param.param; });

// Every edge of a closed, consistently wound surface is used exactly once in each direction;
// the figures are built of closed parts only (the forest's ground is open).
void expect_closed_and_outward(const Animation& a) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const Face& f : a.faces())
    for (int e = 0; e < 3; ++e) ++directed[{f[e], f[(e + 1) % 3]}];
  for (const auto& [edge, count] : directed) {
    ASSERT_EQ(count, 1) << "edge " << edge.first << "-" << edge.second;
    ASSERT_EQ(directed.count({edge.second, edge.first}), 1u)
        << "open edge " << edge.first << "-" << edge.second;
  }
  // Outward winding gives a positive enclosed volume (divergence theorem: the sum of the
  // signed tetrahedra spanned by the origin and each face).
  const auto p = a.keyframe(0);
  double volume = 0.0;
  for (const Face& f : a.faces()) volume += dot(p[f[0]], cross(p[f[1]], p[f[2]])) / 6.0;
  EXPECT_GT(volume, 0.0);
}

TEST(BuiltinShapes, FiguresAreClosedAndWoundOutwards) {
  for (const char* name : {"doll", "hand", "ben"}) {
    SCOPED_TRACE(name);
    expect_closed_and_outward(generated(name));
  }
}

TEST(BuiltinShapes, WalkersStandOnTheGround) {
  for (const char* name : {"doll", "ben"}) {
    const Animation& a = generated(name);
    for (std::size_t k = 0; k < a.keyframe_count(); ++k)
      EXPECT_EQ(a.keyframe_bounds(k).min.y, 0.0f) << name << " keyframe " << k;
  }
}

TEST(BuiltinMotion, BenChangesLittleBetweenKeyframes) {
  EXPECT_LE(generated("ben").motion_stats().mean_step, 0.007);
  EXPECT_NEAR(find_builtin_animation("ben")->view_distance, 4.0f, 1.0f);
}

TEST(BuiltinMotion, DollWalksForward) {
  const Animation& doll = generated("doll");
  const float first = doll.keyframe_bounds(0).center().z;
  const float last = doll.keyframe_bounds(doll.keyframe_count() - 1).center().z;
  EXPECT_GT(last - first, 0.5f);  // metres: it walks a stride or more, towards +z
}

TEST(BuiltinMotion, HandClosesAndOpens) {
  // Closed, the fingers no longer reach up: the box's top drops by most of a finger length.
  const Animation& hand = generated("hand");
  const std::size_t middle = hand.keyframe_count() / 2;
  const float open = hand.keyframe_bounds(0).max.y;
  EXPECT_LT(hand.keyframe_bounds(middle).max.y, open - 0.05f);
  EXPECT_EQ(hand.keyframe_bounds(hand.keyframe_count() - 1).max.y, open);
}

TEST(BuiltinMotion, FairyDartsThroughAStillForestWithSwayingPlants) {
  const Animation& fairy = generated("fairy");
  EXPECT_GE(fairy.motion_stats().max_step, 0.15);
  // Classify vertices by their largest step: still (the forest), a little (swaying plants),
  // far (the fairy, whose mean step must be large too).
  const double diagonal = fairy.union_bounds().diagonal();
  std::size_t still = 0, swaying = 0, flying = 0;
  double flying_step = 0.0;
  for (std::size_t i = 0; i < fairy.vertex_count(); ++i) {
    double largest = 0.0, sum = 0.0;
    for (std::size_t k = 0; k + 1 < fairy.keyframe_count(); ++k) {
      const double step = length(fairy.keyframe(k + 1)[i] - fairy.keyframe(k)[i]);
      largest = std::max(largest, step);
      sum += step;
    }
    if (largest == 0.0) {
      ++still;
    } else if (largest < 0.01 * diagonal) {
      ++swaying;
    } else {
      ++flying;
      flying_step += sum / double(fairy.keyframe_count() - 1);
    }
  }
  EXPECT_GT(still, fairy.vertex_count() * 4 / 5);
  EXPECT_GT(swaying, 1000u);
  ASSERT_GT(flying, 0u);
  EXPECT_LT(flying, fairy.vertex_count() / 20);  // a small figure
  EXPECT_GE(flying_step / double(flying) / diagonal, 0.1);
}

TEST(BuiltinLookup, UnknownNameIsAnErrorListingTheKnownOnes) {
  EXPECT_EQ(find_builtin_animation("dragon"), nullptr);
  Result<Animation> made = make_builtin_animation("dragon");
  ASSERT_FALSE(made.ok());
  EXPECT_NE(made.error().message.find("dragon"), std::string::npos);
  for (const std::string& name : names())
    EXPECT_NE(made.error().message.find(name), std::string::npos) << name;
}

TEST(BuiltinLookup, ListsTheSeedsTableInOrder) {
  EXPECT_EQ(names(), (std::vector<std::string>{"doll", "hand", "ben", "fairy"}));
  for (const BuiltinAnimationInfo& info : builtin_animations())
    EXPECT_EQ(find_builtin_animation(info.name), &info);
}

TEST(BuiltinRng, MatchesTheSplitMix64ReferenceSequence) {
  // The first outputs of SplitMix64 seeded with 0, as published with the algorithm.
  builtin::Rng rng(0);
  EXPECT_EQ(rng.next_u64(), 0xe220a8397b1dcdafull);
  EXPECT_EQ(rng.next_u64(), 0x6e789e6aa1b965f4ull);
  EXPECT_EQ(rng.next_u64(), 0x06c45d188009454full);
}

TEST(BuiltinMeshBuilder, LatheHasTwoTrianglesPerRingAndSegment) {
  builtin::MeshBuilder mesh;
  const builtin::VertexRange range =
      mesh.add_ellipsoid({0, 0, 0}, builtin::Mat3::identity(), {1, 2, 3}, 7, 11);
  EXPECT_EQ(range.count, 7u * 11u + 2u);
  EXPECT_EQ(mesh.faces().size(), 2u * 7u * 11u);
  // On the ellipsoid: (x/1)^2 + (y/2)^2 + (z/3)^2 = 1 for every vertex.
  for (const Vec3& p : mesh.positions())
    EXPECT_NEAR(p.x * p.x + p.y * p.y / 4 + p.z * p.z / 9, 1.0f, 1e-5f);
}

}  // namespace
}  // namespace bihrt
