// Accuracy gates (compare/src/gates.cpp) on a synthetic report.json whose figures are written
// out below, so every expected error and message is computed by hand: physics gates (pass,
// fail with the sign and size, absent failures, required = false, angles, LA on the DEM
// profile), regression gates, malformed files naming file / line / key, the scene check,
// JUnit XML parsed back with a real XML parser, the refresh round trip, and the project's own
// gate files (data/gates/*.toml) loading.
#include <gtest/gtest.h>

#include <boost/property_tree/ptree.hpp>
#include <boost/property_tree/xml_parser.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "demla/compare/gates.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla_test/files.hpp"
#include "demla_test/scratch.hpp"
#include "demla_test/tolerance.hpp"

namespace {

namespace fs = std::filesystem;
using namespace demla::compare;
using demla::dem::SceneFileError;
using nlohmann::json;

using demla::test::slurp;

fs::path write(const std::string& test, const std::string& file, const std::string& text) {
  const fs::path dir = demla::test::scratch_dir("gates", test);
  const fs::path p = dir / file;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// DEM: two failures (the second's spiral fit failed); LA: three; LA on the DEM profile: the
// first found, the second not.
json synthetic_report() {
  return json::parse(R"({
    "schema": "demla.compare/1",
    "scene": {"name": "cliff-uniform-small", "lambda": 400},
    "dem": {"wall_time_s": 61.2, "stop": "failures_done",
            "failures": [
              {"index": 1, "c_over_gammaH": 0.0896, "L_over_H": 0.378, "onset_step": 123,
               "spiral_fit": {"ok": true, "centre_over_H": [0.1, 1.2], "r0_over_H": 1.2,
                              "theta0_rad": 0.8, "thetah_rad": 1.9, "tan_phi": 0.67, "message": ""}},
              {"index": 2, "c_over_gammaH": 0.05, "L_over_H": 0.3,
               "spiral_fit": {"ok": false, "message": "too few moving particles"}}]},
    "la": {"wall_time_s": 0.4,
           "failures": [
             {"index": 1, "c_over_gammaH": 0.1377, "L_over_H": 0.462,
              "mechanism": {"r0_over_H": 1.1, "theta0_rad": 0.75, "thetah_rad": 1.95}},
             {"index": 2, "c_over_gammaH": 0.04, "L_over_H": 0.35,
              "mechanism": {"r0_over_H": 1.0, "theta0_rad": 0.7, "thetah_rad": 2.0}},
             {"index": 3, "c_over_gammaH": 0.03, "L_over_H": 0.3,
              "mechanism": {"r0_over_H": 0.9, "theta0_rad": 0.7, "thetah_rad": 2.0}}]},
    "la_on_dem_profile": {
           "failures": [
             {"index": 1, "found": true, "c_over_gammaH": 0.13, "L_over_H": 0.45,
              "mechanism": {"r0_over_H": 1.15, "theta0_rad": 0.78, "thetah_rad": 1.9}},
             {"index": 2, "found": false, "message": "no admissible mechanism"}]}
  })");
}

std::vector<GateOutcome> evaluate(const std::string& test, const std::string& text) {
  return evaluate_gates(load_gate_file(write(test, "g.toml", text)), synthetic_report());
}

// ---- physics tier ---------------------------------------------------------------------------

TEST(GatesPhysics, PassingGateGivesTheSignedErrorAndTheMessage) {
  const auto o = evaluate("phys_pass", R"(tier = "physics"
[[gates]]
failure = 1
quantity = "c_over_gammaH"
reference = "la"
tolerance_rel = 0.4
)");
  ASSERT_EQ(o.size(), 1u);
  EXPECT_TRUE(o[0].passed);
  EXPECT_FALSE(o[0].skipped);
  EXPECT_EQ(o[0].name, "failure 1 c/(gamma H) vs LA");
  EXPECT_EQ(o[0].tier, GateTier::physics);
  EXPECT_DOUBLE_EQ(*o[0].value, 0.0896);
  EXPECT_DOUBLE_EQ(*o[0].reference, 0.1377);
  EXPECT_NEAR(*o[0].error, (0.0896 - 0.1377) / 0.1377, 1e-15);  // -0.34931
  EXPECT_DOUBLE_EQ(*o[0].tolerance, 0.4);
  EXPECT_EQ(o[0].error_kind, "relative");
  EXPECT_EQ(o[0].message, "failure 1 c/(gamma H): DEM 0.0896 against LA 0.1377: -34.9 % (tolerance 40 %)");
}

TEST(GatesPhysics, FailingGateSaysByHowMuchWithItsSign) {
  const auto o = evaluate("phys_fail", R"(tier = "physics"
[[gates]]
name = "first failure c"
failure = 1
quantity = "c_over_gammaH"
reference = "la"
tolerance_rel = 0.3
[[gates]]
failures = [1, 2]
quantity = "L_over_H"
reference = "la"
tolerance_rel = 0.2
[[gates]]
failure = 2
quantity = "c_over_gammaH"
reference = "la"
tolerance_rel = 0.2
)");
  ASSERT_EQ(o.size(), 4u);
  EXPECT_FALSE(o[0].passed);
  EXPECT_EQ(o[0].name, "first failure c");
  EXPECT_EQ(o[0].message,
            "first failure c: failure 1 c/(gamma H): DEM 0.0896 against LA 0.1377: -34.9 % (tolerance 30 %)");
  // L/H: failure 1 (0.378 - 0.462) / 0.462 = -18.2 % passes 20 %; failure 2 (0.3 - 0.35) / 0.35 = -14.3 %.
  EXPECT_TRUE(o[1].passed);
  EXPECT_EQ(o[1].failure, 1);
  EXPECT_NEAR(*o[1].error, -0.084 / 0.462, 1e-12);
  EXPECT_EQ(o[1].message, "failure 1 L/H: DEM 0.378 against LA 0.462: -18.2 % (tolerance 20 %)");
  EXPECT_TRUE(o[2].passed);
  EXPECT_EQ(o[2].failure, 2);
  EXPECT_EQ(o[2].name, "failure 2 L/H vs LA");
  // c, failure 2: (0.05 - 0.04) / 0.04 = +25 % > 20 %: fails, positive sign.
  EXPECT_FALSE(o[3].passed);
  EXPECT_NEAR(*o[3].error, 0.25, 1e-12);
  EXPECT_EQ(o[3].message, "failure 2 c/(gamma H): DEM 0.05 against LA 0.04: +25.0 % (tolerance 20 %)");
  EXPECT_FALSE(all_passed(o));
}

// A gate around the error measured over packings: failure 1's c error is -34.9 %; around a
// measured -25 % with 12 %, it passes (|-34.9 + 25| = 9.9 %); around -10 % it fails although
// |-34.9 %| is inside 40 %, which a gate around 0 would pass. Without tolerance_rel it is refused.
TEST(GatesPhysics, ExpectedErrorCentresTheTolerance) {
  const auto o = evaluate("phys_expected", R"(tier = "physics"
[[gates]]
failure = 1
quantity = "c_over_gammaH"
reference = "la"
expected_error_rel = -0.25
tolerance_rel = 0.12
[[gates]]
name = "moved"
failure = 1
quantity = "c_over_gammaH"
reference = "la"
expected_error_rel = -0.10
tolerance_rel = 0.12
)");
  ASSERT_EQ(o.size(), 2u);
  EXPECT_TRUE(o[0].passed);
  EXPECT_EQ(o[0].message,
            "failure 1 c/(gamma H): DEM 0.0896 against LA 0.1377: -34.9 % (tolerance 12 % around the measured -25.0 %)");
  EXPECT_FALSE(o[1].passed);
  try {
    load_gate_file(write("phys_expected_alone", "g.toml", R"(tier = "physics"
[[gates]]
failure = 1
quantity = "c_over_gammaH"
reference = "la"
expected_error_rel = -0.25
tolerance_abs = 0.01
)"));
    ADD_FAILURE() << "expected_error_rel without tolerance_rel was taken";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("expected_error_rel"), std::string::npos) << e.what();
  }
}

// DEM failures are numbered among the failures and paired by la_index (pair_failures): a slip
// between them is skipped, and failure 2 meets the LA failure it was paired with (3), not 2.
TEST(GatesPhysics, FailuresAreCountedAmongFailuresAndPairedByMechanism) {
  json r = synthetic_report();
  r["dem"]["failures"][0]["kind"] = "failure";
  r["dem"]["failures"][0]["failure"] = 1;
  r["dem"]["failures"][0]["la_index"] = 1;
  json slip = {{"index", 2}, {"kind", "slip"}, {"failure", nullptr}, {"la_index", nullptr}, {"c_over_gammaH", 0.07},
               {"L_over_H", 0.378}};
  json second = r["dem"]["failures"][1];
  second["index"] = 3;
  second["kind"] = "failure";
  second["failure"] = 2;
  second["la_index"] = 3;
  r["dem"]["failures"] = {r["dem"]["failures"][0], slip, second};
  const GateFile f = load_gate_file(write("phys_by_mechanism", "g.toml", R"(tier = "physics"
[[gates]]
failure = 2
quantity = "c_over_gammaH"
reference = "la"
tolerance_rel = 0.5
)"));
  const auto o = evaluate_gates(f, r);
  ASSERT_EQ(o.size(), 1u);
  EXPECT_DOUBLE_EQ(*o[0].value, 0.05);
  EXPECT_DOUBLE_EQ(*o[0].reference, 0.03);  // LA failure 3
}

TEST(GatesPhysics, AbsentFailureFailsUnlessNotRequired) {
  const auto o = evaluate("phys_absent", R"(tier = "physics"
[[gates]]
failures = [1, 2, 3]
quantity = "c_over_gammaH"
reference = "la"
tolerance_rel = 0.5
[[gates]]
name = "optional fourth"
failure = 4
quantity = "c_over_gammaH"
reference = "la"
tolerance_rel = 0.5
required = false
)");
  ASSERT_EQ(o.size(), 4u);
  EXPECT_TRUE(o[0].passed);
  EXPECT_TRUE(o[1].passed);  // +25 % within 50 %
  // DEM failure 3 did not happen: failed, with the LA figure still reported.
  EXPECT_FALSE(o[2].passed);
  EXPECT_FALSE(o[2].skipped);
  EXPECT_FALSE(o[2].value.has_value());
  EXPECT_DOUBLE_EQ(*o[2].reference, 0.03);
  EXPECT_EQ(o[2].message,
            "failure 3 c/(gamma H): no DEM failure 3 in the report (a failure that did not happen counts as failed)");
  // Neither side has failure 4, and the gate is not required: skipped, passed.
  EXPECT_TRUE(o[3].passed);
  EXPECT_TRUE(o[3].skipped);
  EXPECT_EQ(gates_summary(o), "4 gates: 2 passed, 1 failed, 1 skipped");
  EXPECT_EQ(gates_summary({}), "no gates");
  EXPECT_NE(o[3].message.find("optional fourth: failure 4 c/(gamma H): no DEM failure 4"), std::string::npos);
  EXPECT_NE(o[3].message.find("no LA failure 4 in the report"), std::string::npos);
  EXPECT_NE(o[3].message.find("(not required: skipped)"), std::string::npos);
  // A report without a DEM side at all.
  json bare = synthetic_report();
  bare.erase("dem");
  const auto b = evaluate_gates(load_gate_file(write("phys_absent", "g.toml", R"(tier = "physics"
[[gates]]
failure = 1
quantity = "L_over_H"
reference = "la"
tolerance_rel = 0.5
)")),
                                bare);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_FALSE(b[0].passed);
  EXPECT_NE(b[0].message.find("no DEM failure 1"), std::string::npos);
}

TEST(GatesPhysics, AnglesInDegreesWithAbsoluteTolerance) {
  const auto o = evaluate("phys_angles", R"(tier = "physics"
[[gates]]
failure = 1
quantity = "spiral_theta0_deg"
reference = "la"
tolerance_abs = 3.0
[[gates]]
failure = 1
quantity = "spiral_thetah_deg"
reference = "la"
tolerance_abs = 2
[[gates]]
failure = 1
quantity = "spiral_r0_over_H"
reference = "la_on_dem_profile"
tolerance_rel = 0.05
[[gates]]
failure = 2
quantity = "spiral_theta0_deg"
reference = "la"
tolerance_abs = 90
)");
  ASSERT_EQ(o.size(), 4u);
  const double deg = 180.0 / std::numbers::pi;
  // theta0: 0.8 rad = 45.837 deg against 0.75 rad = 42.972 deg: +2.865 deg within 3.
  EXPECT_TRUE(o[0].passed);
  EXPECT_EQ(o[0].error_kind, "absolute");
  EXPECT_NEAR(*o[0].value, 0.8 * deg, 1e-12);
  EXPECT_NEAR(*o[0].error, 0.05 * deg, 1e-12);
  EXPECT_EQ(o[0].message,
            "failure 1 spiral theta0: DEM 45.84 deg against LA 42.97 deg: +2.865 deg (tolerance 3 deg)");
  // thetah: 1.9 against 1.95 rad: -2.865 deg, outside 2.
  EXPECT_FALSE(o[1].passed);
  EXPECT_NEAR(*o[1].error, -0.05 * deg, 1e-12);
  EXPECT_NE(o[1].message.find("-2.865 deg (tolerance 2 deg)"), std::string::npos);
  // r0/H against LA on the DEM profile: (1.2 - 1.15) / 1.15 = +4.3 % within 5 %.
  EXPECT_TRUE(o[2].passed);
  EXPECT_EQ(o[2].against, "la_on_dem_profile");
  EXPECT_EQ(o[2].message,
            "failure 1 spiral r0/H: DEM 1.2 against LA on the DEM profile 1.15: +4.3 % (tolerance 5 %)");
  // A failed spiral fit is an absent figure, whatever the tolerance.
  EXPECT_FALSE(o[3].passed);
  EXPECT_NE(o[3].message.find("the spiral fit of DEM failure 2 failed: too few moving particles"), std::string::npos);
}

TEST(GatesPhysics, LaOnDemProfileThatFoundNothingFails) {
  const auto o = evaluate("phys_profile", R"(tier = "physics"
[[gates]]
failures = [1, 2]
quantity = "c_over_gammaH"
reference = "la_on_dem_profile"
tolerance_rel = 0.5
)");
  ASSERT_EQ(o.size(), 2u);
  EXPECT_TRUE(o[0].passed);
  EXPECT_NEAR(*o[0].error, (0.0896 - 0.13) / 0.13, 1e-12);
  EXPECT_NE(o[0].message.find("against LA on the DEM profile 0.13: -31.1 %"), std::string::npos);
  EXPECT_FALSE(o[1].passed);
  EXPECT_DOUBLE_EQ(*o[1].value, 0.05);
  EXPECT_NE(o[1].message.find("LA on the DEM profile found no mechanism before DEM failure 2: no admissible mechanism"),
            std::string::npos);
}

TEST(GatesPhysics, BothTolerancesPassWhenEitherHolds) {
  // failure 2 c: +25 % relative, +0.01 absolute.
  const auto o = evaluate("phys_both", R"(tier = "physics"
[[gates]]
name = "abs saves it"
failure = 2
quantity = "c_over_gammaH"
reference = "la"
tolerance_rel = 0.1
tolerance_abs = 0.02
[[gates]]
name = "neither"
failure = 2
quantity = "c_over_gammaH"
reference = "la"
tolerance_rel = 0.1
tolerance_abs = 0.005
)");
  ASSERT_EQ(o.size(), 2u);
  EXPECT_TRUE(o[0].passed);
  EXPECT_EQ(o[0].error_kind, "relative");
  EXPECT_DOUBLE_EQ(*o[0].tolerance_abs, 0.02);
  EXPECT_NE(o[0].message.find("+25.0 %, +0.01 (tolerance 10 % or 0.02)"), std::string::npos);
  EXPECT_FALSE(o[1].passed);
}

TEST(GatesPhysics, NanNeverPasses) {
  json r = synthetic_report();
  r["dem"]["failures"][0]["c_over_gammaH"] = std::nan("");  // nlohmann stores it; is_number() holds
  const auto o = evaluate_gates(load_gate_file(write("phys_nan", "g.toml", R"(tier = "physics"
[[gates]]
failure = 1
quantity = "c_over_gammaH"
reference = "la"
tolerance_rel = 1e9
tolerance_abs = 1e9
)")),
                                r);
  ASSERT_EQ(o.size(), 1u);
  EXPECT_FALSE(o[0].passed);
}

// ---- regression tier ----------------------------------------------------------------------------

TEST(GatesRegression, PointersAgainstStoredValues) {
  const auto o = evaluate("reg", R"(tier = "regression"
description = "small scene, deterministic figures"
[[gates]]
name = "c1"
pointer = "/dem/failures/0/c_over_gammaH"
value = 0.0896
tolerance_rel = 1e-9
[[gates]]
name = "L2"
pointer = "/dem/failures/1/L_over_H"
value = 0.31
tolerance_rel = 1e-9
[[gates]]
name = "steps"
pointer = "/dem/failures/0/onset_step"
value = 120
tolerance_abs = 5
[[gates]]
name = "gone"
pointer = "/dem/failures/7/L_over_H"
value = 1.0
tolerance_abs = 0
[[gates]]
name = "text"
pointer = "/dem/stop"
value = 1.0
tolerance_abs = 0
required = false
[[gates]]
name = "zero"
pointer = "/dem/failures/0/L_over_H"
value = 0
tolerance_rel = 1e-9
)");
  ASSERT_EQ(o.size(), 6u);
  EXPECT_TRUE(o[0].passed);
  EXPECT_EQ(*o[0].error, 0.0);
  EXPECT_EQ(o[0].pointer, "/dem/failures/0/c_over_gammaH");
  EXPECT_EQ(o[0].message, "c1 (/dem/failures/0/c_over_gammaH): 0.0896 against stored 0.0896: relative error +0 "
                          "(tolerance 1e-09 relative)");
  // (0.3 - 0.31) / 0.31 = -3.23e-2.
  EXPECT_FALSE(o[1].passed);
  EXPECT_NEAR(*o[1].error, -0.01 / 0.31, 1e-12);
  EXPECT_NE(o[1].message.find("0.3 against stored 0.31: relative error -0.0323"), std::string::npos);
  EXPECT_TRUE(o[2].passed);  // 123 - 120 = +3 within 5
  EXPECT_EQ(o[2].error_kind, "absolute");
  EXPECT_DOUBLE_EQ(*o[2].error, 3.0);
  EXPECT_FALSE(o[3].passed);
  EXPECT_EQ(o[3].message, "gone (/dem/failures/7/L_over_H): not in the report");
  EXPECT_TRUE(o[4].passed);
  EXPECT_TRUE(o[4].skipped);
  EXPECT_EQ(o[4].message, "text (/dem/stop): not a number (string) (not required: skipped)");
  // A stored 0 (the placeholder before a refresh) with a relative tolerance fails.
  EXPECT_FALSE(o[5].passed);
  EXPECT_NE(o[5].message.find("relative error undefined against a reference of 0"), std::string::npos);
  // JSON: infinite error left out.
  const json j = to_json(o[5]);
  EXPECT_FALSE(j.contains("error"));
  EXPECT_EQ(j["reference"], 0.0);
}

TEST(Gates, OutcomesToJsonFollowTheSchema) {
  const auto o = evaluate("json", R"(tier = "physics"
[[gates]]
failures = [1, 3]
quantity = "c_over_gammaH"
reference = "la"
tolerance_rel = 0.4
)");
  const json a = gates_to_json(o);
  ASSERT_TRUE(a.is_array());
  ASSERT_EQ(a.size(), 2u);
  const json& g = a[0];
  EXPECT_EQ(g["tier"], "physics");
  EXPECT_EQ(g["name"], "failure 1 c/(gamma H) vs LA");
  EXPECT_EQ(g["passed"], true);
  EXPECT_EQ(g["value"], 0.0896);
  EXPECT_EQ(g["reference"], 0.1377);
  EXPECT_NEAR(g["error"].get<double>(), -0.3493, 1e-4);
  EXPECT_EQ(g["tolerance"], 0.4);
  EXPECT_EQ(g["failure"], 1);
  EXPECT_EQ(g["quantity"], "c_over_gammaH");
  EXPECT_EQ(g["against"], "la");
  EXPECT_TRUE(g["file"].get<std::string>().ends_with("g.toml"));
  EXPECT_EQ(g["message"], o[0].message);
  // Absent DEM failure 3: no value, no error.
  EXPECT_EQ(a[1]["passed"], false);
  EXPECT_FALSE(a[1].contains("value"));
  EXPECT_FALSE(a[1].contains("error"));
  EXPECT_EQ(a[1]["reference"], 0.03);
}

// ---- malformed files -----------------------------------------------------------------------------

// Load `text` and expect a SceneFileError naming the file, `line` and `key`, with `reason`
// in the message.
void expect_malformed(const std::string& test, const std::string& text, std::uint32_t line, const std::string& key,
                      const std::string& reason) {
  const fs::path p = write("malformed", test + ".toml", text);
  try {
    (void)load_gate_file(p);
    ADD_FAILURE() << test << ": loaded without an error";
  } catch (const SceneFileError& e) {
    EXPECT_EQ(e.file, p.string()) << test;
    EXPECT_EQ(e.line, line) << test << ": " << e.what();
    EXPECT_EQ(e.key, key) << test << ": " << e.what();
    EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << test << ": " << e.what();
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << test << ": " << e.what();
  }
}

const char* physics_gate = R"([[gates]]
failure = 1
quantity = "c_over_gammaH"
reference = "la"
)";

TEST(GatesMalformed, EachKindNamesFileLineAndKey) {
  const std::string phys = std::string("tier = \"physics\"\n") + physics_gate;  // gate keys on lines 3-5
  expect_malformed("unknown_top", "tier = \"physics\"\ntolerance = 1\n", 2, "tolerance", "unknown key");
  expect_malformed("unknown_gate_key", phys + "tolerance_rel = 0.1\ntolerence_abs = 1\n", 7, "gates[0].tolerence_abs",
                   "unknown key");
  expect_malformed("regression_key_in_physics", phys + "tolerance_rel = 0.1\npointer = \"/a\"\n", 7, "gates[0].pointer",
                   "unknown key in a physics tier gate");
  expect_malformed("wrong_type", phys + "tolerance_rel = \"10 %\"\n", 6, "gates[0].tolerance_rel", "must be a number");
  expect_malformed("array_for_scalar", phys + "tolerance_rel = [0.1, 0.2]\n", 6, "gates[0].tolerance_rel[0]",
                   "must be a single value, not an array");
  expect_malformed("wrong_type_required", phys + "tolerance_rel = 0.1\nrequired = 1\n", 7, "gates[0].required",
                   "must be true or false");
  expect_malformed("missing_tolerance", phys, 3, "gates[0].tolerance_rel", "missing: give tolerance_rel and/or");
  expect_malformed("negative_tolerance", phys + "tolerance_abs = -1\n", 6, "gates[0].tolerance_abs", ">= 0");
  expect_malformed("bad_tier", "tier = \"smoke\"\n", 1, "tier", "unknown tier 'smoke'");
  expect_malformed("no_tier", physics_gate, 0, "tier", "missing: tier");
  expect_malformed("tier_type", "tier = 1\n", 1, "tier", "must be a string");
  expect_malformed("failure_zero", "tier = \"physics\"\n[[gates]]\nfailure = 0\n", 3, "gates[0].failure", ">= 1");
  expect_malformed("failure_float", "tier = \"physics\"\n[[gates]]\nfailure = 1.0\n", 3, "gates[0].failure",
                   "must be an integer");
  expect_malformed("failures_zero",
                   "tier = \"physics\"\n[[gates]]\nquantity = \"L_over_H\"\nreference = \"la\"\ntolerance_rel = 1\n"
                   "failures = [1, 0]\n",
                   6, "gates[0].failures[1]", ">= 1");
  expect_malformed("failures_scalar",
                   "tier = \"physics\"\n[[gates]]\nquantity = \"L_over_H\"\nreference = \"la\"\ntolerance_rel = 1\n"
                   "failures = 2\n",
                   6, "gates[0].failures", "must be an array");
  expect_malformed("no_failure", "tier = \"physics\"\n[[gates]]\nquantity = \"L_over_H\"\nreference = \"la\"\n"
                   "tolerance_rel = 1\n", 3, "gates[0].failure", "missing: give failure");
  expect_malformed("bad_quantity", "tier = \"physics\"\n[[gates]]\nfailure = 1\nquantity = \"c\"\n", 4,
                   "gates[0].quantity", "unknown quantity 'c'");
  expect_malformed("bad_reference", "tier = \"physics\"\n[[gates]]\nfailure = 1\nreference = \"LA\"\n", 4,
                   "gates[0].reference", "unknown reference 'LA'");
  expect_malformed("no_reference", "tier = \"physics\"\n[[gates]]\nfailure = 1\nquantity = \"L_over_H\"\n"
                   "tolerance_rel = 1\n", 3, "gates[0].reference", "missing");
  const std::string reg = "tier = \"regression\"\n[[gates]]\nname = \"a\"\n";  // gate keys from line 3
  expect_malformed("bad_pointer", reg + "pointer = \"dem/failures/0\"\nvalue = 0\ntolerance_abs = 0\n", 4,
                   "gates[0].pointer", "not an RFC 6901 JSON pointer");
  expect_malformed("bad_pointer_escape", reg + "pointer = \"/dem/~2\"\nvalue = 0\ntolerance_abs = 0\n", 4,
                   "gates[0].pointer", "not an RFC 6901 JSON pointer");
  expect_malformed("no_value", reg + "pointer = \"/dem\"\ntolerance_abs = 0\n", 3, "gates[0].value", "missing");
  expect_malformed("no_name", "tier = \"regression\"\n[[gates]]\npointer = \"/dem\"\nvalue = 1\ntolerance_abs = 0\n", 3,
                   "gates[0].name", "missing");
  expect_malformed("value_type", reg + "pointer = \"/dem\"\nvalue = \"x\"\ntolerance_abs = 0\n", 5, "gates[0].value",
                   "must be a number");
  expect_malformed("physics_key_in_regression", reg + "pointer = \"/dem\"\nvalue = 1\nfailure = 1\n", 6,
                   "gates[0].failure", "unknown key in a regression tier gate");
  expect_malformed("syntax", "tier = \"physics\"\n[[gates]\n", 2, "", "TOML syntax error");
  expect_malformed("gates_not_tables", "tier = \"physics\"\ngates = [1]\n", 2, "gates[0]", "array of tables");
  expect_malformed("nested_table", phys + "tolerance_rel = 1\n[gates.extra]\nx = 1\n", 8, "gates[0].extra.x",
                   "unknown key");
  expect_malformed("empty_table", phys + "tolerance_rel = 1\n[[gates]]\n[[gates]]\nfailure = 2\n", 9, "gates[1]",
                   "an empty [[gates]] table");
  expect_malformed("same_name", reg + "pointer = \"/a\"\nvalue = 1\ntolerance_abs = 0\n" + "[[gates]]\nname = \"a\"\n"
                   "pointer = \"/b\"\nvalue = 1\ntolerance_abs = 0\n", 8, "gates[1].name", "two gates named 'a'");
  expect_malformed("same_default_name", phys + "tolerance_rel = 1\n" + physics_gate + "tolerance_rel = 2\n", 8,
                   "gates[1]", "two gates named 'failure 1 c/(gamma H) vs LA'");
  expect_malformed("failure_and_failures", phys + "tolerance_rel = 1\nfailures = [2]\n", 7, "gates[0].failures[0]",
                   "either failure or failures");
  expect_malformed("scene_type", "tier = \"physics\"\nscene = 3\n", 2, "scene", "must be a string");
  // An unreadable file.
  try {
    (void)load_gate_file(demla::test::scratch_dir("gates", "missing") / "none.toml");
    ADD_FAILURE() << "a missing file loaded";
  } catch (const SceneFileError& e) {
    EXPECT_NE(std::string(e.what()).find("none.toml"), std::string::npos);
  }
}

TEST(Gates, LoadKeepsTheFileFields) {
  const fs::path p = write("fields", "g.toml", R"(# a comment
tier = "physics"
description = "DEM against LA"
scene = "../scenes/x.toml"
[[gates]]
name = "c"
failures = [2, 3]
quantity = "c_over_gammaH"
reference = "la"
tolerance_rel = 0.5
required = false
)");
  const GateFile f = load_gate_file(p);
  EXPECT_EQ(f.tier, GateTier::physics);
  EXPECT_EQ(f.description, "DEM against LA");
  EXPECT_EQ(f.scene, (fs::absolute(p).parent_path().parent_path() / "scenes" / "x.toml").lexically_normal());
  EXPECT_EQ(f.scene_line, 4u);
  ASSERT_EQ(f.gates.size(), 2u);
  EXPECT_EQ(f.gates[0].name, "c [failure 2]");
  EXPECT_EQ(f.gates[1].name, "c [failure 3]");
  EXPECT_EQ(f.gates[1].failure, 3);
  EXPECT_EQ(f.gates[1].line, 6u);
  EXPECT_FALSE(f.gates[1].required);
  EXPECT_EQ(*f.gates[0].tolerance_rel, 0.5);
  EXPECT_FALSE(f.gates[0].tolerance_abs.has_value());
  EXPECT_EQ(f.text, slurp(p));
}

// ---- the scene check ------------------------------------------------------------------------------

TEST(Gates, SceneCheckRefusesAnotherScene) {
  const fs::path dir = demla::test::scratch_dir("gates", "scene");
  fs::create_directories(dir / "gates");
  fs::create_directories(dir / "scenes");
  std::ofstream(dir / "scenes" / "a.toml") << "x = 1\n";
  std::ofstream(dir / "scenes" / "b.toml") << "x = 1\n";
  std::ofstream(dir / "gates" / "g.toml") << "tier = \"physics\"\n\nscene = \"../scenes/a.toml\"\n";
  std::ofstream(dir / "gates" / "any.toml") << "tier = \"physics\"\n";
  const GateFile g = load_gate_file(dir / "gates" / "g.toml");
  EXPECT_TRUE(gate_file_applies_to(g, dir / "scenes" / "a.toml"));
  EXPECT_TRUE(gate_file_applies_to(g, dir / "scenes" / ".." / "scenes" / "a.toml"));
  EXPECT_FALSE(gate_file_applies_to(g, dir / "scenes" / "b.toml"));
  EXPECT_FALSE(gate_file_applies_to(g, dir / "scenes" / "c.toml"));  // does not exist
  EXPECT_NO_THROW(check_gate_scene(g, dir / "scenes" / "a.toml"));
  try {
    check_gate_scene(g, dir / "scenes" / "b.toml");
    ADD_FAILURE() << "applied to another scene";
  } catch (const SceneFileError& e) {
    EXPECT_EQ(e.key, "scene");
    EXPECT_EQ(e.line, 3u);
    EXPECT_NE(std::string(e.what()).find("a.toml, not "), std::string::npos) << e.what();
  }
  // Relative to the current folder.
  const fs::path cwd = fs::current_path();
  fs::current_path(dir);
  EXPECT_TRUE(gate_file_applies_to(g, fs::path("scenes") / "a.toml"));
  fs::current_path(cwd);
  const GateFile any = load_gate_file(dir / "gates" / "any.toml");
  EXPECT_TRUE(gate_file_applies_to(any, dir / "scenes" / "b.toml"));
  EXPECT_TRUE(any.gates.empty());
}

// A gate file for one lambda (a physics gate's tolerances are measured at that lambda) is
// refused for another, naming the key and its line; without the key it fits any lambda; a
// lambda <= 0 is refused at load.
TEST(Gates, LambdaCheckRefusesAnotherLambda) {
  const fs::path p = write("lambda", "g.toml", "tier = \"physics\"\nlambda = 66.7\n");
  const GateFile g = load_gate_file(p);
  ASSERT_TRUE(g.lambda.has_value());
  EXPECT_EQ(*g.lambda, 66.7);
  EXPECT_NO_THROW(check_gate_lambda(g, 66.7));
  try {
    check_gate_lambda(g, 200.0);
    ADD_FAILURE() << "applied at another lambda";
  } catch (const SceneFileError& e) {
    EXPECT_EQ(e.key, "lambda");
    EXPECT_EQ(e.line, 2u);
    EXPECT_NE(std::string(e.what()).find("lambda 66.7, not 200"), std::string::npos) << e.what();
  }
  const GateFile any = load_gate_file(write("lambda", "any.toml", "tier = \"physics\"\n"));
  EXPECT_FALSE(any.lambda.has_value());
  EXPECT_NO_THROW(check_gate_lambda(any, 200.0));
  try {
    (void)load_gate_file(write("lambda", "bad.toml", "tier = \"physics\"\nlambda = -1\n"));
    ADD_FAILURE() << "lambda -1 loaded";
  } catch (const SceneFileError& e) {
    EXPECT_EQ(e.key, "lambda");
  }
}

// ---- JUnit XML --------------------------------------------------------------------------------------

TEST(GatesJunit, ParsesBackWithOneTestcasePerGateAndEscapes) {
  const fs::path dir = demla::test::scratch_dir("gates", "junit");
  const fs::path phys = dir / "small.physics.toml";
  std::ofstream(phys) << R"(tier = "physics"
[[gates]]
name = "c <&\"'> check"
failures = [1, 2, 3]
quantity = "c_over_gammaH"
reference = "la"
tolerance_rel = 0.3
[[gates]]
failure = 5
quantity = "L_over_H"
reference = "la"
tolerance_rel = 1
required = false
)";
  const fs::path reg = dir / "small-reg.toml";
  std::ofstream(reg) << R"(tier = "regression"
[[gates]]
name = "c1"
pointer = "/dem/failures/0/c_over_gammaH"
value = 0.0896
tolerance_rel = 1e-12
)";
  std::vector<GateOutcome> all = evaluate_gates(load_gate_file(phys), synthetic_report());
  for (GateOutcome& o : evaluate_gates(load_gate_file(reg), synthetic_report())) all.push_back(o);
  ASSERT_EQ(all.size(), 5u);
  // failure 1: -34.9 % (fails 30 %), 2: +25 % (passes), 3: absent (fails), 5: skipped, c1 passes.
  const fs::path out = dir / "out" / "gates.xml";
  fs::create_directories(out.parent_path());
  write_junit(out, all, "demla compare <small>", 12.5);
  ASSERT_TRUE(fs::exists(out));
  EXPECT_FALSE(fs::exists(dir / "out" / "gates.xml.tmp"));

  boost::property_tree::ptree tree;
  std::ifstream in(out);
  ASSERT_NO_THROW(boost::property_tree::read_xml(in, tree));  // well-formed
  const auto& root = tree.get_child("testsuites");
  EXPECT_EQ(root.get<std::string>("<xmlattr>.name"), "demla compare <small>");
  EXPECT_EQ(root.get<int>("<xmlattr>.tests"), 5);
  EXPECT_EQ(root.get<int>("<xmlattr>.failures"), 2);
  EXPECT_EQ(root.get<int>("<xmlattr>.skipped"), 1);
  EXPECT_DOUBLE_EQ(root.get<double>("<xmlattr>.time"), 12.5);
  int suites = 0, cases = 0, failures = 0, skipped = 0;
  std::vector<std::string> names, classnames, failure_messages;
  for (const auto& [tag, suite] : root) {
    if (tag != "testsuite") continue;
    ++suites;
    for (const auto& [ctag, tc] : suite) {
      if (ctag != "testcase") continue;
      ++cases;
      names.push_back(tc.get<std::string>("<xmlattr>.name"));
      classnames.push_back(tc.get<std::string>("<xmlattr>.classname"));
      if (auto f = tc.get_child_optional("failure")) {
        ++failures;
        failure_messages.push_back(f->get<std::string>("<xmlattr>.message"));
      }
      if (tc.get_child_optional("skipped")) ++skipped;
    }
  }
  EXPECT_EQ(suites, 2);
  EXPECT_EQ(cases, 5);
  EXPECT_EQ(failures, 2);
  EXPECT_EQ(skipped, 1);
  ASSERT_EQ(names.size(), 5u);
  EXPECT_EQ(names[0], "c <&\"'> check [failure 1]");  // escaped and read back unchanged
  EXPECT_EQ(classnames[0], "small.physics");             // the stem already ends in the tier
  EXPECT_EQ(classnames[4], "small-reg.regression");
  ASSERT_EQ(failure_messages.size(), 2u);
  EXPECT_EQ(failure_messages[0], all[0].message);
  EXPECT_NE(failure_messages[0].find("-34.9 % (tolerance 30 %)"), std::string::npos);
  EXPECT_NE(failure_messages[1].find("no DEM failure 3"), std::string::npos);
  // Raw text: no unescaped specials inside attribute values.
  const std::string xml = slurp(out);
  EXPECT_NE(xml.find("c &lt;&amp;&quot;&apos;&gt; check"), std::string::npos);
  EXPECT_EQ(junit_xml(all, "demla compare <small>", 12.5), xml);
}

TEST(GatesJunit, ControlCharactersAreReplaced) {
  GateOutcome o;
  o.file = "x.toml";
  o.name = std::string("bell\x07") + "tab\t";
  o.message = "m";
  const std::string xml = junit_xml({o}, "s", 0.0);
  EXPECT_NE(xml.find("bell?tab&#9;"), std::string::npos);
  boost::property_tree::ptree tree;
  std::istringstream in(xml);
  EXPECT_NO_THROW(boost::property_tree::read_xml(in, tree));
}

// ---- refresh of a regression tier ---------------------------------------------------------------

TEST(GatesRefresh, RoundTripKeepsCommentsAndListsTheChanges) {
  const std::string t = R"(# The small scene's deterministic figures; refreshed by demla compare --refresh-gates.
tier = "regression"

[[gates]]
name = "c1"   # first failure
pointer = "/dem/failures/0/c_over_gammaH"
value = 0     # placeholder
tolerance_rel = 1e-9

[[gates]]
name = "L2"
pointer = "/dem/failures/1/L_over_H"
value =   0.31
tolerance_rel = 1e-9

[[gates]]
name = "same"
pointer = "/la/failures/2/L_over_H"
value = 0.3
tolerance_rel = 1e-12

[[gates]]
name = "gone"
pointer = "/dem/failures/9/c_over_gammaH"
value = 2.5
tolerance_abs = 0
required = false

[[gates]]
name = "ón"
pointer = "/dem/failures/0/onset_step"
value = 100
tolerance_abs = 0
)";
  const fs::path p = write("refresh", "reg.toml", t);
  const GateFile f = load_gate_file(p);
  const json report = synthetic_report();
  EXPECT_FALSE(all_passed(evaluate_gates(f, report)));

