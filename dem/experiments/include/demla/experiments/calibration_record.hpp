#pragma once
// The record of a calibration sweep's fit (schema demla.calibrate/1, conventions in
// record.hpp): calibration.json of `demla calibrate --out DIR`, and data/calibration/demla.json
// beside the calibration file the cliff reads (demla.txt). One writer, one reader; the members
// are its keys. What the values mean and how they are fitted: calibration_fit.hpp.
// Units are in the key names; c_mu_N_per_m (and c_mu_N_per_m) is the contact cohesion in N per m.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "demla/experiments/calibration.hpp"
#include "demla/experiments/record.hpp"

namespace demla::dem::calibration {

inline constexpr const char* kCalibrationRecordSchema = "demla.calibrate/1";

// One micro set of a sweep: a friction and a contact cohesion (0 = unbonded; DF bonds else).
struct MicroSet {
  double tan_phi_mu = 0.0;
  double c_mu_N_per_m = 0.0;
  bool operator==(const MicroSet&) const = default;
};

// A sweep: every micro set at every confining pressure on each specimen (a generation seed),
// on one specimen size and rate.
struct Sweep {
  std::vector<MicroSet> sets;
  std::vector<double> p_kPa;
  std::vector<std::uint64_t> seeds = {1};
  // Micro sets also pulled in direct tension (`demla tension`), on each specimen: T / c.
  std::vector<MicroSet> tension_sets;  // the specimens of each set; a set's envelope takes all their tests
  // The specimens' spread: these of the sets also run at spread_p_kPa on further specimens
  // (spread_seeds, none of seeds), so that each specimen's laws, fitted on the tests every
  // specimen shares, give the packing scatter at the cliff's friction from many specimens at
  // the cost of a few tests each. Empty: none.
  std::vector<MicroSet> spread_sets;
  std::vector<double> spread_p_kPa;
  std::vector<std::uint64_t> spread_seeds;
  double side_m = 0.2;
  double rate_per_s = 0.2;
  std::string name;
  std::size_t tests() const {  // biaxial
    return sets.size() * p_kPa.size() * seeds.size() + spread_sets.size() * spread_p_kPa.size() * spread_seeds.size();
  }
  std::size_t tension_tests() const { return tension_sets.size() * seeds.size(); }
  bool operator==(const Sweep&) const = default;
};

// How the biaxial tests of a sweep or study ran (the job pool's counts).
struct JobsSummary {
  std::size_t total = 0, cached = 0, done = 0, failed = 0;
  double wall_time_s = 0.0;
  int workers = 1;
  bool operator==(const JobsSummary&) const = default;
};

struct CalibrationRecord {
  // One test of a set: its peak and flags (keys of its biaxial record).
  struct FailurePoint {
    double p_kPa = 0.0, s_kPa = 0.0, t_kPa = 0.0, phi_deg = 0.0;
    bool peak_at_end = false, quasi_static = false;
    double inertial_number_max = 0.0;
    std::int64_t discs = 0;
    double wall_time_s = 0.0;
    bool operator==(const FailurePoint&) const = default;
  };
  // One micro set's envelope t = s sin(phi) + c cos(phi).
  struct Set {
    double tan_phi_mu = 0.0, c_mu_N_per_m = 0.0;
    std::string envelope_status;
    double phi_deg = 0.0;
    Interval phi_ci_deg;
    double c_kPa = 0.0;
    Interval c_ci_kPa;
    std::size_t not_quasi_static = 0, peak_at_end = 0;  // flagged tests
    std::optional<double> phi_qs_deg, c_qs_kPa;         // the quasi-static tests' envelope; null: < 2
    bool in_cohesion_law = false;
    std::vector<FailurePoint> failure_points;
    bool operator==(const Set&) const = default;
  };
  // c = c0 + slope c_mu over one friction set's sets within its c_lim.
  struct Slope {
    double c_slope_Pa_per_N_per_m = 0.0;
    Interval c_slope_ci;
    double c0_kPa = 0.0;
    std::size_t c_slope_points = 0;
    bool operator==(const Slope&) const = default;
  };
  struct FrictionSet {
    double tan_phi_mu = 0.0;
    std::string c_lim_status;
    double c_lim_kPa = 0.0;
    double c_first_nonparallel_kPa = 0.0;  // upper bracket; +inf (null) when refused
    std::vector<double> z;                 // per set in increasing c_mu; +inf (null): refused
    std::optional<Slope> slope;            // when fitted
    bool operator==(const FrictionSet&) const = default;
  };
  // The pointwise cohesion law: values only when status is "ok", a message otherwise.
  struct PointwiseLaw {
    std::string status;
    std::string message;
    double K3_per_m2 = 0.0;
    Interval K3_ci_per_m2;
    double K4 = 0.0;
    Interval K4_ci;
    std::size_t points = 0;
    bool operator==(const PointwiseLaw&) const = default;
  };
  // One row of the paper's Table III: (phi, c) -> (phi_mu, c_mu), ours and the paper's.
  struct TableRow {
    double phi_deg = 0.0, c_kPa = 0.0;
    std::string status;  // of our map (to_string(MapStatus))
    double phi_mu_deg = 0.0, tan_phi_mu = 0.0;
    std::optional<double> c_mu_N_per_m;               // null unless status is ok
    std::optional<double> c_mu_extrapolated_N_per_m;  // null when the cohesion law is not fitted
    double paper_phi_mu_deg = 0.0, paper_c_mu_N_per_m = 0.0;
    double paper_law_phi_mu_deg = 0.0, paper_law_c_mu_N_per_m = 0.0;
    bool operator==(const TableRow&) const = default;
  };
  // The laws' bands at one macro phi.
  struct LawBand {
    double phi_deg = 0.0, tan_phi_mu = 0.0;
    Interval phi_ci_deg;
    double c_per_c_mu_Pa_per_N_per_m = 0.0;
    Interval c_per_c_mu_ci, c_rel_ci;
    bool operator==(const LawBand&) const = default;
  };

