// run_program / find_program: a program runs with its arguments verbatim (no shell), in the
// working directory asked for, its output in the log; a missing program or folder is an
// error result, never a thrown shell failure.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "demla/compare/process.hpp"
#include "demla_test/files.hpp"
#include "demla_test/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using demla::compare::find_program;
using demla::compare::ProcessOptions;
using demla::compare::run_program;

using demla::test::slurp;

TEST(Process, FindsProgramsOnPathAndNotOthers) {
  ASSERT_TRUE(find_program("sh").has_value());
  EXPECT_TRUE(fs::exists(*find_program("sh")));
  EXPECT_FALSE(find_program("demla-no-such-program-xyz").has_value());
  EXPECT_FALSE(find_program("").has_value());
}

TEST(Process, ArgumentsReachTheProgramVerbatim) {
  // A shell would run `touch` here; run_program hands the string to printf as data.
  const fs::path dir = demla::test::scratch_dir("process", "verbatim");
  const fs::path marker = dir / "PWNED";
  const std::string evil = "x'; touch " + marker.string() + "; echo '$(id)`id`*";
  ProcessOptions o;
  o.output_log = dir / "log";
  const auto r = run_program({"printf", "%s", evil}, o);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(slurp(dir / "log"), evil);
  EXPECT_FALSE(fs::exists(marker));
}

TEST(Process, RunsInTheWorkingDirectoryAskedForEvenWithQuotesInItsName) {
  const fs::path dir = demla::test::scratch_dir("process", "cwd") / "O'Brien; rm -rf x";
  fs::create_directories(dir);
  ProcessOptions o;
  o.working_dir = dir;
  o.output_log = dir / "pwd.log";
  const auto r = run_program({"pwd", "-P"}, o);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(fs::path(slurp(dir / "pwd.log").substr(0, slurp(dir / "pwd.log").size() - 1)),
            fs::canonical(dir));
}

TEST(Process, ExitCodeStdoutStderrAndEnvironment) {
  const fs::path dir = demla::test::scratch_dir("process", "codes");
  ProcessOptions o;
  o.stdout_file = dir / "out";
  o.stderr_file = dir / "err";
  o.env_set = {"DEMLA_PROCESS_TEST=hello"};
  const auto r = run_program({"sh", "-c", "echo \"$DEMLA_PROCESS_TEST\"; echo oops >&2; exit 3"}, o);
  ASSERT_TRUE(r.started) << r.error;
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(slurp(dir / "out"), "hello\n");
  EXPECT_EQ(slurp(dir / "err"), "oops\n");
}

// A program started gets stdin, stdout and stderr only: no descriptor of ours (an open run
// file holds an HDF5 lock, which a child still running would otherwise keep, so that
// reopening the run file failed with "unable to lock file").
TEST(Process, TheProgramInheritsNoOtherDescriptors) {
  const fs::path dir = demla::test::scratch_dir("process", "fds");
  const int opened = ::open((dir / "held").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);  // no O_CLOEXEC
  ASSERT_GE(opened, 0);
  const int held = ::fcntl(opened, F_DUPFD, 50);  // a number no program opens by itself
  ::close(opened);
  ASSERT_GE(held, 50);
  ProcessOptions o;
  o.output_log = dir / "fds.log";
  const auto r = run_program({"sh", "-c", "ls /proc/self/fd"}, o);
  ::close(held);
  ASSERT_TRUE(r.ok()) << r.error;
  std::istringstream in(slurp(dir / "fds.log"));
  std::vector<int> fds;
  for (std::string line; std::getline(in, line);) fds.push_back(std::stoi(line));
  EXPECT_EQ(std::count(fds.begin(), fds.end(), held), 0) << slurp(dir / "fds.log");
  EXPECT_EQ(std::count_if(fds.begin(), fds.end(), [](int f) { return f >= 10; }), 0) << slurp(dir / "fds.log");
}

TEST(Process, MissingProgramOrFolderIsAnErrorResult) {
  const auto missing = run_program({"demla-no-such-program-xyz"});
  EXPECT_FALSE(missing.started);
  EXPECT_NE(missing.error.find("not found"), std::string::npos) << missing.error;

  ProcessOptions o;
  o.working_dir = demla::test::scratch_dir("process", "nofolder") / "does-not-exist";
  const auto r = run_program({"true"}, o);
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(r.error.empty());
  EXPECT_THROW(run_program({}), std::invalid_argument);
}

}  // namespace