  const GateRefresh r = refresh_regression(f, report);
  ASSERT_EQ(r.changes.size(), 3u);
  EXPECT_EQ(r.changes[0], "c1: 0 -> 0.0896");
  EXPECT_EQ(r.changes[1], "L2: 0.31 -> 0.3");
  EXPECT_EQ(r.changes[2], "ón: 100 -> 123.0");
  ASSERT_EQ(r.missing.size(), 1u);
  EXPECT_NE(r.missing[0].find("gone"), std::string::npos);
  // Only the numbers changed: comments, spacing and the other lines are kept byte for byte.
  std::string expected = t;
  expected.replace(expected.find("value = 0 "), 9, "value = 0.0896");
  expected.replace(expected.find("value =   0.31"), 14, "value =   0.3");
  expected.replace(expected.find("value = 100"), 11, "value = 123.0");
  EXPECT_EQ(r.text, expected);
  EXPECT_NE(r.text.find("value = 0.0896     # placeholder\n"), std::string::npos);

  // The refreshed file evaluates to all passed on the same report (the absent gate is not
  // required), and a second refresh changes nothing.
  const GateFile f2 = load_gate_file(write("refresh2", "reg.toml", r.text));
  EXPECT_TRUE(all_passed(evaluate_gates(f2, report)));
  const GateRefresh r2 = refresh_regression(f2, report);
  EXPECT_TRUE(r2.changes.empty());
  EXPECT_EQ(r2.text, r.text);
}

