// Sweeps as independent jobs (compare/src/jobs.cpp): the content hash against the FNV spec's
// vectors, the pool runs each job once and a cached result is never rerun, failures are
// named, the GNU parallel and Slurm job lists give the same results as the local pool, and the
// Slurm script runs as sbatch runs it (a copy elsewhere, from any folder).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "demla/compare/jobs.hpp"
#include "demla/compare/process.hpp"
#include "demla_test/files.hpp"
#include "demla_test/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using namespace demla::compare;

using demla::test::slurp;

int count_lines(const fs::path& p) {
  std::ifstream in(p);
  int n = 0;
  for (std::string l; std::getline(in, l);) ++n;
  return n;
}

// A job that records that it ran (one line in `runs`), then writes `text` and its extra
// argument atomically to `result`.
Job make_job(const std::string& id, const fs::path& dir, const std::string& text, const std::string& extra = "x") {
  const fs::path result = dir / (id + ".result");
  return Job{id,
             {"sh", "-c", "echo ran >> \"$1\"; printf '%s|%s' \"$2\" \"$3\" > \"$4.tmp\" && mv \"$4.tmp\" \"$4\"", "job",
              (dir / "runs").string(), text, extra, result.string()},
             result};
}

TEST(Jobs, ContentHashIsFnv1a128) {
  // FNV-1a 128-bit test vectors (the offset basis, "a", "foobar"), computed independently.
  EXPECT_EQ(content_hash(""), "6c62272e07bb014262b821756295c58d");
  EXPECT_EQ(content_hash("a"), "d228cb696f1a8caf78912b704e4a8964");
  EXPECT_EQ(content_hash("foobar"), "343e1662793c64bf6f0d3597ba446f18");
  EXPECT_NE(content_hash("phi = 20"), content_hash("phi = 21"));
}

TEST(Jobs, PoolRunsEachJobOnceAndACachedJobIsNeverRerun) {
  const fs::path dir = demla::test::scratch_dir("jobs", "pool");
  std::vector<Job> jobs;
  for (int i = 0; i < 6; ++i) jobs.push_back(make_job("j" + std::to_string(i), dir, "value " + std::to_string(i)));
  PoolOptions o;
  o.workers = 2;
  o.log_dir = dir / "logs";
  std::size_t callbacks = 0;
  o.on_job_end = [&](const JobStatus&, std::size_t finished, std::size_t total) {
    ++callbacks;
    EXPECT_LE(finished, total);
  };
  const PoolReport first = run_jobs(jobs, o);
  EXPECT_TRUE(first.all_ok());
  EXPECT_EQ(first.done, 6u);
  EXPECT_EQ(first.workers, 2);
  EXPECT_EQ(callbacks, 6u);
  EXPECT_EQ(count_lines(dir / "runs"), 6);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(slurp(dir / ("j" + std::to_string(i) + ".result")), "value " + std::to_string(i) + "|x");
  // Again: everything cached, nothing runs.
  const PoolReport again = run_jobs(jobs, o);
  EXPECT_EQ(again.cached, 6u);
  EXPECT_EQ(again.done, 0u);
  EXPECT_EQ(count_lines(dir / "runs"), 6);
  // One result removed (an interrupted sweep): only that job runs.
  fs::remove(dir / "j3.result");
  const PoolReport resumed = run_jobs(jobs, o);
  EXPECT_EQ(resumed.cached, 5u);
  EXPECT_EQ(resumed.done, 1u);
  EXPECT_EQ(resumed.jobs[3].outcome, JobOutcome::done);
  EXPECT_EQ(count_lines(dir / "runs"), 7);
}

TEST(Jobs, FailuresAreNamed) {
  const fs::path dir = demla::test::scratch_dir("jobs", "failures");
  std::vector<Job> jobs = {Job{"exit3", {"sh", "-c", "echo boom; exit 3"}, dir / "exit3.result"},
                           Job{"no_result", {"true"}, dir / "no_result.result"},
                           Job{"missing", {"demla-no-such-program-xyz"}, dir / "missing.result"}};
  PoolOptions o;
  o.workers = 1;
  const PoolReport r = run_jobs(jobs, o);
  EXPECT_FALSE(r.all_ok());
  EXPECT_EQ(r.jobs[0].outcome, JobOutcome::failed);
  EXPECT_EQ(r.jobs[0].exit_code, 3);
  EXPECT_NE(r.jobs[0].message.find("exit code 3"), std::string::npos) << r.jobs[0].message;
  EXPECT_EQ(slurp(r.jobs[0].log_file), "boom\n");
  EXPECT_EQ(r.jobs[1].outcome, JobOutcome::failed);
  EXPECT_NE(r.jobs[1].message.find("wrote no"), std::string::npos);
  EXPECT_EQ(r.jobs[2].outcome, JobOutcome::not_started);
  // Stop on failure: the jobs after the first failure are not started.
  o.stop_on_failure = true;
  const PoolReport s = run_jobs(jobs, o);
  EXPECT_EQ(s.jobs[1].outcome, JobOutcome::not_started);
  EXPECT_THROW(run_jobs({jobs[0], jobs[0]}), std::invalid_argument);
  EXPECT_THROW(run_jobs({Job{"empty", {}, dir / "e"}}), std::invalid_argument);
}

