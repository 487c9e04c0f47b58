#pragma once
// The record of one direct tension test (schema demla.tension/1, conventions in record.hpp):
// the JSON object `demla tension --json` prints and `--result FILE` writes, that the
// calibration sweep reads back (calibration_fit.hpp, load_tension_results). One writer, one
// reader; the members are its keys. Units in the key names (kPa, m, N per m for c_mu, t_mu).
#include <cstdint>
#include <optional>
#include <string>

#include "demla/experiments/calibration.hpp"
#include "demla/experiments/tension.hpp"

namespace demla::dem {

inline constexpr const char* kTensionRecordSchema = "demla.tension/1";

struct TensionTestRecord {
  struct Specimen {
    double side_m = 0.0;
    std::int64_t seed = 1;
    double p_kPa = 0.0;  // the isotropic pressure before bonding
    bool operator==(const Specimen&) const = default;
  } specimen;
  double tan_phi_mu = 0.0;
  double c_mu_N_per_m = 0.0;
  double t_mu_N_per_m = 0.0;      // the bonds' tensile strength
  double mean_diameter_m = 0.0;
  std::uint64_t bonds_formed = 0;
  bool isotropic_reached = false;
  double sigma_t_kPa = 0.0;       // the peak stress on the top grip, tension positive
  double strain_at_peak = 0.0;
  bool peaked = false;
  std::string message;
  std::uint64_t steps = 0;
  double wall_time_s = 0.0;       // isotropic stage and pull
  std::string calibration;        // "paper" or the file whose cohesion law maps c_mu to c
  // c of (tan_phi_mu, c_mu) by that calibration and sigma_t / c; null when it does not map.
  std::optional<double> cohesion_kPa, tension_over_cohesion;
  bool operator==(const TensionTestRecord&) const = default;
};

// The record of a test run from `spec`, its c mapped through `cal` (named calibration_name).
TensionTestRecord tension_record(const TensionSpec& spec, const TensionTest& test, const calibration::Calibration& cal,
                             const std::string& calibration_name);

std::string tension_record_text(const TensionTestRecord& record);
// Throws RecordError naming `source` and the key (a missing key, a wrong type, another command
// or schema).
TensionTestRecord read_tension_record(const std::string& text, const std::string& source);
// Whether a record's text is a tension record (its "command" is "tension"): to tell the tension
// results of a folder from the biaxial ones without reading them twice.
bool is_tension_record_text(const std::string& text);

}  // namespace demla::dem
