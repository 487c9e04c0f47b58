// The verdict over packings (compare/src/verdict.cpp) on built reports: the mean error, its
// 95 % interval from its parts (Student t with a tabulated quantile, the calibration band, the
// bracket, the crest's resolution) computed here by hand, and the three words.
#include "demla/compare/verdict.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using nlohmann::json;
using demla::compare::packing_verdicts;

namespace {

// A report with one DEM failure (event 1, paired with LA failure 1) of c/(gamma H) c and L/H L,
// bracket [c (1 - w), c], against an LA failure (c_ref, L_ref); no calibration band unless set.
json report(double c, double L, double c_ref, double L_ref, double w = 0.0) {
  return {{"scene", {{"r_max_m", 0.9}, {"height_m", 40.0}}},
          {"dem", {{"failures", {{{"index", 1}, {"kind", "failure"}, {"failure", 1}, {"la_index", 1},
                                  {"c_over_gammaH", c}, {"c_bracket", {c * (1.0 - w), c}}, {"L_over_H", L}}}}}},
          {"la", {{"failures", {{{"index", 1}, {"c_over_gammaH", c_ref}, {"L_over_H", L_ref}}}}}}};
}

const json* row(const json& v, const char* quantity, const char* reference) {
  for (const json& r : v["verdicts"]) {
    if (r["quantity"] == quantity && r["reference"] == reference) return &r;
  }
  return nullptr;
}

constexpr double kT4 = 2.7764451051977987;  // Student t, 0.975 quantile, 4 degrees of freedom (tables)

}  // namespace

// Five packings whose c errors are -4, -2, 0, +2, +4 % (mean 0, sd 3.1623 %): the interval is
// t(0.975, 4) sd / sqrt(5) = 3.93 % either side, no other part: agrees (target 10 %).
TEST(Verdict, PackingScatterAloneByStudentT) {
  std::vector<json> r;
  for (double e : {-0.04, -0.02, 0.0, 0.02, 0.04}) r.push_back(report(0.1377 * (1 + e), 0.46, 0.1377, 0.46));
  const json v = packing_verdicts(r);
  const json* c = row(v, "c_over_gammaH", "la");
  ASSERT_TRUE(c);
  const double sd = std::sqrt((0.04 * 0.04 * 2 + 0.02 * 0.02 * 2) / 4.0);
  const double h = kT4 * sd / std::sqrt(5.0);
  EXPECT_EQ((*c)["packings"], 5);
  EXPECT_NEAR((*c)["error"].get<double>(), 0.0, 1e-15);
  EXPECT_NEAR((*c)["error_sd"].get<double>(), sd, 1e-12);
  EXPECT_NEAR((*c)["error_ci"][0].get<double>(), -h, 1e-9);
  EXPECT_NEAR((*c)["error_ci"][1].get<double>(), h, 1e-9);
  EXPECT_NEAR((*c)["ci_lo"].get<double>(), 0.1377 * (1 - h), 1e-9);
  EXPECT_EQ((*c)["verdict"], "agrees");
  // L/H: all at the reference, so only the crest's half strip, r_max / H / L_ref.
  const json* l = row(v, "L_over_H", "la");
  ASSERT_TRUE(l);
  EXPECT_NEAR((*l)["error_ci"][1].get<double>(), 0.9 / 40.0 / 0.46, 1e-12);
  EXPECT_EQ((*l)["verdict"], "agrees");
  // No L window in these reports: none in the row.
  EXPECT_TRUE((*l)["la_window_error"].is_null());
  // No LA on the DEM profile in these reports: no row for it.
  EXPECT_FALSE(row(v, "c_over_gammaH", "la_on_dem_profile"));
}

// A bias the scatter cannot hide: errors -22 .. -18 %: the reference lies outside, disagrees;
// a scatter of +-30 % around 0: the interval is wider than the target, unresolved.
TEST(Verdict, DisagreesWhenOutsideUnresolvedWhenWide) {
  std::vector<json> biased, wide;
  for (double e : {-0.22, -0.21, -0.20, -0.19, -0.18}) biased.push_back(report(0.1377 * (1 + e), 0.46, 0.1377, 0.46));
  for (double e : {-0.30, -0.15, 0.0, 0.15, 0.30}) wide.push_back(report(0.1377 * (1 + e), 0.46, 0.1377, 0.46));
  const json vb = packing_verdicts(biased), vw = packing_verdicts(wide);
  EXPECT_EQ((*row(vb, "c_over_gammaH", "la"))["verdict"], "disagrees");
  const json* w = row(vw, "c_over_gammaH", "la");
  EXPECT_EQ((*w)["verdict"], "unresolved");
  EXPECT_GT((*w)["error_ci"][1].get<double>(), 0.10);
}

