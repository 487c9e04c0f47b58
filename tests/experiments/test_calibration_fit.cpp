// The calibration sweep's tests and fit rules (dem/experiments/src/calibration_fit.cpp) in
// process: the quick sweep's test arguments; the fit of records made on the paper's laws
// recovers them, and its record gives the same laws back (laws_of_record, what the
// comparison's band uses). The command around it: tests/compare/test_cmd_calibrate.cpp.
#include "demla/experiments/calibration_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

using namespace demla::dem;
using namespace demla::dem::calibration;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(CalibrationFit, TheQuickSweepsTestsAreItsMicroSetsAtItsPressures) {
  const Sweep s = calibration_sweep("quick");
  ASSERT_EQ(s.tests(), 27u);
  const std::vector<BiaxialTestRequest> t = sweep_tests(s);
  ASSERT_EQ(t.size(), 27u);
  EXPECT_EQ(t[0].args, (std::vector<std::string>{"biaxial", "--tan-phi-mu", "0.1", "--p-kPa", "50", "--side-m", "0.2",
                                                 "--rate-per-s", "0.2", "--threads", "1"}));
  EXPECT_EQ(t[4].args, (std::vector<std::string>{"biaxial", "--tan-phi-mu", "0.1", "--c-mu-N-per-m", "100",
                                                 "--bond-model", "DF", "--p-kPa", "150", "--side-m", "0.2",
                                                 "--rate-per-s", "0.2", "--threads", "1"}));
  EXPECT_FALSE(t[0].series || t[0].snapshot);
  const Sweep big = calibration_sweep("full", 0.4, 0.1);
  EXPECT_EQ(big.tests(), 130u);
  EXPECT_EQ(big.side_m, 0.4);
  EXPECT_EQ(sweep_settings(big), "sweep full (26 micro sets x 5 pressures = 130 tests), side 0.4 m, rate 0.1 /s, DF bonds, seed 1");
}

TEST(CalibrationFit, TheFineSweepBracketsTheCliffsFrictionWithTwoSpecimensPerSet) {
  const Sweep s = calibration_sweep("fine");
  ASSERT_EQ(s.sets.size(), 25u);
  EXPECT_EQ(s.seeds, (std::vector<std::uint64_t>{1, 2}));
  ASSERT_EQ(s.tests(), 250u);
  EXPECT_EQ(s.sets.front().tan_phi_mu, 0.25);
  EXPECT_EQ(s.sets.back().tan_phi_mu, 0.35);
  const std::vector<BiaxialTestRequest> t = sweep_tests(s);
  ASSERT_EQ(t.size(), 250u);
  // Per set: seed 1 at the five pressures (unnamed: the same job as in any sweep), then seed 2.
  EXPECT_EQ(t[0].args, (std::vector<std::string>{"biaxial", "--tan-phi-mu", "0.25", "--p-kPa", "50", "--side-m", "0.2",
                                                 "--rate-per-s", "0.2", "--threads", "1"}));
  EXPECT_EQ(t[5].args, (std::vector<std::string>{"biaxial", "--tan-phi-mu", "0.25", "--p-kPa", "50", "--side-m", "0.2",
                                                 "--rate-per-s", "0.2", "--threads", "1", "--seed", "2"}));
  EXPECT_EQ(t[10].args[3], "--c-mu-N-per-m");
  EXPECT_EQ(sweep_settings(s), "sweep fine (25 micro sets x 5 pressures x 2 specimens = 250 tests), side 0.2 m, "
                               "rate 0.2 /s, DF bonds, seeds 1, 2, 10 tension tests");
  // Its tension tests: each friction set at c_mu = 400 N/m on both specimens, every option named.
  const std::vector<BiaxialTestRequest> tt = sweep_tension_tests(s);
  ASSERT_EQ(tt.size(), 10u);
  EXPECT_EQ(tt[1].args, (std::vector<std::string>{"tension", "--tan-phi-mu", "0.25", "--c-mu-N-per-m", "400", "--p-kPa", "10",
                                                  "--side-m", "0.2", "--rate-per-s", "0.05", "--seed", "2",
                                                  "--calibration", "paper"}));
  EXPECT_TRUE(sweep_tension_tests(calibration_sweep("full")).empty());
  EXPECT_THROW(calibration_sweep("coarse"), std::invalid_argument);
}

// Records at failure on the paper's laws: sx = p, t = (p sin(phi) + c cos(phi)) / (1 - sin(phi)).
std::vector<SweepTest> paper_tests() {
  std::vector<SweepTest> tests;
  for (double tan : {0.1, 0.2, 0.3})
    for (double c_mu : {0.0, 20.0, 40.0})
      for (double p : {50.0, 150.0, 300.0}) {
        const double phi = (11.2 + 1.90 * std::atan(tan) / kDeg) * kDeg;
        const double c_kPa = c_mu > 0 ? 775.0 * c_mu / std::pow(tan, 0.6) / 1e3 : 0.0;
        const double t = (p * std::sin(phi) + c_kPa * std::cos(phi)) / (1.0 - std::sin(phi));
        BiaxialRecord r;
        r.micro.tan_phi_mu = tan;
        r.micro.c_mu_N_per_m = c_mu;
        r.micro.p_kPa = p;
        r.failure.s_kPa = p + t;
        r.failure.t_kPa = t;
        r.quasi_static.passed = true;
        tests.push_back({r, "synthetic"});
      }
  return tests;
}

