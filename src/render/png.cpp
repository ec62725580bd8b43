#include "bihrt/render/png.hpp"

#include <stb_image_write.h>

#include "bihrt/io/atomic_file.hpp"

namespace bihrt {

namespace {

void append_bytes(void* context, void* data, int size) {
  static_cast<std::string*>(context)->append(static_cast<const char*>(data), std::size_t(size));
}

}  // namespace

Result<std::string> encode_png(const Image& image) {
  if (image.empty()) return Error{"cannot encode an empty image as PNG"};
  std::string bytes;
  const int stride = image.width() * int(sizeof(Rgb8));
  if (stbi_write_png_to_func(append_bytes, &bytes, image.width(), image.height(), 3,
                             image.pixels().data(), stride) == 0)
    return Error{"PNG encoding failed"};
  return bytes;
}

Result<void> write_png(const Image& image, const std::filesystem::path& path) {
  auto bytes = encode_png(image);
  if (!bytes) return error_at(path.string(), 0, bytes.error().message);
  return write_file_atomically(path, *bytes);
}

}  // namespace bihrt
