#pragma once
// The paper's side studies (Utili & Nova 2008, sections 3-4) and the convergence checks of the
// calibration sweep, each a set of independent biaxial tests (`demla calibrate --study NAME`):
// stiffness (k against Table I and figure 5), kp (the K/p similarity, figure 6), bond-models
// (DD, DF, FF and unbonded, figures 11-12, and the fixed-network estimate, calibration.hpp),
// rotation (free against locked), rate (r, r/2, r/4), size (sides L and 2L) and
// friction-stiffness (the friction law at three k). What each runs and compares:
// docs/guide/calibration.md, "Side studies". Every test writes its record and series (and,
// where a study draws the specimen, its snapshot at the peak: biaxial_record.hpp); write_study
// reads them and writes the study's files.
#include <filesystem>
#include <string>
#include <vector>

#include "demla/experiments/calibration_fit.hpp"

namespace demla::dem::calibration {

// "stiffness", "kp", "bond-models", "rotation", "rate", "size", "friction-stiffness".
const std::vector<std::string>& study_names();

// What a study is run with; 0 keeps the study's own value.
struct StudySettings {
  std::string name;         // one of study_names()
  double side_m = 0.0;      // the specimen side (the size study: the smaller one)
  double rate_per_s = 0.0;  // the base loading rate
  double ed_max = 0.0;      // the ed at which loading stops
};

// One biaxial test of a study: the options of `demla biaxial` it runs with.
struct StudyTest {
  std::string label;  // names it in tables and figure keys
  double tan_phi_mu = 0.2;
  double c_mu_N_per_m = 0.0;  // c_mu, N per m
  std::string bond_model = "none";
  double p_kPa = 500.0;
  double k_kN_per_m = 5.0e4;
  bool free_rotation = false;
  double damping = 0.05;
  double rate_per_s = 0.2;
  double ed_max = 0.1;
  double side_m = 0.2;
  int seed = 1;
  bool snapshot = false;  // --snapshot-at-peak (figure 11)
  double dt_s = 0.0;      // --dt-s of the loading phase; 0 = the default (safety x critical)
  bool extra = false;     // not part of the study's pattern (the rotation study's frictionless variants)
};

struct Study {
  std::string name;
  std::string title;
  std::vector<StudyTest> tests;
  std::string note;  // the choices made (rates, ranges), printed under the table
};

// The study of that name; std::invalid_argument naming --study for an unknown one.
Study make_study(const StudySettings& settings);

// A test's `demla biaxial` options from "biaxial" on, every one explicit (17 significant digits).
std::vector<std::string> biaxial_args(const StudyTest& test);
// The study's tests in order: each writes its series, and its snapshot when asked.
std::vector<BiaxialTestRequest> study_tests(const Study& study);

struct StudyOutput {
  std::string text;           // the table (also study.txt)
  std::string json_text;      // the JSON object (also study.json)
  std::string render_script;  // the gnuplot script drawing the figures in dir ("" when none)
};
// Reads the tests' files (files[k] of study.tests[k]; a missing record is an error naming it
// in results_dir), analyses them and writes in dir: study.txt, study.json, one curve_K.dat
// per test, the figures' data and gnuplot scripts. jobs: how the tests ran (none when collected).
StudyOutput write_study(const Study& study, const std::vector<BiaxialTestFiles>& files, const std::filesystem::path& dir,
                        const std::filesystem::path& results_dir, const JobsSummary* jobs);

}  // namespace demla::dem::calibration
