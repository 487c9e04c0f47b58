// A `demla cliff` run in a folder (cliff_run.hpp): the preparation through the driver, the
// weathering with its checkpoints and progress file, the record.
#include "demla/experiments/cliff_run.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "demla/dem/scene_io.hpp"
#include "demla/dem/stages.hpp"
#include "demla/dem/step.hpp"
#include "demla/experiments/sha256.hpp"

namespace demla::dem {

namespace fs = std::filesystem;

std::string weathering_key(const Scene& wscene, std::uint64_t prepared_step, const SuccessiveSpec& ws) {
  using nlohmann::json;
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
  const SuccessiveSpec def;
  if (ws.erosion_min_distance_over_H != def.erosion_min_distance_over_H)
    later["erosion_min_distance_over_H"] = ws.erosion_min_distance_over_H;
  // The event measures change no trajectory, but a resumed run must classify as it began.
  if (ws.crest_move_over_r_max != def.crest_move_over_r_max) later["crest_move_over_r_max"] = ws.crest_move_over_r_max;
  if (ws.min_failure_area_over_H2 != def.min_failure_area_over_H2)
    later["min_failure_area_over_H2"] = ws.min_failure_area_over_H2;
  if (ws.max_remnant_fraction != def.max_remnant_fraction) later["max_remnant_fraction"] = ws.max_remnant_fraction;
  return sha256_hex(scene_to_toml(a) + "\n" + std::to_string(prepared_step) + "\n" + settings.dump() +
                    (later.empty() ? "" : "\n" + later.dump()));
}

std::string fronts_key(const Scene& wscene, std::uint64_t prepared_step, const SuccessiveSpec& ws, const FrontsSpec& f) {
  using nlohmann::json;
  // The fronts' keys but the stop rules (max_years, max_events: a longer run continues a
  // shorter one).
  const json fronts = {f.c_ini_Pa, f.vx_m_per_yr, f.vy_m_per_yr, f.vD_per_yr, f.time_scale_C, f.update_every_steps,
                       f.series_every_years, f.wedge_min_area_over_H2};
  return sha256_hex(weathering_key(wscene, prepared_step, ws) + "\nfronts " + fronts.dump());
}

namespace {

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

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The stop after stop_after_trials trials, out of weather_successive.
struct TrialsDone {
  std::string message;
};

// Where the run stands between its phases.
struct Prepared {
  Scene scene;
  State state;
  std::vector<StageRecord> records;
  std::string run_file;
  bool complete = false;
  bool stopped = false;
  double earlier_wall_s = 0.0;  // of the earlier invocations
  int earlier_invocations = 0;
};

// The checkpoint a weathering's progress file names, as a resume continues from it (the
// uniform weathering's and the fronts' alike): its file, or the .tmp a killed invocation left,
// loaded at `step` and checked against the weathering scene (CliffRunRefused naming the file);
// the run file this invocation writes beside it (restart_run_path); and the progress file's
// wall time carried into `p` when later than the earlier record's (an invocation killed after
// its last record counts to its last checkpoint).
struct ResumedCheckpoint {
  State state;
  fs::path source, write_to;
};
ResumedCheckpoint resume_checkpoint(const Scene& wscene, const fs::path& wpath, const std::string& checkpoint_file,
                                    std::uint64_t step, double wall_time_total_s, int invocations, Prepared& p) {
  ResumedCheckpoint r;
  const fs::path cp = checkpoint_file;
  r.source = fs::exists(cp) ? cp : fs::path(cp.string() + ".tmp");
  Scene saved;
  try {
    r.state = load_checkpoint(r.source, saved, step);
    check_restart_compatible(wscene, r.state);
  } catch (const std::exception& e) {
    throw CliffRunRefused("--resume " + r.source.string() + ": " + e.what());
  }
  r.write_to = restart_run_path(wpath, r.source);
  if (wall_time_total_s > p.earlier_wall_s) {
    p.earlier_wall_s = wall_time_total_s;
    p.earlier_invocations = std::max(p.earlier_invocations, invocations);
  }
  return r;
}

// A weathering's progress file as a resume may continue it (the uniform weathering's and the
// fronts' alike): parsed by `parse`, or none with `why` said (it cannot be read, or it was made
// with another key: another cliff, preparation or `settings` setting).
template <class Progress, class Parse>
std::optional<Progress> resumable_progress(const fs::path& path, Parse parse, const std::string& key, const char* settings,
                                           std::string& why) {
  std::optional<Progress> pf;
  try {
    pf = parse(slurp(path), path.string());
  } catch (const std::exception& e) {
    why = "it cannot be read (" + std::string(e.what()) + ")";
    return std::nullopt;
  }
  if (pf->key != key) {
    why = "it was made with another cliff, preparation or " + std::string(settings) + " setting (key " + pf->key +
          ", this run " + key + ")";
    return std::nullopt;
  }
  return pf;
}

}  // namespace

CliffRun run_cliff(const CliffSpec& spec, const CliffRunOptions& o, const CliffRunHooks& h) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed_s = [&t0] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  // 1. The cliff and its scene; refusals before any file is made.
  Prepared p;
  try {
    p.scene = cliff_scene(spec);
  } catch (const std::invalid_argument& e) {
    throw CliffRunRefused(o.cliff_file + ": " + e.what());
  }
  const Scene& scene = p.scene;
  State& state = p.state;
  const fs::path& dir = o.dir;
  const std::string& name = spec.name;
  const fs::path wanted = dir / (name + ".h5");
  const IfExists if_exists = o.force ? IfExists::overwrite : IfExists::refuse;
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
      throw CliffRunRefused("--resume " + source->string() + ": " + e.what());
    }
    // The scene is the cliff's except the thread count (same results for any count).
    Scene a = saved, b = scene;
    a.threads = b.threads = 1;
    if (scene_to_toml(a) != scene_to_toml(b)) {
      throw CliffRunRefused("--resume: " + source->string() + " was made from another cliff (a different file, --lambda or "
                            "key); give the same ones, or --out DIR for a new run");
    }
    try {
      check_restart_compatible(scene, state);
    } catch (const std::exception& e) {
      throw CliffRunRefused("--resume " + source->string() + ": " + e.what());
    }
  } else {
    if (!o.force) {
      try {
        refuse_existing_run_file(wanted);
      } catch (const std::runtime_error& e) {
        throw CliffRunRefused(std::string(e.what()) + "; give --resume to continue it, --force to overwrite it, or --out DIR");
      }
    }
    try {
      state = make_state(scene);
    } catch (const std::invalid_argument& e) {
      throw CliffRunRefused(o.cliff_file + ": " + e.what());
    }
  }
  // An earlier invocation's record of this cliff counts its time (an unreadable one nothing:
  // the run itself is in the run files).
  if (source && fs::exists(dir / "cliff.json")) {
    try {
      const CliffRecord prev = read_cliff_record(dir / "cliff.json");
      if (prev.cliff == spec.name && prev.lambda == spec.lambda) {
        p.earlier_wall_s = prev.wall_time_s;
        p.earlier_invocations = prev.invocations;
      }
    } catch (const std::exception&) {
    }
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw CliffRunRefused("cannot create the output folder '" + dir.string() + "': " + ec.message());

  // 2. The preparation, through the driver, from the start or the resumed checkpoint.
  const std::size_t n = scene.stages.size();
  for (const StageRecord& r : prior) {
    if (r.stage < cursor.stage) p.records.push_back(r);
  }
  p.run_file = source ? source->string() : wanted.string();
  p.complete = cursor.stage >= n;
  if (!p.complete) {
    const fs::path h5_path = source ? restart_run_path(wanted, *source, if_exists) : wanted;
    if (h.on_preparation) h.on_preparation({spec, scene, state, h5_path, source});
    RunOutput out(h5_path, scene, if_exists);
    if (source) out.set_restart_source(*source, state.step);
    DriverOptions d;
    d.output = &out;
    d.from = cursor;
    d.prior = prior;
    d.every_steps = 100;
    d.stop_at_step = o.stop_at_step;
    d.hooks = h.preparation;
    const DriverResult dr = drive_run(scene, state, d);
    p.records = dr.records;
    const StageResult& last = dr.stages.back();
    const std::string in_file = out.path().string();
    if (dr.outcome == RunOutcome::failed) {
      const auto cp = out.last_checkpoint_step();
      return {RunOutcome::failed, "cliff run stopped at step " + std::to_string(state.step) + ": " + dr.run.message +
                                      (cp ? " (last good checkpoint: step " + std::to_string(*cp) + " in " + in_file + ")" : ""),
              std::nullopt};
    }
    if (last.status == StageStatus::max_steps_reached) {
      return {RunOutcome::failed, stage_label(scene, last.stage) + ": " + last.reason + "; the run so far is in " + in_file,
              std::nullopt};
    }
    if (dr.outcome == RunOutcome::interrupted) {
      return {RunOutcome::interrupted, "interrupted at step " + std::to_string(state.step) +
                                           "; resume with --resume (the run so far is in " + in_file + ")",
              std::nullopt};
    }
    p.stopped = last.status == StageStatus::stopped_by_observer;
    p.complete = !p.stopped;
    p.run_file = in_file;
  }

  // 3. Uniform weathering, failure after failure, from the prepared state (or the
  // checkpoint of a resumed weathering).
  std::optional<SuccessiveResult> weathered;
  SuccessiveSpec ws = spec.weathering;
  ws.failures = std::max<std::uint32_t>(1, o.failures);
  fs::path weathering_file = dir / (name + ".weathering.h5");  // where this invocation's snapshots went
  CliffWeatheringStart start;
  std::optional<FrontsResult> fronted;
  if (o.failures > 0 && p.complete && spec.policy == WeatheringPolicy::fronts) {
    const Scene wscene = weathering_scene(scene);
    const fs::path wpath = dir / (name + ".weathering.h5");
    const fs::path progress_path = dir / (name + ".fronts.json");
    const std::string fkey = fronts_key(wscene, state.step, ws, spec.fronts);
    start.policy = WeatheringPolicy::fronts;
    start.max_years = spec.fronts.max_years;
    start.fully_weathered_yr = cliff_fully_weathered_yr(spec);
    start.erosion = ws.erosion;
    start.progress_file = progress_path;
    // A resume continues from the progress file's last rest (its checkpoint in the run file
    // it names) when the key matches.
    std::optional<FrontsStart> fstart;
    State fstate;
    fs::path wfile = wpath;
    if (o.resume && fs::exists(progress_path)) {
      std::string why;
      const std::optional<FrontsProgress> pf =
          resumable_progress<FrontsProgress>(progress_path, parse_fronts_progress, fkey, "fronts", why);
      if (pf) {
        ResumedCheckpoint rc =
            resume_checkpoint(wscene, wpath, pf->checkpoint_file, pf->checkpoint_step, pf->wall_time_total_s, pf->invocations, p);
        fstate = std::move(rc.state);
        fstart = pf->at;
        wfile = rc.write_to;
        start.resumed_from = rc.source;
        start.resumed_step = fstate.step;
        start.failures_kept = static_cast<int>(pf->at.events.size());
      } else {
        start.not_resumed = why;
      }
    }
    start.file = wfile;
    if (h.on_weathering) h.on_weathering(start);
    RunOutput wout(wfile, wscene, IfExists::overwrite);
    weathering_file = wfile;
    FrontsHooks fh;
    fh.on_event = [&](const char* what, const FrontsEvent& e, const State& s) {
      wout.write_snapshot(s);
      wout.write_checkpoint(s);
      if (h.on_fronts_event) h.on_fronts_event(what, e, s);
    };
    fh.on_series = [&](const RetreatPoint& pt, const State& s) {
      if (h.on_fronts_series) h.on_fronts_series(pt, s);
    };
    // At each rest (its checkpoint written at the event's "rest" above): the progress file.
    fh.on_rest = [&](const FrontsStart& at, const State& s) {
      FrontsProgress pf;
      pf.key = fkey;
      pf.at = at;
      pf.checkpoint_step = s.step;
      pf.checkpoint_file = wfile.string();
      pf.wall_time_total_s = p.earlier_wall_s + elapsed_s();
      pf.invocations = p.earlier_invocations + 1;
      write_text_atomically(progress_path, fronts_progress_text(pf) + "\n");
    };
    fronted = weather_fronts(spec, scene, fstart ? fstate : state, fh, fstart ? &*fstart : nullptr);
    if (h.on_fronts_weathered) h.on_fronts_weathered(*fronted);
    RunResult rr;
    rr.status = RunStatus::reached_end_step;
    rr.message = fronted->stop_message;
    wout.finish(fronted->final_state, rr);
  }
  if (o.failures > 0 && p.complete && spec.policy == WeatheringPolicy::uniform) {
    const Scene wscene = weathering_scene(scene);
    const fs::path wpath = dir / (name + ".weathering.h5");
    const fs::path progress_path = dir / (name + ".weathering.json");
    const std::string wkey = weathering_key(wscene, state.step, ws);
    start.failures = o.failures;
    start.erosion = ws.erosion;
    start.progress_file = progress_path;
    std::optional<SuccessiveStart> wstart;
    State wstate;
    fs::path wfile = wpath;
    if (o.resume && fs::exists(progress_path)) {
      std::string why;
      const std::optional<WeatheringProgress> pf =
          resumable_progress<WeatheringProgress>(progress_path, parse_weathering_progress, wkey, "weathering", why);
      if (pf && pf->failures.size() >= o.failures) {
        why = "it holds " + std::to_string(pf->failures.size()) + " failure" + (pf->failures.size() == 1 ? "" : "s") +
              ", as many as asked for or more";
      }
      if (why.empty()) {
        ResumedCheckpoint rc =
            resume_checkpoint(wscene, wpath, pf->checkpoint_file, pf->checkpoint_step, pf->wall_time_total_s, pf->invocations, p);
        wstate = std::move(rc.state);
        SuccessiveStart st;
        st.done = pf->failures;
        st.c_stand_N_per_m = pf->c_stand_N_per_m;
        // Inside a bracket: the checkpoint is a standing lowering step's end.
        if (pf->lowering) st.lowering = BracketStart{pf->lowering->index, st.c_stand_N_per_m, pf->lowering->lowering_steps};
        wfile = rc.write_to;
        start.resumed_from = rc.source;
        start.resumed_step = wstate.step;
        start.lowering = pf->lowering;
        if (!st.done.empty()) start.last_at_rest = !st.done.back().rest_by.empty();
        start.failures_kept = st.lowering ? st.lowering->index - 1 : st.done.back().index;
        wstart = std::move(st);
      } else {
        start.not_resumed = why;
      }
    }
    start.file = wfile;
    if (h.on_weathering) h.on_weathering(start);
    RunOutput wout(wfile, wscene, IfExists::overwrite);
    weathering_file = wfile;
    std::vector<SuccessiveFailure> done = wstart ? wstart->done : std::vector<SuccessiveFailure>{};
    // The progress file: every failure done, the cohesion the checkpoint at `step` of wfile
    // stands at, and, inside a bracket, where its lowering stands (what a resume reads).
    const auto write_progress = [&](double c_stand_N_per_m, std::uint64_t step, const BracketStart* lowering) {
      WeatheringProgress pf;
      pf.key = wkey;
      pf.failures = done;
      pf.c_stand_N_per_m = c_stand_N_per_m;
      if (lowering) pf.lowering = WeatheringLowering{lowering->index, lowering->lowering_steps};
      pf.checkpoint_step = step;
      pf.checkpoint_file = wfile.string();
      pf.wall_time_total_s = p.earlier_wall_s + elapsed_s();
      pf.invocations = p.earlier_invocations + 1;
      write_text_atomically(progress_path, weathering_progress_text(pf) + "\n");
    };
    const auto on_event = [&](const char* what, const SuccessiveFailure& f, const State& s) {
      wout.write_snapshot(s);
      wout.write_checkpoint(s);
      if (std::string(what) == "rest") {
        if (!done.empty() && done.back().index == f.index) {
          done.back() = f;
        } else {
          done.push_back(f);
        }
        write_progress(f.c_fail_N_per_m, s.step, nullptr);
      }
      if (h.on_event) h.on_event(what, f, s);
    };
    std::uint32_t trials = 0;  // of this invocation
    const auto on_trial = [&](int index, double c_over_gammaH, bool stood, const State& s) {
      ++trials;
      // stop_after_trials: as a kill after that trial, but clean: the weathering file is
      // committed with its checkpoints, as the stop of a stage.
      // weathering_interrupted: the same stop, on request.
      const bool asked = o.stop_after_trials && trials >= *o.stop_after_trials;
      if (asked || (h.weathering_interrupted && h.weathering_interrupted())) {
        const std::string why = asked ? "stopped after " + std::to_string(trials) + " weathering trials (--stop-after-trials)"
                                      : "interrupted after " + std::to_string(trials) + " weathering trials";
        RunResult rr;
        rr.status = RunStatus::stopped_by_observer;
        rr.message = why;
        wout.finish(s, rr);
        throw TrialsDone{why + "; continue with --resume (the progress file is " + progress_path.string() + ")"};
      }
      if (h.on_trial) h.on_trial(index, c_over_gammaH, stood, s);
    };
    // Checkpoints inside a bracket: after a lowering step that stood, at most every
    // lowering_checkpoint_s seconds, with the progress file saying where the bracket stands.
    auto last_lowering_checkpoint = std::chrono::steady_clock::now();
    const auto on_lowering = [&](const BracketStart& at, const State& s) {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last_lowering_checkpoint).count() < o.lowering_checkpoint_s) return;
      last_lowering_checkpoint = now;
      wout.write_checkpoint(s);
      write_progress(at.c_stand_N_per_m, s.step, &at);
    };
    try {
      weathered = weather_successive(spec, scene, wstart ? wstate : state, ws, on_event, wstart ? &*wstart : nullptr,
                                     on_trial, on_lowering);
    } catch (const TrialsDone& stop) {
      return {RunOutcome::interrupted, stop.message, std::nullopt};
    }
    if (h.on_weathered) h.on_weathered(*weathered);
    RunResult rr;
    rr.status = RunStatus::reached_end_step;
    rr.message = weathered->stop_message;
    wout.finish(weathered->final_state, rr);
    if (weathered->failures.empty()) return {RunOutcome::failed, "weathering: " + weathered->stop_message, std::nullopt};
  }

  // 4. The record: DIR/cliff.json.
  CliffRecord rec = cliff_record(spec, scene, state, p.records, p.complete, p.run_file);
  if (weathered) {
    for (const SuccessiveFailure& f : weathered->failures) rec.failures.push_back(cliff_failure_entry(f, ws));
    CliffWeatheringEntry w;
    w.erosion = to_string(ws.erosion);
    w.failures_requested = ws.failures;
    w.stop = weathered->stop_message;
    w.dem_steps = weathered->dem_steps;
    w.wall_time_s = weathered->seconds;
    w.snapshots = weathering_file.string();
    w.resumed_after_failure = start.failures_kept;
    w.erosion_distance_over_r_max = ws.erosion_distance_over_r_max;
    w.erosion_min_distance_over_H = ws.erosion_min_distance_over_H;
    w.erosion_distance_m = erosion_distance_m(ws, derive(spec).r_max_m, spec.height_m);
    w.onset_ke_ratio = ws.weathering.onset_ke_ratio;
    w.onset_energy = ws.weathering.onset_bonded_only ? "bonded" : "all";
    w.step_fraction = ws.weathering.step_fraction;
    w.settle_crossings = ws.weathering.settle_crossings;
    w.tolerance_rel = ws.weathering.tolerance_rel;
    w.min_follow_crossings = ws.min_follow_crossings;
    w.max_follow_crossings = ws.max_follow_crossings;
    w.rest_ke_fraction = ws.rest_ke_fraction;
    w.rest_window_crossings = ws.rest_window_crossings;
    w.rest_move_over_r_max = ws.rest_move_over_r_max;
    w.rest_damping = ws.rest_damping;
    w.max_quiet_crossings = ws.max_quiet_crossings;
    w.crest_move_over_r_max = ws.crest_move_over_r_max;
    w.min_failure_area_over_H2 = ws.min_failure_area_over_H2;
    w.max_remnant_fraction = ws.max_remnant_fraction;
    if (ws.erosion == Erosion::none) w.debris_slope_deg = weathered->failures.back().debris_slope_deg;
    rec.weathering = std::move(w);
  }
  if (fronted) {
    rec.fronts = cliff_fronts_entry(*fronted, spec);
    rec.fronts->snapshots = weathering_file.string();
  }
  if (h.complete) h.complete(rec, weathered ? &*weathered : nullptr);
  const double wall = elapsed_s();
  rec.wall_time_s = p.earlier_wall_s + wall;
  rec.wall_time_this_invocation_s = wall;
  rec.invocations = p.earlier_invocations + 1;
  write_cliff_record(dir / "cliff.json", rec);
  CliffRun run{p.stopped ? RunOutcome::stopped : RunOutcome::finished, "", rec};
  if (p.stopped) run.message = "stopped at step " + std::to_string(state.step) + " (--stop-at-step); continue with --resume";
  return run;
}

}  // namespace demla::dem
