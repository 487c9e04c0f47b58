#pragma once
// Internal to the `demla` app: the pieces of `demla calibrate` (cmd_calibrate.cpp) that other
// sweeps of biaxial tests reuse (the side studies, cmd_calibrate_study.cpp): one biaxial test
// as a cached job, the local pool with progress, reading the result files back, the envelope
// fit over micro sets, and a gnuplot figure written and rendered to PNG and SVG.
// Definitions in cmd_calibrate.cpp.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "demla/compare/jobs.hpp"
#include "demla/experiments/calibration.hpp"

namespace demla::app::calibrate {

// Shortest text of a double that reads back the same (fmt_g), for a command line.
std::string num(double v);

// The running `demla` binary (/proc/self/exe), or "demla" if it cannot be read.
std::string self_exe();

// One biaxial test as a job: `demla --quiet biaxial ARGS... --result DIR/<hash>.json`, ARGS the
// `demla biaxial` options without --result (e.g. {"biaxial", "--tan-phi-mu", "0.2", ...}: the
// first word must be "biaxial"). The id and result name are the content hash of ARGS, so the
// same test in any sweep is one cached result (a repeated sweep reruns nothing).
compare::Job biaxial_job(const std::vector<std::string>& args, const std::filesystem::path& results_dir);

// One micro set of a sweep: a friction and a contact cohesion (0 = unbonded; DF bonds else).
struct MicroSet {
  double tan_phi_mu = 0.0;
  double c_mu_N = 0.0;
};

// A sweep: every micro set at every confining pressure, on one specimen size and rate.
struct Sweep {
  std::vector<MicroSet> sets;
  std::vector<double> p_kPa;
  double side_m = 0.2;
  double rate_per_s = 0.2;
  std::string name;
  std::size_t tests() const { return sets.size() * p_kPa.size(); }
};

// The jobs of a sweep, sets in order, pressures inner.
std::vector<compare::Job> make_jobs(const Sweep& s, const std::filesystem::path& results_dir);

// Runs the jobs on the local pool (0 workers = one per core) with progress on a terminal or one
// status line per test otherwise (nothing with --quiet); logs in log_dir. Throws CommandError
// naming the failed jobs when any test fails.
compare::PoolReport run_pool(const std::vector<compare::Job>& jobs, int workers, const std::filesystem::path& log_dir,
                             const std::string& label);

// One biaxial result as the fits read it; `raw` is the whole `demla biaxial --json` object
// (for the fields a study needs beyond these).
struct Point {
  double tan_phi_mu = 0, c_mu_N = 0, p_kPa = 0;
  double s_kPa = 0, t_kPa = 0, phi_deg = 0;
  bool peak_at_end = false, quasi_static = false;
  std::string file;
  nlohmann::json raw;
};

// Reads one result file; throws InputError naming the file when it is not a biaxial result.
Point read_result(const std::filesystem::path& file);
// Every *.json of dir, sorted by name; InputError when dir is not a folder.
std::vector<Point> read_results(const std::filesystem::path& dir);
// The results of these jobs only (their result files), in the jobs' order.
std::vector<Point> read_results(const std::vector<compare::Job>& jobs);

// Writes dir/NAME.gp (the plot commands: `body`, which may use multiplot) and
// dir/NAME_render.gp (renders it to NAME.png and NAME.svg of width x height pixels), then runs
// gnuplot there. A missing gnuplot or a failed render is a warning on stderr (returns false):
// the figures illustrate, the numbers are in the JSON.
bool write_figure(const std::filesystem::path& dir, const std::string& name, const std::string& body, int width = 800,
                  int height = 600);

}  // namespace demla::app::calibrate
