#pragma once
// Run output: one HDF5 file per run plus an XDMF file beside it that ParaView opens. The
// file's layout (root attributes, /scene, /series, /snapshots, /xdmf, /checkpoints, /failure,
// /stages; row-major arrays, units in the names and in a "units" attribute) is documented in
// docs/formats/run-files.md.
//
// Earlier runs are kept: a RunOutput refuses a path where a run file (<path>) or a killed
// run's partial file (<path>.tmp) exists, unless asked to overwrite (IfExists::overwrite). A
// restart writes a new file (restart_run_path), never its source. Atomicity: the file is
// written as <path>.tmp and renamed by finish(), the XDMF file (atomically) after that; a
// RunOutput destroyed without finish() deletes its .tmp: no half-written file is left.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "demla/dem/scene.hpp"
#include "demla/dem/stages.hpp"
#include "demla/dem/state.hpp"
#include "demla/dem/step.hpp"

namespace demla::dem {

// What to do when a run's file already exists.
enum class IfExists : std::uint8_t {
  refuse = 0,     // throw (refuse_existing_run_file), the default: earlier runs are kept
  overwrite = 1,  // replace it (asked for explicitly)
};

// Throws std::runtime_error naming the file if `h5_path` or `h5_path`.tmp exists.
void refuse_existing_run_file(const std::filesystem::path& h5_path);

// The file a restart from `source` writes when asked for `wanted`: `wanted` itself if no
// file is there (or if_exists == overwrite and it is not `source`), otherwise the first
// free <stem>.restart-K.h5 (K = 1, 2, ...) beside it, free meaning neither it nor its .tmp
// exists. Never `source`: a restart keeps the history it continues.
std::filesystem::path restart_run_path(const std::filesystem::path& wanted, const std::filesystem::path& source,
                                       IfExists if_exists = IfExists::refuse);

// The files a run wanted at `wanted` (<stem>.h5) may have become after kills and restarts:
// `wanted` and the <stem>.restart-K.h5 of restart_run_path, each also in its .tmp form (a
// killed run's file keeps the checkpoints it flushed), with their checkpoint steps
// (list_checkpoints), sorted by path. Files that cannot be read (killed before their first
// flush) or hold no checkpoint are left out; so is everything else in the folder.
struct RunFileCheckpoints {
  std::filesystem::path path;
  std::vector<std::uint64_t> steps;  // increasing, not empty
};
std::vector<RunFileCheckpoints> run_file_family(const std::filesystem::path& wanted);

// One stage of a staged run as its run file records it (/stages/<k>).
struct StageRecord {
  std::size_t stage = 0;
  std::string name;
  std::uint64_t start_step = 0;
  double start_time_s = 0.0;
  std::optional<std::uint64_t> end_step;  // none while it runs
  double end_time_s = 0.0;
  std::string status;  // to_string(StageStatus) once ended
  std::string reason;
  std::uint32_t discs_removed = 0;
  std::uint32_t bonds_formed = 0;
};

// The record of an ended stage (run_stages' result), ended at end_time_s.
StageRecord stage_record(const StageResult& r, double end_time_s);

// The stages recorded in a run file, by stage index (empty for an unstaged run).
std::vector<StageRecord> read_stage_records(const std::filesystem::path& h5_path);

// Where a staged run is at a checkpoint of step `step`, from its file's stage records: at a
// stage's start step or another's end step, before the (next) stage's actions (a checkpoint
// at a stage boundary always holds that state: each stage runs at least one step, the
// actions' state is never handed to the writer); strictly inside a stage, that stage with
// its start. A stage recorded as stopped_by_observer or trouble did not end: a checkpoint at
// its end step is inside it. After max_steps_reached the restart goes on with the next
// stage. Throws std::runtime_error when no record covers the step.
StageCursor stage_cursor_at(const std::vector<StageRecord>& records, std::uint64_t step);

// How a run ended, in words a person reads (the run file's `outcome`): finished (its stop
// condition or every stage reached), interrupted (Ctrl-C: the driver says so), stopped
// (before its end for another reason: a stage's max_steps, --stop-at-step; the message
// says which), failed (numerical trouble). `status` beside it keeps the engine's RunStatus.
enum class RunOutcome : std::uint8_t { finished, interrupted, stopped, failed };
const char* to_string(RunOutcome o);
// The outcome a RunResult implies when the driver says nothing more: trouble -> failed,
// stopped_by_observer -> stopped, else finished.
RunOutcome outcome_of(const RunResult& r);

class RunOutput {
 public:
  // Creates <h5_path>.tmp and writes the scene. Throws std::runtime_error (HDF5 errors name
  // the file and object; an existing run file unless if_exists == overwrite).
  RunOutput(const std::filesystem::path& h5_path, const Scene& scene, IfExists if_exists = IfExists::refuse);
  ~RunOutput();
  RunOutput(RunOutput&&) noexcept;
  RunOutput& operator=(RunOutput&&) noexcept;
  RunOutput(const RunOutput&) = delete;
  RunOutput& operator=(const RunOutput&) = delete;

