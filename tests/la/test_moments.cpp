// Closed-form Green's-theorem moments against quadrature: each piece's contribution against
// a numerical line integral, a spiral sector against its textbook area, and whole failure
// blocks (the first failure, and blocks cut from profiles that already hold spiral arcs)
// against an independent polar-coordinate integration (la_reference.hpp), to 1e-9.
#include <gtest/gtest.h>

#include <boost/math/quadrature/gauss_kronrod.hpp>

#include <cmath>
#include <numbers>

#include "demla/la/sequence.hpp"
#include "demla_test/tolerance.hpp"
#include "la_reference.hpp"
#include "moments.hpp"

namespace demla::la {
namespace {

using detail::AreaMoments;
using GK = boost::math::quadrature::gauss_kronrod<double, 61>;

// The three loop integrals along a parametrised curve, by quadrature.
template <class P, class D>
AreaMoments line_integrals(P point, D deriv, double a, double b, const Vec2& origin) {
  auto pxdp = [&](double t) {
    const Vec2 p = point(t) - origin;
    const Vec2 d = deriv(t);
    return p.x() * d.y() - p.y() * d.x();
  };
  AreaMoments m;
  m.area_m2 = 0.5 * GK::integrate(pxdp, a, b, 8, 1e-13);
  m.sx_m3 = GK::integrate([&](double t) { return (point(t) - origin).x() * pxdp(t) / 3.0; }, a, b, 8, 1e-13);
  m.sy_m3 = GK::integrate([&](double t) { return (point(t) - origin).y() * pxdp(t) / 3.0; }, a, b, 8, 1e-13);
  return m;
}

void expect_close(const AreaMoments& got, const AreaMoments& ref, double rel, double scale) {
  EXPECT_NEAR(got.area_m2, ref.area_m2, rel * scale * scale);
  EXPECT_NEAR(got.sx_m3, ref.sx_m3, rel * scale * scale * scale);
  EXPECT_NEAR(got.sy_m3, ref.sy_m3, rel * scale * scale * scale);
}

TEST(Moments, UnitSquareFromSegments) {
  const Vec2 o(0.3, -0.2);
  const Vec2 c[4] = {{1, 1}, {2, 1}, {2, 2}, {1, 2}};  // counter-clockwise
  AreaMoments m;
  for (int i = 0; i < 4; ++i) m += detail::segment_contribution(c[i], c[(i + 1) % 4], o);
  EXPECT_NEAR(m.area_m2, 1.0, 1e-15);
  EXPECT_NEAR(m.sx_m3, 1.5 - 0.3, 1e-14);  // centroid (1.5, 1.5) relative to o
  EXPECT_NEAR(m.sy_m3, 1.5 + 0.2, 1e-14);
}

TEST(Moments, ArcContributionMatchesLineQuadrature) {
  for (double a : {0.0, 1e-12, 0.3, 0.6745, 1.4}) {
    LogSpiral s;
    s.centre_m = Vec2(-7.0, 55.0);
    s.r0_m = 35.0;
    s.theta0_rad = 0.75;
    s.tan_phi = a;
    for (const Vec2& origin : {Vec2(0, 0), Vec2(-7.0, 55.0), Vec2(20.0, 10.0)}) {
      for (auto [ta, tb] : {std::pair{0.75, 1.6}, std::pair{1.9, 0.2}, std::pair{1.0, 1.0001}}) {
        const AreaMoments got = detail::arc_contribution(s, ta, tb, origin);
        const AreaMoments ref = line_integrals([&](double t) { return s.point_m(t); },
                                               [&](double t) { return s.derivative_m(t); }, ta, tb, origin);
        expect_close(got, ref, 1e-12, 60.0);
      }
    }
  }
}

TEST(Moments, SpiralSectorHasTheTextbookArea) {
  // Sector between two radii and the arc: area = r0^2 (e^{2 a h} - 1) / (4 a).
  for (double a : {0.0, 0.2, 0.6745}) {
    LogSpiral s;
    s.centre_m = Vec2(1.0, 2.0);
    s.r0_m = 3.0;
    s.theta0_rad = 0.4;
    s.tan_phi = a;
    const double h = 1.1;
    // Clockwise loop: centre -> p(theta0) -> arc (increasing theta) -> centre.
    AreaMoments loop = detail::segment_contribution(s.centre_m, s.point_m(0.4), Vec2(0, 0));
    loop += detail::arc_contribution(s, 0.4, 0.4 + h, Vec2(0, 0));
    loop += detail::segment_contribution(s.point_m(0.4 + h), s.centre_m, Vec2(0, 0));
    const double expected = a == 0.0 ? 4.5 * h : 9.0 * std::expm1(2 * a * h) / (4 * a);
    EXPECT_REL_NEAR(-loop.area_m2, expected, 1e-14);
  }
}

TEST(Moments, ArcContributionIsContinuousAtZeroFriction) {
  LogSpiral s;
  s.centre_m = Vec2(-5.0, 48.0);
  s.r0_m = 30.0;
  s.theta0_rad = 0.6;
  const AreaMoments circle = detail::arc_contribution(s, 0.6, 1.5, Vec2(0, 0));
  double prev_err = 1e300;
  for (double a : {1e-3, 1e-6, 1e-9, 1e-12, 1e-15}) {
    s.tan_phi = a;
    const AreaMoments m = detail::arc_contribution(s, 0.6, 1.5, Vec2(0, 0));
    const double err = std::abs(m.sx_m3 - circle.sx_m3) / std::abs(circle.sx_m3);
    EXPECT_TRUE(std::isfinite(m.area_m2) && std::isfinite(m.sx_m3) && std::isfinite(m.sy_m3));
    EXPECT_LT(err, 10.0 * a + 1e-14) << a;  // first order in a, down to rounding
    EXPECT_LE(err, prev_err);
    prev_err = err;
  }
}

// Polar-quadrature reference for a sequence's failure blocks.
void check_blocks_against_polar(double phi_deg, int failures) {
  SequenceScene scene;
  scene.phi_deg = phi_deg;
  scene.failures = failures;
  const SequenceResult r = run_failure_sequence(scene);
  ASSERT_EQ(r.failures.size(), static_cast<std::size_t>(failures)) << r.stop_message;
  for (int k = 0; k < failures; ++k) {
    const Mechanism& m = r.failures[static_cast<std::size_t>(k)].mechanism;
    const test::PolarBlock ref = test::polar_block(r.profiles[static_cast<std::size_t>(k)], m);
    EXPECT_REL_NEAR(m.area_m2, ref.area_m2, 1e-9) << "failure " << k + 1;
    EXPECT_REL_NEAR(m.first_moment_m3, ref.first_moment_m3, 1e-9) << "failure " << k + 1;
    EXPECT_REL_NEAR(m.dissipation_m2, ref.dissipation_m2, 1e-12) << "failure " << k + 1;
  }
}

TEST(Moments, FirstFailureBlockMatchesPolarQuadrature) { check_blocks_against_polar(34.0, 1); }

TEST(Moments, BlocksCutFromProfilesWithSpiralArcsMatchPolarQuadrature) {
  // Failure 2 leaves the toe and passes under the first arc; failures 3-4 leave the face
  // higher up, from a point on an older arc, so the block boundary holds arc pieces.
  check_blocks_against_polar(34.0, 4);
}

TEST(Moments, CohesiveCircleBlocksMatchPolarQuadrature) {
  // phi = 0: the toe circle (the next failure is a circle of unbounded depth: no block); a
  // small friction keeps the circles finite and passing under the toe.
  check_blocks_against_polar(0.0, 1);
  check_blocks_against_polar(0.5, 3);
}

}  // namespace
}  // namespace demla::la
