// compare/src/progress.cpp: durations as text, the ETA estimates against hand computations,
// and counts in agreement with their noun.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "demla/compare/progress.hpp"

namespace {

using namespace demla::compare;

TEST(Progress, DurationsAsText) {
  EXPECT_EQ(format_duration(0.0), "0 s");
  EXPECT_EQ(format_duration(0.4), "0 s");
  EXPECT_EQ(format_duration(42.4), "42 s");
  EXPECT_EQ(format_duration(59.6), "1 min 00 s");
  EXPECT_EQ(format_duration(185.0), "3 min 05 s");
  EXPECT_EQ(format_duration(3599.0), "59 min 59 s");
  EXPECT_EQ(format_duration(7800.0), "2 h 10 min");
  EXPECT_EQ(format_duration(-1.0), "?");
  EXPECT_EQ(format_duration(std::nan("")), "?");
  EXPECT_EQ(format_duration(std::numeric_limits<double>::infinity()), "?");
}

// A quarter done in 30 s: 90 s left at that rate; done: nothing left; no progress: unknown.
TEST(Progress, EtaFromTheFractionDone) {
  EXPECT_DOUBLE_EQ(*eta_from_fraction(25.0, 100.0, 30.0), 90.0);
  EXPECT_DOUBLE_EQ(*eta_from_fraction(3.0, 27.0, 12.0), 96.0);
  EXPECT_DOUBLE_EQ(*eta_from_fraction(100.0, 100.0, 30.0), 0.0);
  EXPECT_DOUBLE_EQ(*eta_from_fraction(120.0, 100.0, 30.0), 0.0);
  EXPECT_FALSE(eta_from_fraction(0.0, 100.0, 30.0));
  EXPECT_FALSE(eta_from_fraction(5.0, 100.0, std::nan("")));
}

// 0.1 -> 0.025 in 20 s is two halvings: the third, to 0.0125, takes 10 s more; to 0.01,
// 20 ln(2.5) / ln(4) s more.
TEST(Progress, EtaToAThresholdAtTheDecaySoFar) {
  EXPECT_NEAR(*eta_to_threshold(0.1, 0.025, 0.0125, 20.0), 10.0, 1e-12);
  EXPECT_NEAR(*eta_to_threshold(0.1, 0.025, 0.01, 20.0), 20.0 * std::log(2.5) / std::log(4.0), 1e-12);
  EXPECT_DOUBLE_EQ(*eta_to_threshold(0.1, 0.009, 0.01, 20.0), 0.0);
  EXPECT_FALSE(eta_to_threshold(0.1, 0.1, 0.01, 20.0));   // no decay yet
  EXPECT_FALSE(eta_to_threshold(0.1, 0.2, 0.01, 20.0));   // rising
  EXPECT_FALSE(eta_to_threshold(0.1, 0.05, 0.01, 0.0));   // no time yet
  EXPECT_FALSE(eta_to_threshold(0.0, 0.05, 0.01, 10.0));  // no start value
}

TEST(Progress, EtaText) {
  EXPECT_EQ(eta_text(185.0), "ETA 3 min 05 s");
  EXPECT_EQ(eta_text(std::nullopt), "ETA unknown");
}

TEST(Progress, CountsAgreeWithTheirNoun) {
  EXPECT_EQ(counted(0, "failure"), "0 failures");
  EXPECT_EQ(counted(1, "failure"), "1 failure");
  EXPECT_EQ(counted(2, "failure"), "2 failures");
  EXPECT_EQ(counted(1, "disc"), "1 disc");
  EXPECT_EQ(counted(1894, "disc"), "1894 discs");
  EXPECT_EQ(counted(1, "biaxial test"), "1 biaxial test");
  EXPECT_EQ(counted(3, "case ran", "cases ran"), "3 cases ran");
  EXPECT_EQ(counted(1, "case ran", "cases ran"), "1 case ran");
}

}  // namespace
