#include "demla/compare/compare_run.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <fstream>
#include <thread>

#include "demla/compare/figures.hpp"
#include "demla/compare/progress.hpp"
#include "demla/compare/report.hpp"
#include "demla/compare/stability.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/dem/text_files.hpp"
#include "demla/text/format.hpp"
#include "demla/text/number.hpp"

namespace demla::compare {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kFiles[] = {"index.html", "report.md", "report.json", "failures.csv", "gates.csv",
                                  "ladder.csv", "ladder_by_lambda.csv", "stability.csv", "spirals.csv", "verdicts.csv"};

void say(const CompareHooks& hooks, const std::string& line) {
  if (hooks.status) hooks.status(line);
}

// Runs jobs on a pool in the background and, meanwhile, echoes the newest line of each running
// job's log every log_tail_every_s (the DEM runs print status lines, with their stage's ETA),
// so a long run shows progress; each job's end line gives the pool's ETA (the runs left at the
// pace of those run so far). On interruption no further run starts, the running ones stop at a
// checkpoint (a terminal's SIGINT reaches them too), and CompareInterrupted says what was kept
// and how to resume.
PoolReport run_with_progress(const std::vector<Job>& jobs, int workers, const fs::path& log_dir, const char* what,
                             const CompareHooks& hooks) {
  std::size_t to_run = 0;
  for (const Job& j : jobs) to_run += fs::exists(j.result_file) ? 0 : 1;
  std::size_t ran = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const std::shared_ptr<void> catching = hooks.catch_interrupts ? hooks.catch_interrupts() : nullptr;
  const auto interrupted = [&hooks] { return hooks.interrupted && hooks.interrupted(); };
  PoolOptions po;
  po.workers = workers;
  po.log_dir = log_dir;
  po.stop_requested = interrupted;
  po.on_job_end = [&](const JobStatus& st, std::size_t done, std::size_t total) {
    if (st.outcome == JobOutcome::done || st.outcome == JobOutcome::failed) ++ran;
    // After an interruption: the runs stopped, none of those not started.
    const bool stopped = interrupted() && st.outcome != JobOutcome::done;
    if (hooks.status && !(stopped && st.outcome == JobOutcome::not_started)) {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const std::string eta = done < total && !stopped
                                  ? ", " + eta_text(eta_from_fraction(double(ran), double(to_run), wall))
                                  : "";
      hooks.status(text::format("demla compare: %s %zu / %zu: %s %s (%.1f s)%s", what, done, total, st.id.c_str(),
                                stopped ? "stopped (Ctrl-C)" : to_string(st.outcome), st.wall_time_s, eta.c_str()));
    }
  };
  std::atomic<bool> finished{false};
  PoolReport rep;
  std::thread worker([&] {
    rep = run_jobs(jobs, po);
    finished = true;
  });
  auto last_print = std::chrono::steady_clock::now();
  const auto every = std::chrono::duration<double>(hooks.log_tail_every_s);
  while (!finished) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    const auto now = std::chrono::steady_clock::now();
    if (!hooks.status || interrupted() || now - last_print < every) continue;
    last_print = now;
    for (const Job& j : jobs) {
      const std::string last = last_log_line(log_dir / (j.id + ".log"));
      if (!last.empty()) hooks.status("  " + j.id + ": " + last);
    }
  }
  worker.join();
  if (interrupted()) {
    // What stays: every run folder made (a finished run, or one stopped at its checkpoint).
    std::string kept;
    for (const Job& j : jobs) {
      const fs::path dir = j.result_file.parent_path();
      if (!fs::exists(dir)) continue;
      kept += (kept.empty() ? "" : ", ") + dir.string() +
              (fs::exists(j.result_file) ? " (finished)"
                                         : " (stopped at its last checkpoint; log " + (log_dir / (j.id + ".log")).string() + ")");
    }
    throw CompareInterrupted(std::string("interrupted: kept ") + (kept.empty() ? "nothing (no run had started)" : kept) +
                             "; run the same command again to resume: a finished run is reused, a stopped one goes on "
                             "from its last checkpoint, and the report is written once every run is done");
  }
  if (!rep.all_ok()) {
    std::string why;
    for (const JobStatus& s : rep.jobs) {
      if (s.outcome == JobOutcome::failed || s.outcome == JobOutcome::not_started) {
        why += (why.empty() ? "" : "; ") + s.id + ": " + s.message + " (log " + s.log_file.string() + ")";
      }
    }
    throw std::runtime_error(std::string(what) + " failed: " + why);
  }
  return rep;
}

}  // namespace

