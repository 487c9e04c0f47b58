// Critical mechanisms of straight slopes: Chen's vertical-cliff table (CSV), inclined slopes
// against an independent brute-force search (dense grids over Chen's two angles, blocks
// integrated by polar quadrature, admissibility by dense sampling), continuity at phi -> 0,
// the below-toe family where it governs, and the reports of the search.
#include <gtest/gtest.h>

#include <algorithm>
#include <utility>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "demla/la/critical.hpp"
#include "demla/la/sequence.hpp"
#include "demla_test/tolerance.hpp"
#include "la_reference.hpp"

namespace demla::la {
namespace {

constexpr double deg = std::numbers::pi / 180.0;

Profile slope(double beta_deg) { return test::unit_slope(beta_deg); }

struct ChenRow {
  double phi, n, c, l, t0, th;
};

std::vector<ChenRow> read_chen() {
  std::ifstream in(test::data_path("reference/chen_vertical_cliff.csv"));
  std::vector<ChenRow> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("phi_deg", 0) == 0) continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ss(line);
    ChenRow r{};
    ss >> r.phi >> r.n >> r.c >> r.l >> r.t0 >> r.th;
    rows.push_back(r);
  }
  return rows;
}

TEST(Critical, ChenVerticalCliffTable) {
  const auto rows = read_chen();
  ASSERT_EQ(rows.size(), 6u);
  for (const ChenRow& row : rows) {
    const CriticalResult r = find_critical_mechanism(slope(90.0), std::tan(row.phi * deg), 1.0, SearchOptions{});
    ASSERT_TRUE(r.found) << row.phi;
    const Mechanism& m = r.mechanism;
    EXPECT_REL_NEAR(1.0 / r.c_over_gammaH, row.n, 1e-3) << "phi " << row.phi;
    EXPECT_REL_NEAR(r.c_over_gammaH, row.c, 1e-3) << "phi " << row.phi;
    EXPECT_REL_NEAR(m.upper_exit.point_m.x(), row.l, 1e-3) << "phi " << row.phi;
    EXPECT_NEAR(m.theta0_rad / deg, row.t0, 0.02) << "phi " << row.phi;
    EXPECT_NEAR(m.thetah_rad / deg, row.th, 0.02) << "phi " << row.phi;
    EXPECT_EQ(m.lower_exit.point_m, Vec2(0.0, 0.0)) << "a toe mechanism";
    EXPECT_EQ(r.pass, "toe");
    EXPECT_FALSE(r.at_search_bound);
  }
}

// Brute force over toe mechanisms (la_reference.hpp): Chen's two angles on a grid, blocks by
// polar quadrature.
using test::brute_force_toe;

TEST(Critical, InclinedSlopesMatchABruteForceSearch) {
  // (beta, phi): toe mechanisms govern in all of these (Chen's steep-slope range).
  for (auto [beta, phi] : {std::pair{60.0, 20.0}, std::pair{75.0, 10.0}, std::pair{45.0, 20.0},
                           std::pair{60.0, 0.0}, std::pair{90.0, 45.0}}) {
    const Profile p = slope(beta);
    const double a = std::tan(phi * deg);
    const CriticalResult r = find_critical_mechanism(p, a, 1.0, SearchOptions{});
    ASSERT_TRUE(r.found);
    const test::BruteToe b = brute_force_toe(p, a);
    ASSERT_GT(b.c, 0.0);
    EXPECT_REL_NEAR(r.toe.c_over_gammaH, b.c, 2e-6) << "beta " << beta << " phi " << phi;
    EXPECT_NEAR(r.toe.mechanism.theta0_rad / deg, b.t0 / deg, 0.05) << "beta " << beta << " phi " << phi;
    EXPECT_NEAR(r.toe.mechanism.thetah_rad / deg, b.th / deg, 0.05) << "beta " << beta << " phi " << phi;
    // The library's answer is the maximum: nothing in the brute-force grid beats it.
    EXPECT_GE(r.c_over_gammaH, b.c * (1.0 - 1e-9));
  }
}

TEST(Critical, ContinuousAtZeroFriction) {
  const Profile p = slope(90.0);
  const double c0 = find_critical_mechanism(p, 0.0, 1.0, SearchOptions{}).c_over_gammaH;
  EXPECT_REL_NEAR(c0, 0.26101, 1e-4);  // the circle: Chen's 3.83
  double prev = c0;
  for (double phi : {1e-9, 1e-6, 1e-3, 0.1, 1.0}) {
    const double c = find_critical_mechanism(p, std::tan(phi * deg), 1.0, SearchOptions{}).c_over_gammaH;
    EXPECT_TRUE(std::isfinite(c));
    EXPECT_LT(c, prev + 1e-12) << phi;  // friction only helps
    // d(c/gamma H)/d(phi) is about -0.0043 per degree near 0 (CSV: 0.26101 -> 0.21821 over 10 deg).
    EXPECT_NEAR(c, c0, 0.006 * phi + 1e-9) << phi;
    prev = c;
  }
}

