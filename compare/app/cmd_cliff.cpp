// `demla cliff SCENE.toml [--lambda L] [--json] [--out DIR] [--resume] [--force]
//  [--threads T] [--stop-at-step N] [--failures N] [--first-failure] [--erosion strong|none]
//  [--no-figures]`: the DEM cliff of Utili & Nova (2008), figure 20 (a cliff file,
// data/scenes/README.md "Cliff files"), prepared by its stages, then weathered uniformly to N
// failures (default: the file's weathering.failures; 0: preparation only; --first-failure = 1),
// or, with weathering.policy = "fronts", under the weathering fronts to their stop rules:
// dem::run_cliff (demla/experiments/cliff_run.hpp) does the run, its files in DIR (default
// out/<cliff file stem>) and its resume protocol (--resume); this file parses the options,
// prints the progress (compare/run_progress.hpp), draws the figures (cliff_figures.hpp),
// adds the limit-analysis sequence of the same cliff to the record and prints the record
// (cliff_record.hpp, DIR/cliff.json): a table, or with --json the JSON itself.
// Ctrl-C during the preparation stops it cleanly (exit 130, resume with --resume); during the
// weathering it ends demla, which a resume continues from the last checkpoint (as after a
// kill). --stop-at-step N stops the preparation cleanly at the first state at or after step N
// (for splitting a run into jobs and for tests), exit 0 with "complete": false.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cliff_figures.hpp"
#include "commands.hpp"
#include "demla/compare/comparison.hpp"
#include "demla/compare/progress.hpp"
#include "demla/compare/run_progress.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/experiments/cliff.hpp"
#include "demla/experiments/cliff_fronts.hpp"
#include "demla/experiments/cliff_record.hpp"
#include "demla/experiments/cliff_run.hpp"
#include "demla/text/number.hpp"

