// `bihrt render` under mpirun, run as a user would: the frames, or one frame's tiles, shared
// among 2 and 3 ranks give the files of a one-process run byte for byte, and a mistake, met by
// every rank or by one, is printed once and fails them all. In a build without MPI: that the
// tool refuses to run as one of several ranks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "temp_dir.hpp"

namespace bihrt {
namespace {

namespace fs = std::filesystem;

using test::CliRun;
using test::run_cli;

#if BIHRT_WITH_MPI

// How many times `part` occurs in `text`.
std::size_t occurrences(const std::string& text, const std::string& part) {
  std::size_t count = 0;
  for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1))
    ++count;
  return count;
}

// How many lines of `text` start with "bihrt: error: " (mpirun adds lines of its own when a
// rank fails).
std::size_t error_lines(const std::string& text) {
  return occurrences("\n" + text, "\nbihrt: error: ");
}

// Small frames on one thread per rank: 3 ranks share this machine's two cores.
const std::vector<std::string> kDoll = {
    "render", "builtin:doll", "--size", "64x64", "--threads", "1", "--shadows",
};

class MpiRender : public ::testing::Test {
 protected:
  void SetUp() override {
    if (fs::exists(BIHRT_MPIEXEC)) return;
    // CI installs OpenMPI (scripts/setup.sh): there, a missing mpirun is a broken set-up.
    if (std::getenv("CI") != nullptr) FAIL() << "no mpirun (" << BIHRT_MPIEXEC << ") under CI";
    GTEST_SKIP() << "no mpirun (" << BIHRT_MPIEXEC << "); install openmpi-bin";
  }

  // mpirun as these tests need it on one machine, in a container: as root, more ranks than
  // cores, no rank bound to a core (mpirun binds up to 2 ranks, and a bound rank waits for
  // its core while other tests run there), and the ranks talking over shared memory alone.
  // (mpirun itself needs the loopback interface at least.)
  static std::vector<std::string> mpirun(int ranks) {
    return {BIHRT_MPIEXEC,
            "--allow-run-as-root",
            "--oversubscribe",
            "--bind-to",
            "none",
            "--mca",
            "btl",
            "self,vader",
            "-np",
            std::to_string(ranks)};
  }

  static std::vector<std::string> with(std::vector<std::string> args,
                                       const std::vector<std::string>& more) {
    args.insert(args.end(), more.begin(), more.end());
    return args;
  }
};

void expect_same_files(const fs::path& expected, const fs::path& got) {
  const std::vector<std::string> names = test::files_in(expected);
  ASSERT_FALSE(names.empty());
  ASSERT_EQ(test::files_in(got), names);
  for (const std::string& name : names)
    EXPECT_TRUE(test::read_text(got / name) == test::read_text(expected / name)) << name;
}

TEST_F(MpiRender, FramesSharedAmongRanksAreTheFilesOfOneProcess) {
  const test::TempDir dir;
  // 5 frames: 3 ranks get 2, 2 and 1 of them.
  const std::vector<std::string> frames = with(kDoll, {"--frames", "5"});
  const fs::path alone = dir.path() / "alone";
  const CliRun one = run_cli(dir, with(frames, {"--out", (alone / "f_%02d.png").string()}));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  for (const int ranks : {2, 3}) {
    SCOPED_TRACE(std::to_string(ranks) + " ranks");
    const fs::path shared = dir.path() / ("ranks" + std::to_string(ranks));
    const CliRun run =
        run_cli(dir, with(frames, {"--out", (shared / "f_%02d.png").string()}), mpirun(ranks));
    ASSERT_EQ(run.exit_code, 0) << run.err;
    expect_same_files(alone, shared);
    // One summary, by rank 0, for every rank's frames.
    EXPECT_EQ(std::count(run.out.begin(), run.out.end(), '\n'), 1) << run.out;
    EXPECT_NE(run.out.find("5 frames"), std::string::npos) << run.out;
    EXPECT_NE(run.out.find("on " + std::to_string(ranks) + " processes"), std::string::npos)
        << run.out;
    // One progress bar, drawn by rank 0, that ends at every rank's frames.
    EXPECT_NE(run.err.find("5/5 frames"), std::string::npos) << run.err;
  }
}

