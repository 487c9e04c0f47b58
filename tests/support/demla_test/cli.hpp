#pragma once
// Runs the built `demla` binary without a shell (arguments verbatim) and captures its exit
// code, stdout and stderr. Needs DEMLA_BINARY (the executable's path) and links
// demla::compare (the process runner).
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "demla/compare/process.hpp"
#include "demla_test/files.hpp"

namespace demla::test {

struct CliRun {
  int code = -1;  // exit code; -1 when it did not start or died by a signal
  std::string out;
  std::string err;
};

// `demla ARGS...`; `prefix` goes before the binary (e.g. {"/usr/bin/env", "PATH=/x"}).
inline CliRun run_demla(const std::vector<std::string>& args, const std::vector<std::string>& prefix = {}) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("demla_cli_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::vector<std::string> argv = prefix;
  argv.push_back(DEMLA_BINARY);
  argv.insert(argv.end(), args.begin(), args.end());
  demla::compare::ProcessOptions po;
  po.stdout_file = dir / "out";
  po.stderr_file = dir / "err";
  const demla::compare::ProcessResult pr = demla::compare::run_program(argv, po);
  CliRun r;
  r.code = pr.started && pr.signal == 0 ? pr.exit_code : -1;
  r.out = slurp(dir / "out");
  r.err = slurp(dir / "err");
  return r;
}

// `demla ARGS...` with stdout and stderr both into `log`, or apart into out_file / err_file
// when given; returns the exit code (-1 when it did not start or died by a signal).
inline int run_demla_logged(const std::vector<std::string>& args, const std::filesystem::path& log,
                            const std::filesystem::path& out_file = {}, const std::filesystem::path& err_file = {}) {
  std::vector<std::string> argv{DEMLA_BINARY};
  argv.insert(argv.end(), args.begin(), args.end());
  demla::compare::ProcessOptions po;
  po.output_log = log;
  po.stdout_file = out_file;
  po.stderr_file = err_file;
  const demla::compare::ProcessResult r = demla::compare::run_program(argv, po);
  return r.started && r.signal == 0 ? r.exit_code : -1;
}

// Words of a plain command line split at spaces (no quoting).
inline std::vector<std::string> words(const std::string& line) {
  std::vector<std::string> w;
  std::istringstream in(line);
  for (std::string s; in >> s;) w.push_back(s);
  return w;
}

inline int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace demla::test
