#include "strategy_options.hpp"

#include <cmath>
#include <cstdio>

#include "bihrt/bih/temporal_sah.hpp"
#include "bihrt/bih/traversal.hpp"
#include "bihrt/render/renderer.hpp"
#include "bihrt/strategies.hpp"
#include "cli.hpp"
#if BIHRT_WITH_EMBREE
#include "bihrt/embree/embree_strategies.hpp"
#endif

namespace bihrt::cli {

std::vector<std::string> all_strategy_names() {
  std::vector<std::string> names;
  for (std::string_view n : strategy_names()) names.emplace_back(n);
#if BIHRT_WITH_EMBREE
  for (std::string_view n : embree_strategy_names()) names.emplace_back(n);
#endif
  return names;
}

void add_strategy_options(CLI::App& command, StrategyOptions& options, bool with_strategy) {
  if (with_strategy) {
    std::string known;
    for (const std::string& n : all_strategy_names()) known += (known.empty() ? "" : ", ") + n;
    command
        .add_option("-s,--strategy", options.strategy,
                    "How the acceleration structure follows the animation: " + known +
                        ". eager rebuilds the BIH every frame, lazy builds a node when a ray "
                        "first reaches it, refit refits eager's tree to each frame and rebuilds "
                        "it once it has loosened, precomputed builds one tree per keyframe pair "
                        "once (precomputed-sah: with SAH splits), auto serves each frame with "
                        "eager, refit, lazy or precomputed-sah, whichever its measurements "
                        "predict cheaper")
        ->check(CLI::IsMember(all_strategy_names()))
        ->capture_default_str();
  }
  command
      .add_option("--leaf-size", options.bih.max_leaf_size,
                  "Most triangles in a BIH leaf, in the trees built by the global heuristic "
                  "(eager, lazy, refit, precomputed). Default: 16 where packets trace the rays "
                  "(AVX2, AVX-512), 4 on the scalar path (BIHRT_ISA=scalar)")
      ->check(CLI::Range(1u, 64u))
      ->capture_default_str();
  command
      .add_option("--sah-leaf-size", options.bih.sah_max_leaf_size,
                  "Most triangles in a leaf of the trees built once by the SAH (precomputed-sah, "
                  "the still parts' tree), which makes one only where no split pays")
      ->check(CLI::Range(1u, 64u))
      ->capture_default_str();
  command
      .add_option("--max-depth", options.bih.max_depth,
                  "Deepest BIH level; deeper nodes become leaves")
      ->check(CLI::Range(1u, kMaxTraversalDepth - 1))
      ->capture_default_str();
  command
      .add_option(
          "--max-cuts", options.bih.cuts.max_cuts_per_node,
          "Most empty-space cuts above one BIH node (eager, refit, lazy, precomputed); 0: none")
      ->check(CLI::Range(0u, 6u))
      ->capture_default_str();
  command
      .add_option("--cut-overhang", options.bih.cuts.min_overhang,
                  "Cut a side of a node's box that overhangs its triangles by more than this "
                  "fraction of the box")
      ->check(CLI::Range(0.0f, 1.0f))
      ->capture_default_str();
  command
      .add_option("--cut-min-size", options.bih.cuts.min_triangles,
                  "Only nodes of at least this many triangles get empty-space cuts. Default: "
                  "one more than the default --leaf-size, so that the nodes that split get them "
                  "and the leaves do not")
      ->check(CLI::Range(1u, 1u << 20))
      ->capture_default_str();
  command
      .add_option("--cut-min-rays", options.bih.cuts.min_rays_per_triangle,
                  "eager: cut a frame's tree only when the frame before traced at least this "
                  "many rays per triangle (or none, as a first frame), since below that the cuts "
                  "cost more than they save; 0: every frame")
      ->check(CLI::Range(0u, 1u << 20))
      ->capture_default_str();
  command
      .add_option("--temporal-sah", options.bih.temporal_sah_samples,
                  "precomputed-sah: choose each split by its cost averaged over this many times "
                  "of the keyframe pair (the temporal SAH of Bittner & Meister 2015; 3: t = 0, "
                  "0.5 and 1), its clip planes blended to each time as rays see them, instead of "
                  "by the union of each triangle's boxes over the pair. Costs build "
                  "time once, never hits. 0: the union boxes")
      ->check(CLI::Range(0u, kMaxTemporalSahSamples))
      ->capture_default_str();
  // A string checked against the names, as --still-parts is below: CLI11's mapping would
  // list "auto" by its value.
  command
      .add_option_function<std::string>(
          "--sub-intervals",
          [&options](const std::string& count) {
            options.bih.sub_intervals =
                count == "auto" ? kAutoSubIntervals : std::uint32_t(std::stoul(count));
          },
          "precomputed, precomputed-sah: trees per keyframe pair, each built over an equal "
          "part of the pair's time, so that triangles that move far stretch each tree over "
          "a fraction of their path; the ray's time picks the tree. 1, 2, 4, 8, or auto: per "
          "pair, doubled from 1 while that lowers the trees' SAH cost, averaged over the "
          "pair, by 10% or more (the candidates cost build time). More trees, more memory "
          "and build time; the same hits")
      ->transform(CLI::IsMember({"1", "2", "4", "8", "auto"}, CLI::ignore_case))
      ->default_str("1");
  // A string option checked against the names rather than CLI11's enum mapping, which would
  // describe the choices (in --help and in its error) by the enum's values, small integers
  // printed as control characters.
  command
      .add_option_function<std::string>(
          "--still-parts",
          [&options](const std::string& name) {
            options.bih.still_parts = name == "apart"      ? StillParts::kApart
                                      : name == "together" ? StillParts::kTogether
                                                           : StillParts::kAuto;
          },
          "Triangles that do not move in any keyframe: apart (in one tree built once, "
          "the strategy following only the moving ones), together (the strategy "
          "follows the whole mesh), or auto (apart when at least half are still). "
          "Embree's strategies always take the whole mesh")
      ->transform(CLI::IsMember({"auto", "together", "apart"}, CLI::ignore_case))
      ->default_str("auto");
}

void check_time_in_animation(float time, const Animation& animation) {
  // Written so that NaN fails too: it is neither inside nor outside by < and >.
  if (time >= 0.0f && time <= animation.duration()) return;
  char text[160];
  std::snprintf(text, sizeof text, "--time %g is outside the animation, [0, %g] (%zu keyframes)",
                double(time), double(animation.duration()), animation.keyframe_count());
  throw UserError(text);
}

bool traces_own_time(const std::string& name) {
  static const Animation triangle =
      Animation::create({{0, 1, 2}}, {{Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}}}).value();
  return make_any_strategy(name, triangle, BihConfig{})->traces_own_time();
}

std::string own_time_strategy_names() {
  std::string names;
  for (const std::string& name : all_strategy_names())
    if (traces_own_time(name)) names += (names.empty() ? "" : ", ") + name;
  return names;
}

void check_motion_blur_options(float shutter, int samples) {
  if (!(shutter >= 0.0f && std::isfinite(shutter)))
    throw UserError("--shutter must be a time of 0 or more keyframes");
  if (samples < 1 || samples > kMaxSamplesPerPixel)
    throw UserError("--spp must be from 1 to " + std::to_string(kMaxSamplesPerPixel));
}

std::unique_ptr<Strategy> make_any_strategy(const std::string& name, const Animation& animation,
                                            const BihConfig& config) {
#if BIHRT_WITH_EMBREE
  for (std::string_view n : embree_strategy_names())
    if (n == name) return take(make_embree_strategy(name, animation));
#endif
  return take(make_strategy(name, animation, config));
}

}  // namespace bihrt::cli
