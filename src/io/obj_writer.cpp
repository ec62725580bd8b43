// The OBJ writer: an Animation as one OBJ file per keyframe (see bihrt/io/obj.hpp).
#include <tbb/parallel_for.h>

#include <charconv>
#include <optional>
#include <system_error>

#include "bihrt/io/atomic_file.hpp"
#include "bihrt/io/obj.hpp"

namespace bihrt {

namespace {

constexpr std::string_view kFramePrefix = "frame_";
constexpr std::string_view kFrameSuffix = ".obj";

// Appends "KEYWORD a b c\n" formatted by std::to_chars, whose shortest form of a float reads
// back as the same float: that is what makes export followed by load bitwise exact.
template <class T>
void append_line(std::string& out, char keyword, T a, T b, T c) {
  char line[3 * 24 + 8];
  char* const end = line + sizeof line;
  char* q = line;
  *q++ = keyword;
  for (T value : {a, b, c}) {
    *q++ = ' ';
    q = std::to_chars(q, end, value).ptr;
  }
  *q++ = '\n';
  out.append(line, q);
}

// The keyframe index of a file named like those write_obj_sequence writes, if it is one.
std::optional<std::size_t> sequence_index(std::string_view name) {
  if (!name.starts_with(kFramePrefix) || !name.ends_with(kFrameSuffix)) return std::nullopt;
  const std::string_view digits =
      name.substr(kFramePrefix.size(), name.size() - kFramePrefix.size() - kFrameSuffix.size());
  std::size_t index = 0;
  const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), index);
  if (digits.size() < 4 || ec != std::errc{} || ptr != digits.data() + digits.size())
    return std::nullopt;
  return index;
}

// Frames of an earlier, longer export into the same directory would otherwise join this
// sequence when it is loaded back.
void remove_stale_frames(const std::filesystem::path& dir, std::size_t keyframe_count) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const auto index = sequence_index(entry.path().filename().string());
    if (index && *index >= keyframe_count && entry.is_regular_file(ec))
      std::filesystem::remove(entry.path(), ec);
  }
}

}  // namespace

std::string obj_sequence_file_name(std::size_t keyframe) {
  std::string digits = std::to_string(keyframe);
  if (digits.size() < 4) digits.insert(0, 4 - digits.size(), '0');
  return std::string(kFramePrefix) + digits + std::string(kFrameSuffix);
}

std::string format_obj(const Animation& animation, std::size_t keyframe) {
  std::string out;
  out.reserve(64 + animation.vertex_count() * 36 + animation.triangle_count() * 24);
  out += "# bihrt keyframe " + std::to_string(keyframe) + " of " +
         std::to_string(animation.keyframe_count()) + "\n";
  for (const Vec3& p : animation.keyframe(keyframe)) append_line(out, 'v', p.x, p.y, p.z);
  for (const Face& f : animation.faces()) append_line(out, 'f', f[0] + 1, f[1] + 1, f[2] + 1);
  return out;
}

Result<void> write_obj_sequence(const Animation& animation, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    return error_at(dir.string(), 0,
                    "cannot create directory" + (ec ? ": " + ec.message() : std::string()));

  const std::size_t count = animation.keyframe_count();
  std::vector<std::optional<Error>> errors(count);
  tbb::parallel_for(std::size_t(0), count, [&](std::size_t k) {
    if (auto written =
            write_file_atomically(dir / obj_sequence_file_name(k), format_obj(animation, k));
        !written)
      errors[k] = written.error();
  });

  for (std::size_t k = 0; k < count; ++k) {
    if (!errors[k]) continue;
    // All or nothing: a sequence missing some keyframes would load as a different animation.
    for (std::size_t j = 0; j < count; ++j)
      if (!errors[j]) std::filesystem::remove(dir / obj_sequence_file_name(j), ec);
    return *errors[k];
  }
  remove_stale_frames(dir, count);
  return {};
}

}  // namespace bihrt
