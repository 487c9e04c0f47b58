// Walls (dem/src/walls.cpp): the disc-wall spring, read-out, prescribed motion, PFC servo.
#include "walls.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "demla/dem/monitors.hpp"
#include "demla/dem/step.hpp"
#include "demla_test/dem_fixtures.hpp"
#include "demla_test/tolerance.hpp"

using namespace demla::dem;
using demla::test::disc_mass;
using demla::test::discs_scene;

TEST(Walls, InwardNormalAndGap) {
  Scene s = discs_scene({0.0}, {0.5}, {0.1});
  s.walls = {demla::test::floor_wall()};
  s.walls.push_back(s.walls[0]);
  s.walls[1].name = "ceiling";
  s.walls[1].p0_m = {-1.0, 1.0};
  s.walls[1].p1_m = {1.0, 1.0};
  s.walls[1].particles_on_left = false;  // particles below
  const auto w = detail::init_walls(s);
  EXPECT_DOUBLE_EQ(w[0].normal.y, 1.0);
  EXPECT_DOUBLE_EQ(w[1].normal.y, -1.0);
  double dx = 0, dy = 0;
  EXPECT_NEAR(detail::wall_gap(detail::wall_geom(w[0]), 0.3, 0.05, 0.1, dx, dy), -0.05, 1e-15);
  EXPECT_DOUBLE_EQ(dy, 1.0);
  // Past the end the segment acts as a rounded end.
  EXPECT_NEAR(detail::wall_gap(detail::wall_geom(w[0]), 1.3, 0.4, 0.1, dx, dy), 0.4, 1e-15);
  EXPECT_NEAR(dx, 0.6, 1e-15);
  EXPECT_NEAR(dy, 0.8, 1e-15);
}

// A disc resting on a floor under gravity oscillates about the equilibrium overlap m g / k
// with period 2 pi sqrt(m / k) (linear spring, contact kept: amplitude below m g / k).
TEST(Walls, DiscOnWallOscillatesWithPeriodTwoPiSqrtMOverK) {
  const double r = 0.01, k = 1.0e4, g = 9.81;
  const double m = disc_mass(1000.0, r);
  const double d0 = m * g / k;
  Scene s = discs_scene({0.0}, {r - d0 + 0.5 * d0}, {r}, 1.0e6);
  s.walls = {demla::test::floor_wall()};
  s.walls[0].k_normal_N_per_m = k;  // wall spring (the discs' own kn is irrelevant here)
  s.gravity_m_per_s2 = Vec2{0.0, -g};
  s.time_step.safety = 0.01;
  State st = make_state(s);
  const double period = 2.0 * std::numbers::pi * std::sqrt(m / k);
  std::vector<double> up_crossings;
  double ymin = 1e9, ymax = -1e9;
  double prev_v = st.particles.vy_m_per_s[0], prev_t = st.time_s;
  while (st.time_s < 5.2 * period) {
    step(s, st);
    const double v = st.particles.vy_m_per_s[0];
    if (prev_v < 0.0 && v >= 0.0) up_crossings.push_back(prev_t + (st.time_s - prev_t) * (-prev_v) / (v - prev_v));
    prev_v = v;
    prev_t = st.time_s;
    ymin = std::min(ymin, st.particles.y_m[0]);
    ymax = std::max(ymax, st.particles.y_m[0]);
  }
  ASSERT_GE(up_crossings.size(), 5u);
  const double measured = (up_crossings.back() - up_crossings.front()) / (up_crossings.size() - 1);
  EXPECT_REL_NEAR(measured, period, 1e-4);
  EXPECT_REL_NEAR(ymax - ymin, d0, 1e-3);  // amplitude 0.5 d0 kept (no damping)
  EXPECT_EQ(st.walls[0].n_contacts, 1u);
}

TEST(Walls, StressIsNormalForceOverLength) {
  // Three discs pressed into a 2 m floor by gravity; at rest the floor carries their weight.
  const double r = 0.01, k = 1.0e6, g = 9.81, m = disc_mass(1000.0, r);
  Scene s = discs_scene({-0.5, 0.0, 0.5}, {r - m * g / k, r - m * g / k, r - m * g / k}, {r, r, r}, k);
  s.walls = {demla::test::floor_wall(1.0)};
  s.gravity_m_per_s2 = Vec2{0.0, -g};
  const State st = make_state(s);
  EXPECT_EQ(st.walls[0].n_contacts, 3u);
  EXPECT_REL_NEAR(st.walls[0].normal_force_N, 3.0 * m * g, 1e-12);
  EXPECT_REL_NEAR(st.walls[0].stress_Pa, 3.0 * m * g / 2.0, 1e-12);
  EXPECT_REL_NEAR(st.walls[0].force_N.y, -3.0 * m * g, 1e-12);  // the discs push the floor down
  EXPECT_REL_NEAR(compute_monitors(s, st).wall_stress_Pa[0], 3.0 * m * g / 2.0, 1e-12);
  EXPECT_REL_NEAR(compute_monitors(s, st).unbalanced_force_ratio + 1.0, 1.0, 1e-12);  // in equilibrium
}

