// load_animation: from a command-line spec to an Animation (see bihrt/io/animation_source.hpp).
#include "bihrt/io/animation_source.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>
#include <vector>

#include "bihrt/builtin/builtin_animations.hpp"
#include "bihrt/io/gltf.hpp"
#include "bihrt/io/md2.hpp"
#include "bihrt/io/obj.hpp"

namespace bihrt {

namespace {

namespace fs = std::filesystem;

constexpr std::string_view kBuiltinPrefix = "builtin:";

bool ends_with_nocase(std::string_view text, std::string_view suffix) {
  if (text.size() < suffix.size()) return false;
  return std::equal(suffix.begin(), suffix.end(), text.end() - std::ptrdiff_t(suffix.size()),
                    [](char a, char b) {
                      return std::tolower(static_cast<unsigned char>(a)) ==
                             std::tolower(static_cast<unsigned char>(b));
                    });
}

std::string builtin_names() {
  std::string names;
  for (const BuiltinAnimationInfo& info : builtin_animations())
    names += (names.empty() ? "" : ", ") + std::string(info.name);
  return names;
}

// A printf pattern with one integer conversion such as %d or %04d; "%%" is a literal '%'.
struct FramePattern {
  std::string prefix;
  std::string suffix;
  std::size_t width = 0;
  bool zero_padded = false;

