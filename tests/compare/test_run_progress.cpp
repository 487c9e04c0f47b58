// compare/src/run_progress.cpp: the text of a progress report says the stage, the step, the
// part done and the time left as the report gives them, what an equilibrium stage waits for
// (with the step cap's bound when its time is unknown), and "done" at a stage's end.
#include "demla/compare/run_progress.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "demla/compare/progress.hpp"

namespace {

using namespace demla::compare;
using demla::dem::RunProgress;

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(RunProgress, TextSaysTheStageThePartDoneAndTheTimeLeft) {
  RunProgress p;
  p.label = "stage 2/25 'expand 2/19'";
  p.fraction = 0.4;
  p.eta_s = 185.0;
  p.steps_per_s = 850.0;
  const std::string t = progress_text(p, 1200, 0.5);
  EXPECT_TRUE(has(t, "stage 2/25 'expand 2/19': step 1200 40.0%")) << t;
  EXPECT_TRUE(has(t, "850 steps/s")) << t;
  EXPECT_TRUE(has(t, eta_text(185.0))) << t;
  // A run without stages: no label; nothing known: unknown.
  const std::string u = progress_text(RunProgress{}, 7, 0.0);
  EXPECT_EQ(u.rfind("step 7  ", 0), 0u) << u;
  EXPECT_TRUE(has(u, eta_text(std::nullopt))) << u;
}

TEST(RunProgress, EquilibriumStageSaysWhatItWaitsForAndTheCapsBound) {
  RunProgress p;
  p.unbalanced_target = 1.0e-3;
  p.eta_at_most_s = 120.0;
  std::string t = progress_text(p, 100, 0.1);
  EXPECT_TRUE(has(t, eta_text(std::nullopt) + " to unbalanced < 0.001 (at most " + format_duration(120.0) + ")")) << t;
  p.eta_s = 30.0;  // once the decay tells it, the cap's bound is not shown
  t = progress_text(p, 100, 0.1);
  EXPECT_TRUE(has(t, eta_text(30.0) + " to unbalanced < 0.001")) << t;
  EXPECT_FALSE(has(t, "at most")) << t;
  p.final = true;
  t = progress_text(p, 100, 0.1);
  EXPECT_TRUE(has(t, "  done")) << t;
  EXPECT_FALSE(has(t, "ETA")) << t;
}

// A fronts run's progress goes to the earlier of its years limit and the cliff's full
// weathering (set a: 100 yr and 58.8 yr: the line said "of 100 yr" and an ETA for 100 years
// while the run ended at 58.8); no front moving (infinity): the limit.
TEST(RunProgress, FrontsRunGoesToTheEarlierOfItsLimitAndTheFullWeathering) {
  demla::dem::CliffWeatheringStart w;
  w.policy = demla::dem::WeatheringPolicy::fronts;
  w.max_years = 100.0;
  w.fully_weathered_yr = 58.78;
  EXPECT_DOUBLE_EQ(fronts_horizon_yr(w), 58.78);
  w.fully_weathered_yr = 17143.0;
  w.max_years = 15000.0;
  EXPECT_DOUBLE_EQ(fronts_horizon_yr(w), 15000.0);
  w.fully_weathered_yr = std::numeric_limits<double>::infinity();
  EXPECT_DOUBLE_EQ(fronts_horizon_yr(w), 15000.0);
}

}  // namespace
