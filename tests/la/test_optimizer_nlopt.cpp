// The optimiser interface over NLopt: it finds known maxima, respects the box and the
// budgets, reports statuses and counts, treats penalties and non-finite values safely, and
// validates its options by name.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "demla/la/optimizer.hpp"

namespace demla::la {
namespace {

// A smooth bump with its maximum 2.5 at (0.3, 0.7, 0.45) and a penalised corner region.
double bump(std::span<const double> x) {
  if (x[0] > 0.8 && x[1] < 0.2) return -1.0;
  const double d = std::pow(x[0] - 0.3, 2) + 2.0 * std::pow(x[1] - 0.7, 2) + 0.5 * std::pow(x[2] - 0.45, 2);
  return 2.5 - d;
}

const std::array<double, 3> lo{0.0, 0.0, 0.0};
const std::array<double, 3> hi{1.0, 1.0, 1.0};

TEST(Optimizer, DirectThenBobyqaFindsTheMaximum) {
  OptimizerOptions o;
  const auto opt = make_optimizer(o);
  int calls = 0;
  const OptimizeResult r = opt->maximize([&](std::span<const double> x) { ++calls; return bump(x); }, lo, hi);
  ASSERT_EQ(r.x.size(), 3u);
  EXPECT_NEAR(r.x[0], 0.3, 1e-5);
  EXPECT_NEAR(r.x[1], 0.7, 1e-5);
  EXPECT_NEAR(r.x[2], 0.45, 1e-5);
  EXPECT_NEAR(r.value, 2.5, 1e-10);
  EXPECT_EQ(r.evaluations(), calls);
  EXPECT_LE(r.global.evaluations, o.global_max_evaluations + 1);
  EXPECT_LE(r.local.evaluations, o.local_max_evaluations + 1);
  EXPECT_EQ(r.global.algorithm, "GN_DIRECT_L");
  EXPECT_EQ(r.global.status, "MAXEVAL_REACHED");
  EXPECT_GT(r.global.status_code, 0);
  EXPECT_GT(r.local.status_code, 0);
  EXPECT_FALSE(r.failed());
}

TEST(Optimizer, OtherAlgorithmsAndGrid) {
  for (const char* g : {"GN_DIRECT", "GN_ORIG_DIRECT_L", "GN_CRS2_LM", "GRID"}) {
    for (const char* l : {"LN_BOBYQA", "LN_COBYLA", "LN_NELDERMEAD"}) {
      OptimizerOptions o;
      o.global_algorithm = g;
      o.local_algorithm = l;
      o.global_max_evaluations = 400;
      o.local_max_evaluations = 600;
      const OptimizeResult r = make_optimizer(o)->maximize(bump, lo, hi);
      EXPECT_NEAR(r.value, 2.5, 1e-8) << g << " + " << l;
      EXPECT_FALSE(r.failed()) << g << " + " << l << ": " << r.global.status << " / " << r.local.status;
    }
  }
}

TEST(Optimizer, GridUsesAtMostItsBudget) {
  OptimizerOptions o;
  o.global_algorithm = "GRID";
  const auto opt = make_optimizer(o);
  const OptimizeResult r = opt->global_pass(bump, lo, hi, 130);
  EXPECT_EQ(r.global.evaluations, 125);  // 5^3 <= 130 < 6^3
  EXPECT_EQ(r.local.status, "skipped");
}

TEST(Optimizer, LocalPassNeverReturnsWorseThanItsStart) {
  OptimizerOptions o;
  o.local_max_evaluations = 5;  // far too few to converge
  const auto opt = make_optimizer(o);
  const std::array<double, 3> start{0.31, 0.69, 0.44};
  const OptimizeResult r = opt->local_pass(bump, lo, hi, start);
  EXPECT_GE(r.value, bump(start));
  EXPECT_EQ(r.global.status, "skipped");
  EXPECT_LE(r.local.evaluations, 6);
}

TEST(Optimizer, NonFiniteObjectiveValuesAreNeverTheAnswer) {
  OptimizerOptions o;
  const auto opt = make_optimizer(o);
  const OptimizeResult r = opt->maximize(
      [](std::span<const double> x) {
        if (x[0] < 0.5) return std::numeric_limits<double>::quiet_NaN();
        return 1.0 - std::pow(x[0] - 0.75, 2) - std::pow(x[1] - 0.5, 2) - std::pow(x[2] - 0.5, 2);
      },
      lo, hi);
  EXPECT_TRUE(std::isfinite(r.value));
  EXPECT_NEAR(r.value, 1.0, 1e-8);
}

TEST(Optimizer, OptionsAreValidatedByName) {
  auto expect_bad = [](OptimizerOptions o, const std::string& field) {
    try {
      o.validate();
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  OptimizerOptions o;
  o.global_algorithm = "GN_NOT_A_THING";
  expect_bad(o, "global_algorithm");
  o = {};
  o.global_algorithm = "LN_BOBYQA";  // a local algorithm in the global slot
  expect_bad(o, "global_algorithm");
  o = {};
  o.local_algorithm = "LD_MMA";  // needs gradients
  expect_bad(o, "local_algorithm");
  o = {};
  o.global_max_evaluations = 0;
  expect_bad(o, "global_max_evaluations");
  o = {};
  o.local_xtol_rel = 0.0;
  expect_bad(o, "local_xtol_rel");
  o = {};
  o.local_initial_step = 0.9;
  expect_bad(o, "local_initial_step");
  EXPECT_THROW(make_optimizer(o), std::invalid_argument);
  const auto ok = make_optimizer(OptimizerOptions{});
  const std::array<double, 2> bad_lo{0.0, 1.0};
  const std::array<double, 2> bad_hi{1.0, 1.0};
  EXPECT_THROW(ok->maximize([](std::span<const double>) { return 0.0; }, bad_lo, bad_hi), std::invalid_argument);
}

}  // namespace
}  // namespace demla::la
