// The comparison's pieces (compare/src/comparison.cpp): SHA-256 against FIPS 180-4's
// vectors and sha256sum, the run's cache key (changes with every input that changes the
// numbers, not with the thread count), the DEM job's command line, the pairing of failures
// with signed relative errors, a run folder checked through its record, and the LA sequence
// against demla bound's first failure.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "demla/compare/comparison.hpp"
#include "demla/compare/process.hpp"
#include "demla/experiments/calibration.hpp"
#include "demla/experiments/calibration_record.hpp"
#include "demla_test/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using namespace demla::compare;
using nlohmann::json;

const fs::path kSmall = fs::path(DEMLA_SOURCE_DIR) / "data/scenes/cliff-uniform-small.toml";

TEST(Comparison, Sha256MatchesTheStandardsVectors) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  // A million 'a' (many blocks) and lengths around the padding boundary (55, 56, 64 bytes).
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  EXPECT_EQ(sha256_hex(std::string(55, 'a')).size(), 64u);
}

TEST(Comparison, Sha256OfAFileAgreesWithSha256sum) {
  const fs::path dir = demla::test::scratch_dir("comparison", "sha");
  ProcessOptions po;
  po.stdout_file = dir / "sum.txt";
  po.stderr_file = dir / "sum.err";
  if (!run_program({"sha256sum", kSmall.string()}, po).ok()) GTEST_SKIP() << "no sha256sum";
  std::ifstream in(dir / "sum.txt");
  std::string expected;
  in >> expected;
  EXPECT_EQ(sha256_file(kSmall), expected);
}

TEST(Comparison, RelativeErrorIsSignedAndNaNWithoutAReference) {
  EXPECT_DOUBLE_EQ(rel_error(0.09, 0.12), -0.25);
  EXPECT_DOUBLE_EQ(rel_error(0.15, 0.12), 0.25);
  EXPECT_TRUE(std::isnan(rel_error(0.1, 0.0)));
  EXPECT_TRUE(std::isnan(rel_error(std::nan(""), 0.1)));
}

TEST(Comparison, RunKeyFollowsTheInputsThatChangeTheNumbers) {
  RunSpec a;
  a.scene = kSmall;
  RunSpec b = a;
  b.threads = 2;
  EXPECT_EQ(run_key(a), run_key(b));  // same results for any thread count
  RunSpec c = a;
  c.set = {"cliff.lambda=300"};
  EXPECT_NE(run_key(a), run_key(c));
  RunSpec d = a;
  d.failures = 2;
  EXPECT_NE(run_key(a), run_key(d));
  // The scene's text and its calibration count, not its name: a copy anywhere (with the
  // project's calibration) has the same key; the calibration a --set names, or an edited
  // copy, changes it.
  const fs::path dir = demla::test::scratch_dir("comparison", "key");
  fs::create_directories(dir / "scenes");
  fs::copy_file(kSmall, dir / "scenes" / "s.toml", fs::copy_options::overwrite_existing);
  RunSpec e = a;
  e.scene = dir / "scenes" / "s.toml";
  EXPECT_EQ(run_key(a), run_key(e));
  RunSpec p = e;
  p.set = {"cliff.calibration=paper"};
  EXPECT_NE(run_key(e), run_key(p));
  std::ofstream(dir / "scenes" / "s.toml", std::ios::app) << "\n# edited\n";
  EXPECT_NE(run_key(a), run_key(e));
}

