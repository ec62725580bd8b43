#include "bihrt/render/renderer.hpp"

#include <gtest/gtest.h>
#include <stb/stb_image.h>

#include <atomic>
#include <bit>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "bihrt/brute_force.hpp"
#include "bihrt/render/camera.hpp"
#include "bihrt/render/png.hpp"
#include "bihrt/render/shading.hpp"
#include "bihrt/simd/isa.hpp"
#include "bihrt/strategies.hpp"
#include "temp_dir.hpp"
#include "test_scenes.hpp"

namespace bihrt {
namespace {

Animation make_quads(const std::vector<std::array<Vec3, 4>>& quads) {
  std::vector<Face> faces;
  std::vector<Vec3> vertices;
  for (const auto& quad : quads) {
    const auto first = static_cast<std::uint32_t>(vertices.size());
    vertices.insert(vertices.end(), quad.begin(), quad.end());
    faces.push_back({first, first + 1, first + 2});
    faces.push_back({first, first + 2, first + 3});
  }
  auto animation = Animation::create(std::move(faces), {std::move(vertices)});
  EXPECT_TRUE(animation) << animation.error().message;
  return std::move(animation).value();
}

/// The square [-s, s]^2 in the plane z = -d, facing +z.
Animation make_facing_quad(float s, float d) {
  return make_quads({{Vec3{-s, -s, -d}, Vec3{s, -s, -d}, Vec3{s, s, -d}, Vec3{-s, s, -d}}});
}

Renderer must_create(const Animation& animation, const CameraSpec& camera,
                     const RenderOptions& options) {
  auto renderer = Renderer::create(animation, camera, options);
  EXPECT_TRUE(renderer) << renderer.error().message;
  return std::move(renderer).value();
}

RenderOptions sized(int width, int height) {
  RenderOptions options;
  options.width = width;
  options.height = height;
  return options;
}

float tan_half_fov(float fov_degrees) {
  return std::tan(0.5f * fov_degrees * std::numbers::pi_v<float> / 180.0f);
}

struct QuadCase {
  int width, height;
  float fov, half_size, distance;
};

class RenderQuad : public ::testing::TestWithParam<QuadCase> {};

TEST_P(RenderQuad, CoversThePixelRectangleThatFovAndDistanceGive) {
  const QuadCase c = GetParam();
  const Animation quad = make_facing_quad(c.half_size, c.distance);
  CameraSpec camera{{0, 0, 0}, {0, 0, -1}, {0, 1, 0}, c.fov};
  Renderer renderer = must_create(quad, camera, sized(c.width, c.height));
  BruteForceStrategy brute(quad);
  brute.prepare(0.0f);
  const FrameStats stats = renderer.render(brute, 0.0f);

  // On paper: the image plane at distance d is 2 d tan(fov/2) tall and aspect times as wide, so
  // the quad spans half_size / (d tan(fov/2) aspect) of the half-width around the centre.
  const float aspect = float(c.width) / float(c.height);
  const float half_x =
      0.5f * float(c.width) * c.half_size / (c.distance * tan_half_fov(c.fov) * aspect);
  const float half_y = 0.5f * float(c.height) * c.half_size / (c.distance * tan_half_fov(c.fov));
  const float x_lo = 0.5f * float(c.width) - half_x, x_hi = 0.5f * float(c.width) + half_x;
  const float y_lo = 0.5f * float(c.height) - half_y, y_hi = 0.5f * float(c.height) + half_y;
  int mismatches = 0, hits = 0;
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) {
      const float cx = float(x) + 0.5f, cy = float(y) + 0.5f;
      const bool near_edge = std::abs(cx - x_lo) < 1 || std::abs(cx - x_hi) < 1 ||
                             std::abs(cy - y_lo) < 1 || std::abs(cy - y_hi) < 1;
      const bool inside = cx > x_lo && cx < x_hi && cy > y_lo && cy < y_hi;
      const bool hit = renderer.prim_ids()[std::size_t(y * c.width + x)] != kNoPrim;
      hits += hit;
      if (!near_edge && inside != hit) ++mismatches;
    }
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(stats.primary_hits, std::uint64_t(hits));
  EXPECT_EQ(stats.rays, std::uint64_t(c.width * c.height));
  EXPECT_GT(hits, 0);
}

INSTANTIATE_TEST_SUITE_P(Cases, RenderQuad,
                         ::testing::Values(QuadCase{64, 64, 90.0f, 0.5f, 1.0f},
                                           QuadCase{96, 40, 35.0f, 0.7f, 3.0f},
                                           QuadCase{37, 71, 60.0f, 1.0f, 4.0f}),
                         [](const ::testing::TestParamInfo<QuadCase>& param_info) {
                           return std::to_string(param_info.param.width) + "x" +
                                  std::to_string(param_info.param.height) + "_fov" +
                                  std::to_string(int(param_info.param.fov));
                         });

TEST(Camera, SixteenRaysAtOnceAreEachPixelsRayBitForBit) {
  // Sizes that are not multiples of 4 and blocks that reach past the image's edge, from views
  // whose directions cross the axes' signs inside the block.
  const CameraSpec views[] = {CameraSpec{},
                              {{3.0f, -2.0f, 0.5f}, {-1.0f, 4.0f, 2.0f}, {0.0f, 0.0f, 1.0f}, 75.0f},
                              {{0.1f, 0.2f, 0.3f}, {0.1f, 0.2f, -9.0f}, {0.3f, 1.0f, 0.0f}, 2.0f}};
  const auto bits = [](float f) { return std::bit_cast<std::uint32_t>(f); };
  for (const CameraSpec& view : views) {
    for (const auto& [width, height] : {std::pair{37, 23}, std::pair{4, 4}, std::pair{800, 600}}) {
      auto camera = PinholeCamera::create(view, width, height);
      ASSERT_TRUE(camera) << camera.error().message;
      for (int y0 = 0; y0 < height; y0 += std::max(4, height / 5)) {
        for (int x0 = 0; x0 < width; x0 += std::max(4, width / 7)) {
          Ray block[16];
          camera->primary_rays_4x4(x0, y0, 0.75f, block);
          for (int i = 0; i < 16; ++i) {
            const Ray one = camera->primary_ray(x0 + i % 4, y0 + i / 4, 0.75f);
            const Ray& many = block[i];
            SCOPED_TRACE(::testing::Message() << width << "x" << height << " pixel " << x0 + i % 4
                                              << ", " << y0 + i / 4);
            for (int a = 0; a < 3; ++a) {
              EXPECT_EQ(bits(many.origin[a]), bits(one.origin[a]));
              EXPECT_EQ(bits(many.direction[a]), bits(one.direction[a]));
            }
            EXPECT_EQ(bits(many.tmin), bits(one.tmin));
            EXPECT_EQ(bits(many.tmax), bits(one.tmax));
            EXPECT_EQ(bits(many.time), bits(one.time));
          }
        }
      }
    }
  }
}

TEST(Shading, CosineAndSineOfTurnsAreWithinTwoUnitsInTheLastPlace) {
  // Every 2^-16 of a turn, and the floats next to each eighth of a turn, where the nearest
  // quarter and the sign choices change.
  std::vector<float> turns;
  for (int k = 0; k < 65536; ++k) turns.push_back(static_cast<float>(k) / 65536.0f);
  for (int eighth = 0; eighth < 8; ++eighth) {
    const float at = static_cast<float>(eighth) / 8.0f;
    for (float u = at, step = 0; step < 4; ++step) turns.push_back(u = std::nextafter(u, 0.0f));
    for (float u = at, step = 0; step < 4; ++step) turns.push_back(u = std::nextafter(u, 1.0f));
  }
  turns.push_back(std::nextafter(1.0f, 0.0f));
  for (const float u : turns) {
    if (u < 0.0f || u >= 1.0f) continue;
    float cosine = 2.0f, sine = 2.0f;
    cos_sin_of_turns(u, cosine, sine);
    const double angle = 2.0 * std::numbers::pi * static_cast<double>(u);
    SCOPED_TRACE(::testing::Message() << "turns " << u);
    EXPECT_NEAR(cosine, std::cos(angle), 0x1p-23);
    EXPECT_NEAR(sine, std::sin(angle), 0x1p-23);
  }
  float cosine = 0.0f, sine = 1.0f;
  cos_sin_of_turns(0.0f, cosine, sine);
  EXPECT_EQ(cosine, 1.0f);
  EXPECT_EQ(sine, 0.0f);
}

TEST(Shading, OcclusionDirectionsAreCosineWeightedAndAboveTheTriangle) {
  // Normals along and against each axis, and between them; over many samples a
  // cosine-weighted direction has a mean cosine of 2/3 to the normal and no mean sideways.
  const Vec3 normals[] = {{0, 0, 1},
                          {0, 0, -1},
                          {1, 0, 0},
                          {0, -1, 0},
                          {0.6f, 0, 0.8f},
                          {-0.48f, 0.6f, -0.64f},
                          {0.36f, -0.48f, 0.8f}};
  constexpr std::uint32_t kSamples = 20000;
  for (const Vec3& normal : normals) {
    SCOPED_TRACE(::testing::Message()
                 << "normal " << normal.x << " " << normal.y << " " << normal.z);
    // Any unit vector across the normal.
    const Vec3 other = std::abs(normal.x) < 0.9f ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    const Vec3 across = normalize(cross(normal, other));
    const Vec3 across_too = cross(normal, across);
    double along_sum = 0, across_sum = 0, across_too_sum = 0;
    for (std::uint32_t sample = 0; sample < kSamples; ++sample) {
      const Vec3 d = occlusion_direction(normal, normal, sample * 7919u, sample);
      ASSERT_NEAR(length(d), 1.0f, 1e-5f);
      ASSERT_GE(dot(d, normal), 0.0f);
      along_sum += dot(d, normal);
      across_sum += dot(d, across);
      across_too_sum += dot(d, across_too);
    }
    EXPECT_NEAR(along_sum / kSamples, 2.0 / 3.0, 0.01);
    EXPECT_NEAR(across_sum / kSamples, 0.0, 0.01);
    EXPECT_NEAR(across_too_sum / kSamples, 0.0, 0.01);
  }
  // A smooth normal tilted from the triangle's: no direction goes below the triangle.
  const Vec3 geometric{0, 0, 1}, smooth = normalize(Vec3{0.8f, 0, 0.6f});
  for (std::uint32_t sample = 0; sample < kSamples; ++sample)
    ASSERT_GE(dot(occlusion_direction(smooth, geometric, sample, 3), geometric), 0.0f);
}

TEST(Render, EveryInstructionSetPathRendersTheScalarPathsImage) {
  // The renderer's pixel loops (rays, surface points, colours, checksum) have a copy per
  // instruction set: each must give the scalar copy's bytes, with shadows and occlusion on,
  // under motion blur, and with tiles that are not whole blocks.
  const Animation sphere = test::make_sphere(9, 13, 1.0f, 3);
  const CameraSpec camera = frame_bounds(sphere.union_bounds(), 45.0f / 31.0f);
  const auto render_on = [&](Isa isa, const RenderOptions& options, std::string_view name) {
    const ScopedIsa path(isa);
    auto strategy = make_strategy(name, sphere);
    EXPECT_TRUE(strategy);
    Renderer renderer = must_create(sphere, camera, options);
    const FrameStats stats = renderer.render(**strategy, 1.3f);
    return std::pair{
        std::vector<Rgb8>(renderer.image().pixels().begin(), renderer.image().pixels().end()),
        stats.checksum};
  };
  RenderOptions lit = sized(45, 31);
  lit.shadows = true;
  lit.ao_samples = 3;
  RenderOptions blur = lit;
  blur.shutter = 0.6f;
  blur.samples = 3;
  blur.tile_width = 7;
  blur.tile_height = 5;
  for (const auto& [options, name] : {std::pair{lit, "eager"}, std::pair{blur, "precomputed"}}) {
    const auto scalar = render_on(Isa::kScalar, options, name);
    for (const Isa isa : supported_isas()) {
      SCOPED_TRACE(std::string(isa_name(isa)) + " " + name);
      const auto wide = render_on(isa, options, name);
      EXPECT_EQ(wide.second, scalar.second);
      EXPECT_TRUE(wide.first == scalar.first);
    }
  }
}

TEST(Render, QuadAtNinetyDegreesCoversExactlyTheMiddleHalf) {
  // fov 90: tan = 1, so the quad [-0.5, 0.5]^2 at distance 1 covers the middle half of each
  // axis, pixels 16..47 of 64, whose centres are all half a pixel away from its edges.
  const Animation quad = make_facing_quad(0.5f, 1.0f);
  Renderer renderer = must_create(quad, {{0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 90.0f}, sized(64, 64));
  BruteForceStrategy brute(quad);
  brute.prepare(0.0f);
  EXPECT_EQ(renderer.render(brute, 0.0f).primary_hits, 32u * 32u);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const bool inside = x >= 16 && x < 48 && y >= 16 && y < 48;
      ASSERT_EQ(renderer.prim_ids()[std::size_t(y * 64 + x)] != kNoPrim, inside) << x << "," << y;
    }
}

TEST(Render, ClosedMeshSeenFromInsideHitsEveryPixel) {
  const Animation sphere = test::make_sphere(16, 24);
  Renderer renderer = must_create(
      sphere, {{0.1f, 0.05f, -0.02f}, {1.0f, 0.3f, 0.2f}, {0, 1, 0}, 100.0f}, sized(48, 32));
  BruteForceStrategy brute(sphere);
  brute.prepare(0.0f);
  const FrameStats stats = renderer.render(brute, 0.0f);
  EXPECT_EQ(stats.primary_hits, 48u * 32u);
  for (std::uint32_t prim : renderer.prim_ids()) ASSERT_NE(prim, kNoPrim);
}

TEST(Render, MissesShowTheBackgroundGradientExactly) {
  const Animation cube = test::make_cube();
  // Looking away from the cube.
  Renderer renderer =
      must_create(cube, {{0.5f, 0.5f, 3.0f}, {0.5f, 0.5f, 10.0f}, {0, 1, 0}, 50.0f}, sized(20, 37));
  BruteForceStrategy brute(cube);
  brute.prepare(0.0f);
  const FrameStats stats = renderer.render(brute, 0.0f);
  EXPECT_EQ(stats.primary_hits, 0u);
  const auto channel = [](std::uint8_t top, std::uint8_t bottom, int y, int height) {
    const double f = (y + 0.5) / height;
    return static_cast<std::uint8_t>(std::llround(top + (bottom - top) * f));
  };
  const Image& image = renderer.image();
  for (int y = 0; y < image.height(); ++y) {
    const Rgb8 expected{channel(kBackgroundTop.r, kBackgroundBottom.r, y, image.height()),
                        channel(kBackgroundTop.g, kBackgroundBottom.g, y, image.height()),
                        channel(kBackgroundTop.b, kBackgroundBottom.b, y, image.height())};
    for (int x = 0; x < image.width(); ++x) ASSERT_EQ(image.at(x, y), expected) << x << "," << y;
  }
}

TEST(Render, ChecksumAndImageDoNotDependOnThreadsSchedulerOrTiles) {
  const Animation sphere = test::make_sphere(12, 16, 1.0f, 3);
  const CameraSpec camera = frame_bounds(sphere.union_bounds(), 1.5f);
  BruteForceStrategy brute(sphere);
  brute.prepare(0.7f);
  RenderOptions one = sized(60, 40);
  one.threads = 1;
  one.shadows = true;
  one.ao_samples = 2;
  RenderOptions other = one;
  other.threads = 3;
  other.scheduler = SchedulerKind::thread_pool;
  other.tile_width = 7;
  other.tile_height = 5;
  Renderer a = must_create(sphere, camera, one);
  Renderer b = must_create(sphere, camera, other);
  const FrameStats sa = a.render(brute, 0.7f);
  const FrameStats sb = b.render(brute, 0.7f);
  EXPECT_GT(sa.primary_hits, 0u);
  EXPECT_LT(sa.primary_hits, 60u * 40u);
  EXPECT_EQ(sa.checksum, sb.checksum);
  EXPECT_EQ(sa.rays, sb.rays);
  EXPECT_EQ(sa.primary_hits, sb.primary_hits);
  EXPECT_TRUE(std::ranges::equal(a.prim_ids(), b.prim_ids()));
  EXPECT_TRUE(std::ranges::equal(a.image().pixels(), b.image().pixels()));
  EXPECT_EQ(sa.checksum, prim_checksum(a.prim_ids()));
  // The same frame again, through the reused buffers.
  EXPECT_EQ(a.render(brute, 0.7f).checksum, sa.checksum);
}

// A mesh of many vertices a few pixels wide: the first frame blends every vertex's normal, the
// next ones only the hits' corners (Renderer::normals_per_hit), and the images must not tell.
TEST(Render, NormalsBlendedPerHitShadeAsNormalsBlendedPerVertex) {
  const Animation sphere = test::make_sphere(64, 128, 1.0f, 3);
  RenderOptions options = sized(40, 40);
  options.shadows = true;
  options.ao_samples = 2;
  auto eager = make_strategy("eager", sphere);
  ASSERT_TRUE(eager) << eager.error().message;
  Strategy& strategy = **eager;
  for (const float time : {0.7f, 1.3f}) {
    Renderer renderer = must_create(sphere, frame_bounds(sphere.union_bounds(), 1.5f), options);
    strategy.prepare(time);
    const FrameStats first = renderer.render(strategy, time);
    EXPECT_FALSE(renderer.normals_per_hit());
    ASSERT_LT(3 * first.primary_hits, sphere.vertex_count());
    const std::vector<Rgb8> image(renderer.image().pixels().begin(),
                                  renderer.image().pixels().end());
    const FrameStats again = renderer.render(strategy, time);
    EXPECT_TRUE(renderer.normals_per_hit());
    EXPECT_GT(again.primary_hits, 100u);
    EXPECT_EQ(again.checksum, first.checksum);
    EXPECT_TRUE(std::ranges::equal(renderer.image().pixels(), image)) << "at T = " << time;
  }
}

// A mesh with fewer vertices than hits blends them all, once.
TEST(Render, NormalsAreBlendedPerVertexWhereHitsOutnumberVertices) {
  const Animation sphere = test::make_sphere(6, 8, 1.0f, 2);
  Renderer renderer = must_create(sphere, frame_bounds(sphere.union_bounds(), 1.5f), sized(40, 40));
  BruteForceStrategy brute(sphere);
  brute.prepare(0.5f);
  renderer.render(brute, 0.5f);
  renderer.render(brute, 0.5f);
  EXPECT_FALSE(renderer.normals_per_hit());
}

// What `bihrt render` under mpirun relies on: every process renders one part of the tiles and
// the parts' images, OR'ed byte by byte, are the whole frame's.
TEST(Render, TileSharesOrTogetherIntoTheWholeFrame) {
  const Animation cube = test::make_cube(3, {0.5f, 0.0f, 0.0f});
  const CameraSpec camera = frame_bounds(cube.union_bounds(), 1.5f);
  const float time = 0.8f;
  BruteForceStrategy brute(cube);
  brute.prepare(time);
  for (const float shutter : {0.0f, 0.6f}) {
    // 4 x 3 tiles of 16x16, the last column and row cut short.
    RenderOptions options = sized(60, 40);
    options.shadows = true;
    options.ao_samples = 2;
    options.shutter = shutter;
    options.samples = 3;
    Renderer renderer = must_create(cube, camera, options);
    const FrameStats whole = renderer.render(brute, time);
    const Image whole_image = renderer.image();
    const std::vector<std::uint32_t> whole_prims(renderer.prim_ids().begin(),
                                                 renderer.prim_ids().end());
    ASSERT_GT(whole.primary_hits, 0u);
    // 13 parts of 12 tiles: the last part renders none.
    for (const int count : {1, 2, 5, 13}) {
      SCOPED_TRACE("shutter " + std::to_string(shutter) + ", " + std::to_string(count) + " parts");
      std::vector<Rgb8> merged(whole_image.pixels().size());
      std::vector<std::uint32_t> merged_prims(whole_prims.size(), kNoPrim);
      FrameStats sum;
      // One renderer for every part, after the whole frame: a part blanks what it does not draw.
      for (int index = 0; index < count; ++index) {
        const FrameStats part = renderer.render(brute, time, TileShare{index, count});
        sum.rays += part.rays;
        sum.primary_hits += part.primary_hits;
        sum.checksum += part.checksum;
        for (std::size_t i = 0; i < merged.size(); ++i) {
          const Rgb8 pixel = renderer.image().pixels()[i];
          merged[i] = {std::uint8_t(merged[i].r | pixel.r), std::uint8_t(merged[i].g | pixel.g),
                       std::uint8_t(merged[i].b | pixel.b)};
          if (renderer.prim_ids()[i] == kNoPrim) continue;
          ASSERT_EQ(merged_prims[i], kNoPrim) << "pixel " << i << " is in two parts";
          merged_prims[i] = renderer.prim_ids()[i];
        }
      }
      EXPECT_TRUE(std::ranges::equal(merged, whole_image.pixels()));
      EXPECT_EQ(merged_prims, whole_prims);
      EXPECT_EQ(sum.rays, whole.rays);
      EXPECT_EQ(sum.primary_hits, whole.primary_hits);
      EXPECT_EQ(sum.checksum, whole.checksum);
    }
  }
}

TEST(Render, ChecksumChangesWhenAPixelsTriangleChanges) {
  std::vector<std::uint32_t> prims(100);
  for (std::size_t i = 0; i < prims.size(); ++i) prims[i] = std::uint32_t(i % 7);
  prims[10] = kNoPrim;
  const std::uint64_t base = prim_checksum(prims);
  auto changed = prims;
  changed[42] += 1;
  EXPECT_NE(prim_checksum(changed), base);
  changed = prims;
  changed[10] = 3;  // a miss becomes a hit
  EXPECT_NE(prim_checksum(changed), base);
  changed = prims;
  std::swap(changed[1], changed[2]);  // the same triangles in other pixels
  EXPECT_NE(prim_checksum(changed), base);
}

TEST(Render, EveryRayCarriesTheFrameTimeAndTilesAreTracedAsBatches) {
  struct Spy final : Strategy {
    explicit Spy(const Animation& animation) : brute(animation) {}
    std::string_view name() const override { return "spy"; }
    void prepare(float time) override { brute.prepare(time); }
    Hit intersect(const Ray& ray) const override { return brute.intersect(ray); }
    bool occluded(const Ray& ray) const override { return brute.occluded(ray); }
    void intersect_batch(std::span<const Ray> rays, std::span<Hit> hits) const override {
      ++batches;
      for (const Ray& ray : rays) wrong_time += ray.time != expected_time;
      brute.intersect_batch(rays, hits);
    }
    void occluded_batch(std::span<const Ray> rays, std::span<std::uint8_t> out) const override {
      for (const Ray& ray : rays) wrong_time += ray.time != expected_time;
      secondary += rays.size();
      brute.occluded_batch(rays, out);
    }
    BruteForceStrategy brute;
    float expected_time = 0.0f;
    mutable std::atomic<int> batches{0}, wrong_time{0};
    mutable std::atomic<std::size_t> secondary{0};
  };
  const Animation cube = test::make_cube(3, {0.5f, 0.0f, 0.0f});
  Spy spy(cube);
  spy.expected_time = 1.25f;
  spy.prepare(1.25f);
  RenderOptions options = sized(40, 24);
  options.shadows = true;
  options.ao_samples = 3;
  Renderer renderer = must_create(cube, frame_bounds(cube.union_bounds(), 40.0f / 24.0f), options);
  const FrameStats stats = renderer.render(spy, 1.25f);
  EXPECT_EQ(spy.wrong_time.load(), 0);
  EXPECT_EQ(spy.batches.load(), 3 * 2);  // 16x16 tiles over 40x24 pixels
  EXPECT_EQ(stats.rays, 40u * 24u + spy.secondary.load());
  EXPECT_GT(spy.secondary.load(), 3 * stats.primary_hits);  // all AO rays and some shadow rays
}

TEST(Render, ShadowsAndOcclusionChangeNothingWhereNothingCastsThem) {
  // A lone quad facing the camera: a shadow or occlusion ray that hit its own surface (acne)
  // would darken pixels.
  const Animation quad = make_facing_quad(1.0f, 3.0f);
  const CameraSpec camera{{0.3f, 0.2f, 0.0f}, {0, 0, -3}, {0, 1, 0}, 45.0f};
  BruteForceStrategy brute(quad);
  brute.prepare(0.0f);
  Renderer plain = must_create(quad, camera, sized(32, 32));
  RenderOptions lit = sized(32, 32);
  lit.shadows = true;
  lit.ao_samples = 4;
  Renderer traced = must_create(quad, camera, lit);
  const FrameStats plain_stats = plain.render(brute, 0.0f);
  const FrameStats traced_stats = traced.render(brute, 0.0f);
  ASSERT_GT(plain_stats.primary_hits, 100u);
  EXPECT_TRUE(std::ranges::equal(plain.image().pixels(), traced.image().pixels()));
  EXPECT_EQ(traced_stats.rays, plain_stats.rays + 5 * plain_stats.primary_hits);
}

TEST(Render, ShadowOfABlockerFallsWhereTheGeometrySays) {
  // A floor y = 0 and a square blocker at height h above its centre.
  const float h = 0.4f, b = 0.3f;
  const Animation scene =
      make_quads({{Vec3{-2, 0, 2}, Vec3{2, 0, 2}, Vec3{2, 0, -2}, Vec3{-2, 0, -2}},
                  {Vec3{-b, h, b}, Vec3{b, h, b}, Vec3{b, h, -b}, Vec3{-b, h, -b}}});
  const CameraSpec camera{{-0.5f, 3.0f, 3.0f}, {0, 0, 0}, {0, 1, 0}, 50.0f};
  BruteForceStrategy brute(scene);
  brute.prepare(0.0f);
  RenderOptions options = sized(96, 96);
  Renderer plain = must_create(scene, camera, options);
  options.shadows = true;
  Renderer shadowed = must_create(scene, camera, options);
  plain.render(brute, 0.0f);
  shadowed.render(brute, 0.0f);

  const Vec3 light = shadowed.key_light();
  ASSERT_GT(light.y, h);
  int in_shadow = 0, lit = 0, wrong = 0;
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 96; ++x) {
      if (shadowed.prim_ids()[std::size_t(y * 96 + x)] > 1) continue;  // not the floor
      // On paper: where the pixel's ray meets the floor, and where the segment from there to the
      // light crosses the blocker's plane.
      const Ray ray = shadowed.camera().primary_ray(x, y, 0.0f);
      const Vec3 p = ray.origin + ray.direction * (-ray.origin.y / ray.direction.y);
      const Vec3 q = p + (light - p) * ((h - p.y) / (light.y - p.y));
      const float inside = std::min(b - std::abs(q.x), b - std::abs(q.z));
      if (std::abs(inside) < 0.01f) continue;  // on the shadow's edge
      const Rgb8 with = shadowed.image().at(x, y), without = plain.image().at(x, y);
      if (inside > 0) {
        ++in_shadow;
        wrong += !(with.r < without.r && with.g < without.g && with.b < without.b);
      } else {
        ++lit;
        wrong += !(with == without);
      }
    }
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(in_shadow, 30);
  EXPECT_GT(lit, 1000);
}

