#pragma once
// The record of a `demla cliff` run, DIR/cliff.json (docs/formats/records.md, "cliff.json"):
// what the cliff was, how far its preparation got, the failures of its weathering and the
// limit-analysis sequence beside them. One writer (cliff_record_text) and one reader
// (parse_cliff_record); every field holds the file's value in the file's unit (so a record
// read back is the record written, bit for bit). "schema": "demla.cliff/1"; a file without the
// key is read as version 1 (written before it existed); another version is refused.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "demla/dem/output.hpp"
#include "demla/dem/scene.hpp"
#include "demla/dem/state.hpp"
#include "demla/experiments/cliff.hpp"
#include "demla/experiments/cliff_events.hpp"
#include "demla/experiments/cliff_fronts.hpp"

namespace demla::dem {

inline constexpr int kCliffRecordVersion = 1;  // "schema": "demla.cliff/<version>"

struct CliffStageEntry {
  std::string name;
  std::uint64_t start_step = 0;
  std::optional<std::uint64_t> steps;  // once the stage ended
  std::optional<std::string> status;   // StageStatus, once it ended
  bool operator==(const CliffStageEntry&) const = default;
};

struct CliffGeostaticBandEntry {
  double depth_m = 0.0;
  double sigma_v_kPa = 0.0, gamma_z_kPa = 0.0, sigma_h_kPa = 0.0;
  double rel_error = 0.0;  // (sigma_v - gamma z) / (gamma z)
  bool operator==(const CliffGeostaticBandEntry&) const = default;
};
struct CliffGeostaticEntry {  // geostatic_check() of the prepared cliff
  std::array<double, 2> x_range_m{};
  double surface_y_m = 0.0;
  double max_abs_rel_error = 0.0;
  double mean_K0 = 0.0;
  std::vector<CliffGeostaticBandEntry> bands;
  bool operator==(const CliffGeostaticEntry&) const = default;
};

// One failure of the weathering (SuccessiveFailure, with the bracket's settings).
struct CliffFailureEntry {
  int index = 0;
  double c_over_gammaH = 0.0;         // the standing end of the onset's bracket
  double c_fail_over_gammaH = 0.0;    // its failing end
  double c_stand_N_per_m = 0.0, c_fail_N_per_m = 0.0;  // the bracket as contact cohesion, N per m
  double tolerance_rel = 0.0;         // the bracket's width asked for, / c_stand
  double cohesion_kPa = 0.0;          // c_stand as macro cohesion
  double L_over_H = 0.0, crest_at_rest_over_H = 0.0, L_onset_over_H = 0.0;
  std::uint32_t moving_particles = 0, removed_particles = 0, particles_at_rest = 0;
  double surface_slope_at_rest_deg = 90.0;
  std::uint32_t surface_slope_points = 0;
  std::uint64_t onset_step = 0, rest_step = 0, follow_steps = 0, quiet_steps = 0;
  double quiet_move_over_r_max = 0.0;
  std::string rest_by;                // "" when not at rest
  std::uint32_t lowering_steps = 0, bisections = 0;
  double step_fraction = 0.0;         // of the lowering
  double wall_time_bracket_s = 0.0, wall_time_follow_s = 0.0;
  // The event on its rest profile (cliff_events.hpp); L_over_H above is its crest.
  std::string kind;                   // "failure", "slip" or "remnant"; "" in older records
  std::string kind_rule;              // kEventKindRule; "" in records before it (rejudge_event_kinds)
  double crest_before_over_H = 0.0;   // the crest at the trial's start, / H; 0 in older records
  double mechanism_rear_over_H = 0.0;  // NaN (null): no moved top layer
  double detached_area_over_H2 = 0.0, remnant_fraction = 0.0;
  std::uint32_t moved_particles = 0;
  bool operator==(const CliffFailureEntry&) const = default;
};

// The weathering as a whole and every setting it ran with.
struct CliffWeatheringEntry {
  std::string erosion;                // to_string(Erosion)
  std::uint32_t failures_requested = 0;
  std::string stop;                   // why the sequence stopped
  std::uint64_t dem_steps = 0;
  double wall_time_s = 0.0;
  std::string snapshots;              // the weathering file this invocation wrote
  int resumed_after_failure = 0;      // failures a resumed weathering kept
  double erosion_distance_over_r_max = 0.0, erosion_min_distance_over_H = 0.0, erosion_distance_m = 0.0;
  double onset_ke_ratio = 0.0;
  std::string onset_energy;           // "bonded" or "all"
  double step_fraction = 0.0, settle_crossings = 0.0, tolerance_rel = 0.0;
  double min_follow_crossings = 0.0, max_follow_crossings = 0.0, rest_ke_fraction = 0.0;
  double rest_window_crossings = 0.0, rest_move_over_r_max = 0.0, rest_damping = 0.0, max_quiet_crossings = 0.0;
  std::vector<std::string> figures;   // PNG files in DIR
  std::optional<double> debris_slope_deg;  // without erosion: the last failure's at rest
  double crest_move_over_r_max = 0.0, min_failure_area_over_H2 = 0.0, max_remnant_fraction = 0.0;
  bool operator==(const CliffWeatheringEntry&) const = default;
};

struct CliffLaFailureEntry {
  int index = 0;
  double c_over_gammaH = 0.0, L_over_H = 0.0;
  bool cascade = false;
  bool operator==(const CliffLaFailureEntry&) const = default;
};
struct CliffLaEntry {  // the limit-analysis sequence of the same cliff
  std::vector<CliffLaFailureEntry> failures;
  std::string stop;
  bool operator==(const CliffLaEntry&) const = default;
};

// The weathering fronts' run (cliff_fronts.hpp, weathering.policy = "fronts"): its keys, each
// event and the retreat series.
struct CliffFrontsEventEntry {  // a FrontsEvent
  int index = 0;
  double time_yr = 0.0;                // onset (= rest: the weathering pauses)
  double L_over_H = 0.0;               // crest on the rest profile
  double L_surface_over_H = 0.0;       // the surface profile's crest at rest
  std::string kind;                    // "scratch", "wedge" or "none"
  double detached_area_over_H2 = 0.0, detached_mass_kg_per_m = 0.0;
  std::uint32_t moved_particles = 0;
  double bonded_fraction = 0.0, largest_cluster_area_over_H2 = 0.0;
  std::uint32_t largest_cluster_discs = 0;
  std::uint32_t removed_particles = 0, particles_at_rest = 0, bonds_holding_at_rest = 0;
  std::uint64_t onset_step = 0, rest_step = 0;
  double onset_time_s = 0.0, rest_time_s = 0.0;  // simulated
  std::uint64_t follow_steps = 0, quiet_steps = 0;
  std::string rest_by;
  double wall_time_follow_s = 0.0;
  bool operator==(const CliffFrontsEventEntry&) const = default;
};
struct CliffRetreatPointEntry {  // a RetreatPoint
  double time_yr = 0.0, L_over_H = 0.0, L_surface_over_H = 0.0;
  std::uint64_t step = 0;
  bool operator==(const CliffRetreatPointEntry&) const = default;
};
struct CliffFrontsEntry {
  // The fronts ([fronts]) and the shared weathering keys it ran with.
  double c_ini_kPa = 0.0, vx_m_per_yr = 0.0, vy_m_per_yr = 0.0, vD_per_yr = 0.0;
  double delta_x_m = 0.0, delta_y_m = 0.0;
  double time_scale_C = 0.0;           // real s per simulated s
  std::uint64_t update_every_steps = 0;
  double max_years = 0.0;
  std::uint32_t max_events = 0;
  double series_every_years = 0.0, wedge_min_area_over_H2 = 0.0;
  double c_ini_mu_N_per_m = 0.0;       // the bonds' c_mu at t = 0
  std::string erosion, onset_energy;
  double onset_ke_ratio = 0.0;
  // The run.
  double fully_weathered_yr = 0.0;     // NaN (null): never
  double time_yr = 0.0;                // reached
  std::string stop, stop_message;
  std::uint64_t dem_steps = 0, weathering_steps = 0, follow_steps = 0, cohesion_updates = 0;
  double wall_time_s = 0.0;
  std::string snapshots;               // the weathering file
  std::vector<std::string> figures;    // PNG files in DIR
  std::vector<CliffFrontsEventEntry> events;
  std::vector<CliffRetreatPointEntry> series;
  bool operator==(const CliffFrontsEntry&) const = default;
};

struct CliffRecord {
  // The cliff.
  std::string cliff;                  // its name
  double lambda = 0.0, height_m = 0.0, unit_weight_kN_m3 = 0.0, phi_deg = 0.0;
  std::string calibration;            // "paper" or the calibration file
  double tan_phi_mu = 0.0, density_kg_per_m3 = 0.0;
  std::array<double, 2> radii_m{};
  double first_failure_cohesion_kPa = 0.0;
  double first_failure_c_mu_N_per_m = 0.0;  // its contact cohesion, N per m
  double bond_c_mu_N_per_m = 0.0;         // the bonds' contact cohesion, N per m
  double withdraw_speed_m_per_s = 0.0, withdraw_speed_over_wave_speed = 0.0;
  // The preparation.
  bool complete = false;              // every stage ended as it should
  std::uint32_t particles = 0;
  double porosity = 0.0;
  std::string run_file;
  std::uint64_t step = 0;
  double time_s = 0.0;
  std::vector<CliffStageEntry> stages;
  std::uint64_t bonds_intact = 0, bonds_broken_tension = 0;
  double kinetic_energy_over_MgH = 0.0;
  std::optional<CliffGeostaticEntry> geostatic;  // once complete
  std::optional<double> slope_angle_deg;         // once complete
  // The run's wall time over its invocations.
  double wall_time_s = 0.0, wall_time_this_invocation_s = 0.0;
  int invocations = 1;
  // The weathering and the limit analysis beside it.
  std::vector<CliffFailureEntry> failures;
  std::optional<CliffWeatheringEntry> weathering;
  std::optional<CliffLaEntry> limit_analysis;
  std::optional<CliffFrontsEntry> fronts;  // weathering.policy = "fronts" (then no failures, no weathering)

