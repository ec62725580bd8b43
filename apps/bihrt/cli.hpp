// Shared pieces of the bihrt command-line tool: how a command registers itself and how a
// user's mistake becomes the one-line "bihrt: error: ..." with exit code 2.
#pragma once

#include <CLI/CLI.hpp>
#include <stdexcept>
#include <string>

#include "bihrt/result.hpp"

namespace bihrt::cli {

/// A mistake of the user's (bad file, bad flag value). main() prints it as one line and
/// exits with code 2; the command's output files are not left half written.
struct UserError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The value of a library Result, or a UserError carrying its message.
template <class T>
T take(Result<T> result) {
  if (!result) throw UserError(result.error().message);
  return std::move(result).value();
}
inline void take(Result<void> result) {
  if (!result) throw UserError(result.error().message);
}

/// Each command lives in its own file and registers itself with one of these at namespace
/// scope; `order` fixes where it appears in --help (info 10, export 20, ..., view 70).
using AddCommand = void (*)(CLI::App& app);
struct CommandRegistration {
  CommandRegistration(int order, AddCommand add);
};

/// Adds every registered command to the app, in order.
void add_registered_commands(CLI::App& app);

/// The help text that explains how to name an animation, shared by every command taking one.
inline constexpr const char* kAnimationHelp =
    "Animation: builtin:NAME (doll, hand, ben, fairy), a directory of OBJ keyframes, a printf "
    "pattern such as hand_%02d.obj, or a model file (.obj, .gltf, .glb, .md2, .md3)";

}  // namespace bihrt::cli