RunSpec base_run(const CompareRequest& o) {
  RunSpec r;
  r.scene = o.scene;
  r.set = o.set;
  if (o.lambda) r.set.push_back("cliff.lambda=" + text::significant(*o.lambda));
  r.failures = o.failures;
  r.threads = o.threads;
  return r;
}

fs::path run_dir(const fs::path& cache, const RunSpec& r) {
  return cache / (r.scene.stem().string() + "-" + run_key(r).substr(0, 16));
}

fs::path cached_run_dir(const fs::path& cache, const RunSpec& r, const std::optional<std::vector<std::string>>& legacy_set,
                        std::string* note) {
  const fs::path dir = run_dir(cache, r);
  std::error_code ec;
  if (fs::exists(dir, ec) || fs::is_symlink(dir, ec)) return dir;
  std::vector<RunSpec> older = {r};
  if (legacy_set) {
    older.push_back(r);
    older.back().set = *legacy_set;
  }
  for (const RunSpec& o : older) {
    const fs::path old = cache / (o.scene.stem().string() + "-" + legacy_run_key(o).substr(0, 16));
    if (old == dir || !fs::is_directory(old, ec)) continue;
    fs::create_directory_symlink(old.filename(), dir, ec);
    if (ec) return dir;  // the run is then made afresh under the new key
    if (note) *note = "run " + dir.filename().string() + " is the run cached as " + old.filename().string() + " (its key before 2026-12-25): linked";
    return dir;
  }
  return dir;
}

std::span<const char* const> compare_output_files() { return kFiles; }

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

CompareInputs check_compare_inputs(const CompareRequest& o) {
  CompareInputs in;
  in.started = std::chrono::steady_clock::now();
  in.run = base_run(o);
  dem::CliffSpec spec;
  try {
    spec = load_run_spec(in.run);
  } catch (const dem::SceneFileError& e) {
    throw CompareInputError(e.what());
  }
  // The calibration to judge with must map the scene's friction, and give T / c when asked to
  // (checked before any run).
  {
    const double tan_phi_mu = dem::derive(spec).tan_phi_mu;
    Judging judging;
    try {
      judging = judged_calibration(spec, tan_phi_mu, o.calibration.string());
    } catch (const std::runtime_error& e) {
      throw CompareInputError(std::string("--calibration: ") + e.what());
    }
    try {
      if (std::isnan(o.tension_over_cohesion)) (void)tension_over_cohesion_of(judging, tan_phi_mu);
    } catch (const std::runtime_error& e) {
      throw CompareInputError(std::string("--tension-over-cohesion calibration: ") + e.what());
    }
  }
  if (!o.run.empty()) {
    if (o.ladder || !o.emit_jobs.empty() || o.packings > 1)
      throw CompareInputError("--run takes one run: not with --ladder, --packings or --emit-jobs");
    try {
      check_run_dir(in.run, o.run);
    } catch (const std::invalid_argument& e) {
      throw CompareInputError(std::string("--run: ") + e.what());
    }
  }
  for (const fs::path& g : o.gates) {
    try {
      in.gate_files.push_back(load_gate_file(g));
      check_gate_scene(in.gate_files.back(), in.run.scene);
      if (in.gate_files.back().lambda) check_gate_lambda(in.gate_files.back(), dem::load_cliff_spec(in.run.scene, in.run.set).lambda);
    } catch (const dem::SceneFileError& e) {
      throw CompareInputError(e.what());
    } catch (const std::invalid_argument& e) {
      throw CompareInputError(e.what());
    }
  }
  if (!o.refresh_gates.empty()) {
    try {
      in.refresh = load_gate_file(o.refresh_gates);
      check_gate_scene(*in.refresh, in.run.scene);
    } catch (const std::exception& e) {
      throw CompareInputError(e.what());
    }
    if (in.refresh->tier != GateTier::regression) {
      throw CompareInputError(o.refresh_gates.string() +
                              ": --refresh-gates takes a regression-tier gate file (tier = \"regression\")");
    }
  }
  // The added reports are read now (one may sit in the output folder, which is cleared next).
  if (!o.ladder_add.empty() && !o.ladder) throw CompareInputError("--ladder-add adds rungs to a ladder: give --ladder too");
  for (const fs::path& f : o.ladder_add) {
    try {
      std::ifstream file(f);
      if (!file) throw std::invalid_argument("cannot open it");
      json added = json::parse(file);
      Rung rung = added_rung(added);
      in.added.emplace_back(std::move(rung), std::move(added));
    } catch (const std::exception& e) {
      throw CompareInputError("--ladder-add " + f.string() + ": " + e.what());
    }
  }
  return in;
}

