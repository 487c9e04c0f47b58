#pragma once
// The cliff of Utili & Nova (2008), section 5.2 and figure 20, as a protocol over the engine's
// public API: a CliffSpec (the cliff's physical keys, its scale factor lambda and the
// preparation's settings) becomes an ordinary staged Scene (cliff_scene: expansion in six
// walls, gravity, bonding, the face and front ground withdrawn, rest) that run_stages() runs
// like any other, then the uniform weathering, failure after failure (weather_successive).
// Read-outs of a cliff state (porosity, geostatic stress, slope angle) live here too. SI units;
// lengths in the frame of figure 20 (origin at the foundation's bottom-left corner, x to the
// right, y up). The protocol in full, each stage with its criterion: docs/design.md, "The cliff
// as built"; what the runs measured: docs/measurements/cliff.md.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "demla/experiments/calibration.hpp"
#include "demla/experiments/weathering_fronts.hpp"
#include "demla/dem/scene.hpp"
#include "demla/dem/state.hpp"

namespace demla::dem {

// Wall indices of cliff_scene()'s scene (the paper's wall k is index k - 1), with front =
// front_over_H H, behind = behind_over_H H, F = foundation_over_H H, W = front + behind and
// x_face = front (m):
//   foundation    y = 0,       0 <= x <= W        fixed
//   back          x = W,       0 <= y <= F + H    fixed
//   top           y = F + H,   x_face <= x <= W   fixed
//   face          x = x_face,  F <= y <= F + H    withdrawn, then cleared upwards
//   front_ground  y = F,       0 <= x <= x_face   withdrawn, then cleared to the left
//   left          x = 0,       0 <= y <= F + H    fixed (up to the top: no debris spills out)
enum CliffWall : std::size_t {
  kCliffFoundation = 0,
  kCliffBack = 1,
  kCliffTop = 2,
  kCliffFace = 3,
  kCliffFrontGround = 4,
  kCliffLeft = 5,
};

// ---- Weathering settings (the [weathering] table of a cliff file; what they mean: the
// comments of weather_to_first_failure() and weather_successive() below) ----
struct WeatheringSpec {
  double step_fraction = 0.1;      // c lowered by this fraction per step, (0, 1)
  double settle_crossings = 10.0;  // cycles after each step, in crossing times H / c_p; > 0
  double onset_ke_ratio = 1.0e-5;  // onset: kinetic energy / (M g H) above this; > 0
  double tolerance_rel = 0.01;     // bracket width / c_stand at the end; (0, 1)
  std::uint32_t max_steps = 200;   // lowering steps at most
  // Whose kinetic energy the onset watches: every disc (false, the paper's), or only the
  // cliff's body, the discs with an intact bond whose centre is above the front ground's
  // surface (checked every 50 steps), so that a disc falling off the face is no failure.
  bool onset_bonded_only = false;
};

enum class Erosion { strong, none };
std::string to_string(Erosion e);

// Which weathering runs after the preparation (weathering.policy): "uniform", every bond's
// cohesion lowered in steps (weather_successive below), or "fronts", the weathering fronts in
// real time (weather_fronts, cliff_fronts.hpp; its keys in CliffSpec::fronts). Both share the
// [weathering] table's onset, follow-to-rest and erosion keys.
enum class WeatheringPolicy { uniform, fronts };
std::string to_string(WeatheringPolicy p);

struct SuccessiveSpec {
  WeatheringSpec weathering;
  Erosion erosion = Erosion::strong;
  std::uint32_t failures = 5;                 // >= 1
  double erosion_distance_over_r_max = 1.0;   // > 0
  // ... but never below this x H (erosion_distance_m): the cliff's elastic motion after a
  // failure does not shrink with the discs, r_max does. The default is the lambda = 66.7
  // r_max, so lambda >= 66.7 keeps 1 r_max exactly. 0 = r_max only.
  double erosion_min_distance_over_H = 0.0075;  // >= 0
  double rest_ke_fraction = 0.1;              // rest: KE < this x the onset threshold; (0, 1]
  double min_follow_crossings = 10.0;         // >= 0
  double max_follow_crossings = 400.0;        // > min_follow_crossings
  // The quiet phase of the follow (follow_to_rest below): when, after min_follow_crossings,
  // no tracked disc has moved more than rest_move_over_r_max x r_max over the last
  // rest_window_crossings crossing times but the kinetic energy stays above the rest level
  // (the elastic ringing an undamped cliff keeps), local damping rest_damping runs for at
  // most max_quiet_crossings until the rest level is reached. rest_damping = 0: no quiet
  // phase (rest by kinetic energy only).
  double rest_window_crossings = 10.0;        // > 0
  double rest_move_over_r_max = 1.0;          // > 0
  double rest_damping = 0.2;                  // [0, 1)
  double max_quiet_crossings = 50.0;          // > 0
  double min_c_over_gammaH = 1.0e-3;          // >= 0
  // What each event did, on its rest profile (cliff_events.hpp): a disc moved in it when it
  // lies more than crest_move_over_r_max r_max from where it was at the failing trial's start;
  // an event is a failure when its fresh part (what it detached that had not moved in an
  // earlier event) is at least min_failure_area_over_H2 H^2 (bulk) and it moved the crest,
  // else a remnant when more than max_remnant_fraction of what it detached had moved before,
  // else a slip. Measures only: the trajectory does not depend on them.
  double crest_move_over_r_max = 0.25;        // > 0
  double min_failure_area_over_H2 = 0.01;     // [0, 1)
  double max_remnant_fraction = 0.5;          // [0, 1]
};

struct CliffSpec {
  std::string name = "cliff";
  // The cliff (paper, 5.2).
  double height_m = 40.0;                // H; > 0
  double unit_weight_N_per_m3 = 20.0e3;  // gamma (bulk, at porosity n); > 0
  double phi_deg = 34.0;                 // macro friction angle, (0, 90)
  double porosity = 0.16;                // n, (0, 1)
  double lambda = 200.0;                 // radius scale factor; > 0
  double r_min_m = 1.5e-3;               // radii at lambda = 1 (the biaxial specimen's), m
  double r_max_m = 4.5e-3;
  double k_N_per_m = 5.0e7;              // kn = ks (paper: 5e4 kN/m); > 0
  double gravity_m_per_s2 = 9.81;        // g; > 0
  double front_over_H = 1.0;             // free ground before the face / H; > 0
  double behind_over_H = 3.0;            // soil behind the face / H; > 0
  double foundation_over_H = 1.0;        // foundation thickness / H; > 0
  double first_failure_c_over_gammaH = 0.137659;  // LA first failure, phi = 34 deg (demla bound)
  double bond_cohesion_factor = 10.0;    // bonds' c_mu = this x c_cont at first failure; >= 0
  calibration::Calibration calibration = calibration::paper_calibration();
  std::string calibration_source = "paper";  // "paper" or the calibration file read
  std::uint64_t seed = 1;
  std::uint64_t max_particles = 2000000;   // refuse a lambda giving more discs (validate)
  int threads = 1;
  // The preparation (docs/design.md, "The cliff as built").
  double expansion_factor = 0.7;             // (0, 1)
  double expansion_damping = 0.5;            // [0, 1)
  double expansion_stage_ratio = 1.0e-2;     // (0, 1)
  double expansion_final_ratio = 5.0e-3;     // (0, 1)
  std::uint64_t expansion_max_steps_per_stage = 50000;
  double damping = 0.2;                      // gravity .. rest, [0, 1)
  double settle_ratio = 1.0e-3;              // (0, 1)
  std::uint64_t settle_max_steps = 1000000;
  double withdraw_distance_over_r_max = 2.0;  // > 0
  double withdraw_crossings = 20.0;          // >= 1
  double rest_ratio = 1.0e-3;                // (0, 1)
  std::uint64_t rest_max_steps = 1000000;
  double time_step_safety = 0.3;             // (0, 1)
  // Output of the run file (OutputRequest).
  std::uint64_t series_every_steps = 500;
  std::uint64_t snapshot_every_steps = 10000;
  std::uint64_t checkpoint_every_steps = 5000;
  // The uniform weathering after the preparation ([weathering] of a cliff file; `demla cliff
  // --failures / --erosion` override failures and erosion).
  SuccessiveSpec weathering;
  WeatheringPolicy policy = WeatheringPolicy::uniform;  // weathering.policy
  FrontsSpec fronts;                                    // [fronts]: used with policy fronts
};

// Throws std::invalid_argument naming the field ("cliff.porosity", ...,
// "weathering.tolerance_rel") and its range.
void validate(const CliffSpec& spec);
// The weathering settings alone (the same names).
void validate(const SuccessiveSpec& w);

// About how many discs the cliff holds: (1 - n) A / (mean disc area pi (a^2 + ab + b^2) / 3),
// A the L-shaped domain's area, radii uniform in [a, b] = lambda [r_min, r_max]. No checks.
double cliff_disc_count_estimate(const CliffSpec& spec);
// The lambdas validate() accepts with the spec's other keys: at most max_particles discs
// (smallest lambda) and a cliff at least 10 r_max high (largest lambda).
struct LambdaRange {
  double min = 0.0, max = 0.0;
};
LambdaRange accepted_lambda_range(const CliffSpec& spec);

// Reads a cliff file (TOML; every key in data/scenes/README.md, "Cliff files"): top-level
// `name`, `threads`; tables [cliff], [preparation], [output], [weathering] (the
// SuccessiveSpec). `calibration` = "auto" (the default: the project's calibration,
// project_data_dir()/calibration/demla.txt, wherever the file lives; none found is an error
// naming the key), "paper" (the paper's laws) or a calibration file (calibration::from_text;
// relative to the file's folder). `overrides`: "KEY=VALUE" texts (`demla cliff --set`), each
// replacing the file's key of that name or adding it (VALUE: an integer, a number,
// true/false, else a string); named "--set" in errors. Throws SceneFileError (scene_io.hpp)
// naming the file, line and key.
CliffSpec load_cliff_spec(const std::filesystem::path& path, const std::vector<std::string>& overrides = {});

// What the spec implies.
struct CliffDerived {
  double x_face_m = 0.0, width_m = 0.0;      // face position, domain width W
  double y_ground_m = 0.0, y_top_m = 0.0;    // foundation top F, cliff top F + H
  double domain_area_m2 = 0.0;               // the L: W F + behind H
  double density_kg_per_m3 = 0.0;            // gamma / (g (1 - n))
  double r_min_m = 0.0, r_max_m = 0.0;       // lambda times the spec's
  double tan_phi_mu = 0.0, phi_mu_deg = 0.0;
  double first_failure_cohesion_Pa = 0.0;    // c1 = c/(gamma H) gamma H
  double first_failure_c_mu_N_per_m = 0.0;   // c_cont of c1
  double bond_c_mu_N_per_m = 0.0;        // factor x that
  double wave_speed_m_per_s = 0.0;           // c_p = 2 sqrt(k / (pi rho))
  double withdraw_speed_m_per_s = 0.0;       // distance / (crossings H / c_p)
  double withdraw_time_s = 0.0;
  double clear_distance_face_m = 0.0;          // H + 2 r_max (stage clear)
  double clear_distance_front_ground_m = 0.0;  // front + 2 r_max
  std::uint32_t expansion_stages = 0;        // N
  double expansion_growth = 1.0;             // g
};
// Throws std::invalid_argument naming "cliff.calibration" when the calibration cannot map
// (phi, c1) (MapStatus other than ok), or a bad spec.
CliffDerived derive(const CliffSpec& spec);

// The staged Scene of the preparation (docs/design.md, "The cliff as built"): placed discs as
// arrays, six walls, the stages. Deterministic in the spec (seed).
Scene cliff_scene(const CliffSpec& spec);

// Index of the first stage named `name` in a cliff scene ("gravity", "bond", "withdraw",
// "rest", "expanded"); throws std::out_of_range.
std::size_t cliff_stage(const Scene& scene, const std::string& name);

// ---- Read-outs -----------------------------------------------------------------------------

// 1 - (disc area) / (L-shaped domain area).
double cliff_porosity(const CliffSpec& spec, const State& state);

// Solid fraction of the discs in a window, by sampling a square grid of points of spacing
// `spacing_m` (a point counts when it lies in a disc).
double solid_fraction_in_box(const State& state, const Box& window, double spacing_m);

// Top of the soil: the mean over strips of width 2 r_max in [x_min, x_max] of the highest
// disc top (y + r) of the discs centred in the strip (strips without disc are skipped).
double surface_height_m(const State& state, double x_min_m, double x_max_m, double strip_m);

// The vertical and horizontal stress of the soil behind the cliff against gamma times depth,
// by a Love-Weber average in horizontal bands (compression positive):
//   sigma_ab = (1 / A) sum over discs p centred in the band, over their contacts c, of
//              l_p n_a f_b,  l_p = r_p - overlap / 2 (centre to contact point), n the unit
//              vector from the other disc to p's contact side and f the contact force,
// i.e. every contact between two discs of the band counts |x_j - x_i| n (x) f once. The
// region: x from x_face + H (one height behind the face) to the back wall minus 2 r_max;
// bands of equal height from 2 r_max above the foundation wall to 2 r_max below the surface
// (disc-wall contacts are left out, so bands touching a wall are not used). Depth z = the
// surface height (surface_height_m over the region) minus the band's mid height.
struct GeostaticBand {
  double y_mid_m = 0.0;
  double depth_m = 0.0;
  double sigma_v_Pa = 0.0;    // sigma_yy
  double sigma_h_Pa = 0.0;    // sigma_xx
  double gamma_z_Pa = 0.0;    // gamma z
  double rel_error = 0.0;     // (sigma_v - gamma z) / (gamma z)
  std::uint32_t discs = 0;
};
struct GeostaticCheck {
  double x_min_m = 0.0, x_max_m = 0.0;
  double surface_y_m = 0.0;
  std::vector<GeostaticBand> bands;
  double max_abs_rel_error = 0.0;   // over the bands
  double mean_k0 = 0.0;             // mean over the bands of sigma_h / sigma_v
};
GeostaticCheck geostatic_check(const CliffSpec& spec, const State& state, std::size_t bands = 6);

// The slope of the soil surface in front of the crest: the surface (highest disc top per
// strip of width 2 r_max over the whole width) fitted by least squares over the strips whose
// height lies between 25 % and 75 % of the way from the front ground (y_ground) to the
// surface at the back (surface_height_m over the last H before the back wall). Degrees from
// the horizontal (90 = a vertical face); `points` = strips used (0: no slope, angle 90).
struct SlopeFit {
  double angle_deg = 90.0;
  std::uint32_t points = 0;
  double back_surface_y_m = 0.0;
};
SlopeFit surface_slope(const CliffSpec& spec, const State& state);

// Kinetic-energy scale of the cliff: M g H, M the mass of all discs (J per m).
double cliff_energy_scale_J(const CliffSpec& spec, const State& state);

}  // namespace demla::dem

