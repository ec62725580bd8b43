// Tests of `bihrt view`, run as a user would: in a window on a real X server (Xvfb, started
// here for each test), its --frames N --screenshot picture held against `bihrt render` of the
// same frame and camera, pixel for pixel wherever the panel is not.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <stb/stb_image.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "bihrt/render/image.hpp"
#include "cli_runner.hpp"
#include "temp_dir.hpp"

extern char** environ;

namespace bihrt {
namespace {

namespace fs = std::filesystem;
using test::CliRun;
using test::expect_user_error;
using test::files_in;
using test::run_cli;
using test::TempDir;

TEST(View, BadSettingsAreOneErrorLineAndWriteNothing) {
  const TempDir dir;
  const fs::path shot = dir.path() / "shot.png";
  const auto view = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"view", "builtin:doll"};
    args.insert(args.end(), extra.begin(), extra.end());
    return run_cli(dir, args);
  };
#if BIHRT_WITH_VIEWER
  // Each is found before a window opens, so no display is needed.
  expect_user_error(view({"--size", "10"}), "--size");
  expect_user_error(view({"--window", "0x10"}), "--window");
  expect_user_error(view({"--screenshot", shot.string()}), "--frames");
  expect_user_error(view({"--frames", "0", "--screenshot", shot.string()}), "--frames");
  expect_user_error(view({"--speed", "-1"}), "--speed");
  expect_user_error(view({"--ao", "-1"}), "--ao");
  expect_user_error(view({"--fov", "0"}), "--fov");
  expect_user_error(view({"--time", "99"}), "--time");
  expect_user_error(view({"--strategy", "fastest"}), "fastest");
  expect_user_error(run_cli(dir, {"view", "no/such/dir"}), "no/such/dir");
#else
  // A build without SDL2 or Dear ImGui still has the command, and says what it lacks.
  expect_user_error(view({"--frames", "1", "--screenshot", shot.string()}),
                    "built without the viewer");
#endif
  EXPECT_EQ(files_in(dir.path()), (std::vector<std::string>{"stderr.txt", "stdout.txt"}));
}

#if BIHRT_WITH_VIEWER

/// An X server of its own for one test: Xvfb, which picks a free display and writes its
/// number to a pipe once it accepts connections (-displayfd).
class Xvfb {
 public:
  /// Starts it; std::nullopt with the reason in `why` when it cannot.
  static std::optional<Xvfb> start(std::string& why) {
    int fds[2];
    if (::pipe(fds) != 0) {
      why = "pipe() failed";
      return std::nullopt;
    }
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    std::vector<std::string> args = {"Xvfb",      "-displayfd", std::to_string(fds[1]),
                                     "-screen",   "0",          "1024x768x24",
                                     "-nolisten", "tcp",        "-noreset"};
    std::vector<char*> argv;
    for (std::string& arg : args) argv.push_back(arg.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    const int spawned = ::posix_spawnp(&pid, "Xvfb", &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(fds[1]);
    if (spawned != 0) {
      ::close(fds[0]);
      why = "Xvfb is not on PATH (Debian's xvfb package; scripts/setup.sh installs it)";
      return std::nullopt;
    }
    Xvfb server(pid);
    std::string number;
    pollfd ready{fds[0], POLLIN, 0};
    // Ten seconds: it starts in well under one, but this machine may be busy.
    while (::poll(&ready, 1, 10000) == 1) {
      char c = 0;
      if (::read(fds[0], &c, 1) != 1 || c == '\n') break;
      number.push_back(c);
    }
    ::close(fds[0]);
    if (number.empty()) {
      why = "Xvfb started but opened no display within 10 s";
      return std::nullopt;
    }
    server.display_ = ":" + number;
    return server;
  }

  Xvfb(Xvfb&& other) noexcept : pid_(other.pid_), display_(std::move(other.display_)) {
    other.pid_ = 0;
  }
  Xvfb& operator=(Xvfb&&) = delete;
  ~Xvfb() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }

  const std::string& display() const { return display_; }

 private:
  explicit Xvfb(pid_t pid) : pid_(pid) {}
  pid_t pid_ = 0;
  std::string display_;
};

// The test's own X server, as DISPLAY of the commands it runs, and SDL told to use it rather
// than a Wayland session the tests may run in. Where none can start, the reason is a
// GTEST_SKIP, except under CI, whose set-up installs Xvfb: there it is a failure.
#define BIHRT_START_XVFB(server)                                              \
  std::string why_no_x;                                                       \
  std::optional<Xvfb> server = Xvfb::start(why_no_x);                         \
  if (!server) {                                                              \
    if (std::getenv("CI") != nullptr) FAIL() << "no X server: " << why_no_x;  \
    GTEST_SKIP() << "no X server can start here, so no window: " << why_no_x; \
  }                                                                           \
  ::setenv("DISPLAY", server->display().c_str(), 1);                          \
  ::setenv("SDL_VIDEODRIVER", "x11", 1)

struct Picture {
  int width = 0, height = 0;
  std::vector<Rgb8> pixels;
  const Rgb8& at(int x, int y) const { return pixels[std::size_t(y) * std::size_t(width) + x]; }
};

Picture read_png(const fs::path& path) {
  Picture picture;
  int channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &picture.width, &picture.height, &channels, 3);
  if (data == nullptr) {
    ADD_FAILURE() << "cannot read " << path;
    return {};
  }
  picture.pixels.resize(std::size_t(picture.width) * std::size_t(picture.height));
  for (std::size_t i = 0; i < picture.pixels.size(); ++i)
    picture.pixels[i] = {data[3 * i], data[3 * i + 1], data[3 * i + 2]};
  stbi_image_free(data);
  return picture;
}