// The key reads the overrides as load_cliff_spec applies them: one per key, the last given,
// in key order. So a key given twice (a packing's rung added --lambda's cliff.lambda again)
// or two keys in another order make the same run and the same key. The key before that
// (legacy_run_key, where older caches keep their runs) hashed them as given; for a run
// without a repeated key in key order both are the same.
TEST(Comparison, RunKeyReadsEachOverriddenKeyOnceAsTheRunDoes) {
  RunSpec a;
  a.scene = kSmall;
  a.set = {"cliff.lambda=300"};
  RunSpec twice = a;
  twice.set = {"cliff.lambda=300", "cliff.lambda=300"};
  EXPECT_EQ(run_key(a), run_key(twice));
  RunSpec last = a;
  last.set = {"cliff.lambda=250", "cliff.lambda=300"};
  EXPECT_EQ(run_key(a), run_key(last));
  RunSpec two = a;
  two.set = {"cliff.lambda=300", "cliff.seed=2"};
  RunSpec swapped = a;
  swapped.set = {"cliff.seed=2", "cliff.lambda=300"};
  EXPECT_EQ(run_key(two), run_key(swapped));
  EXPECT_NE(run_key(a), run_key(two));
  EXPECT_EQ(normalized_overrides({"cliff.seed=2", " cliff.lambda = 300", "cliff.seed=3"}),
            (std::vector<std::string>{" cliff.lambda = 300", "cliff.seed=3"}));
  EXPECT_EQ(legacy_run_key(a), run_key(a));
  EXPECT_EQ(legacy_run_key(two), run_key(two));
  EXPECT_NE(legacy_run_key(twice), run_key(twice));
  EXPECT_NE(legacy_run_key(swapped), legacy_run_key(two));
}

TEST(Comparison, CliffJobRunsDemlaCliffIntoTheRunFolder) {
  RunSpec r;
  r.scene = kSmall;
  r.set = {"cliff.lambda=300", "weathering.tolerance_rel=0.02"};
  r.failures = 3;
  r.threads = 2;
  const Job j = cliff_job("/bin/demla", r, "/tmp/run", "rung");
  const std::vector<std::string> want = {"/bin/demla", "cliff", kSmall.string(), "--out", "/tmp/run", "--json",
                                         "--no-figures", "--resume", "--threads", "2", "--failures", "3", "--set",
                                         "cliff.lambda=300", "--set", "weathering.tolerance_rel=0.02"};
  EXPECT_EQ(j.argv, want);
  EXPECT_EQ(j.result_file, fs::path("/tmp/run/cliff.json"));
}

// A run folder is checked through its record (dem::read_cliff_record): one of this cliff
// passes, one of another lambda is refused naming the key, one of another record schema
// naming it.
TEST(Comparison, RunFolderIsCheckedThroughItsRecord) {
  const fs::path dir = demla::test::scratch_dir("comparison", "run-dir");
  RunSpec run;
  run.scene = kSmall;
  const demla::dem::CliffSpec spec = load_run_spec(run);
  demla::dem::CliffRecord r;
  r.cliff = spec.name;
  r.lambda = spec.lambda;
  r.height_m = spec.height_m;
  r.unit_weight_kN_m3 = spec.unit_weight_N_per_m3 / 1e3;
  r.phi_deg = spec.phi_deg;
  demla::dem::write_cliff_record(dir / "cliff.json", r);
  EXPECT_NO_THROW(check_run_dir(run, dir));
  r.lambda = 1.5 * spec.lambda;
  demla::dem::write_cliff_record(dir / "cliff.json", r);
  try {
    check_run_dir(run, dir);
    ADD_FAILURE() << "another lambda was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cliff.lambda"), std::string::npos) << e.what();
  }
  std::string text = demla::dem::cliff_record_text(r);
  text.replace(text.find("demla.cliff/1"), 13, "demla.cliff/9");
  std::ofstream(dir / "cliff.json") << text;
  try {
    check_run_dir(run, dir);
    ADD_FAILURE() << "another schema was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("demla.cliff/9"), std::string::npos) << e.what();
  }
}

TEST(Comparison, PairsFailureKWithFailureKAndSignsTheErrors) {
  json report = {
      {"dem", {{"failures", {{{"index", 1}, {"c_over_gammaH", 0.09}, {"L_over_H", 0.4},
                              {"spiral_fit", {{"ok", true}, {"r0_over_H", 1.1}}}},
                             {{"index", 2}, {"c_over_gammaH", 0.06}, {"L_over_H", 0.8}}}}}},
      {"la", {{"failures", {{{"index", 1}, {"c_over_gammaH", 0.12}, {"L_over_H", 0.5},
                             {"mechanism", {{"r0_over_H", 1.0}}}}}}}},
      {"la_on_dem_profile",
       {{"failures", {{{"index", 1}, {"found", true}, {"c_over_gammaH", 0.1}, {"L_over_H", 0.4}},
                      {{"index", 2}, {"found", false}}}}}}};
  const json p = pair_failures(report);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_DOUBLE_EQ(p[0]["errors"]["c_over_gammaH_vs_la"].get<double>(), -0.25);
  EXPECT_NEAR(p[0]["errors"]["L_over_H_vs_la"].get<double>(), -0.2, 1e-15);
  EXPECT_NEAR(p[0]["errors"]["c_over_gammaH_vs_la_on_dem_profile"].get<double>(), -0.1, 1e-15);
  EXPECT_NEAR(p[0]["errors"]["spiral_r0_vs_la"].get<double>(), 0.1, 1e-15);
  // Failure 2 has no LA partner and its profile search found nothing: no error is invented.
  EXPECT_FALSE(p[1]["errors"].contains("c_over_gammaH_vs_la"));
  EXPECT_FALSE(p[1]["errors"].contains("c_over_gammaH_vs_la_on_dem_profile"));
}

