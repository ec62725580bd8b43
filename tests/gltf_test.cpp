#include "bihrt/io/gltf.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "bihrt/io/animation_source.hpp"
#include "cli_runner.hpp"
#include "gltf_test_files.hpp"
#include "temp_dir.hpp"

namespace bihrt {
namespace {

using test::GltfFile;
using test::TempDir;

constexpr float kTol = 1e-5f;
const float kSqrt2 = std::sqrt(2.0f);

void expect_near(const Vec3& actual, const Vec3& expected, const std::string& what) {
  EXPECT_NEAR(actual.x, expected.x, kTol) << what;
  EXPECT_NEAR(actual.y, expected.y, kTol) << what;
  EXPECT_NEAR(actual.z, expected.z, kTol) << what;
}

GltfAnimation parse_ok(const std::string& bytes, const LoadOptions& options = {}) {
  auto loaded = parse_gltf(bytes, "test.gltf", options);
  EXPECT_TRUE(loaded) << loaded.error().message;
  if (!loaded) throw std::runtime_error(loaded.error().message);
  return std::move(loaded).value();
}

std::string parse_error(const std::string& bytes, const LoadOptions& options = {}) {
  auto loaded = parse_gltf(bytes, "test.gltf", options);
  EXPECT_FALSE(loaded) << "parsed although it should not";
  return loaded ? std::string() : loaded.error().message;
}

// One triangle (0,0,0), (1,0,0), (0,1,0).
int add_triangle_mesh(GltfFile& file) {
  const int positions = file.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3", 3);
  return file.add_mesh({{"primitives", {{{"attributes", {{"POSITION", positions}}}}}}});
}

// Node-animated triangle: a root node translated (0,0,0) -> (2,0,0) -> (2,2,0) at t = 0, 1, 2
// (LINEAR), its child scaled by 2 and turned about z from 0 to 90 degrees over t = 0..2 (LINEAR,
// slerp), holding the triangle. A second, still triangle sits in another root node moved to
// z = 5.
GltfFile node_animated_triangle() {
  GltfFile file;
  const int mesh = add_triangle_mesh(file);
  const int child = file.add_node({{"mesh", mesh}, {"scale", {2, 2, 2}}}, false);
  const int root = file.add_node({{"children", {child}}}, true);
  file.add_node({{"mesh", mesh}, {"translation", {0, 0, 5}}}, true);
  file.animate(0, root, "translation", {0, 1, 2}, {0, 0, 0, 2, 0, 0, 2, 2, 0}, 3);
  const float s = std::sin(std::numbers::pi_v<float> / 4),
              c = std::cos(std::numbers::pi_v<float> / 4);
  file.animate(0, child, "rotation", {0, 2}, {0, 0, 0, 1, 0, 0, s, c}, 4);
  return file;
}

TEST(Gltf, NodeAnimationAtTheClipsKeyTimes) {
  const GltfAnimation loaded = parse_ok(node_animated_triangle().gltf());
  const Animation& a = loaded.animation;
  ASSERT_EQ(a.keyframe_count(), 3u);  // key times {0, 1, 2}, the union of both channels
  ASSERT_EQ(a.triangle_count(), 2u);
  ASSERT_EQ(a.vertex_count(), 6u);
  EXPECT_EQ(loaded.keyframe_times, (std::vector<float>{0, 1, 2}));
  EXPECT_EQ(loaded.clip, 0);
  // t = 0: scaled by 2, not turned, not moved.
  expect_near(a.keyframe(0)[1], {2, 0, 0}, "t=0 v1");
  expect_near(a.keyframe(0)[2], {0, 2, 0}, "t=0 v2");
  // t = 1: turned 45 degrees, moved by (2,0,0): (2,0,0) -> (sqrt2, sqrt2, 0) + (2,0,0).
  expect_near(a.keyframe(1)[1], {2 + kSqrt2, kSqrt2, 0}, "t=1 v1");
  expect_near(a.keyframe(1)[2], {2 - kSqrt2, kSqrt2, 0}, "t=1 v2");
  // t = 2: turned 90 degrees, moved by (2,2,0): (2,0,0) -> (0,2,0) + (2,2,0).
  expect_near(a.keyframe(2)[1], {2, 4, 0}, "t=2 v1");
  expect_near(a.keyframe(2)[2], {0, 2, 0}, "t=2 v2");
  // The other mesh node stays where its own translation puts it.
  for (std::size_t k = 0; k < 3; ++k) {
    expect_near(a.keyframe(k)[3], {0, 0, 5}, "still v0");
    expect_near(a.keyframe(k)[4], {1, 0, 5}, "still v1");
  }
}

TEST(Gltf, KeyframesOptionSamplesEvenlySpacedTimes) {
  LoadOptions options;
  options.keyframes = 5;  // t = 0, 0.5, 1, 1.5, 2
  const GltfAnimation loaded = parse_ok(node_animated_triangle().gltf(), options);
  const Animation& a = loaded.animation;
  ASSERT_EQ(a.keyframe_count(), 5u);
  EXPECT_EQ(loaded.keyframe_times, (std::vector<float>{0, 0.5f, 1, 1.5f, 2}));
  // t = 0.5: turned 22.5 degrees, moved by (1,0,0).
  const float angle = std::numbers::pi_v<float> / 8;
  expect_near(a.keyframe(1)[1], {1 + 2 * std::cos(angle), 2 * std::sin(angle), 0}, "t=0.5");
  // t = 1.5: turned 67.5 degrees, moved by (2,1,0).
  const float later = 3 * std::numbers::pi_v<float> / 8;
  expect_near(a.keyframe(3)[1], {2 + 2 * std::cos(later), 1 + 2 * std::sin(later), 0}, "t=1.5");
}

TEST(Gltf, GlbGivesTheSameAnimationAsGltf) {
  const GltfFile file = node_animated_triangle();
  const GltfAnimation text = parse_ok(file.gltf());
  const GltfAnimation binary = parse_ok(file.glb());
  ASSERT_EQ(binary.animation.keyframe_count(), text.animation.keyframe_count());
  for (std::size_t k = 0; k < text.animation.keyframe_count(); ++k)
    for (std::size_t v = 0; v < text.animation.vertex_count(); ++v)
      EXPECT_EQ(binary.animation.keyframe(k)[v], text.animation.keyframe(k)[v]);
}

TEST(Gltf, StepHoldsAndCubicSplineFollowsItsTangents) {
  GltfFile file;
  const int mesh = add_triangle_mesh(file);
  const int stepped = file.add_node({{"mesh", mesh}}, true);
  const int curved = file.add_node({{"mesh", mesh}}, true);
  file.animate(0, stepped, "translation", {0, 1}, {0, 0, 0, 0, 0, 7}, 3, "STEP");
  // Cubic keys: (in-tangent, value, out-tangent) each. Key 0: value 0, out-tangent (3,0,0);
  // key 1: in-tangent 0, value (1,0,0).
  file.animate(0, curved, "translation", {0, 1},
               {0, 0, 0, 0, 0, 0, 3, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0}, 3, "CUBICSPLINE");
  LoadOptions options;
  options.keyframes = 3;  // t = 0, 0.5, 1
  const Animation a = parse_ok(file.gltf(), options).animation;
  ASSERT_EQ(a.keyframe_count(), 3u);
  expect_near(a.keyframe(1)[0], {0, 0, 0}, "step holds key 0 at t=0.5");
  expect_near(a.keyframe(2)[0], {0, 0, 7}, "step reaches key 1 at t=1");
  // Hermite at s = 0.5, dt = 1: h00 * 0 + h10 * 3 + h01 * 1 + h11 * 0 = 0.125 * 3 + 0.5 * 1.
  expect_near(a.keyframe(1)[3], {0.875f, 0, 0}, "cubic at t=0.5");
  expect_near(a.keyframe(2)[3], {1, 0, 0}, "cubic at t=1");
}

// Morphing quad: (0,0,0), (1,0,0), (1,1,0), (0,1,0) as two triangles (ushort indices); target 0
// lifts vertex 2 by 1 in z, target 1 lowers every vertex by 1. Weights (0,0) at t=0, (1,0) at
// t=1, (0.5,0.5) at t=2.
GltfFile morphing_quad() {
  GltfFile file;
  const int positions = file.floats({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, "VEC3", 3);
  const int lift = file.floats({0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0}, "VEC3", 3);
  const int lower = file.floats({0, 0, -1, 0, 0, -1, 0, 0, -1, 0, 0, -1}, "VEC3", 3);
  const int indices =
      file.add_accessor(std::vector<std::uint16_t>{0, 1, 2, 0, 2, 3}, 5123, "SCALAR", 1);
  const int mesh = file.add_mesh({{"primitives",
                                   {{{"attributes", {{"POSITION", positions}}},
                                     {"indices", indices},
                                     {"targets", {{{"POSITION", lift}}, {{"POSITION", lower}}}}}}},
                                  {"weights", {0.25, 0}}});
  const int node = file.add_node({{"mesh", mesh}}, true);
  file.animate(0, node, "weights", {0, 1, 2}, {0, 0, 1, 0, 0.5f, 0.5f}, 1);
  return file;
}

TEST(Gltf, MorphTargetsFollowTheirAnimatedWeights) {
  const Animation a = parse_ok(morphing_quad().gltf()).animation;
  ASSERT_EQ(a.keyframe_count(), 3u);
  ASSERT_EQ(a.triangle_count(), 2u);
  EXPECT_EQ(a.faces()[1], (Face{0, 2, 3}));
  expect_near(a.keyframe(0)[2], {1, 1, 0}, "t=0 v2");
  expect_near(a.keyframe(1)[2], {1, 1, 1}, "t=1 v2");
  expect_near(a.keyframe(1)[0], {0, 0, 0}, "t=1 v0");
  expect_near(a.keyframe(2)[2], {1, 1, 0}, "t=2 v2: +0.5 - 0.5");
  expect_near(a.keyframe(2)[3], {0, 1, -0.5f}, "t=2 v3");
}

TEST(Gltf, StillFileUsesTheMeshsDefaultWeights) {
  GltfFile file = morphing_quad();
  file.json.erase("animations");
  const GltfAnimation loaded = parse_ok(file.gltf());
  ASSERT_EQ(loaded.animation.keyframe_count(), 1u);
  EXPECT_EQ(loaded.clip, -1);
  EXPECT_TRUE(loaded.clips.empty());
  expect_near(loaded.animation.keyframe(0)[2], {1, 1, 0.25f}, "weight 0.25 of target 0");
}

// Skinned two-bone strip: vertices (0,y,0) and (1,y,0) for y = 0, 1, 2 (6 vertices, 4
// triangles). Joint 0 at the origin, joint 1 its child at (0,1,0); inverse bind matrices
// identity and translate(0,-1,0). Row y = 0 follows joint 0, y = 1 both by halves, y = 2 joint 1.
// Joint 1 turns about z from 0 to 90 degrees over t = 0..1. The mesh node's own translation
// (100,0,0) must be ignored (glTF sec. 3.7.3).
GltfFile skinned_strip() {
  GltfFile file;
  const int positions =
      file.floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 2, 0, 1, 2, 0}, "VEC3", 3);
  const int joints =
      file.add_accessor(std::vector<std::uint8_t>{0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0,
                                                  0, 1, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0},
                        5121, "VEC4", 4);
  const int weights = file.floats(
      {1, 0, 0, 0, 1, 0, 0, 0, 0.5f, 0.5f, 0, 0, 0.5f, 0.5f, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, "VEC4",
      4);
  const int indices = file.add_accessor(
      std::vector<std::uint32_t>{0, 1, 3, 0, 3, 2, 2, 3, 5, 2, 5, 4}, 5125, "SCALAR", 1);
  const int ibm = file.floats({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0,  0, 1,  //
                               1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1, 0, 1},
                              "MAT4", 16);
  const int mesh = file.add_mesh(
      {{"primitives",
        {{{"attributes", {{"POSITION", positions}, {"JOINTS_0", joints}, {"WEIGHTS_0", weights}}},
          {"indices", indices}}}}});
  const int bone1 = file.add_node({{"translation", {0, 1, 0}}}, false);
  const int bone0 = file.add_node({{"children", {bone1}}}, true);
  file.json["skins"] = {{{"joints", {bone0, bone1}}, {"inverseBindMatrices", ibm}}};
  file.add_node({{"mesh", mesh}, {"skin", 0}, {"translation", {100, 0, 0}}}, true);
  const float s = std::sin(std::numbers::pi_v<float> / 4),
              c = std::cos(std::numbers::pi_v<float> / 4);
  file.animate(0, bone1, "rotation", {0, 1}, {0, 0, 0, 1, 0, 0, s, c}, 4, "LINEAR", "bend");
  return file;
}

TEST(Gltf, SkinnedStripBendsAtItsSecondJoint) {
  const GltfAnimation loaded = parse_ok(skinned_strip().glb());
  const Animation& a = loaded.animation;
  ASSERT_EQ(a.keyframe_count(), 2u);
  ASSERT_EQ(a.triangle_count(), 4u);
  ASSERT_EQ(loaded.clips, (std::vector<std::string>{"bend"}));
  // Bind pose: the vertices as given, the node's (100,0,0) ignored.
  const Vec3 bind[] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 2, 0}, {1, 2, 0}};
  for (std::size_t v = 0; v < 6; ++v) expect_near(a.keyframe(0)[v], bind[v], "bind pose");
  // Turned 90 degrees about (0,1,0): joint 1 maps (x,y) to (1 - y, 1 + x) ... i.e. p - (0,1)
  // turned a quarter and put back. Row y = 1 is the mean of joint 0's (x,1) and joint 1's
  // (0, 1 + x); row y = 2 is joint 1's (-1, 1 + x).
  expect_near(a.keyframe(1)[0], {0, 0, 0}, "v0");
  expect_near(a.keyframe(1)[1], {1, 0, 0}, "v1");
  expect_near(a.keyframe(1)[2], {0, 1, 0}, "v2");
  expect_near(a.keyframe(1)[3], {0.5f, 1.5f, 0}, "v3");
  expect_near(a.keyframe(1)[4], {-1, 1, 0}, "v4");
  expect_near(a.keyframe(1)[5], {-1, 2, 0}, "v5");
}

