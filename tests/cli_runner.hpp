// Running the real bihrt executable (BIHRT_CLI_PATH, set by tests/CMakeLists.txt) as a user
// would, with its exit code, stdout and stderr captured, for the tests of the command-line tool.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "temp_dir.hpp"

namespace bihrt::test {

struct CliRun {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Appends `arg` to a shell command line, single-quoted.
inline void append_quoted(std::string& command, const std::string& arg) {
  command.push_back('\'');
  for (char c : arg) {
    if (c == '\'')
      command.append("'\\''");
    else
      command.push_back(c);
  }
  command.push_back('\'');
}

/// Runs `bihrt ARGS...` with stdout and stderr captured in files of `dir`; `launcher` (mpirun
/// and its options, env and its variables) comes first on the command line.
inline CliRun run_cli(const TempDir& dir, const std::vector<std::string>& args,
                      const std::vector<std::string>& launcher = {}) {
  const std::filesystem::path out = dir.path() / "stdout.txt", err = dir.path() / "stderr.txt";
  std::string command;
  for (const std::string& word : launcher) {
    append_quoted(command, word);
    command.push_back(' ');
  }
  append_quoted(command, BIHRT_CLI_PATH);
  for (const std::string& arg : args) {
    command.push_back(' ');
    append_quoted(command, arg);
  }
  command.append(" >");
  append_quoted(command, out.string());
  command.append(" 2>");
  append_quoted(command, err.string());
  const int status = std::system(command.c_str());
  CliRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = read_text(out);
  run.err = read_text(err);
  return run;
}

/// A user error is one line "bihrt: error: ..." on stderr and exit code 2.
inline void expect_user_error(const CliRun& run, const std::string& expected_part) {
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_EQ(run.err.rfind("bihrt: error: ", 0), 0u) << run.err;
  ASSERT_FALSE(run.err.empty());
  EXPECT_EQ(run.err.back(), '\n');
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_NE(run.err.find(expected_part), std::string::npos) << run.err;
}

}  // namespace bihrt::test