TEST(Render, AmbientOcclusionDarkensACreaseAndNothingFarFromIt) {
  // A floor y = 0 meeting a wall z = 0 along the x axis.
  const Animation scene =
      make_quads({{Vec3{-1, 0, 2}, Vec3{1, 0, 2}, Vec3{1, 0, 0}, Vec3{-1, 0, 0}},
                  {Vec3{-1, 0, 0}, Vec3{1, 0, 0}, Vec3{1, 2, 0}, Vec3{-1, 2, 0}}});
  const CameraSpec camera{{0.0f, 3.0f, 2.5f}, {0.0f, 0.3f, 0.6f}, {0, 1, 0}, 50.0f};
  BruteForceStrategy brute(scene);
  brute.prepare(0.0f);
  RenderOptions options = sized(64, 64);
  options.ao_distance = 0.1f;
  Renderer plain = must_create(scene, camera, options);
  options.ao_samples = 16;
  Renderer occluded = must_create(scene, camera, options);
  plain.render(brute, 0.0f);
  occluded.render(brute, 0.0f);

  const float reach = 0.1f * scene.union_bounds().diagonal();
  int far = 0, near = 0, far_wrong = 0, near_darker = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const std::uint32_t prim = occluded.prim_ids()[std::size_t(y * 64 + x)];
      if (prim > 1) continue;  // floor only
      const Ray ray = occluded.camera().primary_ray(x, y, 0.0f);
      const Vec3 p = ray.origin + ray.direction * (-ray.origin.y / ray.direction.y);
      const bool edge_of_floor = std::abs(p.x) > 1.0f - reach;  // the wall ends at x = +-1
      const Rgb8 with = occluded.image().at(x, y), without = plain.image().at(x, y);
      if (p.z > 1.05f * reach) {
        ++far;
        far_wrong += !(with == without);
      } else if (p.z < 0.25f * reach && !edge_of_floor) {
        ++near;
        near_darker += with.r < without.r;
      }
    }
  EXPECT_EQ(far_wrong, 0);
  ASSERT_GT(near, 10);
  EXPECT_GE(near_darker, near * 9 / 10);
}