// gltf_fuzzer: a skin matrix that scaled the strip to 1e-40 thick gave the BIH grid infinitely
// many cells per unit. Subnormal posed coordinates are read as zeros, as RAYS reads them.
TEST(Gltf, SubnormalPositionsAreReadAsZeros) {
  GltfFile file;
  const int positions = file.floats({0, 0, 1, 1, 0, 1, 0, 1, 2}, "VEC3", 3);
  const int mesh = file.add_mesh({{"primitives", {{{"attributes", {{"POSITION", positions}}}}}}});
  file.add_node({{"mesh", mesh}, {"scale", {1, 1, 1e-40}}}, true);
  const Animation a = parse_ok(file.gltf()).animation;
  for (std::size_t v = 0; v < 3; ++v) {
    EXPECT_EQ(a.keyframe(0)[v].z, 0.0f) << v;
    EXPECT_FALSE(std::signbit(a.keyframe(0)[v].z)) << v;
  }
  EXPECT_EQ(a.keyframe(0)[2].y, 1.0f);
}

TEST(Gltf, ClipByNameOrIndex) {
  GltfFile file = node_animated_triangle();
  file.json["animations"][0]["name"] = "walk";
  file.animate(1, 0, "translation", {0, 3}, {0, 0, 0, 0, 0, 3}, 3, "LINEAR", "run");
  const std::string text = file.gltf();
  LoadOptions options;
  EXPECT_EQ(parse_ok(text, options).animation.keyframe_count(), 3u);
  options.clip = "run";
  GltfAnimation run = parse_ok(text, options);
  EXPECT_EQ(run.clip, 1);
  EXPECT_EQ(run.clips, (std::vector<std::string>{"walk", "run"}));
  ASSERT_EQ(run.animation.keyframe_count(), 2u);
  expect_near(run.animation.keyframe(1)[0], {0, 0, 3}, "run moves node 0's child to z = 3");
  options.clip = "1";
  EXPECT_EQ(parse_ok(text, options).clip, 1);
  options.clip = "2";
  EXPECT_NE(
      parse_error(text, options).find("--clip 2: no such animation (the file has 0 walk, 1 run)"),
      std::string::npos);
  options.clip = "jump";
  EXPECT_NE(parse_error(text, options).find("no such animation"), std::string::npos);
}

