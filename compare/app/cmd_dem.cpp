// `demla dem run SCENE.toml [--out DIR] [--steps N] [--threads T] [--restart RUN.h5] [--force]`:
// runs a DEM scene file and writes its run file (HDF5) and the XDMF file beside it.
//
// A run first prints one banner line on stdout (describe_setup: discs, contacts, bonds
// formed, dt and its source, components on, the file it writes) and its warnings on stderr.
//
// Output: DIR/<name>.h5 and DIR/<name>.xmf, <name> = the scene's output.path (without
// extension) or the scene file's stem; DIR defaults to out/<scene file stem>. An existing
// DIR/<name>.h5 (or .h5.tmp) is refused unless --force. A restart writes DIR/<name>.h5 if it
// is free, else DIR/<name>.restart-K.h5 (K = 1, 2, ...), and never its source. The run goes
// through the staged-run driver (demla/experiments/driver.hpp); its progress goes to stderr
// (compare/run_progress.hpp): a line updated in place on a terminal, a status line every 10 s
// otherwise, each with the time left. Ctrl-C stops it cleanly (exit 130, the file written).
// A scene with [[stages]] runs them in order (stages.hpp): a line on stderr at each stage's
// start and end, progress within a stage, and /stages/<k> in the run file (output.hpp); a
// stage that reaches its max_steps without its monitor or equilibrium ends the run with
// exit 1 (like numerical trouble: the file holds everything up to there). --steps is refused
// for a staged scene; --restart resumes at the stage the checkpoint lies in (from the stage
// records of the file it continues), bit-identically.
// Errors are one line and a non-zero exit; nothing half-written is left (the .h5 is written
// as .h5.tmp and renamed at the end; a run stopped by numerical trouble still gets its file,
// with status, the last good checkpoint and the failing state, and exits 1).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "demla/compare/run_progress.hpp"
#include "demla/dem/monitors.hpp"
#include "demla/dem/output.hpp"
#include "demla/dem/run_file.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/dem/stages.hpp"
#include "demla/dem/step.hpp"
#include "demla/experiments/driver.hpp"
#include "demla/experiments/expansion.hpp"

