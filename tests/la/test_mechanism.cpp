// Trial mechanisms: the paper's first mechanism from Chen's angles, the exact scaling of the
// integrals with size, and the admissibility verdicts against a brute-force dense sampling of
// the spiral (admissible spirals stay in the soil; rejected ones leave it).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <string>

#include "demla/la/critical.hpp"
#include "demla/la/sequence.hpp"
#include "demla_test/tolerance.hpp"
#include "la_reference.hpp"

namespace demla::la {
namespace {

constexpr double deg = std::numbers::pi / 180.0;

TEST(Mechanism, PaperCliffFromChensAngles) {
  // Vertical cliff, phi = 34 deg, theta0 = 48.12, thetah = 68.67 deg: the exits' horizontal
  // distance sets the upper exit; the ratio must give c/(gamma H) = 0.13766 to the CSV digits.
  const double a = std::tan(34.0 * deg);
  const double t0 = 48.12 * deg;
  const double th = 68.67 * deg;
  const double k = std::exp(a * (th - t0));
  const double r0 = 40.0 / (k * std::sin(th) - std::sin(t0));
  const double l = r0 * (std::cos(t0) - k * std::cos(th));
  const Profile p = Profile::straight_slope(40.0, 90.0 * deg, 200.0, 300.0);
  const MechanismTrial t = make_mechanism(p, p.face_point(0.0), l, th - t0, a);
  ASSERT_TRUE(t.admissible()) << to_string(t.status);
  EXPECT_NEAR(t.mechanism.theta0_rad, t0, 1e-12);
  EXPECT_NEAR(t.mechanism.spiral.r0_m, r0, 1e-9);
  EXPECT_REL_NEAR(t.mechanism.c_over_gamma_m / 40.0, 0.13766, 1e-4);
  EXPECT_REL_NEAR(t.mechanism.c_over_gamma_m, t.mechanism.first_moment_m3 / t.mechanism.dissipation_m2, 1e-15);
}

TEST(Mechanism, SmallSpansConvergeToThePlaneWedge) {
  // As the span goes to 0 a toe spiral through fixed exits becomes the plane through them,
  // whose translation needs c / gamma = A sin(theta - phi) / (L cos phi) (independent, exact):
  // c(s) = c0 (1 + k s + O(s^2)). About the spiral's far centre the moments lost ~eps / s^2
  // (6e-5 at s = 1e-6 for phi = 60, 7e-3 at 1e-7); about the lower exit, with the sliver by
  // series, what is left is the centre's own rounding, ~eps / s.
  const Profile p = Profile::straight_slope(1.0, 90.0 * deg, 5.0, 5.0);
  for (double phi : {60.0, 89.9, 30.0}) {
    SCOPED_TRACE(phi);
    const double a = std::tan(phi * deg);
    const double th = 0.5 * (90.0 + phi) * deg;  // Culmann's plane
    const double d = 1.0 / std::tan(th);
    const double c0 = 0.5 * d * std::sin(th - phi * deg) / (std::hypot(1.0, d) * std::cos(phi * deg));
    const MechanismTrial t4 = make_mechanism(p, p.face_point(0.0), d, 1e-5, a);
    ASSERT_TRUE(t4.admissible());
    const double k = (t4.mechanism.c_over_gamma_m / c0 - 1.0) / 1e-5;
    for (double s : {1e-6, 1e-7, 1e-8}) {
      const MechanismTrial t = make_mechanism(p, p.face_point(0.0), d, s, a);
      ASSERT_TRUE(t.admissible()) << s;
      EXPECT_NEAR(t.mechanism.c_over_gamma_m / c0 - 1.0, k * s, 0.1 * std::abs(k) * s + 1e-15 / s) << s;
    }
  }
}

TEST(Mechanism, IntegralsScaleExactlyWithSize) {
  const double a = std::tan(30.0 * deg);
  const Profile p1 = Profile::straight_slope(1.0, 70.0 * deg, 5.0, 5.0);
  const Profile p2 = Profile::straight_slope(37.5, 70.0 * deg, 5.0 * 37.5, 5.0 * 37.5);
  const MechanismTrial t1 = make_mechanism(p1, p1.face_point(0.1), p1.crest_m().x() + 0.4, 0.5, a);
  const MechanismTrial t2 = make_mechanism(p2, p2.face_point(0.1 * 37.5), p2.crest_m().x() + 0.4 * 37.5, 0.5, a);
  ASSERT_TRUE(t1.admissible() && t2.admissible());
  EXPECT_REL_NEAR(t2.mechanism.area_m2, t1.mechanism.area_m2 * 37.5 * 37.5, 1e-12);
  EXPECT_REL_NEAR(t2.mechanism.first_moment_m3, t1.mechanism.first_moment_m3 * std::pow(37.5, 3), 1e-12);
  EXPECT_REL_NEAR(t2.mechanism.c_over_gamma_m, t1.mechanism.c_over_gamma_m * 37.5, 1e-12);
}

TEST(Mechanism, RejectsBadGeometry) {
  const Profile p = Profile::straight_slope(1.0, 90.0 * deg, 5.0, 5.0);
  const ProfilePoint toe = p.face_point(0.0);
  EXPECT_EQ(make_mechanism(p, toe, 0.5, 0.0, 0.5).status, Admissibility::bad_geometry);
  EXPECT_EQ(make_mechanism(p, toe, 0.5, std::numbers::pi, 0.5).status, Admissibility::bad_geometry);
  EXPECT_EQ(make_mechanism(p, toe, 0.0, 0.3, 0.5).status, Admissibility::bad_geometry);    // at the crest
  EXPECT_EQ(make_mechanism(p, toe, 99.0, 0.3, 0.5).status, Admissibility::bad_geometry);   // off the top
  EXPECT_EQ(make_mechanism(p, toe, 0.5, 0.3, -0.1).status, Admissibility::bad_geometry);
  EXPECT_EQ(make_mechanism(p, toe, 0.5, std::nan(""), 0.5).status, Admissibility::bad_geometry);
  EXPECT_EQ(make_mechanism(p, p.top_point(0.3), 0.5, 0.3, 0.5).status, Admissibility::bad_geometry);
}

// Scans a grid of the search box on a profile and checks every verdict by dense sampling.
void check_verdicts(const Profile& p, double phi_deg, bool below_toe, std::map<Admissibility, int>& seen) {
  SearchOptions opt;
  const double a = std::tan(phi_deg * deg);
  const double h = p.height_m();
  const test::SoilTest soil(p);
  constexpr int n = 7;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        const double x[3] = {(i + 0.5) / n, (j + 0.5) / n, (k + 0.5) / n};
        const MechanismTrial t = mechanism_at(p, a, opt, below_toe, x);
        ++seen[t.status];
        if (t.status == Admissibility::admissible) {
          EXPECT_EQ(test::worst_excursion_outside(soil, t.mechanism, 1000, 1e-9 * h), 0.0)
              << "admissible spiral leaves the soil at " << x[0] << " " << x[1] << " " << x[2];
          EXPECT_GT(t.mechanism.area_m2, 0.0);
          EXPECT_GT(t.mechanism.c_over_gamma_m, 0.0);
        } else if (t.status == Admissibility::crosses_profile || t.status == Admissibility::not_from_soil_at_exit ||
                   t.status == Admissibility::not_into_soil_at_top) {
          EXPECT_GT(test::worst_excursion_outside(soil, t.mechanism, 20000, 1e-9 * h, true), 0.0)
              << to_string(t.status) << " but the spiral stays in the soil at " << x[0] << " " << x[1] << " "
              << x[2];
        }
      }
    }
  }
}

