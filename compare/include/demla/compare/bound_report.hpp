#pragma once
// `demla bound`, the standalone log-spiral upper-bound calculator, as assembled from demla::la
// (sequence.hpp, practice.hpp): what it computes and what it writes, one writer per file here.
//  - One slope (run_bound): the critical cohesion and the successive failures under uniform
//    weathering with strong erosion; with a cohesion, its factor of safety (strength reduction:
//    c/F and tan(phi)/F just critical) and the cohesion drop the first failure needs; or its
//    critical height H_cr, the height at which the sequence is then run. A pseudo-static
//    seismic coefficient kh applies to all.
//  - A stability chart (run_bound_chart): gamma H / c over a grid of phi and beta.
// Its record: bound.json (the object `--json` prints; it has no "schema" key), bound.csv and
// bound_columns.txt (what each column holds), the figure of the successive profiles and
// spirals (the paper's figure 19: bound.gp and its .dat files), the table printed; for a
// chart: chart.json, chart.csv, chart.dat, chart.gp and its table. Nothing reads them back.
// Units: angles in degrees; lengths in m, or in units of the height H (*_over_H); cohesion in
// kPa and unit weight in kN/m3 at this interface (Pa and N/m3 inside demla::la).
// Where the supremum lies: at phi = 0 a gentle face (and, after the first failure, any face)
// fails by a circle of unbounded depth (Taylor's gamma H / c = 5.52), reported as such
// ("unbounded_failure"), ending a sequence; kh > tan(phi) fails the level ground itself and is
// refused (a chart marks those points "unbounded"), except for a factor of safety, which it
// caps at tan(phi) / kh.
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "demla/la/fronts_sequence.hpp"
#include "demla/la/practice.hpp"
#include "demla/la/sequence.hpp"
#include "demla/la/window.hpp"

