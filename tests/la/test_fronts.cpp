// Weathering fronts: damage at chosen points against eqs. 5-7 written out (the clip, the cap
// at 1, a zero speed, the reach of each front), the closed-form time of full damage, the field
// dissipation against the closed form for uniform c and against an independent dense Simpson
// rule through the ramps' kinks, and the critical search in a uniform field against today's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "demla/la/critical.hpp"
#include "demla/la/fronts.hpp"
#include "demla/la/sequence.hpp"
#include "demla_test/tolerance.hpp"

namespace demla::la {
namespace {

constexpr double deg = std::numbers::pi / 180.0;
constexpr double H = 40.0;

WeatheringFronts clay() {  // the paper's set (a), vx = 0.5 vy
  WeatheringFronts f;
  f.c_ini_Pa = 500e3;
  f.vy_m_per_yr = 0.7;
  f.vx_m_per_yr = 0.35;
  f.vD_per_yr = 0.61;
  return f;
}

double clip(double v) { return v < 0.0 ? 0.0 : v > 1.0 ? 1.0 : v; }

TEST(Fronts, DamageAtChosenPointsFollowsTheEquations) {
  const WeatheringFronts f = clay();
  const FrontsField field(f, H, 90.0 * deg);
  const double dx = f.vx_m_per_yr / f.vD_per_yr, dy = f.vy_m_per_yr / f.vD_per_yr;
  EXPECT_DOUBLE_EQ(f.delta_x_m(), dx);
  EXPECT_DOUBLE_EQ(f.delta_y_m(), dy);
  // Inside both ramps: x = d_face, H - y = d_top on the vertical cliff.
  {
    const double t = 1.0, x = 0.1, y = H - 0.5;
    const Damage d = field.damage({x, y}, t);
    const double ex = (f.vx_m_per_yr * t - x) / dx, ey = (f.vy_m_per_yr * t - (H - y)) / dy;
    ASSERT_GT(ex, 0.0);
    ASSERT_LT(ex, 1.0);
    ASSERT_GT(ey, 0.0);
    ASSERT_LT(ey, 1.0);
    EXPECT_NEAR(d.Dx, ex, 1e-14);
    EXPECT_NEAR(d.Dy, ey, 1e-14);
    EXPECT_NEAR(d.D, std::sqrt(ex * ex + ey * ey), 1e-14);
    EXPECT_NEAR(field.relative_cohesion({x, y}, t), 1.0 - std::sqrt(ex * ex + ey * ey), 1e-14);
  }
  // Deep inside: both clipped to 0.
  EXPECT_EQ(field.damage({10.0, 20.0}, 1.0).D, 0.0);
  EXPECT_EQ(field.relative_cohesion({10.0, 20.0}, 1.0), 1.0);
  // Behind the face, past the ramp: Dx clipped to 1, Dy 0 at mid height.
  {
    const Damage d = field.damage({0.1, 20.0}, 10.0);
    EXPECT_GT((f.vx_m_per_yr * 10.0 - 0.1) / dx, 1.0);
    EXPECT_EQ(d.Dx, 1.0);
    EXPECT_EQ(d.Dy, 0.0);
    EXPECT_EQ(d.D, 1.0);
  }
  // Both ramps at 0.8: sqrt(1.28) > 1 is capped at 1, c = 0.
  {
    const double t = 2.0;
    const Vec2 p{f.vx_m_per_yr * t - 0.8 * dx, H - (f.vy_m_per_yr * t - 0.8 * dy)};
    const Damage d = field.damage(p, t);
    EXPECT_NEAR(d.Dx, 0.8, 1e-12);
    EXPECT_NEAR(d.Dy, 0.8, 1e-12);
    EXPECT_EQ(d.D, 1.0);
    EXPECT_EQ(field.relative_cohesion(p, t), 0.0);
  }
  // The reach: the face's front only at the toe level or above, the top's only behind the face.
  EXPECT_EQ(field.damage({0.1, -0.5}, 1.0).Dx, 0.0);
  EXPECT_EQ(field.damage({-0.5, H - 0.1}, 1.0).Dy, 0.0);
  EXPECT_EQ(field.damage({-0.5, -0.5}, 1e6).D, 0.0);
  // A face inclined at 60 deg: d_face = x - y cot(beta).
  {
    const FrontsField sloped(f, H, 60.0 * deg);
    const Vec2 p{10.0 / std::tan(60.0 * deg) + 0.2, 10.0};
    EXPECT_NEAR(sloped.damage(p, 1.0).Dx, clip((f.vx_m_per_yr - 0.2) / dx), 1e-12);
  }
}

TEST(Fronts, AZeroSpeedGivesItsRampZeroEverywhere) {
  WeatheringFronts f = clay();
  f.vx_m_per_yr = 0.0;
  const FrontsField no_x(f, H, 90.0 * deg);
  EXPECT_EQ(no_x.damage({0.0, 20.0}, 100.0).Dx, 0.0);
  EXPECT_EQ(no_x.damage({0.0, 20.0}, 100.0).D, no_x.damage({0.0, 20.0}, 100.0).Dy);
  EXPECT_EQ(no_x.damage({0.0, H}, 100.0).D, 1.0);  // the top's ramp still acts
  f = clay();
  f.vy_m_per_yr = 0.0;
  const FrontsField no_y(f, H, 90.0 * deg);
  EXPECT_EQ(no_y.damage({5.0, H}, 100.0).Dy, 0.0);
  EXPECT_EQ(no_y.damage({5.0, H}, 1e6).D, 1.0);  // the face's ramp got there
  f.vx_m_per_yr = 0.0;
  const FrontsField none(f, H, 90.0 * deg);
  EXPECT_EQ(none.damage({0.0, H}, 1e9).D, 0.0);
  EXPECT_EQ(none.zero_time_yr({0.0, H}), std::numeric_limits<double>::infinity());
}

TEST(Fronts, ZeroTimeIsWhenTheDamageReachesOne) {
  const WeatheringFronts f = clay();
  const FrontsField field(f, H, 90.0 * deg);
  // The crest corner: both ramps equal, sqrt(2) vD t = 1.
  EXPECT_REL_NEAR(field.zero_time_yr({0.0, H}), 1.0 / (std::sqrt(2.0) * f.vD_per_yr), 1e-14);
  // Far down the face: the face's ramp alone, vD t = 1.
  EXPECT_REL_NEAR(field.zero_time_yr({0.0, 10.0}), 1.0 / f.vD_per_yr, 1e-14);
  for (const Vec2& p : {Vec2{0.2, H - 0.3}, Vec2{1.0, H - 1.0}, Vec2{3.0, H - 0.2}, Vec2{0.1, 25.0}}) {
    SCOPED_TRACE(std::to_string(p.x()) + ", " + std::to_string(p.y()));
    const double t = field.zero_time_yr(p);
    EXPECT_GE(field.damage(p, t * (1.0 + 1e-12)).D, 1.0);
    EXPECT_LT(field.damage(p, t * (1.0 - 1e-6)).D, 1.0);
  }
  EXPECT_EQ(UniformDecayField(1e5, 0.02).zero_time_yr({3.0, 4.0}), 50.0);
}

// The paper's cliff's critical mechanism (metres).
Mechanism paper_mechanism() {
  SequenceScene s;
  const CriticalResult cr = find_critical_mechanism(initial_profile(s), std::tan(34.0 * deg), H, s.search);
  EXPECT_TRUE(cr.found);
  return cr.mechanism;
}

TEST(Fronts, QuadratureOfAUniformFieldIsTheClosedForm) {
  const Mechanism m = paper_mechanism();
  EXPECT_REL_NEAR(field_r2_integral(m, UniformDecayField(2e5, 0.0), 0.0), m.dissipation_m2, 1e-12);
  EXPECT_REL_NEAR(field_r2_integral(m, UniformDecayField(2e5, 0.01), 30.0), 0.7 * m.dissipation_m2, 1e-12);
  // The fronts at t = 0: D = 0 everywhere.
  EXPECT_REL_NEAR(field_r2_integral(m, FrontsField(clay(), H, 90.0 * deg), 0.0), m.dissipation_m2, 1e-12);
  // In units of H: the same integral over H^2.
  EXPECT_REL_NEAR(field_r2_integral(scaled(m, 1.0 / H), FrontsField(clay(), H, 90.0 * deg), 0.0, H),
                  m.dissipation_m2 / (H * H), 1e-12);
}

TEST(Fronts, QuadratureThroughTheRampsAgainstADenseSimpsonRule) {
  const Mechanism m = paper_mechanism();
  WeatheringFronts f;
  f.vx_m_per_yr = 0.004;
  f.vy_m_per_yr = 0.008;
  f.vD_per_yr = 2e-4;  // delta_x = 20 m, delta_y = 40 m: both ramps and the cap cross the spiral
  const FrontsField field(f, H, 90.0 * deg);
  for (const double t : {1500.0, 4000.0, 6000.0}) {
    SCOPED_TRACE(t);
    // Independent: composite Simpson on 400 000 intervals (kinks cost O(h^2) locally).
    const int n = 400000;
    const double a = m.theta0_rad, b = m.thetah_rad, step = (b - a) / n;
    double s = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double th = a + i * step;
      const double r = m.spiral.radius_m(th);
      const double w = i == 0 || i == n ? 1.0 : i % 2 == 1 ? 4.0 : 2.0;
      s += w * field.relative_cohesion(m.spiral.point_m(th), t) * r * r;
    }
    s *= step / 3.0;
    const double q = field_r2_integral(m, field, t);
    EXPECT_REL_NEAR(q, s, 1e-9);
    EXPECT_LT(q, m.dissipation_m2);
    // Without the split (2 samples: the kinks only found by the adaptive refinement).
    FieldQuadrature coarse;
    coarse.samples = 2;
    EXPECT_REL_NEAR(field_r2_integral(m, field, t, 1.0, coarse), s, 1e-8);
  }
}

TEST(Fronts, CrackedMechanismsAndBadQuadratureAreRefused) {
  Mechanism m = paper_mechanism();
  m.crack_depth_m = 1.0;
  EXPECT_THROW((void)field_r2_integral(m, UniformDecayField(1e5, 0.0), 0.0), std::invalid_argument);
  FieldQuadrature q;
  q.tolerance_rel = 0.0;
  EXPECT_THROW(q.validate(), std::invalid_argument);
  WeatheringFronts f;
  f.vD_per_yr = 0.0;
  try {
    f.validate();
    ADD_FAILURE() << "vD = 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fronts.vD_per_yr"), std::string::npos) << e.what();
  }
  f = WeatheringFronts{};
  f.vx_m_per_yr = -1.0;
  EXPECT_THROW(f.validate(), std::invalid_argument);
  SequenceScene s;
  s.search.crack.mode = CrackMode::given_depth;
  const DissipationField d = [](const Mechanism& mm) { return mm.dissipation_m2; };
  EXPECT_THROW((void)find_critical_mechanism(initial_profile(s), 0.6, H, s.search, d), std::invalid_argument);
}