  fs::path file(std::size_t index) const {
    std::string digits = std::to_string(index);
    if (digits.size() < width) digits.insert(0, width - digits.size(), zero_padded ? '0' : ' ');
    return prefix + digits + suffix;
  }
};

Result<FramePattern> parse_pattern(std::string_view spec) {
  const Error bad = error_at(std::string(spec), 0,
                             "a pattern needs exactly one integer conversion such as %d or %04d "
                             "(write %% for a literal %)");
  FramePattern pattern;
  bool converted = false;
  for (std::size_t i = 0; i < spec.size(); ++i) {
    std::string& out = converted ? pattern.suffix : pattern.prefix;
    if (spec[i] != '%') {
      out += spec[i];
    } else if (i + 1 < spec.size() && spec[i + 1] == '%') {
      out += '%';
      ++i;
    } else {
      if (converted) return bad;
      std::size_t j = i + 1;
      if (j < spec.size() && spec[j] == '0') pattern.zero_padded = true;
      for (; j < spec.size() && std::isdigit(static_cast<unsigned char>(spec[j])); ++j)
        pattern.width = pattern.width * 10 + std::size_t(spec[j] - '0');
      if (j == spec.size() || (spec[j] != 'd' && spec[j] != 'i' && spec[j] != 'u')) return bad;
      converted = true;
      i = j;
    }
  }
  if (!converted) return bad;
  return pattern;
}

// The last run of digits in a file's stem, as the key of natural order: frame_2 before frame_10.
std::string_view last_number(std::string_view stem) {
  const auto is_digit = [](char c) { return c >= '0' && c <= '9'; };
  const auto last = std::find_if(stem.rbegin(), stem.rend(), is_digit);
  if (last == stem.rend()) return {};
  const auto first = std::find_if_not(last, stem.rend(), is_digit);
  std::string_view digits(first.base(), std::size_t(last.base() - first.base()));
  // Leading zeros do not change the number; what is left compares by length, then digits.
  while (digits.size() > 1 && digits.front() == '0') digits.remove_prefix(1);
  return digits;
}

bool natural_less(const fs::path& a, const fs::path& b) {
  const std::string stem_a = a.stem().string(), stem_b = b.stem().string();
  const std::string_view na = last_number(stem_a), nb = last_number(stem_b);
  if (na.size() != nb.size()) return na.size() < nb.size();
  if (na != nb) return na < nb;
  return a.filename() < b.filename();
}

// Why keyframe `other` cannot share the first keyframe's topology, if it cannot.
std::optional<Error> topology_difference(const ObjMesh& first, const std::string& first_name,
                                         const ObjMesh& other, const std::string& other_name) {
  if (other.positions.size() != first.positions.size())
    return error_at(other_name, 0,
                    std::to_string(other.positions.size()) + " vertices, " + first_name + " has " +
                        std::to_string(first.positions.size()));
  const std::size_t common = std::min(first.faces.size(), other.faces.size());
  for (std::size_t t = 0; t < common; ++t)
    if (other.faces[t] != first.faces[t])
      return error_at(
          other_name, other.face_lines[t],
          "face differs from " + first_name + ":" + std::to_string(first.face_lines[t]));
  if (other.faces.size() > common)
    return error_at(other_name, other.face_lines[common],
                    "face beyond the " + std::to_string(common) + " triangles of " + first_name);
  if (first.faces.size() > common)
    return error_at(other_name, 0,
                    std::to_string(other.faces.size()) + " triangles, " + first_name + " has " +
                        std::to_string(first.faces.size()));
  return std::nullopt;
}

// Reads the keyframe files in parallel; an error is that of the first failing file in order,
// whatever order the threads finished in.
Result<Animation> load_keyframes(const std::vector<fs::path>& files) {
  const std::string first_name = files.front().string();
  auto first = read_obj(files.front());
  if (!first) return first.error();

  std::vector<std::vector<Vec3>> keyframes(files.size());
  std::vector<std::optional<Error>> errors(files.size());
  tbb::parallel_for(std::size_t(1), files.size(), [&](std::size_t k) {
    auto mesh = read_obj(files[k]);
    if (!mesh) {
      errors[k] = mesh.error();
    } else if (auto differs = topology_difference(*first, first_name, *mesh, files[k].string())) {
      errors[k] = std::move(differs);
    } else {
      keyframes[k] = std::move(mesh->positions);
    }
  });
  for (auto& error : errors)
    if (error) return std::move(*error);

  keyframes.front() = std::move(first->positions);
  auto animation = Animation::create(std::move(first->faces), std::move(keyframes));
  if (!animation) return error_at(first_name, 0, animation.error().message);
  return animation;
}

Result<LoadedAnimation> from_files(const std::vector<fs::path>& files, std::string label) {
  auto animation = load_keyframes(files);
  if (!animation) return animation.error();
  return LoadedAnimation{std::move(animation).value(), std::move(label), 1.0f};
}

Result<LoadedAnimation> load_builtin(std::string_view name) {
  auto animation = make_builtin_animation(name);
  if (!animation) return animation.error();
  const BuiltinAnimationInfo* info = find_builtin_animation(name);
  return LoadedAnimation{std::move(animation).value(), std::string(name),
                         info != nullptr ? info->view_distance : 1.0f};
}

Result<LoadedAnimation> load_directory(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec, unreadable_entry;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (ends_with_nocase(entry.path().filename().string(), ".obj") &&
        entry.is_regular_file(unreadable_entry))
      files.push_back(entry.path());
  if (ec) return error_at(dir.string(), 0, "cannot list directory: " + ec.message());
  if (files.empty()) return error_at(dir.string(), 0, "no .obj files");
  std::sort(files.begin(), files.end(), natural_less);
  const fs::path named = dir.filename().empty() ? dir.parent_path() : dir;
  const std::string label = named.filename().string();
  return from_files(files, label.empty() ? dir.string() : label);
}

Result<LoadedAnimation> load_pattern(std::string_view spec) {
  auto pattern = parse_pattern(spec);
  if (!pattern) return pattern.error();
  std::error_code ec;
  std::size_t index = 0;
  if (!fs::is_regular_file(pattern->file(index), ec)) ++index;
  std::vector<fs::path> files;
  for (; fs::is_regular_file(pattern->file(index), ec); ++index)
    files.push_back(pattern->file(index));
  if (files.empty())
    return error_at(std::string(spec), 0,
                    "no keyframe files (looked for " + pattern->file(0).string() + " and " +
                        pattern->file(1).string() + ")");
  return from_files(files, fs::path(spec).stem().string());
}

Error unknown_spec(std::string_view spec) {
  std::error_code ec;
  const bool exists = fs::exists(fs::path(spec), ec);
  return error_at(std::string(spec), 0,
                  std::string(exists ? "not an animation" : "no such file or directory") +
                      "; expected builtin:NAME (" + builtin_names() +
                      "), a directory of .obj keyframes, a printf pattern such as hand_%02d.obj, "
                      "or a .obj, .gltf, .glb, .md2 or .md3 file");
}

}  // namespace

Result<LoadedAnimation> load_animation(std::string_view spec, const LoadOptions& options) {
  if (spec.starts_with(kBuiltinPrefix)) return load_builtin(spec.substr(kBuiltinPrefix.size()));
  const fs::path path(spec);
  if (ends_with_nocase(spec, ".gltf") || ends_with_nocase(spec, ".glb")) {
    auto gltf = read_gltf(path, options);
    if (!gltf) return gltf.error();
    LoadedAnimation loaded{std::move(gltf->animation), path.stem().string(), 1.0f};
    loaded.clips = std::move(gltf->clips);
    loaded.clip = gltf->clip;
    loaded.keyframe_times = std::move(gltf->keyframe_times);
    return loaded;
  }
  if (ends_with_nocase(spec, ".md2") || ends_with_nocase(spec, ".md3")) {
    auto model = read_quake_model(path, options.max_bytes);
    if (!model) return model.error();
    return LoadedAnimation{std::move(model).value(), path.stem().string(), 1.0f};
  }
  std::error_code ec;
  if (fs::is_directory(path, ec)) return load_directory(path);
  // A '%' makes a pattern unless a file of that very name exists.
  if (spec.find('%') != std::string_view::npos && !fs::exists(path, ec)) return load_pattern(spec);
  // A missing .obj file is reported by the reader, with the system's reason.
  if (ends_with_nocase(spec, ".obj")) return from_files({path}, path.stem().string());
  return unknown_spec(spec);
}

}  // namespace bihrt
