#pragma once
// A `demla cliff` run in a folder DIR, resumable: the cliff of a CliffSpec prepared by its
// stages through the driver (driver.hpp), then weathered failure after failure
// (weather_successive), its record written (cliff_record.hpp). Files, <name> the spec's name
// (docs/formats/run-files.md, "The cliff"): <name>.h5 (+ .xmf), the preparation's run file;
// <name>.weathering.h5 (+ .xmf), a snapshot and a checkpoint at each onset and rest and, inside
// a bracket, after a lowering step that stood (at most every lowering_checkpoint_s);
// <name>.weathering.json, the progress file (WeatheringProgress), rewritten at each of those
// checkpoints; a resumed run writes the next free <stem>.restart-K.h5 (restart_run_path);
// cliff.json, the record, at the end of an invocation that prepared the cliff (and weathered
// it) or stopped at stop_at_step.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>

#include "demla/dem/output.hpp"
#include "demla/experiments/cliff.hpp"
#include "demla/experiments/cliff_fronts.hpp"
#include "demla/experiments/cliff_record.hpp"
#include "demla/experiments/driver.hpp"

namespace demla::dem {

// Input a run cannot use (a file to resume made from another cliff, an earlier run's file in
// the way, a folder that cannot be made, a spec the scene cannot be built from): one line
// naming it (options named as `demla cliff` names them); the command line's exit 2.
struct CliffRunRefused : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct CliffRunOptions {
  std::filesystem::path dir;
  std::string cliff_file;            // named in messages
  bool resume = false;
  bool force = false;                // overwrite an earlier run's file (not with resume)
  std::uint32_t failures = 5;        // weathered to this many; 0: the preparation only
  std::optional<std::uint64_t> stop_at_step;  // the preparation stops cleanly at the first state at or after it
  double lowering_checkpoint_s = 600.0;
  std::optional<std::uint32_t> stop_after_trials;  // the weathering stops after this many trials, as a kill would
};

struct CliffPreparationStart {
  const CliffSpec& spec;
  const Scene& scene;                          // cliff_scene(spec), alive during the run
  const State& state;                          // the state it starts (or resumes) from
  std::filesystem::path run_file;              // the file it writes
  std::optional<std::filesystem::path> resumed_from;
};
struct CliffWeatheringStart {
  std::uint32_t failures = 0;         // asked for (uniform)
  WeatheringPolicy policy = WeatheringPolicy::uniform;
  double max_years = 0.0;             // fronts: the years limit
  // fronts: when the whole cliff is fully weathered (fronts_fully_weathered_yr; infinity with
  // no front moving): the run ends there when no event is pending, so its end is the earlier.
  double fully_weathered_yr = 0.0;
  Erosion erosion = Erosion::strong;
  std::filesystem::path progress_file, file;  // the file this invocation writes its snapshots to
  // A resumed weathering: the failures it keeps, the file and step it continues from, and,
  // inside a bracket, where its lowering stands (index, lowering steps).
  int failures_kept = 0;
  std::optional<std::filesystem::path> resumed_from;
  std::uint64_t resumed_step = 0;
  bool last_at_rest = true;           // the last failure kept was followed to rest
  std::optional<WeatheringLowering> lowering;
  std::string not_resumed;            // why a progress file found was not resumed
};

// What the caller sees of the run (every member may be empty).
struct CliffRunHooks {
  std::function<void(const CliffPreparationStart&)> on_preparation;  // not called when it was done
  DriverHooks preparation;            // its progress, stage starts and ends, Ctrl-C
  std::function<void(const CliffWeatheringStart&)> on_weathering;
  SuccessiveEvent on_event;           // each onset and rest, after its checkpoint and progress file
  SuccessiveTrial on_trial;           // each trial of a bracket
  // Asked after each trial of a bracket: true stops the weathering cleanly, as
  // stop_after_trials does (outcome interrupted; the weathering file committed, --resume
  // continues), e.g. a flag a SIGINT handler raised.
  std::function<bool()> weathering_interrupted;
  std::function<void(const SuccessiveResult&)> on_weathered;
  // The weathering fronts (weathering.policy = "fronts", weather_fronts): each onset and rest
  // (after its snapshot and checkpoint), each point of the retreat series, the result.
  std::function<void(const char* what, const FrontsEvent& e, const State& s)> on_fronts_event;
  std::function<void(const RetreatPoint& p, const State& s)> on_fronts_series;
  std::function<void(const FrontsResult&)> on_fronts_weathered;
  // Before cliff.json is written (the weathering's result, nullptr without weathering): what
  // the caller adds, e.g. the limit-analysis sequence and the figures.
  std::function<void(CliffRecord&, const SuccessiveResult*)> complete;
};

struct CliffRun {
  // finished: prepared (and weathered); stopped: at stop_at_step; interrupted: by
  // hooks.preparation.interrupted or after stop_after_trials (what was done is kept, for a
  // resume); failed: numerical trouble, a stage at its max_steps, or a weathering without a
  // failure. The record is written when finished or stopped.
  RunOutcome outcome = RunOutcome::finished;
  std::string message;                // one line, unless finished
  std::optional<CliffRecord> record;
};

// With weathering.policy = "fronts" the weathering is weather_fronts (cliff_fronts.hpp) to its
// own stop rules (any failures > 0; 0: the preparation only), its snapshot and checkpoint at
// each onset and rest in <name>.weathering.h5, its entry the record's "fronts" (no failures),
// its progress file <name>.fronts.json (FrontsProgress) rewritten at each event's rest; a
// resumed run continues from the last rest when the progress file's key (fronts_key) is this
// run's, bit for bit (a run with a larger max_years or max_events continues a shorter one);
// else the fronts start from the prepared state again and CliffWeatheringStart::not_resumed
// says why. The weathering between the last rest and an interruption is done again.
// RESUME (resume = true): the preparation continues the newest file of the run (run_file_family:
// the one with the latest checkpoint) from its last checkpoint, bit for bit as the
// uninterrupted run; the cliff must be the one the file was made with (threads aside). The
// weathering continues from the progress file when its key (weathering_key) is this run's and
// it holds fewer failures than asked for: from its checkpoint (a rest, or a standing lowering
// step inside a bracket), bit for bit; otherwise it starts from the prepared state and
// CliffWeatheringStart::not_resumed says why. The wall time adds up over the invocations
// (the earlier cliff.json of this cliff and lambda, or the progress file's when later).
// Throws CliffRunRefused (above); std::runtime_error on a file that cannot be written or
// numerical trouble in the weathering.
CliffRun run_cliff(const CliffSpec& spec, const CliffRunOptions& options, const CliffRunHooks& hooks = {});

// What a weathering's progress file must match to be resumed: the weathering scene (threads
// aside), the step of the prepared state it started from and every weathering setting but
// the failure count (a SHA-256).
std::string weathering_key(const Scene& weathering_scene, std::uint64_t prepared_step, const SuccessiveSpec& w);
// The same for the weathering fronts: that key and every [fronts] key but the stop rules
// (max_years, max_events).
std::string fronts_key(const Scene& weathering_scene, std::uint64_t prepared_step, const SuccessiveSpec& w, const FrontsSpec& f);

}  // namespace demla::dem
