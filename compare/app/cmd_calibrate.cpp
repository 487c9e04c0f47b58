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

#include "calibrate_study.hpp"
#include "commands.hpp"
#include "demla/compare/jobs.hpp"
#include "demla/compare/process.hpp"
#include "demla/dem/calibration.hpp"

namespace demla::app {

namespace {

namespace fs = std::filesystem;
namespace cal = dem::calibration;
using nlohmann::json;

struct CalibrateOptions {
  bool quick = false;
  bool json = false;
  std::string out = "out/calibrate";
  int workers = 0;
  std::string emit_jobs;
  std::string collect;
  double side_m = 0.0;       // 0: the sweep's default
  double rate_per_s = 0.0;   // 0: the sweep's default
  std::string study;         // --study NAME: a side study instead (cmd_calibrate_study.cpp)
  double ed_max = 0.0;       // --ed-max (studies only); 0: the study's
  bool out_given = false;    // --out on the command line (else a study writes to out/calibrate/study-NAME)
};

// The sweep: every (tan_phi_mu, c_mu) set at every confining pressure.
struct Sweep {
  std::vector<double> tan_phi_mu;
  std::vector<double> c_mu_N;       // 0 = unbonded
  std::vector<double> p_kPa;
  double side_m = 0.2;
  double rate_per_s = 0.1;
  std::string name;
};

Sweep make_sweep(const CalibrateOptions& o) {
  Sweep s;
  if (o.quick) {
    // A few minutes on 2 cores: three friction sets, two cohesions and the unbonded set, three
    // pressures (27 tests), on the paper's 0.2 m specimen at 0.25 /s (quasi-static with
    // tan_phi_mu = 0.2 at that rate, measured: I max 7.4e-4).
    s.tan_phi_mu = {0.1, 0.2, 0.3};
    s.c_mu_N = {0.0, 40.0, 80.0};
    s.p_kPa = {50.0, 150.0, 300.0};
    s.side_m = 0.2;
    s.rate_per_s = 0.25;
    s.name = "quick";
  } else {
    // The paper's ranges (tan_phi_mu to 0.3, c_mu giving c up to c_lim, p 0-500 kPa), on the
    // paper's 0.2 m specimen.
    s.tan_phi_mu = {0.1, 0.15, 0.2, 0.3};
    s.c_mu_N = {0.0, 10.0, 20.0, 40.0, 80.0};
    s.p_kPa = {50.0, 100.0, 200.0, 300.0, 500.0};
    s.side_m = 0.2;
    s.rate_per_s = 0.1;
    s.name = "full";
  }
  if (o.side_m > 0) s.side_m = o.side_m;
  if (o.rate_per_s > 0) s.rate_per_s = o.rate_per_s;
  return s;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string self_exe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("demla") : p.string();
}

std::vector<compare::Job> make_jobs(const Sweep& s, const fs::path& results_dir) {
  std::vector<compare::Job> jobs;
  const std::string exe = self_exe();
  for (double tan : s.tan_phi_mu)
    for (double c : s.c_mu_N)
      for (double p : s.p_kPa) {
        std::vector<std::string> args = {"biaxial", "--tan-phi-mu", num(tan)};
        if (c > 0) args.insert(args.end(), {"--cohesion-N", num(c), "--bond-model", "DF"});  // else unbonded
        args.insert(args.end(), {"--p-kPa", num(p), "--side-m", num(s.side_m), "--rate-per-s", num(s.rate_per_s),
                                 "--threads", "1"});
        std::string key;
        for (const std::string& a : args) key += a + '\n';
        const std::string hash = compare::content_hash(key);
        std::vector<std::string> argv = {exe, "--quiet"};
        argv.insert(argv.end(), args.begin(), args.end());
        argv.push_back("--result");
        argv.push_back((results_dir / (hash + ".json")).string());
        jobs.push_back({hash, argv, results_dir / (hash + ".json")});
      }
  return jobs;
}

// One biaxial result, as the fit reads it.
struct Point {
  double tan_phi_mu = 0, c_mu_N = 0, p_kPa = 0;
  double s_kPa = 0, t_kPa = 0, phi_deg = 0;
  bool peak_at_end = false, quasi_static = false;
  std::string file;
};

std::vector<Point> read_results(const fs::path& dir) {
  std::vector<Point> pts;
  if (!fs::is_directory(dir)) throw InputError("--collect: no folder " + dir.string());
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    std::ifstream in(f);
    json j;
    try {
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
      pts.push_back(p);
    } catch (const std::exception& e) {
      throw InputError(f.string() + ": not a demla biaxial result (" + e.what() + ")");
    }
  }
  return pts;
}

struct Fit {
  struct Set {
    double tan_phi_mu = 0, c_mu_N = 0;
    std::vector<Point> points;
    cal::Envelope envelope;
  };
  std::vector<Set> sets;
  cal::FrictionLaw friction;
  std::vector<cal::CLim> c_lims;
  double c_lim_Pa = 0;
  bool c_lim_is_lower_bound = false;  // no friction set bracketed it: at least c_lim_Pa
  cal::CohesionLaw cohesion;
  cal::Calibration calibration;
  bool cohesion_fitted = false;
};

Fit fit(const std::vector<Point>& pts, const std::string& settings) {
  Fit f;
  std::map<std::pair<double, double>, std::vector<Point>> by_set;
  for (const Point& p : pts) by_set[{p.tan_phi_mu, p.c_mu_N}].push_back(p);
  for (auto& [key, v] : by_set) {
    Fit::Set s;
    s.tan_phi_mu = key.first;
    s.c_mu_N = key.second;
    s.points = v;
    std::vector<cal::FailurePoint> fp;
    for (const Point& p : v) fp.push_back({p.s_kPa * 1e3, p.t_kPa * 1e3});
    s.envelope = cal::fit_envelope(fp);
    f.sets.push_back(s);
  }
  // Friction law from the cohesionless envelopes.
  std::vector<double> tans, phis;
  for (const Fit::Set& s : f.sets)
    if (s.c_mu_N == 0.0 && s.envelope.status == cal::FitStatus::ok) {
      tans.push_back(s.tan_phi_mu);
      phis.push_back(s.envelope.phi_deg);
    }
  f.friction = cal::fit_friction_law(tans, phis);
  // c_lim per friction set, then the cohesion law from the cohesive sets below it.
  std::map<double, std::vector<cal::EnvelopeAtCohesion>> by_tan;
  for (const Fit::Set& s : f.sets) by_tan[s.tan_phi_mu].push_back({s.c_mu_N, s.envelope});
  for (auto& [tan, v] : by_tan) f.c_lims.push_back(cal::find_c_lim(v));
  // A friction set whose envelopes all stay parallel gives only a lower bound of c_lim (the
  // largest cohesion tested); the sets that bracket it give the limit. The smallest bracketed
  // limit bounds the cohesion law's data; without one, c_lim is reported as a lower bound
  // and every cohesive set enters the law.
  double bracketed = std::numeric_limits<double>::infinity();
  for (const cal::CLim& cl : f.c_lims)
    if (cl.status == cal::CLimStatus::ok || cl.status == cal::CLimStatus::none_parallel)
      bracketed = std::min(bracketed, cl.c_lim_Pa);
  f.c_lim_is_lower_bound = !std::isfinite(bracketed);
  f.c_lim_Pa = f.c_lim_is_lower_bound ? cal::conservative_c_lim(f.c_lims) : bracketed;
  std::vector<cal::CohesionPoint> cps;
  for (const Fit::Set& s : f.sets)
    if (s.c_mu_N > 0 && s.tan_phi_mu > 0 && s.envelope.status == cal::FitStatus::ok && s.envelope.cohesion_Pa > 0 &&
        (f.c_lim_is_lower_bound || s.envelope.cohesion_Pa <= f.c_lim_Pa))
      cps.push_back({s.tan_phi_mu, s.c_mu_N, s.envelope.cohesion_Pa});
  f.cohesion = cal::fit_cohesion_law(cps);
  f.cohesion_fitted = f.cohesion.status == cal::FitStatus::ok;
  double tan_max = 0;
  for (const Fit::Set& s : f.sets) tan_max = std::max(tan_max, s.tan_phi_mu);
  std::string commit = "unknown";
  {
    const fs::path log = fs::temp_directory_path() / ("demla_git_" + std::to_string(::getpid()));
    compare::ProcessOptions po;
    po.stdout_file = log;
    po.stderr_file = log.string() + ".err";
    if (compare::run_program({"git", "rev-parse", "--short", "HEAD"}, po).ok()) {
      std::ifstream in(log);
      std::getline(in, commit);
    }
    std::error_code ec;
    fs::remove(log, ec);
    fs::remove(log.string() + ".err", ec);
  }
  f.calibration = cal::make_calibration(f.friction, f.cohesion, f.c_lim_Pa, {f.c_lim_Pa, f.c_lim_Pa}, tan_max,
                                        commit, settings);
  return f;
}

json interval(const cal::Interval& i) { return json::array({i.lo, i.hi}); }

json to_json(const Fit& f, const Sweep* sweep, const compare::PoolReport* pool) {
  json sets = json::array();
  for (const Fit::Set& s : f.sets) {
    json pts = json::array();
    for (const Point& p : s.points)
      pts.push_back({{"p_kPa", p.p_kPa}, {"s_kPa", p.s_kPa}, {"t_kPa", p.t_kPa}, {"phi_deg", p.phi_deg},
                     {"peak_at_end", p.peak_at_end}, {"quasi_static", p.quasi_static}});
    sets.push_back({{"tan_phi_mu", s.tan_phi_mu},
                    {"c_mu_N", s.c_mu_N},
                    {"envelope_status", cal::to_string(s.envelope.status)},
                    {"phi_deg", s.envelope.phi_deg},
                    {"phi_ci_deg", interval(s.envelope.phi_ci_deg)},
                    {"c_kPa", s.envelope.cohesion_Pa / 1e3},
                    {"c_ci_kPa", {s.envelope.cohesion_ci_Pa.lo / 1e3, s.envelope.cohesion_ci_Pa.hi / 1e3}},
                    {"failure_points", pts}});
  }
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
            {"c_lim_is_lower_bound", f.c_lim_is_lower_bound},
            {"friction_law_status", cal::to_string(f.friction.status)},
            {"cohesion_law_status", cal::to_string(f.cohesion.status)},
            {"cohesion_law_message", f.cohesion.message},
            {"sets", sets},
            {"commit", c.commit},
            {"settings", c.settings}};
  if (sweep) j["sweep"] = {{"name", sweep->name}, {"tan_phi_mu", sweep->tan_phi_mu}, {"c_mu_N", sweep->c_mu_N},
                           {"p_kPa", sweep->p_kPa}, {"side_m", sweep->side_m}, {"rate_per_s", sweep->rate_per_s}};
  if (pool)
    j["jobs"] = {{"total", pool->jobs.size()}, {"cached", pool->cached}, {"done", pool->done},
                 {"failed", pool->failed}, {"wall_time_s", pool->wall_time_s}, {"workers", pool->workers}};
  return j;
}

