// The run-time choice of the ray kernels' instruction set (include/bihrt/simd/isa.hpp).
#include "bihrt/simd/isa.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "../src/simd/ray_fields.hpp"

namespace bihrt {
namespace {

// Sets BIHRT_ISA for one test and restores the variable afterwards.
class IsaEnvironment {
 public:
  explicit IsaEnvironment(const char* value) {
    if (const char* old = std::getenv("BIHRT_ISA")) saved_ = old, had_ = true;
    if (value)
      setenv("BIHRT_ISA", value, 1);
    else
      unsetenv("BIHRT_ISA");
  }
  ~IsaEnvironment() {
    if (had_)
      setenv("BIHRT_ISA", saved_.c_str(), 1);
    else
      unsetenv("BIHRT_ISA");
  }

 private:
  std::string saved_;
  bool had_ = false;
};

TEST(Isa, NamesRoundTripAndUnknownNamesAreRefused) {
  for (const Isa isa : {Isa::kScalar, Isa::kAvx2, Isa::kAvx512})
    EXPECT_EQ(parse_isa(isa_name(isa)), isa);
  EXPECT_FALSE(parse_isa("sse2").has_value());
  EXPECT_FALSE(parse_isa("AVX2").has_value());
  EXPECT_EQ(packet_width(Isa::kScalar), 1);
  EXPECT_EQ(packet_width(Isa::kAvx2), 8);
  EXPECT_EQ(packet_width(Isa::kAvx512), 16);
}

TEST(Isa, ScalarIsAlwaysSupportedAndTheBestPathIsTheLastSupportedOne) {
  const std::vector<Isa> isas = supported_isas();
  ASSERT_FALSE(isas.empty());
  EXPECT_EQ(isas.front(), Isa::kScalar);
  EXPECT_EQ(best_isa(), isas.back());
  for (std::size_t i = 1; i < isas.size(); ++i) EXPECT_LT(int(isas[i - 1]), int(isas[i]));
}

TEST(Isa, ScopedIsaSelectsAPathAndRestoresThePreviousOne) {
  const Isa before = active_isa();
  for (const Isa isa : supported_isas()) {
    const ScopedIsa scoped(isa);
    EXPECT_EQ(active_isa(), isa);
  }
  EXPECT_EQ(active_isa(), before);
}

TEST(Isa, EnvironmentNamesAPathOrIsAnError) {
  {
    const IsaEnvironment unset(nullptr);
    const auto isa = isa_from_environment();
    ASSERT_TRUE(isa.ok());
    EXPECT_EQ(*isa, best_isa());
  }
  {
    const IsaEnvironment scalar("scalar");
    const auto isa = isa_from_environment();
    ASSERT_TRUE(isa.ok());
    EXPECT_EQ(*isa, Isa::kScalar);
  }
  {
    const IsaEnvironment bogus("neon");
    const auto isa = isa_from_environment();
    ASSERT_FALSE(isa.ok());
    EXPECT_NE(isa.error().message.find("BIHRT_ISA=neon"), std::string::npos);
  }
  for (const Isa isa : {Isa::kAvx2, Isa::kAvx512}) {
    const IsaEnvironment named(std::string(isa_name(isa)).c_str());
    EXPECT_EQ(isa_from_environment().ok(), isa_supported(isa)) << isa_name(isa);
  }
}

TEST(RayFields, EveryPathLaysOutEachRaysFieldsInItsLane) {
  // Rays whose fields all differ, taken in order and through a shuffled index, in every count
  // a packet may have; the floats past `count` must stay as they were (a packet of 4 has no
  // room for more).
  std::vector<Ray> rays;
  for (int r = 0; r < 40; ++r) {
    const auto f = [&](int field) { return static_cast<float>(r * 10 + field) + 0.25f; };
    rays.push_back(Ray{{f(0), f(1), f(2)}, {f(3), f(4), -f(5)}, f(6), f(7), f(8)});
  }
  std::vector<std::uint32_t> in_order, shuffled;  // 16 of the 40 each
  for (std::uint32_t r = 0; r < 16; ++r) {
    in_order.push_back(3 + r);
    shuffled.push_back((r * 7 + 3) % 40);
  }
  const auto expected = [&](const Ray& ray) {
    return std::vector<float>{ray.origin.x,    ray.origin.y,    ray.origin.z, ray.direction.x,
                              ray.direction.y, ray.direction.z, ray.tmin,     ray.tmax};
  };
  for (const Isa isa : supported_isas()) {
    const ScopedIsa path(isa);
    for (const std::vector<std::uint32_t>* order : {&in_order, &shuffled})
      for (int count = 0; count <= simd::kMaxRayFieldLanes; ++count) {
        const std::uint32_t* index = order->data();
        SCOPED_TRACE(::testing::Message()
                     << isa_name(isa) << (order == &shuffled ? " shuffled" : " in order") << ", "
                     << count << " rays");
        float storage[simd::kRayFields][simd::kMaxRayFieldLanes + 1];
        for (auto& row : storage) std::fill(std::begin(row), std::end(row), -1.0f);
        float* const fields[simd::kRayFields] = {storage[0], storage[1], storage[2], storage[3],
                                                 storage[4], storage[5], storage[6], storage[7]};
        simd::ray_fields(rays, index, count, fields);
        for (int lane = 0; lane <= simd::kMaxRayFieldLanes; ++lane) {
          const bool filled = lane < count;
          const Ray& ray = rays[filled ? index[lane] : 0];
          for (int f = 0; f < simd::kRayFields; ++f)
            EXPECT_EQ(std::bit_cast<std::uint32_t>(storage[f][lane]),
                      std::bit_cast<std::uint32_t>(filled ? expected(ray)[std::size_t(f)] : -1.0f))
                << "lane " << lane << " field " << f;
        }
      }
  }
}

}  // namespace
}  // namespace bihrt