namespace demla::dem {

// ---- Uniform weathering to the first failure ------------------------------------------------
//
// From the prepared cliff, undamped (as the paper): the cohesion of every intact bond is
// lowered in steps c_{k+1} = (1 - step_fraction) c_k, each followed by settle_crossings P-wave
// crossing times of H (H / c_p). ONSET: kinetic energy above onset_ke_ratio M g H (M the discs'
// mass). The first step that fails, c_stand to c_fail, is bisected by restarts from the state
// that stood (runs are deterministic) until c_stand - c_fail <= tolerance_rel c_stand; c at
// onset is c_stand, with the bracket; macro values through the calibration's cohesion law. At
// the failing trial's detection: moving discs = speed above 10 % of the largest; L = the
// rearmost moving disc of the top layer (within 2 r_max of the surface) minus the original
// face x. In full: docs/design.md, "The cliff as built".

struct FirstFailure {
  bool found = false;
  std::string message;
  double c_stand_N_per_m = 0.0, c_fail_N_per_m = 0.0;          // contact cohesion bracket, N per m
  double c_stand_Pa = 0.0, c_fail_Pa = 0.0;        // macro cohesion, Pa
  double c_over_gammaH = 0.0, c_fail_over_gammaH = 0.0;  // c_stand / (gamma H), c_fail / (gamma H)
  double L_onset_over_H = 0.0;                     // the rearmost moving top disc at onset / H (not the
                                                   //   LA's L: that is measured at rest, weather_successive)
  std::uint32_t moving_particles = 0;
  std::uint32_t lowering_steps = 0;                // steps of step_fraction before the bracket
  std::uint32_t bisections = 0;
  std::uint64_t dem_steps = 0;                     // DEM cycles of the whole search
  double seconds = 0.0;
  State onset_state;                               // the failing trial at detection
};

// `prepared` is the scene of cliff_scene(spec) and a state after its last stage.
FirstFailure weather_to_first_failure(const CliffSpec& spec, const Scene& prepared, const State& state,
                                      const WeatheringSpec& w = {});

// ---- Successive failures under uniform weathering -------------------------------------------
//
// weather_successive() runs failure after failure from the prepared cliff: each ONSET is
// bracketed as above (failure k + 1 from failure k's c_fail; M g H over the discs present),
// then FOLLOWED TO REST undamped at c_fail (follow_to_rest below; a cascade happens inside the
// follow) under STRONG EROSION (every 50 steps a disc that moved more than erosion_distance_m()
// from its place at the onset is deleted) or none (the debris stays; its slope at rest is
// surface_slope()). L/H of event k: the original crest to the crest on the rest profile, over
// H (as la::FailureRecord::L_over_H), the event's kind (failure, slip, remnant) and what it
// detached: cliff_events.hpp. `failures` counts events of every kind.
// Stops after `failures` failures, when the cliff is gone (the crest at rest less than H from
// the back wall), when the next step would go below min_c_over_gammaH with no failure, or
// after max_steps lowering steps without one. In full: docs/design.md, "The cliff as built".

struct SuccessiveFailure {
  int index = 0;                                  // 1, 2, ...
  double c_stand_N_per_m = 0.0, c_fail_N_per_m = 0.0;          // contact cohesion bracket, N per m
  double c_stand_Pa = 0.0, c_fail_Pa = 0.0;        // macro cohesion
  double c_over_gammaH = 0.0, c_fail_over_gammaH = 0.0;
  double L_over_H = 0.0;                          // the crest on the rest profile (cliff_events.hpp) / H
  double crest_at_rest_over_H = 0.0;              // the older measure: the front-most bonded disc of the
                                                  //   top layer at rest, moved or not / H
  double L_onset_over_H = 0.0;                    // at onset, from the moving discs
  // The event (cliff_events.hpp): what it was and what it detached.
  std::string kind;                               // "failure", "slip" or "remnant"
  std::string kind_rule;                          // the rule that gave it (kEventKindRule); "": older
  double crest_before_over_H = 0.0;               // the crest at the trial's start, earlier moves excluded
  double mechanism_rear_over_H = 0.0;             // the moved top layer's rear - face / H; NaN: none
  double detached_area_over_H2 = 0.0;             // bulk area of the moved discs / H^2
  double remnant_fraction = 0.0;                  // of it, moved in an earlier event
  std::uint32_t moved_particles = 0;              // moved more than crest_move_over_r_max r_max
  std::vector<std::uint32_t> left_in_place_ids;   // moved and still present at rest (remnants)
  std::uint32_t moving_particles = 0;             // at onset
  std::uint32_t lowering_steps = 0, bisections = 0;
  std::uint32_t removed_particles = 0;            // by erosion during the follow
  std::uint32_t particles_at_rest = 0;
  double debris_slope_deg = 90.0;                 // surface_slope() at rest (Erosion::none)
  std::uint32_t debris_slope_points = 0;
  std::uint64_t onset_step = 0, rest_step = 0;
  std::uint64_t follow_steps = 0;                 // undamped (follow_to_rest)
  std::uint64_t quiet_steps = 0;                  // damped, in the quiet phase
  double quiet_move_over_r_max = 0.0;             // largest tracked move in the quiet phase / r_max
  std::string rest_by;                            // RestOutcome::rest_by ("" when not at rest)
  double seconds_bracket = 0.0, seconds_follow = 0.0;
  bool operator==(const SuccessiveFailure&) const = default;
};

struct SuccessiveResult {
  std::vector<SuccessiveFailure> failures;
  std::string stop_message;
  std::uint64_t dem_steps = 0;
  double seconds = 0.0;
  State final_state;
};

// Called at each onset ("onset", the failing trial at detection) and rest ("rest"), with the
// failure's record so far and the state (for snapshots and figures).
using SuccessiveEvent = std::function<void(const char* what, const SuccessiveFailure& f, const State& s)>;

// Where a resumed sequence starts: the failures done (as an earlier weather_successive gave
// them) and the contact cohesion its state stands at (the last failure's c_fail_N_per_m). When the
// last one is not at rest (rest_by empty: its follow ran out of max_follow_crossings), its
// follow goes on first (follow_steps and the rest fields updated, erosion counted from the
// resumed state's positions), then the next failures come.
// A bracket's lowering resumed (`lowering` set): failure `index`'s lowering had stood at
// c_stand_N_per_m after lowering_steps steps, and the state given is that standing trial's end
// (what `on_lowering` below reported); `done` then holds failures 1 .. index - 1, all at rest.
// The lowering goes on from there (its step count too), bit for bit as the uninterrupted one.
struct BracketStart {
  int index = 0;                      // the failure being bracketed, done.size() + 1
  double c_stand_N_per_m = 0.0;             // the cohesion the state stood at, N per m
  std::uint32_t lowering_steps = 0;   // lowering steps of this bracket so far
};
struct SuccessiveStart {
  std::vector<SuccessiveFailure> done;
  double c_stand_N_per_m = 0.0;
  std::optional<BracketStart> lowering;
};

// `on_trial`, when given, is called after each weathering trial (a lowering step or a
// bisection) of failure `index` with the trial's c/(gamma H), whether the cliff stood, and the
// state at the trial's end: the progress of a long bracket.
using SuccessiveTrial = std::function<void(int index, double c_over_gammaH, bool stood, const State& s)>;
// `on_lowering`, when given, is called after each lowering step that stood (before the onset's
// bisection), with where a resumed bracket would start and the state: a checkpoint there
// resumes inside the bracket (SuccessiveStart::lowering), so a killed run loses at most the
// trials since.
using SuccessiveLowering = std::function<void(const BracketStart& at, const State& s)>;
// `prepared` is the scene of cliff_scene(spec) and a state after its last stage (or, with
// `resume`, the rest state of its last failure done). The scene the weathering runs in is
// weathering_scene(prepared). Throws std::invalid_argument naming a bad field of `w`,
// std::runtime_error on numerical trouble (naming the trial). Deterministic: a sequence
// resumed from the rest state of failure k (bit for bit, e.g. a checkpoint) with the records
// of failures 1..k gives the uninterrupted sequence's failures k + 1, ...
SuccessiveResult weather_successive(const CliffSpec& spec, const Scene& prepared, const State& state,
                                    const SuccessiveSpec& w = {}, const SuccessiveEvent& on_event = {},
                                    const SuccessiveStart* resume = nullptr, const SuccessiveTrial& on_trial = {},
                                    const SuccessiveLowering& on_lowering = {});

// The scene of the weathering: the last stage's walls, no stages, undamped.
Scene weathering_scene(const Scene& prepared);

// ---- Following a failure to rest (step 2 of weather_successive) -----------------------------
//
// The state runs undamped in `scene`, 50 steps at a time (after each chunk `every_chunk`, e.g.
// the erosion, may edit the state), for at least min_follow_s and at most max_follow_s of
// simulated time. After min_follow_s it is at REST when the kinetic energy is below
// rest_ke_J_per_kg x the mass of the discs present (rest_by "kinetic energy"); or, once the
// tracked discs (an intact bond at the window's start, or all when track_all) moved at most
// move_m over a window of window_s, after the QUIET PHASE: local damping quiet_damping until
// that level, at most max_quiet_s (rest_by "quiet phase"; its largest move is quiet_move_m;
// quiet_damping = 0: none). So damping removes only the elastic ringing an undamped cliff
// keeps, never a failure's flow; onsets are always detected undamped.
struct RestSpec {
  double min_follow_s = 0.0;    // >= 0
  double max_follow_s = 0.0;    // > min_follow_s
  double rest_ke_J_per_kg = 0.0;  // > 0
  double window_s = 0.0;        // > 0
  double move_m = 0.0;          // > 0
  bool track_all = false;       // false: only discs with an intact bond
  double quiet_damping = 0.0;   // [0, 1); 0 = no quiet phase
  double max_quiet_s = 0.0;     // > 0 when quiet_damping > 0
};

struct RestOutcome {
  bool rested = false;
  std::string rest_by;               // "kinetic energy" or "quiet phase" when rested
  std::string reason;                // why not rested, when not
  std::uint64_t follow_steps = 0;    // undamped
  std::uint64_t quiet_steps = 0;     // damped, in the quiet phase
  double window_move_m = 0.0;        // largest displacement over the last full window
  double quiet_move_m = 0.0;         // largest displacement during the quiet phase
};

// The strong erosion's distance, m: max(erosion_distance_over_r_max r_max,
// erosion_min_distance_over_H H).
double erosion_distance_m(const SuccessiveSpec& w, double r_max_m, double height_m);

// The pieces of weather_successive's follow that the fronts' weathering shares
// (cliff_fronts.hpp): the RestSpec of the [weathering] keys (min/max_follow_crossings,
// rest_ke_fraction x onset_ke_ratio g H per kg, rest window and move, the quiet phase; the
// crossing time H / c_p; every disc tracked with erosion none, else those with an intact bond);
RestSpec rest_spec(const CliffSpec& spec, const CliffDerived& d, const SuccessiveSpec& w);
// the positions by disc id (x, y at 2 id and 2 id + 1; NaN: not tracked) of every disc (all)
// or of those with an intact bond;
std::vector<double> positions_by_id(const State& x, bool all);
// and the strong erosion's step: deletes the discs farther than distance_m from their place in
// ref_by_id (positions_by_id(.., true) at the onset), appending their ids to removed_ids;
// returns how many it deleted.
std::uint32_t erode_moved(const Scene& scene, State& x, const std::vector<double>& ref_by_id, double distance_m,
                          std::vector<std::uint32_t>& removed_ids);

// Throws std::runtime_error on numerical trouble in the run.
RestOutcome follow_to_rest(const Scene& scene, State& state, const RestSpec& r,
                           const std::function<void(State&)>& every_chunk = {});

}  // namespace demla::dem