namespace demla::app {

namespace {

namespace fs = std::filesystem;
using namespace demla::dem;

struct DemRunOptions {
  std::string scene;
  std::string out;
  std::optional<std::uint64_t> steps;
  std::optional<int> threads;
  std::string restart;
  bool force = false;
};

void run_dem(const DemRunOptions& o) {
  // 1. Everything that can be refused is checked before any file is created.
  Scene scene;
  try {
    std::vector<std::string> notes;
    scene = load_scene(o.scene, &notes);
    for (const std::string& n : notes) std::fprintf(stderr, "note: %s\n", n.c_str());
  } catch (const SceneFileError& e) {
    throw InputError(e.what());
  }
  if (o.threads) scene.threads = *o.threads;

  State state;
  if (!o.restart.empty()) {
    Scene saved;
    try {
      state = load_checkpoint(o.restart, saved);
      check_restart_compatible(scene, state);
    } catch (const std::exception& e) {
      throw InputError("--restart " + o.restart + ": " + e.what());
    }
    if (scene_to_toml(saved) != scene_to_toml(scene)) {
      std::fprintf(stderr, "demla dem: note: the scene differs from the one stored in %s; continuing with %s\n",
                   o.restart.c_str(), o.scene.c_str());
    }
  } else {
    try {
      state = make_initial_state(scene);  // the expansion, when the scene asks for it
    } catch (const std::invalid_argument& e) {
      throw InputError(scene_field_error(o.scene, e.what()).what());  // file:line:column of the key (a dt_s)
    }
  }

  const bool staged = !scene.stages.empty();
  StageCursor cursor;
  std::vector<StageRecord> prior;  // the stages the restart's source recorded
  if (staged && o.steps) throw InputError(o.scene + ": --steps does not apply to a scene with [[stages]] (each stage has its until)");
  if (staged && !o.restart.empty()) {
    try {
      prior = read_stage_records(o.restart);
      cursor = stage_cursor_at(prior, state.step);
    } catch (const std::exception& e) {
      throw InputError("--restart " + o.restart + ": " + e.what());
    }
  }

  StopCondition stop = scene.stop;
  if (o.steps) {
    stop.end_step = state.step + *o.steps;
    stop.end_time_s.reset();
  }
  if (!staged && !stop.end_step && !stop.end_time_s && !stop.monitor) {
    throw InputError(o.scene + ": the scene has no [stop] end_time_s, end_step or monitor; give --steps N");
  }
  // A restart of a run that reached its end has nothing to continue: refused before any file.
  if (!o.restart.empty() && !o.steps) {
    const std::string why = restart_nothing_left(scene, stop, state, cursor, o.restart);
    if (!why.empty()) throw InputError("--restart " + o.restart + ": nothing to continue: " + why);
  }

  const fs::path scene_path(o.scene);
  std::string name = scene.output.path.empty() ? scene_path.stem().string() : fs::path(scene.output.path).stem().string();
  const fs::path dir = o.out.empty() ? fs::path("out") / scene_path.stem() : fs::path(o.out);
  // Earlier runs are kept: a run refuses an existing DIR/<name>.h5 (or a killed run's
  // .h5.tmp) unless --force; a restart writes a new file, DIR/<name>.restart-K.h5 when
  // DIR/<name>.h5 is taken, and never writes over its source, --force or not.
  const fs::path wanted = dir / (name + ".h5");
  const IfExists if_exists = o.force ? IfExists::overwrite : IfExists::refuse;
  fs::path h5_path = wanted;
  if (!o.restart.empty()) {
    h5_path = restart_run_path(wanted, o.restart, if_exists);
  } else if (!o.force) {
    try {
      refuse_existing_run_file(wanted);
    } catch (const std::runtime_error& e) {
      throw InputError(std::string(e.what()) + "; give --force to overwrite it, or --out DIR for another folder");
    }
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError("cannot create the output folder '" + dir.string() + "': " + ec.message());

  // 2. The banner: one line saying what the run does (stdout), then warnings (stderr).
  const SetupSummary setup = describe_setup(scene, state);
  std::string origin;
  if (!o.restart.empty()) origin = " | restart at step " + std::to_string(state.step) + " of " + o.restart;
  std::printf("%s: %s%s | writing %s\n", o.scene.c_str(), setup.line.c_str(), origin.c_str(), h5_path.string().c_str());
  std::fflush(stdout);
  for (const std::string& w : setup.warnings) std::fprintf(stderr, "demla dem: warning: %s\n", w.c_str());

  // 3. The run, through the driver (a staged scene from the restart's stage: the stages done
  // before keep their records in the new file, so that it can be restarted in turn). The
  // output object deletes its .tmp if anything below throws; Ctrl-C stops at the next state
  // handed over and the file is written.
  RunOutput out(h5_path, scene, if_exists);
  if (!o.restart.empty()) out.set_restart_source(o.restart, state.step);
  DriverOptions d;
  d.output = &out;
  d.from = cursor;
  d.prior = prior;
  d.stop = stop;
  compare::StatusLines lines("demla dem", global_options().quiet);
  compare::print_stages(lines, [&scene](std::size_t k) { return stage_label(scene, k); }, d.hooks);
  d.hooks.interrupted = [] { return SigintFlag::raised(); };
  DriverResult run;
  {
    const SigintFlag sigint;
    run = drive_run(scene, state, d);
  }
  const RunResult& result = run.run;
  std::printf("%s: %s at step %llu (t = %.6g s): %s\n", o.scene.c_str(), to_string(result.status),
              static_cast<unsigned long long>(state.step), state.time_s, result.message.c_str());
  std::printf("wrote %s (%llu snapshots, %llu checkpoints) and %s\n", out.path().string().c_str(),
              static_cast<unsigned long long>(out.snapshots_written()),
              static_cast<unsigned long long>(out.checkpoints_written()), out.xdmf_path().string().c_str());
  if (is_trouble(result.status)) {
    // Name the checkpoint the file holds (RunOutput always keeps one: the start state at
    // least), not the last step that passed the guards, which need not be checkpointed.
    const auto cp = out.last_checkpoint_step();
    throw CommandError("run stopped at step " + std::to_string(state.step) + ": " + result.message +
                       (cp ? " (last good checkpoint: step " + std::to_string(*cp) + " in " + out.path().string() + ")"
                           : " (no checkpoint was written; the run so far is in " + out.path().string() + ")"));
  }
  if (!run.stages.empty() && run.stages.back().status == StageStatus::max_steps_reached) {
    const StageResult& last = run.stages.back();
    throw CommandError("stage " + std::to_string(last.stage) + " '" + last.name + "': " + last.reason +
                       "; the run so far is in " + out.path().string());
  }
  if (run.outcome == RunOutcome::interrupted) {
    throw Interrupted("interrupted at step " + std::to_string(state.step) + "; the run so far is in " +
                       out.path().string());
  }
}

}  // namespace

void add_dem_command(CLI::App& app) {
  CLI::App* dem = app.add_subcommand("dem", "Bonded DEM: run a scene file, summarise or export a run file");
  dem->require_subcommand(1);
  CLI::App* run_cmd = dem->add_subcommand("run", "Run a DEM scene file (TOML); writes DIR/<name>.h5 and .xmf");
  auto o = std::make_shared<DemRunOptions>();
  run_cmd->add_option("SCENE", o->scene, "scene file (TOML, see data/scenes/README.md)")->required()->check(CLI::ExistingFile);
  run_cmd->add_option("--out", o->out, "output folder (default out/<scene file stem>)")->type_name("DIR");
  run_cmd->add_option("--steps", o->steps, "run N steps from the start (or restart) step, overriding [stop] end_step/end_time")
      ->check(integer_in(1, std::int64_t{1} << 62));
  run_cmd->add_option("--threads", o->threads, "Threads of the step loop (overrides the scene's threads; same results for any count)")->check(integer_in(1, 1024));
  run_cmd->add_option("--restart", o->restart,
                      "continue from the last checkpoint in this run or checkpoint file (kept: the restart writes "
                      "DIR/<name>.h5 if free, else DIR/<name>.restart-K.h5)")
      ->check(CLI::ExistingFile);
  run_cmd->add_flag("--force", o->force,
                    "overwrite an earlier run's DIR/<name>.h5 (never the file a restart continues)");
  run_cmd->callback([o] { run_dem(*o); });
  add_dem_info_commands(*dem);
}

}  // namespace demla::app
