// The ladder of error against run time (compare/src/ladder.cpp): its rungs, a rung's row from a
// report, and the Pareto front.
#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "demla/compare/ladder.hpp"

namespace {

using namespace demla::compare;
using nlohmann::json;

TEST(Ladder, RungsAreTheLambdasThenTheSettingsAtTheCoarsest) {
  RunSpec base;
  base.scene = "s.toml";
  base.set = {"weathering.failures=3"};
  LadderOptions o;
  o.lambdas = {400, 200};
  const std::vector<Rung> r = ladder_rungs(base, o);
  ASSERT_EQ(r.size(), 2u + 6u);
  EXPECT_EQ(r[0].name, "lambda-400");
  EXPECT_EQ(r[1].name, "lambda-200");
  EXPECT_EQ(r[1].run.set, (std::vector<std::string>{"weathering.failures=3", "cliff.lambda=200"}));
  EXPECT_EQ(r[2].name, "lambda-400-tolerance-0.05");
  EXPECT_EQ(r[2].run.set.back(), "weathering.tolerance_rel=0.05");
  EXPECT_EQ(r[2].settings["weathering.tolerance_rel"].get<double>(), 0.05);
  EXPECT_EQ(r[7].run.set.back(), "preparation.time_step_safety=0.5");
  o.settings_rungs = false;
  EXPECT_EQ(ladder_rungs(base, o).size(), 2u);
  o.lambdas = {0.0};
  EXPECT_THROW(ladder_rungs(base, o), std::invalid_argument);
}

// The packings of one run (`demla compare --packings N`): the run's own lambda, so packing 1
// is the run itself (the same overrides, the same cache key as `demla compare` alone) and
// packing k adds its seed. Each rung keeps the overrides an older demla gave it (a
// cliff.lambda of its own), under whose key an older cache holds it.
TEST(Ladder, PackingOneIsTheRunItself) {
  RunSpec base;
  base.scene = "s.toml";
  base.set = {"cliff.lambda=100"};
  LadderOptions o;
  o.lambdas = {100.0};
  o.settings_rungs = false;
  o.seeds = 3;
  o.first_seed = 1;
  o.lambda_override = false;
  const std::vector<Rung> r = ladder_rungs(base, o);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].run.set, base.set);
  EXPECT_EQ(r[1].run.set, (std::vector<std::string>{"cliff.lambda=100", "cliff.seed=2"}));
  ASSERT_TRUE(r[0].legacy_set.has_value());
  EXPECT_EQ(*r[0].legacy_set, (std::vector<std::string>{"cliff.lambda=100", "cliff.lambda=100"}));
  EXPECT_EQ(*r[2].legacy_set, (std::vector<std::string>{"cliff.lambda=100", "cliff.lambda=100", "cliff.seed=3"}));
  // The ladder's rungs name their lambda, as before, and have no other key to be found under.
  o.lambda_override = true;
  const std::vector<Rung> l = ladder_rungs(base, o);
  EXPECT_EQ(l[0].run.set, (std::vector<std::string>{"cliff.lambda=100", "cliff.lambda=100"}));
  EXPECT_FALSE(l[0].legacy_set.has_value());
}

TEST(Ladder, RowHoldsTheErrorsAgainstTheLaSequence) {
  const json report = {{"scene", {{"particles", 1894}}},
                       {"dem", {{"wall_time_s", 61.0}, {"failures", json::array({1, 2})}}},
                       {"pairs", {{{"errors", {{"c_over_gammaH_vs_la", -0.3}, {"L_over_H_vs_la", -0.1}}}},
                                  {{"errors", {{"c_over_gammaH_vs_la", 0.1}, {"L_over_H_vs_la", 0.2}}}}}}};
  Rung rung;
  rung.name = "lambda-400";
  rung.lambda = 400;
  const json row = rung_row(rung, report);
  EXPECT_EQ(row["particles"].get<int>(), 1894);
  EXPECT_EQ(row["wall_time_s"].get<double>(), 61.0);
  EXPECT_EQ(row["error_c_first"].get<double>(), -0.3);
  EXPECT_NEAR(row["mean_abs_error_c"].get<double>(), 0.2, 1e-15);
  EXPECT_EQ(row["error_L_rel"][1].get<double>(), 0.2);
}

