// Job pool, cache by result file, job lists for GNU parallel and Slurm (see jobs.hpp).
#include "demla/compare/jobs.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "demla/compare/process.hpp"

namespace demla::compare {

namespace fs = std::filesystem;

std::string content_hash(std::string_view text) {
  // FNV-1a with the 128-bit prime 2^88 + 2^8 + 0x3b, offset basis from the FNV spec, done
  // in two 64-bit halves (hi, lo).
  using u64 = std::uint64_t;
  u64 hi = 0x6c62272e07bb0142ULL, lo = 0x62b821756295c58dULL;
  for (unsigned char ch : text) {
    lo ^= ch;
    // (hi:lo) * (2^88 + 0x13b) mod 2^128
    // lo * 0x13b as a 128-bit product, from 32-bit halves (0x13b < 2^9: no overflow).
    const u64 t_low = (lo & 0xffffffffULL) * 0x13bULL;
    const u64 t_high = (lo >> 32) * 0x13bULL;
    const u64 new_lo = t_low + (t_high << 32);
    const u64 carry = (t_high >> 32) + (new_lo < t_low ? 1u : 0u);
    const u64 new_hi = hi * 0x13bULL + carry + (lo << 24);  // lo * 2^88 contributes lo << 24 to hi
    hi = new_hi;
    lo = new_lo;
  }
  static const char* digits = "0123456789abcdef";
  std::string out(32, '0');
  for (int i = 0; i < 16; ++i) {
    out[static_cast<std::size_t>(15 - i)] = digits[(hi >> (4 * i)) & 0xf];
    out[static_cast<std::size_t>(31 - i)] = digits[(lo >> (4 * i)) & 0xf];
  }
  return out;
}

const char* to_string(JobOutcome o) {
  switch (o) {
    case JobOutcome::cached: return "cached";
    case JobOutcome::done: return "done";
    case JobOutcome::failed: return "failed";
    case JobOutcome::not_started: return "not_started";
  }
  return "unknown";
}

PoolReport run_jobs(const std::vector<Job>& jobs, const PoolOptions& o) {
  std::set<std::string> ids;
  for (const Job& j : jobs) {
    if (j.argv.empty()) throw std::invalid_argument("job '" + j.id + "': empty argv");
    if (!ids.insert(j.id).second) throw std::invalid_argument("job id '" + j.id + "' given twice");
  }
  const auto t0 = std::chrono::steady_clock::now();
  PoolReport rep;
  rep.jobs.resize(jobs.size());
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  rep.workers = std::max(1, std::min<int>(o.workers > 0 ? o.workers : hw, static_cast<int>(std::max<std::size_t>(jobs.size(), 1))));
  if (!o.log_dir.empty()) fs::create_directories(o.log_dir);

  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false}, requested{false};
  std::mutex mu;
  std::size_t finished = 0;
  auto work = [&]() {
    for (std::size_t k = next++; k < jobs.size(); k = next++) {
      const Job& job = jobs[k];
      JobStatus st;
      st.id = job.id;
      st.log_file = (o.log_dir.empty() ? job.result_file.parent_path() : o.log_dir) / (job.id + ".log");
      const auto j0 = std::chrono::steady_clock::now();
      if (!stop && o.stop_requested && o.stop_requested()) {
        stop = true;
        requested = true;
      }
      if (fs::exists(job.result_file)) {
        st.outcome = JobOutcome::cached;
      } else if (stop) {
        st.outcome = JobOutcome::not_started;
        st.message = requested ? "not started: the pool was asked to stop" : "the pool stopped after a failure";
      } else {
        std::error_code ec;
        fs::create_directories(st.log_file.parent_path(), ec);
        ProcessOptions po;
        po.output_log = st.log_file;
        const ProcessResult pr = run_program(job.argv, po);
        st.exit_code = pr.exit_code;
        if (!pr.started) {
          st.outcome = JobOutcome::not_started;
          st.message = pr.error;
        } else if (!pr.ok()) {
          st.outcome = JobOutcome::failed;
          st.message = pr.signal ? "killed by signal " + std::to_string(pr.signal)
                                 : "exit code " + std::to_string(pr.exit_code) + "; see " + st.log_file.string();
        } else if (!fs::exists(job.result_file)) {
          st.outcome = JobOutcome::failed;
          st.message = "exited 0 but wrote no " + job.result_file.string();
        } else {
          st.outcome = JobOutcome::done;
        }
        if (st.outcome != JobOutcome::done && o.stop_on_failure) stop = true;
      }
      st.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - j0).count();
      std::lock_guard<std::mutex> lock(mu);
      rep.jobs[k] = st;
      ++finished;
      if (o.on_job_end) o.on_job_end(st, finished, jobs.size());
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < rep.workers; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  for (const JobStatus& s : rep.jobs) {
    switch (s.outcome) {
      case JobOutcome::cached: ++rep.cached; break;
      case JobOutcome::done: ++rep.done; break;
      case JobOutcome::failed: ++rep.failed; break;
      case JobOutcome::not_started: ++rep.not_started; break;
    }
  }
  rep.stopped = requested;
  rep.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

std::string shell_quote(std::string_view arg) {
  std::string out = "'";
  for (char c : arg) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  return out + "'";
}

namespace {

// A folder as written in an #SBATCH option's value, which is double-quoted (sbatch reads "..."
// as one word); in a file name pattern (--output) a % is written %% (else it names a
// replacement). A path with a double quote or a line break cannot be written there.
std::string sbatch_path(const fs::path& p, bool pattern) {
  std::string v;
  for (char c : p.string()) {
    if (c == '"' || c == '\n' || c == '\r')
      throw std::invalid_argument("the job folder " + p.string() + " cannot be named in an #SBATCH line (a quote or line break)");
    v += c;
    if (pattern && c == '%') v += '%';
  }
  return v;
}

}  // namespace

std::size_t write_job_list(const fs::path& dir_given, const std::vector<Job>& jobs) {
  const fs::path dir = fs::absolute(dir_given).lexically_normal();
  const std::string work_dir = sbatch_path(dir, false), log_dir = sbatch_path(dir / "logs", true);
  fs::create_directories(dir / "logs");  // sbatch does not make the folder of --output
  std::size_t n = 0;
  {
    std::ofstream out(dir / "jobs.txt");
    for (const Job& j : jobs) {
      std::string cmd;
      for (const std::string& a : j.argv) {
        if (!cmd.empty()) cmd += ' ';
        cmd += shell_quote(a);
      }
      out << "test -e " << shell_quote(fs::absolute(j.result_file).lexically_normal().string()) << " || " << cmd << '\n';
      ++n;
    }
    if (!out) throw std::runtime_error("cannot write " + (dir / "jobs.txt").string());
  }
  {
    // The folder is named by its absolute path: sbatch runs a copy of the script (in slurmd's
    // spool folder), so the script cannot find jobs.txt beside itself.
    const std::string list = shell_quote((dir / "jobs.txt").string());
    std::ofstream out(dir / "slurm_array.sh");
    out << "#!/bin/bash\n"
        << "# The " << n << " jobs of jobs.txt as a Slurm job array, task k running line k: sbatch slurm_array.sh\n"
        << "# from any folder (sbatch --array=K-L slurm_array.sh: some of them). The output of task k:\n"
        << "# logs/slurm-<job id>_k.log beside this script. A job whose result exists ends at once.\n"
        << "#SBATCH --job-name=demla-sweep\n";
    if (n > 0) out << "#SBATCH --array=1-" << n << '\n';
    out << "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n"
        << "#SBATCH --chdir=\"" << work_dir << "\"\n"
        << "#SBATCH --output=\"" << log_dir << "/slurm-%A_%a.log\"\n"
        << "set -eu\n"
        << "list=" << list << '\n'
        << "line=$(sed -n \"${SLURM_ARRAY_TASK_ID:?not an array task: sbatch slurm_array.sh}p\" \"$list\")\n"
        << "[ -n \"$line\" ] || { echo \"slurm_array.sh: no line $SLURM_ARRAY_TASK_ID in $list\" >&2; exit 1; }\n"
        << "exec bash -c \"$line\"\n";
    if (!out) throw std::runtime_error("cannot write " + (dir / "slurm_array.sh").string());
  }
  fs::permissions(dir / "slurm_array.sh", fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                  fs::perm_options::add);
  return n;
}

std::string last_log_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line)) {
    const auto cr = line.find_last_of('\r');
    if (cr != std::string::npos) line = line.substr(cr + 1);
    if (!line.empty()) last = line;
  }
  return last;
}

