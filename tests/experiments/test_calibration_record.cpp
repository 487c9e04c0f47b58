// The record of a calibration fit (dem/experiments/src/calibration_record.cpp): writer and
// reader against each other (every key; the keys that are null when a law is not fitted;
// infinite brackets and intervals), its schema (another version refused naming it), and the
// shipped data/calibration/demla.json, written before the schema key and the law bands.
#include "demla/experiments/calibration_record.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include <fstream>
#include <limits>
#include <string>

#include "demla/experiments/calibration_fit.hpp"

using namespace demla::dem;
using namespace demla::dem::calibration;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A record with a distinct value in every key, the optional ones given.
CalibrationRecord full_record() {
  CalibrationRecord r;
  r.K1_deg = 7.5;
  r.K1_ci_deg = {6.9, 8.1};
  r.K2 = 1.6;
  r.K2_ci = {1.5, 1.7};
  r.K3_per_m2 = 223.7;
  r.K3_ci_per_m2 = Interval{179.6, 278.7};
  r.K4 = 0.34;
  r.K4_ci = Interval{0.23, 0.45};
  r.c_lim_kPa = 81.25;
  r.c_lim_bracket_kPa = {81.25, 150.5};
  r.c_lim_tan_phi_mu = 0.04;
  r.c_lim_is_lower_bound = false;
  r.tan_phi_mu_max = 0.4;
  r.friction_law_status = "ok";
  r.cohesion_law_status = "ok";
  r.cohesion_law_message = "";
  r.cohesion_law_pointwise = {"ok", "", 230.5, {200.0, 260.0}, 0.4, {0.3, 0.5}, 18};
  r.tests = 6;
  r.tests_not_quasi_static = 2;
  r.tests_peak_at_end = 1;
  r.friction_sets.push_back({0.04, "ok", 81.25, 150.5, {0.0, 1.5, 2.5}, CalibrationRecord::Slope{808.0, {700.0, 900.0}, 3.5, 3}});
  r.friction_sets.push_back({0.2, "all_parallel", 400.0, 0.0, {0.0, 0.5}, std::nullopt});
  r.table_iii.push_back({33.0, 100.0, "ok", 16.0, 0.2867, 120.5, 121.5, 11.0, 49.0, 11.47, 49.5});
  r.table_iii.push_back({42.0, 200.0, "cohesion_above_c_lim", 21.0, 0.38, std::nullopt, 300.25, 17.0, 120.0, 16.2, 97.0});
  r.law_bands.push_back({34.0, 0.3021, {32.42, 35.58}, 335.5, {280.5, 401.25}, {-0.164, 0.196}});
  CalibrationRecord::Set s;
  s.tan_phi_mu = 0.04;
  s.c_mu_N_per_m = 25.0;
  s.envelope_status = "ok";
  s.phi_deg = 9.5;
  s.phi_ci_deg = {8.5, 10.5};
  s.c_kPa = 20.25;
  s.c_ci_kPa = {15.0, 25.5};
  s.not_quasi_static = 2;
  s.peak_at_end = 1;
  s.phi_qs_deg = 9.75;
  s.c_qs_kPa = 19.5;
  s.in_cohesion_law = true;
  s.failure_points.push_back({50.0, 80.5, 30.25, 22.0, false, true, 7.2e-4, 1081, 3.5});
  s.failure_points.push_back({150.0, 200.5, 50.25, 14.5, true, false, 1.5e-3, 1079, 4.25});
  r.sets.push_back(s);
  r.specimen_laws.push_back({1, 10.5, 1.375, 150.5, 0.4875, "", ""});
  r.specimen_laws.push_back({2, 11.25, 1.25, 140.0, 0.4125, "", ""});
  r.specimen_laws.push_back({3, 12.5, 1.125, std::nullopt, std::nullopt, "", "no positive slope"});
  r.tension_tests.push_back({0.1, 100.0, 2, true, 30.5, 35.25, 0.865});
  r.tension_tests.push_back({0.1, 100.0, 1, false, 12.5, std::nullopt, std::nullopt});
  r.tension_law = CalibrationRecord::TensionLaw{"ok", "", 0.55, -0.5};
  r.tension_bands.push_back({34.0, 0.3021, 0.875, {0.80, 0.95}});
  r.commit = "abc1234";
  r.settings = "sweep quick (9 micro sets x 3 pressures = 27 tests)";
  r.sweep = Sweep{{{0.1, 0.0}, {0.1, 100.0}}, {50.0, 150.0, 300.0}, {1, 2}, {{0.1, 100.0}}, {{0.1, 0.0}}, {50.0, 300.0}, {3, 4}, 0.2, 0.2, "quick"};
  r.jobs = JobsSummary{27, 3, 24, 0, 190.5, 2};
  return r;
}

