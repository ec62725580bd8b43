// Tests of the bihrt executable itself (info, export, error handling), run as a user would.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "bihrt/builtin/builtin_animations.hpp"
#include "bihrt/io/animation_source.hpp"
#include "cli_runner.hpp"
#include "temp_dir.hpp"

namespace bihrt {
namespace {

namespace fs = std::filesystem;

using test::CliRun;
using test::expect_user_error;
using test::run_cli;

std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    names.push_back(fs::relative(entry.path(), dir).string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(Cli, InfoJsonHasTheCountsAndMotionOfTheAnimation) {
  const test::TempDir dir;
  const CliRun run = run_cli(dir, {"info", "builtin:doll", "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json info = nlohmann::json::parse(run.out);
  auto doll = make_builtin_animation("doll");
  ASSERT_TRUE(doll) << doll.error().message;
  EXPECT_EQ(info.at("triangles").get<std::size_t>(), doll->triangle_count());
  EXPECT_EQ(info.at("vertices").get<std::size_t>(), doll->vertex_count());
  EXPECT_EQ(info.at("keyframes").get<std::size_t>(), doll->keyframe_count());
  EXPECT_EQ(info.at("keyframes").get<std::size_t>(), find_builtin_animation("doll")->keyframes);
  const MotionStats motion = doll->motion_stats();
  EXPECT_DOUBLE_EQ(info.at("mean_step").get<double>(), motion.mean_step);
  EXPECT_DOUBLE_EQ(info.at("max_step").get<double>(), motion.max_step);
  EXPECT_LE(info.at("mean_step").get<double>(), info.at("max_step").get<double>());
  ASSERT_EQ(info.at("keyframe_bounds").size(), doll->keyframe_count());
  // The union's box holds every keyframe's box.
  for (const auto& box : info.at("keyframe_bounds"))
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_GE(box.at("min")[axis].get<float>(), info.at("bounds").at("min")[axis].get<float>());
      EXPECT_LE(box.at("max")[axis].get<float>(), info.at("bounds").at("max")[axis].get<float>());
    }
  EXPECT_TRUE(run.err.empty()) << run.err;
}

TEST(Cli, InfoTextNamesTheCounts) {
  const test::TempDir dir;
  const CliRun run = run_cli(dir, {"info", "builtin:hand"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  auto hand = make_builtin_animation("hand");
  ASSERT_TRUE(hand);
  EXPECT_NE(run.out.find("triangles  " + std::to_string(hand->triangle_count())), std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("keyframes  " + std::to_string(hand->keyframe_count())), std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("mean vertex step"), std::string::npos) << run.out;
}

TEST(Cli, HelpExplainsHowToNameAnAnimation) {
  const test::TempDir dir;
  for (const char* command : {"info", "export"}) {
    const CliRun run = run_cli(dir, {command, "--help"});
    EXPECT_EQ(run.exit_code, 0) << command;
    EXPECT_NE(run.out.find("builtin:NAME"), std::string::npos) << run.out;
    EXPECT_NE(run.out.find("hand_%02d.obj"), std::string::npos) << run.out;
  }
}

TEST(Cli, EveryHelpIsPrintableText) {
  // A choice option's help once listed its enum values as raw bytes (control characters).
  const test::TempDir dir;
  for (const char* command : {"info", "export", "stats", "trace", "render", "bench", "view"}) {
    const CliRun run = run_cli(dir, {command, "--help"});
    EXPECT_EQ(run.exit_code, 0) << command;
    const auto control = std::find_if(run.out.begin(), run.out.end(), [](char c) {
      return static_cast<unsigned char>(c) < 0x20 && c != '\n';
    });
    EXPECT_EQ(control, run.out.end()) << command << ": a control character in\n" << run.out;
  }
}

TEST(Cli, AChoiceIsNamedInAnyCaseAndABadOneListsTheChoices) {
  const test::TempDir dir;
  expect_user_error(run_cli(dir, {"bench", "--still-parts", "bogus"}),
                    "bogus not in {auto,together,apart}");
  // stats refuses apart by name: so the upper-case spelling was read as apart.
  expect_user_error(run_cli(dir, {"stats", "builtin:doll", "--still-parts", "APART"}),
                    "--still-parts apart");
}

TEST(Cli, ABadFileIsOneErrorLineWithFileAndLine) {
  const test::TempDir dir;
  const fs::path bad = dir.write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 oops\nf 1 2 3\n");
  expect_user_error(run_cli(dir, {"info", bad.string()}), bad.string() + ":3: bad number 'oops'");
  const fs::path missing = dir.path() / "missing.obj";
  expect_user_error(run_cli(dir, {"info", missing.string()}), missing.string() + ": cannot open");
  expect_user_error(run_cli(dir, {"info", "builtin:nothing"}), "nothing");
  expect_user_error(run_cli(dir, {"export", bad.string(), (dir.path() / "out").string()}),
                    bad.string() + ":3:");
  EXPECT_FALSE(fs::exists(dir.path() / "out"));
}

TEST(Cli, ExportedDirectoryLoadsBackAsTheSameAnimation) {
  const test::TempDir dir;
  const fs::path out = dir.path() / "doll";
  const CliRun exported = run_cli(dir, {"export", "builtin:doll", out.string()});
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  auto doll = make_builtin_animation("doll");
  ASSERT_TRUE(doll);
  auto loaded = load_animation(out.string());
  ASSERT_TRUE(loaded) << loaded.error().message;
  EXPECT_EQ(loaded->animation.keyframe_count(), doll->keyframe_count());
  EXPECT_EQ(loaded->animation.triangle_count(), doll->triangle_count());
  const CliRun info = run_cli(dir, {"info", out.string(), "--json"});
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_EQ(nlohmann::json::parse(info.out).at("triangles").get<std::size_t>(),
            doll->triangle_count());
}

TEST(Cli, ExportToAnUnwritablePlaceLeavesNoPartialFile) {
  const test::TempDir dir;
  // Below a regular file, no directory can be made (whoever runs the test).
  const fs::path file = dir.write("plain.txt", "x");
  expect_user_error(run_cli(dir, {"export", "builtin:doll", (file / "out").string()}),
                    (file / "out").string());

  // Keyframe 3's place is taken by a directory: the export fails and takes back what it wrote.
  const fs::path out = dir.path() / "out";
  fs::create_directories(out / "frame_0003.obj");
  expect_user_error(run_cli(dir, {"export", "builtin:doll", out.string()}), "frame_0003.obj");
  EXPECT_EQ(files_in(out), std::vector<std::string>{"frame_0003.obj"});
}

}  // namespace
}  // namespace bihrt