namespace demla::compare {

// ---- Inputs --------------------------------------------------------------------------------

// What a run of one slope computes.
enum class BoundSolve {
  cohesion,  // the critical cohesion and the successive failures
  factor,    // the factor of safety of the given cohesion (and the weathering's first failure)
  height,    // the critical height of the given cohesion and unit weight
};
const char* to_string(BoundSolve s);  // "cohesion", "factor", "height"

// The inputs of one slope, in the units of their names; an optional one absent when not given.
struct BoundInputs {
  double phi_deg = 34.0;                    // friction angle, [0, 90)
  double beta_deg = 90.0;                   // face angle, (0, 90]
  double kh = 0.0;                          // pseudo-static horizontal seismic coefficient, [0, 1)
  std::optional<double> cohesion_kPa;       // c, >= 0 (solve factor or height)
  std::optional<double> height_m;           // H, > 0: with the unit weight, cohesions in kPa
  std::optional<double> unit_weight_kN_m3;  // gamma, > 0
  int failures = 1;                         // failures of the sequence, [1, 1000]
  bool failures_given = false;              // asked for: a factor-of-safety table shows the sequence
  BoundSolve solve = BoundSolve::cohesion;
  // The L window (la/window.hpp) of each failure: the retreats L/H of the mechanisms within
  // this fraction of the critical c/(gamma H), in (0, 1); absent: not computed.
  std::optional<double> L_window;
  // A vertical crack behind every mechanism (la::CrackSearch): of a given depth / H in [0, 1),
  // or (crack_open) of the most critical depth; a tension cut-off T (kPa, >= 0) makes it a crack
  // formed in the failure (its depth searched unless given). T is T / (gamma H) for a critical
  // cohesion (it needs the height and unit weight) and T / c for a factor of safety or a
  // critical height (strength reduction reduces T with c).
  std::optional<double> crack_depth_over_H;
  bool crack_open = false;
  std::optional<double> tension_cutoff_kPa;
  bool cracked() const { return crack_depth_over_H || crack_open || tension_cutoff_kPa; }
};

// Input that cannot be used: `key` is the input it concerns (its name in BoundInputs and in a
// --scene file: phi_deg, beta_deg, kh, height_m, unit_weight_kN_m3, cohesion_kPa, solve, L_window,
// crack_depth_over_H, crack, tension_cutoff_kPa), what() the
// sentence after it ("value 95 is not a finite number in [0, 90)"); a sentence naming another
// input names it by its command-line option (--phi-deg).
struct BoundInputError : std::invalid_argument {
  BoundInputError(std::string key_, const std::string& message) : std::invalid_argument(message), key(std::move(key_)) {}
  std::string key;
};

// An angle's text (key phi_deg or beta_deg): one finite number, or with allow_range
// A:B:STEP = A, A + STEP, ... <= B (A <= B, STEP > 0, at most 10001 values). Throws
// BoundInputError(key) for text that is neither, or a range without allow_range.
std::vector<double> parse_bound_angles(const std::string& text, const std::string& key, bool allow_range);
// Throws BoundInputError(key) for a value outside its angle's range: phi_deg [0, 90), beta_deg (0, 90].
void check_bound_angles(const std::vector<double>& values, const std::string& key);

// The rules between the inputs of one slope that their ranges alone do not hold, in this
// order: a critical cohesion or height needs a face that needs cohesion (beta + atan(kh) > phi,
// la::face_needs_cohesion) and kh <= tan(phi) (else the level ground fails: no cohesion holds
// the slope); a factor of safety takes any face and kh. gamma in N/m3, c in Pa, gamma H (Pa)
// and c / (gamma H) must be normal numbers. Then what goes with what is solved for: a factor
// of safety needs the cohesion, unit weight and height; a critical height the cohesion and
// unit weight, and no height; a critical cohesion no cohesion. Throws BoundInputError naming
// the input (key solve for a missing partner).
void check_bound_inputs(const BoundInputs& in);

// Why no cohesion holds a slope under kh > tan(phi): one sentence, no final stop.
std::string beyond_tan_phi(double kh, double phi_deg);

// ---- One slope -----------------------------------------------------------------------------

// A run of one slope: what was computed, with the inputs it was computed from.
struct BoundRun {
  BoundInputs inputs;     // as given; height_m = H_cr after a critical height
  std::string failure;    // empty: done; else one line why there is nothing to report (a caller exits 1)
  std::optional<la::FactorOfSafetyResult> factor;  // solve factor
  std::optional<la::CriticalHeightResult> height;  // solve height
  la::SequenceScene scene;                         // the weathering sequence's (H = 1 m without a height)
  std::optional<la::SequenceResult> sequence;      // absent when no_sequence says why
  std::string no_sequence;  // a factor of safety of a slope that never fails under weathering at its phi: why
  std::vector<la::LWindow> windows;  // with inputs.L_window: one per finite failure of the sequence, in order
  bool ok() const { return failure.empty(); }
  // The table shows the weathering sequence (a factor-of-safety run only when failures were asked for).
  bool shows_sequence() const { return sequence && (!factor || inputs.failures_given); }
};

// Computes the practice answer first (it may set H: the critical height), then the weathering
// sequence at the slope's own phi (for a factor of safety only when the slope fails under
// weathering at all), then with L_window each finite failure's L window (on the profile it
// lies on, L from the original crest). `in` passed check_bound_inputs. failure is set ("no factor of safety:
// ...", "no critical height: ...", "no failure computed: <stop> (<message>)", "invalid input:
// ...") when nothing can be reported.
BoundRun run_bound(const BoundInputs& in);

// The record (bound.json; --json prints the same): "command", "inputs", "optimizer",
// "failures" (one object per failure in order, lengths in units of H and, with a height, in m;
// cohesion_kPa with a height and a unit weight; with an L window "L_over_H_window": [lo, hi] and
// "L_over_H_window_details"), "unbounded_failure", "stop_reason",
// "stop_message", "evaluations", "wall_time_s" (s), "notes"; a factor of safety adds
// "factor_of_safety" and "factor_of_safety_details" (cohesions in kPa), a critical height
// "critical_height_m" and "critical_height_details". Two-space indented, a final line break.
std::string bound_record_text(const BoundRun& run);

// bound.csv: one row per failure, then the unbounded one (its geometry columns empty), 10
// significant digits; lengths in units of H, angles in deg, cohesion_kPa empty without a
// height and a unit weight. A header alone without a sequence.
std::string bound_csv(const BoundRun& run);
// bound_columns.txt: what each column of bound.csv holds.
std::string bound_csv_columns();

// The table `demla bound` prints: the factor of safety or the critical height when computed,
// then the weathering sequence (shows_sequence), its stop and run time (ms).
std::string bound_table(const BoundRun& run);

// The files --out DIR holds (removed before a run, so nothing of an earlier one stays).
std::span<const char* const> bound_output_files();

// Writes bound.json (record_text), bound.csv, bound_columns.txt and, with a sequence, the
// figure's data and scripts (bound_profiles.dat, bound_spirals.dat, bound.gp and
// bound_render.gp, which renders bound.png and bound.svg). Returns the render script's name,
// or "" without a sequence. Throws std::runtime_error naming a file it cannot write.
std::string write_bound_outputs(const std::filesystem::path& dir, const BoundRun& run,
                                const std::string& record_text);

// Lines for stderr after a run (empty: none): a sequence stopped before the failures asked for
// ("stopped after 2 of 5 failures: <message>", only when the table shows the sequence), and
// failures whose optimum lies on an outer bound of the largest search box ("warning: ...").
std::string bound_stop_note(const BoundRun& run);
std::string bound_search_bound_warning(const BoundRun& run);

// ---- A stability chart ---------------------------------------------------------------------

// Memory a chart point takes: its result, its JSON object and text, bytes.
inline constexpr double kChartBytesPerPoint = 6000.0;
// The physical memory available to this process (MemAvailable, bytes; 0 when unknown).
double available_memory_bytes();
// Why a grid of points is refused before anything is allocated: it would take more than half
// of available_bytes (0: unknown, never refused); empty when it fits.
std::string chart_size_refusal(std::size_t phis, std::size_t betas, double available_bytes);

// The progress of a chart on stderr, for la::ChartGrid::progress (wall time from its
// construction): in place on a terminal, else a line "demla bound --chart: D of N points (P %),
// T s" every 10 s; nothing within the first 2 s, nothing at the end of a chart of fewer than
// 1000 points that showed none, nothing at all when quiet.
class ChartProgress {
 public:
  ChartProgress(std::size_t total, bool quiet);
  void operator()(std::size_t done, std::size_t total);