TEST(Walls, PrescribedVelocityMovesTheWall) {
  Scene s = discs_scene({0.0}, {0.5}, {0.01});
  s.walls = {demla::test::floor_wall()};
  s.walls[0].motion = WallMotion::velocity;
  s.walls[0].velocity_m_per_s = {0.0, 0.1};
  s.time_step.dt_s = 1e-4;
  State st = make_state(s);
  for (int k = 0; k < 1000; ++k) step(s, st);
  EXPECT_REL_NEAR(st.walls[0].p0_m.y, 0.1 * st.time_s, 1e-12);
  EXPECT_REL_NEAR(st.walls[0].p1_m.y, 0.1 * st.time_s, 1e-12);
  EXPECT_DOUBLE_EQ(st.walls[0].p0_m.x, -1.0);
}

// A servo wall pressing a kinematic (immovable) disc: each step removes the fraction alpha of
// the stress error (G = alpha L / (k N dt)), so the stress rises monotonically to the target.
TEST(Walls, ServoOnFixedDiscReachesTargetMonotonically) {
  const double r = 0.01, L = 0.2;
  Scene s = discs_scene({0.0}, {0.0}, {r}, 1.0e6, 1e-5);
  s.particles.fixed = {1};
  Wall top;
  top.name = "top";
  top.p0_m = {0.5 * L, r - 1e-6};  // just touching
  top.p1_m = {-0.5 * L, r - 1e-6};
  top.motion = WallMotion::servo;
  top.servo.target_stress_Pa = 5.0e4;
  top.servo.gain_alpha = 0.5;
  s.walls = {top};
  State st = make_state(s);
  double prev = st.walls[0].stress_Pa;
  for (int k = 0; k < 60; ++k) {
    step(s, st);
    const double sig = st.walls[0].stress_Pa;
    EXPECT_GE(sig, prev) << "step " << k;
    EXPECT_LE(sig, 5.0e4 * (1 + 1e-12)) << "overshoot at step " << k;
    // error halves each step
    EXPECT_NEAR(5.0e4 - sig, 0.5 * (5.0e4 - prev), 1e-9 * 5.0e4) << "step " << k;
    prev = sig;
  }
  EXPECT_REL_NEAR(st.walls[0].stress_Pa, 5.0e4, 1e-12);
}

// The PFC servo on a granular packing: a box of discs, the top wall servo-controlled to a
// target stress; it gets there and does not overshoot it.
TEST(Walls, ServoOnPackingReachesTargetWithoutOvershoot) {
  std::vector<double> x, y, r;
  demla::test::square_lattice(8, 8, 0.005, 0.0, x, y, r);
  std::mt19937_64 rng(5);
  for (std::size_t k = 0; k < x.size(); ++k) {
    r[k] *= 0.9 + 0.1 * static_cast<double>(rng() >> 11) * 0x1.0p-53;  // a loose, irregular packing
  }
  Scene s = discs_scene(x, y, r, 1.0e6);
  s.material.tan_phi_mu = 0.3;
  s.damping = LocalDamping{0.3};
  const double w = 16 * 0.005, h = 16 * 0.005 + 0.002;
  s.walls = demla::test::box_walls(w, h, 0.01);
  s.walls[2].motion = WallMotion::servo;
  s.walls[2].servo.target_stress_Pa = 2.0e4;
  s.walls[2].servo.max_speed_m_per_s = 0.05;
  State st = make_state(s);
  double peak = 0.0;
  for (int k = 0; k < 60000; ++k) {
    step(s, st);
    peak = std::max(peak, st.walls[2].stress_Pa);
  }
  EXPECT_REL_NEAR(st.walls[2].stress_Pa, 2.0e4, 0.01);
  EXPECT_LE(peak, 2.0e4 * 1.02) << "servo overshoot";
  EXPECT_GT(st.walls[2].n_contacts, 3u);
}