// Tension tests in a fit: each one's T / c is its sigma_t over the fitted laws' c of its micro
// set (here the paper's laws, recovered exactly); the peaked ones make the law, which goes
// into the calibration and its record; one that did not peak is listed, not fitted.
TEST(CalibrationFit, TensionTestsGiveTOverCOverTheFitsOwnLaws) {
  // At c_mu = 10 N/m, below the fit's c_lim at every friction (the laws hold there).
  std::vector<TensionResult> tension;
  for (double tan : {0.1, 0.2, 0.3}) {
    const double c_kPa = 775.0 * 10.0 / std::pow(tan, 0.6) / 1e3;
    tension.push_back({tan, 10.0, 1, true, 0.3 * std::pow(tan, -0.4) * c_kPa, "t.json"});
  }
  tension.push_back({0.2, 10.0, 2, false, 1.0, "unpeaked.json"});
  const CalibrationFit f = fit_calibration(paper_tests(), "commit", "settings", {34.0}, tension);
  ASSERT_EQ(f.tension_tests.size(), 4u);
  EXPECT_NEAR(f.tension_tests[0].tension_over_cohesion, 0.3 * std::pow(0.1, -0.4), 1e-9);
  EXPECT_NEAR(f.tension_tests[0].c_Pa, 775.0 * 10.0 / std::pow(0.1, 0.6), 1e-6);
  ASSERT_EQ(f.tension.status, FitStatus::ok) << f.tension.message;
  EXPECT_EQ(f.tension.line.n, 3u);  // the unpeaked one is left out
  EXPECT_NEAR(f.tension.A, 0.3, 1e-9);
  EXPECT_NEAR(f.tension.B, -0.4, 1e-9);
  EXPECT_NEAR(tension_over_cohesion_at(f.calibration, 0.25), 0.3 * std::pow(0.25, -0.4), 1e-9);
  const CalibrationRecord rec = read_calibration_record(calibration_record_text(calibration_record(f)), "rec");
  ASSERT_EQ(rec.tension_tests.size(), 4u);
  EXPECT_FALSE(rec.tension_tests[3].peaked);
  ASSERT_TRUE(rec.tension_law && rec.tension_law->A);
  EXPECT_NEAR(*rec.tension_law->A, 0.3, 1e-9);
  EXPECT_EQ(rec.tension_bands.size(), 5u);
  EXPECT_NE(calibration_table_text(f).find("T / c = 0.3000 tan(phi_mu)^-0.4000"), std::string::npos)
      << calibration_table_text(f);
  // Without tension tests: no law in the calibration, none in the record.
  const CalibrationFit none = fit_calibration(paper_tests(), "commit", "settings");
  EXPECT_TRUE(std::isnan(none.calibration.tension_A));
  EXPECT_FALSE(calibration_record(none).tension_law.has_value());
}

TEST(CalibrationFit, TheFitRecoversThePapersLawsAndItsRecordGivesThemBack) {
  const CalibrationFit f = fit_calibration(paper_tests(), "commit", "settings", {34.0});
  ASSERT_EQ(f.friction.status, FitStatus::ok);
  ASSERT_TRUE(f.cohesion_fitted);
  EXPECT_NEAR(f.friction.K1_deg, 11.2, 1e-9);
  EXPECT_NEAR(f.friction.K2, 1.90, 1e-9);
  EXPECT_NEAR(f.cohesion.K3_per_m, 775.0, 1e-6);
  EXPECT_NEAR(f.cohesion.K4, 0.6, 1e-9);
  EXPECT_EQ(f.sets.size(), 9u);
  EXPECT_EQ(f.band_phi_deg, (std::vector<double>{15, 22, 33, 42, 34}));
  EXPECT_EQ(f.table_iii.size(), 16u);
  // All envelopes parallel: c_lim is a lower bound, the largest c tested.
  EXPECT_TRUE(f.c_lim_is_lower_bound);
  EXPECT_NEAR(f.c_lim_Pa, 775.0 * 40.0 / std::pow(0.3, 0.6), 1e-6);
  // The record's laws are the fit's, bit for bit, also through its text.
  const CalibrationRecord rec = calibration_record(f);
  for (const CalibrationRecord& r : {rec, read_calibration_record(calibration_record_text(rec), "rec")}) {
    const RecordLaws laws = laws_of_record(r);
    EXPECT_EQ(laws.friction.K1_deg, f.friction.K1_deg);
    EXPECT_EQ(laws.friction.K2, f.friction.K2);
    EXPECT_EQ(laws.cohesion.K3_per_m, f.cohesion.K3_per_m);
    EXPECT_EQ(laws.cohesion.K4, f.cohesion.K4);
  }
  EXPECT_EQ(rec.tests, 27u);
  EXPECT_EQ(rec.law_bands.size(), 5u);
  EXPECT_FALSE(rec.sweep.has_value());
}

}  // namespace