// What view prints after --frames N --screenshot OUT: "N frames with STRATEGY at WxH, the last
// at T=T; per frame: ..." and "OUT: the WxH window after the last frame; panel at X,Y size WxH"
// (or "panel hidden").
struct ShotReport {
  std::string time;
  int panel_x = 0, panel_y = 0, panel_width = 0, panel_height = 0;
  bool panel = false;
};

std::optional<ShotReport> parse_report(const std::string& out) {
  std::smatch match;
  ShotReport report;
  if (!std::regex_search(out, match, std::regex("the last at T=([^;]+);"))) return std::nullopt;
  report.time = match[1];
  if (std::regex_search(out, match, std::regex("panel at (\\d+),(\\d+) size (\\d+)x(\\d+)"))) {
    report.panel = true;
    report.panel_x = std::stoi(match[1]);
    report.panel_y = std::stoi(match[2]);
    report.panel_width = std::stoi(match[3]);
    report.panel_height = std::stoi(match[4]);
  }
  return report;
}

TEST(View, ScreenshotOutsideThePanelEqualsRenderOfTheSameFrame) {
  BIHRT_START_XVFB(xvfb);
  const TempDir dir;
  const fs::path shot = dir.path() / "shots" / "view.png";
  // Three frames of the fixed 30 fps clock at 3 keyframes per second from T = 1: the last at
  // T = 1.2. The window is the render's size, so it shows the render pixel for pixel.
  const CliRun view =
      run_cli(dir, {"view", "builtin:doll", "--size", "720x240", "--window", "720x240", "--time",
                    "1", "--speed", "3", "--frames", "3", "--screenshot", shot.string()});
  ASSERT_EQ(view.exit_code, 0) << view.err;
  const std::optional<ShotReport> report = parse_report(view.out);
  ASSERT_TRUE(report) << view.out;
  EXPECT_NEAR(std::stod(report->time), 1.2, 1e-6);
  ASSERT_TRUE(report->panel) << view.out;
  const fs::path rendered = dir.path() / "render.png";
  const CliRun render = run_cli(dir, {"render", "builtin:doll", "--size", "720x240", "--time",
                                      report->time, "--out", rendered.string()});
  ASSERT_EQ(render.exit_code, 0) << render.err;
  // And a frame a little earlier, to show that the compared pixels do see the animation move.
  const fs::path earlier = dir.path() / "earlier.png";
  ASSERT_EQ(run_cli(dir, {"render", "builtin:doll", "--size", "720x240", "--time", "1", "--out",
                          earlier.string()})
                .exit_code,
            0);

  const Picture window = read_png(shot), frame = read_png(rendered), before = read_png(earlier);
  ASSERT_EQ(window.width, 720);
  ASSERT_EQ(window.height, 240);
  ASSERT_EQ(frame.width, 720);
  ASSERT_EQ(before.width, 720);
  const auto in_panel = [&](int x, int y) {
    return x >= report->panel_x && x < report->panel_x + report->panel_width &&
           y >= report->panel_y && y < report->panel_y + report->panel_height;
  };
  int outside = 0, differ_outside = 0, moved_outside = 0, inside = 0, differ_inside = 0;
  for (int y = 0; y < window.height; ++y)
    for (int x = 0; x < window.width; ++x) {
      const bool same = window.at(x, y) == frame.at(x, y);
      if (in_panel(x, y)) {
        ++inside;
        differ_inside += !same;
      } else {
        ++outside;
        differ_outside += !same;
        moved_outside += !(frame.at(x, y) == before.at(x, y));
      }
    }
  // The panel is drawn, in part of the window only.
  EXPECT_GT(inside, 0);
  EXPECT_GT(differ_inside, inside / 4) << "the panel is missing from the screenshot";
  EXPECT_GT(outside, 720 * 240 / 4);
  EXPECT_EQ(differ_outside, 0) << "of " << outside << " pixels outside the panel";
  EXPECT_GT(moved_outside, 50) << "the compared pixels do not show the doll moving";
}