TEST(Critical, BelowToeMechanismGovernsGentleSlopesWithSmallFriction) {
  // beta = 30, phi = 5: the spiral passing under the toe needs more cohesion than any toe one.
  const Profile p = slope(30.0);
  const double a = std::tan(5.0 * deg);
  const CriticalResult r = find_critical_mechanism(p, a, 1.0, SearchOptions{});
  ASSERT_TRUE(r.found && r.below_toe.found && r.toe.found);
  EXPECT_EQ(r.pass, "below_toe");
  EXPECT_GT(r.below_toe.c_over_gammaH, r.toe.c_over_gammaH);
  EXPECT_LT(r.mechanism.lower_exit.point_m.x(), -1e-3);  // in front of the toe
  EXPECT_FALSE(r.at_search_bound);
  // The block and the admissibility, independently.
  const test::PolarBlock b = test::polar_block(p, r.mechanism);
  EXPECT_REL_NEAR(r.mechanism.first_moment_m3, b.first_moment_m3, 1e-9);
  EXPECT_REL_NEAR(r.mechanism.area_m2, b.area_m2, 1e-9);
  EXPECT_EQ(test::worst_excursion_outside(p, r.mechanism, 4000, 1e-9), 0.0);
  // Steep slopes: the toe governs.
  EXPECT_EQ(find_critical_mechanism(slope(75.0), a, 1.0, SearchOptions{}).pass, "toe");
}

TEST(Critical, ZeroFrictionGentleSlopesTendToTaylorsDeepCircle) {
  // phi = 0 on a slope gentler than about 53 deg over soil of any depth: circles passing under
  // the toe need more cohesion the deeper they go, towards Taylor's gamma H / c = 5.52. The
  // supremum lies at infinity: the search must say so and give that limit, not the value on the
  // edge of a box sized on H (8.05, 7.41, 5.98, 5.74, 5.60 at beta = 0.1 ... 20.5 before).
  // The limit independently: the soil above the front ground level (height H) does work
  // gamma H R^2 sin^2(a) / 2 on a circle of radius R whose chord subtends 2a, the dissipation is
  // 2 a R^2 c: a dense scan of sin^2(a) / (4 a).
  double limit = 0.0;
  for (int k = 0; k <= 2000000; ++k) {
    const double a = 0.5 + 1.5 * k / 2000000.0;
    limit = std::max(limit, std::sin(a) * std::sin(a) / (4.0 * a));
  }
  EXPECT_NEAR(1.0 / limit, 5.5202, 1e-4);  // Taylor's 5.52
  EXPECT_REL_NEAR(deep_circle_c_over_gammaH(1.0), limit, 1e-10);
  EXPECT_REL_NEAR(deep_circle_c_over_gammaH(0.5), 0.5 * limit, 1e-10);
  for (double beta : {0.1, 0.5, 5.5, 10.5, 20.5, 30.0, 45.0}) {
    SCOPED_TRACE("beta " + std::to_string(beta));
    const CriticalResult r = find_critical_mechanism(slope(beta), 0.0, 1.0, SearchOptions{});
    ASSERT_TRUE(r.found);
    EXPECT_EQ(r.extent, Extent::infinite_size);
    EXPECT_REL_NEAR(r.c_over_gammaH, limit, 1e-10);
    EXPECT_FALSE(r.at_search_bound);
    EXPECT_LT(r.mechanism.c_over_gamma_m, r.c_over_gammaH);  // the best finite circle needs less
    // An independent brute force over circles with their front exit 5, 50, 500, 5000 H in front
    // of the toe: more cohesion the deeper, never more than the limit, and close to it at last.
    double prev = 0.0;
    for (double d : {5.0, 50.0, 500.0, 5000.0}) {
      const double b = test::best_circle_at(beta * deg, d);
      EXPECT_GT(b, prev * (1.0 - 1e-9)) << "D " << d;
      EXPECT_LE(b, r.c_over_gammaH * (1.0 + 1e-9)) << "D " << d;
      prev = b;
    }
    EXPECT_GT(prev, r.c_over_gammaH * 0.998);
  }
}

