// `demla cliff SCENE.toml [--lambda L] [--json] [--out DIR] [--resume] [--force]
//  [--threads T] [--stop-at-step N] [--failures N] [--first-failure] [--erosion strong|none]
//  [--no-figures]`: the DEM cliff of Utili & Nova (2008), figure 20 (a cliff file,
// data/scenes/README.md "Cliff files"), prepared by its stages (dem/cliff.hpp: expansion,
// gravity, bonding, withdrawal of the face and front-ground walls, rest), then the geostatic
// check, then uniform weathering to N failures (default 5; 0: preparation only;
// --first-failure = 1; cliff.hpp weather_successive: each onset bracketed to 1 % of c, the
// failure followed to rest, strong erosion by default) filling `failures`, with snapshots at
// each onset and rest in DIR/<name>.weathering.h5, a figure per onset and rest and the
// sequence against limit analysis (la::run_failure_sequence) in DIR (cliff_figures.hpp).
//
// Output: DIR/<name>.h5 and .xmf (the run file, output.hpp: series, snapshots, checkpoints,
// one /stages/<k> record per stage), DIR/cliff.json (the JSON below, written atomically);
// DIR defaults to out/<cliff file stem>. stdout: a table, or with --json one JSON object with
// particles, wall_time_s (the run's, over its invocations: wall_time_this_invocation_s,
// invocations), lambda, failures, the calibration
// used, the micro parameters, porosity, the stages with their steps, and the geostatic check.
// Progress on stderr: a line in place on a terminal, a status line every 10 s otherwise, and
// a line per stage start and end.
//
// Resume: a killed run's DIR/<name>.h5.tmp (or a finished, stopped one) holds checkpoints
// (flushed as written). --resume continues the newest file of the run in DIR (<name>.h5[.tmp],
// <name>.restart-K.h5[.tmp]: the one with the latest checkpoint) from its last checkpoint,
// bit for bit as the uninterrupted run, into the next free <name>.restart-K.h5; without a file
// to resume it starts afresh. The cliff (after --lambda) must be the one the file was made
// with. --stop-at-step N stops cleanly at the first state at or after step N (as Ctrl-C, for
// splitting a run into jobs and for tests), exit 0 with "complete": false.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cliff_figures.hpp"
#include "commands.hpp"
#include "demla/compare/comparison.hpp"
#include "demla/compare/dem_profile.hpp"
#include "demla/compare/progress.hpp"
#include "demla/la/sequence.hpp"
#include "demla/experiments/cliff.hpp"
#include "demla/dem/monitors.hpp"
#include "demla/dem/output.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/dem/stages.hpp"
#include "demla/dem/step.hpp"

