// bihrt export ANIM OUTDIR: writes an animation as one OBJ per keyframe, e.g. to look at a
// built-in in another tool or to feed it back to bihrt as a directory.
#include <cstdio>
#include <memory>
#include <string>

#include "animation_options.hpp"
#include "bihrt/io/animation_source.hpp"
#include "bihrt/io/obj.hpp"
#include "cli.hpp"

namespace bihrt::cli {

namespace {

struct ExportOptions {
  std::string animation;
  LoadOptions load;
  std::string directory;
};

void run_export(const ExportOptions& options) {
  const LoadedAnimation loaded = take(load_animation(options.animation, options.load));
  const Animation& animation = loaded.animation;
  take(write_obj_sequence(animation, options.directory));
  std::printf("wrote %zu keyframes (%zu triangles, %zu vertices) to %s/%s .. %s\n",
              animation.keyframe_count(), animation.triangle_count(), animation.vertex_count(),
              options.directory.c_str(), obj_sequence_file_name(0).c_str(),
              obj_sequence_file_name(animation.keyframe_count() - 1).c_str());
}

void add_export(CLI::App& app) {
  auto options = std::make_shared<ExportOptions>();
  CLI::App* command = app.add_subcommand(
      "export",
      "Write an animation as OBJ keyframes OUTDIR/frame_0000.obj, frame_0001.obj, ... (positions "
      "exact to the bit; loading OUTDIR back gives the same animation). A failed export leaves "
      "no partial file behind");
  command->add_option("animation", options->animation, kAnimationHelp)->required();
  add_load_options(*command, options->load);
  command->add_option("outdir", options->directory, "Directory to write (created if needed)")
      ->required();
  command->callback([options] { run_export(*options); });
}

const CommandRegistration registration(20, add_export);

}  // namespace

}  // namespace bihrt::cli