TEST(Critical, ZeroFrictionSlope45FindsTheDeepCircleOfABruteForceSearch) {
  // phi = 0, beta = 45: a circle passing under the toe needs more cohesion than the toe circle
  // (gamma H / c = 5.870); the deeper, the more, up to Taylor's unbounded-depth limit 5.52.
  // Against an independent brute-force search over circles whose front exit lies within the
  // first box (max_front_offset_over_H): the search went past it, and the supremum is the limit.
  const SearchOptions o;
  const CriticalResult r = find_critical_mechanism(slope(45.0), 0.0, 1.0, o);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.pass, "below_toe");
  EXPECT_EQ(r.extent, Extent::infinite_size);
  EXPECT_FALSE(r.at_search_bound);
  EXPECT_GT(r.box_growth, 1.0);
  const test::CircleBrute b = test::circle_brute_force(45.0 * deg, o.max_front_offset_over_H);
  ASSERT_GT(b.c_over_gammaH, 0.0);
  EXPECT_GE(r.mechanism.c_over_gamma_m, b.c_over_gammaH * (1.0 - 1e-6));
  EXPECT_GT(r.c_over_gammaH, b.c_over_gammaH);
  EXPECT_NEAR(1.0 / r.c_over_gammaH, 5.5202, 1e-4);
  // The best finite mechanism's block, independently, on the profile it lies on (the search
  // lengthened the front ground to hold its grown box).
  ASSERT_TRUE(r.lengthened_profile.has_value());
  const Profile& p = *r.lengthened_profile;
  EXPECT_LT(p.front_start_x_m(), slope(45.0).front_start_x_m());
  const test::PolarBlock pb = test::polar_block(p, r.mechanism);
  EXPECT_REL_NEAR(r.mechanism.first_moment_m3, pb.first_moment_m3, 1e-8);
  EXPECT_EQ(test::worst_excursion_outside(p, r.mechanism, 4000, 1e-9), 0.0);
  // Where the toe circle governs (beta = 60), the brute force and the library agree on it.
  const CriticalResult r60 = find_critical_mechanism(slope(60.0), 0.0, 1.0, o);
  const test::CircleBrute b60 = test::circle_brute_force(60.0 * deg, o.max_front_offset_over_H);
  EXPECT_EQ(r60.pass, "toe");
  EXPECT_EQ(r60.extent, Extent::finite);
  EXPECT_REL_NEAR(r60.c_over_gammaH, b60.c_over_gammaH, 1e-5);
}

TEST(Critical, SmallFrictionOnGentleSlopesIsFoundBeyondTheFirstBox) {
  // phi = 0.1 and 0.5 deg on slopes of 2.1 and 3 deg: the critical spiral exits 25 to 55 H
  // behind the crest, past the first box (2 x the lower exit's depth): the search grows the box
  // until the optimum is inside it. Against an independent brute force over spirals (own
  // construction, polar quadrature, dense admissibility) on a long profile.
  for (auto [phi, beta] : {std::pair{0.1, 2.1}, std::pair{0.5, 3.0}}) {
    SCOPED_TRACE("phi " + std::to_string(phi) + " beta " + std::to_string(beta));
    const double a = std::tan(phi * deg);
    const CriticalResult r = find_critical_mechanism(slope(beta), a, 1.0, SearchOptions{});
    ASSERT_TRUE(r.found);
    EXPECT_EQ(r.extent, Extent::finite);
    EXPECT_FALSE(r.at_search_bound);
    EXPECT_GT(r.box_growth, 1.0);
    const Profile long_slope = Profile::straight_slope(1.0, beta * deg, 2000.0, 4000.0);
    const test::SpiralBrute b = test::spiral_brute_force(long_slope, a, 200.0, 400.0);
    ASSERT_GT(b.c, 0.0);
    EXPECT_REL_NEAR(r.c_over_gammaH, b.c, 1e-5);
    EXPECT_GE(r.c_over_gammaH, b.c * (1.0 - 1e-9));
    EXPECT_GT(r.mechanism.upper_exit.point_m.x() - r.mechanism.lower_exit.point_m.x(), 20.0);
  }
}