TEST(Mechanism, AdmissibilityAgreesWithDenseSamplingOnStraightSlopes) {
  std::map<Admissibility, int> seen;
  check_verdicts(Profile::straight_slope(1.0, 90.0 * deg, 5.0, 8.0), 34.0, false, seen);
  check_verdicts(Profile::straight_slope(1.0, 60.0 * deg, 5.0, 8.0), 20.0, false, seen);
  check_verdicts(Profile::straight_slope(1.0, 45.0 * deg, 5.0, 8.0), 5.0, true, seen);
  EXPECT_GT(seen[Admissibility::admissible], 60);
  EXPECT_GT(seen[Admissibility::crosses_profile] + seen[Admissibility::not_from_soil_at_exit], 50);
}

TEST(Mechanism, AdmissibilityAgreesWithDenseSamplingOnEvolvedProfiles) {
  // Profiles holding several older arcs, where a spiral can cut through removed ground
  // between the vertices of the profile.
  SequenceScene scene;
  scene.height_m = 1.0;
  scene.failures = 5;
  const SequenceResult r = run_failure_sequence(scene);
  ASSERT_EQ(r.failures.size(), 5u);
  std::map<Admissibility, int> seen;
  for (int k : {2, 3, 5}) check_verdicts(r.profiles[static_cast<std::size_t>(k)], 34.0, false, seen);
  EXPECT_GT(seen[Admissibility::admissible], 30);
  EXPECT_GT(seen[Admissibility::crosses_profile] + seen[Admissibility::not_from_soil_at_exit], 10);
}