// Pairing by mechanism, not by index: slips and remnants are listed without a pair and not
// numbered; each DEM failure goes with the later LA failure whose span of crest retreat
// overlaps its own most. Here DEM failure 1 (0 to 0.30) is LA 1's (0 to 0.46); a slip (the
// crest where it was) and a remnant follow; DEM failure 2 (0.30 to 0.95) overlaps LA 2 (0.46
// to 0.73) by 0.27 and LA 3 (0.73 to 0.93) by 0.20: LA 2's; DEM failure 3 (0.95 to 1.0) lies
// past every LA block's span but LA 4's (0.93 to 1.06): LA 4's, so LA 3 goes unpaired. Paired
// by index, DEM event 2 (the slip) would have met LA 2.
TEST(Comparison, PairsFailuresByMechanismAndLeavesSlipsOut) {
  auto f = [](int i, const char* kind, double c, double L) {
    return json{{"index", i}, {"kind", kind}, {"c_over_gammaH", c}, {"L_over_H", L}};
  };
  json report = {
      {"dem", {{"failures", {f(1, "failure", 0.12, 0.30), f(2, "slip", 0.08, 0.30), f(3, "remnant", 0.07, 0.30),
                             f(4, "failure", 0.05, 0.95), f(5, "failure", 0.03, 1.0)}}}},
      {"la", {{"failures", {{{"index", 1}, {"c_over_gammaH", 0.1377}, {"L_over_H", 0.46}},
                            {{"index", 2}, {"c_over_gammaH", 0.0571}, {"L_over_H", 0.73}},
                            {{"index", 3}, {"c_over_gammaH", 0.0342}, {"L_over_H", 0.93}},
                            {{"index", 4}, {"c_over_gammaH", 0.0233}, {"L_over_H", 1.06}}}}}},
      {"la_on_dem_profile", {{"failures", {{{"index", 1}, {"found", true}, {"c_over_gammaH", 0.13}, {"L_over_H", 0.4}},
                                           {{"index", 2}, {"found", true}, {"c_over_gammaH", 0.09}, {"L_over_H", 0.5}},
                                           {{"index", 3}, {"found", true}, {"c_over_gammaH", 0.08}, {"L_over_H", 0.5}},
                                           {{"index", 4}, {"found", true}, {"c_over_gammaH", 0.05}, {"L_over_H", 0.9}}}}}}};
  const json p = pair_failures(report);
  ASSERT_EQ(p.size(), 5u);
  const json& d = report["dem"]["failures"];
  EXPECT_EQ(d[0]["failure"], 1);
  EXPECT_EQ(d[0]["la_index"], 1);
  EXPECT_TRUE(d[1]["failure"].is_null());
  EXPECT_TRUE(d[2]["la_index"].is_null());
  EXPECT_EQ(p[1]["kind"], "slip");
  EXPECT_TRUE(p[1]["errors"].empty());
  EXPECT_TRUE(p[2]["errors"].empty());
  EXPECT_EQ(d[3]["failure"], 2);
  EXPECT_EQ(d[3]["la_index"], 2);
  EXPECT_NEAR(p[3]["errors"]["c_over_gammaH_vs_la"].get<double>(), 0.05 / 0.0571 - 1.0, 1e-12);
  EXPECT_NEAR(p[3]["errors"]["L_over_H_vs_la"].get<double>(), 0.95 / 0.73 - 1.0, 1e-12);
  // The LA on the DEM profile before the same event (index 4), not before DEM failure 2's index.
  EXPECT_NEAR(p[3]["errors"]["c_over_gammaH_vs_la_on_dem_profile"].get<double>(), 0.0, 1e-12);
  EXPECT_EQ(d[4]["failure"], 3);
  EXPECT_EQ(d[4]["la_index"], 4);
  EXPECT_FALSE(p[4]["errors"].contains("c_over_gammaH_vs_la_on_dem_profile"));  // no profile entry 5
  // A record from before events had kinds: every event a failure, in order.
  json old = {{"dem", {{"failures", {{{"index", 1}, {"c_over_gammaH", 0.1}, {"L_over_H", 0.3}}}}}},
              {"la", {{"failures", {{{"index", 1}, {"c_over_gammaH", 0.1377}, {"L_over_H", 0.46}}}}}}};
  pair_failures(old);
  EXPECT_EQ(old["dem"]["failures"][0]["kind"], "failure");
  EXPECT_EQ(old["dem"]["failures"][0]["la_index"], 1);
}