CompareResult run_compare(const CompareRequest& o, const CompareInputs& in, const CompareHooks& hooks) {
  const RunSpec& run = in.run;
  const fs::path& out = o.out;
  remove_earlier_figures(out);
  CompareResult result;
  result.cache = o.cache.empty() ? out / "runs" : o.cache;
  const fs::path& cache = result.cache;
  fs::create_directories(cache);
  const fs::path given_run = o.run.empty() ? fs::path() : fs::absolute(o.run).lexically_normal();

  // The rungs: the one comparison, or the ladder's.
  std::vector<Rung> rungs;
  if (o.ladder) {
    LadderOptions lo;
    if (!o.ladder_lambdas.empty()) lo.lambdas = o.ladder_lambdas;
    lo.settings_rungs = o.ladder_settings;
    lo.seeds = o.ladder_seeds;
    lo.first_seed = load_run_spec(run).seed;
    rungs = ladder_rungs(run, lo);
  } else if (o.packings > 1) {
    // N packings at the file's settings: the file's seed, then the next ones.
    const dem::CliffSpec base = load_run_spec(run);
    LadderOptions lo;
    lo.lambdas = {base.lambda};
    lo.lambda_override = false;  // packing 1 is the run itself
    lo.settings_rungs = false;
    lo.seeds = o.packings;
    lo.first_seed = base.seed;
    rungs = ladder_rungs(run, lo);
  } else {
    Rung r;
    r.run = run;
    // The job's log is named by the run folder: unique per run in a shared cache.
    r.name = (given_run.empty() ? run_dir(cache, run) : given_run).filename().string();
    rungs.push_back(r);
  }
  std::vector<Job> jobs;
  std::vector<std::uint64_t> seeds;  // each rung's packing
  for (const Rung& r : rungs) {
    try {
      seeds.push_back(load_run_spec(r.run).seed);
    } catch (const dem::SceneFileError& e) {
      throw CompareInputError(r.name + ": " + e.what());
    }
    std::string moved;
    const fs::path dir = given_run.empty() ? cached_run_dir(cache, r.run, r.legacy_set, &moved) : given_run;
    if (!moved.empty()) say(hooks, "demla compare: " + moved);
    jobs.push_back(cliff_job(o.exe, r.run, dir, r.name));
  }
  if (!o.emit_jobs.empty()) {
    result.emitted = write_job_list(o.emit_jobs, jobs);
    return result;
  }
  for (const Job& j : jobs) say(hooks, "demla compare: DEM run " + j.id + " in " + j.result_file.parent_path().string());
  run_with_progress(jobs, o.ladder || o.packings > 1 ? o.workers : 1, cache / "logs", "DEM run", hooks);

  // The reports of the rungs (the first is the comparison the report shows in full).
  CompareSettings cs;
  cs.tension_over_cohesion = o.tension_over_cohesion;
  cs.calibration = o.calibration.string();
  json& report = result.report;
  json ladder_rows = json::array();
  std::vector<json> packing_reports;  // the packings judged together (the ladder's: none)
  for (std::size_t i = 0; i < rungs.size(); ++i) {
    json r;
    try {
      r = build_report(rungs[i].run, jobs[i].result_file.parent_path(), cs);
    } catch (const std::exception& e) {
      throw std::runtime_error(rungs[i].name + ": " + e.what());
    }
    if (o.ladder) ladder_rows.push_back(rung_row(rungs[i], r));
    if (!o.ladder) packing_reports.push_back(r);
    if (i == 0) report = r;
  }
  // The verdict over the packings (one packing: its own interval, calibration and bracket).
  if (!o.ladder) {
    const json v = packing_verdicts(packing_reports);
    report["verdicts"] = v["verdicts"];
    json pk = {{"packings", v["packings"]}, {"targets", v["targets"]}, {"method", v["method"]}, {"runs", json::array()}};
    for (std::size_t i = 0; i < rungs.size(); ++i) {
      const json& r = packing_reports[i];
      json events = json::array();
      for (const json& d : r["dem"]["failures"]) {
        events.push_back({{"index", d["index"]}, {"kind", d["kind"]}, {"failure", d["failure"]}, {"la_index", d["la_index"]},
                          {"c_over_gammaH", d["c_over_gammaH"]}, {"L_over_H", d["L_over_H"]},
                          {"detached_area_over_H2", d.value("detached_area_over_H2", 0.0)}});
      }
      pk["runs"].push_back({{"name", rungs[i].name},
                            {"seed", seeds[i]},
                            {"run_dir", jobs[i].result_file.parent_path().string()},
                            {"particles", r["scene"]["particles"]},
                            {"wall_time_s", r["dem"]["wall_time_s"]},
                            {"events", events}});
    }
    report["packings"] = pk;
  }
  add_provenance(report, current_provenance(o.demla_version, o.threads));
  if (o.ladder) {
    // Comparisons made elsewhere (a finer lambda on its own scene file, say), as rows.
    for (const auto& [rung, added] : in.added) ladder_rows.push_back(rung_row(rung, added));
    mark_pareto(ladder_rows);
    report["ladder"] = {{"rungs", ladder_rows},
                        {"by_lambda", ladder_by_lambda(ladder_rows)},
                        {"trend", ladder_trend(ladder_rows)}};
  }
  if (o.stability) {
    say(hooks, "demla compare: stability suite ...");
    report["stability"] = run_stability_suite(o.exe, run, cache / "stability",
                                              [&hooks](const std::string& line) { say(hooks, "  " + line); });
  }

  // Gates.
  for (const GateFile& g : in.gate_files) {
    std::vector<GateOutcome> v = evaluate_gates(g, report);
    result.outcomes.insert(result.outcomes.end(), v.begin(), v.end());
  }
  report["gates"] = gates_to_json(result.outcomes);

  // Figures and the report.
  if (o.figures) {
    report["figures"] = make_report_figures(out, report);
    // The paper's figure 21 per onset: the DEM velocity field and broken bonds with the LA
    // spiral of the same failure (on the DEM's profile) and the fitted spiral drawn over it.
    json extra = onset_figures(rungs[0].run, jobs[0].result_file.parent_path(), out, report);
    for (const json& f : extra) report["figures"].push_back(f);
  }
  write_report(out, report);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - in.started).count();
  if (!o.junit.empty()) write_junit(o.junit, result.outcomes, "demla compare " + run.scene.stem().string(), wall);
  if (in.refresh) {
    result.refresh = refresh_regression(*in.refresh, report);
    dem::write_text_atomically(o.refresh_gates, result.refresh->text);
  }
  return result;
}

