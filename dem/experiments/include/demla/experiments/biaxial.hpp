#pragma once
// The numerical biaxial test of the paper (Utili & Nova 2008, section 2.2): its read-outs of a
// box state and its two loading phases (isotropic compression to p, then the top wall down at
// a constant strain rate with the right wall on servo at p), written as a staged scene
// (biaxial_scene: the path `demla biaxial` and run_biaxial_test take) and, as the independent
// reference it is tested against, as plain C++ phases over the engine's public API
// (compress_isotropically, load_biaxially: bit-identical results). The box: four frictionless
// walls named "bottom", "right", "top", "left" (find_biaxial_walls), loaded_length =
// opposite_walls; bottom and left fixed. Stresses in Pa, compressive positive. In full:
// docs/design.md, "The biaxial test as built".
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "demla/experiments/expansion.hpp"
#include "demla/dem/scene.hpp"
#include "demla/dem/stages.hpp"
#include "demla/dem/state.hpp"
#include "demla/dem/step.hpp"

namespace demla::dem {

// Indices into scene.walls of the four box walls.
struct BiaxialWalls {
  std::size_t bottom = 0;
  std::size_t right = 1;
  std::size_t top = 2;
  std::size_t left = 3;
};

// The walls named "bottom", "right", "top", "left". Throws std::invalid_argument naming
// "walls" when one is missing, named twice, or not horizontal (bottom, top) / vertical (left,
// right).
BiaxialWalls find_biaxial_walls(const Scene& scene);

// What the strains and the inertial number are measured against: the box after isotropic
// compression (make_biaxial_reference).
struct BiaxialReference {
  double height_m = 0.0;               // H0 = y_top - y_bottom, m; > 0
  double width_m = 0.0;                // W0 = x_right - x_left, m; > 0
  double confining_pressure_Pa = 0.0;  // p, the inertial number's pressure (0: use s)
  double mean_diameter_m = 0.0;        // number mean of 2 r over the discs, m
  std::uint64_t step = 0;              // the step it was taken at
  double time_s = 0.0;                 // and the time, s
};
BiaxialReference make_biaxial_reference(const Scene& scene, const State& state, double confining_pressure_Pa);

// The read-outs of one box state, compressive positive: sy, sx the mean stresses of opposite
// walls (their difference over the mean: the inertial part); s = (sy + sx) / 2,
// t = (sy - sx) / 2; ENGINEERING strains against the reference box, ey = (H0 - H) / H0,
// ex = (W0 - W) / W0 from the walls' lines, ev = ex + ey, ed = ey - ex; the inertial number
// I = ed_rate d_mean sqrt(rho / p) (p the reference's, else s), ed_rate from the walls'
// current velocities; the rest as monitors.hpp.
struct BiaxialReadout {
  std::uint64_t step = 0;
  double time_s = 0.0;
  double sigma_bottom_Pa = 0.0, sigma_right_Pa = 0.0, sigma_top_Pa = 0.0, sigma_left_Pa = 0.0;
  double sx_Pa = 0.0;  // (sigma_right + sigma_left) / 2
  double sy_Pa = 0.0;  // (sigma_top + sigma_bottom) / 2
  double sx_difference_rel = 0.0;  // |sigma_right - sigma_left| / sx (0 when sx == 0)
  double sy_difference_rel = 0.0;  // |sigma_top - sigma_bottom| / sy (0 when sy == 0)
  double s_Pa = 0.0;   // (sy + sx) / 2
  double t_Pa = 0.0;   // (sy - sx) / 2
  double height_m = 0.0, width_m = 0.0;  // H, W
  double ex = 0.0, ey = 0.0;  // engineering strains, compressive positive
  double ev = 0.0;            // ex + ey
  double ed = 0.0;            // ey - ex
  double ed_rate_per_s = 0.0;     // from the walls' current velocities
  double inertial_number = 0.0;   // ed_rate d_mean sqrt(rho / p), with |ed_rate|
  double unbalanced_force_ratio = 0.0;
  std::uint64_t bonds_intact = 0, bonds_broken_tension = 0, bonds_broken_shear = 0;
  double max_overlap_over_diameter = 0.0;
  std::uint32_t contacts_active = 0;
};
BiaxialReadout measure(const Scene& scene, const State& state, const BiaxialReference& ref);

// ---- The protocol --------------------------------------------------------------------------

// Everything one biaxial test needs; the defaults are the paper's (sections 2-3).
struct BiaxialSpec {
  // Specimen (paper, 2.1): a square box of four frictionless walls, radii uniform in
  // [r_min, r_max], porosity n by the expansion method (generate.hpp; friction 0 while
  // growing), k = kn = ks, local damping, no gravity, rotations locked.
  double box_side_m = 0.2;
  double r_min_m = 1.5e-3;
  double r_max_m = 4.5e-3;
  double porosity = 0.16;
  std::uint64_t seed = 1;
  double density_kg_per_m3 = 2650.0;
  double k_N_per_m = 5.0e7;  // 5e4 kN/m
  double damping_alpha = 0.05;
  bool free_rotation = false;
  int threads = 1;
  // The expansion's per-stage cycle budget (Generation::expansion_max_steps_per_stage);
  // 0 = scaled with the specimen: biaxial_expansion_budget().
  std::uint64_t expansion_max_steps_per_stage = 0;
  // Generation::expansion_final_required. Off in the preset: the isotropic stage has its own
  // equilibrium criterion (below), and a large frictionless packing may keep rearranging past
  // the final equilibration's budget (docs/measurements/calibration.md, the size study).
  bool expansion_final_required = false;
  // The walls overhang the box by this fraction of its side at each end, so that the moving
  // top and right walls keep closing the corners (their stress is over the opposite walls'
  // distance, so the overhang does not change it).
  double wall_overhang_fraction = 0.25;

