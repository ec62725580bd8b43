// AtomicFile: writes a file so that it either appears whole or not at all.
//
// Output goes to a temporary file beside the target, which commit() renames into place. If the
// writer is destroyed before commit() (an error, an exception), the temporary file is removed,
// so a failed command never leaves a partial output file behind.
#pragma once

#include <filesystem>
#include <fstream>
#include <string_view>

#include "bihrt/result.hpp"

namespace bihrt {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Opens the temporary file; an error names the target when it cannot be created.
  Result<void> open();
  std::ofstream& stream() { return stream_; }
  void write(std::string_view bytes) { stream_.write(bytes.data(), std::streamsize(bytes.size())); }
  /// Flushes, closes and renames the temporary file onto the target.
  Result<void> commit();

  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& temporary() const { return temporary_; }

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  std::ofstream stream_;
  bool committed_ = false;
};

/// Writes `bytes` to `target` through an AtomicFile.
Result<void> write_file_atomically(const std::filesystem::path& target, std::string_view bytes);

}  // namespace bihrt
