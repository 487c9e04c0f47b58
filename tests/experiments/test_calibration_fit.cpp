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
  const Sweep s = calibration_sweep(true);
  ASSERT_EQ(s.tests(), 27u);
  const std::vector<BiaxialTestRequest> t = sweep_tests(s);
  ASSERT_EQ(t.size(), 27u);
  EXPECT_EQ(t[0].args, (std::vector<std::string>{"biaxial", "--tan-phi-mu", "0.1", "--p-kPa", "50", "--side-m", "0.2",
                                                 "--rate-per-s", "0.2", "--threads", "1"}));
  EXPECT_EQ(t[4].args, (std::vector<std::string>{"biaxial", "--tan-phi-mu", "0.1", "--c-mu-N-per-m", "100",
                                                 "--bond-model", "DF", "--p-kPa", "150", "--side-m", "0.2",
                                                 "--rate-per-s", "0.2", "--threads", "1"}));
  EXPECT_FALSE(t[0].series || t[0].snapshot);
  const Sweep big = calibration_sweep(false, 0.4, 0.1);
  EXPECT_EQ(big.tests(), 130u);
  EXPECT_EQ(big.side_m, 0.4);
  EXPECT_EQ(sweep_settings(big), "sweep full (26 micro sets x 5 pressures = 130 tests), side 0.4 m, rate 0.1 /s, DF bonds, seed 1");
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
