#include "animation_options.hpp"

#include <cstdint>

namespace bihrt::cli {

void add_load_options(CLI::App& command, LoadOptions& options) {
  command.add_option("--clip", options.clip,
                     "glTF: the animation to play, by name or index (default: the first; "
                     "'bihrt info' lists them)");
  command
      .add_option("--keyframes", options.keyframes,
                  "glTF: sample the clip at N evenly spaced times (default: at its own key "
                  "times)")
      ->check(CLI::Range(std::size_t(1), std::size_t(1) << 24));
  // The limit in MiB, stored in bytes.
  command
      .add_option_function<std::uint64_t>(
          "--max-load-mb", [&options](std::uint64_t value) { options.max_bytes = value << 20; },
          "Refuse a glTF, MD2 or MD3 input whose data would need more than this many MiB "
          "(default " +
              std::to_string(kDefaultMaxLoadBytes >> 20) + ")")
      ->check(CLI::Range(std::uint64_t(1), std::uint64_t(1) << 30));
}

}  // namespace bihrt::cli