TEST(Render, AutoFramingKeepsTheWholeAnimationInViewFromTheFrontAndAbove) {
  const Animation cube = test::make_cube(4, {1.0f, 0.5f, 0.0f});  // moves right and up
  const BBox bounds = cube.union_bounds();
  for (const float aspect : {0.5f, 1.0f, 2.0f}) {
    const CameraSpec camera = frame_bounds(bounds, aspect);
    EXPECT_GT(camera.eye.z, bounds.max.z);
    EXPECT_GT(camera.eye.y, bounds.center().y);
    const int height = 40, width = int(40 * aspect);
    Renderer renderer = must_create(cube, camera, sized(width, height));
    BruteForceStrategy brute(cube);
    for (const float time : {0.0f, 3.0f}) {
      brute.prepare(time);
      EXPECT_GT(renderer.render(brute, time).primary_hits, 0u);
      // Nothing touches the border: the bounding sphere fits inside the view.
      for (int x = 0; x < width; ++x)
        for (int y : {0, height - 1})
          EXPECT_EQ(renderer.prim_ids()[std::size_t(y * width + x)], kNoPrim);
      for (int y = 0; y < height; ++y)
        for (int x : {0, width - 1})
          EXPECT_EQ(renderer.prim_ids()[std::size_t(y * width + x)], kNoPrim);
    }
  }
  const CameraSpec near = frame_bounds(bounds, 1.0f, 1.0f);
  const CameraSpec far = frame_bounds(bounds, 1.0f, 4.0f);
  EXPECT_NEAR(length(far.eye - far.look_at), 4.0f * length(near.eye - near.look_at), 1e-4f);
}

