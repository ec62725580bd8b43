#include "key_sort.hpp"

#include <algorithm>
#include <array>
#include <utility>

namespace bihrt::detail {

void sort_by_key(std::vector<std::uint64_t>& items, std::vector<std::uint64_t>& scratch,
                 int key_bits) {
  // 10-bit digits: a pass's 1,024 counters and write cursors stay in L1 while it scatters.
  constexpr int kMaxDigitBits = 10;
  constexpr int kMaxPasses = 4;
  const int passes = std::clamp((key_bits + kMaxDigitBits - 1) / kMaxDigitBits, 0, kMaxPasses);
  if (passes == 0 || items.size() < 2) return;
  const int digit_bits = (key_bits + passes - 1) / passes;
  const std::uint32_t digit_mask = (1u << digit_bits) - 1;
  const auto digit = [&](std::uint64_t item, int pass) {
    return (key_of(item) >> (pass * digit_bits)) & digit_mask;
  };

  std::array<std::array<std::uint32_t, 1u << kMaxDigitBits>, kMaxPasses> start{};
  for (std::uint64_t item : items)
    for (int pass = 0; pass < passes; ++pass) ++start[pass][digit(item, pass)];
  for (int pass = 0; pass < passes; ++pass) {
    std::uint32_t offset = 0;
    for (std::uint32_t& count : start[pass]) offset += std::exchange(count, offset);
  }

  scratch.resize(items.size());
  for (int pass = 0; pass < passes; ++pass) {
    std::array<std::uint32_t, 1u << kMaxDigitBits>& cursor = start[pass];
    for (std::uint64_t item : items) scratch[cursor[digit(item, pass)]++] = item;
    items.swap(scratch);
  }
}

}  // namespace bihrt::detail
