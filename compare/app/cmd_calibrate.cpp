// `demla calibrate [--quick] [--json] [--out DIR] [--workers N] [--emit-jobs DIR] [--collect DIR]`:
// the micro-macro calibration sweep of the bonded DEM (paper, sections 3-4). With `--study NAME`
// one of the side studies or convergence checks instead (cmd_calibrate_study.cpp).
//
// The sweep is a set of independent jobs (compare/jobs.hpp), each one `demla biaxial ...
// --result FILE` run; a job's result file is named by the hash of its arguments, so a
// repeated sweep reruns nothing and an interrupted one resumes. By default the jobs run on a
// local pool (one per core); --emit-jobs DIR writes them as a job list for GNU parallel or a
// Slurm array instead, and --collect DIR fits from the result files, whichever route made
// them. The fit (dem/calibration.hpp): one failure envelope t = s sin(phi) + c cos(phi) per
// micro set (tan_phi_mu, c_mu) over its confining pressures; the friction law phi = K1 + K2
// phi_mu from the cohesionless sets; c_lim per friction set (envelope slopes stop being
// parallel), the smallest kept; the cohesion law c = K3 c_mu / tan(phi_mu)^K4 from the
// cohesive sets below c_lim. Output: a table (or --json), DIR/calibration.json,
// DIR/calibration.txt (the calibration file the cliff reads), DIR/points.csv, envelope and
// law figures (gnuplot, no shell).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibrate_jobs.hpp"
#include "calibrate_study.hpp"
#include "commands.hpp"
#include "demla/compare/comparison.hpp"
#include "demla/compare/jobs.hpp"
#include "demla/compare/process.hpp"
#include "demla/compare/progress.hpp"
#include "demla/experiments/calibration.hpp"
#include "demla/dem/scene_io.hpp"

namespace demla::app {

namespace fs = std::filesystem;
using nlohmann::json;

// ---- The reusable pieces (calibrate_jobs.hpp).
namespace calibrate {

std::string num(double v) { return text::significant(v); }

std::string self_exe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("demla") : p.string();
}

compare::Job biaxial_job(const std::vector<std::string>& args, const fs::path& results_dir) {
  if (args.empty() || args.front() != "biaxial")
    throw std::invalid_argument("biaxial_job: the arguments must start with 'biaxial'");
  std::string key;
  for (const std::string& a : args) key += a + '\n';
  const std::string hash = compare::content_hash(key);
  std::vector<std::string> argv = {self_exe(), "--quiet"};
  argv.insert(argv.end(), args.begin(), args.end());
  argv.push_back("--result");
  argv.push_back((results_dir / (hash + ".json")).string());
  return {hash, argv, results_dir / (hash + ".json")};
}

std::vector<compare::Job> make_jobs(const Sweep& s, const fs::path& results_dir) {
  std::vector<compare::Job> jobs;
  for (const MicroSet& m : s.sets)
    for (double p : s.p_kPa) {
      std::vector<std::string> args = {"biaxial", "--tan-phi-mu", num(m.tan_phi_mu)};
      if (m.c_mu_N > 0) args.insert(args.end(), {"--cohesion-N", num(m.c_mu_N), "--bond-model", "DF"});  // else unbonded
      args.insert(args.end(), {"--p-kPa", num(p), "--side-m", num(s.side_m), "--rate-per-s", num(s.rate_per_s),
                               "--threads", "1"});
      jobs.push_back(biaxial_job(args, results_dir));
    }
  return jobs;
}

compare::PoolReport run_pool(const std::vector<compare::Job>& jobs, int workers, const fs::path& log_dir,
                             const std::string& label) {
  const bool quiet = global_options().quiet;
  // The ETA: the tests to run (no result yet) at the pace of those run so far.
  std::size_t to_run = 0;
  for (const compare::Job& j : jobs) to_run += fs::exists(j.result_file) ? 0 : 1;
  std::size_t ran = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const SigintFlag sigint;
  compare::PoolOptions po;
  po.workers = workers;
  po.log_dir = log_dir;
  po.stop_requested = [] { return SigintFlag::raised(); };
  const bool tty = isatty(fileno(stderr)) != 0;
  po.on_job_end = [&](const compare::JobStatus& st, std::size_t done, std::size_t total) {
    if (st.outcome == compare::JobOutcome::done || st.outcome == compare::JobOutcome::failed) ++ran;
    if (quiet) return;
    // Cached tests get no status line of their own (a rerun sweep would print 130 of them):
    // the final line, and the JSON's jobs.cached, count them.
    if (!tty && st.outcome == compare::JobOutcome::cached && done < total) return;
    // After Ctrl-C: the tests stopped, none of those not started.
    const bool stopped = SigintFlag::raised() && st.outcome != compare::JobOutcome::done;
    if (stopped && st.outcome == compare::JobOutcome::not_started) return;
    const char* outcome = stopped ? "stopped (Ctrl-C)" : to_string(st.outcome);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string eta = compare::eta_text(compare::eta_from_fraction(double(ran), double(to_run), wall));
    if (tty)
      std::fprintf(stderr, "\r\033[K%s: %zu / %zu biaxial tests (%s), %s", label.c_str(), done, total, outcome,
                   eta.c_str());
    else
      std::fprintf(stderr, "%s: %zu / %zu %s %s %.1f s, %s\n", label.c_str(), done, total, st.id.c_str(), outcome,
                   st.wall_time_s, eta.c_str());
    if (tty && done == total) std::fprintf(stderr, "\n");
  };
  const compare::PoolReport rep = compare::run_jobs(jobs, po);
  if (SigintFlag::raised()) {
    if (tty && !quiet) std::fprintf(stderr, "\n");
    std::size_t kept = 0;
    for (const compare::Job& j : jobs) kept += fs::exists(j.result_file) ? 1 : 0;
    const fs::path results = jobs.empty() ? fs::path() : jobs.front().result_file.parent_path();
    throw Interrupted("interrupted: kept " + std::to_string(kept) + " of " +
                      compare::counted(jobs.size(), "biaxial test result") + " in " + results.string() +
                      " (the tests running were stopped, their results not written); run the same command again to "
                      "resume: the kept results are reused, the other " + std::to_string(jobs.size() - kept) + " run");
  }
  if (!rep.all_ok()) {
    for (const compare::JobStatus& s : rep.jobs)
      if (s.outcome == compare::JobOutcome::failed || s.outcome == compare::JobOutcome::not_started)
        std::fprintf(stderr, "%s: job %s %s: %s\n", label.c_str(), s.id.c_str(), to_string(s.outcome), s.message.c_str());
    throw CommandError(std::to_string(rep.failed + rep.not_started) + " of " + compare::counted(jobs.size(), "biaxial test") +
                       " failed (logs in " + log_dir.string() + ")");
  }
  return rep;
}

Point read_result(const fs::path& f) {
  std::ifstream in(f);
  try {
    json j;
    in >> j;
    Point p;
    p.tan_phi_mu = j.at("micro").at("tan_phi_mu").get<double>();
    p.c_mu_N = j.at("micro").at("cohesion_N").get<double>();
    p.p_kPa = j.at("micro").at("p_kPa").get<double>();
    p.s_kPa = j.at("failure").at("s_kPa").get<double>();
    p.t_kPa = j.at("failure").at("t_kPa").get<double>();
    p.phi_deg = j.at("failure").at("phi_deg").get<double>();
    p.peak_at_end = j.at("failure").at("peak_at_end").get<bool>();
    p.quasi_static = j.at("quasi_static").at("passed").get<bool>();
    p.file = f.string();
    p.raw = std::move(j);
    return p;
  } catch (const std::exception& e) {
    throw InputError(f.string() + ": not a demla biaxial result (" + e.what() + ")");
  }
}

std::vector<Point> read_results(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw InputError("--collect: no folder " + dir.string());
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<Point> pts;
  for (const fs::path& f : files) pts.push_back(read_result(f));
  return pts;
}

std::vector<Point> read_results(const std::vector<compare::Job>& jobs) {
  std::vector<Point> pts;
  for (const compare::Job& j : jobs) pts.push_back(read_result(j.result_file));
  return pts;
}

bool write_figure(const fs::path& dir, const std::string& name, const std::string& body, int width, int height) {
  {
    std::ofstream gp(dir / (name + ".gp"));
    gp << "# demla: figure " << name << ". Run here: gnuplot " << name << "_render.gp\n" << body;
    std::ofstream render(dir / (name + "_render.gp"));
    render << "set terminal pngcairo size " << width << ',' << height << " font 'sans,10' noenhanced\n"
           << "set output '" << name << ".png'\nload '" << name << ".gp'\n"
           << "set terminal svg size " << width << ',' << height << " noenhanced\nset output '" << name
           << ".svg'\nload '" << name << ".gp'\nset output\n";
  }
  try {
    if (!render_gnuplot(dir, name + "_render.gp", name + "_gnuplot.log")) {
      std::fprintf(stderr, "demla: gnuplot not found: no figure %s\n", name.c_str());
      return false;
    }
  } catch (const CommandError& e) {
    std::fprintf(stderr, "demla: figure %s: %s\n", name.c_str(), e.what());
    return false;
  }
  return true;
}

}  // namespace calibrate