TEST(Render, RejectsBadSettings) {
  const Animation cube = test::make_cube();
  const CameraSpec good = frame_bounds(cube.union_bounds(), 1.0f);
  EXPECT_FALSE(Renderer::create(cube, good, sized(0, 10)));
  RenderOptions tiles = sized(10, 10);
  tiles.tile_width = 0;
  EXPECT_FALSE(Renderer::create(cube, good, tiles));
  RenderOptions ao = sized(10, 10);
  ao.ao_samples = -1;
  EXPECT_FALSE(Renderer::create(cube, good, ao));
  CameraSpec parallel = good;
  parallel.up = parallel.look_at - parallel.eye;
  EXPECT_FALSE(Renderer::create(cube, parallel, sized(10, 10)));
  CameraSpec same = good;
  same.eye = same.look_at;
  EXPECT_FALSE(Renderer::create(cube, same, sized(10, 10)));
  CameraSpec wide = good;
  wide.fov_degrees = 180.0f;
  EXPECT_FALSE(Renderer::create(cube, wide, sized(10, 10)));
}

std::size_t entries(const std::filesystem::path& dir) {
  return std::size_t(std::distance(std::filesystem::directory_iterator(dir), {}));
}

TEST(RenderPng, ReadsBackTheSamePixels) {
  const test::TempDir dir;
  Image image(13, 7);
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 13; ++x)
      image.at(x, y) = {std::uint8_t(x * 19), std::uint8_t(y * 36), std::uint8_t((x * y) ^ 0xA5)};
  const auto path = dir.path() / "out.png";
  const auto written = write_png(image, path);
  ASSERT_TRUE(written) << written.error().message;
  EXPECT_EQ(entries(dir.path()), 1u);  // no temporary file left beside it
  int width = 0, height = 0, channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &width, &height, &channels, 3);
  ASSERT_NE(data, nullptr);
  EXPECT_EQ(width, 13);
  EXPECT_EQ(height, 7);
  EXPECT_EQ(channels, 3);
  int wrong = 0;
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 13; ++x) {
      const unsigned char* p = data + 3 * (y * 13 + x);
      wrong += !(Rgb8{p[0], p[1], p[2]} == image.at(x, y));
    }
  stbi_image_free(data);
  EXPECT_EQ(wrong, 0);
}

TEST(RenderPng, AFailedWriteLeavesNoFile) {
  const test::TempDir dir;
  const Image image(4, 4, {1, 2, 3});
  const auto missing = dir.path() / "no_such_dir" / "out.png";
  const auto result = write_png(image, missing);
  ASSERT_FALSE(result);
  EXPECT_NE(result.error().message.find(missing.string()), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(missing));
  // The target exists as a directory: the final rename fails after the bytes were written,
  // and the temporary file must be gone too.
  const auto blocked = dir.path() / "blocked.png";
  std::filesystem::create_directory(blocked);
  EXPECT_FALSE(write_png(image, blocked));
  EXPECT_EQ(entries(dir.path()), 1u);
  EXPECT_TRUE(std::filesystem::is_empty(blocked));
  EXPECT_FALSE(encode_png(Image{}));
}

}  // namespace
}  // namespace bihrt