 private:
  using Clock = std::chrono::steady_clock;
  std::size_t total_;
  bool quiet_, tty_;
  bool shown_ = false;
  Clock::time_point t0_, last_;
};

// A chart and its counts.
struct BoundChart {
  la::ChartGrid grid;
  la::ChartResult result;
  std::size_t applicable = 0;  // points whose face needs cohesion
  std::size_t computed = 0;    // points with a value (finite, or the supremum of deep circles)
  std::size_t unbounded = 0;   // points with kh > tan(phi)
};
// la::stability_chart of the grid (validated by it: std::invalid_argument), counted.
BoundChart run_bound_chart(const la::ChartGrid& grid);

// chart.json (--json prints the same): "command", "mode" "chart", "phi_deg", "beta_deg", "kh",
// "points" (phi-major; each its gamma H / c or null and the reason), "points_computed",
// "wall_time_s" (s), "threads", "first_failures_per_s", "evaluations". A final line break.
std::string bound_chart_record_text(const BoundChart& chart);
// chart.csv: phi_deg,beta_deg,gammaH_over_c,c_over_gammaH,L_over_H,pass,at_search_bound,extent.
std::string bound_chart_csv(const BoundChart& chart);
// The table printed: gamma H / c, beta down and phi across; * on a search bound, ^ deep
// circles, - no cohesion needed, "unbounded" kh > tan(phi), "none" no mechanism found.
std::string bound_chart_table(const BoundChart& chart);
std::span<const char* const> bound_chart_output_files();
// Writes chart.json (record_text), chart.csv, chart.dat (beta, gamma H / c: one block per
// phi), chart.gp and chart_render.gp (renders chart.png, chart.svg); returns the render
// script's name. Throws std::runtime_error naming a file it cannot write.
std::string write_bound_chart_outputs(const std::filesystem::path& dir, const BoundChart& chart,
                                      const std::string& record_text);

// ---- `demla bound` with weathering fronts (la/fronts_sequence.hpp): the failures in time.
// The table printed: the fronts and their ramps, one row per failure (time in years, L/H,
// block area, mean c / c_ini, cascade), the cohesionless layer when the run ends on one (its
// onset, point and retreat rates), the stop and the cost.
std::string bound_fronts_table(const la::FrontsScene& scene, const la::TimedSequenceResult& result);
// --json: "fronts" (c_ini_kPa, the speeds, vD_per_yr, delta_x_m, delta_y_m), "phi_deg",
// "beta_deg", "height_m", "unit_weight_kN_m3", "failures" (index, time_yr, L_over_H,
// block_area_over_H2, cascade, mean_relative_cohesion, c_ini_over_gammaH_needed,
// at_search_bound, pass, searches, mechanism in metres), "cohesionless_layer" (or null),
// "stop", "stop_message", "wall_time_s", "searches", "evaluations". A final line break.
std::string bound_fronts_record_text(const la::FrontsScene& scene, const la::TimedSequenceResult& result);

}  // namespace demla::compare