namespace demla::app {

namespace {

namespace fs = std::filesystem;
using namespace demla::dem;
using nlohmann::json;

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

volatile std::sig_atomic_t g_cliff_interrupted = 0;
extern "C" void on_cliff_sigint(int /*sig*/) { g_cliff_interrupted = 1; }

bool quiet() { return global_options().quiet; }

// Progress on stderr: in place on a terminal, a line every 10 s otherwise; each with the
// stage's ETA (compare/progress.hpp): from the fraction done when the stage ends after a number
// of steps or a time; from the unbalanced-force ratio's decay since the stage's first line
// when it waits for equilibrium (else, under a step cap, at most the cap's).
class StageProgress {
 public:
  StageProgress(const Scene& scene, std::string label, const State& s, const StageCursor& c, const StageStop& until)
      : scene_(scene), label_(std::move(label)), start_step_(s.step), start_time_s_(s.time_s), until_(until),
        stage_start_step_(c.start_step), stage_start_time_s_(c.start_time_s), tty_(isatty(fileno(stderr)) != 0),
        t0_(Clock::now()), last_(t0_) {}
  void tick(const State& s) {
    if (quiet()) return;
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_).count() < (tty_ ? 0.25 : 10.0)) return;
    last_ = now;
    print(s, false);
  }
  void done(const State& s) {
    if (!quiet() && tty_) print(s, true);
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::string eta(const State& s, double unbalanced, double wall) {
    const double steps_done = double(s.step - start_step_);
    if (until_.steps && !until_.equilibrium)
      return compare::eta_text(
          compare::eta_from_fraction(steps_done, double(stage_start_step_ + *until_.steps) - double(start_step_), wall));
    if (until_.time_s && !until_.equilibrium)
      return compare::eta_text(compare::eta_from_fraction(s.time_s - start_time_s_,
                                                          stage_start_time_s_ + *until_.time_s - start_time_s_, wall));
    if (until_.equilibrium && until_.equilibrium->criterion == EquilibriumCriterion::unbalanced_force_ratio) {
      const double target = until_.equilibrium->value;
      char to[64];
      std::snprintf(to, sizeof to, " to unbalanced < %.3g", target);
      if (!first_) {
        first_ = {unbalanced, wall};
      } else if (const auto e = compare::eta_to_threshold(first_->first, unbalanced, target, wall - first_->second)) {
        return compare::eta_text(e) + to;
      }
      const std::optional<std::uint64_t> cap = until_.steps ? until_.steps : until_.max_steps;
      if (cap) {
        const auto at_most = compare::eta_from_fraction(steps_done, double(stage_start_step_ + *cap) - double(start_step_), wall);
        if (at_most) return "ETA unknown" + std::string(to) + " (at most " + compare::format_duration(*at_most) + ")";
      }
      return "ETA unknown" + std::string(to);
    }
    return compare::eta_text(std::nullopt);
  }
  void print(const State& s, bool final) {
    const double wall = std::chrono::duration<double>(Clock::now() - t0_).count();
    const Monitors m = compute_monitors(scene_, s);
    char line[400];
    std::snprintf(line, sizeof line, "%s: step %llu  t = %.5g s  KE = %.4g J  unbalanced %.3g  %.0f steps/s  %s",
                  label_.c_str(), static_cast<unsigned long long>(s.step), s.time_s, m.kinetic_energy_J,
                  m.unbalanced_force_ratio, wall > 0 ? double(s.step - start_step_) / wall : 0.0,
                  final ? "done" : eta(s, m.unbalanced_force_ratio, wall).c_str());
    if (tty_) {
      std::fprintf(stderr, "\r\033[K%s%s", line, final ? "\n" : "");
    } else {
      std::fprintf(stderr, "demla cliff: %s\n", line);
    }
    std::fflush(stderr);
  }
  const Scene& scene_;
  std::string label_;
  std::uint64_t start_step_;
  double start_time_s_;
  StageStop until_;
  std::uint64_t stage_start_step_;
  double stage_start_time_s_;
  bool tty_;
  Clock::time_point t0_, last_;
  std::optional<std::pair<double, double>> first_;  // (unbalanced ratio, wall s) at the first line
};

// A failure's whole record, every field exactly (JSON doubles read back bit for bit), for
// the weathering's progress file: one table of (key, field) drives both directions.
template <class Record, class Fn>
void for_each_record_field(Record& f, Fn&& fn) {
  fn("index", f.index);
  fn("c_stand_N", f.c_stand_N);
  fn("c_fail_N", f.c_fail_N);
  fn("c_stand_Pa", f.c_stand_Pa);
  fn("c_fail_Pa", f.c_fail_Pa);
  fn("c_over_gammaH", f.c_over_gammaH);
  fn("c_fail_over_gammaH", f.c_fail_over_gammaH);
  fn("L_over_H", f.L_over_H);
  fn("crest_at_rest_over_H", f.crest_at_rest_over_H);
  fn("L_onset_over_H", f.L_onset_over_H);
  fn("moving_particles", f.moving_particles);
  fn("lowering_steps", f.lowering_steps);
  fn("bisections", f.bisections);
  fn("removed_particles", f.removed_particles);
  fn("particles_at_rest", f.particles_at_rest);
  fn("debris_slope_deg", f.debris_slope_deg);
  fn("debris_slope_points", f.debris_slope_points);
  fn("onset_step", f.onset_step);
  fn("rest_step", f.rest_step);
  fn("follow_steps", f.follow_steps);
  fn("quiet_steps", f.quiet_steps);
  fn("quiet_move_over_r_max", f.quiet_move_over_r_max);
  fn("rest_by", f.rest_by);
  fn("seconds_bracket", f.seconds_bracket);
  fn("seconds_follow", f.seconds_follow);
}

json failure_record(const SuccessiveFailure& f) {
  json j;
  for_each_record_field(f, [&](const char* key, const auto& v) { j[key] = v; });
  return j;
}

SuccessiveFailure failure_from_record(const json& j) {
  SuccessiveFailure f;
  for_each_record_field(f, [&](const char* key, auto& v) { v = j.at(key).get<std::decay_t<decltype(v)>>(); });
  return f;
}

// What a weathering's progress file must match to be resumed: the weathering scene (threads
// aside), the prepared state it started from (its step) and every weathering setting but the
// failure count.
std::string weathering_key(const Scene& wscene, std::uint64_t prepared_step, const SuccessiveSpec& ws) {
  Scene a = wscene;
  a.threads = 1;
  const WeatheringSpec& w = ws.weathering;
  const json settings = {w.step_fraction, w.settle_crossings, w.onset_ke_ratio, w.onset_bonded_only, w.tolerance_rel, w.max_steps,
                         to_string(ws.erosion), ws.erosion_distance_over_r_max, ws.rest_ke_fraction,
                         ws.min_follow_crossings, ws.max_follow_crossings, ws.rest_window_crossings,
                         ws.rest_move_over_r_max, ws.rest_damping, ws.max_quiet_crossings, ws.min_c_over_gammaH};
  // (A setting added later enters only when it is not its default, so the progress files of
  // runs made before it keep their key.)
  json later = json::object();
  if (ws.erosion_min_distance_over_H != SuccessiveSpec{}.erosion_min_distance_over_H)
    later["erosion_min_distance_over_H"] = ws.erosion_min_distance_over_H;
  return compare::sha256_hex(scene_to_toml(a) + "\n" + std::to_string(prepared_step) + "\n" + settings.dump() +
                             (later.empty() ? "" : "\n" + later.dump()));
}

// The file of a run named `name` in `dir` that a resume continues: of its run files
// (run_file_family), the one with the latest checkpoint.
std::optional<fs::path> newest_run_file(const fs::path& dir, const std::string& name) {
  std::optional<fs::path> best;
  std::uint64_t best_step = 0;
  for (const RunFileCheckpoints& f : run_file_family(dir / (name + ".h5"))) {
    if (!best || f.steps.back() > best_step) {
      best = f.path;
      best_step = f.steps.back();
    }
  }
  return best;
}

json summary_json(const CliffSpec& spec, const Scene& scene, const State& state, const std::vector<StageRecord>& records,
                  bool complete, double wall_s, const std::string& run_file) {
  const CliffDerived d = derive(spec);
  json j;
  j["cliff"] = spec.name;
  j["complete"] = complete;
  j["particles"] = state.particles.size();
  j["wall_time_s"] = wall_s;
  j["lambda"] = spec.lambda;
  j["failures"] = json::array();  // filled by the weathering
  j["run_file"] = run_file;
  j["step"] = state.step;
  j["time_s"] = state.time_s;
  j["calibration"] = spec.calibration_source;
  j["height_m"] = spec.height_m;
  j["unit_weight_kN_m3"] = spec.unit_weight_N_per_m3 / 1e3;
  j["phi_deg"] = spec.phi_deg;
  j["tan_phi_mu"] = d.tan_phi_mu;
  j["density_kg_per_m3"] = d.density_kg_per_m3;
  j["radii_m"] = {d.r_min_m, d.r_max_m};
  j["first_failure_cohesion_kPa"] = d.first_failure_cohesion_Pa / 1e3;
  j["first_failure_c_cont_N"] = d.first_failure_c_mu_N_per_m;
  j["bond_cohesion_N"] = d.bond_cohesion_N_per_m;
  j["withdraw_speed_m_per_s"] = d.withdraw_speed_m_per_s;
  j["withdraw_speed_over_wave_speed"] = d.withdraw_speed_m_per_s / d.wave_speed_m_per_s;
  j["porosity"] = cliff_porosity(spec, state);
  json stages = json::array();
  for (const StageRecord& r : records) {
    json s;
    s["name"] = r.name;
    s["start_step"] = r.start_step;
    if (r.end_step) {
      s["steps"] = *r.end_step - r.start_step;
      s["status"] = r.status;
    }
    stages.push_back(s);
  }
  j["stages"] = stages;
  const Monitors m = compute_monitors(scene_for_stage(scene, scene.stages.size() - 1), state);
  j["bonds_intact"] = m.bonds_intact;
  j["bonds_broken_tension"] = m.bonds_broken_tension;
  j["kinetic_energy_over_MgH"] = m.kinetic_energy_J / cliff_energy_scale_J(spec, state);
  if (complete) {
    const GeostaticCheck g = geostatic_check(spec, state);
    json geo;
    geo["x_range_m"] = {g.x_min_m, g.x_max_m};
    geo["surface_y_m"] = g.surface_y_m;
    geo["max_abs_rel_error"] = g.max_abs_rel_error;
    geo["mean_K0"] = g.mean_k0;
    json bands = json::array();
    for (const GeostaticBand& b : g.bands) {
      bands.push_back({{"depth_m", b.depth_m}, {"sigma_v_kPa", b.sigma_v_Pa / 1e3}, {"gamma_z_kPa", b.gamma_z_Pa / 1e3},
                       {"rel_error", b.rel_error}, {"sigma_h_kPa", b.sigma_h_Pa / 1e3}});
    }
    geo["bands"] = bands;
    j["geostatic"] = geo;
    const SlopeFit f = surface_slope(spec, state);
    j["slope_angle_deg"] = f.angle_deg;
  }
  return j;
}

void print_table(const json& j) {
  std::printf("cliff %s: %s, %llu discs (lambda %g), calibration %s (tan phi_mu %.6g)\n",
              j["cliff"].get<std::string>().c_str(), j["complete"].get<bool>() ? "prepared" : "not complete",
              static_cast<unsigned long long>(j["particles"].get<std::uint64_t>()), j["lambda"].get<double>(),
              j["calibration"].get<std::string>().c_str(), j["tan_phi_mu"].get<double>());
  std::printf("  bonds c_mu %.6g N (%.3g x c_cont %.6g N of the first failure, c = %.6g kPa); porosity %.4f\n",
              j["bond_cohesion_N"].get<double>(),
              j["first_failure_c_cont_N"].get<double>() > 0
                  ? j["bond_cohesion_N"].get<double>() / j["first_failure_c_cont_N"].get<double>()
                  : 0.0,
              j["first_failure_c_cont_N"].get<double>(), j["first_failure_cohesion_kPa"].get<double>(),
              j["porosity"].get<double>());
  std::printf("  %-14s %10s  %s\n", "stage", "steps", "status");
  for (const json& s : j["stages"]) {
    std::printf("  %-14s %10s  %s\n", s["name"].get<std::string>().c_str(),
                s.contains("steps") ? std::to_string(s["steps"].get<std::uint64_t>()).c_str() : "-",
                s.contains("status") ? s["status"].get<std::string>().c_str() : "running");
  }
  if (j.contains("geostatic")) {
    const json& g = j["geostatic"];
    std::printf("  geostatic check (Love-Weber bands behind the face): max |sigma_v / gamma z - 1| = %.4f, mean K0 %.3f\n",
                g["max_abs_rel_error"].get<double>(), g["mean_K0"].get<double>());
    for (const json& b : g["bands"]) {
      std::printf("    z = %6.2f m  sigma_v = %9.2f kPa  gamma z = %9.2f kPa  (%+.3f)  sigma_h = %9.2f kPa\n",
                  b["depth_m"].get<double>(), b["sigma_v_kPa"].get<double>(), b["gamma_z_kPa"].get<double>(),
                  b["rel_error"].get<double>(), b["sigma_h_kPa"].get<double>());
    }
    std::printf("  surface slope %.2f deg\n", j["slope_angle_deg"].get<double>());
  }
  for (const json& f : j["failures"]) {
    std::printf("  failure %d: c/(gamma H) = %.4f (bracket %.4f - %.4f), c = %.2f kPa, L/H = %.3f, %s moving; "
                "at rest: crest %.3f H, %u removed, surface slope %.1f deg\n",
                f["index"].get<int>(), f["c_over_gammaH"].get<double>(), f["onset_bracket"]["c_over_gammaH"][0].get<double>(),
                f["onset_bracket"]["c_over_gammaH"][1].get<double>(), f["cohesion_kPa"].get<double>(),
                f["L_over_H"].get<double>(), compare::counted(f["moving_particles"].get<unsigned>(), "disc").c_str(),
                f["crest_at_rest_over_H"].get<double>(), f["removed_particles"].get<unsigned>(),
                f["surface_slope_at_rest_deg"].get<double>());
  }
  if (j.contains("limit_analysis")) {
    for (const json& f : j["limit_analysis"]["failures"]) {
      std::printf("  limit analysis failure %d: c/(gamma H) = %.4f, L/H = %.3f\n", f["index"].get<int>(),
                  f["c_over_gammaH"].get<double>(), f["L_over_H"].get<double>());
    }
  }
  if (j.contains("weathering")) std::printf("  weathering: %s\n", j["weathering"]["stop"].get<std::string>().c_str());
  const int invocations = j.value("invocations", 1);
  std::printf("  wall time %.2f s%s%s\n", j["wall_time_s"].get<double>(),
              invocations > 1 ? (" over " + std::to_string(invocations) + " invocations (this one " +
                                 text::significant(std::round(100 * j.value("wall_time_this_invocation_s", 0.0)) / 100) + " s)").c_str()
                              : "",
              j["failures"].empty() ? "; failures: none computed (--failures 0)" : "");
}

void run_cliff(const CliffOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  // 1. The cliff and its scene; refusals before any file is made.
  CliffSpec spec;
  try {
    spec = load_cliff_spec(o.scene, o.set);
  } catch (const SceneFileError& e) {
    throw InputError(e.what());
  }
  if (o.lambda) spec.lambda = *o.lambda;
  if (o.threads) spec.threads = *o.threads;
  Scene scene;
  try {
    scene = cliff_scene(spec);
  } catch (const std::invalid_argument& e) {
    throw InputError(o.scene + ": " + e.what());
  }
  const fs::path dir = o.out.empty() ? fs::path("out") / fs::path(o.scene).stem() : fs::path(o.out);
  const std::string name = spec.name;
  const fs::path wanted = dir / (name + ".h5");
  const IfExists if_exists = o.force ? IfExists::overwrite : IfExists::refuse;

  State state;
  StageCursor cursor;
  std::vector<StageRecord> prior;
  std::optional<fs::path> source;
  if (o.resume) source = newest_run_file(dir, name);
  if (source) {
    Scene saved;
    try {
      state = load_checkpoint(*source, saved);
      prior = read_stage_records(*source);
      cursor = stage_cursor_at(prior, state.step);
    } catch (const std::exception& e) {
      throw InputError("--resume " + source->string() + ": " + e.what());
    }
    // The scene is the cliff's except the thread count (same results for any count).
    Scene a = saved, b = scene;
    a.threads = b.threads = 1;
    if (scene_to_toml(a) != scene_to_toml(b)) {
      throw InputError("--resume: " + source->string() + " was made from another cliff (a different file, --lambda or "
                       "key); give the same ones, or --out DIR for a new run");
    }
    try {
      check_restart_compatible(scene, state);
    } catch (const std::exception& e) {
      throw InputError("--resume " + source->string() + ": " + e.what());
    }
  } else {
    if (!o.force) {
      try {
        refuse_existing_run_file(wanted);
      } catch (const std::runtime_error& e) {
        throw InputError(std::string(e.what()) + "; give --resume to continue it, --force to overwrite it, or --out DIR");
      }
    }
    try {
      state = make_state(scene);
    } catch (const std::invalid_argument& e) {
      throw InputError(o.scene + ": " + e.what());
    }
  }
  // The run's wall time over its invocations: a resumed run adds this invocation's to what the
  // earlier ones recorded, in DIR/cliff.json at their end and in the weathering progress file
  // at each of its checkpoints (below), so an invocation killed in the weathering counts up to
  // its last checkpoint; one killed in the preparation counts nothing. (A cliff.json from
  // before this count holds its last invocation's time: counted as one invocation.)
  double earlier_wall_s = 0.0;
  int earlier_invocations = 0;
  if (source && fs::exists(dir / "cliff.json")) {
    try {
      std::ifstream in(dir / "cliff.json");
      const json prev = json::parse(in);
      if (prev.value("cliff", std::string()) == spec.name && prev.value("lambda", 0.0) == spec.lambda) {
        earlier_wall_s = prev.value("wall_time_s", 0.0);
        earlier_invocations = prev.value("invocations", 1);
      }
    } catch (const std::exception&) {
      // an unreadable summary counts nothing; the run itself is in the run files
    }
  }
  const auto elapsed_s = [&t0] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError("cannot create the output folder '" + dir.string() + "': " + ec.message());

  const std::size_t n = scene.stages.size();
  std::vector<StageRecord> records;
  for (const StageRecord& r : prior) {
    if (r.stage < cursor.stage) records.push_back(r);
  }
  std::string run_file = source ? source->string() : wanted.string();
  bool complete = cursor.stage >= n;
  bool stopped = false;
  if (!complete) {
    const fs::path h5_path = source ? restart_run_path(wanted, *source, if_exists) : wanted;
    run_file = h5_path.string();
    if (!quiet()) {
      const CliffDerived d = derive(spec);
      std::fprintf(stderr,
                   "demla cliff: %s: %u discs, lambda %g, tan phi_mu %.6g (calibration %s), bonds %.6g N, dt %.4g s%s"
                   " | writing %s\n",
                   o.scene.c_str(), state.particles.size(), spec.lambda, d.tan_phi_mu, spec.calibration_source.c_str(),
                   d.bond_cohesion_N_per_m, state.dt_s,
                   source ? (" | resuming " + source->string() + " at step " + std::to_string(state.step)).c_str() : "",
                   h5_path.string().c_str());
    }
    RunOutput out(h5_path, scene, if_exists);
    if (source) out.set_restart_source(*source, state.step);
    for (const StageRecord& r : records) out.write_stage(r);
    out.enter_stage(std::min(cursor.stage, n - 1));
    out.observe(state);
    std::vector<Scene> scenes;
    for (std::size_t k = 0; k < n; ++k) scenes.push_back(scene_for_stage(scene, k));
    std::optional<StageProgress> progress;
    auto label = [&](std::size_t k) {
      return "stage " + std::to_string(k + 1) + "/" + std::to_string(n) + " '" + scene.stages[k].name + "'";
    };
    Observer writer = out.observer(
        [&](const State& s) {
          if (progress) progress->tick(s);
          if (o.stop_at_step && s.step >= *o.stop_at_step) return false;
          return !g_cliff_interrupted;
        },
        100);
    StageObserver obs;
    obs.every_steps = writer.every_steps;
    obs.on_state = [&](const State& s, const StageCursor&) { return writer.on_state(s); };
    obs.on_stage_start = [&](const State& s, const StageCursor& c, const Stage& st) {
      if (!quiet() && !o.json) {
        std::fprintf(stderr, "demla cliff: %s %s at step %llu\n", label(c.stage).c_str(),
                     s.step == c.start_step ? "starts" : "resumes", static_cast<unsigned long long>(s.step));
      }
      StageRecord r;
      r.stage = c.stage;
      r.name = st.name;
      r.start_step = c.start_step;
      r.start_time_s = c.start_time_s;
      out.enter_stage(c.stage);
      out.write_stage(r);
      progress.emplace(scenes[c.stage], label(c.stage), s, c, st.until);
    };
    obs.on_stage_end = [&](const State& s, const StageResult& r) {
      if (progress) progress->done(s);
      progress.reset();
      if (!quiet() && !o.json) {
        std::fprintf(stderr, "demla cliff: %s ends at step %llu (%llu steps): %s: %s\n", label(r.stage).c_str(),
                     static_cast<unsigned long long>(s.step), static_cast<unsigned long long>(r.end_step - r.start_step),
                     to_string(r.status), r.reason.c_str());
      }
      const StageRecord rec = stage_record(r, s.time_s);
      out.write_stage(rec);
      records.push_back(rec);
    };
    g_cliff_interrupted = 0;
    const auto previous = std::signal(SIGINT, on_cliff_sigint);
    std::vector<StageResult> results;
    try {
      results = run_stages(scene, state, obs, cursor);
    } catch (...) {
      std::signal(SIGINT, previous);
      throw;
    }
    std::signal(SIGINT, previous);
    RunResult res;
    for (const StageResult& r : results) res.steps_run += r.run.steps_run;
    if (!results.empty()) {
      const StageResult& last = results.back();
      res.status = last.run.status;
      res.last_good_step = last.run.last_good_step;
      res.message = label(last.stage) + ": " + to_string(last.status) + ": " + last.reason;
      if (last.status == StageStatus::stopped_by_observer) res.status = RunStatus::stopped_by_observer;
    }
    RunOutcome outcome = outcome_of(res);
    if (!results.empty() && !is_trouble(res.status)) {
      const StageResult& last = results.back();
      outcome = stage_done(last.status) && last.stage + 1 == n ? RunOutcome::finished : RunOutcome::stopped;
      if (last.status == StageStatus::stopped_by_observer && g_cliff_interrupted) outcome = RunOutcome::interrupted;
    }
    out.finish(state, res, outcome);
    if (!results.empty()) {
      const StageResult& last = results.back();
      if (is_trouble(res.status)) {
        const auto cp = out.last_checkpoint_step();
        throw CommandError("cliff run stopped at step " + std::to_string(state.step) + ": " + res.message +
                           (cp ? " (last good checkpoint: step " + std::to_string(*cp) + " in " + out.path().string() + ")" : ""));
      }
      if (last.status == StageStatus::max_steps_reached) {
        throw CommandError(label(last.stage) + ": " + last.reason + "; the run so far is in " + out.path().string());
      }
      if (last.status == StageStatus::stopped_by_observer) {
        if (g_cliff_interrupted) {
          throw Interrupted("interrupted at step " + std::to_string(state.step) + "; resume with --resume (the run so far is in " +
                            out.path().string() + ")");
        }
        stopped = true;
      }
    }
    complete = !stopped;
    run_file = out.path().string();
  }

  // 2. Uniform weathering, failure after failure (cliff.hpp weather_successive), from the
  // prepared state, checkpointed at each rest: a resumed run goes on after the last failure
  // at rest (bit for bit as the uninterrupted run: weather_successive's SuccessiveStart). Snapshots (discs,
  // velocities, bonds) and a checkpoint at each onset and rest go to DIR/<name>.weathering.h5
  // (+ .xmf); a figure per onset and per rest (failure-K-onset, failure-K-rest) and the
  // sequence against limit analysis (sequence) in DIR.
  const std::uint32_t n_failures = o.first_failure ? 1u : o.failures.value_or(spec.weathering.failures);
  std::optional<SuccessiveResult> weathered;
  fs::path weathering_file = dir / (name + ".weathering.h5");  // where this invocation's snapshots went
  int weathering_resumed_after = 0;                            // failures a resumed weathering kept
  SuccessiveSpec ws = spec.weathering;  // the file's [weathering], then the options
  ws.failures = std::max<std::uint32_t>(1, n_failures);
  if (o.erosion) ws.erosion = *o.erosion == "none" ? Erosion::none : Erosion::strong;
  std::optional<la::SequenceResult> la_seq;
  json figures = json::array();  // the figures rendered (PNG + SVG beside each)
  if (n_failures > 0 && complete) {
    if (!quiet()) {
      std::fprintf(stderr, "demla cliff: uniform weathering to %s, %s erosion ...\n",
                   compare::counted(n_failures, "failure").c_str(), to_string(ws.erosion).c_str());
    }
    const CliffDerived d = derive(spec);
    const Scene wscene = weathering_scene(scene);
    const fs::path wpath = dir / (name + ".weathering.h5");
    const fs::path progress_path = dir / (name + ".weathering.json");
    const std::string wkey = weathering_key(wscene, state.step, ws);
    // --resume: the weathering goes on from the rest checkpoint of the last failure done (the
    // progress file DIR/<name>.weathering.json, rewritten at each rest), when that file was
    // made from this cliff, preparation and weathering settings and holds fewer failures than
    // asked for; otherwise it starts from the prepared state, and says why.
    std::optional<SuccessiveStart> wstart;
    State wstate;
    fs::path wfile = wpath;
    if (o.resume && fs::exists(progress_path)) {
      json pj;
      try {
        std::ifstream in(progress_path);
        pj = json::parse(in);
      } catch (const std::exception&) {
        pj = json();
      }
      std::string why, key;
      if (pj.is_object() && pj.contains("key") && pj["key"].is_string()) key = pj["key"].get_ref<const std::string&>();
      if (!pj.is_object() || !pj.contains("failures") || !pj["failures"].is_array()) {
        why = "it cannot be read";
      } else if (key != wkey) {
        why = "it was made with another cliff, preparation or weathering setting (key " + key + ", this run " + wkey + ")";
      } else if (pj["failures"].size() >= n_failures) {
        why = "it holds " + compare::counted(pj["failures"].size(), "failure") + ", as many as asked for or more";
      }
      if (why.empty()) {
        const fs::path cp = pj.at("checkpoint_file").get<std::string>();
        const fs::path src = fs::exists(cp) ? cp : fs::path(cp.string() + ".tmp");
        Scene saved;
        try {
          wstate = load_checkpoint(src, saved, pj.at("checkpoint_step").get<std::uint64_t>());
          check_restart_compatible(wscene, wstate);
        } catch (const std::exception& e) {
          throw InputError("--resume " + src.string() + ": " + e.what());
        }
        SuccessiveStart st;
        for (const json& r : pj["failures"]) st.done.push_back(failure_from_record(r));
        st.c_stand_N = pj.at("c_stand_N").get<double>();
        // Inside a bracket: the checkpoint is a standing lowering step's end.
        if (pj.contains("lowering")) {
          const json& lj = pj.at("lowering");
          st.lowering = BracketStart{lj.at("index").get<int>(), st.c_stand_N, lj.at("lowering_steps").get<std::uint32_t>()};
        }
        wfile = restart_run_path(wpath, src);
        // An invocation killed after its last summary counts to its last checkpoint.
        if (pj.value("wall_time_total_s", 0.0) > earlier_wall_s) {
          earlier_wall_s = pj["wall_time_total_s"].get<double>();
          earlier_invocations = std::max(earlier_invocations, pj.value("invocations", 1));
        }
        if (!quiet()) {
          char what[160];
          if (st.lowering) {
            std::snprintf(what, sizeof what, "inside failure %d's bracket (after %s)", st.lowering->index,
                          compare::counted(st.lowering->lowering_steps, "lowering step").c_str());
          } else {
            std::snprintf(what, sizeof what, "after failure %d%s", st.done.back().index,
                          st.done.back().rest_by.empty() ? " (not yet at rest)" : "");
          }
          std::fprintf(stderr, "demla cliff: resuming the weathering %s from step %llu of %s, into %s\n", what,
                       static_cast<unsigned long long>(wstate.step), src.string().c_str(), wfile.string().c_str());
        }
        wstart = std::move(st);
      } else if (!quiet()) {
        std::fprintf(stderr, "demla cliff: %s not resumed: %s; the weathering starts from the prepared state\n",
                     progress_path.string().c_str(), why.c_str());
      }
    }
    const int failures_kept = !wstart ? 0 : wstart->lowering ? wstart->lowering->index - 1 : wstart->done.back().index;
    // An earlier run's figures in DIR go first (a shorter sequence would leave stale ones),
    // but those of the failures a resumed weathering keeps.
    for (const fs::path& folder : {dir, dir / "gnuplot"}) {
      for (auto it = fs::directory_iterator(folder, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
        const std::string f = it->path().filename().string();
        std::error_code rm;
        if (f.rfind("sequence", 0) == 0) fs::remove(it->path(), rm);
        if (f.rfind("failure-", 0) == 0 && std::atoi(f.c_str() + 8) > failures_kept) fs::remove(it->path(), rm);
      }
      ec.clear();
    }
    for (int k = 1; k <= failures_kept; ++k) {
      for (const char* what : {"onset", "rest"}) {
        const std::string fig = "failure-" + std::to_string(k) + "-" + what + ".png";
        if (fs::exists(dir / fig)) figures.push_back(fig);
      }
    }
    RunOutput wout(wfile, wscene, IfExists::overwrite);
    weathering_file = wfile;
    weathering_resumed_after = failures_kept;
    std::vector<SuccessiveFailure> done = wstart ? wstart->done : std::vector<SuccessiveFailure>{};
    // The progress file: every failure done, the cohesion the checkpoint at `step` of wfile
    // stands at, and, inside a bracket, where its lowering stands (what --resume reads).
    const auto write_progress = [&](double c_stand_N, std::uint64_t step, const BracketStart* lowering) {
      json done_json = json::array();
      for (const SuccessiveFailure& g : done) done_json.push_back(failure_record(g));
      json pj = {{"key", wkey}, {"failures", done_json}, {"c_stand_N", c_stand_N}};
      if (lowering) {
        // (its cohesion is c_stand_N above)
        pj["lowering"] = {{"index", lowering->index}, {"lowering_steps", lowering->lowering_steps}};
      }
      pj["checkpoint_step"] = step;
      pj["checkpoint_file"] = wfile.string();
      pj["wall_time_total_s"] = earlier_wall_s + elapsed_s();
      pj["invocations"] = earlier_invocations + 1;
      write_text_atomically(progress_path, pj.dump(1) + "\n");
    };
    // The weathering's ETA: the wall time per failure of this invocation's failures so far.
    const auto weathering_t0 = std::chrono::steady_clock::now();
    auto last_rest = weathering_t0;
    double per_failure_s = 0.0;  // 0: no failure done yet in this invocation
    const compare::VelocityArrows arrows = compare::velocity_arrows(spec);
    const auto on_event = [&](const char* what, const SuccessiveFailure& f, const State& s) {
      wout.write_snapshot(s);
      wout.write_checkpoint(s);
      // The progress file: every failure done and the checkpoint of the last rest.
      if (std::string(what) == "rest") {
        if (!done.empty() && done.back().index == f.index) {
          done.back() = f;
        } else {
          done.push_back(f);
        }
        write_progress(f.c_fail_N, s.step, nullptr);
      }
      char line[480];
      if (std::string(what) == "onset") {
        std::snprintf(line, sizeof line,
                      "failure %d of %u onset at step %llu: c/(gamma H) = %.4f (bracket %.4f - %.4f), rearmost moving top disc at %.3f H, "
                      "%s moving",
                      f.index, n_failures, static_cast<unsigned long long>(s.step), f.c_over_gammaH, f.c_fail_over_gammaH,
                      f.c_over_gammaH, f.L_onset_over_H, compare::counted(f.moving_particles, "disc").c_str());
      } else {
        // The time left at the rate of the failures done in this invocation.
        last_rest = std::chrono::steady_clock::now();
        const int done_here = f.index - failures_kept;
        per_failure_s = std::chrono::duration<double>(last_rest - weathering_t0).count() / std::max(1, done_here);
        const int left = static_cast<int>(n_failures) - f.index;
        const std::string eta =
            left > 0 ? "; " + compare::counted(static_cast<std::size_t>(left), "failure") + " left, " +
                           compare::eta_text(compare::eta_from_fraction(done_here, done_here + left,
                                                                        per_failure_s * done_here)) +
                           " (if each takes as long as those so far)"
                     : "";
        std::snprintf(line, sizeof line,
                      "failure %d of %u at rest at step %llu (%s): crest at %.3f H, %s removed, %u left%s%s", f.index,
                      n_failures, static_cast<unsigned long long>(s.step), f.rest_by.empty() ? "not at rest" : f.rest_by.c_str(),
                      f.crest_at_rest_over_H, compare::counted(f.removed_particles, "disc").c_str(), f.particles_at_rest,
                      f.quiet_steps ? (", quiet phase " + std::to_string(f.quiet_steps) + " damped steps moved discs by up to " +
                                       std::to_string(f.quiet_move_over_r_max).substr(0, 6) + " r_max")
                                          .c_str()
                                    : "",
                      eta.c_str());
      }
      // On stderr whatever --json (stdout): the progress of a long weathering.
      if (!quiet()) std::fprintf(stderr, "%sdemla cliff: %s\n", isatty(fileno(stderr)) ? "\r\033[K" : "", line);
      if (o.figures) {
        char title[200];
        std::snprintf(title, sizeof title, "%s: failure %d %s, c/(gamma H) = %.4f%s", name.c_str(), f.index, what,
                      f.c_over_gammaH,
                      std::string(what) == "rest" ? (", L/H = " + std::to_string(f.L_over_H).substr(0, 5)).c_str() : "");
        const std::string fig = "failure-" + std::to_string(f.index) + "-" + what;
        if (cliff_state_figure(dir, fig, title, s, d.x_face_m, d.y_top_m, arrows) &&
            std::find(figures.begin(), figures.end(), fig + ".png") == figures.end()) {
          figures.push_back(fig + ".png");
        }
      }
    };
    // Progress of the brackets: each trial in place on a terminal, a line every 10 s otherwise.
    const bool tty = isatty(fileno(stderr)) != 0;
    auto last_trial_line = std::chrono::steady_clock::now();
    int trials = 0;  // of this run (--stop-after-trials counts these)
    // The trial's number inside its failure's bracket, as printed: a resumed bracket goes on
    // counting after its standing lowering steps.
    int bracket_index = wstart && wstart->lowering ? wstart->lowering->index : 0;
    int bracket_trials = wstart && wstart->lowering ? static_cast<int>(wstart->lowering->lowering_steps) : 0;
    const auto on_trial = [&](int index, double c_over_gammaH, bool stood, const State& s) {
      ++trials;
      if (index != bracket_index) {
        bracket_index = index;
        bracket_trials = 0;
      }
      ++bracket_trials;
      // --stop-after-trials: as a kill after that trial (the run file stays .tmp), but clean.
      if (o.stop_after_trials && trials >= static_cast<int>(*o.stop_after_trials)) {
        // The weathering file is committed (its checkpoints kept), as the stop of a stage.
        RunResult rr;
        rr.status = RunStatus::stopped_by_observer;
        rr.message = "stopped after " + std::to_string(trials) + " weathering trials (--stop-after-trials)";
        wout.finish(s, rr);
        throw Interrupted("stopped after " + std::to_string(trials) +
                          " weathering trials (--stop-after-trials); continue with --resume (the progress file is " +
                          progress_path.string() + ")");
      }
      const auto now = std::chrono::steady_clock::now();
      if (quiet() || (!tty && std::chrono::duration<double>(now - last_trial_line).count() < 10.0)) return;
      last_trial_line = now;
      // The ETA: the failures from this one on at the time per failure so far, less the time
      // since the last rest; unknown before a first failure, or once this one runs over.
      std::optional<double> eta;
      if (per_failure_s > 0.0) {
        const double left_s = per_failure_s * (static_cast<int>(n_failures) - index + 1) -
                              std::chrono::duration<double>(now - last_rest).count();
        if (left_s > 0.0) eta = left_s;
      }
      std::fprintf(stderr, "%sdemla cliff: failure %d of %u: trial %d at c/(gamma H) = %.5f %s (step %llu), %s%s",
                   tty ? "\r\033[K" : "", index, n_failures, bracket_trials, c_over_gammaH, stood ? "stands" : "fails",
                   static_cast<unsigned long long>(s.step), compare::eta_text(eta).c_str(), tty ? "" : "\n");
      std::fflush(stderr);
    };
    // Checkpoints inside a bracket: after a lowering step that stood, at most every
    // --lowering-checkpoint-s seconds, the state and the progress file with where the
    // bracket stands ("lowering"); a resume goes on from there (SuccessiveStart::lowering).
    auto last_lowering_checkpoint = std::chrono::steady_clock::now();
    const auto on_lowering = [&](const BracketStart& at, const State& s) {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last_lowering_checkpoint).count() < o.lowering_checkpoint_s) return;
      last_lowering_checkpoint = now;
      wout.write_checkpoint(s);
      write_progress(at.c_stand_N, s.step, &at);
    };
    weathered = weather_successive(spec, scene, wstart ? wstate : state, ws, on_event, wstart ? &*wstart : nullptr, on_trial,
                                   on_lowering);
    if (tty && !quiet() && trials > 0) std::fprintf(stderr, "\n");
    RunResult rr;
    rr.status = RunStatus::reached_end_step;
    rr.message = weathered->stop_message;
    wout.finish(weathered->final_state, rr);
    if (weathered->failures.empty()) throw CommandError("weathering: " + weathered->stop_message);
    if (!quiet()) std::fprintf(stderr, "demla cliff: weathering: %s\n", weathered->stop_message.c_str());
    // The limit-analysis sequence of the same cliff (strong erosion), for the figure and JSON.
    la_seq = compare::la_sequence_of(spec, static_cast<int>(std::max<std::size_t>(weathered->failures.size(), 3)));
    if (o.figures) {
      SequenceCurve la_curve{"limit analysis (strong erosion)", {}};
      for (const la::FailureRecord& r : la_seq->failures) la_curve.points.push_back({r.L_over_H, r.c_over_gammaH});
      char label[160];
      std::snprintf(label, sizeof label, "DEM lambda = %g, %s erosion", spec.lambda,
                    ws.erosion == Erosion::strong ? "strong" : "no");
      SequenceCurve dem_curve{label, {}};
      for (const SuccessiveFailure& f : weathered->failures) dem_curve.points.push_back({f.L_over_H, f.c_over_gammaH});
      if (failure_sequence_figure(dir, "sequence", name + ": c/(gamma H) against crest retreat L/H", {la_curve, dem_curve})) {
        figures.push_back("sequence.png");
      }
    }
  }