TEST_F(MpiRender, TilesOfOneFrameSharedAmongRanksAreTheImageOfOneProcess) {
  const test::TempDir dir;
  const std::vector<std::string> sharp = {"--time", "2.5", "--ao", "2"};
  const std::vector<std::string> blurred = {"--time",    "1.5", "-s",    "precomputed",
                                            "--shutter", "0.5", "--spp", "2"};
  for (const std::vector<std::string>& options : {sharp, blurred}) {
    const std::vector<std::string> frame = with(kDoll, options);
    const fs::path alone = dir.path() / "alone", shared = dir.path() / "shared";
    fs::remove_all(alone);
    const CliRun one = run_cli(dir, with(frame, {"--out", (alone / "doll.png").string()}));
    ASSERT_EQ(one.exit_code, 0) << one.err;
    for (const int ranks : {2, 3}) {
      SCOPED_TRACE(std::to_string(ranks) + " ranks, " + (&options == &sharp ? "sharp" : "blurred"));
      fs::remove_all(shared);
      const CliRun run =
          run_cli(dir, with(frame, {"--out", (shared / "doll.png").string()}), mpirun(ranks));
      ASSERT_EQ(run.exit_code, 0) << run.err;
      expect_same_files(alone, shared);
      EXPECT_EQ(std::count(run.out.begin(), run.out.end(), '\n'), 1) << run.out;
    }
  }
}

TEST_F(MpiRender, RankZeroEncodesTheVideoOfEveryRanksFrames) {
  const test::TempDir dir;
  const fs::path video = dir.path() / "doll.mp4";
  const CliRun run =
      run_cli(dir,
              with(kDoll, {"--frames", "4", "--out", (dir.path() / "f_%02d.png").string(),
                           "--video", video.string()}),
              mpirun(2));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_GT(fs::file_size(video), 0u);
  EXPECT_EQ(std::count(run.out.begin(), run.out.end(), '\n'), 2) << run.out;
}

TEST_F(MpiRender, AMistakeOfEveryRankIsPrintedOnceAndWritesNothing) {
  const test::TempDir dir;
  const fs::path out = dir.path() / "out";
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"render", "builtin:nothing", "--frames", "3", "--out",
                                 (out / "f_%02d.png").string()},
        std::vector<std::string>{"render", "builtin:doll", "--size", "64x0", "--out",
                                 (out / "doll.png").string()},
        std::vector<std::string>{"render", "builtin:doll", "--no-such-flag"}}) {
    const CliRun run = run_cli(dir, args, mpirun(2));
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_EQ(error_lines(run.err), 1u) << run.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST_F(MpiRender, AFrameThatOneRankCannotWriteStopsEveryRank) {
  const test::TempDir dir;
  // Frame 1 is rank 1's first of 2, and a directory has taken its place: rank 1 fails at once,
  // and rank 0 stops long before the last of its 20 frames.
  const fs::path out = dir.path() / "out";
  fs::create_directories(out / "f_01.png");
  const CliRun run = run_cli(
      dir, with(kDoll, {"--ao", "2", "--frames", "40", "--out", (out / "f_%02d.png").string()}),
      mpirun(2));
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_EQ(error_lines(run.err), 1u) << run.err;
  EXPECT_NE(run.err.find("f_01.png"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(out / "f_38.png"));
  // Rank 0's first frames, none of rank 1's, no file half written.
  for (const std::string& name : test::files_in(out)) {
    ASSERT_TRUE(name.size() == 8 && name.starts_with("f_") && name.ends_with(".png")) << name;
    const int frame = std::stoi(name.substr(2, 2));
    EXPECT_TRUE(frame == 1 || frame % 2 == 0) << name;
  }
}

TEST_F(MpiRender, HelpIsPrintedOnce) {
  const test::TempDir dir;
  const CliRun run = run_cli(dir, {"render", "--help"}, mpirun(2));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(occurrences(run.out, "Usage:"), 1u) << run.out;
  EXPECT_NE(run.out.find("mpirun"), std::string::npos) << run.out;
}

TEST_F(MpiRender, OtherCommandsRefuseToRunInEveryRank) {
  const test::TempDir dir;
  const CliRun run =
      run_cli(dir, {"export", "builtin:doll", (dir.path() / "out").string()}, mpirun(2));
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_EQ(error_lines(run.err), 1u) << run.err;
  EXPECT_NE(run.err.find("'export' runs as one process"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir.path() / "out"));
}

#else

// What OpenMPI's mpirun tells each of its processes, without mpirun.
std::vector<std::string> launched_as(int rank, int ranks) {
  return {"env", "OMPI_COMM_WORLD_RANK=" + std::to_string(rank),
          "OMPI_COMM_WORLD_SIZE=" + std::to_string(ranks)};
}

TEST(MpiRender, ABuildWithoutMpiRefusesToRunAsOneOfSeveralRanks) {
  const test::TempDir dir;
  const std::vector<std::string> render = {
      "render", "builtin:doll", "--size", "16x16", "--out", (dir.path() / "doll.png").string()};
  test::expect_user_error(run_cli(dir, render, launched_as(0, 2)), "built without MPI");
  // The other ranks fail alike, and quietly: rank 0 has said why.
  const CliRun other = run_cli(dir, render, launched_as(1, 2));
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_EQ(other.err, "");
  EXPECT_FALSE(fs::exists(dir.path() / "doll.png"));
  // One rank is one process.
  EXPECT_EQ(run_cli(dir, render, launched_as(0, 1)).exit_code, 0);
}

#endif

}  // namespace
}  // namespace bihrt
