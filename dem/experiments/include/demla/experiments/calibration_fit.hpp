#pragma once
// The micro-macro calibration sweep (Utili & Nova 2008, sections 3-4): its biaxial tests (run
// by the caller as `demla biaxial` jobs) and the rules that turn their records into the laws
// the cliff uses. Mathematics: calibration.hpp; the fit's record: calibration_record.hpp; why
// the sweep is what it is: docs/measurements/calibration.md.
#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "demla/experiments/biaxial_record.hpp"
#include "demla/experiments/calibration.hpp"
#include "demla/experiments/calibration_record.hpp"

namespace demla::dem::calibration {

// ---- The tests -----------------------------------------------------------------------------

// One biaxial test as `demla biaxial` runs it: its options from the word "biaxial" on, every
// one given (so that the arguments name the whole test), and the files it also writes.
struct BiaxialTestRequest {
  std::vector<std::string> args;
  bool series = false;    // --series FILE
  bool snapshot = false;  // --snapshot-at-peak FILE
};
// Where one test's files are (empty when not asked for).
struct BiaxialTestFiles {
  std::filesystem::path record, series, snapshot;
};

// The sweeps by name: "full" (the paper's 130 tests: 26 micro sets x 5 pressures, with our
// cohesions, docs/measurements/calibration.md), "quick" (27 tests) or "fine" (418 tests: 25
// micro sets over tan(phi_mu) 0.25-0.35, 5 pressures, 2 specimens: the laws near the cliff's
// friction; and 4 of them at 3 pressures on 14 more specimens: the specimens' spread there); a side_m or rate_per_s > 0 replaces the sweep's (0.2 m, 0.2 /s). Throws
// std::invalid_argument for another name.
std::span<const char* const> sweep_names();
Sweep calibration_sweep(std::string_view name, double side_m = 0.0, double rate_per_s = 0.0);
// Its tests, micro sets in order, then specimens, pressures inner: unbonded, or DF bonds at c_mu.
std::vector<BiaxialTestRequest> sweep_tests(const Sweep& sweep);
// The provenance line of a sweep run here ("sweep quick (9 micro sets x 3 pressures = 27 tests), ...").
std::string sweep_settings(const Sweep& sweep);

// One test as the fit reads it.
struct SweepTest {
  BiaxialRecord record;
  std::string file;
};
// The records of these files, in order (RecordError naming the file).
std::vector<SweepTest> load_sweep_tests(const std::vector<std::filesystem::path>& files);

// The direct tension tests of a sweep (its tension_sets on each specimen) as `demla tension`
// runs them, every option given (the calibration "paper": the test's own T / c is not used,
// the fit divides by its own cohesion law).
std::vector<BiaxialTestRequest> sweep_tension_tests(const Sweep& sweep);
// One tension test as the fit reads it (`demla tension --result FILE`, schema demla.tension/1).
struct TensionResult {
  double tan_phi_mu = 0.0, c_mu_N_per_m = 0.0;
  std::int64_t seed = 1;
  bool peaked = false;
  double sigma_t_kPa = 0.0;
  std::string file;
};
// The records of these files, in order (RecordError naming the file).
std::vector<TensionResult> load_tension_results(const std::vector<std::filesystem::path>& files);
// A folder's results, each file read once and told apart by its command: the biaxial tests
// and the tension tests, each in the files' order (RecordError naming a file).
struct SweepResults {
  std::vector<SweepTest> tests;
  std::vector<TensionResult> tension;
};
SweepResults load_sweep_results(const std::vector<std::filesystem::path>& files);

// ---- The fit -------------------------------------------------------------------------------
// The rules (fit_calibration):
//  - an envelope per micro set over all its tests, flagged ones in (quasi-static check failed;
//    peak at the end: t at ed_max), beside the envelope of its quasi-static tests alone;
//  - phi = K1 + K2 phi_mu through the unbonded envelopes;
//  - c_lim per friction set (find_c_lim); reported: the smallest that a set brackets, or when
//    none does the smallest lower bound (c_lim_is_lower_bound); each set's kept in the Calibration;
//  - per friction set the slope of c on c_mu over the unbonded set and the cohesive sets within
//    its c_lim (all of them when all stay parallel), then c / c_mu = K3 / tan^K4 through the
//    slopes (paper figure 16); the pointwise fit over the cohesive sets beside it;
//  - Table III: the paper's 16 targets (phi, c) mapped with our laws and the paper's;
//  - T / c per tension test: its sigma_t over the fitted laws' c of its micro set; the law
//    T / c = A tan^B through the peaked ones (fit_tension_law), into the Calibration.
struct CalibrationFit {
  struct Set {
    double tan_phi_mu = 0, c_mu_N_per_m = 0;
    std::vector<SweepTest> tests;  // by p
    std::size_t not_quasi_static = 0, peak_at_end = 0;
    Envelope envelope;             // all its tests
    Envelope envelope_qs;          // its quasi-static tests only
    bool in_cohesion_law = false;  // enters its friction set's c - c_mu slope
  };
  struct FrictionSet {
    double tan_phi_mu = 0;
    CLim c_lim;
    LineFit c_of_c_mu;             // c (Pa) = intercept + slope c_mu (N/m)
    bool slope_ok = false;
  };
  struct TableRow {
    double phi_deg = 0, c_kPa = 0;
    MicroParameters ours;
    double ours_extrapolated_c_mu_N_per_m = 0;  // the laws' c_mu even where `ours` is refused
    MicroParameters paper_law;
    double paper_phi_mu_deg = 0, paper_c_mu_N_per_m = 0;  // as printed in the paper's Table III
  };
  std::vector<Set> sets;  // in increasing (tan_phi_mu, c_mu)
  std::vector<FrictionSet> friction_sets;  // in increasing tan_phi_mu
  FrictionLaw friction;
  double c_lim_Pa = 0;
  Interval c_lim_bracket_Pa;
  double c_lim_tan_phi_mu = 0;  // the friction set that gave it
  bool c_lim_is_lower_bound = false;
  CohesionLaw cohesion;  // through the per-friction-set slopes
  CohesionLaw cohesion_pointwise;
  bool cohesion_fitted = false;
  Calibration calibration;  // commit and settings as given
  std::vector<TableRow> table_iii;
  std::vector<double> band_phi_deg;  // the laws' bands at these macro phi: Table III's, then the extra ones
  struct TensionTest {
    TensionResult result;
    double c_Pa = 0.0;                  // the fitted laws' c of its (tan_phi_mu, c_mu); NaN: not mapped
    double tension_over_cohesion = 0.0; // sigma_t / c_Pa; NaN: not mapped
  };
  std::vector<TensionTest> tension_tests;
  TensionLaw tension;                   // status too_few_points with no tension test
  // With two specimens or more (the tests' generation seeds): the two laws fitted on each
  // specimen's tests alone, by the same rules. The pooled laws' bands say how well the laws fit
  // the sets; these say how much the material differs from one packing to the next, which the
  // pooled bands do not hold (every friction set shares the same specimens).
  struct SpecimenLaws {
    std::uint64_t seed = 1;
    FrictionLaw friction;
    CohesionLaw cohesion;
  };
  std::vector<SpecimenLaws> specimens;  // empty with one specimen
};

// The spread of per-specimen values v (one per specimen) as a band on their mean: mean +-
// student_t_quantile(level, n - 1) sd / sqrt(n) (+-infinity for n = 1 is not given: NaN for n < 2).
LawBand specimen_band(const std::vector<double>& v, double level = 0.95);
// The specimens' laws at tan_phi_mu (phi = K1 + K2 phi_mu, c / c_mu = K3 / tan^K4 of each) as
// bands on their mean (specimen_band): what the fit's table and compare's calibration band
// both report. A specimen whose law was not fitted (null constants) is left out of that law's
// band alone; the counts say how many specimens each band holds (NaN band under 2).
struct SpecimenSpread {
  LawBand phi_deg, c_per_c_mu;
  std::size_t phi_n = 0, c_per_c_mu_n = 0;  // specimens in each band
};
SpecimenSpread specimen_spread(const std::vector<CalibrationRecord::SpecimenLaw>& laws, double tan_phi_mu,
                               double level = 0.95);
// The fit's specimens' laws as the record keeps them (null constants and the fit's message
// where a law was not fitted).
std::vector<CalibrationRecord::SpecimenLaw> specimen_law_records(const CalibrationFit& f);

CalibrationFit fit_calibration(const std::vector<SweepTest>& tests, const std::string& commit,
                               const std::string& settings, const std::vector<double>& extra_band_phi_deg = {},
                               const std::vector<TensionResult>& tension = {});

// The laws' bands (friction_law_band, cohesion_law_band) at each of band_phi_deg: the
// tan(phi_mu) our friction law gives for it, the band of phi there and of c / c_mu. None
// without a friction law.
struct LawBandRow {
  double phi_deg = 0, tan_phi_mu = 0;
  LawBand phi, c_per_c_mu;
  LawBand tension_over_cohesion;  // NaN without a tension law
  // The specimens' spread at the same tan_phi_mu (specimen_band of each specimen's law; NaN
  // with fewer than two specimens).
  LawBand phi_specimens, c_per_c_mu_specimens;
  std::size_t phi_specimens_n = 0, c_per_c_mu_specimens_n = 0;  // specimens with that law
};
std::vector<LawBandRow> law_band_rows(const CalibrationFit& fit);

// The record of a fit; the sweep and the jobs when it ran here.
CalibrationRecord calibration_record(const CalibrationFit& fit, const Sweep* sweep = nullptr,
                                     const JobsSummary* jobs = nullptr);

// The two laws as the fit makes them, from a record alone: the friction law through its
// unbonded sets' envelopes, the cohesion law through its friction sets' slopes.
struct RecordLaws {
  FrictionLaw friction;
  CohesionLaw cohesion;
};
RecordLaws laws_of_record(const CalibrationRecord& record);

// ---- Output --------------------------------------------------------------------------------

// The table of a fit: envelopes per set, c_lim and slopes per friction set, the laws, Table
// III and the bands (what `demla calibrate` prints).
std::string calibration_table_text(const CalibrationFit& fit);

// The files write_calibration_outputs writes in a folder (also the names of earlier versions):
// to remove before a run.
std::span<const char* const> calibration_output_files();

// Writes in dir: calibration.json (record_text), calibration.txt (the calibration file the
// cliff reads, to_text), points.csv (one row per test), table_iii.csv, and the figures' data
// and gnuplot scripts: envelopes per friction set (paper figure 15), phi against phi_mu with
// the law's band (8b), c against c_mu with the per-set lines and c_lim (16a), the slopes
// against tan(phi_mu) with the power laws (16b). Returns the figures' names: NAME_render.gp
// renders NAME.png and NAME.svg, run with gnuplot in dir.
std::vector<std::string> write_calibration_outputs(const std::filesystem::path& dir, const CalibrationFit& fit,
                                                   const std::string& record_text);

// A calibration as data (`demla calibrate --write-data DIR`): DIR/STEM.txt (to_text, read by
// load_calibration_file) and DIR/STEM.json (record_text), written atomically. "demla": the
// full sweep's, the one the cliff uses; "demla-fine": the fine sweep's, that compare judges with.
void write_calibration_data(const std::filesystem::path& dir, const CalibrationFit& fit, const std::string& record_text,
                            const std::string& stem = "demla");

}  // namespace demla::dem::calibration