TEST(GatesRefresh, InlineTablesWithNonAsciiNamesAndPhysicsRefused) {
  // Two gates on one line after non-ASCII names: toml++ counts columns in code points.
  const std::string t = "tier = \"regression\"\ngates = [ { name = \"é1\", pointer = \"/la/failures/0/L_over_H\", "
                        "value = 1e-3, tolerance_abs = 0 }, { name = \"éé2\", pointer = \"/la/failures/1/L_over_H\", "
                        "value = 0.4, tolerance_abs = 0 } ] # end\n";
  const GateFile f = load_gate_file(write("refresh_inline", "reg.toml", t));
  ASSERT_EQ(f.gates.size(), 2u);
  const GateRefresh r = refresh_regression(f, synthetic_report());
  ASSERT_EQ(r.changes.size(), 2u);
  EXPECT_EQ(r.changes[0], "é1: 1e-3 -> 0.462");
  EXPECT_EQ(r.changes[1], "éé2: 0.4 -> 0.35");
  std::string expected = t;
  expected.replace(expected.find("1e-3"), 4, "0.462");
  expected.replace(expected.find("0.4,"), 3, "0.35");
  EXPECT_EQ(r.text, expected);
  // A value equal to the report's, written differently (+0.35), is not a change.
  std::string same = r.text;
  same.replace(same.find("0.35,"), 4, "+0.35");
  const GateRefresh r2 = refresh_regression(load_gate_file(write("refresh_inline2", "reg.toml", same)), synthetic_report());
  EXPECT_TRUE(r2.changes.empty());
  EXPECT_EQ(r2.text, same);
  // A physics tier is not refreshed.
  const GateFile phys = load_gate_file(write("refresh_phys", "p.toml", std::string("tier = \"physics\"\n") + physics_gate +
                                                                      "tolerance_rel = 1\n"));
  EXPECT_THROW((void)refresh_regression(phys, synthetic_report()), std::invalid_argument);
}

// ---- the project's gate files ------------------------------------------------------------------

TEST(Gates, ProjectGateFilesLoad) {
  const fs::path dir = demla::test::data_path("gates");
  int files = 0;
  if (fs::exists(dir)) {
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() != ".toml") continue;
      ++files;
      SCOPED_TRACE(e.path().string());
      GateFile f;
      ASSERT_NO_THROW(f = load_gate_file(e.path())) << e.path();
      EXPECT_FALSE(f.gates.empty()) << e.path();
      if (!f.scene.empty()) {
        EXPECT_TRUE(fs::exists(f.scene)) << f.scene;
      }
      // Each evaluates on the synthetic report without throwing.
      EXPECT_EQ(evaluate_gates(f, synthetic_report()).size(), f.gates.size());
    }
  }
  // The project ships the small scene's two tiers (data/gates/cliff-uniform-small.*.toml).
  EXPECT_GE(files, 2);
  RecordProperty("gate_files", files);
}

}  // namespace