// The LA with a tension cut-off, when the report has it, is paired by mechanism on its own (its
// failures' spans differ from the intact sequence's): DEM failure 1 (0 to 0.39) meets its
// failure 1 (0 to 0.24) by 0.24; DEM failure 2 (0.39 to 0.62) meets its failure 2 (0.24 to
// 0.52) by 0.13 and not its failure 3 (0.52 to 0.85: 0.10).
TEST(Comparison, PairsWithTheTensionCutOffByMechanismToo) {
  auto f = [](int i, double c, double L) {
    return json{{"index", i}, {"kind", "failure"}, {"c_over_gammaH", c}, {"L_over_H", L}};
  };
  json report = {
      {"dem", {{"failures", {f(1, 0.13, 0.39), f(2, 0.05, 0.62)}}}},
      {"la", {{"failures", {{{"index", 1}, {"c_over_gammaH", 0.1377}, {"L_over_H", 0.46}},
                            {{"index", 2}, {"c_over_gammaH", 0.0571}, {"L_over_H", 0.73}}}}}},
      {"la_tension_cutoff", {{"failures", {{{"index", 1}, {"c_over_gammaH", 0.148}, {"L_over_H", 0.24}},
                                           {{"index", 2}, {"c_over_gammaH", 0.063}, {"L_over_H", 0.52}},
                                           {{"index", 3}, {"c_over_gammaH", 0.039}, {"L_over_H", 0.85}}}}}}};
  const json p = pair_failures(report);
  const json& d = report["dem"]["failures"];
  EXPECT_EQ(d[0]["la_tension_cutoff_index"], 1);
  EXPECT_EQ(d[1]["la_tension_cutoff_index"], 2);
  EXPECT_NEAR(p[0]["errors"]["L_over_H_vs_la_tension_cutoff"].get<double>(), 0.39 / 0.24 - 1.0, 1e-12);
  EXPECT_NEAR(p[1]["errors"]["c_over_gammaH_vs_la_tension_cutoff"].get<double>(), 0.05 / 0.063 - 1.0, 1e-12);
  EXPECT_EQ(d[1]["la_index"], 2);
}

// A DEM c/(gamma H) band that holds the LA's: la_in_dem_calibration_band, and not for one outside.
TEST(Comparison, PairSaysWhetherTheLaLiesInTheDemCalibrationBand) {
  json report = {
      {"dem", {{"failures", {{{"index", 1}, {"c_over_gammaH", 0.15}, {"L_over_H", 0.4}, {"c_over_gammaH_calibration_ci", {0.125, 0.18}}},
                             {{"index", 2}, {"c_over_gammaH", 0.08}, {"L_over_H", 0.7}, {"c_over_gammaH_calibration_ci", {0.067, 0.096}}}}}}},
      {"la", {{"failures", {{{"index", 1}, {"c_over_gammaH", 0.1377}, {"L_over_H", 0.46}},
                            {{"index", 2}, {"c_over_gammaH", 0.0571}, {"L_over_H", 0.73}}}}}}};
  const json p = pair_failures(report);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_TRUE(p[0]["errors"]["la_in_dem_calibration_band"].get<bool>());
  EXPECT_FALSE(p[1]["errors"]["la_in_dem_calibration_band"].get<bool>());
}

