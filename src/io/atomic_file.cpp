#include "bihrt/io/atomic_file.hpp"

#include <unistd.h>
#include <system_error>

namespace bihrt {

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  // The process id keeps two concurrent writers of one target from sharing a temporary file.
  temporary_ = target_;
  temporary_ += ".tmp" + std::to_string(::getpid());
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  if (stream_.is_open()) stream_.close();
  std::error_code ignored;
  std::filesystem::remove(temporary_, ignored);
}

Result<void> AtomicFile::open() {
  stream_.open(temporary_, std::ios::binary | std::ios::trunc);
  if (!stream_) return error_at(target_.string(), 0, "cannot create file");
  return {};
}

Result<void> AtomicFile::commit() {
  stream_.flush();
  const bool written = static_cast<bool>(stream_);
  stream_.close();
  if (!written) return error_at(target_.string(), 0, "write failed");
  std::error_code ec;
  std::filesystem::rename(temporary_, target_, ec);
  if (ec) return error_at(target_.string(), 0, "cannot write file: " + ec.message());
  committed_ = true;
  return {};
}

Result<void> write_file_atomically(const std::filesystem::path& target, std::string_view bytes) {
  AtomicFile file(target);
  if (auto opened = file.open(); !opened) return opened;
  file.write(bytes);
  return file.commit();
}

}  // namespace bihrt
