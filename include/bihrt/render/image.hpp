// Image: a width x height grid of 8-bit RGB pixels, row 0 at the top, as PNG stores it.
#pragma once

#include <cassert>
#include <cstdint>
#include <span>
#include <vector>

namespace bihrt {

struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  friend constexpr bool operator==(const Rgb8&, const Rgb8&) = default;
};
// Rows are handed to the PNG encoder as packed bytes, three per pixel.
static_assert(sizeof(Rgb8) == 3);

class Image {
 public:
  Image() = default;
  Image(int width, int height, Rgb8 fill = {})
      : width_(width), height_(height), pixels_(std::size_t(width) * std::size_t(height), fill) {
    assert(width >= 0 && height >= 0);
  }

  int width() const { return width_; }
  int height() const { return height_; }
  bool empty() const { return pixels_.empty(); }

  Rgb8& at(int x, int y) { return pixels_[index(x, y)]; }
  const Rgb8& at(int x, int y) const { return pixels_[index(x, y)]; }
  std::span<Rgb8> pixels() { return pixels_; }
  std::span<const Rgb8> pixels() const { return pixels_; }

 private:
  std::size_t index(int x, int y) const {
    assert(x >= 0 && x < width_ && y >= 0 && y < height_);
    return std::size_t(y) * std::size_t(width_) + std::size_t(x);
  }

  int width_ = 0;
  int height_ = 0;
  std::vector<Rgb8> pixels_;
};

}  // namespace bihrt