std::string compare_summary_text(const json& report, const std::vector<GateOutcome>& outcomes,
                                 const fs::path& index_html) {
  using text::format;
  const json& sc = report["scene"];
  std::string s = format("demla compare: %s, lambda %g, %s (calibration %s)\n", sc["name"].get<std::string>().c_str(),
                         sc["lambda"].get<double>(), counted(sc["particles"].get<std::size_t>(), "disc").c_str(),
                         sc["calibration"].get<std::string>().c_str());
  // Under the weathering fronts: the events in time, the wedges' pairs, the retreat rate.
  if (report.contains("dem_fronts")) {
    const json& df = report["dem_fronts"];
    const json& lf = report["la_fronts"];
    s += format("  DEM: %s, %s to %.4g yr (%s)\n", counted(df["wedges"].get<std::size_t>(), "wedge").c_str(),
                counted(df["scratches"].get<std::size_t>(), "scratch event").c_str(), df["time_yr"].get<double>(),
                df["stop_message"].get<std::string>().c_str());
    s += format("  LA: %s; %s\n", counted(lf["failures"].size(), "failure").c_str(), lf["stop"].get<std::string>().c_str());
    for (const json& p : report["fronts_pairs"]) {
      auto pc = [](const json& v) { return v.is_number() ? format("%+.1f %%", 100 * v.get<double>()) : std::string("-"); };
      s += format("    wedge: DEM event %d at %.5g yr, L/H %.3f  vs  LA failure %d at %.5g yr, L/H %.3f  (time %s, L/H %s; "
                  "the surface's crest %.3f, %s)\n",
                  p["dem_index"].get<int>(), p["dem_time_yr"].get<double>(), p["dem_L_over_H"].get<double>(),
                  p["la_index"].get<int>(), p["la_time_yr"].get<double>(), p["la_L_over_H"].get<double>(),
                  pc(p["time_error_rel"]).c_str(), pc(p["L_error_rel"]).c_str(), p["dem_L_surface_over_H"].get<double>(),
                  pc(p["L_surface_error_rel"]).c_str());
    }
    const json& r = report["fronts_rates"];
    if (r["dem_crest_retreat_m_per_yr"].is_number()) {
      s += format("  crest retreat: DEM %.3g m/yr (%.3g to %.3g yr) against vx %.3g, vy %.3g m/yr", 
                  r["dem_crest_retreat_m_per_yr"].get<double>(), r["from_yr"].get<double>(), r["to_yr"].get<double>(),
                  r["vx_m_per_yr"].get<double>(), r["vy_m_per_yr"].get<double>());
      if (r["la_crest_retreat_m_per_yr"].is_number())
        s += format(" and the LA's ravelling %.3g m/yr", r["la_crest_retreat_m_per_yr"].get<double>());
      s += "\n";
    }
    s += format("  run time: DEM %.1f s, LA %.2f s\n", report["dem"]["wall_time_s"].get<double>(),
                report["la"]["wall_time_s"].get<double>());
    s += "  report: " + index_html.string() + "\n";
    return s;
  }
  s += format("  %-3s %-8s %-26s %-30s %-22s %-18s\n", "k", "kind", "DEM c/(gH) [bracket]", "LA failure: c/(gH) (err)",
              "LA on DEM prof. (err)", "L/H DEM / LA");
  const json& d = report["dem"]["failures"];
  auto pct = [](const json& e, const char* key) {
    return e.contains(key) && e[key].is_number() ? format("%+.1f %%", 100 * e[key].get<double>()) : std::string("-");
  };
  for (std::size_t k = 0; k < d.size(); ++k) {
    const json& f = d[k];
    const std::string kind = f.value("kind", std::string("failure"));
    const json* la = report_failure(report, "la", f.contains("la_index") ? f["la_index"] : json(static_cast<int>(k) + 1));
    const json* lp = kind == "failure" ? report_failure(report, "la_on_dem_profile", f["index"]) : nullptr;
    const json& e = k < report["pairs"].size() ? report["pairs"][k]["errors"] : json::object();
    std::string c_la = "-", c_lp = "-";
    const std::string c_dem =
        format("%.4f [%.4f, %.4f]", f["c_over_gammaH"].get<double>(),
               f["c_bracket"].size() == 2 ? f["c_bracket"][0].get<double>() : std::nan(""),
               f["c_bracket"].size() == 2 ? f["c_bracket"][1].get<double>() : std::nan(""));
    if (la && kind == "failure")
      c_la = format("%d: %.4f (%s)", (*la)["index"].get<int>(), (*la)["c_over_gammaH"].get<double>(),
                    pct(e, "c_over_gammaH_vs_la").c_str());
    if (lp && lp->value("found", false))
      c_lp = format("%.4f (%s)", (*lp)["c_over_gammaH"].get<double>(), pct(e, "c_over_gammaH_vs_la_on_dem_profile").c_str());
    const std::string lh = format("%.3f / %s", f["L_over_H"].get<double>(),
                                  la && kind == "failure" ? format("%.3f", (*la)["L_over_H"].get<double>()).c_str() : "-");
    s += format("  %-3zu %-8s %-26s %-30s %-22s %-18s\n", k + 1, kind.c_str(), c_dem.c_str(), c_la.c_str(), c_lp.c_str(),
                lh.c_str());
  }
  // The verdict: per failure, quantity and reference.
  if (report.contains("verdicts") && !report["verdicts"].empty()) {
    const json& pk = report.contains("packings") ? report["packings"] : json::object();
    s += format("  verdict over %d packing(s) (targets: c %g %%, L/H %g %%; 95 %% intervals%s):\n", pk.value("packings", 1),
                100 * pk["targets"].value("c_over_gammaH", 0.1), 100 * pk["targets"].value("L_over_H", 0.1),
                pk.value("packings", 1) == 1 ? "; one packing: no packing scatter in them" : "");
    for (const json& v : report["verdicts"]) {
      const json& w = v.contains("la_window_error") ? v["la_window_error"] : json();
      const std::string window = w.is_array() ? format("; the LA's own 1 %% window %+.1f to %+.1f %%", 100 * w[0].get<double>(),
                                                       100 * w[1].get<double>())
                                              : "";
      s += format("    failure %d %-13s vs %-17s DEM %.4f [%.4f, %.4f]  ref %.4f  error %+.1f %% [%+.1f, %+.1f]  %s (n = %d)%s\n",
                  v["failure"].get<int>(), v["quantity"].get<std::string>().c_str(), v["reference"].get<std::string>().c_str(),
                  v["dem_mean"].get<double>(), v["ci_lo"].get<double>(), v["ci_hi"].get<double>(),
                  v["reference_mean"].get<double>(), 100 * v["error"].get<double>(), 100 * v["error_ci"][0].get<double>(),
                  100 * v["error_ci"][1].get<double>(), v["verdict"].get<std::string>().c_str(), v["packings"].get<int>(),
                  window.c_str());
    }
  }
  s += format("  run time: DEM %.1f s, LA %.2f s, LA on the DEM profiles %.2f s\n",
              report["dem"]["wall_time_s"].get<double>(), report["la"]["wall_time_s"].get<double>(),
              report.contains("la_on_dem_profile") ? report["la_on_dem_profile"]["wall_time_s"].get<double>() : 0.0);
  // What the calibration alone leaves uncertain, and where the LA lies in the DEM's band.
  if (report.contains("calibration_band")) {
    const json& b = report["calibration_band"];
    std::string inside;
    for (const json& p : report["pairs"]) {
      const json& e = p["errors"];
      if (!e.contains("la_in_dem_calibration_band")) continue;
      inside += (inside.empty() ? "" : ", ") + std::to_string(p["index"].get<int>()) +
                (e["la_in_dem_calibration_band"].get<bool>() ? " yes" : " no");
    }
    s += format("  calibration's 95 %% band at tan phi_mu %.4f: c %+.1f / %+.1f %%, phi %.2f - %.2f deg; the LA in the "
                "DEM's band, per failure: %s\n",
                b["tan_phi_mu"].get<double>(), 100 * b["c_rel_ci"][0].get<double>(),
                100 * b["c_rel_ci"][1].get<double>(), b["phi_ci_deg"][0].get<double>(),
                b["phi_ci_deg"][1].get<double>(), inside.empty() ? "-" : inside.c_str());
  }
  if (report.contains("ladder")) {
    const auto pc = [](const json& v) {
      return v.is_number() ? text::significant(std::round(1000 * v.get<double>()) / 10) + " %" : std::string("-");
    };
    s += "  ladder (error of the first failure's c/(gamma H) against LA, wall time of the DEM run):\n";
    for (const json& r : report["ladder"]["rungs"]) {
      s += format("    %-34s %13s %9.1f s  %s%s\n", r["name"].get<std::string>().c_str(),
                  counted(r["particles"].get<std::size_t>(), "disc").c_str(), r["wall_time_s"].get<double>(),
                  pc(r["error_c_first"]).c_str(), r["pareto"].get<bool>() ? "  (Pareto front)" : "");
    }
    s += "  by lambda (first failure's c/(gamma H) error over the packings: mean [95 % interval], sample sd, range, "
         "rms):\n";
    for (const json& g : report["ladder"]["by_lambda"]) {
      s += format("    lambda %-8g %7s  mean %s [%s, %s]  sd %s  range %s .. %s  rms %s  mean wall time %.1f s\n",
                  g["lambda"].get<double>(), counted(g["runs"].get<std::size_t>(), "run").c_str(),
                  pc(g["mean_error_c_first"]).c_str(), pc(g["ci95_low_error_c_first"]).c_str(),
                  pc(g["ci95_high_error_c_first"]).c_str(), pc(g["sd_error_c_first"]).c_str(),
                  pc(g["min_error_c_first"]).c_str(), pc(g["max_error_c_first"]).c_str(),
                  pc(g["rms_error_c_first"]).c_str(), g["mean_wall_time_s"].get<double>());
    }
    const json& tr = report["ladder"]["trend"];
    s += format("  the error as lambda falls: %s (|first-failure c error| on log10 lambda over %s at %s: "
                "slope %s per decade [%s, %s])\n",
                tr["verdict"].get<std::string>().c_str(), counted(tr["points"].get<std::size_t>(), "run").c_str(),
                counted(tr["lambdas"].get<std::size_t>(), "lambda").c_str(), pc(tr["slope_per_decade"]).c_str(),
                pc(tr["slope_ci95_low"]).c_str(), pc(tr["slope_ci95_high"]).c_str());
  }
  for (const GateOutcome& g : outcomes) s += format("  gate %s: %s\n", g.passed ? "passed" : "FAILED", g.message.c_str());
  s += "  report: " + index_html.string() + "\n";
  return s;
}

}  // namespace demla::compare