// One packing: no scatter term; the calibration band (c per c_mu -16 / +20 %) and the bracket
// (1 %, below only) set the interval, added in quadrature, each scaled by (1 + error).
TEST(Verdict, OnePackingHasItsCalibrationAndBracket) {
  json r = report(0.15, 0.40, 0.1377, 0.46, 0.01);
  r["calibration_band"] = {{"c_rel_ci", {-0.16, 0.20}}};
  const json v = packing_verdicts({r});
  const json* c = row(v, "c_over_gammaH", "la");
  ASSERT_TRUE(c);
  const double e = 0.15 / 0.1377 - 1.0, g = 1.0 + e;
  EXPECT_NEAR((*c)["error_ci"][0].get<double>(), e - std::hypot(0.16 * g, 0.01 * g), 1e-12);
  EXPECT_NEAR((*c)["error_ci"][1].get<double>(), e + 0.20 * g, 1e-12);
  EXPECT_TRUE((*c)["dem_sd"].is_null());
  EXPECT_EQ((*c)["verdict"], "unresolved");  // half-width about 19 % > 10 %
  // L/H: -13 %, outside the half-strip interval of 4.9 %: disagrees.
  EXPECT_EQ((*row(v, "L_over_H", "la"))["verdict"], "disagrees");
}

// The phi band reaches L/H too: the pure LA's L at the ends of the calibration's phi band
// (L_over_H_phi_ci) widens the L interval as the c one's does, a reference above the LA's own
// L lowering the error's lower end by (hi / ref - 1)(1 + e), one below raising its upper end.
TEST(Verdict, ThePhiBandWidensTheRetreatsIntervalToo) {
  json r = report(0.1377, 0.40, 0.1377, 0.46);
  r["la"]["failures"][0]["L_over_H_phi_ci"] = {0.36, 0.52};
  const json v = packing_verdicts({r});
  const json* l = row(v, "L_over_H", "la");
  ASSERT_TRUE(l);
  const double e = 0.40 / 0.46 - 1.0, g = 1.0 + e, res = 0.9 / 40.0 / 0.46;
  EXPECT_NEAR((*l)["error_ci"][0].get<double>(), e - std::hypot((0.52 / 0.46 - 1.0) * g, res), 1e-12);
  EXPECT_NEAR((*l)["error_ci"][1].get<double>(), e + std::hypot((1.0 - 0.36 / 0.46) * g, res), 1e-12);
  EXPECT_EQ((*l)["verdict"], "unresolved");  // without the band it was "disagrees" (-13 % against 4.9 %)
}

// The LA on the DEM's own profile carries the phi band too (la_on_dem_profile.failures[].
// c_over_gammaH_phi_ci and L_over_H_phi_ci, that LA at the band's ends), in c and in L/H, as the
// pure LA's does.
TEST(Verdict, ThePhiBandReachesTheLaOnTheDemProfile) {
  json r = report(0.1377, 0.40, 0.1377, 0.46);
  r["la_on_dem_profile"] = {{"failures",
                             {{{"index", 1},
                               {"found", true},
                               {"c_over_gammaH", 0.13},
                               {"L_over_H", 0.44},
                               {"c_over_gammaH_phi_ci", {0.12, 0.14}},
                               {"L_over_H_phi_ci", {0.38, 0.50}}}}}};
  const json v = packing_verdicts({r});
  const json* c = row(v, "c_over_gammaH", "la_on_dem_profile");
  ASSERT_TRUE(c);
  const double ec = 0.1377 / 0.13 - 1.0, gc = 1.0 + ec;
  EXPECT_NEAR((*c)["error_ci"][0].get<double>(), ec - (0.14 / 0.13 - 1.0) * gc, 1e-12);
  EXPECT_NEAR((*c)["error_ci"][1].get<double>(), ec + (1.0 - 0.12 / 0.13) * gc, 1e-12);
  const json* l = row(v, "L_over_H", "la_on_dem_profile");
  ASSERT_TRUE(l);
  const double e = 0.40 / 0.44 - 1.0, g = 1.0 + e, res = 0.9 / 40.0 / 0.44;
  EXPECT_NEAR((*l)["error_ci"][0].get<double>(), e - std::hypot((0.50 / 0.44 - 1.0) * g, res), 1e-12);
  EXPECT_NEAR((*l)["error_ci"][1].get<double>(), e + std::hypot((1.0 - 0.38 / 0.44) * g, res), 1e-12);
}

