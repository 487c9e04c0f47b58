// Log spirals and pieces: points, derivatives, lengths and r^2 integrals against numerical
// differentiation and quadrature; the spiral through two exits; continuity at tan phi -> 0.
#include <gtest/gtest.h>

#include <boost/math/quadrature/gauss_kronrod.hpp>

#include <cmath>
#include <numbers>

#include "demla/la/geometry.hpp"
#include "demla_test/tolerance.hpp"

namespace demla::la {
namespace {

using GK = boost::math::quadrature::gauss_kronrod<double, 61>;

LogSpiral sample_spiral(double tan_phi) {
  LogSpiral s;
  s.centre_m = Vec2(-3.0, 52.0);
  s.r0_m = 40.0;
  s.theta0_rad = 0.8;
  s.tan_phi = tan_phi;
  return s;
}

TEST(LogSpiral, RadiusAndPointFollowTheClockwiseConvention) {
  const LogSpiral s = sample_spiral(0.6745);
  EXPECT_DOUBLE_EQ(s.radius_m(0.8), 40.0);
  EXPECT_REL_NEAR(s.radius_m(1.3), 40.0 * std::exp(0.5 * 0.6745), 1e-15);
  const Vec2 p = s.point_m(std::numbers::pi / 2);  // straight below the centre
  EXPECT_NEAR(p.x(), -3.0, 1e-12);
  EXPECT_LT(p.y(), 52.0);
}

TEST(LogSpiral, DerivativeMatchesCentralDifferences) {
  const LogSpiral s = sample_spiral(0.4);
  for (double t : {0.1, 0.9, 1.7, 2.5}) {
    const double h = 1e-6;
    const Vec2 fd = (s.point_m(t + h) - s.point_m(t - h)) / (2 * h);
    EXPECT_NEAR((s.derivative_m(t) - fd).norm() / fd.norm(), 0.0, 1e-8);
  }
}

TEST(LogSpiral, R2IntegralAndArcLengthMatchQuadrature) {
  for (double a : {0.0, 1e-9, 0.2, 0.6745, 1.5}) {
    const LogSpiral s = sample_spiral(a);
    const double ta = 0.3;
    const double tb = 1.9;
    const double r2 = GK::integrate([&](double t) { return std::pow(s.radius_m(t), 2); }, ta, tb, 15, 1e-15);
    const double len = GK::integrate([&](double t) { return s.derivative_m(t).norm(); }, ta, tb, 15, 1e-15);
    EXPECT_REL_NEAR(s.r2_integral_m2(ta, tb), r2, 1e-13) << "tan phi " << a;
    EXPECT_REL_NEAR(s.arc_length_m(ta, tb), len, 1e-13) << "tan phi " << a;
    // Signed: reversing the limits flips the sign.
    EXPECT_REL_NEAR(s.r2_integral_m2(tb, ta), -r2, 1e-13);
    // theta_after_length inverts arc_length_m, both ways.
    EXPECT_NEAR(s.theta_after_length(ta, len), tb, 1e-12);
    EXPECT_NEAR(s.theta_after_length(tb, -len), ta, 1e-12);
  }
}

TEST(LogSpiral, DissipationIsContinuousAtZeroFriction) {
  // The closed form r0^2 (e^{2 a h} - 1) / (2a) must tend to r0^2 h with no 0/0.
  const double h = 0.7;
  const double circle = sample_spiral(0.0).r2_integral_m2(0.8, 0.8 + h);
  EXPECT_DOUBLE_EQ(circle, 1600.0 * h);
  for (double a : {1e-4, 1e-8, 1e-12, 1e-16, 1e-300}) {
    const double v = sample_spiral(a).r2_integral_m2(0.8, 0.8 + h);
    EXPECT_TRUE(std::isfinite(v));
    EXPECT_NEAR(v, circle, circle * 3.0 * a) << "tan phi " << a;  // first-order term a h
  }
  EXPECT_DOUBLE_EQ(sample_spiral(0.0).arc_length_m(0.8, 0.8 + h), 40.0 * h);
  EXPECT_NEAR(sample_spiral(1e-14).arc_length_m(0.8, 0.8 + h), 40.0 * h, 1e-10);
}

TEST(LogSpiral, ThroughTwoExitsReproducesThemAndTheSpan) {
  for (double a : {0.0, 1e-10, 0.3, 0.6745, 1.2}) {
    for (double span : {1e-3, 0.36, 1.2, 2.8}) {
      const Vec2 upper(18.49, 40.0);
      const Vec2 lower(0.0, 0.0);
      const LogSpiral s = LogSpiral::through(upper, lower, span, a);
      EXPECT_NEAR((s.point_m(s.theta0_rad) - upper).norm(), 0.0, 1e-9 * 40.0) << a << " " << span;
      EXPECT_NEAR((s.point_m(s.theta0_rad + span) - lower).norm(), 0.0, 1e-9 * 40.0) << a << " " << span;
      EXPECT_REL_NEAR(s.radius_m(s.theta0_rad + span) / s.r0_m, std::exp(a * span), 1e-12);
    }
  }
}

TEST(LogSpiral, PaperFirstMechanismGeometry) {
  // Chen's vertical cliff, phi = 34 deg: theta0 = 48.12, thetah = 68.67 deg put the exits
  // H = 0.4423 r0 apart vertically and L = 0.4622 H apart horizontally.
  constexpr double deg = std::numbers::pi / 180.0;
  LogSpiral s;
  s.r0_m = 1.0;
  s.theta0_rad = 48.12 * deg;
  s.tan_phi = std::tan(34.0 * deg);
  const Vec2 a = s.point_m(48.12 * deg);
  const Vec2 b = s.point_m(68.67 * deg);
  const double h = a.y() - b.y();
  EXPECT_NEAR((a.x() - b.x()) / h, 0.4622, 2e-3);
}

TEST(Piece, SegmentAndArcBasics) {
  const Piece seg = Piece::segment(Vec2(0, 0), Vec2(3, 4));
  EXPECT_DOUBLE_EQ(seg.length_m(), 5.0);
  EXPECT_DOUBLE_EQ(seg.param_at_length(2.5), 0.5);
  EXPECT_NEAR((seg.direction(0.3) - Vec2(0.6, 0.8)).norm(), 0.0, 1e-15);

  const LogSpiral s = sample_spiral(0.5);
  // Traversed towards smaller theta (how failure arcs sit in a profile, toe to top).
  const Piece arc = Piece::arc(s, 1.6, 0.9);
  EXPECT_NEAR((arc.start_m - s.point_m(1.6)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(arc.length_m(), std::abs(s.arc_length_m(1.6, 0.9)), 1e-12);
  const double mid = arc.param_at_length(0.5 * arc.length_m());
  EXPECT_NEAR(std::abs(s.arc_length_m(1.6, mid)), 0.5 * arc.length_m(), 1e-9);
  EXPECT_TRUE(arc.contains_param(1.2));
  EXPECT_FALSE(arc.contains_param(1.7));
  // Unit tangent in profile order: from start towards end.
  const Vec2 fd = (arc.point_m(1.2 - 1e-6) - arc.point_m(1.2 + 1e-6)).normalized();
  EXPECT_NEAR((arc.direction(1.2) - fd).norm(), 0.0, 1e-8);
}

}  // namespace
}  // namespace demla::la
