// run_program / find_program: posix_spawnp with file actions (open the logs, then chdir), so
// no shell ever sees an argument. See process.hpp for the rule.
#include "demla/compare/process.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

extern char** environ;

namespace demla::compare {

namespace fs = std::filesystem;

namespace {

bool is_executable_file(const fs::path& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0;
}

// Owns the spawn file actions for the lifetime of one spawn.
struct FileActions {
  posix_spawn_file_actions_t fa{};
  FileActions() { posix_spawn_file_actions_init(&fa); }
  ~FileActions() { posix_spawn_file_actions_destroy(&fa); }
  FileActions(const FileActions&) = delete;
  FileActions& operator=(const FileActions&) = delete;
};

// Relative log paths are made absolute first: the file actions open them after any chdir
// would have happened in the caller's eyes, so open them before the chdir action instead.
std::string absolute_string(const fs::path& p) { return fs::absolute(p).string(); }

}  // namespace

std::optional<fs::path> find_program(std::string_view name) {
  if (name.empty()) return std::nullopt;
  if (name.find('/') != std::string_view::npos) {
    const fs::path p{std::string(name)};
    return is_executable_file(p) ? std::optional<fs::path>(p) : std::nullopt;
  }
  const char* path_env = std::getenv("PATH");
  const std::string path = path_env ? path_env : "/usr/local/bin:/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t end = std::min(path.find(':', start), path.size());
    const std::string dir = path.substr(start, end - start);
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / std::string(name);
    if (is_executable_file(candidate)) return candidate;
    start = end + 1;
  }
  return std::nullopt;
}

ProcessResult run_program(const std::vector<std::string>& argv, const ProcessOptions& o) {
  if (argv.empty() || argv[0].empty()) throw std::invalid_argument("run_program: empty argv");
  ProcessResult r;

  // The program is resolved here, against the caller's PATH and working directory, so a
  // relative working_dir cannot change which program runs.
  const std::optional<fs::path> program = find_program(argv[0]);
  if (!program) {
    r.error = "'" + argv[0] + "' not found" + (argv[0].find('/') == std::string::npos ? " on PATH" : "");
    return r;
  }
  const std::string program_path = fs::absolute(*program).string();

  FileActions actions;
  const int flags = O_WRONLY | O_CREAT | O_TRUNC;  // no O_CLOEXEC: these are the child's stdout/stderr
  const fs::path out_file = o.stdout_file.empty() ? o.output_log : o.stdout_file;
  const fs::path err_file = o.stderr_file.empty() ? o.output_log : o.stderr_file;
  std::string out_abs, err_abs;  // kept alive until the spawn: the actions hold their pointers
  if (!out_file.empty()) {
    out_abs = absolute_string(out_file);
    posix_spawn_file_actions_addopen(&actions.fa, STDOUT_FILENO, out_abs.c_str(), flags, 0644);
  }
  if (!err_file.empty()) {
    if (!out_file.empty() && err_file == out_file) {
      posix_spawn_file_actions_adddup2(&actions.fa, STDOUT_FILENO, STDERR_FILENO);
    } else {
      err_abs = absolute_string(err_file);
      posix_spawn_file_actions_addopen(&actions.fa, STDERR_FILENO, err_abs.c_str(), flags, 0644);
    }
  }
  // The program gets stdin, stdout and stderr and nothing else of ours: an open run file's
  // descriptor carries its HDF5 lock, which a program still running would otherwise hold after
  // we closed the file. (Between the spawn's clone and this close the child still shares the
  // descriptors: a thread that reopens a run file while another spawns can still meet the lock.)
  posix_spawn_file_actions_addclosefrom_np(&actions.fa, STDERR_FILENO + 1);
  std::string cwd;
  if (!o.working_dir.empty()) {
    cwd = o.working_dir.string();
    posix_spawn_file_actions_addchdir_np(&actions.fa, cwd.c_str());
  }

  // argv and envp as the C arrays posix_spawn takes.
  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::vector<std::string> env_strings;
  for (char** e = environ; e && *e; ++e) {
    const std::string entry(*e);
    const std::string key = entry.substr(0, entry.find('='));
    bool replaced = false;
    for (const std::string& s : o.env_set) replaced = replaced || s.substr(0, s.find('=')) == key;
    if (!replaced) env_strings.push_back(entry);
  }
  for (const std::string& s : o.env_set) env_strings.push_back(s);
  std::vector<char*> envp;
  envp.reserve(env_strings.size() + 1);
  for (std::string& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);

  pid_t pid = 0;
  const int rc = posix_spawn(&pid, program_path.c_str(), &actions.fa, nullptr, args.data(), envp.data());
  if (rc != 0) {  // glibc reports a failed file action (bad chdir, unwritable log) here too
    r.error = "cannot start '" + argv[0] + "'" + (cwd.empty() ? "" : " in " + cwd) + ": " + std::strerror(rc);
    return r;
  }
  r.started = true;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      r.error = std::string("waitpid: ") + std::strerror(errno);
      return r;
    }
  }
  if (WIFEXITED(status)) {
    r.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    r.signal = WTERMSIG(status);
  }
  return r;
}

}  // namespace demla::compare
