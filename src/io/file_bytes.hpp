// The whole content of a file, for the readers of every input format.
#pragma once

#include <filesystem>
#include <string>

#include "bihrt/result.hpp"

namespace bihrt::detail {

/// The bytes of the file at `path`. Errors name the path and the system's reason: a missing or
/// unreadable file, a directory, a read that failed part-way.
Result<std::string> read_file_bytes(const std::filesystem::path& path);

}  // namespace bihrt::detail
