#pragma once
// What one biaxial test writes, each file with its one writer and one reader here:
//   - the record (schema demla.biaxial/1, conventions in record.hpp): the JSON object
//     `demla biaxial --json` prints, --result FILE and --out DIR/biaxial.json write, and the
//     calibration sweep and its studies read back;
//   - the series (series.csv): one row per read-out of the loading stage;
//   - the snapshot at the peak of t (--snapshot-at-peak): the discs and every bond formed;
//   - the gnuplot scripts of the figures t-ed and ev-ed (--out DIR).
// Units are in the key names (kPa, m, s, N per m for the contact cohesion c_mu: c_mu_N_per_m).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "demla/experiments/biaxial.hpp"
#include "demla/experiments/record.hpp"

namespace demla::dem {

inline constexpr const char* kBiaxialRecordSchema = "demla.biaxial/1";

// The record of one test; the members are its keys (one struct per JSON object).
struct BiaxialRecord {
  struct Micro {
    double tan_phi_mu = 0.0;
    double c_mu_N_per_m = 0.0;          // c_mu, N per m (0 when unbonded)
    std::string bond_model = "none";  // DF, FF, DD or none
    double p_kPa = 0.0;               // confining pressure
    double k_N_per_m = 0.0;           // k = kn = ks
    double damping_alpha = 0.0;
    bool free_rotation = false;
    std::optional<double> dt_s;       // the time step when given (--dt-s); null otherwise
    bool operator==(const Micro&) const = default;
  } micro;
  struct Specimen {
    std::uint32_t discs = 0;
    double porosity = 0.0, side_m = 0.0, r_min_m = 0.0, r_max_m = 0.0;
    std::uint64_t seed = 0, generation_steps = 0;
    bool generation_final_reached = false;  // the expansion's final equilibration
    double generation_unbalanced_force_ratio = 0.0, generation_mean_wall_stress_kPa = 0.0;
    bool operator==(const Specimen&) const = default;
  } specimen;
  struct Isotropic {
    bool reached = false;
    std::uint64_t steps = 0;
    double time_s = 0.0;  // at its end (the reference box)
    std::string message;
    double height_m = 0.0, width_m = 0.0;  // the reference box
    bool operator==(const Isotropic&) const = default;
  } isotropic;
  struct Loading {
    std::string status;  // to_string(RunStatus)
    std::string message;
    bool reached_ed_max = false;
    std::uint64_t steps = 0;
    double time_s = 0.0;        // simulated time from its first record to its last
    std::uint64_t records = 0;  // rows of the series
    std::uint32_t bonds_formed = 0;
    double rate_per_s = 0.0, ed_max = 0.0;
    bool operator==(const Loading&) const = default;
  } loading;
  struct Failure {  // the peak of t (BiaxialResult)
    double s_kPa = 0.0, t_kPa = 0.0, ed = 0.0, ev = 0.0, phi_deg = 0.0;
    bool peak_at_end = false;
    std::uint64_t peak_index = 0;  // its row in the series
    double drop_after_peak_rel = 0.0;
    bool operator==(const Failure&) const = default;
  } failure;
  struct QuasiStatic {  // QuasiStaticCheck and its limits
    double inertial_number_max = 0.0, limit = 0.0;
    double unbalanced_force_ratio_mean = 0.0, unbalanced_force_ratio_max = 0.0, unbalanced_force_ratio_limit = 0.0;
    double wall_difference_x = 0.0, wall_difference_y = 0.0, wall_difference_limit = 0.0;  // means
    bool passed = false;
    std::string summary;
    bool operator==(const QuasiStatic&) const = default;
  } quasi_static;
  std::uint64_t steps = 0;   // generation + isotropic + loading
  double wall_time_s = 0.0;
  bool operator==(const BiaxialRecord&) const = default;
};

// The record of a finished test (t.spec: what its scene describes); dt_s as given.
BiaxialRecord make_biaxial_record(const BiaxialTest& t, double wall_time_s, std::optional<double> dt_s = std::nullopt);

// The writer: the record as JSON, two-space indented, with a final line break.
std::string biaxial_record_text(const BiaxialRecord& record);
// The reader (RecordError naming `source` and the key, or another schema).
BiaxialRecord read_biaxial_record(const std::string& text, const std::string& source);
BiaxialRecord load_biaxial_record(const std::filesystem::path& file);  // RecordError also when unreadable

// The record as the table `demla biaxial` prints: micro parameters, specimen, phases, the peak
// and the quasi-static check.
std::string biaxial_record_table(const BiaxialRecord& record);

// ---- The series: series.csv ---------------------------------------------------------------
// Columns step,time_s,ed,ev,s_kPa,t_kPa,sx_kPa,sy_kPa,inertial_number,unbalanced_force_ratio,
// bonds_intact,bonds_broken_tension,bonds_broken_shear,max_overlap_over_diameter, one row per
// read-out of the loading stage (17 significant digits).
std::string biaxial_series_csv(const BiaxialResult& loading);

// The columns of a series the studies use, found by their header names (others ignored).
struct BiaxialSeries {
  std::vector<double> ed, ev, s_kPa, t_kPa, overlap;  // overlap: max_overlap_over_diameter
  std::vector<double> intact, tension, shear;        // bond counts
};
// RecordError naming the file: missing, a column missing, a short row, no rows.
BiaxialSeries load_biaxial_series(const std::filesystem::path& file);

// ---- The snapshot at the peak of t --------------------------------------------------------
// The discs and the bond network at the record of the peak (the paper's figure 11). The
// stages keep no states, so the scene is run again with its loading stage stopped after as
// many steps as the peak is from the stage's start (the same steps give the same state); a
// rerun that does not end at the peak's step with its bond counts, or a peak at the first
// record, throws std::runtime_error. Every bond formed is a row, intact or broken.
// CSV: a '#' line, then "kind,id,x_m,y_m,r_m,id_j,x_j_m,y_j_m,state": kind "disc" (id, centre,
// radius; the rest empty) or "bond" (disc i: id, centre, radius; disc j: id, centre; state
// intact|tension|shear).
std::string biaxial_peak_snapshot_csv(const Scene& scene, const BiaxialTest& t);

struct BiaxialSnapshot {
  struct Disc {
    double x_m = 0.0, y_m = 0.0, r_m = 0.0;
  };
  struct Bond {
    double x_m = 0.0, y_m = 0.0, x_j_m = 0.0, y_j_m = 0.0;  // the centres of its two discs
    BondState state = BondState::intact;                    // intact, broken_tension, broken_shear
  };
  std::vector<Disc> discs;
  std::vector<Bond> bonds;
};
// RecordError naming the file when it is missing or a row is not a disc or bond row.
BiaxialSnapshot load_biaxial_snapshot(const std::filesystem::path& file);

// ---- The figures --------------------------------------------------------------------------
// Writes dir/biaxial.gp (t or ev against ed from series.csv, titled with the record's micro
// parameters and peak) and dir/biaxial_render.gp (renders both to PNG and SVG); returns the
// render script's name, to run with gnuplot in dir.
std::string write_biaxial_figure_scripts(const std::filesystem::path& dir, const BiaxialRecord& record);

// ---- The output folder (--out DIR) --------------------------------------------------------
// The files it holds (a caller removes them before a run, so nothing of an earlier one stays).
std::span<const char* const> biaxial_output_files();
// Writes dir/biaxial.json (record_text: biaxial_record_text(record)), dir/series.csv (of
// `loading`) atomically and the figure scripts; returns the render script's name.
std::string write_biaxial_outputs(const std::filesystem::path& dir, const std::string& record_text,
                                  const BiaxialRecord& record, const BiaxialResult& loading);

}  // namespace demla::dem
