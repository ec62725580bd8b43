// Image sizes as the command line gives them, WIDTHxHEIGHT, shared by render and view.
#pragma once

#include <string>

namespace bihrt::cli {

/// Largest width or height of an image the commands accept.
inline constexpr int kMaxImageSide = 8192;

struct ImageSize {
  int width = 0;
  int height = 0;
};

/// Parses "WIDTHxHEIGHT", each side from 1 to kMaxImageSide; anything else is a UserError that
/// names `flag` ("--size").
ImageSize parse_size(const std::string& text, const char* flag = "--size");

}  // namespace bihrt::cli