  // Isotropic compression: top and right walls on servo to p, bottom and left fixed, until
  // both servo walls' stresses are within iso_stress_tolerance_rel * p (+ iso_stress_tolerance_Pa)
  // of p and the unbalanced-force ratio is below iso_unbalanced_ratio, checked every
  // iso_check_every_steps, at most iso_max_steps (0 = scaled with the time step:
  // biaxial_iso_budget()).
  double confining_pressure_Pa = 100.0e3;
  double servo_gain_alpha = 0.5;
  std::optional<double> servo_max_speed_m_per_s;  // servo speed cap; none = uncapped
  double iso_stress_tolerance_rel = 5.0e-3;
  double iso_stress_tolerance_Pa = 0.0;  // absolute part (needed for p = 0)
  double iso_unbalanced_ratio = 1.0e-3;
  std::uint64_t iso_check_every_steps = 100;
  std::uint64_t iso_max_steps = 0;

  // Biaxial loading: friction tan_phi_mu; bonds (if set) with bonds->c_mu_N_per_m on the
  // contacts present at its start; top wall down at v = axial_strain_rate * H0; right wall
  // servo at p; a read-out every record_every_steps until ed >= ed_max (or max_steps).
  double tan_phi_mu = 0.0;
  std::optional<Bonds> bonds;  // model (DF default) and c_mu; none = unbonded
  double axial_strain_rate_per_s = 0.5;  // dey/dt of the top wall's motion, 1/s; > 0
  double ed_max = 0.1;
  std::uint64_t record_every_steps = 200;
  std::uint64_t loading_max_steps = 5000000;