  // 3. The summary: stdout, and DIR/cliff.json.
  const double wall = elapsed_s();
  json j = summary_json(spec, scene, state, records, complete, earlier_wall_s + wall, run_file);
  j["wall_time_this_invocation_s"] = wall;
  j["invocations"] = earlier_invocations + 1;
  if (weathered) {
    for (const SuccessiveFailure& f : weathered->failures) {
      j["failures"].push_back({{"index", f.index},
                               {"c_over_gammaH", f.c_over_gammaH},
                               {"L_over_H", f.L_over_H},
                               {"cohesion_kPa", f.c_stand_Pa / 1e3},
                               {"moving_particles", f.moving_particles},
                               {"onset_bracket",
                                {{"c_over_gammaH", {f.c_fail_over_gammaH, f.c_over_gammaH}},
                                 {"c_cont_N", {f.c_fail_N, f.c_stand_N}},
                                 {"tolerance_rel", ws.weathering.tolerance_rel}}},
                               {"crest_at_rest_over_H", f.crest_at_rest_over_H},
                               {"L_onset_over_H", f.L_onset_over_H},
                               {"removed_particles", f.removed_particles},
                               {"particles_at_rest", f.particles_at_rest},
                               {"surface_slope_at_rest_deg", f.debris_slope_deg},
                               {"surface_slope_points", f.debris_slope_points},
                               {"onset_step", f.onset_step},
                               {"rest_step", f.rest_step},
                               {"follow_steps", f.follow_steps},
                               {"quiet_steps", f.quiet_steps},
                               {"quiet_move_over_r_max", f.quiet_move_over_r_max},
                               {"rest_by", f.rest_by},
                               {"lowering_steps", f.lowering_steps},
                               {"step_fraction", ws.weathering.step_fraction},
                               {"bisections", f.bisections},
                               {"wall_time_bracket_s", f.seconds_bracket},
                               {"wall_time_follow_s", f.seconds_follow}});
    }
    j["weathering"] = {{"erosion", to_string(ws.erosion)},
                       {"failures_requested", ws.failures},
                       {"stop", weathered->stop_message},
                       {"dem_steps", weathered->dem_steps},
                       {"wall_time_s", weathered->seconds},
                       {"snapshots", weathering_file.string()},
                       {"resumed_after_failure", weathering_resumed_after},
                       {"erosion_distance_over_r_max", ws.erosion_distance_over_r_max},
                       {"erosion_min_distance_over_H", ws.erosion_min_distance_over_H},
                       {"erosion_distance_m", erosion_distance_m(ws, derive(spec).r_max_m, spec.height_m)},
                       {"onset_ke_ratio", ws.weathering.onset_ke_ratio},
                       {"onset_energy", ws.weathering.onset_bonded_only ? "bonded" : "all"},
                       {"step_fraction", ws.weathering.step_fraction},
                       {"settle_crossings", ws.weathering.settle_crossings},
                       {"tolerance_rel", ws.weathering.tolerance_rel},
                       {"min_follow_crossings", ws.min_follow_crossings},
                       {"max_follow_crossings", ws.max_follow_crossings},
                       {"rest_ke_fraction", ws.rest_ke_fraction},
                       {"rest_window_crossings", ws.rest_window_crossings},
                       {"rest_move_over_r_max", ws.rest_move_over_r_max},
                       {"rest_damping", ws.rest_damping},
                       {"max_quiet_crossings", ws.max_quiet_crossings},
                       {"figures", figures}};
    if (ws.erosion == Erosion::none) j["weathering"]["debris_slope_deg"] = weathered->failures.back().debris_slope_deg;
  }
  if (la_seq) {
    json la = json::array();
    for (const la::FailureRecord& r : la_seq->failures) {
      la.push_back({{"index", r.index}, {"c_over_gammaH", r.c_over_gammaH}, {"L_over_H", r.L_over_H}, {"cascade", r.cascade}});
    }
    j["limit_analysis"] = {{"failures", la}, {"stop", la_seq->stop_message}};
  }
  write_text_atomically(dir / "cliff.json", j.dump(2) + "\n");
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    print_table(j);
    if (stopped) std::printf("  stopped at step %llu (--stop-at-step); continue with --resume\n",
                             static_cast<unsigned long long>(state.step));
  }
}

}  // namespace

void add_cliff_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "cliff", "The DEM cliff of Utili & Nova (2008), figure 20: preparation and uniform weathering of a cliff file");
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
  cmd->callback([o] { run_cliff(*o); });
}

}  // namespace demla::app
