#include "file_bytes.hpp"

#include <cerrno>
#include <cstdio>
#include <system_error>

namespace bihrt::detail {

namespace {

Error file_error(const std::filesystem::path& path, const std::string& what, int code) {
  return error_at(path.string(), 0, what + ": " + std::generic_category().message(code));
}

}  // namespace

Result<std::string> read_file_bytes(const std::filesystem::path& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) return file_error(path, "cannot open file", errno);
  std::error_code ignored;
  const std::uintmax_t expected = std::filesystem::file_size(path, ignored);
  std::string bytes(expected == static_cast<std::uintmax_t>(-1) ? 0 : expected, '\0');
  bytes.resize(std::fread(bytes.data(), 1, bytes.size(), file));
  // Read on in case the file grew (or its size was unknown) since it was measured.
  char chunk[1 << 14];
  for (std::size_t n; (n = std::fread(chunk, 1, sizeof chunk, file)) > 0;) bytes.append(chunk, n);
  // A directory opens, and only its first read fails (EISDIR).
  const bool failed = std::ferror(file) != 0;
  const int code = errno;
  std::fclose(file);
  if (failed) return file_error(path, "cannot read file", code);
  return bytes;
}

}  // namespace bihrt::detail