TEST(Critical, FrictionNearTheFaceAngleFindsAtLeastCulmannsWedge) {
  // phi -> beta: the critical block is a sliver along the face, and Culmann's plane wedge
  // (the zero-span limit of the spirals) is admissible: the search must find at least it. On a
  // vertical face it governs (a slab along the face does no work); on inclined faces a thin
  // slab along the face, c ~ (beta - phi) against Culmann's (beta - phi)^2, needs more.
  for (auto [phi, beta] : {std::pair{89.9, 90.0}, std::pair{44.99, 45.0}, std::pair{59.99, 60.0},
                           std::pair{89.0, 90.0}, std::pair{33.9, 34.0}}) {
    SCOPED_TRACE("phi " + std::to_string(phi) + " beta " + std::to_string(beta));
    const Profile p = slope(beta);
    const CriticalResult r = find_critical_mechanism(p, std::tan(phi * deg), 1.0, SearchOptions{});
    ASSERT_TRUE(r.found);
    const double culmann = 1.0 / test::culmann_gammaH_over_c(phi * deg, beta * deg);
    EXPECT_GE(r.c_over_gammaH, culmann * (1.0 - 1e-6));
    if (beta == 90.0) {
      EXPECT_LT(r.c_over_gammaH, culmann * 1.1);
    }
    const test::PolarBlock pb = test::polar_block(p, r.mechanism);
    EXPECT_REL_NEAR(r.mechanism.first_moment_m3 / r.mechanism.dissipation_m2,
                    pb.first_moment_m3 / pb.dissipation_m2, 1e-6);
    EXPECT_EQ(test::worst_excursion_outside(p, r.mechanism, 4000, 1e-12), 0.0);
  }
}

TEST(Critical, ResultsAreInvariantUnderExtremeHeights) {
  // The search works in units of the reference height: H = 1e160 (moments ~ H^3 overflow in
  // metres) and 1e-160 (they underflow) give the H = 1 answers.
  const double a = std::tan(34.0 * deg);
  const auto unit = find_critical_mechanism(Profile::straight_slope(1.0, 90.0 * deg, 5.0, 10.0), a, 1.0, SearchOptions{});
  ASSERT_TRUE(unit.found);
  for (double h : {1e160, 1e-160, 40.0}) {
    SCOPED_TRACE(h);
    const auto r = find_critical_mechanism(Profile::straight_slope(h, 90.0 * deg, 5.0 * h, 10.0 * h), a, h, SearchOptions{});
    ASSERT_TRUE(r.found);
    EXPECT_REL_NEAR(r.c_over_gammaH, unit.c_over_gammaH, 1e-9);
    EXPECT_REL_NEAR(r.mechanism.upper_exit.point_m.x() / h, unit.mechanism.upper_exit.point_m.x(), 1e-6);
    EXPECT_REL_NEAR(r.block_area_over_H2, unit.block_area_over_H2, 1e-6);
    EXPECT_REL_NEAR(r.mechanism.c_over_gamma_m / h, unit.c_over_gammaH, 1e-9);
  }
}

TEST(Critical, ReportsTheSearch) {
  const CriticalResult r = find_critical_mechanism(slope(90.0), std::tan(34.0 * deg), 1.0, SearchOptions{});
  EXPECT_TRUE(r.toe.searched);
  EXPECT_FALSE(r.face.searched);  // straight face: a toe mechanism governs by similarity
  EXPECT_TRUE(r.below_toe.searched);
  EXPECT_EQ(r.toe.global.global.algorithm, "GN_DIRECT_L");
  EXPECT_EQ(r.toe.local.local.algorithm, "LN_BOBYQA");
  EXPECT_FALSE(r.toe.global.global.status.empty());
  EXPECT_FALSE(r.toe.local.local.status.empty());
  EXPECT_EQ(r.evaluations, r.toe.evaluations() + r.below_toe.evaluations());
  EXPECT_GT(r.evaluations, SearchOptions{}.toe_global_evaluations);
  EXPECT_FALSE(r.optimizer_failed());
}

TEST(Critical, InputsAreValidated) {
  SearchOptions o;
  o.max_span_rad = 4.0;
  EXPECT_THROW(find_critical_mechanism(slope(90.0), 0.5, 1.0, o), std::invalid_argument);
  EXPECT_THROW(find_critical_mechanism(slope(90.0), -0.5, 1.0, SearchOptions{}), std::invalid_argument);
  EXPECT_THROW(find_critical_mechanism(slope(90.0), 0.5, 0.0, SearchOptions{}), std::invalid_argument);
  EXPECT_THROW(find_critical_mechanism(slope(90.0), std::nan(""), 1.0, SearchOptions{}), std::invalid_argument);
}

// --- pseudo-static seismic coefficient kh ----------------------------------------------