TEST(Ladder, ParetoFrontHoldsTheRungsNoOtherBeatsOnBoth) {
  // (time, |error|): a (10, 0.3), b (20, 0.1), c (30, 0.2) dominated by b, d (40, 0.05),
  // e (5, null): no error, never on the front.
  json rows = json::array();
  auto add = [&](double t, json e) { rows.push_back({{"wall_time_s", t}, {"error_c_first", e}}); };
  add(10, -0.3);
  add(20, 0.1);
  add(30, -0.2);
  add(40, 0.05);
  add(5, nullptr);
  mark_pareto(rows);
  EXPECT_TRUE(rows[0]["pareto"].get<bool>());
  EXPECT_TRUE(rows[1]["pareto"].get<bool>());
  EXPECT_FALSE(rows[2]["pareto"].get<bool>());
  EXPECT_TRUE(rows[3]["pareto"].get<bool>());
  EXPECT_FALSE(rows[4]["pareto"].get<bool>());
}

}  // namespace

// --ladder-seeds: per lambda the file's packing, then cliff.seed = first_seed + 1, ...; the
// settings rungs stay at the file's seed.
TEST(Ladder, SeedsGiveOneRungPerPackingAndLambda) {
  RunSpec base;
  base.scene = "s.toml";
  LadderOptions o;
  o.lambdas = {400, 200};
  o.settings_rungs = false;
  o.seeds = 3;
  o.first_seed = 7;
  const std::vector<Rung> r = ladder_rungs(base, o);
  ASSERT_EQ(r.size(), 6u);
  EXPECT_EQ(r[0].name, "lambda-400");
  EXPECT_TRUE(r[0].settings.empty());
  EXPECT_EQ(r[1].name, "lambda-400-seed-8");
  EXPECT_EQ(r[1].run.set, (std::vector<std::string>{"cliff.lambda=400", "cliff.seed=8"}));
  EXPECT_EQ(r[2].settings["cliff.seed"].get<int>(), 9);
  EXPECT_EQ(r[3].name, "lambda-200");
  EXPECT_EQ(r[5].name, "lambda-200-seed-9");
  o.seeds = 0;
  EXPECT_THROW(ladder_rungs(base, o), std::invalid_argument);
}

