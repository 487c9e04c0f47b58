#pragma once
// The immutable description of a DEM run (MuJoCo's "model"): plain data with defaults,
// checked once by validate(). The mutable simulation state lives apart (state.hpp).
//
// Conventions (docs/design.md): SI inside; 2D with unit thickness (1 m) out
// of plane, so a disc of radius r has mass density * pi r^2 * 1 m, a contact force is in N
// (per metre of thickness), a stiffness in N/m (per metre of thickness) and a wall stress is
// its normal force over the length of specimen face it loads in Pa (LoadedLength below; not
// over its segment, which may overhang the specimen). A component the scene leaves out (std::nullopt, false, empty)
// costs nothing in the time-step loop.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "demla/dem/laws/bond_models.hpp"

namespace demla::dem {

// A 2D vector; its unit is given by the field that holds it.
struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

// An axis-aligned rectangle [x_min, x_max] x [y_min, y_max], m.
struct Box {
  double x_min_m = 0.0;
  double y_min_m = 0.0;
  double x_max_m = 0.0;
  double y_max_m = 0.0;
};

// Contact material shared by every disc (paper, section 3: kn = ks = k, default 5e4 kN/m).
struct Material {
  double density_kg_per_m3 = 2650.0;  // disc mass = density * pi r^2 * 1 m; > 0
  double k_normal_N_per_m = 5.0e7;    // kn, normal contact stiffness (N/m per m); > 0
  double k_shear_N_per_m = 5.0e7;     // ks, tangential contact stiffness (N/m per m); > 0
  double tan_phi_mu = 0.0;            // tan(phi_mu), inter-particle friction coefficient; >= 0
};

// The bonded contact's law (BondModel, its names): the table in demla/dem/laws/bond_models.hpp.
// t_mu = c_mu / tan_phi_mu; tan_phi_mu = 0 means an infinite tensile strength.

struct Bonds {
  BondModel model = BondModel::DF;
  double c_mu_N_per_m = 0.0;  // c_mu, contact shear strength at Fn = 0 (N per m); >= 0. The
                            // value bond_contacts() gives by default; per-contact values
                            // live in the State (weathering lowers them).
  bool bond_initial_contacts = false;  // make_state bonds every contact present at t = 0
};

// PFC local damping: each force component F_i -= alpha |F_i| sign(v_i).
struct LocalDamping {
  double alpha = 0.05;  // [-], in [0, 1); the paper uses 0.05 in biaxial tests
};

// How a wall moves. Walls translate only (no rotation).
enum class WallMotion : std::uint8_t {
  fixed = 0,     // does not move
  velocity = 1,  // prescribed constant velocity (Wall::velocity_m_per_s)
  servo = 2,     // PFC servo along its normal: v = G (sigma_measured - sigma_target), moving
                 // away from the particles when the stress is above target,
                 // G = gain_alpha * L / (k_wall * max(N_contacts, 1) * dt), L the wall's
                 // loaded length (LoadedLength), the same length its stress is taken over
};

// The length of specimen face a wall loads. The stress a wall applies is its normal force
// over this length, and a servo wall's gain uses the same length. The segment's own length
// is not used: box walls usually overhang the specimen (a 0.08 m segment on a 0.039 m face
// would halve the stress).
enum class LoadedLength : std::uint8_t {
  touching_discs = 0,  // the default: the extent along the wall of the discs pressing on its
                       // particle side, from the lowest s - r to the highest s + r over them (s
                       // where the centre projects along the wall), clipped to the segment;
                       // while no disc touches it, the segment's length (the servo's approach)
  opposite_walls = 1,  // the current distance, measured along the wall, between the two walls
                       // perpendicular to it: the specimen's width or height in a biaxial box,
                       // as PFC's biaxial procedure and YADE's TriaxialStressController take it
                       // (walls translate only, so they stay perpendicular)
  given = 2,           // Wall::loaded_length_m, a fixed length the scene names
};

struct Servo {
  double target_stress_Pa = 0.0;            // sigma_target, compressive positive; >= 0
  double gain_alpha = 0.5;                  // alpha [-], in (0, 1]; 0.5 = PFC's standard
  std::optional<double> max_speed_m_per_s;  // cap on |v|; none = uncapped; > 0
};

// A rigid frictionless line segment with a linear normal spring, two faces and rounded ends:
// a disc whose centre is closer than its radius r to the segment is pushed away from it, back
// to the side its centre is on, with k (r - distance); so never with more than k r, and never
// through or out of the wall, however the wall moves past it (dem/src/walls.hpp).
struct Wall {
  std::string name;  // label for output and messages ("top", "left", ...); may be empty
  Vec2 p0_m;         // first endpoint, m
  Vec2 p1_m;         // second endpoint, m; length > 0
  bool particles_on_left = true;  // the particles are on the left of p0 -> p1 (the inward
                                  // normal is (p1 - p0) turned by +90 degrees); false: right
  std::optional<double> k_normal_N_per_m;  // wall spring (N/m per m); none = material kn; > 0
  WallMotion motion = WallMotion::fixed;
  Vec2 velocity_m_per_s;  // used when motion == velocity
  Servo servo;            // used when motion == servo
  LoadedLength loaded_length = LoadedLength::touching_discs;  // the length its stress is over
  std::array<std::string, 2> opposite_walls;  // opposite_walls: the names of the two walls (each
                                              // perpendicular to this one, each name unique);
                                              // both empty = the only two walls perpendicular
                                              // to this one (refused unless there are exactly 2)
  double loaded_length_m = 0.0;  // used when loaded_length == given, m; > 0
};

// Random generation of the initial discs (generate.hpp).
enum class GenerationMethod : std::uint8_t {
  random_no_overlap = 0,  // random sequential placement without overlap at the final radii
  expansion = 1,          // paper, section 2.1: placed without overlap at radii reduced by
                          // Generation::expansion_factor, then grown back to the drawn radii
                          // in stages, cycling to equilibrium between stages (below)
};

// The expansion method (paper, section 2.1), an experiment (demla/experiments/expansion.hpp;
// make_state, which never steps, refuses it): the discs are placed at expansion_factor * r
// inside the box, whose four sides act as frictionless walls of the material's normal
// stiffness; friction, bonds and gravity are off and local damping expansion_damping is on.
// The radii then grow back to r in expansion_stages stages of equal ratio (protocols.hpp
// scale_radii); after each stage cycles run until the unbalanced-force ratio (monitors.hpp)
// falls below expansion_stage_ratio, at most expansion_max_steps_per_stage cycles (a stage
// that does not get there hands on to the next), and after the last stage until it falls
// below expansion_final_ratio (at most expansion_max_steps_per_stage cycles again; not
// reaching it refuses the scene unless expansion_final_required is false). The settled discs,
// at rest, are the scene's initial discs; the run itself starts from them at t = 0 with the
// scene's own walls and components. A stage grows the radii by (1 / expansion_factor)^(1 /
// stages), so a pair touching before it overlaps after it by at most that growth - 1 of the
// radius sum.
struct Generation {
  Box box;                       // the discs lie wholly inside; positive size
  double r_min_m = 0.0;          // radii uniform in [r_min, r_max]; 0 < r_min <= r_max
  double r_max_m = 0.0;          // m
  std::uint64_t seed = 1;        // random seed (same seed, same discs)
  std::optional<std::size_t> count;  // number of discs; exactly one of count / porosity
  std::optional<double> porosity;    // target porosity n = 1 - disc area / box area, (0, 1):
                                     // discs are drawn until the solid fraction reaches 1 - n
  GenerationMethod method = GenerationMethod::random_no_overlap;
  double expansion_factor = 0.7;     // expansion: placement radii = factor * radii, (0, 1]
  std::size_t max_attempts_per_disc = 2000;  // placement tries before generation fails; > 0
  std::uint32_t expansion_stages = 0;        // growth stages, <= 10000; 0 = as many as keep
                                             // each stage's growth <= 2 %
  double expansion_stage_ratio = 1.0e-2;     // equilibrium after a stage: unbalanced-force
                                             // ratio below this, (0, 1)
  double expansion_final_ratio = 1.0e-3;     // equilibrium after the last stage, (0, 1)
  bool expansion_final_required = true;      // false: an unreached final ratio is reported
                                             // (ExpansionReport::final_reached()) and the
                                             // discs handed on as they are, not refused
                                             // (the biaxial preset: its isotropic stage
                                             // has its own equilibrium criterion)
  double expansion_damping = 0.5;            // local damping while growing, [0, 1) (on the
                                             // paper's specimen 0.5 took 0.6-0.8x the cycles
                                             // of PFC's usual 0.7, seeds 1-4)
  std::uint64_t expansion_max_steps_per_stage = 50000;  // cycles per stage at most; > 0
};

// The lowest porosity the expansion method accepts (by porosity, or by a count's solid
// fraction in the box): frictionless discs of these radius ratios jam near n = 0.15-0.17,
// and the expansion packs them denser only by overlapping them (docs/measurements: up to 3 %
// of a diameter at n = 0.15, 9 % at 0.12, 18 % at 0.05, where the packing bursts its walls).
inline constexpr double kExpansionPorosityMin = 0.12;

// The initial discs: either given arrays (all the same length) or a generation spec.
struct ParticleInit {
  std::vector<double> x_m;         // [n] centre x, m
  std::vector<double> y_m;         // [n] centre y, m
  std::vector<double> radius_m;    // [n] radius, m; > 0
  std::vector<double> vx_m_per_s;  // [n] or empty (at rest), m/s
  std::vector<double> vy_m_per_s;  // [n] or empty (at rest), m/s
  std::vector<std::uint8_t> fixed;  // [n] or empty; 1 = kinematic disc: infinite mass, keeps
                                    // its initial velocity, feels no force (test rigs, anchors)
  std::optional<Generation> generate;  // set = generate (the arrays must then be empty)
};

// Time-step control. dt_critical = min over discs of sqrt(m_i / K_i), K_i the stiffness of
// everything the disc can touch before the next neighbour rebuild, touching yet or not:
// max(kn, ks) per entry in the contact list (pairs within the skin, bonded pairs) plus the k
// of each wall within its skin (at least one kn), as YADE's GlobalStiffnessTimeStepper but
// over the contacts that can form; with free rotation also min sqrt(I_i / (N_i ks r_i^2)).
// Re-evaluated at every neighbour rebuild (critical_time_step in step.hpp).
struct TimeStep {
  double safety = 0.2;            // dt = safety * dt_critical; in (0, 1). Velocity Verlet's
                                  // energy error grows as dt^2: at 0.2 a dense undamped
                                  // assembly keeps its energy within ~6e-4 over 1e5 steps
                                  // (tests/dem/test_step.cpp), at 0.5 within ~6e-3
  std::optional<double> dt_s;     // user time step, s; > 0; refused at load if above
                                  // dt_critical; run() stops (RunStatus::dt_above_critical)
                                  // if contacts that form later put it above
  std::uint64_t recompute_every_steps = 0;  // no effect (kept so that older scene files load):
                                            // dt follows every neighbour rebuild
};

// Neighbour search: cell grid plus a Verlet skin.
struct NeighbourSearch {
  std::optional<double> skin_m;  // candidate pairs within r_i + r_j + skin; none = 0.3 * the
                                 // smallest radius; > 0
  std::uint32_t resort_every_rebuilds = 16;  // re-sort discs by cell every N rebuilds; 0 = never
};

// Output requests: plain data the I/O layer (output.hpp) acts on; the engine ignores them.
struct OutputRequest {
  std::string path;                          // HDF5 file; empty = no file
  std::vector<std::string> snapshot_fields;  // names from kSnapshotFields
  std::uint64_t snapshot_every_steps = 0;    // 0 = no snapshots
  std::uint64_t series_every_steps = 0;      // monitor time series; 0 = none
  std::uint64_t checkpoint_every_steps = 0;  // 0 = none (a final checkpoint may still be written)
};

// The per-disc and per-contact fields a snapshot may hold (names of State arrays).
inline constexpr std::array<std::string_view, 15> kSnapshotFields = {
    "x_m",        "y_m",       "radius_m",   "vx_m_per_s", "vy_m_per_s", "fx_N",     "fy_N",
    "id",         "omega_rad_per_s", "theta_rad", "bonds_broken", "contact_ij", "contact_fn_N",
    "contact_fs_N", "contact_bond"};

// Monitors a stop condition can watch (monitors.hpp computes them).
enum class MonitorId : std::uint8_t {
  kinetic_energy_J = 0,
  unbalanced_force_ratio = 1,
  bonds_intact = 2,
  bonds_broken_tension = 3,  // cumulative count
  bonds_broken_shear = 4,    // cumulative count
  max_overlap_over_diameter = 5,
  wall_stress_Pa = 6,  // of wall MonitorStop::wall
  kinetic_energy_bonded_J = 7,  // of the discs with at least one intact bond
};

enum class Crossing : std::uint8_t { rises_above = 0, falls_below = 1 };

struct MonitorStop {
  MonitorId monitor = MonitorId::kinetic_energy_J;
  std::uint32_t wall = 0;  // wall index for wall_stress_Pa
  Crossing crossing = Crossing::rises_above;
  double value = 0.0;      // threshold, in the monitor's unit
  std::uint64_t not_before_step = 0;  // ignore the monitor before this absolute step
};

// When run() stops. Steps and time are absolute (State::step, State::time_s), so a restarted
// run stops where the original would have. At least one of them must be set for a run.
struct StopCondition {
  std::optional<double> end_time_s;        // stop once time_s >= this
  std::optional<std::uint64_t> end_step;   // stop once step >= this
  std::optional<MonitorStop> monitor;      // stop when the monitor crosses its value
  std::uint64_t check_every_steps = 100;   // monitor evaluated at steps that are multiples; > 0
};

// Numerical-trouble guards: run() stops cleanly (status + message) when one trips.
struct Guards {
  std::optional<Box> domain;  // discs must stay inside; none = the bounding box of the
                              // initial discs and walls grown on each side by the larger of
                              // its own size and 100 largest radii
  double max_overlap_over_diameter = 0.5;  // overlap / smaller diameter limit; > 0
  std::optional<double> max_energy_growth_rel;  // for undamped elastic scenes with fixed
      // walls: stop when the energy (gravity potential measured from the domain's lowest
      // corner, so independent of the origin) exceeds its start value by this fraction of
      // the start kinetic + elastic energy or of the gravity potential above the lowest
      // disc, whichever is larger (run.cpp); none = off; > 0
  std::uint64_t check_every_steps = 100;  // NaN / domain / overlap / energy checks; > 0
};


// ---------------------------------------------------------------------------------------
// Protocols as stages (stages.hpp runs them). A scene with stages runs them in order; its
// [stop] end_time_s / end_step / monitor must then be unset (each stage has its own).

// A wall's new control at a stage's start (the State's wall control changes; its position
// stays where the previous stage left it).
struct StageWallAction {
  std::uint32_t wall = 0;             // index into Scene::walls
  WallMotion motion = WallMotion::fixed;
  Vec2 velocity_m_per_s;              // used when motion == velocity (and no strain rate)
  // motion == velocity, instead of velocity_m_per_s: the velocity strain_rate_per_s * L0 along
  // the wall's inward normal (towards its particles), L0 the distance at the stage's start
  // from this wall's line to the first endpoint of wall `strain_rate_towards` (a wall
  // parallel to it, its specimen side facing this one): an engineering strain rate
  // -dL/dt / L0 of the gap between the two walls (> 0 closes it, < 0 opens it). Fixed for
  // the stage once computed (a State value: scene_for_stage leaves the scene's velocity 0).
  std::optional<double> strain_rate_per_s;
  std::uint32_t strain_rate_towards = 0;  // index into Scene::walls; used with strain_rate_per_s
  std::optional<double> target_stress_Pa;  // motion == servo: the new servo target (compressive
                                           // positive, >= 0); none = keep the current target
};

// What a stage does at its start, ONCE, before its first step, always in this order:
//   1. tan_phi_mu: the material's friction from this stage on (a scene edit)
//   2. walls: each listed wall's new motion (fixed / velocity / servo and its target)
//   3. remove_in_box: delete every disc whose centre lies in the box (closed) (protocols.hpp
//      remove_particles; the others keep order, ids and contact history)
//   4. scale_radii: multiply every radius by this factor (> 0; masses follow)
//   5. bond: bond the touching, never-bonded contacts (bond_contacts; needs [bonds]) whose
//      contact midpoint (half-way between the centres) lies in bond_in_box, or all of them
//      when bond_in_box is unset; cohesion bond_c_mu_N_per_m, default bonds.c_mu_N_per_m
//   6. set_c_mu_N_per_m: every intact bond's cohesion set to this (>= 0)
//   7. scale_cohesion: every intact bond's cohesion multiplied by this (>= 0)
// gravity_m_per_s2 and damping_alpha are scene edits like tan_phi_mu (applied with it, in
// step 1): the body acceleration / local damping from this stage on (later stages keep it);
// gravity [0, 0] and damping 0 switch the component off (it then costs nothing).
struct StageActions {
  std::optional<double> tan_phi_mu;       // >= 0
  std::optional<Vec2> gravity_m_per_s2;   // m/s^2, finite
  std::optional<double> damping_alpha;    // [0, 1)
  std::vector<StageWallAction> walls;     // each wall at most once
  std::optional<Box> remove_in_box;       // m
  std::optional<double> scale_radii;      // > 0
  bool bond = false;
  std::optional<Box> bond_in_box;         // m; only with bond
  std::optional<double> bond_c_mu_N_per_m;  // only with bond; >= 0
  std::optional<double> set_c_mu_N_per_m;   // >= 0; needs [bonds]
  std::optional<double> scale_cohesion;   // >= 0; needs [bonds]
};

// Equilibrium criteria a stage can wait for (evaluated every check_every_steps).
enum class EquilibriumCriterion : std::uint8_t {
  unbalanced_force_ratio = 0,      // Monitors::unbalanced_force_ratio below the value
  kinetic_to_elastic_energy = 1,   // kinetic energy (with rotation) / elastic energy stored in
                                   // the contact and wall springs below the value (+inf while
                                   // nothing is stored)
};

// Optionally with the servo walls at their targets: the equilibrium then holds only when the
// criterion is below its value AND every wall on servo in the stage has |stress - target| <=
// servo_stress_tolerance_rel * target + servo_stress_tolerance_Pa (either may be left out:
// 0); with neither set, the servo walls are not looked at.
struct Equilibrium {
  EquilibriumCriterion criterion = EquilibriumCriterion::unbalanced_force_ratio;
  double value = 1.0e-3;  // > 0
  std::optional<double> servo_stress_tolerance_rel = std::nullopt;  // >= 0 (default members:
  std::optional<double> servo_stress_tolerance_Pa = std::nullopt;   // Equilibrium{c, v} still
                                                                    // compiles); >= 0, Pa (a target of 0 needs it)
};

// A strain between walls (engineering, compressive positive), from the walls' current
// positions against those at the stage's start: e(a, b) = (L0 - L) / L0, L the distance from
// wall a's line to wall b's first endpoint along a's normal (|.|; a and b parallel). The
// strain is e(walls) or, with minus_walls, e(walls) - e(minus_walls): in a biaxial box
// walls = [bottom, top], minus_walls = [left, right] gives ed = ey - ex (biaxial.hpp).
struct StrainStop {
  std::array<std::uint32_t, 2> walls{};                      // indices into Scene::walls
  std::optional<std::array<std::uint32_t, 2>> minus_walls;   // indices; none = e(walls) alone
  Crossing crossing = Crossing::rises_above;  // rises_above: ends once strain >= value;
                                              // falls_below: once strain <= value
  double value = 0.0;                         // finite
};

// When a stage ends: the first of its conditions that holds. steps and time_s count from the
// stage's start (its step and time are kept, so a restart inside it stops where the run
// would have); monitor.not_before_step too (ignore the monitor for the stage's first steps).
// max_steps caps a stage waiting for a monitor or equilibrium: reaching it ends the staged
// run cleanly (StageStatus::max_steps_reached) and the later stages do not run.
// At least one of steps, time_s, monitor, equilibrium, strain; a monitor, equilibrium or
// strain needs steps, time_s or max_steps (no stage can run forever); max_steps only with
// one of them. Strain and equilibrium are checked at multiples of check_every_steps after
// the stage's first step (a strain stop ends the stage with StageStatus::monitor_crossed).
struct StageStop {
  std::optional<std::uint64_t> steps;      // > 0
  std::optional<double> time_s;            // > 0, s
  std::optional<MonitorStop> monitor;
  std::optional<Equilibrium> equilibrium;
  std::optional<StrainStop> strain;
  std::optional<std::uint64_t> max_steps;  // > 0
  std::uint64_t check_every_steps = 100;   // monitor and equilibrium checked at absolute steps
                                           // that are multiples; > 0
};

struct Stage {
  std::string name;  // label for progress and the run file; may be empty
  StageActions actions;
  StageStop until;
};

// A whole DEM scene.
struct Scene {
  std::string name;  // label for output and messages
  Material material;
  std::optional<Bonds> bonds;              // none = no bonds (the bond law is compiled out)
  std::optional<Vec2> gravity_m_per_s2;    // body acceleration, m/s^2; none = no gravity
  std::optional<LocalDamping> damping;     // none = undamped
  bool free_rotation = false;              // paper: rotations locked (false)
  std::vector<Wall> walls;                 // empty = no walls
  ParticleInit particles;
  TimeStep time_step;
  NeighbourSearch neighbour;
  int threads = 1;                         // threads of the step loop; >= 1 (demla/dem/threads.hpp)
  OutputRequest output;
  StopCondition stop;
  Guards guards;
  std::vector<Stage> stages;              // empty = one run until [stop] (stages.hpp)
};

// Checks every field; throws std::invalid_argument naming the field (e.g.
// "material.k_normal_N_per_m") with the offending value and the allowed range.
void validate(const Scene& scene);

// The two walls (indices into scene.walls) whose distance is wall w's loaded length under
// LoadedLength::opposite_walls: the named ones, or the only two perpendicular to it. Throws
// std::invalid_argument naming "walls[w].loaded_length" when they do not exist.
std::array<std::size_t, 2> opposite_walls_of(const Scene& scene, std::size_t w);

// Tensile strength t_mu = c_mu / tan_phi_mu (N per m); +infinity when tan_phi_mu == 0.
double tensile_strength_N(double c_mu_N_per_m, double tan_phi_mu);

}  // namespace demla::dem
