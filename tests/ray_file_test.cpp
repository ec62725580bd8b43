// The RAYS and HITS layouts of `bihrt trace` (io/ray_file.hpp), pinned by bytes written out
// here by hand: a round trip through the library's own encoder and decoder would pass with
// any field order, width or byte order, as long as the two agree with each other.
#include "bihrt/io/ray_file.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "bihrt/brute_force.hpp"
#include "bihrt/strategies.hpp"
#include "strategy_checks.hpp"
#include "temp_dir.hpp"
#include "test_scenes.hpp"

namespace bihrt {
namespace {

using Bytes = std::vector<unsigned char>;

// IEEE-754 binary32 patterns and 32-bit integers, little-endian byte by byte.
using Word = std::array<unsigned char, 4>;
constexpr Word kOne = {0x00, 0x00, 0x80, 0x3F};         // 1.0f
constexpr Word kTwo = {0x00, 0x00, 0x00, 0x40};         // 2.0f
constexpr Word kThree = {0x00, 0x00, 0x40, 0x40};       // 3.0f
constexpr Word kMinusHalf = {0x00, 0x00, 0x00, 0xBF};   // -0.5f
constexpr Word kZero = {0x00, 0x00, 0x00, 0x00};        // 0.0f, or the integer 0
constexpr Word kQuarter = {0x00, 0x00, 0x80, 0x3E};     // 0.25f
constexpr Word kTwoAndHalf = {0x00, 0x00, 0x20, 0x40};  // 2.5f
constexpr Word kInf = {0x00, 0x00, 0x80, 0x7F};         // +inf
constexpr Word kSeven = {0x07, 0x00, 0x00, 0x00};       // the integer 7
constexpr Word kAllOnes = {0xFF, 0xFF, 0xFF, 0xFF};     // 0xFFFFFFFF, kNoPrim
constexpr Word kCounting = {0x04, 0x03, 0x02, 0x01};    // the integer 0x01020304

Bytes concat(std::initializer_list<Word> words) {
  Bytes bytes;
  for (const Word& w : words) bytes.insert(bytes.end(), w.begin(), w.end());
  return bytes;
}

std::filesystem::path write_bytes(const test::TempDir& dir, const char* name, const Bytes& bytes) {
  const auto path = dir.path() / name;
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  return path;
}

Bytes read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Ray 0: o = (1, 2, -0.5), d = (0, 0, 1), t in (0.25, +inf); ray 1: o = (0, 0, 3),
// d = (-0.5, 1, 0), t in (0, 2.5).
const Bytes kTwoRays = concat({kOne, kTwo, kMinusHalf, kZero, kZero, kOne, kQuarter, kInf,  //
                               kZero, kZero, kThree, kMinusHalf, kOne, kZero, kZero, kTwoAndHalf});

TEST(RayFile, ReadsRaysFromBytesWrittenByHand) {
  const test::TempDir dir;
  ASSERT_EQ(kTwoRays.size(), 2 * kRayRecordBytes);
  const auto rays = read_ray_file(write_bytes(dir, "rays.bin", kTwoRays));
  ASSERT_TRUE(rays) << rays.error().message;
  ASSERT_EQ(rays->size(), 2u);
  const Ray& a = (*rays)[0];
  EXPECT_EQ(a.origin.x, 1.0f);
  EXPECT_EQ(a.origin.y, 2.0f);
  EXPECT_EQ(a.origin.z, -0.5f);
  EXPECT_EQ(a.direction.x, 0.0f);
  EXPECT_EQ(a.direction.y, 0.0f);
  EXPECT_EQ(a.direction.z, 1.0f);
  EXPECT_EQ(a.tmin, 0.25f);
  EXPECT_EQ(a.tmax, kInfinity);
  const Ray& b = (*rays)[1];
  EXPECT_EQ(b.origin.z, 3.0f);
  EXPECT_EQ(b.direction.x, -0.5f);
  EXPECT_EQ(b.direction.y, 1.0f);
  EXPECT_EQ(b.tmin, 0.0f);
  EXPECT_EQ(b.tmax, 2.5f);
  // The file has no time field: the rays see the time trace was given.
  EXPECT_FALSE(a.has_own_time());
}

TEST(RayFile, EncodesRaysIntoTheSameBytes) {
  const Ray rays[] = {Ray{{1.0f, 2.0f, -0.5f}, {0.0f, 0.0f, 1.0f}, 0.25f, kInfinity},
                      Ray{{0.0f, 0.0f, 3.0f}, {-0.5f, 1.0f, 0.0f}, 0.0f, 2.5f}};
  const std::vector<char> encoded = encode_rays(rays);
  EXPECT_EQ(Bytes(encoded.begin(), encoded.end()), kTwoRays);
}

TEST(RayFile, WritesHitsAsTheseBytes) {
  const test::TempDir dir;
  // A hit, and a miss whose u and v hold leftovers: a miss is written as +inf, ~0, 0, 0.
  const Hit hits[] = {Hit{2.5f, 7u, 0.25f, 1.0f}, Hit{kInfinity, kNoPrim, 3.0f, 2.0f}};
  const auto path = dir.path() / "hits.bin";
  ASSERT_TRUE(write_hit_file(path, hits));
  const Bytes want = concat({kTwoAndHalf, kSeven, kQuarter, kOne,  //
                             kInf, kAllOnes, kZero, kZero});
  ASSERT_EQ(want.size(), 2 * kHitRecordBytes);
  EXPECT_EQ(read_bytes(path), want);
}

TEST(RayFile, DecodesHitsFromBytesWrittenByHand) {
  // prim 0x01020304 shows the byte order of the integer field too.
  const Bytes bytes = concat({kThree, kCounting, kMinusHalf, kTwo});
  const std::vector<Hit> hits =
      decode_hits(std::span<const char>(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_EQ(hits[0].t, 3.0f);
  EXPECT_EQ(hits[0].prim, 0x01020304u);
  EXPECT_EQ(hits[0].u, -0.5f);
  EXPECT_EQ(hits[0].v, 2.0f);
}

TEST(RayFile, ASizeThatIsNotAWholeNumberOfRaysIsAnError) {
  const test::TempDir dir;
  Bytes bytes = kTwoRays;
  bytes.pop_back();
  const auto rays = read_ray_file(write_bytes(dir, "short.bin", bytes));
  ASSERT_FALSE(rays);
  EXPECT_NE(rays.error().message.find("63"), std::string::npos) << rays.error().message;
}

TEST(RayFile, DecodesRaysHeldInMemoryAsTheFileReaderDoes) {
  const std::span<const char> bytes(reinterpret_cast<const char*>(kTwoRays.data()),
                                    kTwoRays.size());
  const auto rays = decode_rays(bytes, "memory");
  ASSERT_TRUE(rays) << rays.error().message;
  ASSERT_EQ(rays->size(), 2u);
  EXPECT_EQ((*rays)[0].origin.y, 2.0f);
  EXPECT_EQ((*rays)[0].tmax, kInfinity);
  EXPECT_EQ((*rays)[1].direction.x, -0.5f);
  EXPECT_EQ((*rays)[1].tmax, 2.5f);
  const auto short_by_one = decode_rays(bytes.first(bytes.size() - 1), "memory");
  ASSERT_FALSE(short_by_one);
  EXPECT_EQ(short_by_one.error().message.rfind("memory: size 63 bytes", 0), 0u)
      << short_by_one.error().message;
}

// Found by fuzz/ray_file_fuzzer.cpp, two rays the trees missed and brute force hit on the unit
// cube. Ray 0 starts just below y = 0 and goes down the z axis, drifting up in y by a subnormal
// d.y; it reaches the top face at y > 0, but the trees took 1/d.y as infinity (the ray never
// reaching y = 0). Ray 1 goes straight down at x = -2^-149, outside the cube by the smallest
// float; the triangle test's weights round to zero there (a hit on the edge) while the plane
// distances ruled the cube out. Read with zeros for their subnormal coordinates, both run
// along a face of the cube, and every tree answers as brute force does.
TEST(RayFile, SubnormalCoordinatesAreReadAsZerosAndEveryTreeAgreesWithBruteForce) {
  constexpr Word kHalf = {0x00, 0x00, 0x00, 0x3F};           // 0.5f
  constexpr Word kMinusOne = {0x00, 0x00, 0x80, 0xBF};       // -1.0f
  constexpr Word kTinyBelow = {0x00, 0x69, 0x00, 0x80};      // -3.7667e-41f, subnormal
  constexpr Word kSubnormalUp = {0xC2, 0x16, 0x01, 0x00};    // +9.9999e-41f
  constexpr Word kSubnormalDown = {0xC2, 0x16, 0x01, 0x80};  // -9.9999e-41f
  constexpr Word kSmallestBelow = {0x01, 0x00, 0x00, 0x80};  // -2^-149, the smallest float
  const Bytes bytes =
      concat({kHalf, kTinyBelow, kTwo, kSubnormalDown, kSubnormalUp, kMinusOne, kZero, kInf,  //
              kSmallestBelow, kHalf, kTwo, kZero, kZero, kMinusOne, kZero, kInf});
  const auto rays =
      decode_rays(std::span(reinterpret_cast<const char*>(bytes.data()), bytes.size()), "rays");
  ASSERT_TRUE(rays) << rays.error().message;
  ASSERT_EQ(rays->size(), 2u);
  const Ray& drifting = (*rays)[0];
  EXPECT_EQ(drifting.origin.x, 0.5f);
  EXPECT_EQ(drifting.origin.y, 0.0f);
  EXPECT_TRUE(std::signbit(drifting.origin.y));
  EXPECT_EQ(drifting.direction.x, 0.0f);
  EXPECT_TRUE(std::signbit(drifting.direction.x));
  EXPECT_EQ(drifting.direction.y, 0.0f);
  EXPECT_FALSE(std::signbit(drifting.direction.y));
  EXPECT_EQ(drifting.direction.z, -1.0f);
  EXPECT_EQ((*rays)[1].origin.x, 0.0f);

  const Animation cube = test::make_cube();
  BruteForceStrategy reference(cube);
  reference.prepare(0.0f);
  const test::Answers want = test::answers_of(reference, *rays);
  for (std::string_view name : test::kTreeStrategies) {
    auto strategy = make_strategy(name, cube);
    ASSERT_TRUE(strategy) << strategy.error().message;
    (*strategy)->prepare(0.0f);
    std::string first;
    EXPECT_EQ(test::count_differences_from(**strategy, want, *rays, first), 0u)
        << name << ": " << first;
  }
}

TEST(RayFile, ADirectoryOrAMissingFileIsAnErrorNamingIt) {
  const test::TempDir dir;
  const auto folder = read_ray_file(dir.path());
  ASSERT_FALSE(folder);
  EXPECT_EQ(folder.error().message, dir.path().string() + ": cannot read file: Is a directory");
  const auto missing = read_ray_file(dir.path() / "none.bin");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().message.rfind((dir.path() / "none.bin").string() + ": cannot open", 0),
            0u)
      << missing.error().message;
}

}  // namespace
}  // namespace bihrt
