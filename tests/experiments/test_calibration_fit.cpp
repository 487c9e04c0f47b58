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
  // 250 tests on two specimens, then 14 more specimens (seeds 3-16) on tan 0.275 and 0.325,
  // unbonded and at c_mu 400, at 50, 200 and 500 kPa: 168.
  ASSERT_EQ(s.tests(), 418u);
  EXPECT_EQ(s.sets.front().tan_phi_mu, 0.25);
  EXPECT_EQ(s.sets.back().tan_phi_mu, 0.35);
  const std::vector<BiaxialTestRequest> t = sweep_tests(s);
  ASSERT_EQ(t.size(), 418u);
  EXPECT_EQ(t[250].args, (std::vector<std::string>{"biaxial", "--tan-phi-mu", "0.275", "--p-kPa", "50", "--side-m", "0.2",
                                                   "--rate-per-s", "0.2", "--threads", "1", "--seed", "3"}));
  EXPECT_EQ(t.back().args, (std::vector<std::string>{"biaxial", "--tan-phi-mu", "0.325", "--c-mu-N-per-m", "400",
                                                     "--bond-model", "DF", "--p-kPa", "500", "--side-m", "0.2",
                                                     "--rate-per-s", "0.2", "--threads", "1", "--seed", "16"}));
  // Per set: seed 1 at the five pressures (unnamed: the same job as in any sweep), then seed 2.
  EXPECT_EQ(t[0].args, (std::vector<std::string>{"biaxial", "--tan-phi-mu", "0.25", "--p-kPa", "50", "--side-m", "0.2",
                                                 "--rate-per-s", "0.2", "--threads", "1"}));
  EXPECT_EQ(t[5].args, (std::vector<std::string>{"biaxial", "--tan-phi-mu", "0.25", "--p-kPa", "50", "--side-m", "0.2",
                                                 "--rate-per-s", "0.2", "--threads", "1", "--seed", "2"}));
  EXPECT_EQ(t[10].args[3], "--c-mu-N-per-m");
  EXPECT_EQ(sweep_settings(s), "sweep fine (25 micro sets x 5 pressures x 2 specimens + 4 micro sets x 3 pressures x "
                               "14 more specimens (seeds 3-16) = 418 tests), side 0.2 m, rate 0.2 /s, DF bonds, seeds "
                               "1, 2, 10 tension tests");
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
// (K1, K3 of the paper's laws, or others: a second specimen's; its generation seed.)
std::vector<SweepTest> paper_tests(double K1_deg = 11.2, double K3 = 775.0, std::uint64_t seed = 1) {
  std::vector<SweepTest> tests;
  for (double tan : {0.1, 0.2, 0.3})
    for (double c_mu : {0.0, 20.0, 40.0})
      for (double p : {50.0, 150.0, 300.0}) {
        const double phi = (K1_deg + 1.90 * std::atan(tan) / kDeg) * kDeg;
        const double c_kPa = c_mu > 0 ? K3 * c_mu / std::pow(tan, 0.6) / 1e3 : 0.0;
        const double t = (p * std::sin(phi) + c_kPa * std::cos(phi)) / (1.0 - std::sin(phi));
        BiaxialRecord r;
        r.micro.tan_phi_mu = tan;
        r.micro.c_mu_N_per_m = c_mu;
        r.micro.p_kPa = p;
        r.failure.s_kPa = p + t;
        r.failure.t_kPa = t;
        r.quasi_static.passed = true;
        r.specimen.seed = seed;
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

// Two specimens (seeds 1 and 2) whose laws differ (the second's K1 one degree higher, its K3
// 20 % higher): the fit gives each specimen's laws back exactly, and at a friction their
// spread as a band on the mean, mean +- t(0.975, 1 dof) sd / sqrt 2 = mean +- 12.706 |a - b| / 2;
// the record keeps the specimens' laws. One specimen: none.
TEST(CalibrationFit, EachSpecimensLawsAndTheirSpread) {
  std::vector<SweepTest> tests = paper_tests();
  for (const SweepTest& t : paper_tests(12.2, 1.2 * 775.0, 2)) tests.push_back(t);
  const CalibrationFit f = fit_calibration(tests, "commit", "settings", {34.0});
  ASSERT_EQ(f.specimens.size(), 2u);
  EXPECT_EQ(f.specimens[0].seed, 1u);
  EXPECT_NEAR(f.specimens[0].friction.K1_deg, 11.2, 1e-9);
  EXPECT_NEAR(f.specimens[1].friction.K1_deg, 12.2, 1e-9);
  EXPECT_NEAR(f.specimens[0].cohesion.K3_per_m, 775.0, 1e-6);
  EXPECT_NEAR(f.specimens[1].cohesion.K3_per_m, 930.0, 1e-6);
  const std::vector<LawBandRow> rows = law_band_rows(f);
  const LawBandRow& r34 = rows.back();
  ASSERT_EQ(r34.phi_deg, 34.0);
  const double t = 12.706204736174707;  // Student t, 1 dof, 95 % two-sided
  const double phi1 = 11.2 + 1.90 * std::atan(r34.tan_phi_mu) / kDeg, phi2 = phi1 + 1.0;
  EXPECT_NEAR(r34.phi_specimens.value, (phi1 + phi2) / 2, 1e-9);
  EXPECT_NEAR(r34.phi_specimens.hi - r34.phi_specimens.value, t * 0.5, 1e-6);
  const double c1 = 775.0 / std::pow(r34.tan_phi_mu, 0.6), c2 = 1.2 * c1;
  EXPECT_NEAR(r34.c_per_c_mu_specimens.value, (c1 + c2) / 2, 1e-6);
  EXPECT_NEAR(r34.c_per_c_mu_specimens.hi - r34.c_per_c_mu_specimens.value, t * (c2 - c1) / 2, 1e-5);
  const CalibrationRecord rec = read_calibration_record(calibration_record_text(calibration_record(f)), "rec");
  ASSERT_EQ(rec.specimen_laws.size(), 2u);
  EXPECT_EQ(rec.specimen_laws[1].seed, 2);
  EXPECT_NEAR(rec.specimen_laws[1].K3_per_m.value_or(0.0), 930.0, 1e-6);
  EXPECT_NE(calibration_table_text(f).find("each specimen's laws alone (2 specimens)"), std::string::npos);
  EXPECT_TRUE(fit_calibration(paper_tests(), "commit", "settings").specimens.empty());
  EXPECT_TRUE(std::isnan(specimen_band({1.0}).value));
}

// A specimen whose cohesion law cannot be fitted (seed 3: its bonds add no cohesion, so no
// positive slope) is left out of the cohesion spread alone: c per c_mu's band is seeds 1 and
// 2's, phi's is all three's; the counts say so, the record keeps seed 3 with its friction law,
// a null cohesion law and the fit's message, and the table names it.
TEST(CalibrationFit, ASpecimenWithoutALawIsLeftOutOfThatLawsSpreadAlone) {
  std::vector<SweepTest> tests = paper_tests();
  for (const SweepTest& t : paper_tests(12.2, 1.2 * 775.0, 2)) tests.push_back(t);
  for (const SweepTest& t : paper_tests(13.2, 0.0, 3)) tests.push_back(t);
  const CalibrationFit f = fit_calibration(tests, "commit", "settings", {34.0});
  ASSERT_EQ(f.specimens.size(), 3u);
  ASSERT_EQ(f.specimens[2].friction.status, FitStatus::ok);
  ASSERT_NE(f.specimens[2].cohesion.status, FitStatus::ok);
  const LawBandRow& r34 = law_band_rows(f).back();
  ASSERT_EQ(r34.phi_deg, 34.0);
  EXPECT_EQ(r34.phi_specimens_n, 3u);
  EXPECT_EQ(r34.c_per_c_mu_specimens_n, 2u);
  const double t1 = 12.706204736174707, t2 = 4.302652729911275;  // Student t, 1 and 2 dof, 95 %
  const double phi1 = 11.2 + 1.90 * std::atan(r34.tan_phi_mu) / kDeg;
  EXPECT_NEAR(r34.phi_specimens.value, phi1 + 1.0, 1e-9);  // phi1, phi1 + 1, phi1 + 2
  EXPECT_NEAR(r34.phi_specimens.hi - r34.phi_specimens.value, t2 * 1.0 / std::sqrt(3.0), 1e-6);
  const double c1 = 775.0 / std::pow(r34.tan_phi_mu, 0.6), c2 = 1.2 * c1;
  EXPECT_NEAR(r34.c_per_c_mu_specimens.value, (c1 + c2) / 2, 1e-6);
  EXPECT_NEAR(r34.c_per_c_mu_specimens.hi - r34.c_per_c_mu_specimens.value, t1 * (c2 - c1) / 2, 1e-5);
  const CalibrationRecord rec = read_calibration_record(calibration_record_text(calibration_record(f)), "rec");
  ASSERT_EQ(rec.specimen_laws.size(), 3u);
  EXPECT_EQ(rec.specimen_laws[2].seed, 3);
  ASSERT_TRUE(rec.specimen_laws[2].K1_deg.has_value());
  EXPECT_NEAR(*rec.specimen_laws[2].K1_deg, 13.2, 1e-9);
  EXPECT_FALSE(rec.specimen_laws[2].K3_per_m.has_value());
  EXPECT_FALSE(rec.specimen_laws[2].K4.has_value());
  EXPECT_EQ(rec.specimen_laws[2].cohesion_message, f.specimens[2].cohesion.message);
  EXPECT_FALSE(rec.specimen_laws[2].cohesion_message.empty());
  EXPECT_TRUE(rec.specimen_laws[2].friction_message.empty());
  // The record's laws give the same spread as the fit's.
  const SpecimenSpread sp = specimen_spread(rec.specimen_laws, r34.tan_phi_mu);
  EXPECT_EQ(sp.phi_n, 3u);
  EXPECT_EQ(sp.c_per_c_mu_n, 2u);
  EXPECT_NEAR(sp.c_per_c_mu.value, r34.c_per_c_mu_specimens.value, 1e-9);
  const std::string table = calibration_table_text(f);
  EXPECT_NE(table.find("seed 3: phi = 13.200 + 1.9000 phi_mu, no cohesion law ("), std::string::npos) << table;
  EXPECT_NE(table.find("phi over 3 specimens, c / c_mu over 2"), std::string::npos) << table;
}

// Each specimen's laws come from the tests every specimen shares: a third specimen with only
// the friction sets 0.1 and 0.3 (unbonded and c_mu 40, two pressures) restricts the first two to
// those too. Seed 1's other tests lie on laws 3 degrees and 50 % off: fitted on all its tests,
// its K1 would move; on the shared ones it is 11.2 exactly.
TEST(CalibrationFit, EachSpecimensLawsUseTheTestsEverySpecimenShares) {
  std::vector<SweepTest> tests;
  const std::vector<SweepTest> on_law = paper_tests(), off_law = paper_tests(14.2, 1.5 * 775.0);
  for (std::size_t k = 0; k < on_law.size(); ++k) tests.push_back(on_law[k].record.micro.tan_phi_mu == 0.2 ? off_law[k] : on_law[k]);
  for (const SweepTest& t : paper_tests(12.2, 1.2 * 775.0, 2)) tests.push_back(t);
  for (const SweepTest& t : paper_tests(10.2, 0.9 * 775.0, 3))
    if (t.record.micro.tan_phi_mu != 0.2 && t.record.micro.c_mu_N_per_m != 20.0 && t.record.micro.p_kPa != 150.0)
      tests.push_back(t);
  const CalibrationFit f = fit_calibration(tests, "commit", "settings", {34.0});
  ASSERT_EQ(f.specimens.size(), 3u);
  const double K1[] = {11.2, 12.2, 10.2}, K3[] = {775.0, 930.0, 697.5};
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(f.specimens[k].seed, k + 1);
    EXPECT_NEAR(f.specimens[k].friction.K1_deg, K1[k], 1e-9);
    EXPECT_NEAR(f.specimens[k].friction.K2, 1.90, 1e-9);
    EXPECT_NEAR(f.specimens[k].cohesion.K3_per_m, K3[k], 1e-6);
  }
  // The sweep that runs such a design: the fine one's 14 more specimens, in its tests and record.
  const Sweep s = calibration_sweep("fine");
  EXPECT_EQ(s.spread_seeds.size(), 14u);
  const CalibrationRecord rec = read_calibration_record(calibration_record_text(calibration_record(f, &s)), "rec");
  ASSERT_TRUE(rec.sweep);
  EXPECT_EQ(*rec.sweep, s);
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
