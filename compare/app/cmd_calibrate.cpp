// `demla calibrate [--quick | --sweep NAME] [--json] [--out DIR] [--workers N] [--emit-jobs DIR] [--collect DIR]
//                  [--side-m L] [--rate-per-s R] [--write-data DIR] [--at PHI]...`:
// the micro-macro calibration sweep of the bonded DEM (paper, sections 3-4); with
// `--study NAME [--ed-max E]` one of its side studies instead. The tests, the fit rules and the
// studies are dem/experiments' (calibration_fit.hpp, calibration_studies.hpp); here they run.
//
// Each test is one `demla biaxial ... --result FILE` job (compare/jobs.hpp biaxial_test_jobs)
// whose files are named by the hash of its arguments, so a repeated sweep reruns nothing and an
// interrupted one resumes. By default the jobs run on a local pool (one per core, progress and ETA on stderr,
// Ctrl-C keeps what finished); --emit-jobs DIR writes them as a job list for GNU parallel or a
// Slurm array instead, and --collect DIR reads their results, whichever route made them.
// Output in --out DIR (a study: out/calibrate/study-NAME by default): the table (or --json the
// record), the fit's files (calibration.json, calibration.txt, points.csv, table_iii.csv) or
// the study's (study.txt, study.json), and the figures (gnuplot, no shell).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "demla/compare/comparison.hpp"
#include "demla/compare/jobs.hpp"
#include "demla/compare/process.hpp"
#include "demla/compare/progress.hpp"
#include "demla/experiments/calibration_fit.hpp"
#include "demla/experiments/calibration_studies.hpp"