// A crack of zero depth is the intact mechanism bit for bit, and one of depth 1e-13 H within
// 1e-12, on straight slopes and on a profile left by two failures.
TEST(Mechanism, CrackOfZeroDepthIsTheIntactMechanism) {
  SequenceScene s;
  s.height_m = 1.0;
  s.failures = 2;
  const SequenceResult r = run_failure_sequence(s);
  ASSERT_EQ(r.profiles.size(), 3u);
  const double a = std::tan(34.0 * deg);
  int admissible = 0;
  for (const Profile& p : {test::unit_slope(90.0), test::unit_slope(70.0), r.profiles[2]}) {
    for (double f : {0.0, 0.2, 0.5}) {
      for (double off : {0.2, 0.5, 0.9}) {
        for (double span : {0.3, 0.6, 1.0}) {
          const ProfilePoint lower = p.face_point(f * p.face_length_m());
          const double ux = p.crest_m().x() + off;
          const MechanismTrial intact = make_mechanism(p, lower, ux, span, a, 0.1);
          const MechanismTrial zero = make_cracked_mechanism(p, lower, ux, span, a, 0.1, CrackSpec{0.0, 2.0, 0.3});
          ASSERT_EQ(intact.status, zero.status);
          if (!intact.admissible()) continue;
          ++admissible;
          EXPECT_EQ(zero.mechanism.c_over_gamma_m, intact.mechanism.c_over_gamma_m);
          EXPECT_EQ(zero.mechanism.area_m2, intact.mechanism.area_m2);
          EXPECT_EQ(zero.mechanism.work_moment_m3, intact.mechanism.work_moment_m3);
          EXPECT_EQ(zero.mechanism.dissipation_m2, intact.mechanism.dissipation_m2);
          EXPECT_FALSE(zero.mechanism.cracked());
          const MechanismTrial tiny = make_cracked_mechanism(p, lower, ux, span, a, 0.1, CrackSpec{1e-13, 0.0, 0.0});
          ASSERT_TRUE(tiny.admissible()) << to_string(tiny.status);
          EXPECT_NEAR(tiny.mechanism.c_over_gamma_m, intact.mechanism.c_over_gamma_m, 1e-12);
        }
      }
    }
  }
  EXPECT_GT(admissible, 20);
}