  bool operator==(const CliffRecord&) const = default;
};

// The weathering's progress file, DIR/<name>.weathering.json, rewritten at each checkpoint
// of the weathering: what a resume continues from. "schema": "demla.cliff-weathering/1" (a
// file without it is version 1).
struct WeatheringLowering {
  int index = 0;                     // the failure being bracketed
  std::uint32_t lowering_steps = 0;  // its lowering steps so far
  bool operator==(const WeatheringLowering&) const = default;
};
struct WeatheringProgress {
  std::string key;                         // weathering_key() of the run
  std::vector<SuccessiveFailure> failures;  // every failure done, each field exactly
  double c_stand_N_per_m = 0.0;                  // the cohesion the checkpoint stands at, N per m
  std::optional<WeatheringLowering> lowering;  // inside a bracket: where its lowering stands
  std::uint64_t checkpoint_step = 0;
  std::string checkpoint_file;             // the weathering file (or its .tmp) holding it
  double wall_time_total_s = 0.0;          // the run's, over its invocations, to this checkpoint
  int invocations = 1;
};
std::string weathering_progress_text(const WeatheringProgress& p);
// Throws std::runtime_error "<where>: ..." as parse_cliff_record does.
WeatheringProgress parse_weathering_progress(std::string_view text, const std::string& where);

// The weathering fronts' progress file, DIR/<name>.fronts.json, rewritten at each event's
// rest: where a resume continues (weather_fronts's FrontsStart: the events, the series, the
// real time) and the checkpoint of that rest state. "schema": "demla.cliff-fronts/1". Its
// numbers round-trip exactly, so a resume continues bit for bit.
struct FrontsProgress {
  std::string key;                         // fronts_key: the cliff, preparation and fronts settings
  FrontsStart at;
  std::uint64_t checkpoint_step = 0;       // the rest state's step
  std::string checkpoint_file;             // the run file holding it
  double wall_time_total_s = 0.0;          // the run's, over its invocations, to this rest
  int invocations = 1;
  bool operator==(const FrontsProgress&) const = default;
};
std::string fronts_progress_text(const FrontsProgress& p);
// Throws std::runtime_error "<where>: ..." as parse_cliff_record does.
FrontsProgress parse_fronts_progress(std::string_view text, const std::string& where);

// The record of a cliff's preparation at `state` (the stages recorded so far; the
// geostatic check and the slope once complete); no failures, wall times 0.
CliffRecord cliff_record(const CliffSpec& spec, const Scene& scene, const State& state,
                         const std::vector<StageRecord>& stages, bool complete, const std::string& run_file);
// A failure's entry, with the settings of the weathering it came from.
CliffFailureEntry cliff_failure_entry(const SuccessiveFailure& f, const SuccessiveSpec& w);

// Re-judges the kinds of entries written before the kind rule was kept (kind_rule empty) with
// today's rule (event_kind_of, cliff_events.hpp) from their measures: the detached area, the
// remnant fraction and the crest's move, the crest before an event being the previous entry's
// crest at rest (the face, 0, for the first; the trial's start state is not in the record).
// They get kind_rule kEventKindRule + " (re-judged)". strip_over_H: 2 r_max / H. Entries
// with a kind_rule are left alone.
struct KindRejudging {
  int rejudged = 0, changed = 0;
};
KindRejudging rejudge_event_kinds(std::vector<CliffFailureEntry>& failures, double strip_over_H, const EventKindRule& rule);

// The fronts' entry of a run (spec: its [fronts] and [weathering] keys); snapshots empty.
CliffFrontsEntry cliff_fronts_entry(const FrontsResult& r, const CliffSpec& spec);

// The JSON text (indent 2, no final newline); `--json` prints it, the file holds it + "\n".
std::string cliff_record_text(const CliffRecord& r);
// Throws std::runtime_error "<where>: ..." naming a missing or mistyped key, or the schema
// when it is not demla.cliff/1 (a double written as null, a NaN, reads back as NaN).
CliffRecord parse_cliff_record(std::string_view text, const std::string& where);
// The file: written atomically; read naming the file in errors.
void write_cliff_record(const std::filesystem::path& path, const CliffRecord& r);
CliffRecord read_cliff_record(const std::filesystem::path& path);

}  // namespace demla::dem
