// `demla compare [SCENE.toml] [--gates G.toml ...] [--out DIR] [--json] [--junit FILE]
//  [--refresh-gates G.toml] [--set KEY=VALUE ...] [--lambda L] [--failures N] [--threads T]
//  [--cache DIR] [--run DIR] [--no-figures] [--ladder [--ladder-lambda L ...] [--ladder-seeds N]
//  [--no-ladder-settings] [--workers N] [--emit-jobs DIR]] [--stability]`: the DEM cliff against limit analysis
// (comparison.hpp), the report (report.hpp, figures.hpp) and the accuracy gates (gates.hpp).
//
// A thin layer: inputs are checked first (the cliff file, every gate file, the output folder:
// exit 2 naming the file, line and key), then the DEM run is a job (`demla cliff`, cached in
// --cache by its inputs: a second compare reruns nothing), then the library builds the report,
// evaluates the gates and writes DIR/index.html, report.md, report.json, the CSVs and figures.
// Exit 0 when every gate holds, 1 when one fails (stderr names each, by how much) or a run
// could not finish, 2 for bad input.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibrate_jobs.hpp"
#include "cli_util.hpp"
#include "commands.hpp"
#include "demla/compare/comparison.hpp"
#include "demla/compare/dem_profile.hpp"
#include "demla/compare/figures.hpp"
#include "demla/compare/gates.hpp"
#include "demla/compare/jobs.hpp"
#include "demla/compare/ladder.hpp"
#include "demla/compare/progress.hpp"
#include "demla/compare/report.hpp"
#include "demla/compare/stability.hpp"
#include "demla/dem/scene_io.hpp"

namespace demla::app {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct CompareOptions {
  std::string scene = "data/scenes/cliff-uniform-small.toml";
  std::vector<std::string> gates;
  std::string out = "out/compare";
  std::string cache;  // default <out>/runs
  std::string run;    // a run folder made elsewhere (check_run_dir), instead of the cache's
  bool json = false;
  std::string junit;
  std::string refresh_gates;
  std::vector<std::string> set;
  std::optional<double> lambda;
  std::optional<std::uint32_t> failures;
  int threads = 1;
  bool figures = true;
  bool ladder = false;
  std::vector<double> ladder_lambdas;
  bool ladder_settings = true;
  int ladder_seeds = 1;
  std::vector<std::string> ladder_add;  // --ladder-add REPORT.json: comparisons made elsewhere
  int workers = 1;
  std::string emit_jobs;
  bool stability = false;
};

bool quiet() { return global_options().quiet; }

// Runs jobs on a pool in the background and, meanwhile, echoes the newest line of each running
// job's log every few seconds (the DEM runs print status lines, with their stage's ETA), so a
// long run shows progress; each job's end line gives the pool's ETA (the runs left at the pace
// of those run so far). Ctrl-C: no further run starts, the running ones stop at a checkpoint
// (they get the terminal's SIGINT too), and the command stops (exit 130) saying what was kept
// and how to resume.
compare::PoolReport run_with_progress(const std::vector<compare::Job>& jobs, int workers, const fs::path& log_dir,
                                      const char* what) {
  std::size_t to_run = 0;
  for (const compare::Job& j : jobs) to_run += fs::exists(j.result_file) ? 0 : 1;
  std::size_t ran = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const SigintFlag sigint;
  compare::PoolOptions po;
  po.workers = workers;
  po.log_dir = log_dir;
  po.stop_requested = [] { return SigintFlag::raised(); };
  po.on_job_end = [&](const compare::JobStatus& st, std::size_t done, std::size_t total) {
    if (st.outcome == compare::JobOutcome::done || st.outcome == compare::JobOutcome::failed) ++ran;
    // After Ctrl-C: the runs stopped, none of those not started.
    const bool stopped = SigintFlag::raised() && st.outcome != compare::JobOutcome::done;
    if (!quiet() && !(stopped && st.outcome == compare::JobOutcome::not_started)) {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const std::string eta = done < total && !stopped
                                  ? ", " + compare::eta_text(compare::eta_from_fraction(double(ran), double(to_run), wall))
                                  : "";
      std::fprintf(stderr, "demla compare: %s %zu / %zu: %s %s (%.1f s)%s\n", what, done, total, st.id.c_str(),
                   stopped ? "stopped (Ctrl-C)" : compare::to_string(st.outcome), st.wall_time_s, eta.c_str());
    }
  };
  std::atomic<bool> finished{false};
  compare::PoolReport rep;
  std::thread worker([&] {
    rep = compare::run_jobs(jobs, po);
    finished = true;
  });
  const bool tty = isatty(fileno(stderr)) != 0;
  auto last_print = std::chrono::steady_clock::now();
  while (!finished) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    const auto now = std::chrono::steady_clock::now();
    if (quiet() || SigintFlag::raised() || now - last_print < std::chrono::seconds(tty ? 2 : 30)) continue;
    last_print = now;
    for (const compare::Job& j : jobs) {
      const std::string last = compare::last_log_line(log_dir / (j.id + ".log"));
      if (!last.empty()) std::fprintf(stderr, "  %s: %s\n", j.id.c_str(), last.c_str());
    }
  }
  worker.join();
  if (SigintFlag::raised()) {
    // What stays: every run folder made (a finished run, or one stopped at its checkpoint).
    std::string kept;
    for (const compare::Job& j : jobs) {
      const fs::path dir = j.result_file.parent_path();
      if (!fs::exists(dir)) continue;
      kept += (kept.empty() ? "" : ", ") + dir.string() +
              (fs::exists(j.result_file) ? " (finished)"
                                         : " (stopped at its last checkpoint; log " + (log_dir / (j.id + ".log")).string() + ")");
    }
    throw Interrupted(std::string("interrupted: kept ") + (kept.empty() ? "nothing (no run had started)" : kept) +
                      "; run the same command again to resume: a finished run is reused, a stopped one goes on from its "
                      "last checkpoint, and the report is written once every run is done");
  }
  if (!rep.all_ok()) {
    std::string why;
    for (const compare::JobStatus& s : rep.jobs) {
      if (s.outcome == compare::JobOutcome::failed || s.outcome == compare::JobOutcome::not_started) {
        why += (why.empty() ? "" : "; ") + s.id + ": " + s.message + " (log " + s.log_file.string() + ")";
      }
    }
    throw CommandError(std::string(what) + " failed: " + why);
  }
  return rep;
}