namespace demla::app {

namespace {

namespace fs = std::filesystem;
namespace cal = dem::calibration;

// ---- The tests as jobs ---------------------------------------------------------------------

// Runs the jobs on the local pool (0 workers = one per core) with progress on a terminal or one
// status line per test otherwise (nothing with --quiet); logs in log_dir. Ctrl-C stops starting
// jobs (Interrupted, saying what was kept); a failed test is a CommandError naming it.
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
    // Cached tests get no status line of their own (the final line and the JSON count them).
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

cal::JobsSummary jobs_summary(const compare::PoolReport& r) {
  return {r.jobs.size(), r.cached, r.done, r.failed, r.wall_time_s, r.workers};
}

// --emit-jobs: the job list and how to run and collect it.
void emit_jobs(const fs::path& root, const std::vector<compare::Job>& jobs, const std::string& what,
               const std::string& then) {
  const std::size_t n = compare::write_job_list(root, jobs);
  std::printf("wrote %zu jobs%s to %s/jobs.txt and slurm_array.sh; run them with\n"
              "  parallel --will-cite --jobs N -a %s/jobs.txt      (or sbatch %s/slurm_array.sh)\n"
              "then%s %s\n",
              n, what.c_str(), root.string().c_str(), root.string().c_str(), root.string().c_str(), then.c_str(),
              root.string().c_str());
}

// Renders a gnuplot script in dir; a missing gnuplot or a failed render is a warning (the
// numbers are in the JSON): "<missing>" or "<failed>: <why>" on stderr.
void render(const fs::path& dir, const std::string& script, const std::string& log, const std::string& missing,
            const std::string& failed) {
  try {
    if (!render_gnuplot(dir, script, log)) std::fprintf(stderr, "%s\n", missing.c_str());
  } catch (const CommandError& e) {
    std::fprintf(stderr, "%s: %s\n", failed.c_str(), e.what());
  }
}

// ---- The command ---------------------------------------------------------------------------

struct CalibrateOptions {
  bool quick = false;                // --quick: --sweep quick
  std::string sweep = "full";        // --sweep NAME
  bool json = false;
  std::string out = "out/calibrate";
  int workers = 0;
  std::string emit_jobs;
  std::string collect;
  double side_m = 0.0;       // 0: the sweep's default
  double rate_per_s = 0.0;   // 0: the sweep's default
  std::string write_data;    // --write-data DIR: the calibration file the cliff uses
  std::string study;         // --study NAME: a side study instead
  double ed_max = 0.0;       // --ed-max (studies only); 0: the study's
  bool out_given = false;    // --out on the command line (else a study writes to out/calibrate/study-NAME)
  std::vector<double> at_phi_deg;  // --at PHI: the laws' bands at these macro phi too
};

void run_study(const CalibrateOptions& o) {
  cal::Study study;
  try {
    study = cal::make_study({o.study, o.side_m, o.rate_per_s, o.ed_max});
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  const fs::path root = !o.emit_jobs.empty() ? fs::path(o.emit_jobs)
                        : !o.collect.empty() ? fs::path(o.collect)
                        : o.out_given        ? fs::path(o.out)
                                             : fs::path("out/calibrate/study-" + o.study);
  const fs::path results = root / "results";
  fs::create_directories(results);
  const compare::BiaxialTestJobs t = compare::biaxial_test_jobs(cal::study_tests(study), results, self_exe());
  if (!o.emit_jobs.empty())
    return emit_jobs(root, t.jobs, " of study " + study.name, ": demla calibrate --study " + study.name + " --collect");
  cal::JobsSummary summary;
  if (o.collect.empty())
    summary = jobs_summary(run_pool(t.jobs, o.workers, root / "logs", "demla calibrate --study " + study.name));
  const cal::StudyOutput out = cal::write_study(study, t.files, root, results, o.collect.empty() ? &summary : nullptr);
  std::printf("%s", (o.json ? out.json_text : out.text).c_str());
  std::fflush(stdout);
  if (!out.render_script.empty())
    render(root, out.render_script, "study_gnuplot.log", "demla calibrate: gnuplot not found: no figures", "demla calibrate");
}

void run_calibrate(const CalibrateOptions& o) {
  if (!o.study.empty()) return run_study(o);
  const std::string sweep_name = o.quick ? std::string("quick") : o.sweep;
  if (!o.write_data.empty() && (sweep_name == "quick" || o.side_m > 0 || o.rate_per_s > 0))
    throw CLI::ValidationError("--write-data", "the calibration files come from the full or the fine sweep: not with "
                                               "--quick, --side-m or --rate-per-s");
  const cal::Sweep sweep = cal::calibration_sweep(sweep_name, o.side_m, o.rate_per_s);
  // The full sweep writes the calibration the cliff uses, the fine one the calibration that
  // judges the runs at the cliff's friction (demla compare --calibration).
  const std::string data_stem = sweep_name == "fine" ? "demla-fine" : "demla";
  std::vector<fs::path> files, tension_files;
  cal::SweepResults collected;
  std::string settings;
  compare::PoolReport rep;
  if (!o.collect.empty()) {  // every result in DIR/results, by name: biaxial and tension records
    const fs::path dir = fs::path(o.collect) / "results";
    if (!fs::is_directory(dir)) throw InputError("--collect: no folder " + dir.string());
    prepare_out_dir(o.out, cal::calibration_output_files());
    std::vector<fs::path> found;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".json") found.push_back(e.path());
    std::sort(found.begin(), found.end());
    try {
      collected = cal::load_sweep_results(found);  // each file read once: biaxial or tension by its command
    } catch (const dem::RecordError& e) {
      throw InputError(e.what());
    }
    if (collected.tests.empty()) throw InputError("--collect: no result files in " + dir.string());
    settings = "collected from " + o.collect + ", " + std::to_string(collected.tests.size()) + " tests" +
               (collected.tension.empty() ? "" : ", " + std::to_string(collected.tension.size()) + " tension tests");
  } else {
    const fs::path root = o.emit_jobs.empty() ? fs::path(o.out) : fs::path(o.emit_jobs);
    fs::create_directories(root / "results");
    // One pool: the biaxial tests, then the tension tests (the same job mechanics: args, a
    // result file by their hash, cached).
    std::vector<cal::BiaxialTestRequest> requests = cal::sweep_tests(sweep);
    const std::size_t n_biaxial = requests.size();
    for (cal::BiaxialTestRequest& r : cal::sweep_tension_tests(sweep)) requests.push_back(std::move(r));
    const compare::BiaxialTestJobs t = compare::biaxial_test_jobs(requests, root / "results", self_exe());
    if (!o.emit_jobs.empty()) return emit_jobs(root, t.jobs, "", " fit with: demla calibrate --collect");
    prepare_out_dir(o.out, cal::calibration_output_files());
    rep = run_pool(t.jobs, o.workers, root / "logs", "demla calibrate");
    for (std::size_t k = 0; k < t.files.size(); ++k) (k < n_biaxial ? files : tension_files).push_back(t.files[k].record);
    settings = cal::sweep_settings(sweep);
  }
  std::vector<cal::SweepTest>& tests = collected.tests;
  std::vector<cal::TensionResult>& tension = collected.tension;
  if (o.collect.empty()) {
    try {
      tests = cal::load_sweep_tests(files);
      tension = cal::load_tension_results(tension_files);
    } catch (const dem::RecordError& e) {
      throw InputError(e.what());
    }
  }
  const cal::CalibrationFit fit = cal::fit_calibration(tests, compare::git_commit(), settings, o.at_phi_deg, tension);
  const cal::JobsSummary summary = jobs_summary(rep);
  const bool ran = o.collect.empty();
  const std::string record = cal::calibration_record_text(
      cal::calibration_record(fit, ran ? &sweep : nullptr, ran ? &summary : nullptr));
  if (o.json) std::printf("%s", record.c_str());
  else std::printf("%s", cal::calibration_table_text(fit).c_str());
  if (!o.json && ran)
    std::printf("\n  %s%s (%zu cached) in %.1f s on %s; wrote %s/calibration.json, calibration.txt, "
                "table_iii.csv, figures\n",
                compare::counted(files.size(), "test").c_str(),
                tension_files.empty() ? "" : (" and " + compare::counted(tension_files.size(), "tension test")).c_str(),
                rep.cached, rep.wall_time_s,
                compare::counted(static_cast<std::size_t>(rep.workers), "worker").c_str(), o.out.c_str());
  for (const std::string& name : cal::write_calibration_outputs(o.out, fit, record))
    render(o.out, name + "_render.gp", name + "_gnuplot.log", "demla: gnuplot not found: no figure " + name,
           "demla: figure " + name);
  if (!o.write_data.empty()) {
    cal::write_calibration_data(o.write_data, fit, record, data_stem);
    if (!o.json && ran)
      std::printf("  wrote the calibration file %s/%s.txt (and %s.json)\n", o.write_data.c_str(), data_stem.c_str(),
                  data_stem.c_str());
  }
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
  auto o = std::make_shared<CalibrateOptions>();
  CLI::App* sub = app.add_subcommand("calibrate", "Micro-macro calibration sweep of biaxial tests: the laws phi(phi_mu), "
                                                  "c(c_mu), c_lim, Table III");
  CLI::Option* quick =
      sub->add_flag("--quick", o->quick, "A reduced sweep (27 tests on the paper's specimen, a few minutes on 2 cores): --sweep quick");
  sub->add_option("--sweep", o->sweep, "The sweep: full (130 tests, the laws the cliff uses), quick (27), or fine (418 tests "
                                       "over tan(phi_mu) 0.25-0.35 on two specimens, and 14 more specimens on four of its sets: the bands "
                                       "at the cliff's friction)")
      ->capture_default_str()
      ->type_name("full|quick|fine")
      ->check(CLI::IsMember(std::vector<std::string>(cal::sweep_names().begin(), cal::sweep_names().end())))
      ->excludes(quick);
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
  sub->add_option("--write-data", o->write_data, "Also write the calibration as DIR/demla.txt and DIR/demla.json "
                                                 "(full sweep: the one the cliff uses), or DIR/demla-fine.txt and .json "
                                                 "(fine sweep: the one compare judges with); e.g. data/calibration")
      ->type_name("DIR");
  sub->add_option("--study", o->study, "Run a side study instead of the sweep: stiffness, kp, bond-models, rotation, "
                                       "rate, size, friction-stiffness")
      ->check(CLI::IsMember(cal::study_names()));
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