BiaxialTestJobs biaxial_test_jobs(const std::vector<dem::calibration::BiaxialTestRequest>& tests,
                                  const std::filesystem::path& results_given, const std::string& exe) {
  // Absolute: a job list runs them from any folder.
  const fs::path results = fs::absolute(results_given).lexically_normal();
  BiaxialTestJobs out;
  for (const dem::calibration::BiaxialTestRequest& t : tests) {
    std::string key;
    for (const std::string& a : t.args) key += a + '\n';
    if (t.snapshot) key += "--snapshot-at-peak\n";
    const std::string hash = content_hash(key);
    dem::calibration::BiaxialTestFiles f{results / (hash + ".json"), {}, {}};
    std::vector<std::string> argv = {exe, "--quiet"};
    argv.insert(argv.end(), t.args.begin(), t.args.end());
    if (t.series) argv.insert(argv.end(), {"--series", (f.series = results / (hash + ".series.csv")).string()});
    if (t.snapshot)
      argv.insert(argv.end(), {"--snapshot-at-peak", (f.snapshot = results / (hash + ".snapshot.csv")).string()});
    argv.insert(argv.end(), {"--result", f.record.string()});
    out.jobs.push_back({hash, argv, f.record});
    out.files.push_back(f);
  }
  return out;
}

}  // namespace demla::compare