namespace demla::app {

namespace {

namespace fs = std::filesystem;
using namespace demla::dem;

struct CliffOptions {
  std::string scene;
  std::optional<double> lambda;
  bool json = false;
  std::string out;
  bool resume = false;
  bool force = false;
  std::optional<int> threads;
  std::optional<std::uint64_t> stop_at_step;
  bool first_failure = false;
  std::optional<std::uint32_t> failures;  // default: the file's weathering.failures
  std::optional<std::string> erosion;     // default: the file's weathering.erosion
  std::vector<std::string> set;           // --set KEY=VALUE overrides of the file's keys
  bool figures = true;
  double lowering_checkpoint_s = 600.0;           // a standing lowering step's checkpoint at most this often
  std::optional<std::uint32_t> stop_after_trials;  // stop the weathering after N trials (resume later)
};

void print_table(const CliffRecord& r) {
  std::printf("cliff %s: %s, %u discs (lambda %g), calibration %s (tan phi_mu %.6g)\n", r.cliff.c_str(),
              r.complete ? "prepared" : "not complete", r.particles, r.lambda, r.calibration.c_str(), r.tan_phi_mu);
  std::printf("  bonds c_mu %.6g N/m (%.3g x the first failure's c_mu, %.6g N/m, c = %.6g kPa); porosity %.4f\n",
              r.bond_c_mu_N_per_m, r.first_failure_c_mu_N_per_m > 0 ? r.bond_c_mu_N_per_m / r.first_failure_c_mu_N_per_m : 0.0,
              r.first_failure_c_mu_N_per_m, r.first_failure_cohesion_kPa, r.porosity);
  std::printf("  %-14s %10s  %s\n", "stage", "steps", "status");
  for (const CliffStageEntry& s : r.stages) {
    std::printf("  %-14s %10s  %s\n", s.name.c_str(), s.steps ? std::to_string(*s.steps).c_str() : "-",
                s.status ? s.status->c_str() : "running");
  }
  if (r.geostatic) {
    std::printf("  geostatic check (Love-Weber bands behind the face): max |sigma_v / gamma z - 1| = %.4f, mean K0 %.3f\n",
                r.geostatic->max_abs_rel_error, r.geostatic->mean_K0);
    for (const CliffGeostaticBandEntry& b : r.geostatic->bands) {
      std::printf("    z = %6.2f m  sigma_v = %9.2f kPa  gamma z = %9.2f kPa  (%+.3f)  sigma_h = %9.2f kPa\n", b.depth_m,
                  b.sigma_v_kPa, b.gamma_z_kPa, b.rel_error, b.sigma_h_kPa);
    }
  }
  if (r.slope_angle_deg) std::printf("  surface slope %.2f deg\n", *r.slope_angle_deg);
  for (const CliffFailureEntry& f : r.failures) {
    std::printf("  event %d (%s): c/(gamma H) = %.4f (bracket %.4f - %.4f), c = %.2f kPa, %s moving; "
                "at rest: crest L/H = %.3f, detached %.4f H^2 (%.0f %% moved before), %u removed, surface slope %.1f deg\n",
                f.index, f.kind.empty() ? "failure" : f.kind.c_str(), f.c_over_gammaH, f.c_fail_over_gammaH, f.c_over_gammaH,
                f.cohesion_kPa, compare::counted(f.moving_particles, "disc").c_str(), f.L_over_H, f.detached_area_over_H2,
                100.0 * f.remnant_fraction, f.removed_particles, f.surface_slope_at_rest_deg);
  }
  if (r.limit_analysis) {
    for (const CliffLaFailureEntry& f : r.limit_analysis->failures) {
      std::printf("  limit analysis failure %d: c/(gamma H) = %.4f, L/H = %.3f\n", f.index, f.c_over_gammaH, f.L_over_H);
    }
  }
  if (r.weathering) std::printf("  weathering: %s\n", r.weathering->stop.c_str());
  if (r.fronts) {
    const CliffFrontsEntry& f = *r.fronts;
    std::printf("  weathering fronts: c_ini %.6g kPa (c_mu %.6g N/m), vx %.6g m/yr, vy %.6g m/yr, vD %.6g /yr (delta_x %.4g m, "
                "delta_y %.4g m), C = %.3g, %s erosion\n",
                f.c_ini_kPa, f.c_ini_mu_N_per_m, f.vx_m_per_yr, f.vy_m_per_yr, f.vD_per_yr, f.delta_x_m, f.delta_y_m,
                f.time_scale_C, f.erosion.c_str());
    for (const CliffFrontsEventEntry& e : f.events) {
      std::printf("  event %d (%s) at %.4g yr: crest L/H = %s (surface %.3f), detached %.4f H^2 (%u discs, %.0f %% bonded, largest cluster "
                  "%.4f H^2), %u removed\n",
                  e.index, e.kind.c_str(), e.time_yr, bonded_crest_text(e.L_over_H).c_str(), e.L_surface_over_H, e.detached_area_over_H2, e.moved_particles,
                  100.0 * e.bonded_fraction, e.largest_cluster_area_over_H2, e.removed_particles);
    }
    const CliffRetreatPointEntry* last = f.series.empty() ? nullptr : &f.series.back();
    std::printf("  weathering fronts: %s; %.4g yr reached%s, %zu events, %llu steps\n", f.stop_message.c_str(), f.time_yr,
                last ? (", crest L/H " + bonded_crest_text(last->L_over_H) + " (surface " +
                        text::significant(last->L_surface_over_H, 4) + ") at the end").c_str()
                     : "",
                f.events.size(), static_cast<unsigned long long>(f.dem_steps));
  }
  std::printf("  wall time %.2f s%s%s\n", r.wall_time_s,
              r.invocations > 1 ? (" over " + std::to_string(r.invocations) + " invocations (this one " +
                                   text::significant(std::round(100 * r.wall_time_this_invocation_s) / 100) + " s)").c_str()
                                : "",
              r.failures.empty() && !r.fronts ? "; failures: none computed (--failures 0)" : "");
}

void run_cliff_command(const CliffOptions& o) {
  CliffSpec spec;
  try {
    spec = load_cliff_spec(o.scene, o.set);
  } catch (const SceneFileError& e) {
    throw InputError(e.what());
  }
  if (o.lambda) spec.lambda = *o.lambda;
  if (o.threads) spec.threads = *o.threads;
  if (o.erosion) spec.weathering.erosion = *o.erosion == "none" ? Erosion::none : Erosion::strong;
  CliffRunOptions ro;
  ro.dir = o.out.empty() ? fs::path("out") / fs::path(o.scene).stem() : fs::path(o.out);
  ro.cliff_file = o.scene;
  ro.resume = o.resume;
  ro.force = o.force;
  ro.failures = o.first_failure ? 1u : o.failures.value_or(spec.weathering.failures);
  ro.stop_at_step = o.stop_at_step;
  ro.lowering_checkpoint_s = o.lowering_checkpoint_s;
  ro.stop_after_trials = o.stop_after_trials;

  // Ctrl-C is caught from the start to the weathering (the preparation stops at its next
  // state); in the weathering it ends demla as before the catch.
  std::optional<SigintFlag> sigint;
  CliffFigures figures(ro.dir, spec, o.figures);
  CliffRunHooks h;
  h.preparation.interrupted = [] { return SigintFlag::raised(); };
  h.on_weathering = [&](const CliffWeatheringStart& w) {
    sigint.reset();
    figures.start(w.failures_kept);
  };
  h.on_event = [&](const char* what, const SuccessiveFailure& f, const State& s) { figures.state(what, f, s); };
  h.on_fronts_event = [&](const char* what, const FrontsEvent& e, const State& s) { figures.fronts_state(what, e, s); };
  h.on_fronts_weathered = [&](const FrontsResult& r) { figures.fronts_end(r); };
  h.complete = [&](CliffRecord& r, const SuccessiveResult* weathered) {
    if (r.fronts) {
      figures.fronts_retreat(r);
      r.fronts->figures = figures.files();
    }
    if (!weathered) return;
    r.limit_analysis = compare::cliff_la_entry(compare::la_sequence_for(spec, weathered->failures.size()));
    figures.sequence(r);
    r.weathering->figures = figures.files();
  };
  compare::StatusLines lines("demla cliff", global_options().quiet);
  compare::CliffProgress progress(lines, o.scene);
  progress.attach(h);
  if (o.json) {  // the JSON on stdout: the progress lines alone on stderr
    h.preparation.on_stage_start = {};
    h.preparation.on_stage_end = {};
  }
  sigint.emplace();
  CliffRun run;
  try {
    run = dem::run_cliff(spec, ro, h);
  } catch (const CliffRunRefused& e) {
    throw InputError(e.what());
  }
  sigint.reset();
  if (run.outcome == RunOutcome::interrupted) throw Interrupted(run.message);
  if (run.outcome == RunOutcome::failed) throw CommandError(run.message);
  if (o.json) {
    std::printf("%s\n", cliff_record_text(*run.record).c_str());
  } else {
    print_table(*run.record);
    if (run.outcome == RunOutcome::stopped) std::printf("  %s\n", run.message.c_str());
  }
}

}  // namespace

void add_cliff_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "cliff", "The DEM cliff of Utili & Nova (2008), figure 20: preparation and weathering (uniform, or the fronts of section 5.4) "
      "of a cliff file");
  auto o = std::make_shared<CliffOptions>();
  cmd->add_option("SCENE", o->scene, "cliff file (TOML, see data/scenes/README.md, \"Cliff files\"), or the name of a shipped one")
      ->required()
      ->transform(existing_or_shipped("scenes"))
      ->type_name("FILE");
  cmd->add_option("--lambda", o->lambda, "radius scale factor (overrides the file's cliff.lambda)")
      ->check(finite_in(0.0, true, 1e6, false));
  cmd->add_flag("--json", o->json, "print one JSON object instead of the table");
  cmd->add_option("--out", o->out, "output folder (default out/<cliff file stem>)")->type_name("DIR");
  cmd->add_flag("--resume", o->resume, "continue the newest run file of this cliff in the output folder from its last checkpoint");
  cmd->add_flag("--force", o->force, "overwrite an earlier run's file (not with --resume)");
  cmd->add_option("--threads", o->threads, "Threads of the DEM runs (same results for any count)")->check(integer_in(1, 1024));
  cmd->add_option("--stop-at-step", o->stop_at_step, "stop cleanly at the first state at or after step N (resume later)")
      ->check(integer_in(1, std::int64_t{1} << 62));
  cmd->add_option("--lowering-checkpoint-s", o->lowering_checkpoint_s,
                  "inside a bracket, checkpoint a lowering step that stood at most every S seconds of wall time "
                  "(default 600; 0: each), so a killed run resumes inside the bracket")
      ->check(finite_in(0.0, false, 1e9, false));
  cmd->add_option("--stop-after-trials", o->stop_after_trials,
                  "stop the weathering after N trials (lowering steps and bisections), as a kill would, to resume later")
      ->check(integer_in(1, 1000000));
  cmd->add_flag("--first-failure", o->first_failure, "weather to the first failure only (as --failures 1)");
  cmd->add_option("--failures", o->failures,
                  "after the preparation, weather uniformly to N failures (default: the file's weathering.failures, "
                  "5; 0: preparation only)")
      ->check(integer_in(0, 1000));
  cmd->add_option("--erosion", o->erosion,
                  "strong (detached discs deleted, the paper's) or none (debris kept); default: the file's weathering.erosion")
      ->check(CLI::IsMember({"strong", "none"}));
  cmd->add_option("--set", o->set,
                  "KEY=VALUE: override a key of the cliff file (e.g. weathering.tolerance_rel=0.005, "
                  "preparation.time_step_safety=0.2); repeatable")
      ->type_name("KEY=VALUE")
      ->check(key_equals_value())
      ->allow_extra_args(false);
  cmd->add_flag("!--no-figures", o->figures, "no gnuplot figures");
  cmd->callback([o] { run_cliff_command(*o); });
}

}  // namespace demla::app
