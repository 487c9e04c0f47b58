#pragma once
// Sweeps as independent jobs (calibration sweeps, the compare ladder): each job is one
// program run (argv, never a shell) that writes one result file. A job whose result file
// exists is done: a repeated sweep reruns nothing, an interrupted one resumes. Jobs run on a
// local pool of workers (one per core by default), or are written out as a job list that GNU
// parallel (Debian `parallel`) or a Slurm job array runs unchanged; the results are the same
// files either way, so the collecting step does not know which route ran them.
//
// Invariant (enforced by the jobs themselves, checked here): a job writes its result
// atomically (to a temporary name, then rename), so an existing result file is complete.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "demla/experiments/calibration_fit.hpp"

namespace demla::compare {

// 128-bit FNV-1a of the text, as 32 hex digits: the cache key of a job's input (e.g. a scene
// file's text). Not cryptographic; collisions between distinct scenes are not a practical
// concern for a cache of this size.
std::string content_hash(std::string_view text);

struct Job {
  std::string id;                     // unique within a sweep; names the log file
  std::vector<std::string> argv;      // the program and its arguments
  std::filesystem::path result_file;  // written by the job when it succeeds
};

enum class JobOutcome : std::uint8_t {
  cached = 0,     // the result existed: not run
  done = 1,       // ran and wrote its result
  failed = 2,     // ran and exited non-zero, or wrote no result
  not_started = 3,  // could not be started (missing program), or the pool stopped first
};
const char* to_string(JobOutcome o);

struct JobStatus {
  std::string id;
  JobOutcome outcome = JobOutcome::not_started;
  int exit_code = -1;
  double wall_time_s = 0.0;
  std::filesystem::path log_file;  // the job's stdout and stderr
  std::string message;             // why it failed, when it did
};

struct PoolOptions {
  int workers = 0;                       // 0 = one per core
  std::filesystem::path log_dir;         // <log_dir>/<id>.log; empty = beside each result file
  bool stop_on_failure = false;          // stop starting new jobs after a failure
  // Asked before each job starts (from the workers' threads): true stops the pool as a
  // failure would (Ctrl-C); the jobs left are not_started and PoolReport::stopped is set.
  std::function<bool()> stop_requested;
  // Called after each job ends (from the worker's thread, serialised): done count, total.
  std::function<void(const JobStatus&, std::size_t finished, std::size_t total)> on_job_end;
};

struct PoolReport {
  std::vector<JobStatus> jobs;  // in the order given
  std::size_t cached = 0, done = 0, failed = 0, not_started = 0;
  double wall_time_s = 0.0;
  int workers = 1;
  bool stopped = false;  // stop_requested said stop before every job had its turn
  bool all_ok() const { return failed == 0 && not_started == 0; }
};

// Runs the jobs whose result does not exist yet on a pool of workers. Throws
// std::invalid_argument for duplicate ids or an empty argv.
PoolReport run_jobs(const std::vector<Job>& jobs, const PoolOptions& options = {});

// The tests of a calibration sweep or study (dem/experiments calibration_fit.hpp) as jobs
// `EXE --quiet biaxial ARGS... [--series F] [--snapshot-at-peak F] --result DIR/<hash>.json`:
// the hash (content_hash of the arguments, one a line, and of "--snapshot-at-peak" when a
// snapshot is asked for) names the job and its files DIR/<hash>.json, .series.csv and
// .snapshot.csv, so the same test in any sweep is one cached result. files[k] are job k's.
// DIR is made absolute (a job list runs from any folder).
struct BiaxialTestJobs {
  std::vector<Job> jobs;
  std::vector<dem::calibration::BiaxialTestFiles> files;
};
BiaxialTestJobs biaxial_test_jobs(const std::vector<dem::calibration::BiaxialTestRequest>& tests,
                                  const std::filesystem::path& results, const std::string& exe);

// Writes the jobs as DIR/jobs.txt (one shell command per line, every argument single-quoted;
// a job whose result exists is skipped by its own line: `test -e RESULT` with RESULT made
// absolute, `|| COMMAND`) for `parallel --jobs N < jobs.txt`, and DIR/slurm_array.sh, an
// sbatch script for the whole list (`sbatch DIR/slurm_array.sh` from any folder: its #SBATCH
// lines give --array=1-N, --chdir=DIR and --output=DIR/logs/slurm-%A_%a.log, and it names
// DIR/jobs.txt by its absolute path, since sbatch runs a copy of it elsewhere; task k runs
// line k, and a task without SLURM_ARRAY_TASK_ID or past the last line fails). The jobs'
// argv should name files by absolute paths (cliff_job and biaxial_test_jobs do), so that a
// line runs the same from any folder. Makes DIR and DIR/logs. Returns the number of lines
// written; throws std::invalid_argument, before writing anything, for a DIR that an #SBATCH
// line cannot name (a double quote or a line break in it).
std::size_t write_job_list(const std::filesystem::path& dir, const std::vector<Job>& jobs);

// The last non-empty line of a job's log (the text after the last carriage return of that line:
// a progress line redrawn in place), or "" when the log is missing or empty. Progress of a
// running job, and a refused job's "demla: error: ..." line.
std::string last_log_line(const std::filesystem::path& log);

// One argument quoted for a POSIX shell ('...' with each ' written as '\''): for the job
// list only, which a shell reads; demla itself never runs a shell.
std::string shell_quote(std::string_view arg);

}  // namespace demla::compare