// The calibration band of the shipped calibration (data/calibration/demla.txt and the whole fit
// demla.json beside it): the laws refitted from demla.json are the file's, and at the cliff's
// tan(phi_mu) = 0.3021 the bands are demla calibrate --at 34's (phi 32.42-35.58 deg, c per
// c_mu -16.4 / +19.6 %; docs/measurements/calibration.md). A fit file that is not the
// calibration's (K2 changed) and the paper's laws give none.
TEST(Comparison, CalibrationBandOfTheShippedCalibration) {
  const fs::path txt = fs::path(DEMLA_SOURCE_DIR) / "data/calibration/demla.txt";
  const demla::dem::calibration::Calibration cal = demla::dem::calibration::load_calibration_file(txt.string());
  const double tan34 = std::tan((34.0 - cal.K1_deg) / cal.K2 * M_PI / 180.0);
  const json b = calibration_band(txt.string(), tan34);
  ASSERT_TRUE(b.is_object());
  EXPECT_NEAR(b["K1_deg"].get<double>(), cal.K1_deg, 1e-9 * cal.K1_deg);
  EXPECT_NEAR(b["K4"].get<double>(), cal.K4, 1e-9 * cal.K4);
  EXPECT_NEAR(b["phi_deg"].get<double>(), 34.0, 1e-9);
  EXPECT_NEAR(b["phi_ci_deg"][0].get<double>(), 32.42, 0.005);
  EXPECT_NEAR(b["phi_ci_deg"][1].get<double>(), 35.58, 0.005);
  EXPECT_NEAR(b["c_rel_ci"][0].get<double>(), -0.164, 0.0005);
  EXPECT_NEAR(b["c_rel_ci"][1].get<double>(), 0.196, 0.0005);
  EXPECT_TRUE(calibration_band("paper", tan34).is_null());

  const fs::path dir = demla::test::scratch_dir("comparison", "calibration_band");
  fs::copy_file(txt, dir / "demla.txt", fs::copy_options::overwrite_existing);
  EXPECT_TRUE(calibration_band((dir / "demla.txt").string(), tan34).is_null());  // no fit beside
  std::ifstream in(fs::path(DEMLA_SOURCE_DIR) / "data/calibration/demla.json");
  json fit = json::parse(in);
  for (json& st : fit["sets"])
    if (st["c_mu_N_per_m"] == 0.0) st["phi_deg"] = st["phi_deg"].get<double>() + st["tan_phi_mu"].get<double>();
  std::ofstream(dir / "demla.json") << fit.dump();
  EXPECT_TRUE(calibration_band((dir / "demla.txt").string(), tan34).is_null());  // refit is not the file's
}