TEST(Fronts, SearchInAUniformFieldIsTodaysOnTheUniformSequencesProfiles) {
  SequenceScene s;
  s.failures = 4;
  const SequenceResult seq = run_failure_sequence(s);
  ASSERT_EQ(seq.failures.size(), 4u);
  const double tan_phi = std::tan(s.phi_deg * deg);
  WeatheringFronts f = clay();
  f.vx_m_per_yr = 0.0;
  f.vy_m_per_yr = 0.0;  // D = 0 for ever
  const FrontsField field(f, H, 90.0 * deg);
  const DissipationField d = [&](const Mechanism& m) { return field_r2_integral(m, field, 100.0, H); };
  for (std::size_t k = 0; k < seq.failures.size(); ++k) {
    SCOPED_TRACE("failure " + std::to_string(k + 1));
    const CriticalResult today = find_critical_mechanism(seq.profiles[k], tan_phi, H, s.search);
    const CriticalResult in_field = find_critical_mechanism(seq.profiles[k], tan_phi, H, s.search, d);
    ASSERT_TRUE(in_field.found);
    EXPECT_REL_NEAR(in_field.c_over_gammaH, today.c_over_gammaH, 1e-9);
    EXPECT_REL_NEAR(in_field.c_over_gammaH, seq.failures[k].critical_c_over_gammaH, 1e-9);
    // The optimum is a flat maximum: the value agrees to 1e-9, the point the local polish stops
    // at (rounding of the quadrature against the closed form) only to about its square root.
    EXPECT_REL_NEAR(in_field.block_area_over_H2, today.block_area_over_H2, 1e-6);
    EXPECT_REL_NEAR(in_field.mechanism.work_moment_m3, today.mechanism.work_moment_m3, 1e-6);
    EXPECT_REL_NEAR(in_field.mechanism.dissipation_m2, today.mechanism.dissipation_m2, 1e-6);
    // Its own values: the field's c_ref / gamma is work / dissipation of that same mechanism.
    EXPECT_REL_NEAR(in_field.mechanism.c_over_gamma_m,
                    in_field.mechanism.work_moment_m3 / in_field.mechanism.dissipation_m2, 1e-12);
    EXPECT_EQ(in_field.pass, today.pass);
  }
}

TEST(Fronts, SteepFaceZeroIsTheCrestCornerOfTheOriginalCliff) {
  SequenceScene s;
  s.height_m = 1.0;
  const Profile p = initial_profile(s);
  const FrontsField field(clay(), H, 90.0 * deg);
  const FaceZero z = steep_face_zero(p, std::tan(34.0 * deg), field, H);
  EXPECT_REL_NEAR(z.time_yr, 1.0 / (std::sqrt(2.0) * clay().vD_per_yr), 1e-14);
  EXPECT_NEAR(z.point_m.x(), 0.0, 1e-12);
  EXPECT_NEAR(z.point_m.y(), H, 1e-12);
  // A face flatter than phi carries no steep point.
  s.beta_deg = 30.0;
  EXPECT_EQ(steep_face_zero(initial_profile(s), std::tan(34.0 * deg), FrontsField(clay(), H, 30.0 * deg), H).time_yr,
            std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace demla::la
