// Quake II MD2 and Quake III MD3 models: vertex-animated meshes whose frames are keyframes.
//
// MD2 (id Software, 1997): one mesh, every frame a full set of vertices quantised to bytes with
// a per-frame scale and translation. MD3 (1999): several surfaces, each with its own vertices
// (int16, 1/64 unit) for every frame; they are merged into one mesh, surface after surface.
// Both store z up; the reader turns them to bihrt's y up, (x, y, z) -> (x, z, -y), a rotation,
// so the winding and the handedness stay as they were; a subnormal coordinate is read as a zero
// (src/io/subnormals.hpp). Texture coordinates, skins, normals (recomputed from the positions)
// and MD3 tags are not read.
//
// Every count and offset of the header is checked against the file's size before anything is
// allocated, and what the animation would need against LoadOptions::max_bytes. Errors name the
// file and the byte offset of the field or record at fault ("f.md2: byte 36: 90000 frames of
// 1000 bytes at byte 160 run past the end of the file (4096 bytes)").
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>

#include "bihrt/animation.hpp"
#include "bihrt/io/load_options.hpp"
#include "bihrt/result.hpp"

namespace bihrt {

/// Decodes the bytes of an MD2 file held in memory; `file_name` names them in errors.
Result<Animation> parse_md2(std::span<const char> bytes, std::string_view file_name,
                            std::uint64_t max_bytes = kDefaultMaxLoadBytes);

/// Decodes the bytes of an MD3 file held in memory; `file_name` names them in errors.
Result<Animation> parse_md3(std::span<const char> bytes, std::string_view file_name,
                            std::uint64_t max_bytes = kDefaultMaxLoadBytes);

/// Reads and decodes an MD2 or MD3 file (told apart by their first four bytes, IDP2 or IDP3).
Result<Animation> read_quake_model(const std::filesystem::path& path,
                                   std::uint64_t max_bytes = kDefaultMaxLoadBytes);

}  // namespace bihrt
