// The L window (window.cpp): the range of crest retreat of the mechanisms within a fraction of
// the critical c/(gamma H), against an independent brute-force search over (lower exit, upper
// exit, turn angle) that shares only the mechanism's evaluation with the library.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "demla/la/critical.hpp"
#include "demla/la/sequence.hpp"
#include "demla/la/window.hpp"
#include "la_reference.hpp"

namespace {

using namespace demla::la;
constexpr double deg = std::numbers::pi / 180.0;

struct Critical {
  Profile profile;
  CriticalResult result;
};

Critical vertical(double phi_deg) {
  Profile p = demla::test::unit_slope(90.0);
  CriticalResult r = find_critical_mechanism(p, std::tan(phi_deg * deg), 1.0, SearchOptions{});
  return {p, r};
}

// Brute force at one upper exit of the unit vertical cliff (crest at the origin's vertical):
// the largest c/(gamma H) over lower exits at the toe and up the face (every 0.01 H to 0.3 H)
// and turn angles on a grid of 300 in (0, 1.6] rad, the best refined by golden sections in the
// turn angle; the lower exit's height then refined likewise.
double brute_max_c(const Profile& p, double tan_phi, double upper_x) {
  const auto c_at = [&](double y, double span) {
    const ProfilePoint lower = y <= 0.0 ? p.face_point(0.0) : p.face_point(y);
    const MechanismTrial t = make_mechanism(p, lower, upper_x, span, tan_phi);
    return t.admissible() ? t.mechanism.c_over_gamma_m : 0.0;
  };
  const auto golden = [](auto f, double a, double b) {
    const double r = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - r * (b - a), x2 = a + r * (b - a);
    double f1 = f(x1), f2 = f(x2);
    for (int i = 0; i < 80; ++i) {
      if (f1 < f2) {
        a = x1; x1 = x2; f1 = f2; x2 = a + r * (b - a); f2 = f(x2);
      } else {
        b = x2; x2 = x1; f2 = f1; x1 = b - r * (b - a); f1 = f(x1);
      }
    }
    return std::max(f1, f2);
  };
  const int n_span = 300;
  const double ds = 1.6 / n_span;
  const auto best_span = [&](double y) {
    double best = 0.0;
    int at = 1;
    for (int i = 1; i <= n_span; ++i) {
      const double v = c_at(y, i * ds);
      if (v > best) { best = v; at = i; }
    }
    if (best <= 0.0) return 0.0;
    return std::max(best, golden([&](double s) { return c_at(y, s); }, std::max(1e-6, (at - 1) * ds), (at + 1) * ds));
  };
  double best = 0.0;
  int at = 0;
  for (int j = 0; j <= 30; ++j) {
    const double v = best_span(0.01 * j);
    if (v > best) { best = v; at = j; }
  }
  if (at > 0) best = std::max(best, golden(best_span, 0.01 * (at - 1), 0.01 * (at + 1)));
  return best;
}

// An end of { brute(L) >= target } by bisection between a point inside and one outside.
double brute_end(const Profile& p, double tan_phi, double target, double inside, double outside) {
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (inside + outside);
    (brute_max_c(p, tan_phi, mid) >= target ? inside : outside) = mid;
  }
  return 0.5 * (inside + outside);
}