  // A staged run enters stage k (at its start, or when resuming inside it): from now on the
  // series' monitors use the scene in force, scene_for_stage(scene, k) (its gravity,
  // friction, damping), and its rows carry k in /series/stage. Until the first call: stage 0.
  // Throws std::out_of_range for k >= the scene's stages.
  void enter_stage(std::size_t stage);

  // One row of monitors (computed from the state, with the scene in force).
  void write_series(const State& state);
  // A snapshot of the fields the scene asks for (positions always). Once per step: a second
  // call at the same step writes only if the state changed meanwhile (a protocol removed
  // discs or lowered cohesions without stepping), and then replaces the first.
  void write_snapshot(const State& state);
  // The whole state. Once per step, replaced in the same way. (A series row at the same step
  // with a changed state is appended: the series records the jump.)
  void write_checkpoint(const State& state);

  // Records a stage of a staged run in /stages/<k> (at its start: end_step absent; again at
  // its end, replacing the attributes).
  void write_stage(const StageRecord& record);

  // Records that this run continues `source` from its checkpoint at `step` (root attributes
  // restart_source and restart_step).
  void set_restart_source(const std::filesystem::path& source, std::uint64_t step);

  // Writes what is due at state.step: series / snapshot / checkpoint at multiples of the
  // scene's intervals, and a checkpoint of the first state it sees whatever the interval
  // (checkpoint_every_steps = 0 included): a file that observe() saw always holds a good
  // checkpoint, which a numerical-trouble stop can name.
  void observe(const State& state);
  // An Observer for run(): calls observe() at the right steps, then `also` (e.g. progress
  // display) every `also_every_steps` steps if given; `also` returning false stops the run.
  // The Observer points to this RunOutput: keep it alive (and unmoved) while run() uses it.
  Observer observer(std::function<bool(const State&)> also = {}, std::uint64_t also_every_steps = 0);

  // Ends the run: on a clean stop writes the final series row, snapshot and checkpoint (if
  // the scene asks for them and not already written for this step and state); on trouble
  // writes /failure instead and keeps the last good checkpoint. Records the outcome (default
  // outcome_of(result)) and the status, commits the .h5 and writes the .xmf. After finish()
  // the object only answers path queries.
  void finish(const State& final_state, const RunResult& result, std::optional<RunOutcome> outcome = std::nullopt);

  const std::filesystem::path& path() const;  // final .h5 path
  std::filesystem::path xdmf_path() const;    // the .xmf beside it
  std::uint64_t snapshots_written() const;
  std::uint64_t checkpoints_written() const;
  // Step of the latest checkpoint written (none before the first observe() or
  // write_checkpoint()).
  std::optional<std::uint64_t> last_checkpoint_step() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Steps of the checkpoints stored in a run (or checkpoint) file, increasing.
std::vector<std::uint64_t> list_checkpoints(const std::filesystem::path& h5_path);

// Restores the State of a checkpoint (the last one, or the one at `step`) and the Scene the
// run was made with (from the file's /scene/toml). Throws std::runtime_error naming the file
// and what is missing or inconsistent.
State load_checkpoint(const std::filesystem::path& h5_path, Scene& scene,
                      std::optional<std::uint64_t> step = std::nullopt);

// Checks that a state can continue under `scene` (same walls, bonds and rotation arrays
// present as the scene needs). Throws std::invalid_argument saying what differs.
void check_restart_compatible(const Scene& scene, const State& state);

// A standalone checkpoint file (scene + one checkpoint), written atomically.
void write_checkpoint_file(const std::filesystem::path& h5_path, const Scene& scene, const State& state);

// Writes the XDMF (.xmf) description of the snapshots of a run file: a temporal collection
// "particles" of Polyvertex grids (the discs; radius, velocity, ... as point-cell
// attributes); when the snapshots hold contacts, a temporal collection "contacts" of 2-node
// Polyline grids (the contact network); when they hold walls, a temporal collection "walls"
// of 2-node Polyline grids over wall_position_m (one segment per wall, as the snapshot found
// it; cell data wall_index, wall_motion, wall_velocity_m_per_s, wall_stress_Pa; the wall
// names as <Information Name="wall_K" Value="NAME"/>). Data stay in the HDF5 file,
// referenced by its file name (the .xmf must sit beside it). Written atomically.
void write_xdmf(const std::filesystem::path& h5_path, const std::filesystem::path& xmf_path);

}  // namespace demla::dem