// The cracked block's area and first moments against a polygon of its boundary (the face, the
// top to the mouth, the crack, the spiral sampled every 1e-5 rad), sharing no code with the
// library's integrals; the crack's opening integral against a midpoint sum of omega
// (y_centre - y), and its sign against a small rotation: the block moves away from the soil
// behind the crack.
TEST(Mechanism, CrackedBlockMatchesAPolygonAndOpensTheCrack) {
  const double a = std::tan(34.0 * deg);
  const Profile p = test::unit_slope(75.0);
  const double cot = p.crest_m().x();
  for (double d : {0.1, 0.3, 0.5}) {
    const MechanismTrial t = make_cracked_mechanism(p, p.face_point(0.0), cot + 0.55, 0.9, a, 0.0, CrackSpec{d, 0.0, 0.0});
    ASSERT_TRUE(t.admissible()) << d << " " << to_string(t.status);
    const Mechanism& m = t.mechanism;
    EXPECT_NEAR(m.crack_tip_m.y(), 1.0 - d, 1e-12);
    EXPECT_NEAR(m.spiral.point_m(m.theta_tip_rad).x(), m.crack_tip_m.x(), 1e-12);
    EXPECT_NEAR(m.spiral.point_m(m.theta_tip_rad).y(), m.crack_tip_m.y(), 1e-12);
    // Polygon: toe, crest, mouth, tip, spiral back to the toe (counter-clockwise reversed: the
    // block lies on the right of this path, so its signed area is negative).
    std::vector<Vec2> poly = {p.toe_m(), p.crest_m(), m.crack_mouth_m};
    const int n = static_cast<int>((m.thetah_rad - m.theta_tip_rad) / 1e-5);
    for (int i = 0; i <= n; ++i) poly.push_back(m.spiral.point_m(m.theta_tip_rad + (m.thetah_rad - m.theta_tip_rad) * i / n));
    double area = 0.0, sx = 0.0;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Vec2& u = poly[i];
      const Vec2& v = poly[(i + 1) % poly.size()];
      const double c = u.x() * v.y() - v.x() * u.y();
      area += 0.5 * c;
      sx += c * (u.x() + v.x()) / 6.0;
    }
    area = -area;
    sx = -sx;
    EXPECT_REL_NEAR(m.area_m2, area, 1e-8);
    EXPECT_REL_NEAR(m.first_moment_m3, sx - m.spiral.centre_m.x() * area, 1e-8);
    double opening = 0.0;
    const int k = 100000;
    for (int i = 0; i < k; ++i) {
      const double y = 1.0 - d + d * (i + 0.5) / k;
      opening += (m.spiral.centre_m.y() - y) * d / k;
    }
    EXPECT_REL_NEAR(m.crack_opening_m2, opening, 1e-9);
    EXPECT_GT(m.crack_opening_m2, 0.0);
    // A small clockwise rotation about the centre moves every crack point towards -x (the face).
    const double w = 1e-6;
    for (const Vec2& q : {m.crack_tip_m, m.crack_mouth_m}) {
      const Vec2 r = q - m.spiral.centre_m;
      const Vec2 moved = m.spiral.centre_m + Vec2(std::cos(w) * r.x() + std::sin(w) * r.y(), -std::sin(w) * r.x() + std::cos(w) * r.y());
      EXPECT_LT(moved.x(), q.x());
      EXPECT_NEAR((moved.x() - q.x()) / w, q.y() - m.spiral.centre_m.y(), 1e-5);
    }
    // The cut-off's share: c / gamma = work / (int r^2 + (T / c) opening), and T / gamma takes work.
    const MechanismTrial tc = make_cracked_mechanism(p, p.face_point(0.0), cot + 0.55, 0.9, a, 0.0, CrackSpec{d, 0.5, 0.0});
    ASSERT_TRUE(tc.admissible());
    EXPECT_REL_NEAR(tc.mechanism.c_over_gamma_m, m.work_moment_m3 / (m.dissipation_m2 + 0.5 * m.crack_opening_m2), 1e-14);
    const MechanismTrial tg = make_cracked_mechanism(p, p.face_point(0.0), cot + 0.55, 0.9, a, 0.0, CrackSpec{d, 0.0, 0.01});
    ASSERT_TRUE(tg.admissible());
    EXPECT_REL_NEAR(tg.mechanism.c_over_gamma_m, (m.work_moment_m3 - 0.01 * m.crack_opening_m2) / m.dissipation_m2, 1e-14);
  }
  // Deeper than the spiral reaches: refused.
  const MechanismTrial deep = make_cracked_mechanism(p, p.face_point(0.5), cot + 0.3, 0.5, a, 0.0, CrackSpec{0.6, 0.0, 0.0});
  EXPECT_EQ(deep.status, Admissibility::crack_too_deep);
}

// A crack along a vertical face of its own depth (the face a cracked failure leaves) met a
// spiral whose tip fell on its own lower exit: a block 1e-14 H wide whose integrals were rounding
// (c/(gamma H) = 0.8246 from area 2.3e-15, before the guard). Cracks and bases shorter than
// 1e-9 H are refused; every mechanism of a sweep from that face's foot stays below the
// full-height column's 1 / (2 tan 62 deg) = 0.2659.
TEST(Mechanism, CrackAlongAFaceOfItsOwnDepthIsNotARoundingError) {
  SequenceScene s;
  s.height_m = 1.0;
  s.failures = 1;
  s.search.crack.mode = CrackMode::given_depth;
  s.search.crack.depth_over_H = 0.3;
  const SequenceResult r = run_failure_sequence(s);
  ASSERT_EQ(r.failures.size(), 1u);
  const Profile& p = r.profiles[1];
  const std::size_t face = p.top_piece() - 1;  // the crack's face, from its tip up to the crest
  ASSERT_NEAR(p.pieces()[face].end_m.y() - p.pieces()[face].start_m.y(), 0.3, 1e-12);
  const double a = std::tan(34.0 * deg);
  const ProfilePoint foot{face, 0.0, p.pieces()[face].start_m};
  const MechanismTrial t = make_cracked_mechanism(p, foot, p.crest_m().x() + 0.00154, 0.0119, a, 0.0, CrackSpec{0.3, 0.0, 0.0});
  EXPECT_FALSE(t.admissible()) << t.mechanism.c_over_gamma_m;
  double worst = 0.0;
  for (double w = 1e-4; w < 0.3; w *= 1.2)
    for (double span = 1e-3; span < 2.5; span *= 1.1) {
      const MechanismTrial m = make_cracked_mechanism(p, foot, p.crest_m().x() + w, span, a, 0.0, CrackSpec{0.3, 0.0, 0.0});
      if (m.admissible()) worst = std::max(worst, m.mechanism.c_over_gamma_m);
    }
  EXPECT_LT(worst, 1.0 / (2.0 * std::tan(62.0 * deg)));
}

}  // namespace
}  // namespace demla::la