namespace {

namespace cal = dem::calibration;

struct CalibrateOptions {
  bool quick = false;
  bool json = false;
  std::string out = "out/calibrate";
  int workers = 0;
  std::string emit_jobs;
  std::string collect;
  double side_m = 0.0;       // 0: the sweep's default
  double rate_per_s = 0.0;   // 0: the sweep's default
  std::string write_data;    // --write-data DIR: the calibration file the cliff uses
  std::string study;         // --study NAME: a side study instead (cmd_calibrate_study.cpp)
  double ed_max = 0.0;       // --ed-max (studies only); 0: the study's
  bool out_given = false;    // --out on the command line (else a study writes to out/calibrate/study-NAME)
  std::vector<double> at_phi_deg;  // --at PHI: the laws' bands at these macro phi too
};

using calibrate::MicroSet;
using calibrate::Point;
using calibrate::Sweep;
using calibrate::num;

// The sweeps. Rate 0.2 /s for both: measured converged on the paper's specimen (tan_phi_mu
// 0.2, p 500 kPa, unbonded: peak phi 27.69 deg at 0.2 /s, 27.74 at 0.1, 27.42 at 0.05).
//
// COHESIONS. Our macro c per unit c_mu is 5-7 times smaller than the paper's (measured by this
// sweep: slopes of c against c_mu of 808, 431, 317, 280, 265 Pa per N/m at tan_phi_mu 0.04, 0.1,
// 0.2, 0.3, 0.4, against the paper's 775 / tan^0.6 = 5.1k, 3.1k, 2.0k, 1.6k, 1.3k), so the
// paper's c_mu (25-100 N, 5-25 N at tan 0.04) would give c of 2-30 kPa, within the unbonded
// envelopes' scatter, and never reach the paper's c_lim = 220 kPa. We keep the paper's doubling
// steps but start at 100 N/m (25 N/m at tan 0.04, where the paper finds c_lim at small c_mu)
// and go to 800-1600 N/m so that c reaches 250-520 kPa: every friction set has cohesions above
// the paper's c_lim, and tan 0.04 brackets ours.
// FRICTION. tan 0.04-0.4: our phi(phi_mu) is lower than the paper's (phi ~ 37 deg at tan 0.3),
// so phi = 42-45 deg (Table III's last column) needs tan ~ 0.4: the 0.4 set keeps that inside
// the fitted range instead of extrapolating.
Sweep make_sweep(const CalibrateOptions& o) {
  Sweep s;
  s.side_m = 0.2;
  s.rate_per_s = 0.2;
  if (o.quick) {
    // A few minutes on 2 cores: three friction sets, the unbonded set and two cohesions, three
    // pressures (27 tests).
    for (double tan : {0.1, 0.2, 0.3})
      for (double c : {0.0, 100.0, 400.0}) s.sets.push_back({tan, c});
    s.p_kPa = {50.0, 150.0, 300.0};
    s.name = "quick";
  } else {
    // The paper's 130 tests: 26 micro sets x 5 confining pressures.
    const std::vector<std::pair<double, std::vector<double>>> plan = {
        {0.04, {0.0, 25.0, 50.0, 100.0, 200.0, 400.0}},
        {0.1, {0.0, 100.0, 200.0, 400.0, 800.0}},
        {0.15, {0.0}},
        {0.2, {0.0, 100.0, 200.0, 400.0, 800.0, 1600.0}},
        {0.3, {0.0, 100.0, 200.0, 400.0, 800.0}},
        {0.4, {0.0, 200.0, 800.0}},
    };
    for (const auto& [tan, cs] : plan)
      for (double c : cs) s.sets.push_back({tan, c});
    s.p_kPa = {50.0, 100.0, 200.0, 300.0, 500.0};
    s.name = "full";
  }
  if (o.side_m > 0) s.side_m = o.side_m;
  if (o.rate_per_s > 0) s.rate_per_s = o.rate_per_s;
  return s;
}

// ---- The fit.
//
// FLAGGED TESTS (the rule). Every test of a set enters its envelope, flagged where:
//  - its quasi-static check failed ('q' in the table, `quasi_static: false` in the JSON): the
//    check spans the whole loading, the post-peak part included (bonds breaking in bursts),
//    and its inertial number uses p, which for a bonded specimen at low p is several times
//    below s (the full sweep: 53 of its 54 failed checks are cohesive tests, 39 at p <= 100
//    kPa); dropping them would leave the high-p points of curved envelopes, so they stay, and
//    every set also reports its envelope from its quasi-static tests alone (`phi_qs_deg`,
//    `c_qs_kPa`, null with fewer than 2), so the effect of the rule is visible;
//  - its peak is at the end ('e', `peak_at_end`): no clear peak by ed_max (0.1), the t at
//    ed_max is taken (the strength at 10 % deviatoric strain, the range of the paper's figure
//    14): a lower bound of the peak.
//
// THE COHESION LAW, the paper's way (figure 16): per friction set, the slope of c against c_mu
// (OLS over the unbonded set and the cohesive sets whose c is at most that friction set's
// c_lim, or all of them when its envelopes all stay parallel; the intercept c0 is the unbonded
// envelopes' intercept, reported), then c / c_mu = K3 / tan(phi_mu)^K4 through those slopes
// (fit_cohesion_law with c_mu = 1 per friction set). The pointwise fit (one point per cohesive
// set, ln(c / c_mu)) is reported beside it (`cohesion_law_pointwise`): it folds c0 into small
// c_mu and so is biased there.
//
// c_LIM. find_c_lim per friction set (envelope slopes parallel to the unbonded one, z <= 2);
// the reported c_lim is the smallest over the friction sets that bracket it (a parallel set
// followed by a non-parallel one), with its bracket; when no set brackets it, the smallest
// lower bound (`c_lim_is_lower_bound`).
struct Fit {
  struct Set {
    double tan_phi_mu = 0, c_mu_N = 0;
    std::vector<Point> points;     // by p
    std::size_t not_quasi_static = 0, peak_at_end = 0;
    cal::Envelope envelope;        // all its tests (the rule above)
    cal::Envelope envelope_qs;     // its quasi-static tests only
    bool in_cohesion_law = false;  // enters its friction set's c - c_mu slope
  };
  struct FrictionSet {
    double tan_phi_mu = 0;
    cal::CLim c_lim;
    cal::LineFit c_of_c_mu;        // c (Pa) = intercept + slope c_mu (N/m)
    bool slope_ok = false;
  };
  struct TableRow {
    double phi_deg = 0, c_kPa = 0;
    cal::MicroParameters ours;
    double ours_extrapolated_c_mu_N = 0;  // the laws' c_mu even where `ours` is refused
    cal::MicroParameters paper_law;
    double paper_phi_mu_deg = 0, paper_c_mu_N = 0;  // as printed in the paper's Table III
  };
  std::vector<Set> sets;
  std::vector<FrictionSet> friction_sets;
  cal::FrictionLaw friction;
  double c_lim_Pa = 0;
  cal::Interval c_lim_bracket_Pa;
  double c_lim_tan_phi_mu = 0;         // the friction set that gave it
  bool c_lim_is_lower_bound = false;
  cal::CohesionLaw cohesion;           // through the per-friction-set slopes
  cal::CohesionLaw cohesion_pointwise;
  bool cohesion_fitted = false;
  cal::Calibration calibration;
  std::vector<TableRow> table_iii;
  std::vector<double> band_phi_deg;  // the laws' bands at these macro phi (Table III's and --at)
};

// The paper's Table III (paper_values.md): phi_mu (deg) per phi, c_mu (kN) per (c, phi).
constexpr double kTablePhi[] = {15, 22, 33, 42};
constexpr double kTablePhiMu[] = {2.3, 5.7, 11, 17};
constexpr double kTableC[] = {20, 50, 100, 200};
constexpr double kTableCmu_kN[4][4] = {{3.5e-3, 6.6e-3, 9.7e-3, 12e-3},
                                       {8.7e-3, 17e-3, 24e-3, 30e-3},
                                       {17e-3, 33e-3, 49e-3, 60e-3},
                                       {35e-3, 66e-3, 97e-3, 0.12}};

Fit fit(const std::vector<Point>& pts, const std::string& settings) {
  Fit f;
  // Envelopes per micro set.
  std::map<std::pair<double, double>, std::vector<Point>> by_set;
  for (const Point& p : pts) by_set[{p.tan_phi_mu, p.c_mu_N}].push_back(p);
  for (auto& [key, v] : by_set) {
    Fit::Set s;
    s.tan_phi_mu = key.first;
    s.c_mu_N = key.second;
    std::sort(v.begin(), v.end(), [](const Point& a, const Point& b) { return a.p_kPa < b.p_kPa; });
    s.points = v;
    std::vector<cal::FailurePoint> all, qs;
    for (const Point& p : v) {
      all.push_back({p.s_kPa * 1e3, p.t_kPa * 1e3});
      if (p.quasi_static) qs.push_back({p.s_kPa * 1e3, p.t_kPa * 1e3});
      s.not_quasi_static += p.quasi_static ? 0 : 1;
      s.peak_at_end += p.peak_at_end ? 1 : 0;
    }
    s.envelope = cal::fit_envelope(all);
    s.envelope_qs = cal::fit_envelope(qs);
    f.sets.push_back(s);
  }
  // Friction law from the unbonded envelopes.
  std::vector<double> tans, phis;
  for (const Fit::Set& s : f.sets)
    if (s.c_mu_N == 0.0 && s.envelope.status == cal::FitStatus::ok) {
      tans.push_back(s.tan_phi_mu);
      phis.push_back(s.envelope.phi_deg);
    }
  f.friction = cal::fit_friction_law(tans, phis);
  // c_lim per friction set (its envelopes in increasing c_mu, the unbonded one first).
  std::map<double, std::vector<cal::EnvelopeAtCohesion>> by_tan;
  for (const Fit::Set& s : f.sets) by_tan[s.tan_phi_mu].push_back({s.c_mu_N, s.envelope});
  double bracketed = std::numeric_limits<double>::infinity(), lower = std::numeric_limits<double>::infinity();
  std::vector<cal::FrictionSetCLim> c_lim_sets;  // in increasing tan_phi_mu (std::map order)
  for (auto& [tan, v] : by_tan) {
    Fit::FrictionSet fs_;
    fs_.tan_phi_mu = tan;
    fs_.c_lim = cal::find_c_lim(v);
    const cal::CLim& cl = fs_.c_lim;
    const bool has_cohesive = v.size() > 1 && cl.status != cal::CLimStatus::bad_reference;
    if (has_cohesive && (cl.status == cal::CLimStatus::ok || cl.status == cal::CLimStatus::none_parallel) &&
        cl.c_lim_Pa < bracketed) {
      bracketed = cl.c_lim_Pa;
      f.c_lim_bracket_Pa = {cl.c_lim_Pa, cl.c_first_nonparallel_Pa};
      f.c_lim_tan_phi_mu = tan;
    }
    if (has_cohesive && cl.status == cal::CLimStatus::all_parallel) lower = std::min(lower, cl.c_lim_Pa);
    // The calibration keeps each set's own c_lim (the maps use the one at the cliff's friction).
    if (has_cohesive) c_lim_sets.push_back({tan, cl.c_lim_Pa, cl.status == cal::CLimStatus::all_parallel});
    f.friction_sets.push_back(fs_);
  }
  f.c_lim_is_lower_bound = !std::isfinite(bracketed);
  f.c_lim_Pa = f.c_lim_is_lower_bound ? (std::isfinite(lower) ? lower : 0.0) : bracketed;
  if (f.c_lim_is_lower_bound) f.c_lim_bracket_Pa = {f.c_lim_Pa, f.c_lim_Pa};
  // Per friction set: the c - c_mu line over the unbonded set and the cohesive sets within its
  // own c_lim; then the power law through the slopes.
  std::vector<cal::CohesionPoint> slopes, pointwise;
  for (Fit::FrictionSet& fr : f.friction_sets) {
    const bool all_parallel = fr.c_lim.status == cal::CLimStatus::all_parallel;
    std::vector<double> x, y;
    for (Fit::Set& s : f.sets) {
      if (s.tan_phi_mu != fr.tan_phi_mu || s.envelope.status != cal::FitStatus::ok) continue;
      if (s.c_mu_N > 0 && !all_parallel && s.envelope.cohesion_Pa > fr.c_lim.c_lim_Pa) continue;
      s.in_cohesion_law = true;
      x.push_back(s.c_mu_N);
      y.push_back(s.envelope.cohesion_Pa);
      if (s.c_mu_N > 0 && s.tan_phi_mu > 0 && s.envelope.cohesion_Pa > 0)
        pointwise.push_back({s.tan_phi_mu, s.c_mu_N, s.envelope.cohesion_Pa});
    }
    const bool has_cohesive = std::any_of(x.begin(), x.end(), [](double c) { return c > 0; });
    if (has_cohesive && x.size() >= 2) {
      fr.c_of_c_mu = cal::fit_line(x, y);
      fr.slope_ok = fr.c_of_c_mu.status == cal::FitStatus::ok && fr.c_of_c_mu.slope > 0 && fr.tan_phi_mu > 0;
      if (fr.slope_ok) slopes.push_back({fr.tan_phi_mu, 1.0, fr.c_of_c_mu.slope});
    }
  }
  f.cohesion = cal::fit_cohesion_law(slopes);
  f.cohesion_pointwise = cal::fit_cohesion_law(pointwise);
  f.cohesion_fitted = f.cohesion.status == cal::FitStatus::ok;
  double tan_max = 0;
  for (const Fit::Set& s : f.sets) tan_max = std::max(tan_max, s.tan_phi_mu);
  f.calibration = cal::make_calibration(f.friction, f.cohesion, f.c_lim_Pa, f.c_lim_bracket_Pa, tan_max,
                                        compare::git_commit(), settings);
  f.calibration.c_lim_by_friction = c_lim_sets;
  // Table III: our (phi_mu, c_mu) for the paper's targets beside the paper's.
  const cal::Calibration paper = cal::paper_calibration();
  for (int ic = 0; ic < 4; ++ic)
    for (int ip = 0; ip < 4; ++ip) {
      Fit::TableRow r;
      r.phi_deg = kTablePhi[ip];
      r.c_kPa = kTableC[ic];
      r.ours = cal::micro_from_macro(f.calibration, r.phi_deg, r.c_kPa * 1e3);
      const double phi_mu = (r.phi_deg - f.calibration.K1_deg) / f.calibration.K2;
      if (f.cohesion_fitted && phi_mu > 0 && phi_mu < 90)
        r.ours_extrapolated_c_mu_N = r.c_kPa * 1e3 * std::pow(std::tan(phi_mu * std::numbers::pi / 180.0),
                                                               f.calibration.K4) / f.calibration.K3_per_m;
      r.paper_law = cal::micro_from_macro(paper, r.phi_deg, r.c_kPa * 1e3);
      r.paper_phi_mu_deg = kTablePhiMu[ip];
      r.paper_c_mu_N = kTableCmu_kN[ic][ip] * 1e3;
      f.table_iii.push_back(r);
    }
  f.band_phi_deg.assign(std::begin(kTablePhi), std::end(kTablePhi));
  return f;
}

// The laws' 95 % bands (cal::friction_law_band, cal::cohesion_law_band) at a macro phi: the
// tan(phi_mu) our friction law gives for it, the band of phi there, and of c / c_mu as a
// factor: what the calibration alone leaves uncertain in a macro c and phi set through it.
struct LawBandRow {
  double phi_deg = 0, tan_phi_mu = 0;
  cal::LawBand phi, c_per_c_mu;
};
std::vector<LawBandRow> law_band_rows(const Fit& f) {
  std::vector<LawBandRow> rows;
  if (f.friction.status != cal::FitStatus::ok) return rows;
  for (double phi : f.band_phi_deg) {
    LawBandRow r;
    r.phi_deg = phi;
    r.tan_phi_mu = std::tan((phi - f.friction.K1_deg) / f.friction.K2 * std::numbers::pi / 180.0);
    r.phi = cal::friction_law_band(f.friction, r.tan_phi_mu);
    r.c_per_c_mu = cal::cohesion_law_band(f.cohesion, r.tan_phi_mu);
    rows.push_back(r);
  }
  return rows;
}

json interval(const cal::Interval& i) { return json::array({i.lo, i.hi}); }
json interval_kPa(const cal::Interval& i) { return json::array({i.lo / 1e3, i.hi / 1e3}); }
// A finite number, or null (JSON has no infinity).
json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json law_json(const cal::CohesionLaw& c) {
  if (c.status != cal::FitStatus::ok) return {{"status", cal::to_string(c.status)}, {"message", c.message}};
  return {{"status", "ok"}, {"K3_per_m2", c.K3_per_m}, {"K3_ci_per_m2", interval(c.K3_ci_per_m)},
          {"K4", c.K4}, {"K4_ci", interval(c.K4_ci)}, {"points", c.line.n}};
}

json to_json(const Fit& f, const Sweep* sweep, const compare::PoolReport* pool) {
  json sets = json::array();
  for (const Fit::Set& s : f.sets) {
    json pts = json::array();
    for (const Point& p : s.points)
      pts.push_back({{"p_kPa", p.p_kPa}, {"s_kPa", p.s_kPa}, {"t_kPa", p.t_kPa}, {"phi_deg", p.phi_deg},
                     {"peak_at_end", p.peak_at_end}, {"quasi_static", p.quasi_static},
                     {"inertial_number_max", p.raw.at("quasi_static").value("inertial_number_max", 0.0)},
                     {"discs", p.raw.contains("specimen") ? p.raw["specimen"].value("discs", 0) : 0},
                     {"wall_time_s", p.raw.value("wall_time_s", 0.0)}});
    const bool qs_ok = s.envelope_qs.status == cal::FitStatus::ok;
    sets.push_back({{"tan_phi_mu", s.tan_phi_mu},
                    {"c_mu_N", s.c_mu_N},
                    {"envelope_status", cal::to_string(s.envelope.status)},
                    {"phi_deg", s.envelope.phi_deg},
                    {"phi_ci_deg", interval(s.envelope.phi_ci_deg)},
                    {"c_kPa", s.envelope.cohesion_Pa / 1e3},
                    {"c_ci_kPa", interval_kPa(s.envelope.cohesion_ci_Pa)},
                    {"not_quasi_static", s.not_quasi_static},
                    {"peak_at_end", s.peak_at_end},
                    {"phi_qs_deg", qs_ok ? json(s.envelope_qs.phi_deg) : json(nullptr)},
                    {"c_qs_kPa", qs_ok ? json(s.envelope_qs.cohesion_Pa / 1e3) : json(nullptr)},
                    {"in_cohesion_law", s.in_cohesion_law},
                    {"failure_points", pts}});
  }
  json friction_sets = json::array();
  for (const Fit::FrictionSet& fr : f.friction_sets) {
    json z = json::array();
    for (double v : fr.c_lim.z) z.push_back(finite_or_null(v));
    json o = {{"tan_phi_mu", fr.tan_phi_mu},
              {"c_lim_status", cal::to_string(fr.c_lim.status)},
              {"c_lim_kPa", fr.c_lim.c_lim_Pa / 1e3},
              {"c_first_nonparallel_kPa", finite_or_null(fr.c_lim.c_first_nonparallel_Pa / 1e3)},
              {"z", z}};
    if (fr.slope_ok) {
      o["c_slope_Pa_per_N_per_m"] = fr.c_of_c_mu.slope;
      o["c_slope_ci"] = interval(fr.c_of_c_mu.slope_ci);
      o["c0_kPa"] = fr.c_of_c_mu.intercept / 1e3;
      o["c_slope_points"] = fr.c_of_c_mu.n;
    }
    friction_sets.push_back(o);
  }
  json table = json::array();
  for (const Fit::TableRow& r : f.table_iii)
    table.push_back({{"phi_deg", r.phi_deg},
                     {"c_kPa", r.c_kPa},
                     {"status", cal::to_string(r.ours.status)},
                     {"phi_mu_deg", r.ours.phi_mu_deg},
                     {"tan_phi_mu", r.ours.tan_phi_mu},
                     {"c_mu_N_per_m", r.ours.status == cal::MapStatus::ok ? json(r.ours.c_mu_N_per_m) : json(nullptr)},
                     {"c_mu_extrapolated_N_per_m", f.cohesion_fitted ? json(r.ours_extrapolated_c_mu_N) : json(nullptr)},
                     {"paper_phi_mu_deg", r.paper_phi_mu_deg},
                     {"paper_c_mu_N_per_m", r.paper_c_mu_N},
                     {"paper_law_phi_mu_deg", r.paper_law.phi_mu_deg},
                     {"paper_law_c_mu_N_per_m", r.paper_law.c_mu_N_per_m}});
  const cal::Calibration& c = f.calibration;
  json j = {{"command", "calibrate"},
            {"K1_deg", c.K1_deg},
            {"K1_ci_deg", interval(c.K1_ci_deg)},
            {"K2", c.K2},
            {"K2_ci", interval(c.K2_ci)},
            {"K3_per_m2", f.cohesion_fitted ? json(c.K3_per_m) : json(nullptr)},
            {"K3_ci_per_m2", f.cohesion_fitted ? interval(c.K3_ci_per_m) : json(nullptr)},
            {"K3_units", "c [Pa] = K3 c_mu [N per m of thickness] / tan(phi_mu)^K4: the paper's K3 in m^-2"},
            {"K4", f.cohesion_fitted ? json(c.K4) : json(nullptr)},
            {"K4_ci", f.cohesion_fitted ? interval(c.K4_ci) : json(nullptr)},
            {"c_lim_kPa", c.c_lim_Pa / 1e3},
            {"c_lim_bracket_kPa", {c.c_lim_bracket_Pa.lo / 1e3, finite_or_null(c.c_lim_bracket_Pa.hi / 1e3)}},
            {"c_lim_tan_phi_mu", f.c_lim_is_lower_bound ? json(nullptr) : json(f.c_lim_tan_phi_mu)},
            {"c_lim_is_lower_bound", f.c_lim_is_lower_bound},
            {"tan_phi_mu_max", c.tan_phi_mu_max},
            {"friction_law_status", cal::to_string(f.friction.status)},
            {"cohesion_law_status", cal::to_string(f.cohesion.status)},
            {"cohesion_law_message", f.cohesion.message},
            {"cohesion_law_method", "per friction set: OLS slope of c on c_mu (within that set's c_lim); "
                                    "then c/c_mu = K3 / tan^K4 through the slopes (paper figure 16)"},
            {"cohesion_law_pointwise", law_json(f.cohesion_pointwise)},
            {"flag_rule", "every test enters its envelope; not quasi-static and peak_at_end (t at ed_max) are flagged; "
                          "phi_qs_deg / c_qs_kPa: the envelope of the quasi-static tests alone"},
            {"tests", [&] {
               std::size_t n = 0;
               for (const Fit::Set& s : f.sets) n += s.points.size();
               return n;
             }()},
            {"tests_not_quasi_static", [&] {
               std::size_t n = 0;
               for (const Fit::Set& s : f.sets) n += s.not_quasi_static;
               return n;
             }()},
            {"tests_peak_at_end", [&] {
               std::size_t n = 0;
               for (const Fit::Set& s : f.sets) n += s.peak_at_end;
               return n;
             }()},
            {"friction_sets", friction_sets},
            {"table_iii", table},
            {"law_bands", [&] {
               json bands = json::array();
               for (const LawBandRow& r : law_band_rows(f)) {
                 const double v = r.c_per_c_mu.value;
                 bands.push_back({{"phi_deg", r.phi_deg},
                                  {"tan_phi_mu", r.tan_phi_mu},
                                  {"phi_ci_deg", {finite_or_null(r.phi.lo), finite_or_null(r.phi.hi)}},
                                  {"c_per_c_mu_Pa_per_N_per_m", finite_or_null(v)},
                                  {"c_per_c_mu_ci", {finite_or_null(r.c_per_c_mu.lo), finite_or_null(r.c_per_c_mu.hi)}},
                                  {"c_rel_ci", {finite_or_null(r.c_per_c_mu.lo / v - 1.0), finite_or_null(r.c_per_c_mu.hi / v - 1.0)}}});
               }
               return bands;
             }()},
            {"sets", sets},
            {"commit", c.commit},
            {"settings", c.settings}};
  if (sweep) {
    json micro_sets = json::array();
    for (const MicroSet& m : sweep->sets) micro_sets.push_back({{"tan_phi_mu", m.tan_phi_mu}, {"c_mu_N", m.c_mu_N}});
    j["sweep"] = {{"name", sweep->name}, {"sets", micro_sets}, {"p_kPa", sweep->p_kPa}, {"side_m", sweep->side_m},
                  {"rate_per_s", sweep->rate_per_s}, {"tests", sweep->tests()}};
  }
  if (pool)
    j["jobs"] = {{"total", pool->jobs.size()}, {"cached", pool->cached}, {"done", pool->done},
                 {"failed", pool->failed}, {"wall_time_s", pool->wall_time_s}, {"workers", pool->workers}};
  return j;
}

void print_table(const Fit& f) {
  std::printf("demla calibrate: failure envelopes t = s sin(phi) + c cos(phi) per micro set\n"
              "(flags: q = tests not quasi-static, e = peak at the end (t at ed_max); both kept, see phi_qs)\n\n");
  std::printf("  %10s  %8s  %6s  %9s  %9s  %5s  %8s  %s\n", "tan_phi_mu", "c_mu(N/m)", "tests", "phi (deg)", "c (kPa)",
              "flags", "phi_qs", "status");
  for (const Fit::Set& s : f.sets) {
    char flags[32];
    std::snprintf(flags, sizeof flags, "%zuq%zue", s.not_quasi_static, s.peak_at_end);
    char qs[32] = "-";
    if (s.envelope_qs.status == cal::FitStatus::ok) std::snprintf(qs, sizeof qs, "%.2f", s.envelope_qs.phi_deg);
    std::printf("  %10g  %8g  %6zu  %9.3f  %9.3f  %5s  %8s  %s%s\n", s.tan_phi_mu, s.c_mu_N, s.points.size(),
                s.envelope.phi_deg, s.envelope.cohesion_Pa / 1e3, flags, qs, cal::to_string(s.envelope.status),
                s.c_mu_N > 0 && !s.in_cohesion_law ? " (above its c_lim)" : "");
  }
  std::printf("\n  per friction set: c_lim (envelopes parallel to the unbonded one, z <= 2), c = c0 + slope c_mu\n");
  for (const Fit::FrictionSet& fr : f.friction_sets) {
    std::printf("  tan %5g: c_lim %-13s %8.2f kPa", fr.tan_phi_mu, cal::to_string(fr.c_lim.status), fr.c_lim.c_lim_Pa / 1e3);
    if (fr.c_lim.status == cal::CLimStatus::ok || fr.c_lim.status == cal::CLimStatus::none_parallel)
      std::printf(" (first non-parallel %.2f)", fr.c_lim.c_first_nonparallel_Pa / 1e3);
    if (fr.slope_ok)
      std::printf("; slope %.4g Pa per N/m [%.4g, %.4g], c0 %.2f kPa, %zu sets", fr.c_of_c_mu.slope,
                  fr.c_of_c_mu.slope_ci.lo, fr.c_of_c_mu.slope_ci.hi, fr.c_of_c_mu.intercept / 1e3, fr.c_of_c_mu.n);
    std::printf("\n");
  }
  const cal::Calibration& c = f.calibration;
  std::printf("\n  phi = K1 + K2 phi_mu: K1 = %.3f deg [%.3f, %.3f], K2 = %.4f [%.4f, %.4f] (%s; paper: 11.2, 1.90)\n",
              c.K1_deg, c.K1_ci_deg.lo, c.K1_ci_deg.hi, c.K2, c.K2_ci.lo, c.K2_ci.hi, cal::to_string(f.friction.status));
  if (f.cohesion_fitted)
    std::printf("  c = K3 c_mu / tan(phi_mu)^K4: K3 = %.4g [%.4g, %.4g], K4 = %.4f [%.4f, %.4f] (paper: 775, 0.6)\n",
                c.K3_per_m, c.K3_ci_per_m.lo, c.K3_ci_per_m.hi, c.K4, c.K4_ci.lo, c.K4_ci.hi);
  else
    std::printf("  c = K3 c_mu / tan(phi_mu)^K4: not fitted (%s)\n", f.cohesion.message.c_str());
  if (f.cohesion_pointwise.status == cal::FitStatus::ok)
    std::printf("  (pointwise fit over the cohesive sets: K3 = %.4g, K4 = %.4f)\n", f.cohesion_pointwise.K3_per_m,
                f.cohesion_pointwise.K4);
  if (f.c_lim_is_lower_bound)
    std::printf("  c_lim >= %.3f kPa (paper: 220): no friction set brackets it\n", c.c_lim_Pa / 1e3);
  else
    std::printf("  c_lim = %.3f kPa, bracket [%.3f, %.3f], from tan_phi_mu %g (paper: 220)\n", c.c_lim_Pa / 1e3,
                c.c_lim_bracket_Pa.lo / 1e3, c.c_lim_bracket_Pa.hi / 1e3, f.c_lim_tan_phi_mu);
  std::printf("\n  Table III: (phi_mu deg, c_mu N/m) for target (phi, c); ours | paper's table | paper's laws\n");
  std::printf("  %5s %6s  %-26s  %-18s  %s\n", "phi", "c kPa", "ours", "paper (table)", "paper (laws)");
  for (const Fit::TableRow& r : f.table_iii) {
    char ours[96];
    if (r.ours.status == cal::MapStatus::ok)
      std::snprintf(ours, sizeof ours, "%6.2f %8.1f", r.ours.phi_mu_deg, r.ours.c_mu_N_per_m);
    else
      std::snprintf(ours, sizeof ours, "%6.2f (%6.1f) %s", r.ours.phi_mu_deg, r.ours_extrapolated_c_mu_N,
                    r.ours.status == cal::MapStatus::cohesion_above_c_lim   ? "c>c_lim"
                    : r.ours.status == cal::MapStatus::friction_above_range ? "tan>max"
                                                                            : cal::to_string(r.ours.status));
    std::printf("  %5g %6g  %-26s  %6.2f %8.1f     %6.2f %8.1f\n", r.phi_deg, r.c_kPa, ours, r.paper_phi_mu_deg,
                r.paper_c_mu_N, r.paper_law.phi_mu_deg, r.paper_law.c_mu_N_per_m);
  }
  std::printf("  (values in parentheses: the laws extrapolated past their range, flagged)\n");
  // The bands of the laws (what the calibration leaves uncertain in a macro phi and c).
  std::printf("\n  the laws' %g %% bands at a macro phi (the friction law's tan_phi_mu for it): phi, and c per c_mu\n",
              100.0 * f.friction.line.level);
  std::printf("  %6s  %10s  %-18s  %-32s\n", "phi", "tan_phi_mu", "phi band (deg)", "c / c_mu (Pa per N/m) band");
  for (const LawBandRow& r : law_band_rows(f)) {
    const double v = r.c_per_c_mu.value;
    std::printf("  %6g  %10.4f  [%6.2f, %6.2f]  %7.1f [%7.1f, %7.1f] (%+.1f %%, %+.1f %%)\n", r.phi_deg, r.tan_phi_mu, r.phi.lo,
                r.phi.hi, v, r.c_per_c_mu.lo, r.c_per_c_mu.hi, 100.0 * (r.c_per_c_mu.lo / v - 1.0),
                100.0 * (r.c_per_c_mu.hi / v - 1.0));
  }
}

// Files a run writes in --out (removed first, so nothing of an earlier run stays).
constexpr const char* kOutFiles[] = {
    "calibration.json", "calibration.txt", "points.csv", "table_iii.csv", "envelopes.dat", "phi_law.dat",
    "phi_band.dat", "c_law.dat", "c_slope.dat",
    "calibration_envelopes.gp", "calibration_envelopes_render.gp", "calibration_envelopes.png", "calibration_envelopes.svg",
    "calibration_phi.gp", "calibration_phi_render.gp", "calibration_phi.png", "calibration_phi.svg",
    "calibration_c.gp", "calibration_c_render.gp", "calibration_c.png", "calibration_c.svg",
    "calibration_slope.gp", "calibration_slope_render.gp", "calibration_slope.png", "calibration_slope.svg",
    // names of earlier versions
    "calibration.gp", "calibration_render.gp", "calibration.png", "calibration.svg", "gnuplot.log"};

std::string calibration_file_text(const cal::Calibration& c, const std::string& how) {
  return "# demla calibration (" + how + "): the laws the cliff uses to map (phi, c) to (phi_mu, c_mu)\n" +
         cal::to_text(c);
}

void write_figures(const fs::path& dir, const Fit& f) {
  const double deg = 180.0 / std::numbers::pi;
  const cal::Calibration& c = f.calibration;
  // (1) Envelopes in the s-t plane, one panel per friction set (paper figure 15): points per
  // c_mu (filled), flagged tests ringed, fitted lines.
  {
    std::ofstream dat(dir / "envelopes.dat");
    dat << "# per micro set (one index each, in the order of the sets): s_kPa t_kPa quasi_static peak_at_end\n";
    for (const Fit::Set& s : f.sets) {
      dat << "# tan_phi_mu " << s.tan_phi_mu << " c_mu " << s.c_mu_N << "\n";
      for (const Point& p : s.points)
        dat << p.s_kPa << ' ' << p.t_kPa << ' ' << (p.quasi_static ? 1 : 0) << ' ' << (p.peak_at_end ? 1 : 0) << '\n';
      dat << "\n\n";
    }
    dat.close();  // gnuplot reads it next
    std::ostringstream gp;
    const std::size_t nf = f.friction_sets.size();
    const std::size_t cols = nf <= 2 ? nf : (nf <= 4 ? 2 : 3), rows = (nf + cols - 1) / std::max<std::size_t>(cols, 1);
    gp << "set multiplot layout " << rows << "," << cols
       << " title 'failure envelopes t = s sin(phi) + c cos(phi); ringed: not quasi-static, boxed: peak at end'\n"
       << "set xlabel 's (kPa)'\nset ylabel 't (kPa)'\nset key top left font ',8'\nset xrange [0:*]\nset yrange [0:*]\n";
    for (const Fit::FrictionSet& fr : f.friction_sets) {
      gp << "set title 'tan(phi_mu) = " << fr.tan_phi_mu << "'\nplot ";
      bool first = true;
      int colour = 0;
      for (std::size_t i = 0; i < f.sets.size(); ++i) {
        const Fit::Set& s = f.sets[i];
        if (s.tan_phi_mu != fr.tan_phi_mu) continue;
        ++colour;
        if (!first) gp << ", ";
        first = false;
        gp << "'envelopes.dat' index " << i << " using 1:2 with points pt 7 lc " << colour << " title 'c_mu "
           << s.c_mu_N << " N/m'";
        gp << ", '' index " << i << " using 1:($3 == 0 ? $2 : 1/0) with points pt 6 ps 2 lc 'black' notitle";
        gp << ", '' index " << i << " using 1:($4 == 1 ? $2 : 1/0) with points pt 4 ps 2 lc 'black' notitle";
        if (s.envelope.status == cal::FitStatus::ok)
          gp << ", " << s.envelope.line.slope << " * x + " << s.envelope.line.intercept / 1e3 << " with lines lc "
             << colour << " notitle";
      }
      gp << "\n";
    }
    gp << "unset multiplot\n";
    calibrate::write_figure(dir, "calibration_envelopes", gp.str(), 1200, static_cast<int>(420 * rows));
  }
  // (2) phi against phi_mu: the unbonded envelopes' phi with their intervals, our law with its
  // 95 % confidence band (of the line), the paper's law dashed (paper figure 8b).
  {
    std::ofstream laws(dir / "phi_law.dat");
    laws << "# phi_mu_deg phi_deg phi_ci_lo phi_ci_hi (unbonded envelopes)\n";
    double xmax = 0;
    for (const Fit::Set& s : f.sets)
      if (s.c_mu_N == 0.0 && s.envelope.status == cal::FitStatus::ok) {
        const double x = std::atan(s.tan_phi_mu) * deg;
        xmax = std::max(xmax, x);
        laws << x << ' ' << s.envelope.phi_deg << ' ' << s.envelope.phi_ci_deg.lo << ' ' << s.envelope.phi_ci_deg.hi << '\n';
      }
    std::ofstream band(dir / "phi_band.dat");
    band << "# phi_mu_deg band_lo band_hi: 95 % confidence band of K1 + K2 phi_mu\n";
    if (f.friction.status == cal::FitStatus::ok)
      for (int k = 0; k <= 50; ++k) {
        const double x = (xmax + 2.0) * k / 50.0;
        const cal::LawBand b = cal::friction_law_band(f.friction, std::tan(x / deg));
        // (no degree of freedom: the band is the whole plane; drawn as the line)
        band << x << ' ' << (std::isfinite(b.lo) ? b.lo : b.value) << ' ' << (std::isfinite(b.hi) ? b.hi : b.value) << '\n';
      }
    laws.close();
    band.close();
    std::ostringstream gp;
    gp << "set xlabel 'phi_mu (deg)'\nset ylabel 'phi (deg)'\nset key top left\nset xrange [0:" << xmax + 2.0
       << "]\nset title sprintf('friction law: phi = %.2f + %.3f phi_mu (ours), 11.2 + 1.90 phi_mu (paper)', "
       << c.K1_deg << ", " << c.K2 << ")\n"
       << "plot 'phi_band.dat' using 1:2:3 with filledcurves fs transparent solid 0.25 lc 2 title '95 % band of the fit', "
       << "'phi_law.dat' using 1:2:3:4 with yerrorbars pt 7 lc 1 title 'DEM (unbonded envelopes, 95 % intervals)', "
       << c.K1_deg << " + " << c.K2 << " * x with lines lc 2 title 'fit', "
       << "11.2 + 1.90 * x with lines dt 2 lc 'black' title 'paper'\n";
    calibrate::write_figure(dir, "calibration_phi", gp.str(), 800, 600);
  }
  // (3) c against c_mu per friction set with the per-set lines and c_lim (paper figure 16a);
  // (4) the slopes against tan(phi_mu) with the power laws (paper figure 16b).
  {
    std::ofstream dat(dir / "c_law.dat");
    dat << "# per friction set (one index each): c_mu_N_per_m c_kPa c_ci_lo c_ci_hi in_law\n";
    double cmax = 0;
    for (const Fit::FrictionSet& fr : f.friction_sets) {
      dat << "# tan_phi_mu " << fr.tan_phi_mu << "\n";
      for (const Fit::Set& s : f.sets)
        if (s.tan_phi_mu == fr.tan_phi_mu && s.envelope.status == cal::FitStatus::ok) {
          dat << s.c_mu_N << ' ' << s.envelope.cohesion_Pa / 1e3 << ' ' << s.envelope.cohesion_ci_Pa.lo / 1e3 << ' '
              << s.envelope.cohesion_ci_Pa.hi / 1e3 << ' ' << (s.in_cohesion_law ? 1 : 0) << '\n';
          cmax = std::max(cmax, s.c_mu_N);
        }
      dat << "\n\n";
    }
    dat.close();
    std::ostringstream gp;
    gp << "set xlabel 'c_mu (N per m)'\nset ylabel 'c (kPa)'\nset key top left\nset xrange [0:" << cmax * 1.05
       << "]\nset title sprintf('cohesion against contact cohesion (open: above that set''s c_lim); "
          "dashed: c_lim = %.1f kPa', "
       << c.c_lim_Pa / 1e3 << ")\nplot ";
    for (std::size_t i = 0; i < f.friction_sets.size(); ++i) {
      const Fit::FrictionSet& fr = f.friction_sets[i];
      if (i) gp << ", ";
      gp << "'c_law.dat' index " << i << " using 1:($5 == 1 ? $2 : 1/0):3:4 with yerrorbars pt 7 lc " << i + 1
         << " title 'tan(phi_mu) = " << fr.tan_phi_mu << "', '' index " << i
         << " using 1:($5 == 0 ? $2 : 1/0) with points pt 6 ps 1.5 lc " << i + 1 << " notitle";
      if (fr.slope_ok) {
        // The line over the c_mu range it was fitted on.
        double xmax = 0;
        for (const Fit::Set& s : f.sets)
          if (s.tan_phi_mu == fr.tan_phi_mu && s.in_cohesion_law) xmax = std::max(xmax, s.c_mu_N);
        gp << ", (x <= " << xmax << " ? " << fr.c_of_c_mu.intercept / 1e3 << " + " << fr.c_of_c_mu.slope / 1e3
           << " * x : 1/0) with lines lc " << i + 1 << " notitle";
      }
    }
    gp << ", " << c.c_lim_Pa / 1e3 << " with lines dt 2 lc 'black' title 'c_lim'\n";
    calibrate::write_figure(dir, "calibration_c", gp.str(), 900, 600);

    std::ofstream sl(dir / "c_slope.dat");
    sl << "# tan_phi_mu slope_Pa_per_N_per_m ci_lo ci_hi (of c - c_mu per friction set)\n";
    for (const Fit::FrictionSet& fr : f.friction_sets)
      if (fr.slope_ok)
        sl << fr.tan_phi_mu << ' ' << fr.c_of_c_mu.slope << ' '
           << (std::isfinite(fr.c_of_c_mu.slope_ci.lo) ? fr.c_of_c_mu.slope_ci.lo : fr.c_of_c_mu.slope) << ' '
           << (std::isfinite(fr.c_of_c_mu.slope_ci.hi) ? fr.c_of_c_mu.slope_ci.hi : fr.c_of_c_mu.slope) << '\n';
    sl.close();
    std::ostringstream g2;
    g2 << "set xlabel 'tan(phi_mu)'\nset ylabel 'slope of c - c_mu (Pa per N/m = the paper''s kPa/kN)'\n"
       << "set key top right\nset logscale xy\nset xrange [0.03:" << std::max(0.5, c.tan_phi_mu_max + 0.1)
       << "]\nset samples 200\n"
       << "set title 'slope of the c - c_mu lines against tan(phi_mu) (log-log): power laws K3 / tan^K4'\nplot "
       << "'c_slope.dat' using 1:2:3:4 with yerrorbars pt 7 lc 1 title 'DEM (95 % intervals)'";
    if (f.cohesion_fitted)
      g2 << ", " << c.K3_per_m << " / x**" << c.K4 << " with lines lc 2 title sprintf('ours: %.0f / tan^%.2f', "
         << c.K3_per_m << ", " << c.K4 << ")";
    g2 << ", 775 / x**0.6 with lines dt 2 lc 'black' title 'paper: 775 / tan^0.6'\n";
    calibrate::write_figure(dir, "calibration_slope", g2.str(), 800, 600);
  }
}

void write_outputs(const fs::path& dir, const Fit& f, const json& j) {
  fs::create_directories(dir);
  std::ofstream(dir / "calibration.json") << j.dump(2) << '\n';
  std::ofstream(dir / "calibration.txt") << calibration_file_text(f.calibration, "demla calibrate");
  {
    std::ofstream out(dir / "points.csv");
    out << "tan_phi_mu,c_mu_N,p_kPa,s_kPa,t_kPa,phi_deg,peak_at_end,quasi_static\n";
    for (const Fit::Set& s : f.sets)
      for (const Point& p : s.points)
        out << p.tan_phi_mu << ',' << p.c_mu_N << ',' << p.p_kPa << ',' << p.s_kPa << ',' << p.t_kPa << ','
            << p.phi_deg << ',' << p.peak_at_end << ',' << p.quasi_static << '\n';
  }
  {
    std::ofstream out(dir / "table_iii.csv");
    out << "phi_deg,c_kPa,status,phi_mu_deg,tan_phi_mu,c_mu_N_per_m,c_mu_extrapolated_N_per_m,paper_phi_mu_deg,"
           "paper_c_mu_N_per_m,paper_law_phi_mu_deg,paper_law_c_mu_N_per_m\n";
    for (const Fit::TableRow& r : f.table_iii)
      out << r.phi_deg << ',' << r.c_kPa << ',' << cal::to_string(r.ours.status) << ',' << r.ours.phi_mu_deg << ','
          << r.ours.tan_phi_mu << ',' << (r.ours.status == cal::MapStatus::ok ? text::significant(r.ours.c_mu_N_per_m) : "") << ','
          << r.ours_extrapolated_c_mu_N << ',' << r.paper_phi_mu_deg << ',' << r.paper_c_mu_N << ','
          << r.paper_law.phi_mu_deg << ',' << r.paper_law.c_mu_N_per_m << '\n';
  }
  write_figures(dir, f);
}

// --write-data DIR: the calibration the cliff uses, DIR/demla.txt (cal::to_text, read by
// cal::load_calibration_file) and DIR/demla.json (the whole fit), with the commit and settings.
void write_data(const fs::path& dir, const Fit& f, const json& j) {
  fs::create_directories(dir);
  const std::string how = "written by `demla calibrate --write-data " + dir.string() +
                          "` from the full sweep; regenerate with that command (README, Calibration sweep)";
  dem::write_text_atomically(dir / "demla.txt", calibration_file_text(f.calibration, how));
  dem::write_text_atomically(dir / "demla.json", j.dump(2) + "\n");
}

void run_calibrate(const CalibrateOptions& o) {
  if (!o.study.empty()) {  // the side studies and convergence checks (cmd_calibrate_study.cpp)
    run_calibrate_study({o.study, o.out_given ? o.out : "out/calibrate/study-" + o.study, o.json, o.workers,
                         o.emit_jobs, o.collect, o.side_m, o.rate_per_s, o.ed_max});
    return;
  }
  if (!o.write_data.empty() && (o.quick || o.side_m > 0 || o.rate_per_s > 0))
    throw CLI::ValidationError("--write-data", "the calibration file comes from the full sweep: not with --quick, "
                                               "--side-m or --rate-per-s");
  if (!o.collect.empty()) {
    prepare_out_dir(o.out, kOutFiles);
    const std::vector<Point> pts = calibrate::read_results(fs::path(o.collect) / "results");
    if (pts.empty()) throw InputError("--collect: no result files in " + (fs::path(o.collect) / "results").string());
    Fit f = fit(pts, "collected from " + o.collect + ", " + std::to_string(pts.size()) + " tests");
    f.band_phi_deg.insert(f.band_phi_deg.end(), o.at_phi_deg.begin(), o.at_phi_deg.end());
    const json j = to_json(f, nullptr, nullptr);
    if (o.json) std::printf("%s\n", j.dump(2).c_str());
    else print_table(f);
    write_outputs(o.out, f, j);
    if (!o.write_data.empty()) write_data(o.write_data, f, j);
    return;
  }
  const Sweep sweep = make_sweep(o);
  const fs::path root = o.emit_jobs.empty() ? fs::path(o.out) : fs::path(o.emit_jobs);
  const fs::path results = root / "results";
  fs::create_directories(results);
  const std::vector<compare::Job> jobs = calibrate::make_jobs(sweep, results);
  if (!o.emit_jobs.empty()) {
    const std::size_t n = compare::write_job_list(root, jobs);
    std::printf("wrote %zu jobs to %s/jobs.txt and slurm_array.sh; run them with\n"
                "  parallel --will-cite --jobs N -a %s/jobs.txt      (or sbatch --array=1-%zu %s/slurm_array.sh)\n"
                "then fit with: demla calibrate --collect %s\n",
                n, root.string().c_str(), root.string().c_str(), n, root.string().c_str(), root.string().c_str());
    return;
  }
  prepare_out_dir(o.out, kOutFiles);
  const compare::PoolReport rep = calibrate::run_pool(jobs, o.workers, root / "logs", "demla calibrate");
  const std::vector<Point> pts = calibrate::read_results(jobs);
  const std::string settings = "sweep " + sweep.name + " (" + std::to_string(sweep.sets.size()) + " micro sets x " +
                               std::to_string(sweep.p_kPa.size()) + " pressures = " + std::to_string(jobs.size()) +
                               " tests), side " + num(sweep.side_m) + " m, rate " + num(sweep.rate_per_s) +
                               " /s, DF bonds, seed 1";
  Fit f = fit(pts, settings);
  f.band_phi_deg.insert(f.band_phi_deg.end(), o.at_phi_deg.begin(), o.at_phi_deg.end());
  const json j = to_json(f, &sweep, &rep);
  if (o.json) std::printf("%s\n", j.dump(2).c_str());
  else {
    print_table(f);
    std::printf("\n  %s (%zu cached) in %.1f s on %s; wrote %s/calibration.json, calibration.txt, "
                "table_iii.csv, figures\n",
                compare::counted(jobs.size(), "test").c_str(), rep.cached, rep.wall_time_s,
                compare::counted(static_cast<std::size_t>(rep.workers), "worker").c_str(), o.out.c_str());
  }
  write_outputs(o.out, f, j);
  if (!o.write_data.empty()) {
    write_data(o.write_data, f, j);
    if (!o.json) std::printf("  wrote the calibration file %s/demla.txt (and demla.json)\n", o.write_data.c_str());
  }
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* sub = app.add_subcommand("calibrate", "Micro-macro calibration sweep of biaxial tests: the laws phi(phi_mu), "
                                                  "c(c_mu), c_lim, Table III");
  sub->add_flag("--quick", o->quick, "A reduced sweep (27 tests on the paper's specimen, a few minutes on 2 cores)");
  sub->add_flag("--json", o->json, "Print one JSON object instead of the table");
  sub->add_option("--out", o->out, "Folder for the results, logs, calibration.json/.txt, table_iii.csv and figures")
      ->capture_default_str()
      ->type_name("DIR");
  sub->add_option("--workers", o->workers, "Tests run at once (0 = one per core)")->capture_default_str()->check(integer_in(0, 1024));
  sub->add_option("--emit-jobs", o->emit_jobs, "Write the sweep as a job list (GNU parallel, Slurm) in DIR instead of running it")
      ->type_name("DIR");
  sub->add_option("--collect", o->collect, "Fit from the result files of DIR/results (an emitted sweep) without running")
      ->type_name("DIR");
  sub->add_option("--side-m", o->side_m, "Specimen side (m) instead of the sweep's")->check(finite_in(0, true, 10, false));
  sub->add_option("--rate-per-s", o->rate_per_s, "Axial strain rate (1/s) instead of the sweep's")->check(finite_in(0, true, 1e3, false));
  sub->add_option("--write-data", o->write_data, "Also write the calibration the cliff uses as DIR/demla.txt and "
                                                 "DIR/demla.json (full sweep only; e.g. data/calibration)")
      ->type_name("DIR");
  sub->add_option("--study", o->study, "Run a side study instead of the sweep: stiffness, kp, bond-models, rotation, "
                                       "rate, size, friction-stiffness")
      ->check(CLI::IsMember(study_names()));
  sub->add_option("--at", o->at_phi_deg, "Also give the laws' 95 % bands (phi, and c per c_mu) at this macro phi in deg "
                                        "(repeatable; the cliff's: 34)")
      ->check(finite_in(0, true, 90, true));
  sub->add_option("--ed-max", o->ed_max, "With --study: loading stops at this ed instead of the study's")
      ->check(finite_in(0, true, 0.5, false));
  sub->callback([o, sub]() {
    o->out_given = sub->count("--out") > 0;
    run_calibrate(*o);
  });
}

}  // namespace demla::app