// The shipped fine calibration (data/calibration/demla-fine.txt, 16 specimens, two of them
// without a cohesion law): its band at the cliff's tan(phi_mu) joins the laws' band and the
// specimens' spread in quadrature on each side, the spread recomputed here from the record's
// specimen laws (mean +- t(0.975, n - 1) sd / sqrt n, each law over the specimens that have
// it); the parts are kept apart in the result and the specimens left out are listed.
TEST(Comparison, CalibrationBandJoinsTheSpecimensSpread) {
  namespace cal = demla::dem::calibration;
  const fs::path txt = fs::path(DEMLA_SOURCE_DIR) / "data/calibration/demla-fine.txt";
  const double tan = 0.30210977866689825;
  const json b = calibration_band(txt.string(), tan);
  ASSERT_TRUE(b.is_object());
  const cal::CalibrationRecord rec = cal::load_calibration_record(fs::path(DEMLA_SOURCE_DIR) / "data/calibration/demla-fine.json");
  EXPECT_EQ(b["specimens"].get<std::size_t>(), rec.specimen_laws.size());
  ASSERT_EQ(rec.specimen_laws.size(), 16u);
  std::vector<double> c, phi;
  std::vector<std::int64_t> no_c;
  for (const auto& l : rec.specimen_laws) {
    if (l.K3_per_m && l.K4) c.push_back(*l.K3_per_m / std::pow(tan, *l.K4));
    else no_c.push_back(l.seed);
    if (l.K1_deg && l.K2) phi.push_back(*l.K1_deg + *l.K2 * std::atan(tan) * 180.0 / M_PI);
  }
  EXPECT_EQ(no_c, (std::vector<std::int64_t>{2, 9}));
  EXPECT_EQ(b["specimens_c"].get<std::size_t>(), c.size());
  EXPECT_EQ(b["specimens_phi"].get<std::size_t>(), phi.size());
  ASSERT_EQ(b["specimens_left_out"].size(), 2u);
  EXPECT_EQ(b["specimens_left_out"][0]["seed"].get<int>(), 2);
  EXPECT_EQ(b["specimens_left_out"][0]["law"].get<std::string>(), "cohesion");
  EXPECT_FALSE(b["specimens_left_out"][0]["message"].get<std::string>().empty());
  const auto half = [](const std::vector<double>& v) {  // t sd / sqrt n, and the mean
    double m = 0.0, ss = 0.0;
    for (double x : v) m += x;
    m /= static_cast<double>(v.size());
    for (double x : v) ss += (x - m) * (x - m);
    const double n = static_cast<double>(v.size());
    return std::pair{cal::student_t_quantile(0.95, static_cast<int>(v.size()) - 1) * std::sqrt(ss / (n - 1.0) / n), m};
  };
  const auto [half_c, mean_c] = half(c);
  const auto [half_phi, mean_phi] = half(phi);
  const double c_mid = b["K3_per_m"].get<double>() / std::pow(tan, b["K4"].get<double>());
  const double law_hi = b["c_rel_ci_laws"][1].get<double>(), law_lo = b["c_rel_ci_laws"][0].get<double>();
  EXPECT_NEAR(b["c_rel_ci"][1].get<double>(), std::hypot(law_hi, half_c / c_mid), 1e-9);
  EXPECT_NEAR(b["c_rel_ci"][0].get<double>(), -std::hypot(law_lo, half_c / c_mid), 1e-9);
  const double p = b["phi_deg"].get<double>();
  EXPECT_NEAR(b["phi_ci_deg"][1].get<double>() - p, std::hypot(b["phi_ci_deg_laws"][1].get<double>() - p, half_phi), 1e-9);
  EXPECT_NEAR(b["c_per_c_mu_specimens"][1].get<double>(), mean_c, 1e-9);
  EXPECT_NEAR(b["phi_ci_deg_specimens"][1].get<double>() - mean_phi, half_phi, 1e-9);
  // Decision 3's target at the cliff's friction: the specimens' spread within +-8 % on c per
  // c_mu and +-1 deg on phi (docs/measurements/calibration.md).
  EXPECT_LT(half_c / mean_c, 0.08);
  EXPECT_LT(half_phi, 1.0);
  // One specimen (the shipped full sweep): reported, and left out.
  const json one = calibration_band((fs::path(DEMLA_SOURCE_DIR) / "data/calibration/demla.txt").string(), tan);
  EXPECT_EQ(one["specimens"].get<int>(), 1);
  EXPECT_FALSE(one.contains("c_rel_ci_laws"));
}

// The LA side of a comparison is the limit-analysis library's sequence for the cliff's phi:
// its first failure is Chen's vertical-cut stability number for phi = 34 deg (gamma H / c =
// 7.26, demla bound's 0.137659 in the cliff files).
TEST(Comparison, LaSequenceOfTheCliffStartsAtTheBound) {
  const demla::dem::CliffSpec spec = demla::dem::load_cliff_spec(kSmall);
  const demla::la::SequenceResult r = la_sequence_of(spec, 3);
  ASSERT_GE(r.failures.size(), 3u);
  EXPECT_NEAR(r.failures[0].c_over_gammaH, spec.first_failure_c_over_gammaH, 1e-5);
  EXPECT_NEAR(r.failures[0].L_over_H, 0.462, 0.001);
  const json m = mechanism_json(r.failures[0].mechanism, spec.height_m);
  EXPECT_NEAR(m["tan_phi"].get<double>(), std::tan(34.0 * M_PI / 180.0), 1e-12);
  EXPECT_GT(m["r0_over_H"].get<double>(), 0.0);
}

}  // namespace