void print_table(const Fit& f) {
  std::printf("demla calibrate: failure envelopes t = s sin(phi) + c cos(phi) per micro set\n\n");
  std::printf("  %10s  %8s  %6s  %9s  %9s  %s\n", "tan_phi_mu", "c_mu (N)", "points", "phi (deg)", "c (kPa)", "status");
  for (const Fit::Set& s : f.sets)
    std::printf("  %10g  %8g  %6zu  %9.3f  %9.3f  %s\n", s.tan_phi_mu, s.c_mu_N, s.points.size(), s.envelope.phi_deg,
                s.envelope.cohesion_Pa / 1e3, cal::to_string(s.envelope.status));
  const cal::Calibration& c = f.calibration;
  std::printf("\n  phi = K1 + K2 phi_mu: K1 = %.3f deg [%.3f, %.3f], K2 = %.4f [%.4f, %.4f] (%s; paper: 11.2, 1.90)\n",
              c.K1_deg, c.K1_ci_deg.lo, c.K1_ci_deg.hi, c.K2, c.K2_ci.lo, c.K2_ci.hi, cal::to_string(f.friction.status));
  if (f.cohesion_fitted)
    std::printf("  c = K3 c_mu / tan(phi_mu)^K4: K3 = %.4g [%.4g, %.4g], K4 = %.4f [%.4f, %.4f] (paper: 775, 0.6)\n",
                c.K3_per_m, c.K3_ci_per_m.lo, c.K3_ci_per_m.hi, c.K4, c.K4_ci.lo, c.K4_ci.hi);
  else
    std::printf("  c = K3 c_mu / tan(phi_mu)^K4: not fitted (%s)\n", f.cohesion.message.c_str());
  std::printf("  c_lim %s %.3f kPa (paper: 220)%s\n", f.c_lim_is_lower_bound ? ">=" : "=", c.c_lim_Pa / 1e3,
              f.c_lim_is_lower_bound ? ": every envelope stayed parallel, the largest cohesion tested" : "");
}