// A stop requested (Ctrl-C) after the second job: no further job starts, the others are
// not_started with the reason and counted; a cached job is still reported cached; the
// next pool runs only what is left.
TEST(Jobs, StopRequestedStartsNoFurtherJob) {
  const fs::path dir = demla::test::scratch_dir("jobs", "stop");
  std::vector<Job> jobs;
  for (int i = 0; i < 5; ++i) jobs.push_back(make_job("j" + std::to_string(i), dir, "v"));
  std::ofstream(dir / "j4.result") << "cached";
  PoolOptions o;
  o.workers = 1;
  std::size_t ended = 0;
  o.on_job_end = [&](const JobStatus&, std::size_t, std::size_t) { ++ended; };
  o.stop_requested = [&] { return ended >= 2; };
  const PoolReport r = run_jobs(jobs, o);
  EXPECT_EQ(r.done, 2u);
  EXPECT_EQ(r.not_started, 2u);
  EXPECT_EQ(r.cached, 1u);
  EXPECT_TRUE(r.stopped);
  EXPECT_EQ(r.jobs[2].outcome, JobOutcome::not_started);
  EXPECT_NE(r.jobs[2].message.find("stop"), std::string::npos) << r.jobs[2].message;
  EXPECT_EQ(r.jobs[4].outcome, JobOutcome::cached);
  EXPECT_EQ(count_lines(dir / "runs"), 2);
  o.stop_requested = nullptr;
  const PoolReport rest = run_jobs(jobs, o);
  EXPECT_FALSE(rest.stopped);
  EXPECT_EQ(rest.done, 2u);
  EXPECT_EQ(rest.cached, 3u);
  EXPECT_EQ(count_lines(dir / "runs"), 4);
}

TEST(Jobs, ShellQuoteSurvivesAShell) {
  const std::string nasty = "it's a \"test\" $(touch PWNED) `x` \\ ; *";
  const fs::path dir = demla::test::scratch_dir("jobs", "quote");
  ProcessOptions po;
  po.output_log = dir / "out";
  ASSERT_TRUE(run_program({"sh", "-c", "printf '%s' " + shell_quote(nasty)}, po).ok());
  EXPECT_EQ(slurp(dir / "out"), nasty);
  EXPECT_FALSE(fs::exists(dir / "PWNED"));
}

TEST(Jobs, GnuParallelAndSlurmListsGiveTheSameResultsAsThePool) {
  const fs::path dir = demla::test::scratch_dir("jobs", "lists");
  const std::string odd = "it's $HOME; `not run`";
  std::vector<Job> pool_jobs, list_jobs;
  for (int i = 0; i < 4; ++i) {
    pool_jobs.push_back(make_job("p" + std::to_string(i), dir / "pool", "v" + std::to_string(i), odd));
    list_jobs.push_back(make_job("p" + std::to_string(i), dir / "list", "v" + std::to_string(i), odd));
  }
  fs::create_directories(dir / "pool");
  fs::create_directories(dir / "list");
  ASSERT_TRUE(run_jobs(pool_jobs).all_ok());
  ASSERT_EQ(write_job_list(dir / "list", list_jobs), 4u);
  // Slurm: array task 2 runs line 2 alone.
  ProcessOptions po;
  po.output_log = dir / "slurm.log";
  po.env_set = {"SLURM_ARRAY_TASK_ID=2"};
  ASSERT_TRUE(run_program({"bash", (dir / "list" / "slurm_array.sh").string()}, po).ok()) << slurp(dir / "slurm.log");
  EXPECT_TRUE(fs::exists(dir / "list" / "p1.result"));
  EXPECT_FALSE(fs::exists(dir / "list" / "p0.result"));
  // GNU parallel runs the rest (the line of p1 skips itself: its result exists).
  if (!find_program("parallel")) GTEST_SKIP() << "GNU parallel not installed (scripts/deps.sh installs it)";
  po.output_log = dir / "parallel.log";
  po.env_set = {};
  const ProcessResult pr =
      run_program({"parallel", "--will-cite", "--jobs", "2", "-a", (dir / "list" / "jobs.txt").string()}, po);
  ASSERT_TRUE(pr.ok()) << slurp(dir / "parallel.log");
  for (int i = 0; i < 4; ++i) {
    const std::string name = "p" + std::to_string(i) + ".result";
    EXPECT_EQ(slurp(dir / "list" / name), slurp(dir / "pool" / name)) << name;
  }
  EXPECT_EQ(slurp(dir / "pool" / "p0.result"), "v0|" + odd);
  EXPECT_EQ(count_lines(dir / "list" / "runs"), 4);  // each job ran exactly once across both routes
  // And the pool now finds every result of the list route cached.
  EXPECT_EQ(run_jobs(list_jobs).cached, 4u);
}

