// The options of every command that loads an animation: which glTF clip, how to sample it, and
// the memory an input may claim. Defined once here, added to each such command beside its
// animation argument.
#pragma once

#include <CLI/CLI.hpp>

#include "bihrt/io/load_options.hpp"

namespace bihrt::cli {

/// Adds --clip, --keyframes and --max-load-mb to a command that loads animations.
void add_load_options(CLI::App& command, LoadOptions& options);

}  // namespace bihrt::cli
