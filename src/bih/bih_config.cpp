#include "bihrt/bih/bih_config.hpp"

#include "bihrt/simd/isa.hpp"

namespace bihrt {

namespace {

/// The leaf sizes default_max_leaf_size() chooses between (its comment has the measurements).
constexpr std::uint32_t kPacketPathLeafSize = 16;
constexpr std::uint32_t kScalarPathLeafSize = 4;

}  // namespace

std::uint32_t default_max_leaf_size() {
  return packet_width(active_isa()) > 1 ? kPacketPathLeafSize : kScalarPathLeafSize;
}

}  // namespace bihrt