// The scatter per lambda against hand-computed statistics: errors +0.10, -0.20, +0.04 at
// lambda 200 (mean -0.02, sample variance ((0.12)^2 + (0.18)^2 + (0.06)^2) / 2 = 0.0252),
// one run at 400, and a settings rung and a rung without an error, both left out.
TEST(Ladder, ByLambdaGivesMeanSampleSdAndRangeOverThePackings) {
  const json rows = json::parse(R"([
    {"name": "lambda-400", "lambda": 400, "settings": {}, "error_c_first": -0.3, "error_L_rel": [-0.1], "wall_time_s": 10},
    {"name": "lambda-200", "lambda": 200, "settings": {}, "error_c_first": 0.10, "error_L_rel": [-0.2], "wall_time_s": 100},
    {"name": "lambda-200-seed-2", "lambda": 200, "settings": {"cliff.seed": 2}, "error_c_first": -0.20, "error_L_rel": [0.0], "wall_time_s": 120},
    {"name": "lambda-200-seed-3", "lambda": 200, "settings": {"cliff.seed": 3}, "error_c_first": 0.04, "error_L_rel": [0.1], "wall_time_s": 140},
    {"name": "lambda-200-seed-4", "lambda": 200, "settings": {"cliff.seed": 4}, "error_c_first": null, "wall_time_s": 5},
    {"name": "lambda-400-settle-5", "lambda": 400, "settings": {"weathering.settle_crossings": 5}, "error_c_first": 0.5, "wall_time_s": 9}
  ])");
  const json g = ladder_by_lambda(rows);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[0]["lambda"].get<double>(), 400.0);
  EXPECT_EQ(g[0]["runs"].get<int>(), 1);
  EXPECT_TRUE(g[0]["sd_error_c_first"].is_null());
  EXPECT_DOUBLE_EQ(g[0]["mean_error_c_first"].get<double>(), -0.3);
  EXPECT_EQ(g[1]["runs"].get<int>(), 3);
  EXPECT_NEAR(g[1]["mean_error_c_first"].get<double>(), -0.02, 1e-15);
  EXPECT_NEAR(g[1]["sd_error_c_first"].get<double>(), std::sqrt(0.0252), 1e-15);
  EXPECT_DOUBLE_EQ(g[1]["min_error_c_first"].get<double>(), -0.20);
  EXPECT_DOUBLE_EQ(g[1]["max_error_c_first"].get<double>(), 0.10);
  EXPECT_NEAR(g[1]["mean_error_L_first"].get<double>(), -0.1 / 3.0, 1e-15);
  EXPECT_DOUBLE_EQ(g[1]["mean_wall_time_s"].get<double>(), 120.0);
  // The mean's 95 % interval: t(0.975, 2 dof) = 4.302652729749464 (tables), times sd / sqrt(3);
  // the root mean square error sqrt((0.01 + 0.04 + 0.0016) / 3).
  const double half = 4.302652729749464 * std::sqrt(0.0252 / 3.0);
  EXPECT_NEAR(g[1]["ci95_low_error_c_first"].get<double>(), -0.02 - half, 1e-12);
  EXPECT_NEAR(g[1]["ci95_high_error_c_first"].get<double>(), -0.02 + half, 1e-12);
  EXPECT_NEAR(g[1]["rms_error_c_first"].get<double>(), std::sqrt(0.0516 / 3.0), 1e-15);
  EXPECT_TRUE(g[0]["ci95_low_error_c_first"].is_null());
  EXPECT_DOUBLE_EQ(g[0]["rms_error_c_first"].get<double>(), 0.3);
}

// The trend of |error| on log10(lambda) against a fit by hand: |errors| 0.1, 0.2, 0.4 at
// lambda 10, 100, 1000 (x = 1, 2, 3): slope Sxy / Sxx = 0.3 / 2 = 0.15 per decade, residuals
// 1/60, -1/30, 1/60, so SSE = 1/600 on 1 dof and the slope's standard error sqrt(SSE / Sxx) =
// sqrt(1/1200); t(0.975, 1 dof) = 12.706204736174705: the interval contains 0, not resolved.
// With the three packings at each of two lambdas below, the interval is clear of 0 one way or
// the other; a settings rung, a row without an error and too few points are left out.
TEST(Ladder, TrendOfTheErrorOnLambdaAgainstAFitByHand) {
  const json rows = json::parse(R"([
    {"name": "lambda-10", "lambda": 10, "settings": {}, "error_c_first": -0.1},
    {"name": "lambda-100", "lambda": 100, "settings": {}, "error_c_first": 0.2},
    {"name": "lambda-1000", "lambda": 1000, "settings": {}, "error_c_first": -0.4},
    {"name": "lambda-1000-seed-2", "lambda": 1000, "settings": {"cliff.seed": 2}, "error_c_first": null},
    {"name": "lambda-1000-settle-5", "lambda": 1000, "settings": {"weathering.settle_crossings": 5}, "error_c_first": 0.9}
  ])");
  const json t = ladder_trend(rows);
  EXPECT_EQ(t["points"].get<int>(), 3);
  EXPECT_EQ(t["lambdas"].get<int>(), 3);
  const double half = 12.706204736174705 * std::sqrt(1.0 / 1200.0);
  EXPECT_NEAR(t["slope_per_decade"].get<double>(), 0.15, 1e-14);
  EXPECT_NEAR(t["slope_ci95_low"].get<double>(), 0.15 - half, 1e-12);
  EXPECT_NEAR(t["slope_ci95_high"].get<double>(), 0.15 + half, 1e-12);
  EXPECT_EQ(t["verdict"].get<std::string>(), "not resolved");

  // Coarse errors 0.30, 0.32, 0.28 at lambda 400, fine 0.02, -0.01, 0.03 at 40: falling.
  const json falling = json::parse(R"([
    {"lambda": 400, "error_c_first": 0.30}, {"lambda": 400, "error_c_first": -0.32}, {"lambda": 400, "error_c_first": 0.28},
    {"lambda": 40, "error_c_first": 0.02}, {"lambda": 40, "error_c_first": -0.01}, {"lambda": 40, "error_c_first": 0.03}])");
  EXPECT_EQ(ladder_trend(falling)["verdict"].get<std::string>(), "falling");
  EXPECT_NEAR(ladder_trend(falling)["slope_per_decade"].get<double>(), (0.30 - 0.02), 1e-12);
  // The same with the lambdas swapped: the error grows as lambda falls.
  json rising = falling;
  for (json& r : rising) r["lambda"] = r["lambda"].get<double>() == 400 ? 40 : 400;
  EXPECT_EQ(ladder_trend(rising)["verdict"].get<std::string>(), "rising");
  // One lambda only, or two points: too few.
  const json one = json::parse(R"([{"lambda": 200, "error_c_first": 0.1}, {"lambda": 200, "error_c_first": 0.2},
                                   {"lambda": 200, "error_c_first": 0.3}])");
  EXPECT_EQ(ladder_trend(one)["verdict"].get<std::string>(), "too few runs");
  EXPECT_TRUE(ladder_trend(one)["slope_per_decade"].is_null());
  EXPECT_EQ(ladder_trend(json::array())["verdict"].get<std::string>(), "too few runs");
}

