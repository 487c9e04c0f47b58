#pragma once
// The DEM-against-limit-analysis comparison of a cliff under uniform weathering
// (`demla compare`): one DEM run of a cliff file (`demla cliff`, a job whose result is
// DIR/cliff.json, like a calibration test), the limit-analysis sequence of the same cliff
// (la::run_failure_sequence: same H, gamma, phi, beta = 90 deg, strong erosion), and the
// limit analysis recomputed on the DEM's own profile before each DEM failure
// (dem_profile.hpp), paired failure k with failure k in a report document (report.json; its
// keys: docs/formats/records.md).
//
// Relative errors are signed, (DEM - reference) / reference. The DEM run is a separate
// process so that a run is cached by its inputs (run_key) and the ladder's rungs are
// independent jobs (local pool, GNU parallel or a Slurm array: jobs.hpp).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "demla/compare/jobs.hpp"
#include "demla/experiments/cliff.hpp"
#include "demla/experiments/cliff_record.hpp"
#include "demla/experiments/sha256.hpp"
#include "demla/la/critical.hpp"
#include "demla/la/sequence.hpp"

namespace demla::compare {

// One DEM run of a comparison (a rung of the ladder): a cliff file and what overrides it.
struct RunSpec {
  std::filesystem::path scene;            // a cliff file (data/scenes/README.md, "Cliff files")
  std::vector<std::string> set;           // KEY=VALUE overrides (dem::load_cliff_spec), e.g.
                                          //   "cliff.lambda=200", "weathering.tolerance_rel=0.005"
  std::optional<std::uint32_t> failures;  // default: the file's weathering.failures
  int threads = 1;                        // threads of the run (same results for any)
};

// The cliff of a run (the file with its overrides). Throws dem::SceneFileError.
dem::CliffSpec load_run_spec(const RunSpec& run);

// The cache key of a run: content_hash over the cliff file's text, the calibration file's
// text (when the cliff reads one), the overrides (normalized_overrides) and the failure count (not the thread count:
// results are the same for any). Two runs with the same key give the same numbers.
std::string run_key(const RunSpec& run);
// The overrides as run_key reads them: one per KEY (the last given, as load_cliff_spec applies
// them), in KEY order (the key trimmed of blanks; each entry's text as given); an entry without
// '=' is kept as it is, after them. Two runs given the same keys with the same values, in any
// order or repeated, are the same run and have the same key.
std::vector<std::string> normalized_overrides(const std::vector<std::string>& set);
// The key before 2026-12-25, of the overrides as given (repeated and in their order): where a
// cache written before then keeps a run (compare looks there when the key's folder is missing).
std::string legacy_run_key(const RunSpec& run);

// The job of a run: `EXE cliff SCENE --out DIR --json --no-figures --resume --threads T
// [--failures N] [--set KEY=VALUE ...]`, result DIR/cliff.json (written atomically).
Job cliff_job(const std::string& exe, const RunSpec& run, const std::filesystem::path& run_dir, const std::string& id);

// Whether a run folder made outside the cache (`demla compare --run DIR`, say a `demla cliff`
// run on a cluster) is a run of this cliff: DIR/cliff.json's (dem::read_cliff_record) cliff
// name, lambda, H, gamma and phi against the file's with its overrides (relative 1e-9).
// Throws std::invalid_argument naming the first key that differs, or a cliff.json that cannot
// be read; nothing when DIR has no cliff.json yet (the job then starts or resumes the run there).
void check_run_dir(const RunSpec& run, const std::filesystem::path& run_dir);

// SHA-256 of a text / of a file's bytes, as 64 hex digits (FIPS 180-4; the scene's identity in
// the report, checkable with sha256sum). Throws std::runtime_error when the file cannot be read.
using dem::sha256_hex;  // demla/experiments/sha256.hpp
std::string sha256_file(const std::filesystem::path& path);

// (value - reference) / reference; NaN when the reference is 0 or either is not finite.
double rel_error(double value, double reference);

// The short commit of the working folder's git checkout (`git rev-parse --short HEAD`, no
// shell), "unknown" when git or the checkout is missing.
std::string git_commit();

// The machine, commit and time of a report ("machine", "commit", "generated_utc",
// "demla_version", "threads").
struct Provenance {
  std::string commit = "unknown";        // git rev-parse --short HEAD of the working folder
  std::string demla_version = "unknown";
  std::string generated_utc;             // ISO 8601
  std::string host, cpu;
  unsigned cores = 0;
  int threads = 1;
};
Provenance current_provenance(const std::string& demla_version, int threads);

// The limit-analysis sequence of the cliff of `spec` (beta = 90 deg) with at least `failures`
// failures.
la::SequenceResult la_sequence_of(const dem::CliffSpec& spec, int failures);
// The one a DEM run of `dem_failures` failures is set against: at least that many and 3.
la::SequenceResult la_sequence_for(const dem::CliffSpec& spec, std::size_t dem_failures);
// A sequence as the record of a DEM run holds it beside its failures (cliff.json's
// "limit_analysis").
dem::CliffLaEntry cliff_la_entry(const la::SequenceResult& seq);

// A mechanism's spiral in the LA frame in units of H (origin at the original toe):
// {"centre_over_H": [x, y], "r0_over_H", "theta0_rad", "thetah_rad", "tan_phi"}.
nlohmann::json mechanism_json(const la::Mechanism& m, double height_m);

// What the calibration alone leaves uncertain at the cliff's friction: the laws refitted from
// the whole fit beside the calibration file (<stem>.json next to <stem>.txt, as `demla
// calibrate --write-data` writes them) the way the sweep's fit does (the friction law from the
// unbonded sets' envelopes, "sets" with c_mu_N_per_m 0 and envelope_status ok; the cohesion law
// through the friction sets' slopes of c on c_mu, "friction_sets" with c_slope_Pa_per_N_per_m),
// and their 95 % bands at tan_phi_mu (dem::calibration::friction_law_band, cohesion_law_band):
// {"fit_file", "tan_phi_mu", "phi_deg", "phi_ci_deg" [lo, hi], "c_rel_ci" [lo, hi] (the
// factor on c minus 1), "specimens", "K1_deg", "K2", "K3_per_m", "K4" (refitted)}. With two
// specimens or more in the fit ("specimen_laws"), their spread at tan_phi_mu
// (dem::calibration::specimen_band) joins each side in quadrature, kept apart too
// ("phi_ci_deg_laws", "c_rel_ci_laws", "phi_ci_deg_specimens", "c_per_c_mu_specimens" [lo,
// mean, hi]); with one specimen it is unknown and left out. A specimen whose law was not
// fitted is left out of that law's spread ("specimens_phi", "specimens_c": the counts;
// "specimens_left_out": [{seed, law, message}]). Null for the paper's
// laws ("paper"), when the fit file is missing, or when its refitted laws are not the
// calibration file's (relative difference above 1e-9: the two were not written together).
nlohmann::json calibration_band(const std::string& calibration_source, double tan_phi_mu);

// The calibration a run is judged with. A run's micro parameters come from the scene's
// calibration (cliff.calibration); another calibration (`demla calibrate --sweep fine`: the
// laws measured near the cliff's friction) can say better what macro material those micro
// parameters are: its phi at the run's tan(phi_mu), and its c per c_mu there over the scene
// calibration's (c_factor, on every DEM cohesion). The run is unchanged. An empty file: the
// scene's calibration, phi the scene's, factor 1. Throws std::runtime_error naming the file
// when it cannot be read or cannot map the run's friction.
struct Judging {
  std::string file;       // the calibration file (the scene's when none is given)
  double phi_deg = 0.0;   // the macro phi the LA references use
  double c_factor = 1.0;  // DEM c / (gamma H): judged = c_factor x the run's
};
Judging judged_calibration(const dem::CliffSpec& spec, double tan_phi_mu, const std::string& calibration_file);
// T / c of the judging calibration at tan_phi_mu (its tension law, `demla calibrate --sweep
// fine`); std::runtime_error naming the file when it has none.
double tension_over_cohesion_of(const Judging& judging, double tan_phi_mu);

// The LA's L window of each failure of the pure sequence in a report (la.failures[].
// L_over_H_window): the retreats of the mechanisms within this fraction of the critical c.
inline constexpr double kLWindowFraction = 0.01;

struct CompareSettings {
  bool la_on_dem_profile = true;  // the LA reference on the DEM's own profile
  bool spiral_fit = true;         // a log spiral fitted to each DEM onset's velocity field
  // The DEM's macro tensile strength over its macro cohesion, T / c (`demla tension` on the
  // calibration specimen): a third reference, the LA with a crack of the most critical depth
  // formed against a tension cut-off T = this x c at each failure (report "la_tension_cutoff").
  // 0: none; NaN: the T / c law of the calibration the run is judged with, at its friction
  // (tension_over_cohesion_of). A reference setting: the DEM runs do not depend on it.
  double tension_over_cohesion = 0.0;
  // The calibration that judges the run (judged_calibration; empty: the scene's). A reference
  // setting too: the DEM runs do not depend on it.
  std::string calibration;
  la::SearchOptions search;       // of both LA references
};

// The report document of a finished run in run_dir (DIR/cliff.json read as a
// dem::CliffRecord, the run file and DIR/<name>.weathering.h5): "schema", "scene", "dem",
// "la", "la_on_dem_profile" and "pairs" (per DEM failure the signed relative errors against
// each LA reference); with a calibration band (calibration_band) also each DEM failure's
// "c_over_gammaH_calibration_ci" (its c/(gamma H) times the band's factors), each LA
// failure's "c_over_gammaH_phi_ci" and "L_over_H_phi_ci" (the LA sequences at the ends of the
// phi band) and per
// pair "la_in_dem_calibration_band". Every key: docs/formats/records.md, "report.json".
// Provenance is added by the caller (add_provenance). Throws std::runtime_error naming the
// file that is missing or malformed.
nlohmann::json build_report(const RunSpec& run, const std::filesystem::path& run_dir, const CompareSettings& settings);

// The "pairs" array of a report from its "dem", "la" and "la_on_dem_profile" sections: one
// entry per DEM event {index, kind, failure, la_index, errors}. Slips and remnants
// ("kind", dem::event_kind) are listed with no pair and no errors. DEM failures are numbered
// 1, 2, ... ("failure") and paired BY MECHANISM with the pure LA sequence: each with the later
// LA failure (pairs keep order) whose span of crest retreat (L/H from the crest before it to
// the crest after) overlaps its own most, none when none overlaps; with the LA on the DEM's
// profile before the same event. Also writes "kind", "failure" and "la_index" into each entry
// of report["dem"]["failures"] (a record without kinds: every event a failure).
nlohmann::json pair_failures(nlohmann::json& report);

// Lookups in a report's sections (none: nullptr; any JSON, whatever its shape, is taken):
// the entry of report[section]["failures"] whose "index" is `index` (an integer; else none),
// and DEM failure k, the entry of report["dem"]["failures"] whose "failure" (its number among
// the failures, pair_failures) is k.
const nlohmann::json* report_failure(const nlohmann::json& report, const char* section, const nlohmann::json& index);
const nlohmann::json* report_dem_failure(const nlohmann::json& report, int k);

void add_provenance(nlohmann::json& report, const Provenance& p);

// The paper's figure 21 for each DEM onset of a report built from run_dir: the discs by bond
// state with the moving discs' velocity arrows, the limit-analysis spiral of that failure (on
// the DEM's own profile when found, else the pure sequence's) and the spiral fitted to the
// velocity field (dem_profile.hpp onset_spiral_figure), as out/failure-K-spiral.png/.svg.
// Returns the report's "figures" entries of those made (a missing gnuplot: none, with a note).
nlohmann::json onset_figures(const RunSpec& run, const std::filesystem::path& run_dir, const std::filesystem::path& out,
                             const nlohmann::json& report);

}  // namespace demla::compare