// The largest c/(gamma H) of a block behind a crack at x_t of depth d on the unit vertical
// cliff, independently of the library: spirals through the tip (x_t, 1 - d) and a lower exit at
// the toe or up the face (every 0.02 H to 0.2 H), turning by span (grid of 150 in (0, 1.5],
// then golden sections), the block a polygon (the face from the lower exit, the top to x_t, the
// crack, 400 points of the spiral) in the soil (x > 0 or y < 0, and y < 1), not back across the
// crack, the centre above the top.
double brute_cracked_max_c(double tan_phi, double d, double xt) {
  const auto c_at = [&](double y0, double span) {
    const Vec2 tip(xt, 1.0 - d), lower(0.0, y0);
    const LogSpiral sp = LogSpiral::through(tip, lower, span, tan_phi);
    if (!(sp.centre_m.y() >= 1.0) || !(xt > 0.0) || !(1.0 - d > y0)) return 0.0;
    std::vector<Vec2> poly = {lower, Vec2(0.0, 1.0), Vec2(xt, 1.0)};
    constexpr int n = 400;
    for (int i = 0; i <= n; ++i) {
      const Vec2 q = sp.point_m(sp.theta0_rad + span * i / n);
      if (i > 0 && i < n && ((q.x() <= 0.0 && q.y() >= 0.0) || q.y() >= 1.0)) return 0.0;
      if (i > 0 && q.x() >= xt && q.y() >= 1.0 - d) return 0.0;
      poly.push_back(q);
    }
    double area = 0.0, sx = 0.0;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Vec2& u = poly[i];
      const Vec2& v = poly[(i + 1) % poly.size()];
      const double c = u.x() * v.y() - v.x() * u.y();
      area += 0.5 * c;
      sx += c * (u.x() + v.x()) / 6.0;
    }
    area = -area;
    const double work = -sx - sp.centre_m.x() * area;
    return area > 0.0 && work > 0.0 ? work / sp.r2_integral_m2(sp.theta0_rad, sp.theta0_rad + span) : 0.0;
  };
  const auto golden = [](auto f, double a, double b) {
    const double r = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - r * (b - a), x2 = a + r * (b - a), f1 = f(x1), f2 = f(x2);
    for (int i = 0; i < 60; ++i) {
      if (f1 < f2) { a = x1; x1 = x2; f1 = f2; x2 = a + r * (b - a); f2 = f(x2); }
      else { b = x2; x2 = x1; f2 = f1; x1 = b - r * (b - a); f1 = f(x1); }
    }
    return std::max(f1, f2);
  };
  double best = 0.0;
  for (int j = 0; j <= 10; ++j) {
    const double y0 = 0.02 * j;
    double b = 0.0;
    int at = 1;
    for (int i = 1; i <= 150; ++i) {
      const double v = c_at(y0, 0.01 * i);
      if (v > b) { b = v; at = i; }
    }
    if (b > 0.0) b = std::max(b, golden([&](double sv) { return c_at(y0, sv); }, std::max(1e-4, 0.01 * (at - 1)), 0.01 * (at + 1)));
    best = std::max(best, b);
  }
  return best;
}

// With a crack of depth 0.3 H (phi = 34, vertical): L is the crack's mouth; the window holds the
// critical 0.3605 and its ends agree with the independent brute force to 1e-4 H (measured:
// [0.317554, 0.405412], the brute force the same to 6e-7).
TEST(LWindow, ACrackOfGivenDepthHasItsWindowAboutItsMouth) {
  const double tan_phi = std::tan(34.0 * deg);
  const Profile p = demla::test::unit_slope(90.0);
  SearchOptions o;
  o.crack.mode = CrackMode::given_depth;
  o.crack.depth_over_H = 0.3;
  const CriticalResult c = find_critical_mechanism(p, tan_phi, 1.0, o);
  ASSERT_TRUE(c.found);
  WindowOptions wo;
  const LWindow w = l_over_h_window(p, tan_phi, 1.0, o, c.mechanism, wo, p.crest_m().x());
  ASSERT_TRUE(w.found) << w.message;
  EXPECT_NEAR(w.L_over_H_critical, c.mechanism.crack_mouth_m.x(), 1e-15);
  EXPECT_NEAR(w.c_over_gammaH_at_critical_L, c.c_over_gammaH, 1e-7);
  EXPECT_LT(w.L_over_H_lo, w.L_over_H_critical);
  EXPECT_GT(w.L_over_H_hi, w.L_over_H_critical);
  const double target = w.c_over_gammaH_target;
  EXPECT_NEAR(brute_cracked_max_c(tan_phi, 0.3, w.L_over_H_critical), c.c_over_gammaH, 1e-6);
  const auto end = [&](double inside, double outside) {
    for (int i = 0; i < 24; ++i) {
      const double mid = 0.5 * (inside + outside);
      (brute_cracked_max_c(tan_phi, 0.3, mid) >= target ? inside : outside) = mid;
    }
    return 0.5 * (inside + outside);
  };
  EXPECT_NEAR(w.L_over_H_lo, end(w.L_over_H_critical, 0.2), 1e-4);
  EXPECT_NEAR(w.L_over_H_hi, end(w.L_over_H_critical, 0.6), 1e-4);
}