// The Slurm script as sbatch runs it: a copy in another folder (slurmd's spool), started from
// yet another. It names the list and its own folder by absolute paths (a relative DIR made
// absolute), carries the array range, the working folder and the log pattern as #SBATCH
// lines (sbatch makes no folder for --output: logs/ exists), and refuses to run without a
// task id or past the last line instead of running nothing and exiting 0.
TEST(Jobs, SlurmScriptRunsAsACopyFromAnyFolder) {
  const fs::path dir = demla::test::scratch_dir("jobs", "slurm");
  std::vector<Job> jobs;
  for (int i = 0; i < 3; ++i) jobs.push_back(make_job("s" + std::to_string(i), dir / "list", "v" + std::to_string(i)));
  // DIR given relative to the working folder (restored before any check can fail).
  const fs::path cwd = fs::current_path();
  fs::current_path(dir);
  std::size_t n = 0;
  try {
    n = write_job_list("list", jobs);
  } catch (...) {
    fs::current_path(cwd);
    throw;
  }
  fs::current_path(cwd);
  ASSERT_EQ(n, 3u);
  const fs::path list = dir / "list";
  const std::string script = slurp(list / "slurm_array.sh");
  EXPECT_NE(script.find("#SBATCH --array=1-3\n"), std::string::npos) << script;
  EXPECT_NE(script.find("#SBATCH --chdir=\"" + list.string() + "\"\n"), std::string::npos) << script;
  EXPECT_NE(script.find("#SBATCH --output=\"" + (list / "logs").string() + "/slurm-%A_%a.log\"\n"), std::string::npos)
      << script;
  EXPECT_NE(script.find(shell_quote((list / "jobs.txt").string())), std::string::npos) << script;
  EXPECT_TRUE(fs::is_directory(list / "logs"));
  // Each line tests its result by its absolute path.
  std::istringstream lines(slurp(list / "jobs.txt"));
  std::string first;
  std::getline(lines, first);
  EXPECT_EQ(first.rfind("test -e " + shell_quote((list / "s0.result").string()) + " || ", 0), 0u) << first;

  fs::create_directories(dir / "spool");
  fs::create_directories(dir / "elsewhere");
  fs::copy_file(list / "slurm_array.sh", dir / "spool" / "slurm_script");
  ProcessOptions po;
  po.working_dir = dir / "elsewhere";
  po.output_log = dir / "task.log";
  po.env_set = {"SLURM_ARRAY_TASK_ID=3"};
  ASSERT_TRUE(run_program({"bash", (dir / "spool" / "slurm_script").string()}, po).ok()) << slurp(dir / "task.log");
  EXPECT_EQ(slurp(list / "s2.result"), "v2|x");
  EXPECT_FALSE(fs::exists(list / "s0.result"));
  // Task 3 again: its result exists, the line ends at once.
  ASSERT_TRUE(run_program({"bash", (dir / "spool" / "slurm_script").string()}, po).ok()) << slurp(dir / "task.log");
  EXPECT_EQ(count_lines(list / "runs"), 1);
  // No task id (sbatch without an array), or one past the last line: exit non-zero, nothing run.
  po.env_set = {"SLURM_ARRAY_TASK_ID="};
  EXPECT_FALSE(run_program({"bash", (dir / "spool" / "slurm_script").string()}, po).ok());
  EXPECT_NE(slurp(dir / "task.log").find("not an array task"), std::string::npos) << slurp(dir / "task.log");
  po.env_set = {"SLURM_ARRAY_TASK_ID=4"};
  EXPECT_FALSE(run_program({"bash", (dir / "spool" / "slurm_script").string()}, po).ok());
  EXPECT_NE(slurp(dir / "task.log").find("no line 4"), std::string::npos) << slurp(dir / "task.log");
  EXPECT_EQ(count_lines(list / "runs"), 1);
}

