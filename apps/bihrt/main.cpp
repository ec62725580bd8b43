// bihrt: ray tracing keyframe-animated triangle meshes with Bounding Interval Hierarchies.
// Each command is in its own cmd_*.cpp and registers itself (see cli.hpp).
#include <algorithm>
#include <cstdio>
#include <exception>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "bihrt/simd/isa.hpp"
#include "cli.hpp"
#include "ranks.hpp"

namespace bihrt::cli {
namespace {

std::vector<std::pair<int, AddCommand>>& registry() {
  static std::vector<std::pair<int, AddCommand>> commands;
  return commands;
}

}  // namespace

CommandRegistration::CommandRegistration(int order, AddCommand add) {
  registry().emplace_back(order, add);
}

void add_registered_commands(CLI::App& app) {
  auto& commands = registry();
  std::sort(commands.begin(), commands.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [order, add] : commands) add(app);
}

namespace {

// Run after parsing, before the command: only render knows how to share its work, and any other
// command would run once in every rank, each writing the same files or timing the same bench.
void refuse_unshared_command(const CLI::App& app) {
  if (ranks().count() <= 1 || app.get_subcommands().empty()) return;
  const std::string name = app.get_subcommands().front()->get_name();
  if (name == "render") return;
  throw UserError("'" + name + "' runs as one process: only 'render' shares its work among the " +
                  std::to_string(ranks().count()) + " processes of mpirun");
}

// An error that every rank meets alike is printed once, by rank 0.
int user_error(const char* message) {
  if (prints_for_all_ranks()) std::fprintf(stderr, "bihrt: error: %s\n", message);
  return 2;
}

}  // namespace

}  // namespace bihrt::cli

int main(int argc, char** argv) {
  const bihrt::cli::RanksScope ranks_scope(argc, argv);
  CLI::App app{
      "bihrt: ray trace keyframe-animated triangle meshes with Bounding Interval Hierarchies.\n"
      "Strategies: eager (rebuild every frame), lazy (build nodes on first visit), precomputed\n"
      "(one tree per keyframe pair over the union of both keyframes' boxes).\n"
      "Rays are traced in 16-lane (AVX-512) or 8-lane (AVX2) packets where the CPU has them;\n"
      "BIHRT_ISA=scalar|avx2|avx512 in the environment forces one path.\n"
      "Run 'bihrt COMMAND --help' for a command's options.",
      "bihrt"};
  // At most one command; that there is one is checked after parsing, so that a mistyped command
  // is reported by name ("not expected: rendr") rather than as a missing one.
  app.require_subcommand(0, 1);
  app.set_help_all_flag("--help-all", "Show the help of every command");
  bihrt::cli::add_registered_commands(app);
  app.parse_complete_callback([&app] { bihrt::cli::refuse_unshared_command(app); });
  // --help is printed once too.
  std::ostringstream unprinted;
  std::ostream& out = bihrt::cli::prints_for_all_ranks() ? std::cout : unprinted;
  std::ostream& err = bihrt::cli::prints_for_all_ranks() ? std::cerr : unprinted;
  try {
    if (const auto refusal = bihrt::cli::launch_refusal()) throw bihrt::cli::UserError(*refusal);
    // A BIHRT_ISA this build or CPU cannot honour is the user's mistake, not a silent fallback.
    const bihrt::Result<bihrt::Isa> isa = bihrt::isa_from_environment();
    if (!isa) throw bihrt::cli::UserError(isa.error().message);
    bihrt::set_active_isa(*isa);
    app.parse(argc, argv);
    if (app.get_subcommands().empty())
      throw bihrt::cli::UserError("a command is required; run 'bihrt --help' for the list");
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e, out, err);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e, out, err);
  } catch (const CLI::ParseError& e) {
    return bihrt::cli::user_error(e.what());
  } catch (const bihrt::cli::UserError& e) {
    return bihrt::cli::user_error(e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bihrt: internal error: %s\n", e.what());
    // One rank's own failure, which the others would wait for forever.
    if (bihrt::cli::ranks().count() > 1) bihrt::cli::ranks().abort_all(1);
    return 1;
  }
  return 0;
}
