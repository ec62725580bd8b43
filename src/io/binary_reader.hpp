// Little-endian fields of a binary file held in memory, for the readers of binary formats.
#pragma once

#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <span>
#include <string>

#include "bihrt/result.hpp"

namespace bihrt::detail {

static_assert(std::endian::native == std::endian::little,
              "the binary readers copy little-endian fields as they are");

/// Reads fixed-size fields at byte offsets; the caller has checked that they lie in the bytes.
class ByteFields {
 public:
  explicit ByteFields(std::span<const char> bytes) : bytes_(bytes) {}

  std::size_t size() const { return bytes_.size(); }
  /// True when `count` records of `record_size` bytes starting at `offset` lie in the bytes,
  /// without overflowing.
  bool holds(std::uint64_t offset, std::uint64_t count, std::uint64_t record_size) const {
    if (offset > bytes_.size()) return false;
    const std::uint64_t room = bytes_.size() - offset;
    return record_size == 0 || count <= room / record_size;
  }

  template <class T>
  T get(std::size_t offset) const {
    T value;
    std::memcpy(&value, bytes_.data() + offset, sizeof value);
    return value;
  }
  std::int32_t i32(std::size_t offset) const { return get<std::int32_t>(offset); }
  std::uint32_t u32(std::size_t offset) const { return get<std::uint32_t>(offset); }
  std::int16_t i16(std::size_t offset) const { return get<std::int16_t>(offset); }
  std::uint16_t u16(std::size_t offset) const { return get<std::uint16_t>(offset); }
  std::uint8_t u8(std::size_t offset) const { return get<std::uint8_t>(offset); }
  float f32(std::size_t offset) const { return get<float>(offset); }

 private:
  std::span<const char> bytes_;
};

/// "FILE: byte N: what".
inline Error error_at_byte(std::string_view file, std::uint64_t offset, const std::string& what) {
  return Error{std::string(file) + ": byte " + std::to_string(offset) + ": " + what};
}

/// Whether an input that needs `needed` bytes (counted in double, which cannot overflow) is
/// over the limit, and the words that say so.
inline bool over_memory_limit(double needed, std::uint64_t limit) {
  return needed > static_cast<double>(limit);
}
inline std::string memory_limit_message(double needed, std::uint64_t limit) {
  char text[160];
  std::snprintf(text, sizeof text, "would need %.0f bytes, more than the limit of %llu", needed,
                static_cast<unsigned long long>(limit));
  return text;
}

}  // namespace bihrt::detail