std::string message_of(const std::string& text, const std::string& source) {
  try {
    (void)read_calibration_record(text, source);
  } catch (const RecordError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no RecordError";
  return {};
}

TEST(CalibrationRecord, WriteThenReadGivesTheSameRecord) {
  const CalibrationRecord r = full_record();
  const std::string text = calibration_record_text(r);
  EXPECT_NE(text.find("\"schema\": \"demla.calibrate/1\""), std::string::npos);
  EXPECT_EQ(read_calibration_record(text, "calibration.json"), r);
}

// Without a cohesion law (its keys null), c_lim a lower bound, an upper bracket refused
// (+inf), intervals of a fit without a degree of freedom (the whole line), the pointwise law
// refused (a message, no values), collected (no sweep, no jobs).
TEST(CalibrationRecord, NullsAndInfinitiesReadBackAsWritten) {
  CalibrationRecord r = full_record();
  r.K3_per_m2.reset();
  r.K3_ci_per_m2.reset();
  r.K4.reset();
  r.K4_ci.reset();
  r.c_lim_tan_phi_mu.reset();
  r.c_lim_is_lower_bound = true;
  r.c_lim_bracket_kPa = {81.25, kInf};
  r.K1_ci_deg = {-kInf, kInf};
  r.cohesion_law_status = "too_few_points";
  r.cohesion_law_message = "fewer than 2 points";
  r.cohesion_law_pointwise = {"too_few_points", "fewer than 2 points", 0.0, {}, 0.0, {}, 0};
  r.friction_sets[0].c_first_nonparallel_kPa = kInf;
  r.friction_sets[0].z = {0.0, kInf};
  r.sets[0].phi_qs_deg.reset();
  r.sets[0].c_qs_kPa.reset();
  r.table_iii[0].c_mu_N_per_m.reset();
  r.table_iii[0].c_mu_extrapolated_N_per_m.reset();
  r.sweep.reset();
  r.jobs.reset();
  const std::string text = calibration_record_text(r);
  EXPECT_NE(text.find("\"K3_per_m2\": null"), std::string::npos);
  EXPECT_NE(text.find("\"c_first_nonparallel_kPa\": null"), std::string::npos);
  EXPECT_EQ(text.find("\"sweep\""), std::string::npos);
  EXPECT_EQ(read_calibration_record(text, "calibration.json"), r);
}

TEST(CalibrationRecord, AnotherSchemaIsRefusedNamingIt) {
  std::string text = calibration_record_text(full_record());
  text.replace(text.find("demla.calibrate/1"), 17, "demla.calibrate/7");
  const std::string m = message_of(text, "out/calibration.json");
  EXPECT_NE(m.find("out/calibration.json"), std::string::npos) << m;
  EXPECT_NE(m.find("'demla.calibrate/7'"), std::string::npos) << m;
  // A biaxial record is not a calibration record; a missing key is named.
  EXPECT_NE(message_of("{\"command\": \"biaxial\"}", "r.json").find("key 'command'"), std::string::npos);
  std::string no_k2 = calibration_record_text(full_record());
  no_k2.replace(no_k2.find("\"K2\": 1.6,"), 10, "");
  EXPECT_NE(message_of(no_k2, "c.json").find("key 'K2' missing"), std::string::npos);
}

// The shipped fit (no schema key, no law bands: written before both) reads, and the laws
// refitted from it are the shipped calibration file's.
TEST(CalibrationRecord, TheShippedFitReadsAndItsLawsAreTheCalibrationFiles) {
  const std::string dir = DEMLA_SOURCE_DIR "/data/calibration/";
  const CalibrationRecord r = load_calibration_record(dir + "demla.json");
  EXPECT_TRUE(r.law_bands.empty());
  EXPECT_FALSE(r.sets.empty());
  const Calibration file = load_calibration_file(dir + "demla.txt");
  const RecordLaws laws = laws_of_record(r);
  ASSERT_EQ(laws.friction.status, FitStatus::ok);
  ASSERT_EQ(laws.cohesion.status, FitStatus::ok);
  EXPECT_NEAR(laws.friction.K1_deg, file.K1_deg, 1e-9 * std::abs(file.K1_deg));
  EXPECT_NEAR(laws.friction.K2, file.K2, 1e-9 * file.K2);
  EXPECT_NEAR(laws.cohesion.K3_per_m, file.K3_per_m, 1e-9 * file.K3_per_m);
  EXPECT_NEAR(laws.cohesion.K4, file.K4, 1e-9 * file.K4);
  EXPECT_EQ(*r.K3_per_m2, file.K3_per_m);
  // Written again and read back: the same record.
  EXPECT_EQ(read_calibration_record(calibration_record_text(r), "again"), r);
}

}  // namespace

// The sets' contact cohesion is c_mu_N_per_m; a record of the version before (c_mu_N) reads
// the same. (Table III's rows, the objects with paper_* keys, had c_mu_N_per_m already.)
TEST(CalibrationRecord, ARecordWithTheOldCohesionKeyReadsTheSame) {
  // A record of that time had no tension tests (they came later, under the new key only).
  CalibrationRecord r = full_record();
  r.tension_tests.clear();
  r.specimen_laws.clear();
  r.tension_law.reset();
  r.tension_bands.clear();
  r.sweep->tension_sets.clear();
  r.sweep->spread_sets.clear();
  r.sweep->spread_p_kPa.clear();
  r.sweep->spread_seeds.clear();
  const std::string text = calibration_record_text(r);
  // Object by object (the text from one '{' to the next): c_mu_N_per_m -> c_mu_N but in rows.
  std::string old;
  std::size_t renamed = 0;
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t next = std::min(text.find('{', at + 1), text.size());
    std::string chunk = text.substr(at, next - at);
    const std::size_t k = chunk.find("\"c_mu_N_per_m\"");
    if (k != std::string::npos && chunk.find("\"paper_") == std::string::npos) {
      chunk.replace(k, 14, "\"c_mu_N\"");
      ++renamed;
    }
    old += chunk;
    at = next;
  }
  ASSERT_GE(renamed, r.sets.size()) << text;
  EXPECT_EQ(read_calibration_record(old, "old.json"), r);
}
