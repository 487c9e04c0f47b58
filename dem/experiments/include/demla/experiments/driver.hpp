#pragma once
// The driver of a DEM run: a scene run to its end, its stages in order (run_stages) or, for a
// scene without stages, one run() to its stop condition; the run file written through a
// RunOutput (series, snapshots and checkpoints, a /stages/<k> record at each stage's start and
// end, the monitors computed with the scene of the stage in force, the outcome); progress
// reports with the time left; a clean stop on request (Ctrl-C, a step). The library prints
// nothing: the caller's hooks do. The state evolves bit for bit as under run_stages() / run()
// alone (the hooks only read it).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "demla/dem/output.hpp"
#include "demla/dem/scene.hpp"
#include "demla/dem/stages.hpp"
#include "demla/dem/state.hpp"
#include "demla/dem/step.hpp"

namespace demla::dem {

// ---- The time left ---------------------------------------------------------------------------
// elapsed_s x (total - done) / done (a task with a known total at the rate so far); 0 once
// done >= total; nothing when done <= 0 or an input is not finite.
std::optional<double> eta_from_fraction(double done, double total, double elapsed_s);
// A quantity decaying towards `target`, taken as value0 exp(-k t) through (0, value0) and
// (elapsed_s, value): ln(value / target) / k; 0 once value <= target; nothing when value has not
// fallen (value >= value0), elapsed_s <= 0 or an input is not positive and finite.
std::optional<double> eta_to_threshold(double value0, double value, double target, double elapsed_s);

// "stage 2/25 'expand 2/20'" ("stage 2/25" for a stage without a name): stage k of the scene
// in progress lines and in the run file's message.
std::string stage_label(const Scene& scene, std::size_t k);

// One progress report of a running stage (or of a run without stages), counted from the
// state the driver started this stage with (its start, or the resume point inside it).
struct RunProgress {
  std::size_t stage = 0;         // the stage running
  std::size_t stages = 0;        // of the scene; 0: a run without stages
  std::string label;             // stage_label(); empty without stages
  double kinetic_energy_J = 0.0;  // monitors.hpp, with the scene of the stage in force
  double unbalanced_force_ratio = 0.0;
  std::uint32_t contacts_active = 0;
  double wall_s = 0.0;           // since the stage (or run) began in this call
  double steps_per_s = 0.0;      // over wall_s
  // Of a stage ending after a number of steps or a time (a run with end_step / end_time_s):
  // the part done, in [0, 1]; -1 otherwise.
  double fraction = -1.0;
  std::optional<double> eta_s;              // the time left, when it can be told
  std::optional<double> unbalanced_target;  // the stage waits for the unbalanced-force ratio below this
  std::optional<double> eta_at_most_s;      // ... or its step cap, reached in at most this
  bool final = false;                       // the stage's (run's) last report, at its end
};

// What the caller sees of the run, and how it stops it. Every member may be empty.
struct DriverHooks {
  // Each state handed over (every DriverOptions::every_steps steps); false stops the run
  // (outcome stopped).
  std::function<bool(const State&, const StageCursor&)> on_state;
  // After a stage's actions (its start, or the resume point inside it; c.start_step tells
  // which), and at its end.
  std::function<void(const State&, const StageCursor&, const Stage&)> on_stage_start;
  std::function<void(const State&, const StageResult&)> on_stage_end;
  // At most every progress_every_s seconds of wall time within a stage (or run), and once
  // at its end (RunProgress::final).
  std::function<void(const State&, const RunProgress&)> on_progress;
  double progress_every_s = 10.0;
  // Asked with every state handed over: true stops the run cleanly (outcome interrupted),
  // e.g. a flag a SIGINT handler raised.
  std::function<bool()> interrupted;
};

struct DriverOptions {
  // The run file, created by the caller (path, restart source); the driver writes the stage
  // records given in `prior` that lie before `from`, enters the stage of `from`, observes the
  // start state and calls finish() at the end. nullptr: no file.
  RunOutput* output = nullptr;
  StageCursor from;                 // where a staged run starts (a restart: stage_cursor_at)
  std::vector<StageRecord> prior;   // the stage records of the run continued
  std::optional<StopCondition> stop;  // a run without stages: instead of the scene's [stop]
  std::uint64_t every_steps = 100;  // the hooks (and stop_at_step) see every this many steps
  std::optional<std::uint64_t> stop_at_step;  // stop cleanly at the first state handed over at or after it
  DriverHooks hooks;
};

struct DriverResult {
  // What the run file records: the last stage's run status (stopped_by_observer when the
  // stage was stopped) and message "<stage_label>: <StageStatus>: <reason>", the steps of
  // every stage of this call summed; a run without stages: run()'s result.
  RunResult run;
  // finished (every stage ended as it should, or the stop condition), interrupted
  // (hooks.interrupted), stopped (stop_at_step, on_state, a stage at its max_steps), failed
  // (numerical trouble).
  RunOutcome outcome = RunOutcome::finished;
  std::vector<StageResult> stages;   // of this call, in order
  std::vector<StageRecord> records;  // the prior records before `from`, then each stage run here at its end (or stop)
};

// ---- A restart ------------------------------------------------------------------------------
// Why a run continued from `source` (a run file, or a checkpoint file) at `state` has nothing
// left to run, as one sentence ending with what to do; empty when it has. A staged scene: every
// stage ended (`cursor`, stage_cursor_at of the source's stage records, past the last). A scene
// without stages, run to `stop`: its end_step reached, its end_time_s reached (within 1e-6 of
// a time step), or its stop monitor crossed at the state's step (the source's status
// "monitor_crossed" at its final_step; a checkpoint file alone has no status).
std::string restart_nothing_left(const Scene& scene, const StopCondition& stop, const State& state,
                                 const StageCursor& cursor, const std::filesystem::path& source);

// Throws what run_stages() / run() throw (a scene without a stop condition, a bad cursor) and
// the RunOutput's errors; the caller's RunOutput then deletes its .tmp.
DriverResult drive_run(const Scene& scene, State& state, const DriverOptions& options);

}  // namespace demla::dem