// phi = 34 deg, vertical cliff, f = 1 %: the window holds the critical L/H = 0.4622 and is
// [0.3932, 0.5334] (measured, and by the brute force below to 1e-6). An independent review's
// [0.395, 0.535] is corrected: its lower end lies inside the window, its upper end 0.0016 H
// beyond it (checked below: g(0.535) is under the 1 % target).
TEST(LWindow, PhiThirtyFourVerticalHoldsTheCriticalRetreat) {
  const Critical c = vertical(34.0);
  ASSERT_TRUE(c.result.found);
  const LWindow w = l_over_h_window(c.profile, std::tan(34.0 * deg), 1.0, SearchOptions{}, c.result.mechanism, 0.01);
  ASSERT_TRUE(w.found) << w.message;
  EXPECT_NEAR(w.L_over_H_critical, 0.4622, 1e-4);
  EXPECT_LT(w.L_over_H_lo, w.L_over_H_critical);
  EXPECT_GT(w.L_over_H_hi, w.L_over_H_critical);
  EXPECT_EQ(w.lo_end, WindowEnd::root);
  EXPECT_EQ(w.hi_end, WindowEnd::root);
  EXPECT_NEAR(w.L_over_H_lo, 0.3932, 1e-4);
  EXPECT_NEAR(w.L_over_H_hi, 0.5334, 1e-4);
  const FixedExitBest beyond = max_c_at_upper_exit(c.profile, std::tan(34.0 * deg), 1.0, SearchOptions{}, 0.535, 0.0);
  EXPECT_LT(beyond.c_over_gammaH, w.c_over_gammaH_target);
  // At a root, g is the target; g at the critical L is c_crit.
  EXPECT_NEAR(w.c_over_gammaH_lo, w.c_over_gammaH_target, 1e-6 * w.c_over_gammaH_target);
  EXPECT_NEAR(w.c_over_gammaH_hi, w.c_over_gammaH_target, 1e-6 * w.c_over_gammaH_target);
  EXPECT_NEAR(w.c_over_gammaH_at_critical_L, c.result.c_over_gammaH, 1e-8);
  EXPECT_FALSE(w.second_region) << w.message;
  EXPECT_GT(w.profile_evaluations, 10);
  EXPECT_GT(w.evaluations, w.profile_evaluations);
}

// The ends against the brute force (its own critical c as the reference): within 1e-4 H
// (measured: the same to 1e-6).
TEST(LWindow, AgreesWithABruteForceGrid) {
  const double tan_phi = std::tan(34.0 * deg);
  const Critical c = vertical(34.0);
  const LWindow w = l_over_h_window(c.profile, tan_phi, 1.0, SearchOptions{}, c.result.mechanism, 0.01);
  ASSERT_TRUE(w.found) << w.message;
  // The brute force's own critical c: the best over upper exits every 0.005 H, refined.
  double best = 0.0, best_L = 0.0;
  for (double L = 0.30; L <= 0.65; L += 0.005) {
    const double v = brute_max_c(c.profile, tan_phi, L);
    if (v > best) { best = v; best_L = L; }
  }
  {  // refined by golden sections in L
    double a = best_L - 0.005, b = best_L + 0.005;
    const double r = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - r * (b - a), x2 = a + r * (b - a);
    double f1 = brute_max_c(c.profile, tan_phi, x1), f2 = brute_max_c(c.profile, tan_phi, x2);
    for (int i = 0; i < 30; ++i) {
      if (f1 < f2) {
        a = x1; x1 = x2; f1 = f2; x2 = a + r * (b - a); f2 = brute_max_c(c.profile, tan_phi, x2);
      } else {
        b = x2; x2 = x1; f2 = f1; x1 = b - r * (b - a); f1 = brute_max_c(c.profile, tan_phi, x1);
      }
    }
    best_L = 0.5 * (a + b);
    best = std::max(f1, f2);
  }
  EXPECT_NEAR(best, c.result.c_over_gammaH, 1e-8);
  EXPECT_NEAR(best_L, w.L_over_H_critical, 0.005);
  const double target = 0.99 * best;
  const double lo = brute_end(c.profile, tan_phi, target, best_L, 0.2);
  const double hi = brute_end(c.profile, tan_phi, target, best_L, 0.8);
  std::printf("brute force: critical L/H %.6f c %.9f, window [%.6f, %.6f]; library [%.6f, %.6f]\n", best_L, best, lo,
              hi, w.L_over_H_lo, w.L_over_H_hi);
  EXPECT_NEAR(w.L_over_H_lo, lo, 1e-4);
  EXPECT_NEAR(w.L_over_H_hi, hi, 1e-4);
  // And the library's g against the brute force at the ends and the middle.
  for (const double L : {w.L_over_H_lo, w.L_over_H_critical, w.L_over_H_hi}) {
    const FixedExitBest g = max_c_at_upper_exit(c.profile, tan_phi, 1.0, SearchOptions{}, L, 0.0);
    ASSERT_TRUE(g.found);
    EXPECT_NEAR(g.c_over_gammaH, brute_max_c(c.profile, tan_phi, L), 1e-6) << L;
  }
}