void write_outputs(const fs::path& dir, const Fit& f, const json& j) {
  fs::create_directories(dir);
  {
    std::ofstream out(dir / "calibration.json");
    out << j.dump(2) << '\n';
  }
  {
    std::ofstream out(dir / "calibration.txt");
    out << "# demla calibration (demla calibrate): the laws the cliff uses to map (phi, c) to (phi_mu, c_mu)\n"
        << cal::to_text(f.calibration);
  }
  {
    std::ofstream out(dir / "points.csv");
    out << "tan_phi_mu,c_mu_N,p_kPa,s_kPa,t_kPa,phi_deg,peak_at_end,quasi_static\n";
    for (const Fit::Set& s : f.sets)
      for (const Point& p : s.points)
        out << p.tan_phi_mu << ',' << p.c_mu_N << ',' << p.p_kPa << ',' << p.s_kPa << ',' << p.t_kPa << ','
            << p.phi_deg << ',' << p.peak_at_end << ',' << p.quasi_static << '\n';
  }
  // Figures: the envelopes in the s-t plane; phi against phi_mu with both laws.
  {
    std::ofstream dat(dir / "envelopes.dat");
    for (const Fit::Set& s : f.sets) {
      dat << "# tan_phi_mu " << s.tan_phi_mu << " c_mu " << s.c_mu_N << "\n";
      for (const Point& p : s.points) dat << p.s_kPa << ' ' << p.t_kPa << '\n';
      dat << "\n\n";
    }
    std::ofstream laws(dir / "phi_law.dat");
    for (const Fit::Set& s : f.sets)
      if (s.c_mu_N == 0.0 && s.envelope.status == cal::FitStatus::ok)
        laws << std::atan(s.tan_phi_mu) * 180.0 / std::numbers::pi << ' ' << s.envelope.phi_deg << '\n';
    // calibration.gp draws both panels; calibration_render.gp renders it to PNG and SVG.
    const std::size_t last_set = f.sets.empty() ? 0 : f.sets.size() - 1;
    std::ofstream gp(dir / "calibration.gp");
    gp << "# demla calibrate: failure envelopes and the friction law. Run here: gnuplot calibration_render.gp\n"
       << "set multiplot layout 1,2\nset xlabel 's (kPa)'\nset ylabel 't (kPa)'\nset key top left\n"
       << "set title 'failure envelopes (one per micro set, in points.csv order)'\n"
       << "plot for [i=0:" << last_set << "] 'envelopes.dat' index i with linespoints pt 7 title sprintf('set %d', i+1)\n"
       << "set xlabel 'phi_mu (deg)'\nset ylabel 'phi (deg)'\nset title 'friction law'\n"
       << "plot 'phi_law.dat' with points pt 7 title 'DEM', " << f.calibration.K1_deg << " + " << f.calibration.K2
       << " * x title 'fit', 11.2 + 1.90 * x dt 2 title 'paper'\nunset multiplot\n";
    std::ofstream render(dir / "calibration_render.gp");
    render << "set terminal pngcairo size 1200,500 font 'sans,10' noenhanced\nset output 'calibration.png'\n"
           << "load 'calibration.gp'\nset terminal svg size 1200,500 noenhanced\nset output 'calibration.svg'\n"
           << "load 'calibration.gp'\nset output\n";
  }
  // A failed figure is a warning here: the fitted laws are the result.
  try {
    if (!render_gnuplot(dir, "calibration_render.gp", "gnuplot.log"))
      std::fprintf(stderr, "demla calibrate: gnuplot not found: no figures\n");
  } catch (const CommandError& e) {
    std::fprintf(stderr, "demla calibrate: %s\n", e.what());
  }
}