namespace {

// A rung for a comparison made elsewhere (--ladder-add): lambda from the report's scene,
// settings from its overrides (cliff.lambda left out, numbers as numbers), named like the
// ladder's own; a report without scene.lambda or with an override without '=' is refused.
TEST(Ladder, AddedRungFromAReportMadeElsewhere) {
  const json seed = json::parse(R"({"scene": {"lambda": 66.7, "overrides": ["cliff.seed=3", "cliff.lambda=66.7"]}})");
  const Rung a = added_rung(seed);
  EXPECT_EQ(a.name, "lambda-66.7-seed-3");
  EXPECT_EQ(a.lambda, 66.7);
  EXPECT_EQ(a.settings, json::parse(R"({"cliff.seed": 3})"));
  const Rung b = added_rung(json::parse(R"({"scene": {"lambda": 400, "overrides": ["weathering.settle_crossings=5"]}})"));
  EXPECT_EQ(b.name, "lambda-400-weathering.settle_crossings-5");
  EXPECT_EQ(b.settings, json::parse(R"({"weathering.settle_crossings": 5.0})"));
  const Rung c = added_rung(json::parse(R"({"scene": {"lambda": 200, "overrides": []}})"));
  EXPECT_EQ(c.name, "lambda-200");
  EXPECT_TRUE(c.settings.empty());
  // As a row: a resolution row (seed only) that ladder_by_lambda counts.
  const json report = json::parse(R"({"scene": {"lambda": 66.7, "particles": 69000, "overrides": ["cliff.seed=3"]},
    "dem": {"wall_time_s": 2000, "failures": [{}]}, "pairs": [{"errors": {"c_over_gammaH_vs_la": 0.05, "L_over_H_vs_la": -0.2}}]})");
  const json row = rung_row(added_rung(report), report);
  EXPECT_DOUBLE_EQ(row["error_c_first"].get<double>(), 0.05);
  EXPECT_EQ(ladder_by_lambda(json::array({row}))[0]["runs"].get<int>(), 1);
  EXPECT_THROW(added_rung(json::parse(R"({"dem": {}})")), std::invalid_argument);
  EXPECT_THROW(added_rung(json::parse(R"({"scene": {"lambda": 1, "overrides": ["oops"]}})")), std::invalid_argument);
}

}  // namespace