// The window shrinks to the critical L as f -> 0 (its width grows as sqrt(f) about a smooth
// maximum) and is nested: wider for larger f.
TEST(LWindow, ShrinksToTheCriticalRetreatAndWidensWithTheFraction) {
  const double tan_phi = std::tan(34.0 * deg);
  const Critical c = vertical(34.0);
  double prev_lo = 0.0, prev_hi = 0.0;
  bool first = true;
  for (const double f : {1e-6, 1e-4, 1e-2, 5e-2}) {
    const LWindow w = l_over_h_window(c.profile, tan_phi, 1.0, SearchOptions{}, c.result.mechanism, f);
    ASSERT_TRUE(w.found) << f << ": " << w.message;
    EXPECT_LE(w.L_over_H_lo, w.L_over_H_critical) << f;
    EXPECT_GE(w.L_over_H_hi, w.L_over_H_critical) << f;
    if (f == 1e-6) {
      EXPECT_LT(w.L_over_H_hi - w.L_over_H_lo, 2e-3);
    }
    if (!first) {
      EXPECT_LT(w.L_over_H_lo, prev_lo) << f;
      EXPECT_GT(w.L_over_H_hi, prev_hi) << f;
    }
    first = false;
    prev_lo = w.L_over_H_lo;
    prev_hi = w.L_over_H_hi;
  }
}

// A later failure: L from the original crest, inside the range behind the current crest.
TEST(LWindow, ALaterFailureIsMeasuredFromTheOriginalCrest) {
  SequenceScene s;
  s.height_m = 1.0;
  s.failures = 2;
  const SequenceResult r = run_failure_sequence(s);
  ASSERT_EQ(r.failures.size(), 2u);
  WindowOptions wo;
  wo.fraction = 0.01;
  const double crest0 = r.profiles[0].crest_m().x();
  const LWindow w = l_over_h_window(r.profiles[1], std::tan(34.0 * deg), 1.0, s.search, r.failures[1].mechanism, wo, crest0);
  ASSERT_TRUE(w.found) << w.message;
  EXPECT_NEAR(w.L_over_H_critical, r.failures[1].L_over_H, 1e-12);
  EXPECT_NEAR(w.L_over_H_range_lo, r.failures[0].L_over_H, 1e-12);
  EXPECT_GT(w.L_over_H_lo, w.L_over_H_range_lo);
  EXPECT_LT(w.L_over_H_lo, w.L_over_H_critical);
  EXPECT_GT(w.L_over_H_hi, w.L_over_H_critical);
}

TEST(LWindow, RefusesAFractionOutsideItsRange) {
  const Critical c = vertical(34.0);
  for (const double f : {0.0, 1.0, -0.1, std::nan("")}) {
    try {
      (void)l_over_h_window(c.profile, std::tan(34.0 * deg), 1.0, SearchOptions{}, c.result.mechanism, f);
      ADD_FAILURE() << f;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("window.fraction"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("in (0, 1)"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