TEST(Critical, SeismicCoefficientZeroIsTheStaticResultBitForBit) {
  // Printed by `demla bound --json` before kh existed (commit 1a1fae7), full precision.
  SequenceScene s;
  s.phi_deg = 34.0;
  s.failures = 4;
  s.height_m = 1.0;
  s.unit_weight_N_per_m3 = 1.0;
  const double c34[] = {0.13765873524912758, 0.05706691767105883, 0.03422567639699573, 0.023291308472737512};
  const double l34[] = {0.46224577214842316, 0.7312857275504179, 0.9285061182112009, 1.0623483809936713};
  for (double kh : {0.0, -0.0}) {
    s.search.kh = kh;
    const SequenceResult r = run_failure_sequence(s);
    ASSERT_EQ(r.failures.size(), 4u);
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_EQ(r.failures[k].c_over_gammaH, c34[k]) << k;
      EXPECT_EQ(r.failures[k].L_over_H, l34[k]) << k;
    }
  }
  s.phi_deg = 20.0;
  s.beta_deg = 60.0;
  s.failures = 3;
  s.search.kh = 0.0;
  const SequenceResult r = run_failure_sequence(s);
  const double c20[] = {0.09624017313435364, 0.06128942437045149, 0.05033163788528886};
  ASSERT_EQ(r.failures.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(r.failures[k].c_over_gammaH, c20[k]) << k;
}

TEST(Critical, SeismicWorkIsTheVerticalMomentOfAPolarQuadrature) {
  // One toe mechanism: the library's vertical moment against the independent polar
  // quadrature, and c / gamma = (M - kh V) / D.
  const Profile p = slope(75.0);
  const ProfilePoint toe = p.face_point(0.0);
  for (double kh : {0.1, 0.3}) {
    const MechanismTrial t0 = make_mechanism(p, toe, p.crest_m().x() + 0.5, 1.0, std::tan(25.0 * deg));
    const MechanismTrial t = make_mechanism(p, toe, p.crest_m().x() + 0.5, 1.0, std::tan(25.0 * deg), kh);
    ASSERT_TRUE(t.admissible() && t0.admissible());
    const test::PolarBlock b = test::polar_block(p, t.mechanism, true, true);
    EXPECT_REL_NEAR(t.mechanism.vertical_moment_m3, b.vertical_moment_m3, 1e-9);
    EXPECT_LT(t.mechanism.vertical_moment_m3, 0.0);  // the block lies below the centre
    EXPECT_REL_NEAR(t.mechanism.c_over_gamma_m, (b.first_moment_m3 - kh * b.vertical_moment_m3) / b.dissipation_m2,
                    1e-9);
    EXPECT_GT(t.mechanism.c_over_gamma_m, t0.mechanism.c_over_gamma_m);
  }
}

TEST(Critical, SeismicCoefficientLowersTheStabilityNumberAsABruteForceSearchDoes) {
  for (auto [beta, phi] : {std::pair{90.0, 34.0}, std::pair{60.0, 20.0}}) {
    const Profile p = slope(beta);
    const double a = std::tan(phi * deg);
    double last = 0.0;
    for (double kh : {0.0, 0.1, 0.2, 0.3}) {
      SearchOptions o;
      o.kh = kh;
      const CriticalResult r = find_critical_mechanism(p, a, 1.0, o);
      ASSERT_TRUE(r.found) << kh;
      EXPECT_GT(r.c_over_gammaH, last) << "beta " << beta << " phi " << phi << " kh " << kh;  // gamma H / c falls
      last = r.c_over_gammaH;
      if (kh == 0.0 || r.pass != "toe") continue;
      const test::BruteToe b = brute_force_toe(p, a, kh);
      ASSERT_GT(b.c, 0.0);
      EXPECT_REL_NEAR(r.c_over_gammaH, b.c, 2e-6) << "beta " << beta << " phi " << phi << " kh " << kh;
      EXPECT_GE(r.c_over_gammaH, b.c * (1.0 - 1e-9));
    }
  }
}

