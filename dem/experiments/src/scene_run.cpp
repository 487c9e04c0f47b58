// run_scene_file: the checks, in the order a user meets them, then the driver's run.
#include "demla/experiments/scene_run.hpp"

#include <system_error>

#include "demla/dem/monitors.hpp"
#include "demla/dem/output.hpp"
#include "demla/dem/run_file.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/dem/stages.hpp"
#include "demla/experiments/expansion.hpp"

namespace demla::dem {

namespace fs = std::filesystem;

SceneRun run_scene_file(const SceneRunRequest& o, const DriverHooks& hooks,
                        const std::function<void(const SceneRunStart&)>& on_start) {
  const std::string scene_name = o.scene.string();
  // 1. Everything that can be refused is checked before any file is created.
  Scene scene;
  std::vector<std::string> notes;
  try {
    scene = load_scene(o.scene, &notes);
  } catch (const SceneFileError& e) {
    throw SceneRunRefused(e.what());
  }
  if (o.threads) scene.threads = *o.threads;

  State state;
  bool differs = false;
  const std::string restart = o.restart.string();
  if (!o.restart.empty()) {
    Scene saved;
    try {
      state = load_checkpoint(o.restart, saved);
      check_restart_compatible(scene, state);
    } catch (const std::exception& e) {
      throw SceneRunRefused("--restart " + restart + ": " + e.what());
    }
    differs = scene_to_toml(saved) != scene_to_toml(scene);
  } else {
    try {
      state = make_initial_state(scene);  // the expansion, when the scene asks for it
    } catch (const std::invalid_argument& e) {
      throw SceneRunRefused(scene_field_error(o.scene, e.what()).what());  // file:line:column of the key (a dt_s)
    }
  }

  const bool staged = !scene.stages.empty();
  StageCursor cursor;
  std::vector<StageRecord> prior;  // the stages the restart's source recorded
  if (staged && o.steps) {
    throw SceneRunRefused(scene_name + ": --steps does not apply to a scene with [[stages]] (each stage has its until)");
  }
  if (staged && !o.restart.empty()) {
    try {
      prior = read_stage_records(o.restart);
      cursor = stage_cursor_at(prior, state.step);
    } catch (const std::exception& e) {
      throw SceneRunRefused("--restart " + restart + ": " + e.what());
    }
  }

  StopCondition stop = scene.stop;
  if (o.steps) {
    stop.end_step = state.step + *o.steps;
    stop.end_time_s.reset();
  }
  if (!staged && !stop.end_step && !stop.end_time_s && !stop.monitor) {
    throw SceneRunRefused(scene_name + ": the scene has no [stop] end_time_s, end_step or monitor; give --steps N");
  }
  // A restart of a run that reached its end has nothing to continue: refused before any file.
  if (!o.restart.empty() && !o.steps) {
    const std::string why = restart_nothing_left(scene, stop, state, cursor, o.restart);
    if (!why.empty()) throw SceneRunRefused("--restart " + restart + ": nothing to continue: " + why);
  }

  const std::string name =
      scene.output.path.empty() ? o.scene.stem().string() : fs::path(scene.output.path).stem().string();
  const fs::path dir = o.out.empty() ? fs::path("out") / o.scene.stem() : o.out;
  // Earlier runs are kept: a run refuses an existing DIR/<name>.h5 (or a killed run's .h5.tmp)
  // unless force; a restart writes a new file, DIR/<name>.restart-K.h5 when DIR/<name>.h5 is
  // taken, and never writes over its source, force or not.
  const fs::path wanted = dir / (name + ".h5");
  const IfExists if_exists = o.force ? IfExists::overwrite : IfExists::refuse;
  fs::path h5_path = wanted;
  if (!o.restart.empty()) {
    h5_path = restart_run_path(wanted, o.restart, if_exists);
  } else if (!o.force) {
    try {
      refuse_existing_run_file(wanted);
    } catch (const std::runtime_error& e) {
      throw SceneRunRefused(std::string(e.what()) + "; give --force to overwrite it, or --out DIR for another folder");
    }
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw SceneRunRefused("cannot create the output folder '" + dir.string() + "': " + ec.message());

  // 2. What it does, for the caller's banner.
  const SetupSummary setup = describe_setup(scene, state);
  if (on_start) on_start(SceneRunStart{scene, state, h5_path, setup.line, setup.warnings, notes, differs});

  // 3. The run, through the driver (a staged scene from the restart's stage: the stages done
  // before keep their records in the new file, so that it can be restarted in turn). The
  // output object deletes its .tmp if anything below throws.
  RunOutput out(h5_path, scene, if_exists);
  if (!o.restart.empty()) out.set_restart_source(o.restart, state.step);
  DriverOptions d;
  d.output = &out;
  d.from = cursor;
  d.prior = prior;
  d.stop = stop;
  d.hooks = hooks;
  SceneRun r;
  r.run = drive_run(scene, state, d);
  r.run_file = out.path();
  r.xdmf_file = out.xdmf_path();
  r.snapshots = out.snapshots_written();
  r.checkpoints = out.checkpoints_written();
  r.last_checkpoint_step = out.last_checkpoint_step();
  r.step = state.step;
  r.time_s = state.time_s;
  return r;
}

}  // namespace demla::dem