// Slips are not judged, a packing without a failure k or without its reference is left out of
// that row, and the LA on the DEM profile is the same event's.
TEST(Verdict, OnlyPairedFailuresCount) {
  json a = report(0.14, 0.46, 0.1377, 0.46);
  a["la_on_dem_profile"] = {{"failures", {{{"index", 1}, {"found", true}, {"c_over_gammaH", 0.14}, {"L_over_H", 0.45}}}}};
  json b = report(0.12, 0.40, 0.1377, 0.46);
  b["dem"]["failures"][0]["la_index"] = nullptr;  // paired with none
  json c = report(0.13, 0.40, 0.1377, 0.46);
  c["dem"]["failures"][0]["kind"] = "slip";
  c["dem"]["failures"][0]["failure"] = nullptr;
  const json v = packing_verdicts({a, b, c});
  EXPECT_EQ((*row(v, "c_over_gammaH", "la"))["packings"], 1);
  // One of three packings: its scatter is unknown, so nothing is decided.
  EXPECT_EQ((*row(v, "c_over_gammaH", "la"))["verdict"], "unresolved");
  EXPECT_NE((*row(v, "c_over_gammaH", "la"))["note"].get<std::string>().find("scatter is unknown"), std::string::npos);
  const json* p = row(v, "c_over_gammaH", "la_on_dem_profile");
  ASSERT_TRUE(p);
  EXPECT_EQ((*p)["packings"], 1);
  EXPECT_NEAR((*p)["error"].get<double>(), 0.0, 1e-15);
}

// The LA's own L window (la.failures[].L_over_H_window) as errors beside an L/H row: a DEM
// 10 % short of a critical L of 0.46 whose window is [0.39, 0.53] lies inside it.
TEST(Verdict, LaWindowAsErrorsBesideTheRetreat) {
  std::vector<json> r;
  for (double e : {-0.12, -0.10, -0.08}) {
    json x = report(0.1377, 0.46 * (1 + e), 0.1377, 0.46);
    x["la"]["failures"][0]["L_over_H_window"] = {0.39, 0.53};
    r.push_back(x);
  }
  const json v = packing_verdicts(r);
  const json* l = row(v, "L_over_H", "la");
  ASSERT_TRUE(l);
  EXPECT_NEAR((*l)["la_window_error"][0].get<double>(), 0.39 / 0.46 - 1.0, 1e-12);
  EXPECT_NEAR((*l)["la_window_error"][1].get<double>(), 0.53 / 0.46 - 1.0, 1e-12);
  EXPECT_TRUE((*l)["error_within_la_window"].get<bool>());
  EXPECT_TRUE((*row(v, "c_over_gammaH", "la"))["la_window_error"].is_null());
}

// The LA with a tension cut-off is a third reference, paired by its own index.
TEST(Verdict, TensionCutOffIsAReferenceOfItsOwn) {
  std::vector<json> r;
  for (double e : {-0.02, 0.0, 0.02}) {
    json x = report(0.148 * (1 + e), 0.30, 0.1377, 0.46);
    x["dem"]["failures"][0]["la_tension_cutoff_index"] = 1;
    x["la_tension_cutoff"] = {{"failures", {{{"index", 1}, {"c_over_gammaH", 0.148}, {"L_over_H", 0.24}}}}};
    r.push_back(x);
  }
  const json v = packing_verdicts(r);
  const json* c = row(v, "c_over_gammaH", "la_tension_cutoff");
  ASSERT_TRUE(c);
  EXPECT_EQ((*c)["packings"], 3);
  EXPECT_NEAR((*c)["error"].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR((*c)["reference_mean"].get<double>(), 0.148, 1e-15);
  const json* l = row(v, "L_over_H", "la_tension_cutoff");
  ASSERT_TRUE(l);
  EXPECT_NEAR((*l)["error"].get<double>(), 0.30 / 0.24 - 1.0, 1e-12);
  EXPECT_EQ((*l)["verdict"], "disagrees");
}
