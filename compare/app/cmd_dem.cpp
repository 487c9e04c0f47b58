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
#include "demla/experiments/scene_run.hpp"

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
  SceneRunRequest rq;
  rq.scene = o.scene;
  rq.out = o.out;
  rq.steps = o.steps;
  rq.threads = o.threads;
  rq.restart = o.restart;
  rq.force = o.force;
  // The banner: one line saying what the run does (stdout), then notes and warnings (stderr).
  auto banner = [&](const SceneRunStart& st) {
    for (const std::string& n : st.notes) std::fprintf(stderr, "note: %s\n", n.c_str());
    if (st.scene_differs_from_restart) {
      std::fprintf(stderr, "demla dem: note: the scene differs from the one stored in %s; continuing with %s\n",
                   o.restart.c_str(), o.scene.c_str());
    }
    std::string origin;
    if (!o.restart.empty()) origin = " | restart at step " + std::to_string(st.state.step) + " of " + o.restart;
    std::printf("%s: %s%s | writing %s\n", o.scene.c_str(), st.setup_line.c_str(), origin.c_str(),
                st.run_file.string().c_str());
    std::fflush(stdout);
    for (const std::string& w : st.warnings) std::fprintf(stderr, "demla dem: warning: %s\n", w.c_str());
  };
  // Progress and stage lines on stderr; Ctrl-C stops at the next state handed over and the
  // file is written.
  DriverHooks hooks;
  compare::StatusLines lines("demla dem", global_options().quiet);
  const Scene* labels = nullptr;  // the scene being run (alive during the run), for its stage labels
  auto on_start = [&](const SceneRunStart& st) {
    labels = &st.scene;
    banner(st);
  };
  compare::print_stages(lines, [&labels](std::size_t k) { return stage_label(*labels, k); }, hooks);
  hooks.interrupted = [] { return SigintFlag::raised(); };
  SceneRun r;
  try {
    const SigintFlag sigint;
    r = run_scene_file(rq, hooks, on_start);
  } catch (const SceneRunRefused& e) {
    throw InputError(e.what());
  }
  const RunResult& result = r.run.run;
  std::printf("%s: %s at step %llu (t = %.6g s): %s\n", o.scene.c_str(), to_string(result.status),
              static_cast<unsigned long long>(r.step), r.time_s, result.message.c_str());
  std::printf("wrote %s (%llu snapshots, %llu checkpoints) and %s\n", r.run_file.string().c_str(),
              static_cast<unsigned long long>(r.snapshots), static_cast<unsigned long long>(r.checkpoints),
              r.xdmf_file.string().c_str());
  if (is_trouble(result.status)) {
    // Name the checkpoint the file holds (the run file always keeps one: the start state at
    // least), not the last step that passed the guards, which need not be checkpointed.
    const auto& cp = r.last_checkpoint_step;
    throw CommandError("run stopped at step " + std::to_string(r.step) + ": " + result.message +
                       (cp ? " (last good checkpoint: step " + std::to_string(*cp) + " in " + r.run_file.string() + ")"
                           : " (no checkpoint was written; the run so far is in " + r.run_file.string() + ")"));
  }
  if (!r.run.stages.empty() && r.run.stages.back().status == StageStatus::max_steps_reached) {
    const StageResult& last = r.run.stages.back();
    throw CommandError("stage " + std::to_string(last.stage) + " '" + last.name + "': " + last.reason +
                       "; the run so far is in " + r.run_file.string());
  }
  if (r.run.outcome == RunOutcome::interrupted) {
    throw Interrupted("interrupted at step " + std::to_string(r.step) + "; the run so far is in " + r.run_file.string());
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
