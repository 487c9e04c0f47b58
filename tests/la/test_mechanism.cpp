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

}  // namespace
}  // namespace demla::la
