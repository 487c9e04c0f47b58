#pragma once
// The generic stage runner: a protocol (settle, bond, lower cohesion, load a wall, ...) as
// the Scene's list of stages (scene.hpp Stage, StageActions, StageStop), each run until its
// stop condition after its actions. The engine (step.cpp) knows nothing of stages: the
// runner uses the public API only (run(), protocols.hpp, conform_state()).
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "demla/dem/scene.hpp"
#include "demla/dem/state.hpp"
#include "demla/dem/step.hpp"

namespace demla::dem {

// Scene edits and state edits. A stage's friction (tan_phi_mu) is a scene edit: stage k runs
// with scene_for_stage(base, k), the base scene with the friction of stages 0..k applied in
// order (a pure function: a restart inside stage k needs only k). Wall motions are State
// (WallState holds the control, as in a checkpoint) and scene_for_stage writes them into
// the scene's walls too, so that the scene of stage k describes what its walls do. The other
// actions (remove, scale radii, bond, cohesion) act on the State once, at the stage's start.
// k < scene.stages.size() (throws std::out_of_range otherwise).
Scene scene_for_stage(const Scene& base, std::size_t k);

// Where a staged run is (the State does not know its stage): stage index, whether its actions
// ran, the step and time it started at, which its steps / time_s / not_before_step count
// from. Restart is bit-identical: a run resumed from a checkpoint with the cursor of that
// moment continues as the uninterrupted run; between stages (cursor {k + 1, not started}) the
// next stage's actions run as they would have; inside stage k (cursor {k, started, its
// start}) nothing is redone. run_stages() reports the cursor to the observer with every
// state, so a checkpoint writer can store both.
struct StageCursor {
  std::size_t stage = 0;        // the stage running (== stages.size(): all done)
  bool started = false;         // its actions ran, its start is below
  std::uint64_t start_step = 0; // State::step when its actions ran
  double start_time_s = 0.0;    // State::time_s then
  // A stage with a strain stop (StageStop::strain): the gaps of its wall pairs (walls,
  // minus_walls) at its start, m, which the strain is taken against (set with the start).
  // NaN = unknown: resuming inside such a stage without them is refused (the run file's
  // stage records do not hold them yet: restart such a run from a checkpoint at a stage
  // boundary, or keep the cursor the observer hands over).
  std::array<double, 2> strain_gap0_m{std::numeric_limits<double>::quiet_NaN(),
                                      std::numeric_limits<double>::quiet_NaN()};
};

enum class StageStatus : std::uint8_t {
  reached_steps = 0,       // until.steps after its start
  reached_time = 1,        // until.time_s after its start
  monitor_crossed = 2,     // until.monitor crossed its value
  equilibrium = 3,         // until.equilibrium's criterion fell below its value
  max_steps_reached = 4,   // until.max_steps without its monitor / equilibrium: the staged
                           // run stops here, cleanly (not numerical trouble)
  stopped_by_observer = 5, // the observer returned false (Ctrl-C)
  trouble = 6,             // a guard tripped (RunResult::status says which); state as detected
};
const char* to_string(StageStatus s);
// The stage ended as it should (the next one may start).
inline bool stage_done(StageStatus s) { return static_cast<unsigned>(s) <= 3u; }

struct StageResult {
  std::size_t stage = 0;
  std::string name;
  StageStatus status = StageStatus::reached_steps;
  std::string reason;            // one line: why the stage ended
  std::uint64_t start_step = 0;  // step its actions ran at
  double start_time_s = 0.0;
  std::uint64_t end_step = 0;
  RunResult run;                 // of the run() that ended it (steps_run by that call)
  // What the actions did (0 when the stage resumed after its actions).
  std::uint32_t discs_removed = 0;
  std::uint32_t bonds_formed = 0;
};

// Called with every state the run hands over (every_steps, as Observer) and the cursor of
// that moment; also at each stage's start (after its actions, on_stage_start) and end
// (on_stage_end). Return false from on_state to stop (StageStatus::stopped_by_observer).
struct StageObserver {
  std::uint64_t every_steps = 0;
  std::function<bool(const State&, const StageCursor&)> on_state;
  std::function<void(const State&, const StageCursor&, const Stage&)> on_stage_start;
  std::function<void(const State&, const StageResult&)> on_stage_end;
};

// Runs the scene's stages from `from` (default: the start) to the end, or to the first
// stage that does not end as it should (max_steps, observer, trouble). Stage k runs with
// scene_for_stage(scene, k): at its start conform_state() fits the State to it, then its
// actions run (StageActions order). Resuming inside a stage (from.started) only re-derives
// the State's derived arrays (rebuild_derived) for that stage's scene. Returns one result per
// stage run (the stages before `from` are not listed). Throws std::invalid_argument on a
// scene without stages or a cursor past them.
std::vector<StageResult> run_stages(const Scene& scene, State& state, const StageObserver& observer = {},
                                    StageCursor from = {});

}  // namespace demla::dem
