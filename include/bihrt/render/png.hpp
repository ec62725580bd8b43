// Writing an Image as a PNG file (stb_image_write), whole or not at all.
#pragma once

#include <filesystem>
#include <string>

#include "bihrt/render/image.hpp"
#include "bihrt/result.hpp"

namespace bihrt {

/// The PNG bytes of the image. Errors: an empty image, or the encoder failing.
Result<std::string> encode_png(const Image& image);

/// Encodes in memory, then writes through an AtomicFile, so that a failure (a directory that
/// does not exist, a full disk) leaves no partial file at `path`.
Result<void> write_png(const Image& image, const std::filesystem::path& path);

}  // namespace bihrt