// A % in the job folder is written %% in --output (sbatch would read it as a replacement);
// a double quote cannot be written in an #SBATCH line: refused before anything is written.
TEST(Jobs, SlurmScriptEscapesItsFolder) {
  const fs::path dir = demla::test::scratch_dir("jobs", "slurm_names");
  const std::vector<Job> jobs = {make_job("a", dir, "v")};
  ASSERT_EQ(write_job_list(dir / "100%", jobs), 1u);
  const std::string script = slurp(dir / "100%" / "slurm_array.sh");
  EXPECT_NE(script.find("#SBATCH --output=\"" + (dir / "100%%" / "logs").string() + "/slurm-%A_%a.log\""), std::string::npos)
      << script;
  EXPECT_NE(script.find("#SBATCH --chdir=\"" + (dir / "100%").string() + "\""), std::string::npos) << script;
  EXPECT_THROW(write_job_list(dir / "say \"hi\"", jobs), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "say \"hi\""));
}

}  // namespace

namespace {

// A job's last log line: the newest progress line (after the last carriage return) or the
// refusal line; "" for a missing log.
TEST(Jobs, LastLogLineIsTheNewestLineRedrawnInPlace) {
  const fs::path dir = demla::test::scratch_dir("jobs", "last_line");
  std::ofstream(dir / "a.log") << "start\nstep 1\rstep 2\rstep 3\n\ndemla: error: bad key\n\n";
  EXPECT_EQ(last_log_line(dir / "a.log"), "demla: error: bad key");
  std::ofstream(dir / "b.log") << "start\nstep 1\rstep 2";
  EXPECT_EQ(last_log_line(dir / "b.log"), "step 2");
  EXPECT_EQ(last_log_line(dir / "missing.log"), "");
}

}  // namespace

// A calibration's tests as jobs: named by the hash of their arguments (and of the snapshot
// asked for), so the same test in two sweeps is one result; the series and snapshot files
// beside the result when asked for, the result last.
TEST(Jobs, BiaxialTestJobsAreNamedByTheirArguments) {
  namespace cal = demla::dem::calibration;
  const std::vector<cal::BiaxialTestRequest> tests = {
      {{"biaxial", "--tan-phi-mu", "0.5"}, false, false},
      {{"biaxial", "--tan-phi-mu", "0.5"}, true, true},
      {{"biaxial", "--tan-phi-mu", "0.3"}, true, false},
  };
  const BiaxialTestJobs t = biaxial_test_jobs(tests, "res", "/bin/demla");
  const fs::path res = fs::absolute("res").lexically_normal();  // made absolute: a job list runs from any folder
  ASSERT_EQ(t.jobs.size(), 3u);
  ASSERT_EQ(t.files.size(), 3u);
  const std::string h0 = content_hash("biaxial\n--tan-phi-mu\n0.5\n");
  EXPECT_EQ(t.jobs[0].id, h0);
  EXPECT_EQ(t.jobs[0].argv, (std::vector<std::string>{"/bin/demla", "--quiet", "biaxial", "--tan-phi-mu", "0.5",
                                                      "--result", (res / (h0 + ".json")).string()}));
  EXPECT_EQ(t.jobs[0].result_file, res / (h0 + ".json"));
  EXPECT_TRUE(t.files[0].series.empty());
  // A snapshot changes the name (its result holds more files); a series alone does not.
  const std::string h1 = content_hash("biaxial\n--tan-phi-mu\n0.5\n--snapshot-at-peak\n");
  EXPECT_EQ(t.jobs[1].id, h1);
  EXPECT_EQ(t.files[1].series, res / (h1 + ".series.csv"));
  EXPECT_EQ(t.files[1].snapshot, res / (h1 + ".snapshot.csv"));
  EXPECT_EQ(t.jobs[1].argv.back(), t.files[1].record.string());
  EXPECT_EQ(t.jobs[1].argv[t.jobs[1].argv.size() - 2], "--result");
  EXPECT_EQ(t.jobs[2].id, content_hash("biaxial\n--tan-phi-mu\n0.3\n"));
  EXPECT_EQ(t.files[2].series, res / (t.jobs[2].id + ".series.csv"));
  EXPECT_TRUE(t.files[2].snapshot.empty());
}