  // Quasi-static limits the test is checked against (printed, flagged; never a refusal).
  double max_inertial_number = 1.0e-3;    // maximum; GDR MiDi's quasi-static regime
  double max_unbalanced_ratio = 1.0e-2;   // on the mean over the records
  double max_wall_difference_rel = 0.02;  // on the means of |top - bottom| / sy, |right - left| / sx
};

// Four fixed walls on the sides of [0, width] x [0, height], named bottom, right, top, left
// (in that order), the particles inside; each extends by overhang_m past the corners so that
// moving walls keep closing the box. loaded_length is left at its default.
std::vector<Wall> box_walls(double width_m, double height_m, double overhang_m = 0.0);

// The specimen scene: the paper's box, walls named bottom/right/top/left with loaded_length
// = opposite_walls (all fixed), friction 0, no bonds, damping, generation by expansion.
// Throws std::invalid_argument (via validate) on a bad spec.
Scene biaxial_specimen_scene(const BiaxialSpec& spec);

// Generates the specimen (generate_specimen_by_expansion of biaxial_specimen_scene).
Specimen build_biaxial_specimen(const BiaxialSpec& spec);

// Sets wall w's motion in both the scene and the state (the scene then describes what the
// state does, as a stage would): fixed; velocity (velocity_m_per_s); servo (target, alpha,
// max speed).
void set_wall_fixed(Scene& scene, State& state, std::size_t w);
void set_wall_velocity(Scene& scene, State& state, std::size_t w, Vec2 velocity_m_per_s);
void set_wall_servo(Scene& scene, State& state, std::size_t w, const Servo& servo);

struct IsotropicResult {
  bool reached = false;            // the equilibrium criterion held before iso_max_steps
  RunStatus status = RunStatus::reached_end_step;  // of the run (trouble: stopped cleanly)
  std::string message;
  std::uint64_t steps = 0;         // steps of this phase
  double seconds = 0.0;            // wall-clock time, s
  BiaxialReadout final;            // read-out at its end (strains against the start box)
  BiaxialReference reference;      // the box at its end: the biaxial loading's reference
};

// Phase 1: top and right walls servo to spec.confining_pressure_Pa (bottom, left fixed),
// until the equilibrium criterion of BiaxialSpec holds. Leaves the servos on.
IsotropicResult compress_isotropically(Scene& scene, State& state, const BiaxialSpec& spec);

// The quasi-static check of one loading phase, against the BiaxialSpec limits, over the
// records after the first (the first is the isotropic state). The inertial number is checked
// at its MAXIMUM (ed rate between records: the imposed rate plus the servo wall's response);
// the unbalanced-force ratio and the opposite walls' differences at their MEAN over the
// records (a frictionless or brittle assembly rearranges in bursts, which any rate shows); the
// maxima are printed beside the means.
struct QuasiStaticCheck {
  double max_inertial_number = 0.0;
  double mean_unbalanced_ratio = 0.0, max_unbalanced_ratio = 0.0;
  double mean_sx_difference_rel = 0.0, max_sx_difference_rel = 0.0;  // |right - left| / sx
  double mean_sy_difference_rel = 0.0, max_sy_difference_rel = 0.0;  // |top - bottom| / sy
  bool inertial_ok = false, unbalanced_ok = false, walls_ok = false;
  bool ok() const { return inertial_ok && unbalanced_ok && walls_ok; }
  std::string summary;  // one line: the figures, the limits, "quasi-static" or what failed
};

struct BiaxialResult {
  RunStatus status = RunStatus::reached_end_step;  // trouble: stopped cleanly, series kept
  std::string message;
  bool reached_ed_max = false;
  std::vector<BiaxialReadout> series;  // every record_every_steps, the first at the start
  // Failure = the peak of t over the series. A test whose t is still at its maximum at the
  // last record (no clear peak by ed_max: hardening or a ductile plateau still creeping up)
  // reports the t at ed_max and sets peak_at_end; drop_after_peak_rel says how clear a peak
  // is: (t_peak - t_last) / t_peak.
  std::size_t peak_index = 0;
  BiaxialReadout peak;
  bool peak_at_end = false;
  double drop_after_peak_rel = 0.0;
  double phi_deg = 0.0;  // asin(t / s) at the peak: the macro friction angle if c = 0
  QuasiStaticCheck quasi_static;
  std::uint64_t steps = 0;
  double seconds = 0.0;
  std::uint32_t bonds_formed = 0;
};

// Phase 2: friction spec.tan_phi_mu, bonds (spec.bonds) on the contacts present, top wall
// down at axial_strain_rate * ref.height_m, right wall servo at spec.confining_pressure_Pa,
// bottom and left fixed; a read-out every spec.record_every_steps up to ed >= spec.ed_max.
BiaxialResult load_biaxially(Scene& scene, State& state, const BiaxialReference& ref, const BiaxialSpec& spec);

// Peak, flags and quasi-static check of a series (load_biaxially ends with it).
void evaluate_biaxial_series(BiaxialResult& result, const BiaxialReference& ref, const BiaxialSpec& spec,
                             double density_kg_per_m3);

// ---- The test as a staged scene (one code path for presets and scene files) ----------------
//
// biaxial_scene(spec) writes the protocol above as a Scene with [[stages]] (stages.hpp runs
// it); data/scenes/biaxial.toml is the same scene as a file. run_biaxial_scene() runs any
// such scene (four walls named bottom, right, top, left) and reads it out: the LOADING stage
// is the stage named "loading", else the last (biaxial_loading_stage), the stages before it
// the isotropic phase; the reference box is the box at the loading stage's start, after its
// actions; p the mean servo target of the box walls on servo during it (0 when none: then s);
// one read-out at its start, every check_every_steps and at its end, then
// evaluate_biaxial_series() with the limits of the BiaxialSpec passed in.

// The cycle budget per expansion stage the preset gives: the generation default (50000) on
// the paper's specimen, scaled with the specimen's width in mean diameters (waves cross it
// in proportionally more steps): 50000 * max(1, (side / (r_min + r_max)) / (0.2 / 6 mm)).
std::uint64_t biaxial_expansion_budget(const BiaxialSpec& spec);

// The isotropic stage's cycle budget: spec.iso_max_steps when set, else 400000 at the paper's
// k = 5e4 kN/m, scaled as sqrt(k / 5e4 kN/m) above it (the time step goes as 1/sqrt(k): the
// same settling time takes that many more cycles): ceil(400000 * max(1, sqrt(k / 5e7 N/m))).
std::uint64_t biaxial_iso_budget(const BiaxialSpec& spec);

inline constexpr const char* kBiaxialLoadingStage = "loading";

// The test as one staged scene: biaxial_specimen_scene(spec) (expansion budget above unless
// spec.expansion_max_steps_per_stage is set), [bonds] = spec.bonds (none bonded before the
// loading stage), top and right walls on servo at p with spec's gain and speed cap, and
//   stage "isotropic": bottom, left fixed; top, right servo at p; until the unbalanced-force
//     ratio < iso_unbalanced_ratio with both servo walls within iso_stress_tolerance_rel * p +
//     iso_stress_tolerance_Pa of p, checked every iso_check_every_steps, max iso_max_steps;
//   stage "loading": tan_phi_mu; bond (with spec.bonds); bottom, left fixed; right servo at p;
//     top at the strain rate axial_strain_rate_per_s of its gap to bottom; until the strain
//     [bottom, top] minus [left, right] (= ed) >= ed_max, checked every record_every_steps,
//     max loading_max_steps.
// Throws std::invalid_argument (validate) on a bad spec.
Scene biaxial_scene(const BiaxialSpec& spec);

// The index of the loading stage (rule above). Throws std::invalid_argument without stages.
std::size_t biaxial_loading_stage(const Scene& scene);

// What a staged biaxial scene describes, as a BiaxialSpec (for print-outs): specimen from its
// generation (or the box walls), material, damping, rotation, threads; from the loading
// stage: friction, bonds (when a stage up to it bonds: the scene's model, the stage's c_mu),
// p (as above), the top wall's strain rate (its strain_rate_per_s; else NaN: run_biaxial_scene
// fills it from the velocity), ed_max (the strain stop's value; else NaN), record interval
// and cap; from the stage before it, the equilibrium settings. The quasi-static limits are
// left at their defaults. biaxial_spec_of_scene(biaxial_scene(spec)) gives spec's values.
BiaxialSpec biaxial_spec_of_scene(const Scene& scene);

// The whole test: specimen, isotropic compression, biaxial loading.
struct BiaxialTest {
  ExpansionReport generation;   // discs and porosity also when the scene gives its discs
  IsotropicResult isotropic;    // the stages before the loading stage, together
  BiaxialResult loading;
  std::vector<StageResult> stages;  // every stage run
  std::size_t loading_stage = 0;
  BiaxialSpec spec;  // what the scene describes (biaxial_spec_of_scene; a rate read off the
                     // top wall's velocity when the scene gives no strain rate)
};

// Runs a staged biaxial scene (rules above): its generation (expansion: the report), the
// stages by run_stages, the read-outs. `limits` gives the quasi-static limits (and, when the
// scene has no strain stop / strain rate, nothing else is taken from it). `progress`, if set,
// gets one line after the generation and after each stage. Throws std::invalid_argument for
// a scene that is no biaxial box or has no stages.
BiaxialTest run_biaxial_scene(const Scene& scene, const BiaxialSpec& limits,
                              const std::function<void(const std::string&)>& progress = {});

// Whether a scene is a staged biaxial test run_biaxial_scene takes: the box's four walls
// (find_biaxial_walls), a loading stage (biaxial_loading_stage) and a valid scene (validate).
// Throws std::invalid_argument saying what is missing.
void check_biaxial_scene(const Scene& scene);

// Why a test that ran is not a test of the specimen's strength: the isotropic compression did
// not reach its equilibrium, or the loading stopped (numerical trouble, its step cap) before
// ed_max; one line, empty when the test is complete. A failed quasi-static check is not one
// (the record says passed: false).
std::string biaxial_test_failure(const BiaxialTest& t);

// run_biaxial_scene(biaxial_scene(spec), spec): the preset through the staged path.
BiaxialTest run_biaxial_test(const BiaxialSpec& spec);

// The same protocol by the C++ phases above (compress_isotropically, load_biaxially) on
// build_biaxial_specimen(spec): kept as the independent reference the staged path is tested
// against (tests/dem/test_biaxial.cpp) and for the benchmark.
BiaxialTest run_biaxial_phases(const BiaxialSpec& spec);

}  // namespace demla::dem