// The figures of an earlier report in out go (a shorter sequence would leave its later
// onsets' figures listed nowhere): out/gnuplot, and beside index.html the files of the
// figures demla compare makes (sequence, error_time, error_lambda, failure-K-spiral), with the
// scripts and data an earlier version left there.
void remove_earlier_figures(const fs::path& out) {
  std::error_code ec;
  fs::remove_all(out / "gnuplot", ec);
  const auto ours = [](const std::string& f) {
    for (const char* prefix : {"sequence", "error_time", "error_lambda"})
      if (f.rfind(prefix, 0) == 0) return true;
    std::size_t k = 8;
    if (f.rfind("failure-", 0) != 0) return false;
    while (k < f.size() && std::isdigit(static_cast<unsigned char>(f[k]))) ++k;
    return k > 8 && f.compare(k, 7, "-spiral") == 0;
  };
  for (auto it = fs::directory_iterator(out, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const std::string f = it->path().filename().string(), ext = it->path().extension().string();
    const bool figure_file = ext == ".png" || ext == ".svg" || ext == ".gp" || ext == ".dat" || ext == ".log";
    std::error_code rm;
    if (figure_file && it->is_regular_file(rm) && ours(f)) fs::remove(it->path(), rm);
  }
}

compare::RunSpec base_run(const CompareOptions& o) {
  compare::RunSpec r;
  r.scene = o.scene;
  r.set = o.set;
  if (o.lambda) r.set.push_back("cliff.lambda=" + fmt_g(*o.lambda));
  r.failures = o.failures;
  r.threads = o.threads;
  return r;
}

// A run's folder in the cache: <cache>/<scene stem>-<key>.
fs::path run_dir(const fs::path& cache, const compare::RunSpec& r) {
  return cache / (r.scene.stem().string() + "-" + compare::run_key(r).substr(0, 16));
}

void print_summary(const json& report) {
  const json& sc = report["scene"];
  std::printf("demla compare: %s, lambda %g, %s (calibration %s)\n", sc["name"].get<std::string>().c_str(),
              sc["lambda"].get<double>(), compare::counted(sc["particles"].get<std::size_t>(), "disc").c_str(),
              sc["calibration"].get<std::string>().c_str());
  std::printf("  %-3s %-26s %-26s %-22s %-18s\n", "k", "DEM c/(gH) [bracket]", "LA c/(gH) (err)", "LA on DEM prof. (err)",
              "L/H DEM / LA");
  const json& d = report["dem"]["failures"];
  for (std::size_t k = 0; k < d.size(); ++k) {
    const json& f = d[k];
    const json* la = k < report["la"]["failures"].size() ? &report["la"]["failures"][k] : nullptr;
    const json* lp = report.contains("la_on_dem_profile") && k < report["la_on_dem_profile"]["failures"].size()
                         ? &report["la_on_dem_profile"]["failures"][k]
                         : nullptr;
    const json& e = report["pairs"][k]["errors"];
    char c_dem[64], c_la[64] = "-", c_lp[64] = "-", lh[64];
    std::snprintf(c_dem, sizeof c_dem, "%.4f [%.4f, %.4f]", f["c_over_gammaH"].get<double>(),
                  f["c_bracket"].size() == 2 ? f["c_bracket"][0].get<double>() : std::nan(""),
                  f["c_bracket"].size() == 2 ? f["c_bracket"][1].get<double>() : std::nan(""));
    if (la && e.contains("c_over_gammaH_vs_la") && e["c_over_gammaH_vs_la"].is_number()) {
      std::snprintf(c_la, sizeof c_la, "%.4f (%+.1f %%)", (*la)["c_over_gammaH"].get<double>(),
                    100 * e["c_over_gammaH_vs_la"].get<double>());
    }
    if (lp && lp->value("found", false)) {
      std::snprintf(c_lp, sizeof c_lp, "%.4f (%+.1f %%)", (*lp)["c_over_gammaH"].get<double>(),
                    100 * e["c_over_gammaH_vs_la_on_dem_profile"].get<double>());
    }
    std::snprintf(lh, sizeof lh, "%.3f / %.3f", f["L_over_H"].get<double>(),
                  la ? (*la)["L_over_H"].get<double>() : std::nan(""));
    std::printf("  %-3zu %-26s %-26s %-22s %-18s\n", k + 1, c_dem, c_la, c_lp, lh);
  }
  std::printf("  run time: DEM %.1f s, LA %.2f s, LA on the DEM profiles %.2f s\n", report["dem"]["wall_time_s"].get<double>(),
              report["la"]["wall_time_s"].get<double>(),
              report.contains("la_on_dem_profile") ? report["la_on_dem_profile"]["wall_time_s"].get<double>() : 0.0);
  // What the calibration alone leaves uncertain, and where the LA lies in the DEM's band.
  if (report.contains("calibration_band")) {
    const json& b = report["calibration_band"];
    std::string inside;
    for (const json& p : report["pairs"]) {
      const json& e = p["errors"];
      if (!e.contains("la_in_dem_calibration_band")) continue;
      inside += (inside.empty() ? "" : ", ") + std::to_string(p["index"].get<int>()) + (e["la_in_dem_calibration_band"].get<bool>() ? " yes" : " no");
    }
    std::printf("  calibration's 95 %% band at tan phi_mu %.4f: c %+.1f / %+.1f %%, phi %.2f - %.2f deg; the LA in the "
                "DEM's band, per failure: %s\n",
                b["tan_phi_mu"].get<double>(), 100 * b["c_rel_ci"][0].get<double>(), 100 * b["c_rel_ci"][1].get<double>(),
                b["phi_ci_deg"][0].get<double>(), b["phi_ci_deg"][1].get<double>(), inside.empty() ? "-" : inside.c_str());
  }
}

void run_compare(const CompareOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  // 1. Every input checked before anything runs (exit 2 naming the file, line and key).
  compare::RunSpec run = base_run(o);
  try {
    compare::load_run_spec(run);
  } catch (const dem::SceneFileError& e) {
    throw InputError(e.what());
  }
  if (!o.run.empty()) {
    if (o.ladder || !o.emit_jobs.empty()) throw InputError("--run takes one run: not with --ladder or --emit-jobs");
    try {
      compare::check_run_dir(run, o.run);
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("--run: ") + e.what());
    }
  }
  std::vector<compare::GateFile> gate_files;
  for (const std::string& g : o.gates) {
    try {
      gate_files.push_back(compare::load_gate_file(g));
      compare::check_gate_scene(gate_files.back(), run.scene);
    } catch (const dem::SceneFileError& e) {
      throw InputError(e.what());
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
  }
  std::optional<compare::GateFile> refresh;
  if (!o.refresh_gates.empty()) {
    try {
      refresh = compare::load_gate_file(o.refresh_gates);
      compare::check_gate_scene(*refresh, run.scene);
    } catch (const std::exception& e) {
      throw InputError(e.what());
    }
    if (refresh->tier != compare::GateTier::regression) {
      throw InputError(o.refresh_gates + ": --refresh-gates takes a regression-tier gate file (tier = \"regression\")");
    }
  }
  // --ladder-add: the reports read now (one may sit in the output folder, which is cleared next).
  if (!o.ladder_add.empty() && !o.ladder) throw InputError("--ladder-add adds rungs to a ladder: give --ladder too");
  std::vector<std::pair<compare::Rung, json>> added_reports;
  for (const std::string& f : o.ladder_add) {
    try {
      std::ifstream in(f);
      if (!in) throw std::invalid_argument("cannot open it");
      json added = json::parse(in);
      compare::Rung rung = compare::added_rung(added);
      added_reports.emplace_back(std::move(rung), std::move(added));
    } catch (const std::exception& e) {
      throw InputError("--ladder-add " + f + ": " + e.what());
    }
  }
  static const char* const kFiles[] = {"index.html", "report.md", "report.json", "failures.csv", "gates.csv",
                                       "ladder.csv", "ladder_by_lambda.csv", "stability.csv", "spirals.csv"};
  prepare_out_dir(o.out, kFiles);
  const fs::path out = o.out;
  remove_earlier_figures(out);
  const fs::path cache = o.cache.empty() ? out / "runs" : fs::path(o.cache);
  fs::create_directories(cache);
  const fs::path given_run = o.run.empty() ? fs::path() : fs::absolute(o.run).lexically_normal();  // --run

  // 2. The rungs: the one comparison, or the ladder's.
  std::vector<compare::Rung> rungs;
  if (o.ladder) {
    compare::LadderOptions lo;
    if (!o.ladder_lambdas.empty()) lo.lambdas = o.ladder_lambdas;
    lo.settings_rungs = o.ladder_settings;
    lo.seeds = o.ladder_seeds;
    lo.first_seed = compare::load_run_spec(run).seed;
    rungs = compare::ladder_rungs(run, lo);
  } else {
    compare::Rung r;
    r.run = run;
    // The job's log is named by the run folder: unique per run in a shared cache.
    r.name = (given_run.empty() ? run_dir(cache, run) : given_run).filename().string();
    rungs.push_back(r);
  }
  std::vector<compare::Job> jobs;
  for (const compare::Rung& r : rungs) {
    try {
      compare::load_run_spec(r.run);
    } catch (const dem::SceneFileError& e) {
      throw InputError(r.name + ": " + e.what());
    }
    const fs::path dir = given_run.empty() ? run_dir(cache, r.run) : given_run;
    jobs.push_back(compare::cliff_job(calibrate::self_exe(), r.run, dir, r.name));
  }
  if (!o.emit_jobs.empty()) {
    const std::size_t n = compare::write_job_list(o.emit_jobs, jobs);
    std::printf("demla compare: %s written to %s/jobs.txt (GNU parallel) and slurm_array.sh; run them, then "
                "demla compare again with the same options (the finished runs are reused from %s)\n",
                compare::counted(n, "DEM run").c_str(), o.emit_jobs.c_str(), cache.string().c_str());
    return;
  }
  if (!quiet()) {
    for (const compare::Job& j : jobs) {
      std::fprintf(stderr, "demla compare: DEM run %s in %s\n", j.id.c_str(), j.result_file.parent_path().string().c_str());
    }
  }
  run_with_progress(jobs, o.ladder ? o.workers : 1, cache / "logs", "DEM run");

  // 3. The reports of the rungs (the first is the comparison the report shows in full).
  compare::CompareSettings cs;
  json report;
  json ladder_rows = json::array();
  for (std::size_t i = 0; i < rungs.size(); ++i) {
    json r;
    try {
      r = compare::build_report(rungs[i].run, jobs[i].result_file.parent_path(), cs);
    } catch (const std::exception& e) {
      throw CommandError(rungs[i].name + ": " + e.what());
    }
    if (o.ladder) ladder_rows.push_back(compare::rung_row(rungs[i], r));
    if (i == 0) report = r;
  }
  compare::add_provenance(report, compare::current_provenance(DEMLA_VERSION, o.threads));
  if (o.ladder) {
    // Comparisons made elsewhere (a finer lambda on its own scene file, say), as rows.
    for (const auto& [rung, added] : added_reports) ladder_rows.push_back(compare::rung_row(rung, added));
    compare::mark_pareto(ladder_rows);
    report["ladder"] = {{"rungs", ladder_rows},
                        {"by_lambda", compare::ladder_by_lambda(ladder_rows)},
                        {"trend", compare::ladder_trend(ladder_rows)}};
  }
  if (o.stability) {
    if (!quiet()) std::fprintf(stderr, "demla compare: stability suite ...\n");
    report["stability"] = compare::run_stability_suite(calibrate::self_exe(), run, cache / "stability",
                                                       [](const std::string& line) {
                                                         if (!quiet()) std::fprintf(stderr, "  %s\n", line.c_str());
                                                       });
  }

  // 4. Gates.
  std::vector<compare::GateOutcome> outcomes;
  for (const compare::GateFile& g : gate_files) {
    std::vector<compare::GateOutcome> v = compare::evaluate_gates(g, report);
    outcomes.insert(outcomes.end(), v.begin(), v.end());
  }
  report["gates"] = compare::gates_to_json(outcomes);

  // 5. Figures and the report.
  if (o.figures) {
    report["figures"] = compare::make_report_figures(out, report);
    // The paper's figure 21 per onset: the DEM velocity field and broken bonds with the LA
    // spiral of the same failure (on the DEM's profile) and the fitted spiral drawn over it.
    json extra = compare::onset_figures(rungs[0].run, jobs[0].result_file.parent_path(), out, report);
    for (const json& f : extra) report["figures"].push_back(f);
  }
  compare::write_report(out, report);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!o.junit.empty()) compare::write_junit(o.junit, outcomes, "demla compare " + run.scene.stem().string(), wall);
  if (refresh) {
    const compare::GateRefresh rf = compare::refresh_regression(*refresh, report);
    dem::write_text_atomically(o.refresh_gates, rf.text);
    std::printf("demla compare: refreshed %s: %s changed\n", o.refresh_gates.c_str(),
                compare::counted(rf.changes.size(), "value").c_str());
    for (const std::string& c : rf.changes) std::printf("  %s\n", c.c_str());
    for (const std::string& m : rf.missing) std::printf("  not in this report (left as it was): %s\n", m.c_str());
  }

  // 6. stdout, then the verdict.
  if (o.json) {
    std::printf("%s\n", report.dump(2).c_str());
  } else {
    print_summary(report);
    if (o.ladder) {
      std::printf("  ladder (error of the first failure's c/(gamma H) against LA, wall time of the DEM run):\n");
      for (const json& r : report["ladder"]["rungs"]) {
        std::printf("    %-34s %13s %9.1f s  %s%s\n", r["name"].get<std::string>().c_str(),
                    compare::counted(r["particles"].get<std::size_t>(), "disc").c_str(),
                    r["wall_time_s"].get<double>(),
                    r["error_c_first"].is_number() ? (fmt_g(std::round(1000 * r["error_c_first"].get<double>()) / 10) + " %").c_str() : "-",
                    r["pareto"].get<bool>() ? "  (Pareto front)" : "");
      }
      std::printf("  by lambda (first failure's c/(gamma H) error over the packings: mean [95 %% interval], sample sd, range, rms):\n");
      const auto pc = [](const json& v) { return v.is_number() ? fmt_g(std::round(1000 * v.get<double>()) / 10) + " %" : std::string("-"); };
      for (const json& g : report["ladder"]["by_lambda"]) {
        std::printf("    lambda %-8g %7s  mean %s [%s, %s]  sd %s  range %s .. %s  rms %s  mean wall time %.1f s\n",
                    g["lambda"].get<double>(), compare::counted(g["runs"].get<std::size_t>(), "run").c_str(), pc(g["mean_error_c_first"]).c_str(),
                    pc(g["ci95_low_error_c_first"]).c_str(), pc(g["ci95_high_error_c_first"]).c_str(),
                    pc(g["sd_error_c_first"]).c_str(), pc(g["min_error_c_first"]).c_str(), pc(g["max_error_c_first"]).c_str(),
                    pc(g["rms_error_c_first"]).c_str(), g["mean_wall_time_s"].get<double>());
      }
      const json& tr = report["ladder"]["trend"];
      std::printf("  the error as lambda falls: %s (|first-failure c error| on log10 lambda over %s at %s: "
                  "slope %s per decade [%s, %s])\n",
                  tr["verdict"].get<std::string>().c_str(), compare::counted(tr["points"].get<std::size_t>(), "run").c_str(),
                  compare::counted(tr["lambdas"].get<std::size_t>(), "lambda").c_str(),
                  pc(tr["slope_per_decade"]).c_str(), pc(tr["slope_ci95_low"]).c_str(), pc(tr["slope_ci95_high"]).c_str());
    }
    for (const compare::GateOutcome& g : outcomes) {
      std::printf("  gate %s: %s\n", g.passed ? "passed" : "FAILED", g.message.c_str());
    }
    std::printf("  report: %s\n", (out / "index.html").string().c_str());
  }
  std::size_t failed = 0;
  for (const compare::GateOutcome& g : outcomes) {
    if (!g.passed) {
      ++failed;
      std::fprintf(stderr, "demla compare: gate failed: %s\n", g.message.c_str());
    }
  }
  if (failed > 0) {
    throw CommandError(std::to_string(failed) + " of " + compare::counted(outcomes.size(), "gate") +
                       " failed (report: " + (out / "index.html").string() + ")");
  }
}

}  // namespace