TEST(View, HiddenPanelShowsTheRenderScaledToTheWindow) {
  BIHRT_START_XVFB(xvfb);
  const TempDir dir;
  const fs::path shot = dir.path() / "view.png";
  // Paused at T = 2.5 through lazy, whose pictures are eager's; the window twice the render.
  const CliRun view =
      run_cli(dir, {"view", "builtin:hand", "--strategy", "lazy", "--size", "96x64", "--window",
                    "192x128", "--time", "2.5", "--paused", "--hide-overlay", "--frames", "2",
                    "--screenshot", shot.string()});
  ASSERT_EQ(view.exit_code, 0) << view.err;
  const std::optional<ShotReport> report = parse_report(view.out);
  ASSERT_TRUE(report) << view.out;
  EXPECT_EQ(report->time, "2.5");
  EXPECT_FALSE(report->panel) << view.out;
  EXPECT_NE(view.out.find("panel hidden"), std::string::npos) << view.out;
  const fs::path rendered = dir.path() / "render.png";
  ASSERT_EQ(run_cli(dir, {"render", "builtin:hand", "--size", "96x64", "--time", "2.5", "--out",
                          rendered.string()})
                .exit_code,
            0);
  const Picture window = read_png(shot), frame = read_png(rendered);
  ASSERT_EQ(window.width, 192);
  ASSERT_EQ(window.height, 128);
  ASSERT_EQ(frame.width, 96);
  ASSERT_EQ(frame.height, 64);
  int differ = 0;
  for (int y = 0; y < window.height; ++y)
    for (int x = 0; x < window.width; ++x) differ += !(window.at(x, y) == frame.at(x / 2, y / 2));
  EXPECT_EQ(differ, 0) << "of " << window.width * window.height << " pixels";
  // The frame is not all background (one colour per row): the hand is in it.
  int hand = 0;
  for (int y = 0; y < frame.height; ++y)
    for (int x = 0; x < frame.width; ++x) hand += !(frame.at(x, y) == frame.at(0, y));
  EXPECT_GT(hand, 96 * 64 / 20);
}

#endif  // BIHRT_WITH_VIEWER

}  // namespace
}  // namespace bihrt