TEST(Gltf, LoadAnimationReadsExternalBuffersAndGlb) {
  TempDir dir;
  const GltfFile file = morphing_quad();
  dir.write("quad.bin", file.bin);
  const std::string gltf = dir.write("quad.gltf", file.gltf("quad.bin")).string();
  auto loaded = load_animation(gltf);
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(loaded->label, "quad");
  EXPECT_EQ(loaded->animation.keyframe_count(), 3u);
  const std::string glb = dir.write("quad.glb", file.glb()).string();
  ASSERT_TRUE(load_animation(glb));

  const std::string missing = dir.write("lost.gltf", file.gltf("lost.bin")).string();
  auto error = load_animation(missing);
  ASSERT_FALSE(error);
  EXPECT_EQ(error.error().message.rfind(missing + ": ", 0), 0u) << error.error().message;
}

// Two animated samples of Debian's assimp-testmodels (scripts/setup.sh installs it): the glTF
// tutorial's simple skin and Khronos' morphing cube load with the triangle and key-time counts
// their JSON gives (one mesh node, one sampler input each), and they move.
TEST(GltfSamples, AssimpTestModelsAnimate) {
  const std::string root = "/usr/share/assimp/models/glTF2/";
  for (const std::string name :
       {"simple_skin/simple_skin.gltf",
        "glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf"}) {
    const std::string text = test::read_text(root + name);
    ASSERT_FALSE(text.empty()) << root + name << " is missing: run scripts/setup.sh";
    const nlohmann::json json = nlohmann::json::parse(text);
    const auto& accessors = json["accessors"];
    const std::size_t indices =
        accessors[json["meshes"][0]["primitives"][0]["indices"].get<std::size_t>()]["count"];
    const std::size_t keys =
        accessors[json["animations"][0]["samplers"][0]["input"].get<std::size_t>()]["count"];
    auto loaded = load_animation(root + name);
    ASSERT_TRUE(loaded) << loaded.error().message;
    EXPECT_EQ(loaded->animation.triangle_count(), indices / 3) << name;
    EXPECT_EQ(loaded->animation.keyframe_count(), keys) << name;
    EXPECT_GT(loaded->animation.motion_stats().max_step, 0.01) << name;
  }
}

