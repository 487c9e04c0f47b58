#pragma once
// Running another program (gnuplot, a browser, a job runner) WITHOUT a shell.
//
// Rule: demla never builds a shell command line. A program is started by posix_spawn with
// its arguments as a vector (no quoting, no word splitting, no globbing), so a folder or
// file name can hold any character, apostrophes and semicolons included, and is never run
// as a command. The working directory and the output log are set by the spawn itself.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace demla::compare {

// Where a program of that name is on PATH (as a shell would find it), or nothing.
// A name holding '/' is taken as a path and returned when it is an executable file.
std::optional<std::filesystem::path> find_program(std::string_view name);

struct ProcessOptions {
  std::filesystem::path working_dir;  // empty: the caller's working directory
  std::filesystem::path output_log;   // empty: inherit stdout and stderr; else both go there (truncated)
  std::filesystem::path stdout_file;  // empty: as output_log; else stdout alone goes here (truncated)
  std::filesystem::path stderr_file;  // empty: as output_log; else stderr alone goes here (truncated)
  std::vector<std::string> env_set;   // extra "NAME=VALUE" entries; they replace same-named ones
};

struct ProcessResult {
  bool started = false;   // false: the program could not be started (error says why)
  int exit_code = -1;     // the program's exit status when it exited normally
  int signal = 0;         // the signal that ended it, if one did
  std::string error;      // why it could not start, or empty
  bool ok() const { return started && signal == 0 && exit_code == 0; }
};

// Runs argv[0] (looked up on PATH unless it holds '/') with argv[1..] as its arguments and
// waits for it. Throws std::invalid_argument for an empty argv.
ProcessResult run_program(const std::vector<std::string>& argv, const ProcessOptions& options = {});

}  // namespace demla::compare
