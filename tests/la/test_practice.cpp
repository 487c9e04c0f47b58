// Factor of safety, critical height and stability charts (limit_analysis/src/practice.cpp),
// against their definitions and an independent brute-force search (la_reference.hpp: Chen's
// two angles on a grid, blocks integrated by polar quadrature).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <tuple>

#include "demla/la/practice.hpp"
#include "demla_test/tolerance.hpp"
#include "la_reference.hpp"

namespace demla::la {
namespace {

constexpr double deg = std::numbers::pi / 180.0;

using test::unit_slope;

SlopeInput slope(double c_kPa, double phi, double beta, double h = 10.0, double gamma_kN = 20.0) {
  SlopeInput in;
  in.cohesion_Pa = c_kPa * 1e3;
  in.phi_deg = phi;
  in.beta_deg = beta;
  in.height_m = h;
  in.unit_weight_N_per_m3 = gamma_kN * 1e3;
  return in;
}

TEST(Practice, FactorOfSafetyIsOneAtTheCriticalCohesion) {
  const FirstFailure f = first_failure(34.0, 90.0);
  ASSERT_TRUE(f.found);
  SlopeInput in = slope(0.0, 34.0, 90.0, 40.0, 20.0);
  in.cohesion_Pa = f.c_over_gammaH * in.unit_weight_N_per_m3 * in.height_m;
  const FactorOfSafetyResult r = factor_of_safety(in);
  ASSERT_TRUE(r.found) << r.message;
  EXPECT_EQ(r.factor, 1.0) << r.message;
  EXPECT_EQ(r.phi_factored_deg, 34.0);
  EXPECT_REL_NEAR(r.critical_cohesion_Pa, 110.127e3, 1e-5);
  // A little more cohesion: F > 1 and found by root finding; a little less: F < 1.
  in.cohesion_Pa *= 1.05;
  const FactorOfSafetyResult up = factor_of_safety(in);
  ASSERT_TRUE(up.found) << up.message;
  EXPECT_GT(up.factor, 1.0);
  in.cohesion_Pa /= 1.05 * 1.05;
  const FactorOfSafetyResult down = factor_of_safety(in);
  ASSERT_TRUE(down.found) << down.message;
  EXPECT_LT(down.factor, 1.0);
}

TEST(Practice, FactorOfSafetyMatchesABruteForceSearch) {
  // At the library's F the reduced strengths are just critical by the independent search,
  // and 0.1 % either side of F they are clearly not: the brute force brackets the root.
  for (const SlopeInput& in : {slope(50.0, 20.0, 60.0), slope(30.0, 30.0, 90.0), slope(80.0, 10.0, 75.0, 20.0)}) {
    const FactorOfSafetyResult r = factor_of_safety(in);
    ASSERT_TRUE(r.found) << r.message;
    ASSERT_EQ(r.critical.pass, "toe");  // the brute force searches toe mechanisms
    const Profile p = unit_slope(in.beta_deg);
    const double gamma_h = in.unit_weight_N_per_m3 * in.height_m;
    auto brute_n = [&](double f) { return test::brute_force_toe(p, std::tan(in.phi_deg * deg) / f).c; };
    const double n = brute_n(r.factor);
    ASSERT_GT(n, 0.0);
    EXPECT_REL_NEAR(in.cohesion_Pa / (r.factor * gamma_h), n, 2e-6) << "phi " << in.phi_deg << " beta " << in.beta_deg;
    EXPECT_GT(in.cohesion_Pa / (r.factor * 0.999 * gamma_h), brute_n(r.factor * 0.999));
    EXPECT_LT(in.cohesion_Pa / (r.factor * 1.001 * gamma_h), brute_n(r.factor * 1.001));
    EXPECT_NEAR(r.phi_factored_deg, std::atan(std::tan(in.phi_deg * deg) / r.factor) / deg, 1e-12);
    EXPECT_DOUBLE_EQ(r.cohesion_factored_Pa, in.cohesion_Pa / r.factor);
  }
}

TEST(Practice, FactorOfSafetyWithoutFrictionIsLinearInCohesion) {
  // phi = 0: N does not depend on F, so F = c / (gamma H N(0, beta)) exactly.
  const FirstFailure f = first_failure(0.0, 70.0);
  ASSERT_TRUE(f.found);
  const SlopeInput in = slope(40.0, 0.0, 70.0);
  const FactorOfSafetyResult r = factor_of_safety(in);
  ASSERT_TRUE(r.found) << r.message;
  EXPECT_REL_NEAR(r.factor, 40e3 / (200e3 * f.c_over_gammaH), 1e-9);
}

TEST(Practice, CohesionlessFactorIsTheInfiniteSlopeValue) {
  const FactorOfSafetyResult r = factor_of_safety(slope(0.0, 30.0, 40.0));
  ASSERT_TRUE(r.found);
  EXPECT_DOUBLE_EQ(r.factor, std::tan(30.0 * deg) / std::tan(40.0 * deg));
  const FactorOfSafetyResult cut = factor_of_safety(slope(0.0, 30.0, 90.0));
  ASSERT_TRUE(cut.found);
  EXPECT_EQ(cut.factor, 0.0);
}

TEST(Practice, ZeroFrictionGentleSlopesUseTaylorsDeepCircle) {
  // phi = 0, beta = 30: the critical mechanism is a circle of unbounded depth (gamma H / c ->
  // 5.52): the first failure, the factor of safety (F = c / (gamma H N), phi = 0) and the
  // critical height all use that supremum.
  const FirstFailure f = first_failure(0.0, 30.0);
  ASSERT_TRUE(f.found) << f.message;
  EXPECT_EQ(f.extent, Extent::infinite_size);
  EXPECT_EQ(f.c_over_gammaH, deep_circle_c_over_gammaH(1.0));
  EXPECT_EQ(f.pass, "deep_circle");
  const FactorOfSafetyResult r = factor_of_safety(slope(40.0, 0.0, 30.0));
  ASSERT_TRUE(r.found) << r.message;
  EXPECT_REL_NEAR(r.factor, 40e3 / (200e3 * deep_circle_c_over_gammaH(1.0)), 1e-9);
  const CriticalHeightResult h = critical_height(slope(40.0, 0.0, 30.0));
  ASSERT_TRUE(h.found) << h.message;
  EXPECT_REL_NEAR(h.height_m, 40e3 / (20e3 * deep_circle_c_over_gammaH(1.0)), 1e-12);
}

// The pseudo-static infinite slope, from the forces on a slab of weight W along the face:
// normal W (cos beta - kh sin beta), driving W (sin beta + kh cos beta).
double pseudo_static_infinite_slope(double phi_deg, double beta_deg, double kh) {
  const double b = beta_deg * deg;
  return std::tan(phi_deg * deg) * (std::cos(b) - kh * std::sin(b)) / (std::sin(b) + kh * std::cos(b));
}

TEST(Practice, CohesionlessFactorWithSeismicLoadIsThePseudoStaticInfiniteSlope) {
  // c = 0: kh was ignored (F = 0.3333 at phi 30, beta 60, kh 0.2); the slab along the face
  // gives 0.1953 = tan(phi) / tan(beta + atan(kh)).
  for (auto [phi, beta, kh] : {std::tuple{30.0, 60.0, 0.2}, std::tuple{35.0, 30.0, 0.1}, std::tuple{20.0, 80.0, 0.1}}) {
    SlopeInput in = slope(0.0, phi, beta);
    in.search.kh = kh;
    const FactorOfSafetyResult r = factor_of_safety(in);
    ASSERT_TRUE(r.found) << r.message;
    EXPECT_EQ(r.limit, FactorLimit::infinite_slope);
    EXPECT_REL_NEAR(r.factor, pseudo_static_infinite_slope(phi, beta, kh), 1e-12) << phi << " " << beta << " " << kh;
  }
  EXPECT_NEAR(pseudo_static_infinite_slope(30.0, 60.0, 0.2), 0.1953, 1e-4);
  // beta + atan(kh) >= 90 deg: no cohesionless face stands.
  SlopeInput cut = slope(0.0, 30.0, 85.0);
  cut.search.kh = 0.2;
  const FactorOfSafetyResult c = factor_of_safety(cut);
  ASSERT_TRUE(c.found);
  EXPECT_EQ(c.factor, 0.0);
}

TEST(Practice, FactorOfSafetyWithSeismicLoadMatchesABruteForceSearch) {
  // Small cohesions under kh: before, "could not be bracketed" (phi 30, beta 60), or a leaked
  // "beta_deg = 35: must be steeper than phi_deg = 35" (phi 35, beta 40), and beta <= phi was
  // refused though the load makes it fail. At the library's F the factored strengths are just
  // critical by the independent toe search with the same load (phi_F may exceed beta), and
  // 0.1 % either side of F they are clearly not.
  struct Case {
    double c_kPa, phi, beta, kh;
  };
  for (const Case& k : {Case{1.0, 30.0, 60.0, 0.2}, Case{1.0, 35.0, 40.0, 0.2}, Case{2.0, 35.0, 35.0, 0.2},
                        Case{20.0, 30.0, 60.0, 0.2}}) {
    SCOPED_TRACE("c " + std::to_string(k.c_kPa) + " phi " + std::to_string(k.phi) + " beta " + std::to_string(k.beta));
    SlopeInput in = slope(k.c_kPa, k.phi, k.beta);
    in.search.kh = k.kh;
    const FactorOfSafetyResult r = factor_of_safety(in);
    ASSERT_TRUE(r.found) << r.message;
    EXPECT_EQ(r.limit, FactorLimit::root);
    ASSERT_EQ(r.critical.pass, "toe");
    EXPECT_GT(r.factor, pseudo_static_infinite_slope(k.phi, k.beta, k.kh));
    const Profile p = unit_slope(in.beta_deg);
    const double gamma_h = in.unit_weight_N_per_m3 * in.height_m;
    auto brute_n = [&](double f) { return test::brute_force_toe(p, std::tan(in.phi_deg * deg) / f, k.kh).c; };
    const double n = brute_n(r.factor);
    ASSERT_GT(n, 0.0);
    EXPECT_REL_NEAR(in.cohesion_Pa / (r.factor * gamma_h), n, 2e-6);
    EXPECT_GT(in.cohesion_Pa / (r.factor * 0.999 * gamma_h), brute_n(r.factor * 0.999));
    EXPECT_LT(in.cohesion_Pa / (r.factor * 1.001 * gamma_h), brute_n(r.factor * 1.001));
  }
}

TEST(Practice, FactorOfSafetyWithSeismicLoadStopsWhereTheLevelGroundFails) {
  // tan(phi_F) < kh fails the level ground whatever its cohesion: F <= tan(phi) / kh. A strong
  // slope reaches that limit; phi = 0 with kh > 0 has F = 0.
  SlopeInput in = slope(1000.0, 30.0, 60.0);
  in.search.kh = 0.2;
  const FactorOfSafetyResult r = factor_of_safety(in);
  ASSERT_TRUE(r.found) << r.message;
  EXPECT_EQ(r.limit, FactorLimit::level_ground);
  EXPECT_REL_NEAR(r.factor, std::tan(30.0 * deg) / 0.2, 1e-12);
  EXPECT_NE(r.message.find("level ground"), std::string::npos) << r.message;
  // Just past it the search itself says unbounded.
  SearchOptions past;
  past.kh = 0.2;
  EXPECT_EQ(first_failure(std::atan(std::tan(30.0 * deg) / (r.factor * 1.001)) / deg, 60.0, past).extent,
            Extent::unbounded);
  SlopeInput zero = slope(50.0, 0.0, 60.0);
  zero.search.kh = 0.05;
  const FactorOfSafetyResult z = factor_of_safety(zero);
  ASSERT_TRUE(z.found) << z.message;
  EXPECT_EQ(z.factor, 0.0);
  EXPECT_EQ(z.limit, FactorLimit::level_ground);
}

TEST(Practice, CriticalHeightScalesWithCohesionOverUnitWeight) {
  const CriticalHeightResult a = critical_height(slope(50.0, 34.0, 90.0));
  const CriticalHeightResult b = critical_height(slope(100.0, 34.0, 90.0));
  const CriticalHeightResult c = critical_height(slope(50.0, 34.0, 90.0, 10.0, 40.0));
  ASSERT_TRUE(a.found && b.found && c.found);
  EXPECT_REL_NEAR(b.height_m, 2.0 * a.height_m, 1e-14);
  EXPECT_REL_NEAR(c.height_m, 0.5 * a.height_m, 1e-14);
  EXPECT_REL_NEAR(a.gammaH_over_c, 7.264, 1e-3);  // Chen, phi = 34 deg, vertical
  EXPECT_REL_NEAR(a.height_m, 7.2643 * 50e3 / 20e3, 1e-4);
  // The slope at its critical height has F = 1.
  const FactorOfSafetyResult f = factor_of_safety(slope(50.0, 34.0, 90.0, a.height_m));
  ASSERT_TRUE(f.found);
  EXPECT_NEAR(f.factor, 1.0, 1e-9);
}

TEST(Practice, ChartPointsEqualSingleRunsWhateverTheThreadCount) {
  ChartGrid g;
  g.phi_deg = {0.0, 20.0, 40.0};
  g.beta_deg = {30.0, 60.0, 90.0};
  g.threads = 1;
  const ChartResult one = stability_chart(g);
  g.threads = 2;
  const ChartResult two = stability_chart(g);
  ASSERT_EQ(one.points.size(), 9u);
  for (std::size_t k = 0; k < one.points.size(); ++k) {
    const ChartPoint& p = one.points[k];
    EXPECT_EQ(p.applicable, p.beta_deg > p.phi_deg);
    EXPECT_EQ(p.first.c_over_gammaH, two.points[k].first.c_over_gammaH);
    if (!p.applicable) continue;
    const FirstFailure single = first_failure(p.phi_deg, p.beta_deg);
    EXPECT_EQ(p.first.c_over_gammaH, single.c_over_gammaH) << p.phi_deg << " " << p.beta_deg;
  }
  // phi 20, beta 90: Chen's table.
  EXPECT_REL_NEAR(one.points[1 * 3 + 2].gammaH_over_c(), 5.505, 1e-3);
}

TEST(Practice, ChartMarksSeismicCoefficientsBeyondTanPhiAndReportsProgress) {
  // kh = 0.1: tan(phi) < kh at phi = 0 and 5 (no finite value: unbounded), not at 10.
  ChartGrid g;
  g.phi_deg = {0.0, 5.0, 10.0};
  g.beta_deg = {60.0};
  g.search.kh = 0.1;
  std::size_t calls = 0, last_done = 0, last_total = 0;
  g.progress = [&](std::size_t done, std::size_t total) {
    ++calls;
    EXPECT_GT(done, last_done);
    last_done = done;
    last_total = total;
  };
  const ChartResult r = stability_chart(g);
  ASSERT_EQ(r.points.size(), 3u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_TRUE(r.points[k].applicable);
    EXPECT_FALSE(r.points[k].first.found);
    EXPECT_EQ(r.points[k].first.extent, Extent::unbounded);
    EXPECT_EQ(r.points[k].gammaH_over_c(), 0.0);
  }
  EXPECT_TRUE(r.points[2].first.found);
  EXPECT_EQ(r.points[2].first.extent, Extent::finite);
  EXPECT_EQ(calls, 3u);
  EXPECT_EQ(last_done, 3u);
  EXPECT_EQ(last_total, 3u);
  // beta <= phi with kh: applicable once beta + atan(kh) > phi.
  g.phi_deg = {35.0};
  g.beta_deg = {30.0, 20.0};
  g.progress = nullptr;
  const ChartResult f = stability_chart(g);
  EXPECT_TRUE(f.points[0].applicable && f.points[0].first.found);  // 30 + 5.7 > 35
  EXPECT_FALSE(f.points[1].applicable);                            // 20 + 5.7 < 35
}

TEST(Practice, InputsAreValidated) {
  EXPECT_THROW(factor_of_safety(slope(-1.0, 30.0, 60.0)), std::invalid_argument);
  // gamma H overflows (1e300 kN/m3 x 1e300 m), or c / (gamma H) underflows.
  EXPECT_THROW(factor_of_safety(slope(100.0, 34.0, 90.0, 1e300, 1e300)), std::invalid_argument);
  EXPECT_THROW(factor_of_safety(slope(1e-300, 34.0, 90.0, 1e10, 1e10)), std::invalid_argument);
  EXPECT_THROW(factor_of_safety(slope(10.0, 90.0, 60.0)), std::invalid_argument);
  EXPECT_THROW(critical_height(slope(10.0, 30.0, 0.0)), std::invalid_argument);
  ChartGrid g;
  g.phi_deg = {10.0};
  EXPECT_THROW(stability_chart(g), std::invalid_argument);
}

}  // namespace
}  // namespace demla::la