// ---------------------------------------------------------------------------------------------
// Bad input: each is an error naming the file and what is wrong.

void expect_error(const std::string& bytes, const std::string& part,
                  const LoadOptions& options = {}) {
  const std::string message = parse_error(bytes, options);
  EXPECT_EQ(message.rfind("test.gltf: ", 0), 0u) << message;
  EXPECT_NE(message.find(part), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

TEST(GltfErrors, GarbageAndTruncatedGlb) {
  expect_error("", "");
  expect_error("not json at all", "");
  expect_error("{\"asset\": {\"version\": \"2.0\"}", "");
  const std::string glb = skinned_strip().glb();
  // Cut anywhere, the header's length no longer matches.
  for (std::size_t cut :
       {std::size_t(4), std::size_t(12), std::size_t(19), std::size_t(40), glb.size() - 1})
    expect_error(glb.substr(0, cut), "byte");
  std::string bad_version = glb;
  bad_version[4] = 1;
  expect_error(bad_version, "byte 4: GLB version 1");
  std::string long_json = glb;
  const std::uint32_t huge = 0xFFFFFFF0u;
  std::memcpy(long_json.data() + 12, &huge, 4);
  expect_error(long_json, "byte 12: JSON chunk of 4294967280 bytes");
  std::string deep = "{\"asset\": {\"version\": \"2.0\"}, \"extras\": ";
  deep += std::string(100000, '[');
  expect_error(deep, "nested deeper than 64 levels");
}

TEST(GltfErrors, IndicesOutOfRangeAndAccessorsPastTheirBuffer) {
  GltfFile file = morphing_quad();
  file.bin[file.json["bufferViews"][3]["byteOffset"].get<std::size_t>() + 4] = 9;  // index 2 -> 9
  expect_error(
      file.gltf(),
      "meshes[0].primitives[0].indices (accessor 3): index 2 is 9, out of range (4 vertices)");

  GltfFile past = morphing_quad();
  past.json["accessors"][0]["count"] = 5;
  expect_error(past.gltf(), "accessor 0): 5 elements of 12 bytes");
  GltfFile huge = morphing_quad();
  huge.json["accessors"][0]["count"] = 4000000000u;
  expect_error(huge.gltf(), "accessor 0): 4000000000 elements");
  GltfFile view = morphing_quad();
  view.json["bufferViews"][0]["byteLength"] = 1 << 30;
  expect_error(view.gltf(), "buffer view 0: bytes 0 + 1073741824 run past the end of buffer 0");
}

TEST(GltfErrors, NonFiniteValues) {
  GltfFile file = node_animated_triangle();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(file.bin.data() + 4, &nan, 4);  // the triangle's first vertex, y
  expect_error(file.gltf(), "attributes.POSITION (accessor 0): element 0 is not finite");

  GltfFile times = node_animated_triangle();
  const float inf = std::numeric_limits<float>::infinity();
  const std::size_t input = times.json["bufferViews"][1]["byteOffset"].get<std::size_t>();
  std::memcpy(times.bin.data() + input + 4, &inf, 4);
  expect_error(times.gltf(), "input (accessor 1): element 1 is not finite");
}

TEST(GltfErrors, KeyTimesOutOfOrderAndOutputCounts) {
  GltfFile file;
  const int mesh = add_triangle_mesh(file);
  const int node = file.add_node({{"mesh", mesh}}, true);
  file.animate(0, node, "translation", {0, 2, 1}, {0, 0, 0, 1, 0, 0, 2, 0, 0}, 3);
  expect_error(file.gltf(), "key time 2 is before the one ahead of it");

  GltfFile counts;
  const int mesh2 = add_triangle_mesh(counts);
  const int node2 = counts.add_node({{"mesh", mesh2}}, true);
  counts.animate(0, node2, "translation", {0, 1, 2}, {0, 0, 0, 1, 0, 0}, 3);
  expect_error(counts.gltf(), "2 elements for 3 key times");
}

TEST(GltfErrors, BrokenHierarchies) {
  GltfFile cycle = node_animated_triangle();
  cycle.json["nodes"][0]["children"] = {1};  // child and root point at each other
  expect_error(cycle.gltf(), "its ancestors form a cycle");
  GltfFile two_parents = node_animated_triangle();
  two_parents.json["nodes"][2]["children"] = {0};
  expect_error(two_parents.gltf(), "nodes[2]: child 0 already has parent 1");
  GltfFile missing = node_animated_triangle();
  missing.json["nodes"][1]["children"] = {7};
  expect_error(missing.gltf(), "child 7 does not exist (3 nodes)");
  GltfFile joint = skinned_strip();
  joint.json["skins"][0]["joints"] = {1};  // one joint, the strip refers to two
  expect_error(joint.gltf(), "refers to joint 1 of skin 0, which has 1");
}

TEST(GltfErrors, NoTrianglesAndNoChannels) {
  GltfFile points = morphing_quad();
  points.json["meshes"][0]["primitives"][0]["mode"] = 0;
  expect_error(points.gltf(), "the scene has no triangles");
  expect_error("{\"asset\": {\"version\": \"2.0\"}}", "the scene has no triangles");
  GltfFile channels = node_animated_triangle();
  channels.json["animations"][0]["channels"] = nlohmann::json::array();
  expect_error(channels.gltf(), "animations[0]: no channels that animate a node");
  GltfFile sparse = morphing_quad();
  sparse.json["accessors"][0]["sparse"] = {
      {"count", 1},
      {"indices", {{"bufferView", 3}, {"componentType", 5123}}},
      {"values", {{"bufferView", 1}}}};
  expect_error(sparse.gltf(), "sparse accessors are not supported");
}

TEST(GltfErrors, MemoryLimitIsCheckedBeforeAllocating) {
  LoadOptions options;
  options.keyframes = std::size_t(1) << 24;  // 16M keyframes of 6 vertices: 2.4 GB
  options.max_bytes = std::uint64_t(1) << 30;
  expect_error(node_animated_triangle().gltf(), "16777216 keyframes of 6 vertices would need",
               options);
  options.keyframes = 0;
  options.max_bytes = 64;
  expect_error(node_animated_triangle().gltf(), "more than the limit of 64", options);
}

// ---------------------------------------------------------------------------------------------
// The command line: every command takes --clip and --keyframes; errors are one line, exit 2.

TEST(GltfCli, InfoListsClipsAndFlagsReachTheLoader) {
  TempDir dir;
  GltfFile file = node_animated_triangle();
  file.json["animations"][0]["name"] = "walk";
  file.animate(1, 0, "translation", {0, 3}, {0, 0, 0, 0, 0, 3}, 3, "LINEAR", "run");
  const std::string path = dir.write("walker.gltf", file.gltf()).string();

  const test::CliRun info = test::run_cli(dir, {"info", path});
  EXPECT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("clips      2: 0 walk (played), 1 run"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("keyframes  3 "), std::string::npos) << info.out;
  const test::CliRun run = test::run_cli(dir, {"info", path, "--clip", "run", "--keyframes", "7"});
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("0 walk, 1 run (played)"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("keyframes  7 "), std::string::npos) << run.out;

  const std::string out = (dir.path() / "frames").string();
  const test::CliRun exported = test::run_cli(dir, {"export", path, out, "--keyframes", "4"});
  EXPECT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "frames" / "frame_0003.obj"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "frames" / "frame_0004.obj"));

  const std::string image = (dir.path() / "run.png").string();
  const test::CliRun render = test::run_cli(
      dir, {"render", path, "--clip", "1", "--time", "1", "--size", "16x16", "--out", image});
  EXPECT_EQ(render.exit_code, 0) << render.err;
  EXPECT_TRUE(std::filesystem::exists(image));

  test::expect_user_error(test::run_cli(dir, {"info", path, "--clip", "jump"}),
                          path + ": --clip jump: no such animation");
  test::expect_user_error(test::run_cli(dir, {"render", path, "--keyframes", "0"}), "--keyframes");
}

TEST(GltfCli, BrokenFilesAreOneLineErrors) {
  TempDir dir;
  const std::string glb = skinned_strip().glb();
  const std::string cut = dir.write("cut.glb", glb.substr(0, glb.size() / 2)).string();
  test::expect_user_error(test::run_cli(dir, {"info", cut}), cut + ": byte 8: the header gives");
  const std::string garbage = dir.write("garbage.gltf", "{\"asset\": [1, 2,").string();
  test::expect_user_error(test::run_cli(dir, {"render", garbage, "--out", "x.png"}),
                          garbage + ": ");
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "x.png"));
  test::expect_user_error(test::run_cli(dir, {"info", (dir.path() / "none.glb").string()}),
                          "none.glb: cannot open file");
}

}  // namespace
}  // namespace bihrt
