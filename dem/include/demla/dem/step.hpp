#pragma once
// The time-step loop: building a State from a Scene, one velocity-Verlet step, and run()
// with stop conditions and clean stops on numerical trouble.
//
// One step (velocity Verlet = central differences with synchronous velocities):
//   1. kick-drift: v += dt/2 F/m; x += dt v (kinematic discs: x += dt v only)
//   2. walls move (prescribed velocity or servo output); skin test; rebuild if needed
//   3. contact forces, one contact at a time, into the contact arrays and summed into both
//      discs in a FIXED order: increasing contact index (parallel, deterministic)
//   4. per disc: wall forces, body force, local damping; kick: v += dt/2 F/m
//   5. after a rebuild: the dt of the next steps from the new lists (critical_time_step);
//      servo walls compute their next velocity from the measured stress
// The components the scene uses (gravity, damping, bonds and their model, rotation, walls)
// select one template instantiation per step; those it leaves out cost nothing.
#include <cstdint>
#include <functional>
#include <string>

#include "demla/dem/generate.hpp"
#include "demla/dem/scene.hpp"
#include "demla/dem/state.hpp"

namespace demla::dem {

// The State at t = 0 of a scene run from `discs`: validates the scene, checks the discs
// (check_initial_discs; the scene's per-disc arrays vx_m_per_s, vy_m_per_s, fixed, when
// given, hold one entry per disc), builds the contact list, bonds the initial contacts if the
// scene asks, evaluates the time step and the forces at t = 0. Never steps. Throws
// std::invalid_argument on a bad scene, on discs a run cannot start from, or on a user dt
// above the critical one (of the contacts and walls the discs can reach before the first
// rebuild, critical_time_step).
State make_state(const Scene& scene, Discs discs);

// make_state(scene, initial_discs(scene)): the scene's own discs, given or placed at random
// (generate.hpp). A scene asking for the expansion is refused: its discs come from
// demla/experiments/expansion.hpp (make_initial_state).
State make_state(const Scene& scene);

// One time step of size state.dt_s. A step that rebuilt the neighbour lists then sets the dt
// of the next steps (critical_time_step of the new lists: safety * critical, or the user's);
// it never throws on a user dt that the new lists put above the critical one: run() stops
// on it (check_time_step), a caller of step() checks it there.
void step(const Scene& scene, State& state);

// Recomputes the derived arrays (contact row offsets, contact forces, wall read-out) from
// the primary ones, e.g. after loading a checkpoint; the run then continues bit-identically.
// A bond that an edit of the state put beyond its strength breaks here and is counted
// (counters and per disc), as in a step; a checkpoint breaks none.
void rebuild_derived(const Scene& scene, State& state);

// Evaluates every force at the current configuration without advancing (contact forces with
// no shear increment, walls, body force, damping) into the disc forces of the next half
// kick, the servo walls' next velocity, and the time step of the current lists (as a step
// after a rebuild does: scale_radii rebuilds them and changes the masses). make_state() ends with it; protocols that edit
// positions or velocities between steps call it (conform_state() does). Bonds the edits put
// beyond their strength break here and are counted, as in a step.
void evaluate_forces(const Scene& scene, State& state);

// Critical time step, s, of everything a disc can touch before the next neighbour rebuild:
// its entries in the contact list (pairs within the skin, bonded pairs) and its wall
// candidates, touching or not: min over discs of sqrt(m_i / K_i), K_i = N_i max(kn, ks) +
// the sum of its candidate walls' k (at least kn); with rotation also sqrt(m_i / (2 N_i ks)).
// A stable step for the linear contact laws (the proof is in step.cpp). A pure function of
// the lists, masses and wall stiffnesses, so the same at any thread count and after a restart.
double critical_time_step(const Scene& scene, const State& state);

// Re-evaluates dt from the current lists: the user dt if the scene gives one (throws
// std::invalid_argument naming time_step.dt_s if it is above the critical time step: the
// refusal at load), else safety * critical.
void update_time_step(const Scene& scene, State& state);

// Empty while the dt in use is valid; else a one-line message naming time_step.dt_s, the
// value and the critical step: the scene's user dt is above the critical step of the lists
// of the last rebuild (contacts formed since the start). run() stops on it before a step.
std::string check_time_step(const Scene& scene, const State& state);

enum class RunStatus : std::uint8_t {
  reached_end_time = 0,
  reached_end_step = 1,
  monitor_crossed = 2,
  stopped_by_observer = 3,
  // Numerical trouble (is_trouble() is true): the State is left as it was when detected.
  nan_detected = 4,
  left_domain = 5,
  overlap_limit = 6,
  energy_growth = 7,
  dt_above_critical = 8,  // the user's time_step.dt_s is above the critical step of the contacts
                          // formed since the start (check_time_step); stopped before a step
};
inline bool is_trouble(RunStatus s) { return static_cast<unsigned>(s) >= 4u; }
const char* to_string(RunStatus s);

struct RunResult {
  RunStatus status = RunStatus::reached_end_step;
  std::string message;            // one line saying why the run stopped
  std::uint64_t steps_run = 0;    // steps done by this call
  std::uint64_t last_good_step = 0;  // last step that passed the guards (handed to the observer)
};

// Called with a State that has passed the guards, at every absolute step that is a multiple
// of every_steps (0 = never), and once at the end of a run that stopped without trouble.
// A checkpoint writer placed here always holds the last good state. Return false to stop
// the run (status stopped_by_observer).
struct Observer {
  std::uint64_t every_steps = 0;
  std::function<bool(const State&)> on_state;
};

// Steps until a stop condition holds (at least one of end_time_s / end_step / monitor must
// be set; throws std::invalid_argument otherwise) or a guard trips.
RunResult run(const Scene& scene, State& state, const StopCondition& stop, const Observer& observer = {});

// Stop condition "n more steps from now".
StopCondition after_steps(const State& state, std::uint64_t n);

// The components a scene's step loop is compiled for: step.cpp turns these switches into
// template arguments once per step (one loop instantiation per combination), so what a scene
// leaves out is not in its loop at all. Contacts (the linear law) are always in.
struct StepComponents {
  bool bonds = false;          // scene.bonds present (the bond law), with its model
  BondModel bond_model = BondModel::DF;
  bool free_rotation = false;  // rotational degrees of freedom and torques
  bool walls = false;          // wall contacts and read-out
  bool gravity = false;        // body force
  bool damping = false;        // local damping
};
StepComponents step_components(const Scene& scene);
// "contacts, bonds (DF), walls, gravity" (the components on, in loop order).
std::string describe(const StepComponents& c);

}  // namespace demla::dem
