// Motion blur (RenderOptions::shutter, samples): what an open shutter must show, checked against
// answers worked out on paper and against brute force at each ray's own time.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "bihrt/brute_force.hpp"
#include "bihrt/render/camera.hpp"
#include "bihrt/render/renderer.hpp"
#include "bihrt/render/shading.hpp"
#include "bihrt/strategies.hpp"
#include "test_scenes.hpp"

namespace bihrt {
namespace {

constexpr float kPlaneZ = -2.0f;

/// A square of half-size `s` in the plane z = kPlaneZ, facing the camera at the origin, whose
/// centre moves by `step` along x from each keyframe to the next.
Animation make_sliding_square(float s, float step, std::size_t keyframes) {
  const std::vector<Face> faces = {{0, 1, 2}, {0, 2, 3}};
  std::vector<std::vector<Vec3>> positions;
  for (std::size_t k = 0; k < keyframes; ++k) {
    const float x = step * static_cast<float>(k);
    positions.push_back({Vec3{x - s, -s, kPlaneZ}, Vec3{x + s, -s, kPlaneZ},
                         Vec3{x + s, s, kPlaneZ}, Vec3{x - s, s, kPlaneZ}});
  }
  auto animation = Animation::create(faces, std::move(positions));
  EXPECT_TRUE(animation) << animation.error().message;
  return std::move(animation).value();
}

const CameraSpec kCamera{{0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 60.0f};

RenderOptions blurred(int width, int height, float shutter, int samples) {
  RenderOptions options;
  options.width = width;
  options.height = height;
  options.shutter = shutter;
  options.samples = samples;
  return options;
}

Image render(const Animation& animation, const Strategy& strategy, const RenderOptions& options,
             float time) {
  auto renderer = Renderer::create(animation, kCamera, options);
  EXPECT_TRUE(renderer) << renderer.error().message;
  renderer->render(strategy, time);
  return renderer->image();
}

std::unique_ptr<Strategy> prepared(std::string_view name, const Animation& animation, float time) {
  auto strategy = make_strategy(name, animation);
  EXPECT_TRUE(strategy) << strategy.error().message;
  (*strategy)->prepare(time);
  return std::move(strategy).value();
}

TEST(MotionBlur, ShutterZeroGivesExactlyTheImageOfTheFrameTime) {
  const Animation cube = test::make_cube(4, {0.4f, 0.1f, 0.0f});
  const CameraSpec camera = frame_bounds(cube.union_bounds(), 1.0f);
  const float time = 1.3f;
  RenderOptions plain;
  plain.width = plain.height = 48;
  plain.shadows = true;
  plain.ao_samples = 2;
  RenderOptions shut = plain;
  shut.samples = 8;  // ignored with a closed shutter
  const auto eager = prepared("eager", cube, time);
  const auto precomputed = prepared("precomputed", cube, time);
  auto expected = Renderer::create(cube, camera, plain);
  auto actual = Renderer::create(cube, camera, shut);
  ASSERT_TRUE(expected && actual);
  const FrameStats a = expected->render(*eager, time);
  const FrameStats b = actual->render(*precomputed, time);
  EXPECT_EQ(a.checksum, b.checksum);
  EXPECT_EQ(a.rays, b.rays);
  ASSERT_EQ(expected->image().pixels().size(), actual->image().pixels().size());
  EXPECT_TRUE(std::equal(expected->image().pixels().begin(), expected->image().pixels().end(),
                         actual->image().pixels().begin()));
}

TEST(MotionBlur, AMovingEdgeBlursToARampAsWideAsItsPathWhileTheShutterIsOpen) {
  // The square moves by 1 per keyframe; at T = 0.5 a shutter of 0.5 sees it from x offset 0.25
  // to 0.75. A pixel whose ray meets the plane at x is covered at time tau when
  // x - 0.5 <= tau <= x + 0.5 (half-size 0.5), so its share of the shutter is known on paper.
  const Animation square = make_sliding_square(0.5f, 1.0f, 2);
  const int width = 96, height = 64, samples = 64;
  const float time = 0.5f, shutter = 0.5f;
  const auto strategy = prepared("precomputed", square, time);
  const Image image = render(square, *strategy, blurred(width, height, shutter, samples), time);
  // The unblurred colours of the square's surface (a still square covering the whole view, in
  // the same plane: the same point, normal and lights) and of the background, per pixel.
  const Animation wall = make_sliding_square(100.0f, 0.0f, 1);
  BruteForceStrategy still(wall);
  still.prepare(0.0f);
  RenderOptions plain;
  plain.width = width;
  plain.height = height;
  const Image surface = render(wall, still, plain, 0.0f);

  const auto camera = PinholeCamera::create(kCamera, width, height);
  ASSERT_TRUE(camera);
  const int y = height / 2;
  const float t0 = time - 0.5f * shutter, t1 = time + 0.5f * shutter;
  int ramp_expected = 0, ramp_measured = 0;
  for (int x = 0; x < width; ++x) {
    const Ray ray = camera->primary_ray(x, y, time);
    const float at = ray.origin.x + ray.direction.x * (kPlaneZ - ray.origin.z) / ray.direction.z;
    const float open = std::clamp(std::min(at + 0.5f, t1) - std::max(at - 0.5f, t0), 0.0f, t1 - t0);
    const float expected = open / (t1 - t0);
    // The measured share: where the pixel's linear colour lies between background and surface,
    // on the channel that tells them apart best.
    const Vec3 background = to_linear(background_colour(y, height));
    const Vec3 lit = to_linear(surface.at(x, y));
    const Vec3 seen = to_linear(image.at(x, y));
    int channel = 0;
    for (int c = 1; c < 3; ++c)
      if (std::abs(lit[c] - background[c]) > std::abs(lit[channel] - background[channel]))
        channel = c;
    const float measured =
        (seen[channel] - background[channel]) / (lit[channel] - background[channel]);
    // 64 stratified samples and 8-bit colours: a few hundredths.
    EXPECT_NEAR(measured, expected, 0.05f) << "pixel " << x;
    ramp_expected += expected > 0.05f && expected < 0.95f;
    ramp_measured += measured > 0.05f && measured < 0.95f;
  }
  // Both edges ramp, each over the pixels the edge crosses while the shutter is open.
  EXPECT_GT(ramp_expected, 4);
  EXPECT_NEAR(ramp_measured, ramp_expected, 2);  // within a pixel at each edge
}

TEST(MotionBlur, StrategiesThatTraceOwnTimesGiveBruteForcesBlurredImage) {
  // A tumbling, stretching cube, seen across a keyframe (the shutter spans two pairs).
  const Animation cube = test::make_cube(4, {0.6f, 0.2f, -0.3f});
  const CameraSpec camera = frame_bounds(cube.union_bounds(), 1.0f);
  RenderOptions options = blurred(40, 40, 0.8f, 6);
  options.shadows = true;
  options.ao_samples = 2;
  const float time = 1.0f;
  BruteForceStrategy brute(cube);
  brute.prepare(time);
  auto reference = Renderer::create(cube, camera, options);
  ASSERT_TRUE(reference);
  const FrameStats expected = reference->render(brute, time);
  for (const std::string_view name : {"precomputed", "precomputed-sah"}) {
    const auto strategy = prepared(name, cube, time);
    ASSERT_TRUE(strategy->traces_own_time());
    auto renderer = Renderer::create(cube, camera, options);
    ASSERT_TRUE(renderer);
    const FrameStats actual = renderer->render(*strategy, time);
    EXPECT_EQ(actual.checksum, expected.checksum) << name;
    EXPECT_EQ(actual.rays, expected.rays) << name;
    EXPECT_TRUE(std::equal(reference->image().pixels().begin(), reference->image().pixels().end(),
                           renderer->image().pixels().begin()))
        << name;
  }
  // And the blur is there: the image differs from the frame's unblurred one.
  RenderOptions still = options;
  still.shutter = 0.0f;
  auto unblurred = Renderer::create(cube, camera, still);
  ASSERT_TRUE(unblurred);
  unblurred->render(brute, time);
  EXPECT_FALSE(std::equal(reference->image().pixels().begin(), reference->image().pixels().end(),
                          unblurred->image().pixels().begin()));
}

TEST(MotionBlur, TheImageDoesNotDependOnTilesOrThreads) {
  // Each pixel's sample times depend on the pixel alone, whichever tile and thread trace it.
  const Animation cube = test::make_cube(3, {0.7f, 0.0f, 0.2f});
  const CameraSpec camera = frame_bounds(cube.union_bounds(), 1.0f);
  const auto strategy = prepared("precomputed", cube, 1.2f);
  RenderOptions options = blurred(45, 38, 0.6f, 5);
  auto reference = Renderer::create(cube, camera, options);
  ASSERT_TRUE(reference);
  reference->render(*strategy, 1.2f);
  options.tile_width = 5;
  options.tile_height = 7;
  options.threads = 1;
  auto other = Renderer::create(cube, camera, options);
  ASSERT_TRUE(other);
  other->render(*strategy, 1.2f);
  EXPECT_TRUE(std::equal(reference->image().pixels().begin(), reference->image().pixels().end(),
                         other->image().pixels().begin()));
}

TEST(MotionBlur, OnlyTheKeyframePairTreesAndBruteForceTraceRaysAtTheirOwnTime) {
  const Animation cube = test::make_cube(3, {0.5f, 0.0f, 0.0f});
  for (const std::string_view name : strategy_names()) {
    auto strategy = make_strategy(name, cube);
    ASSERT_TRUE(strategy) << name;
    const bool own = name == "precomputed" || name == "precomputed-sah" || name == "brute-force";
    EXPECT_EQ((*strategy)->traces_own_time(), own) << name;
  }
}

TEST(MotionBlur, RejectsShuttersAndSampleCountsThatMakeNoSense) {
  const Animation cube = test::make_cube();
  const CameraSpec camera = frame_bounds(cube.union_bounds(), 1.0f);
  for (const float shutter : {-0.5f, std::nanf(""), kInfinity})
    EXPECT_FALSE(Renderer::create(cube, camera, blurred(8, 8, shutter, 4))) << shutter;
  for (const int samples : {0, -3, kMaxSamplesPerPixel + 1})
    EXPECT_FALSE(Renderer::create(cube, camera, blurred(8, 8, 0.5f, samples))) << samples;
  EXPECT_TRUE(Renderer::create(cube, camera, blurred(8, 8, 0.5f, kMaxSamplesPerPixel)));
}

}  // namespace
}  // namespace bihrt