TEST(Critical, SeismicCoefficientAboveTanPhiHasNoFiniteBound) {
  // kh > tan(phi): the level ground itself fails under the horizontal load, so the critical
  // cohesion grows without bound with the mechanism's size (before: a finite 5.318 at phi = 5,
  // beta = 60, kh = 0.1). Independently: spirals in the ground in front of the toe, D = 10,
  // 100, 1000 H, each the best of a grid over its upper exit and turn, need ever more cohesion
  // (about in proportion to D), while for kh < tan(phi) they need less and less.
  const double a = std::tan(5.0 * deg);
  SearchOptions o;
  o.kh = 0.1;
  const CriticalResult r = find_critical_mechanism(slope(60.0), a, 1.0, o);
  EXPECT_FALSE(r.found);
  EXPECT_EQ(r.extent, Extent::unbounded);
  EXPECT_FALSE(r.gave_up());
  const Profile ground = Profile::straight_slope(1.0, 60.0 * deg, 30000.0, 30000.0);
  auto best_at = [&](double d, double kh) {
    double best = -1.0;
    for (int j = 0; j <= 40; ++j)
      for (int k = 0; k <= 40; ++k)
        best = std::max(best, test::spiral_value(ground, a, d, ground.crest_m().x() + d * std::pow(10.0, -2.0 + 3.0 * j / 40.0),
                                                 0.05 + 2.9 * k / 40.0, kh));
    return best;
  };
  const double c10 = best_at(10.0, 0.1), c100 = best_at(100.0, 0.1), c1000 = best_at(1000.0, 0.1);
  EXPECT_GT(c100, 3.0 * c10);
  EXPECT_GT(c1000, 8.0 * c100);
  EXPECT_LT(best_at(100.0, 0.08), best_at(10.0, 0.08));  // kh < tan(phi): bounded
  // Just below tan(phi) the bound is finite again, and at kh = tan(phi) the level ground is at
  // its limit without cohesion: finite too.
  for (double kh : {0.999 * a, a}) {
    o.kh = kh;
    const CriticalResult f = find_critical_mechanism(slope(60.0), a, 1.0, o);
    ASSERT_TRUE(f.found) << kh;
    EXPECT_EQ(f.extent, Extent::finite);
    EXPECT_FALSE(f.at_search_bound);
  }
  // phi = 0: any kh > 0 is beyond tan(phi).
  o.kh = 1e-6;
  EXPECT_EQ(find_critical_mechanism(slope(60.0), 0.0, 1.0, o).extent, Extent::unbounded);
}