void run_calibrate(const CalibrateOptions& o) {
  const bool quiet = global_options().quiet;
  if (!o.study.empty()) {  // the side studies and convergence checks (cmd_calibrate_study.cpp)
    run_calibrate_study({o.study, o.out_given ? o.out : "out/calibrate/study-" + o.study, o.json, o.workers,
                         o.emit_jobs, o.collect, o.side_m, o.rate_per_s, o.ed_max});
    return;
  }
  if (!o.collect.empty()) {
    const std::vector<Point> pts = read_results(fs::path(o.collect) / "results");
    if (pts.empty()) throw InputError("--collect: no result files in " + (fs::path(o.collect) / "results").string());
    const Fit f = fit(pts, "collected from " + o.collect);
    const json j = to_json(f, nullptr, nullptr);
    if (o.json) std::printf("%s\n", j.dump(2).c_str());
    else print_table(f);
    write_outputs(o.out, f, j);
    return;
  }
  const Sweep sweep = make_sweep(o);
  const fs::path root = o.emit_jobs.empty() ? fs::path(o.out) : fs::path(o.emit_jobs);
  const fs::path results = root / "results";
  fs::create_directories(results);
  const std::vector<compare::Job> jobs = make_jobs(sweep, results);
  if (!o.emit_jobs.empty()) {
    const std::size_t n = compare::write_job_list(root, jobs);
    std::printf("wrote %zu jobs to %s/jobs.txt and slurm_array.sh; run them with\n"
                "  parallel --will-cite --jobs N -a %s/jobs.txt      (or sbatch --array=1-%zu %s/slurm_array.sh)\n"
                "then fit with: demla calibrate --collect %s\n",
                n, root.string().c_str(), root.string().c_str(), n, root.string().c_str(), root.string().c_str());
    return;
  }
  compare::PoolOptions po;
  po.workers = o.workers;
  po.log_dir = root / "logs";
  const bool tty = isatty(fileno(stderr)) != 0;
  po.on_job_end = [&](const compare::JobStatus& st, std::size_t done, std::size_t total) {
    if (quiet) return;
    if (tty) std::fprintf(stderr, "\r\033[Kdemla calibrate: %zu / %zu biaxial tests (%s)", done, total, to_string(st.outcome));
    else std::fprintf(stderr, "demla calibrate: %zu / %zu %s %s %.1f s\n", done, total, st.id.c_str(), to_string(st.outcome), st.wall_time_s);
    if (tty && done == total) std::fprintf(stderr, "\n");
  };
  const compare::PoolReport rep = compare::run_jobs(jobs, po);
  if (!rep.all_ok()) {
    for (const compare::JobStatus& s : rep.jobs)
      if (s.outcome == compare::JobOutcome::failed || s.outcome == compare::JobOutcome::not_started)
        std::fprintf(stderr, "demla calibrate: job %s %s: %s\n", s.id.c_str(), to_string(s.outcome), s.message.c_str());
    throw CommandError(std::to_string(rep.failed + rep.not_started) + " of " + std::to_string(jobs.size()) +
                       " biaxial tests failed (logs in " + po.log_dir.string() + ")");
  }
  const std::vector<Point> pts = read_results(results);
  const std::string settings = "sweep " + sweep.name + ", side " + num(sweep.side_m) + " m, rate " +
                               num(sweep.rate_per_s) + " /s, " + std::to_string(jobs.size()) + " tests";
  const Fit f = fit(pts, settings);
  const json j = to_json(f, &sweep, &rep);
  if (o.json) std::printf("%s\n", j.dump(2).c_str());
  else {
    print_table(f);
    std::printf("\n  %zu tests (%zu cached) in %.1f s on %d workers; wrote %s/calibration.json, calibration.txt\n",
                jobs.size(), rep.cached, rep.wall_time_s, rep.workers, o.out.c_str());
  }
  write_outputs(o.out, f, j);
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* sub = app.add_subcommand("calibrate", "Micro-macro calibration sweep of biaxial tests: the laws phi(phi_mu), "
                                                  "c(c_mu), c_lim");
  sub->add_flag("--quick", o->quick, "A reduced sweep (27 tests on the paper's specimen, a few minutes on 2 cores)");
  sub->add_flag("--json", o->json, "Print one JSON object instead of the table");
  sub->add_option("--out", o->out, "Folder for the results, logs, calibration.json/.txt and figures")->capture_default_str();
  sub->add_option("--workers", o->workers, "Tests run at once (0 = one per core)")->capture_default_str()->check(integer_in(0, 1024));
  sub->add_option("--emit-jobs", o->emit_jobs, "Write the sweep as a job list (GNU parallel, Slurm) in DIR instead of running it");
  sub->add_option("--collect", o->collect, "Fit from the result files of DIR/results (an emitted sweep) without running");
  sub->add_option("--side-m", o->side_m, "Specimen side (m) instead of the sweep's")->check(finite_in(0, true, 10, false));
  sub->add_option("--rate-per-s", o->rate_per_s, "Axial strain rate (1/s) instead of the sweep's")->check(finite_in(0, true, 1e3, false));
  sub->add_option("--study", o->study, "Run a side study instead of the sweep: stiffness, kp, bond-models, rotation, "
                                       "rate, size")
      ->check(CLI::IsMember(study_names()));
  sub->add_option("--ed-max", o->ed_max, "With --study: loading stops at this ed instead of the study's")
      ->check(finite_in(0, true, 0.5, false));
  sub->callback([o, sub]() {
    o->out_given = sub->count("--out") > 0;
    run_calibrate(*o);
  });
}

}  // namespace demla::app