  // One direct tension test of the sweep (`demla tension`): its sigma_t, and T / c over the
  // fit's own cohesion law at its micro set.
  struct TensionTest {
    double tan_phi_mu = 0.0, c_mu_N_per_m = 0.0;
    std::int64_t seed = 1;
    bool peaked = false;
    double sigma_t_kPa = 0.0;
    std::optional<double> c_kPa, tension_over_cohesion;  // null: the laws do not map its c_mu
    bool operator==(const TensionTest&) const = default;
  };
  // T / c = A tan(phi_mu)^B through the tension tests, and its band at each law_bands phi.
  struct TensionLaw {
    std::string status, message;
    std::optional<double> A, B;  // null unless status is "ok"
    bool operator==(const TensionLaw&) const = default;
  };
  struct TensionBand {
    double phi_deg = 0.0, tan_phi_mu = 0.0, tension_over_cohesion = 0.0;
    Interval ci;
    bool operator==(const TensionBand&) const = default;
  };

  double K1_deg = 0.0;
  Interval K1_ci_deg;
  double K2 = 0.0;
  Interval K2_ci;
  std::optional<double> K3_per_m2;  // null when the cohesion law is not fitted (and the three below)
  std::optional<Interval> K3_ci_per_m2;
  std::optional<double> K4;
  std::optional<Interval> K4_ci;
  double c_lim_kPa = 0.0;
  Interval c_lim_bracket_kPa;              // hi +inf (null) when the upper bracket was refused
  std::optional<double> c_lim_tan_phi_mu;  // null when c_lim is a lower bound
  bool c_lim_is_lower_bound = false;
  double tan_phi_mu_max = 0.0;
  std::string friction_law_status, cohesion_law_status, cohesion_law_message;
  PointwiseLaw cohesion_law_pointwise;
  std::size_t tests = 0, tests_not_quasi_static = 0, tests_peak_at_end = 0;
  std::vector<FrictionSet> friction_sets;
  std::vector<TableRow> table_iii;
  std::vector<LawBand> law_bands;  // empty (absent) in records written before the bands
  std::vector<Set> sets;
  // Each specimen's laws alone (CalibrationFit::specimens, every specimen): empty (absent)
  // with one specimen. A law its tests could not fit has null constants and its fit's message
  // (records written before kept only specimens with both laws).
  struct SpecimenLaw {
    std::int64_t seed = 1;
    std::optional<double> K1_deg, K2;       // friction law; null: not fitted
    std::optional<double> K3_per_m, K4;     // cohesion law; null: not fitted
    std::string friction_message, cohesion_message;  // empty when the law was fitted
    bool operator==(const SpecimenLaw&) const = default;
  };
  std::vector<SpecimenLaw> specimen_laws;
  std::vector<TensionTest> tension_tests;  // empty (absent): no tension test in the sweep
  std::optional<TensionLaw> tension_law;   // absent with no tension test
  std::vector<TensionBand> tension_bands;
  std::string commit, settings;
  std::optional<Sweep> sweep;        // from a sweep run here (not from --collect)
  std::optional<JobsSummary> jobs;
  bool operator==(const CalibrationRecord&) const = default;
};

// The writer: JSON, two-space indented, with a final line break. It also writes the texts
// that say how K3 is meant, how the cohesion law and the flags are made (K3_units,
// cohesion_law_method, flag_rule); the reader does not keep them.
std::string calibration_record_text(const CalibrationRecord& record);
// The reader (RecordError naming `source` and the key, or another schema).
CalibrationRecord read_calibration_record(const std::string& text, const std::string& source);
CalibrationRecord load_calibration_record(const std::filesystem::path& file);  // also when unreadable

}  // namespace demla::dem::calibration