TEST(Critical, SeismicCoefficientIsValidated) {
  SearchOptions o;
  o.kh = 1.0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o.kh = -0.1;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

// Brute force over toe mechanisms with a crack: upper exit every 0.01 H in (0, 1.2] behind
// the crest, turn angle every 0.01 rad, then golden sections in each in turn about the best.
double brute_toe_cracked(const Profile& p, double tan_phi, const CrackSpec& crack) {
  const auto c_at = [&](double ux, double span) {
    const MechanismTrial t = make_cracked_mechanism(p, p.face_point(0.0), p.crest_m().x() + ux, span, tan_phi, 0.0, crack);
    return t.admissible() ? t.mechanism.c_over_gamma_m : 0.0;
  };
  double best = 0.0, bu = 0.0, bs = 0.0;
  for (int i = 1; i <= 120; ++i)
    for (int j = 1; j <= 160; ++j) {
      const double v = c_at(0.01 * i, 0.01 * j);
      if (v > best) { best = v; bu = 0.01 * i; bs = 0.01 * j; }
    }
  const auto golden = [](auto f, double a, double b) {
    const double r = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - r * (b - a), x2 = a + r * (b - a), f1 = f(x1), f2 = f(x2);
    for (int i = 0; i < 60; ++i) {
      if (f1 < f2) { a = x1; x1 = x2; f1 = f2; x2 = a + r * (b - a); f2 = f(x2); }
      else { b = x2; x2 = x1; f2 = f1; x1 = b - r * (b - a); f1 = f(x1); }
    }
    return 0.5 * (a + b);
  };
  double du = 0.01, ds = 0.01;
  for (int round = 0; round < 12; ++round) {
    bu = golden([&](double u) { return c_at(u, bs); }, bu - du, bu + du);
    bs = golden([&](double sp) { return c_at(bu, sp); }, bs - ds, bs + ds);
    du *= 0.5;
    ds *= 0.5;
  }
  return std::max(best, c_at(bu, bs));
}

// An independent family for the crack of given depth on the unit vertical cliff: the spiral
// through the crack's tip (x_t, 1 - d) and the toe, turning by span, the block a polygon (face,
// top to x_t, crack, 400 points of the spiral) inside the soil, the centre above the top (the
// crack opens); the library parametrises by the spiral's continuation to the top instead.
// Grid (x_t every 0.005 H, span every 0.01 rad), then golden sections in each in turn.
double brute_direct_cracked_vertical(double tan_phi, double d) {
  const auto c_at = [&](double xt, double span) {
    const Vec2 tip(xt, 1.0 - d), toe(0.0, 0.0);
    const LogSpiral sp = LogSpiral::through(tip, toe, span, tan_phi);
    if (!(sp.centre_m.y() >= 1.0) || !(xt > 0.0)) return 0.0;
    std::vector<Vec2> poly = {toe, Vec2(0.0, 1.0), Vec2(xt, 1.0)};
    constexpr int n = 400;
    for (int i = 0; i <= n; ++i) {
      const Vec2 q = sp.point_m(sp.theta0_rad + span * i / n);
      if (i > 0 && i < n && (q.x() <= 0.0 || q.y() >= 1.0 || q.y() <= 0.0)) return 0.0;
      if (i > 0 && q.x() >= xt && q.y() >= 1.0 - d) return 0.0;  // back across the crack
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
  double best = 0.0, bx = 0.0, bs = 0.0;
  for (int i = 1; i <= 200; ++i)
    for (int j = 1; j <= 150; ++j) {
      const double v = c_at(0.005 * i, 0.01 * j);
      if (v > best) { best = v; bx = 0.005 * i; bs = 0.01 * j; }
    }
  const auto golden = [](auto f, double a, double b) {
    const double r = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - r * (b - a), x2 = a + r * (b - a), f1 = f(x1), f2 = f(x2);
    for (int i = 0; i < 50; ++i) {
      if (f1 < f2) { a = x1; x1 = x2; f1 = f2; x2 = a + r * (b - a); f2 = f(x2); }
      else { b = x2; x2 = x1; f2 = f1; x1 = b - r * (b - a); f1 = f(x1); }
    }
    return 0.5 * (a + b);
  };
  double dx = 0.005, ds = 0.01;
  for (int round = 0; round < 10; ++round) {
    bx = golden([&](double x) { return c_at(x, bs); }, bx - dx, bx + dx);
    bs = golden([&](double sv) { return c_at(bx, sv); }, std::max(1e-4, bs - ds), bs + ds);
    dx *= 0.5;
    ds *= 0.5;
  }
  return std::max(best, c_at(bx, bs));
}

// No crack is today's search: a given crack of zero depth gives the same critical mechanism
// bit for bit (the default, no crack, is pinned by the tests above and
// SeismicCoefficientZeroIsTheStaticResultBitForBit).
TEST(Critical, CrackOfZeroDepthIsTheIntactSearch) {
  for (double beta : {90.0, 75.0}) {
    const Profile p = slope(beta);
    const double a = std::tan(34.0 * deg);
    SearchOptions o;
    const CriticalResult intact = find_critical_mechanism(p, a, 1.0, o);
    o.crack.mode = CrackMode::given_depth;
    o.crack.depth_over_H = 0.0;
    const CriticalResult zero = find_critical_mechanism(p, a, 1.0, o);
    ASSERT_TRUE(intact.found && zero.found);
    EXPECT_EQ(zero.c_over_gammaH, intact.c_over_gammaH);
    EXPECT_EQ(zero.mechanism.upper_exit.point_m.x(), intact.mechanism.upper_exit.point_m.x());
    EXPECT_EQ(zero.evaluations, intact.evaluations);
    EXPECT_EQ(zero.crack_depth_over_H, 0.0);
  }
}

// A crack of given depth (phi = 34, vertical): the optimiser against the brute force, 1e-7.
TEST(Critical, CrackOfGivenDepthAgreesWithABruteForceSearch) {
  const Profile p = slope(90.0);
  const double a = std::tan(34.0 * deg);
  for (double d : {0.1, 0.3, 0.5}) {
    SearchOptions o;
    o.crack.mode = CrackMode::given_depth;
    o.crack.depth_over_H = d;
    const CriticalResult r = find_critical_mechanism(p, a, 1.0, o);
    ASSERT_TRUE(r.found) << d;
    EXPECT_EQ(r.crack_depth_over_H, d);
    EXPECT_NEAR(r.mechanism.crack_tip_m.y(), 1.0 - d, 1e-12);
    const double brute = brute_toe_cracked(p, a, CrackSpec{d, 0.0, 0.0});
    EXPECT_NEAR(r.c_over_gammaH, brute, 1e-7) << d;
    EXPECT_GE(r.c_over_gammaH, brute - 1e-12) << d;  // the optimiser finds at least the brute force
    // The independent family (measured: within 1e-7, its polygon's sampling error).
    EXPECT_NEAR(r.c_over_gammaH, brute_direct_cracked_vertical(a, d), 1e-6) << d;
  }
}

// A free open crack on a vertical cut at phi = 0 degenerates to a thin column at the face: the
// depth goes to H, the crack to the face, and gamma H / c to 2 tan(45 + phi / 2) = 2 (and at
// phi = 34 to 2 tan(62 deg) = 3.7614, the same column).
TEST(Critical, FreeOpenCrackOnAVerticalCutIsAThinColumn) {
  for (double phi : {0.0, 34.0}) {
    SearchOptions o;
    o.crack.mode = CrackMode::free_depth;
    const CriticalResult r = find_critical_mechanism(slope(90.0), std::tan(phi * deg), 1.0, o);
    ASSERT_TRUE(r.found) << phi;
    EXPECT_EQ(r.extent, Extent::finite);
    EXPECT_NEAR(1.0 / r.c_over_gammaH, 2.0 * std::tan((45.0 + phi / 2.0) * deg), 1e-4) << phi;
    EXPECT_TRUE(r.crack_depth_at_bound) << phi;
    EXPECT_GT(r.crack_depth_over_H, 0.999) << phi;
    EXPECT_LT(r.mechanism.crack_mouth_m.x(), 1e-3) << phi;
    EXPECT_GT(r.crack_depth_searches, 20);
  }
}

// phi = 34, beta = 75: the free open crack's true optimum is inside, at depth 0.4195 H, with
// gamma H / c = 9.4239, 0.8345 of the intact 11.2926; a brute force over depths (brute-force
// toe searches at depths every 0.01 H from 0.30 to 0.55) peaks there too.
TEST(Critical, FreeOpenCrackOnASteepSlopeHasAnInnerOptimum) {
  const Profile p = slope(75.0);
  const double a = std::tan(34.0 * deg);
  const CriticalResult intact = find_critical_mechanism(p, a, 1.0, SearchOptions{});
  SearchOptions o;
  o.crack.mode = CrackMode::free_depth;
  const CriticalResult r = find_critical_mechanism(p, a, 1.0, o);
  ASSERT_TRUE(r.found);
  EXPECT_FALSE(r.crack_depth_at_bound);
  EXPECT_NEAR(r.crack_depth_over_H, 0.4195, 2e-3);
  EXPECT_NEAR(1.0 / r.c_over_gammaH, 9.4239, 1e-3);
  EXPECT_NEAR(intact.c_over_gammaH / r.c_over_gammaH, 0.8345, 1e-3);
  double best = 0.0, best_d = 0.0;
  for (int i = 30; i <= 55; ++i) {
    const double v = brute_toe_cracked(p, a, CrackSpec{0.01 * i, 0.0, 0.0});
    if (v > best) { best = v; best_d = 0.01 * i; }
  }
  EXPECT_NEAR(best_d, r.crack_depth_over_H, 0.01);
  EXPECT_LE(best, r.c_over_gammaH + 1e-9);
  EXPECT_NEAR(best, r.c_over_gammaH, 1e-5);
}

// The tension cut-off: T / c = 0 is the open crack bit for bit; a very strong one leaves no
// crack worth opening (the intact result); in between, in order.
TEST(Critical, TensionCutOffLiesBetweenTheOpenCrackAndTheIntactSlope) {
  const Profile p = slope(75.0);
  const double a = std::tan(34.0 * deg);
  const CriticalResult intact = find_critical_mechanism(p, a, 1.0, SearchOptions{});
  SearchOptions o;
  o.crack.mode = CrackMode::free_depth;
  const CriticalResult open = find_critical_mechanism(p, a, 1.0, o);
  o.crack.tension_over_c = 0.0;
  o.crack.tension_over_gammaH = 0.0;
  const CriticalResult zero = find_critical_mechanism(p, a, 1.0, o);
  EXPECT_EQ(zero.c_over_gammaH, open.c_over_gammaH);
  EXPECT_EQ(zero.crack_depth_over_H, open.crack_depth_over_H);
  o.crack.tension_over_c = 1e6;
  const CriticalResult strong = find_critical_mechanism(p, a, 1.0, o);
  EXPECT_NEAR(strong.c_over_gammaH, intact.c_over_gammaH, 1e-9);
  EXPECT_LT(strong.crack_depth_over_H, 1e-3);
  double prev = open.c_over_gammaH;
  for (double t : {0.1, 0.5, 1.0}) {
    o.crack.tension_over_c = t;
    const CriticalResult r = find_critical_mechanism(p, a, 1.0, o);
    ASSERT_TRUE(r.found) << t;
    EXPECT_LT(r.c_over_gammaH, prev) << t;
    EXPECT_GE(r.c_over_gammaH, intact.c_over_gammaH - 1e-12) << t;
    prev = r.c_over_gammaH;
  }
}

TEST(Critical, CrackOptionsAreValidated) {
  const auto refused = [](SearchOptions o, const std::string& field) {
    try {
      (void)find_critical_mechanism(slope(90.0), 0.5, 1.0, o);
      ADD_FAILURE() << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  SearchOptions o;
  o.crack.depth_over_H = 1.0;
  refused(o, "search.crack.depth_over_H");
  o.crack.depth_over_H = -0.1;
  refused(o, "search.crack.depth_over_H");
  o = SearchOptions{};
  o.crack.tension_over_c = -1.0;
  refused(o, "search.crack.tension_over_c");
  o = SearchOptions{};
  o.crack.tension_over_gammaH = std::nan("");
  refused(o, "search.crack.tension_over_gammaH");
  o = SearchOptions{};
  o.crack.depth_scan_points = 1;
  refused(o, "search.crack.depth_scan_points");
}

}  // namespace
}  // namespace demla::la
