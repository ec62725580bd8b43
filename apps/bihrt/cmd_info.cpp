// bihrt info ANIM [--json]: the size, bounds and motion of an animation, which decide whether
// precomputed keyframe-pair trees can pay off (little motion per keyframe) or not.
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "animation_options.hpp"
#include "bihrt/io/animation_source.hpp"
#include "cli.hpp"

namespace bihrt::cli {

namespace {

struct InfoOptions {
  std::string animation;
  LoadOptions load;
  bool json = false;
};

std::string format_point(const Vec3& p) {
  char text[96];
  std::snprintf(text, sizeof text, "(%.6g, %.6g, %.6g)", double(p.x), double(p.y), double(p.z));
  return text;
}

std::string format_box(const BBox& box) {
  return "min " + format_point(box.min) + "  max " + format_point(box.max);
}

nlohmann::json box_json(const BBox& box) {
  return {{"min", {box.min.x, box.min.y, box.min.z}},
          {"max", {box.max.x, box.max.y, box.max.z}},
          {"diagonal", box.diagonal()}};
}

void print_json(const std::string& spec, const LoadedAnimation& loaded) {
  const Animation& animation = loaded.animation;
  const MotionStats motion = animation.motion_stats();
  nlohmann::json keyframe_bounds = nlohmann::json::array();
  for (std::size_t k = 0; k < animation.keyframe_count(); ++k)
    keyframe_bounds.push_back(box_json(animation.keyframe_bounds(k)));
  nlohmann::json info = {
      {"animation", spec},
      {"label", loaded.label},
      {"triangles", animation.triangle_count()},
      {"vertices", animation.vertex_count()},
      {"keyframes", animation.keyframe_count()},
      {"keyframe_pairs", animation.pair_count()},
      {"normals", animation.has_input_normals() ? "input" : "computed"},
      {"view_distance", loaded.view_distance},
      {"bounds", box_json(animation.union_bounds())},
      {"keyframe_bounds", std::move(keyframe_bounds)},
      {"mean_step", motion.mean_step},
      {"max_step", motion.max_step},
  };
  if (!loaded.clips.empty()) {
    info["clips"] = loaded.clips;
    info["clip"] = loaded.clip;
    info["keyframe_times"] = loaded.keyframe_times;
  }
  std::printf("%s\n", info.dump(2).c_str());
}

void print_text(const std::string& spec, const LoadedAnimation& loaded) {
  const Animation& animation = loaded.animation;
  const BBox bounds = animation.union_bounds();
  const MotionStats motion = animation.motion_stats();
  std::printf("animation  %s (%s)\n", loaded.label.c_str(), spec.c_str());
  std::printf("triangles  %zu\n", animation.triangle_count());
  std::printf("vertices   %zu (normals %s)\n", animation.vertex_count(),
              animation.has_input_normals() ? "from the input" : "computed from the positions");
  std::printf("keyframes  %zu (%zu keyframe pairs)\n", animation.keyframe_count(),
              animation.pair_count());
  if (!loaded.clips.empty()) {
    // glTF: every clip of the file, the one played marked; --clip picks another.
    std::printf("clips      %zu:", loaded.clips.size());
    for (std::size_t c = 0; c < loaded.clips.size(); ++c)
      std::printf("%s %zu%s%s%s", c == 0 ? "" : ",", c, loaded.clips[c].empty() ? "" : " ",
                  loaded.clips[c].c_str(), int(c) == loaded.clip ? " (played)" : "");
    std::printf("\n");
    if (!loaded.keyframe_times.empty())
      std::printf("clip time  %.6g to %.6g s over the keyframes\n",
                  double(loaded.keyframe_times.front()), double(loaded.keyframe_times.back()));
  }
  std::printf("bounds     %s  diagonal %.6g\n", format_box(bounds).c_str(),
              double(bounds.diagonal()));
  for (std::size_t k = 0; k < animation.keyframe_count(); ++k)
    std::printf("  keyframe %4zu  %s\n", k, format_box(animation.keyframe_bounds(k)).c_str());
  // Steps as a fraction of the diagonal: how much the keyframe-pair trees' boxes must grow.
  std::printf("motion     mean vertex step %.4f%% of the diagonal, max %.4f%%\n",
              100.0 * motion.mean_step, 100.0 * motion.max_step);
}

void run_info(const InfoOptions& options) {
  const LoadedAnimation loaded = take(load_animation(options.animation, options.load));
  if (options.json)
    print_json(options.animation, loaded);
  else
    print_text(options.animation, loaded);
}

void add_info(CLI::App& app) {
  auto options = std::make_shared<InfoOptions>();
  CLI::App* command = app.add_subcommand(
      "info",
      "Print an animation's triangle, vertex and keyframe counts, a glTF file's animation "
      "clips, the bounds of each keyframe and of their union, and how far vertices move between "
      "keyframes (mean and max step as a fraction of the union's diagonal)");
  command->add_option("animation", options->animation, kAnimationHelp)->required();
  add_load_options(*command, options->load);
  command->add_flag("--json", options->json,
                    "Print one JSON object (keys: triangles, vertices, keyframes, bounds, "
                    "keyframe_bounds, mean_step, max_step, ...) instead of text");
  command->callback([options] { run_info(*options); });
}

const CommandRegistration registration(10, add_info);

}  // namespace

}  // namespace bihrt::cli