void add_compare_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "compare", "DEM cliff against limit analysis under uniform weathering: report, accuracy gates, error against run time");
  auto o = std::make_shared<CompareOptions>();
  cmd->add_option("SCENE", o->scene, "cliff file, or the name of a shipped one (default cliff-uniform-small)")
      ->transform(existing_or_shipped("scenes"))
      ->type_name("FILE");
  cmd->add_option("--gates", o->gates, "gate file, or the name of a shipped one (data/gates/*.toml); repeatable")
      ->transform(existing_or_shipped("gates"))
      ->type_name("FILE");
  cmd->add_option("--out", o->out, "report folder (default out/compare)")->type_name("DIR");
  cmd->add_option("--cache", o->cache, "folder of the DEM runs, reused by their inputs (default OUT/runs)")->type_name("DIR");
  cmd->add_option("--run", o->run,
                  "compare this `demla cliff` run folder (its cliff.json; resumed there when unfinished) instead of one "
                  "in the cache; refused when it is a run of another cliff")
      ->check(CLI::ExistingDirectory);
  cmd->add_flag("--json", o->json, "print the report as one JSON object");
  cmd->add_option("--junit", o->junit, "also write the gates as JUnit XML to FILE")->type_name("FILE");
  cmd->add_option("--refresh-gates", o->refresh_gates,
                  "rewrite the stored values of this regression-tier gate file from the run, saying what changed")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", o->set, "KEY=VALUE: override a key of the cliff file (as demla cliff --set); repeatable")
      ->type_name("KEY=VALUE")
      ->check(key_equals_value());
  cmd->add_option("--lambda", o->lambda, "radius scale factor (as --set cliff.lambda=L)")->check(finite_in(0.0, true, 1e6, false));
  cmd->add_option("--failures", o->failures, "DEM failures (default: the file's weathering.failures)")->check(integer_in(1, 1000));
  cmd->add_option("--threads", o->threads, "Threads of each DEM run (same results for any count)")->check(integer_in(1, 1024));
  cmd->add_flag("!--no-figures", o->figures, "no gnuplot figures");
  cmd->add_flag("--ladder", o->ladder, "error against run time over a ladder of resolutions and settings");
  cmd->add_option("--ladder-lambda", o->ladder_lambdas, "a lambda of the ladder (repeatable; default 400 200 133 100 66.7)")
      ->check(finite_in(0.0, true, 1e6, false));
  cmd->add_flag("!--no-ladder-settings", o->ladder_settings, "only the lambda rungs (no settings rungs)");
  cmd->add_option("--ladder-add", o->ladder_add, "with --ladder: also a comparison made elsewhere (its report.json; repeatable), "
                                               "as a rung of its lambda and overrides")
      ->type_name("FILE");
  cmd->add_option("--ladder-seeds", o->ladder_seeds, "packings per lambda (the file's cliff.seed, then the next ones; default 1)")
      ->check(integer_in(1, 100));
  cmd->add_option("--workers", o->workers, "ladder runs at once (default 1)")->check(integer_in(1, 1024));
  cmd->add_option("--emit-jobs", o->emit_jobs, "write the DEM runs as a job list (GNU parallel, Slurm array) in DIR instead of running them")
      ->type_name("DIR");
  cmd->add_flag("--stability", o->stability, "also run the stability suite (stiff and extreme cases) into the report");
  cmd->callback([o] {
    o->scene = existing_or_shipped_path(o->scene, "scenes");  // the default, outside the checkout too
    run_compare(*o);
  });
}

}  // namespace demla::app
