// Walls (dem/src/walls.cpp): the disc-wall spring, read-out, prescribed motion, PFC servo.
#include "walls.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "demla/dem/monitors.hpp"
#include "demla/dem/neighbour.hpp"
#include "demla/dem/scene_io.hpp"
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

TEST(Walls, StressIsNormalForceOverLoadedLength) {
  // Three discs pressed into a 2 m floor by gravity; at rest the floor carries their weight,
  // over the length the scene names (here 0.5 m).
  const double r = 0.01, k = 1.0e6, g = 9.81, m = disc_mass(1000.0, r);
  Scene s = discs_scene({-0.5, 0.0, 0.5}, {r - m * g / k, r - m * g / k, r - m * g / k}, {r, r, r}, k);
  s.walls = {demla::test::floor_wall(1.0)};
  s.walls[0].loaded_length = LoadedLength::given;
  s.walls[0].loaded_length_m = 0.5;
  s.gravity_m_per_s2 = Vec2{0.0, -g};
  const State st = make_state(s);
  EXPECT_EQ(st.walls[0].n_contacts, 3u);
  EXPECT_REL_NEAR(st.walls[0].normal_force_N, 3.0 * m * g, 1e-12);
  EXPECT_EQ(st.walls[0].loaded_length_m, 0.5);
  EXPECT_REL_NEAR(st.walls[0].stress_Pa, 3.0 * m * g / 0.5, 1e-12);
  EXPECT_REL_NEAR(st.walls[0].force_N.y, -3.0 * m * g, 1e-12);  // the discs push the floor down
  EXPECT_REL_NEAR(compute_monitors(s, st).wall_stress_Pa[0], 3.0 * m * g / 0.5, 1e-12);
  EXPECT_REL_NEAR(compute_monitors(s, st).unbalanced_force_ratio + 1.0, 1.0, 1e-12);  // in equilibrium
}

// opposite_walls: the floor of a box loads the current distance between the side walls
// (named, or found as the only two walls perpendicular to it), whatever its segment.
TEST(Walls, OppositeWallsLoadedLengthIsTheDistanceBetweenThePerpendicularWalls) {
  const double r = 0.01, k = 1.0e6, g = 9.81, m = disc_mass(1000.0, r);
  Scene s = discs_scene({-0.5, 0.0, 0.5}, {r - m * g / k, r - m * g / k, r - m * g / k}, {r, r, r}, k);
  s.walls = {demla::test::floor_wall(1.0)};
  Wall left, right;
  left.name = "left";
  left.p0_m = {-0.8, 1.0};
  left.p1_m = {-0.8, 0.0};
  right.name = "right";
  right.p0_m = {0.7, 0.0};
  right.p1_m = {0.7, 1.0};
  right.motion = WallMotion::velocity;
  right.velocity_m_per_s = {0.1, 0.0};
  s.walls.push_back(left);
  s.walls.push_back(right);
  s.walls[0].loaded_length = LoadedLength::opposite_walls;
  s.gravity_m_per_s2 = Vec2{0.0, -g};
  State st = make_state(s);
  EXPECT_REL_NEAR(st.walls[0].loaded_length_m, 1.5, 1e-15);
  EXPECT_REL_NEAR(st.walls[0].stress_Pa, 3.0 * m * g / 1.5, 1e-12);
  for (int n = 0; n < 100; ++n) step(s, st);  // the right wall moves away
  EXPECT_REL_NEAR(st.walls[0].loaded_length_m, 1.5 + 0.1 * st.time_s, 1e-12);
  s.walls[0].opposite_walls = {"right", "left"};
  EXPECT_REL_NEAR(make_state(s).walls[0].loaded_length_m, 1.5, 1e-15);
}

// Scenes that name an impossible loaded length are refused, naming the field.
TEST(Walls, BadLoadedLengthIsRefused) {
  Scene s = discs_scene({0.0}, {0.5}, {0.1});
  s.walls = demla::test::box_walls(1.0, 1.0, 0.1);
  auto refused = [](const Scene& sc, const std::string& part) {
    try {
      validate(sc);
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
      return true;
    }
    return false;
  };
  Scene a = s;
  a.walls[2].loaded_length = LoadedLength::given;  // no length
  EXPECT_TRUE(refused(a, "walls[2] ('top').loaded_length_m"));
  Scene b = s;
  b.walls[2].loaded_length = LoadedLength::opposite_walls;
  b.walls[2].opposite_walls = {"left", "bottom"};  // bottom is parallel to the top
  EXPECT_TRUE(refused(b, "'bottom' is not perpendicular"));
  b.walls[2].opposite_walls = {"left", "nowhere"};
  EXPECT_TRUE(refused(b, "no wall named 'nowhere'"));
  b.walls[2].opposite_walls = {"left", "left"};
  EXPECT_TRUE(refused(b, "twice"));
  b.walls[2].opposite_walls = {"left", "right"};
  EXPECT_FALSE(refused(b, ""));
  Scene c = s;  // three walls perpendicular to the top: which two is ambiguous
  c.walls[2].loaded_length = LoadedLength::opposite_walls;
  Wall mid;
  mid.name = "mid";
  mid.p0_m = {0.5, 0.0};
  mid.p1_m = {0.5, 0.2};
  c.walls.push_back(mid);
  EXPECT_TRUE(refused(c, "walls[2] ('top').loaded_length': \"opposite_walls\" needs exactly two walls"));
}

// The servo gain uses the loaded length too: with a length the scene names (0.05 m, the
// segment is 0.2 m), each step still removes exactly alpha of the stress error. (With the
// segment length in the gain the error would shrink by 1 - alpha * 0.2 / 0.05 and overshoot.)
TEST(Walls, ServoGainUsesTheLoadedLength) {
  const double r = 0.01, L = 0.2;
  Scene s = discs_scene({0.0}, {0.0}, {r}, 1.0e6, 1e-5);
  s.particles.fixed = {1};
  Wall top;
  top.p0_m = {0.5 * L, r - 1e-6};
  top.p1_m = {-0.5 * L, r - 1e-6};
  top.motion = WallMotion::servo;
  top.servo.target_stress_Pa = 5.0e4;
  top.servo.gain_alpha = 0.5;
  top.loaded_length = LoadedLength::given;
  top.loaded_length_m = 0.05;
  s.walls = {top};
  State st = make_state(s);
  double prev = st.walls[0].stress_Pa;
  for (int k = 0; k < 40; ++k) {
    step(s, st);
    const double sig = st.walls[0].stress_Pa;
    EXPECT_NEAR(5.0e4 - sig, 0.5 * (5.0e4 - prev), 1e-9 * 5.0e4) << "step " << k;
    prev = sig;
  }
  EXPECT_REL_NEAR(st.walls[0].stress_Pa, 5.0e4, 1e-9);
  EXPECT_REL_NEAR(st.walls[0].normal_force_N, 5.0e4 * 0.05, 1e-9);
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

// ---- The stress a wall applies is its normal force over the length of the specimen face it
// loads, not over its segment (which may overhang the specimen).

// The sum of the disc-wall spring forces k * overlap on an axis-aligned wall, from the disc
// centres and the wall's line only (independent of detail::wall_gap): `axis` 0 = a vertical
// wall at x = c, 1 = a horizontal wall at y = c; `sign` +1 when the discs are on the low side
// (right / top wall), -1 on the high side (left / bottom wall).
namespace {
double axis_wall_force(const State& st, int axis, double c, double sign, double k) {
  const ParticleStore& P = st.particles;
  double f = 0.0;
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    const double x = axis == 0 ? P.x_m[p] : P.y_m[p];
    const double overlap = sign > 0 ? x + P.radius_m[p] - c : c - (x - P.radius_m[p]);
    if (overlap > 0.0) f += k * overlap;
  }
  return f;
}
}  // namespace

// The example scene: two servo walls at 100 kPa around a 0.05 m box, segments 0.08 m long.
// At the end the stress on each loaded face (sum of disc-wall forces / current distance
// between the two walls perpendicular to it) is within 1 % of the target, and the read-out
// is that stress. Failed before the fix: ~204 kPa on the face while the walls read 100 kPa.
TEST(Walls, ServoCompressionSceneHoldsTheTargetOnTheLoadedFace) {
  Scene s = load_scene(demla::test::data_path("scenes/servo_compression.toml"));
  s.output = {};
  State st = make_state(s);
  const RunResult res = run(s, st, s.stop);
  ASSERT_EQ(res.status, RunStatus::reached_end_step) << res.message;
  const double k = s.material.k_normal_N_per_m;
  const double x_left = st.walls[1].p0_m.x, x_right = st.walls[2].p0_m.x;
  const double y_bottom = st.walls[0].p0_m.y, y_top = st.walls[3].p0_m.y;
  const double width = x_right - x_left, height = y_top - y_bottom;
  ASSERT_LT(width, 0.05);  // the walls closed in: the segments (0.08 m) overhang the box
  const double sig_right = axis_wall_force(st, 0, x_right, +1.0, k) / height;
  const double sig_top = axis_wall_force(st, 1, y_top, +1.0, k) / width;
  const double sig_left = axis_wall_force(st, 0, x_left, -1.0, k) / height;
  const double sig_bottom = axis_wall_force(st, 1, y_bottom, -1.0, k) / width;
  EXPECT_REL_NEAR(sig_right, 1.0e5, 0.01);
  EXPECT_REL_NEAR(sig_top, 1.0e5, 0.01);
  // Fixed walls: the same stress (no gravity, the box in equilibrium).
  EXPECT_REL_NEAR(sig_left, 1.0e5, 0.01);
  EXPECT_REL_NEAR(sig_bottom, 1.0e5, 0.01);
  // The read-out is the stress on the loaded face.
  EXPECT_REL_NEAR(st.walls[2].stress_Pa, sig_right, 1e-9);
  EXPECT_REL_NEAR(st.walls[3].stress_Pa, sig_top, 1e-9);
  EXPECT_REL_NEAR(st.walls[1].stress_Pa, sig_left, 1e-9);
  EXPECT_REL_NEAR(st.walls[0].stress_Pa, sig_bottom, 1e-9);
}

// By default a wall's loaded length is the extent along it of the discs touching it: three
// discs of radius r at x = -0.5, 0, 0.5 on a 2 m floor load 1 m + 2 r of it.
TEST(Walls, DefaultLoadedLengthIsTheExtentOfTheTouchingDiscs) {
  const double r = 0.01, k = 1.0e6, g = 9.81, m = disc_mass(1000.0, r);
  Scene s = discs_scene({-0.5, 0.0, 0.5}, {r - m * g / k, r - m * g / k, r - m * g / k}, {r, r, r}, k);
  s.walls = {demla::test::floor_wall(1.0)};
  s.gravity_m_per_s2 = Vec2{0.0, -g};
  const State st = make_state(s);
  EXPECT_REL_NEAR(st.walls[0].stress_Pa, 3.0 * m * g / (1.0 + 2.0 * r), 1e-12);
}

// ---- A disc is never catapulted through or out of a wall.

// Puts the floor of `s` (wall 0, y = y_wall, x in [x0, x1]) there in the state, as a protocol
// moving a wall between phases would, and re-evaluates the forces. (The discs are placed
// clear of the wall at make_state, so that a load-time check of initial positions does
// not refuse these scenes.)
namespace {
void place_floor(const Scene& s, State& st, double x0, double x1, double y_wall) {
  st.walls[0].p0_m = {x0, y_wall};
  st.walls[0].p1_m = {x1, y_wall};
  rebuild_neighbours(s, st, Resort::never);
  evaluate_forces(s, st);
}
}  // namespace

// A disc pressed into a wall from its particle side feels exactly k * overlap along the
// inward normal; a disc whose centre is 0.5 mm behind the wall feels only its overlap with
// the wall's back face (none when r < 0.5 mm), pushing it further behind: never k (r + 0.5 mm)
// towards the front as before the fix.
TEST(Walls, ForceIsTheSpringOfTheOverlapOnTheDiscsOwnSide) {
  const double k = 5.0e7, delta = 1.0e-5;
  // disc 0: r = 1 mm, centre 0.5 mm behind; disc 1: r = 0.4 mm, 0.5 mm behind;
  // disc 2: r = 1 mm in front, overlap delta.
  Scene s = discs_scene({-0.2, 0.0, 0.2}, {-0.5e-3, -0.5e-3, 1.0e-3 - delta}, {1.0e-3, 0.4e-3, 1.0e-3}, k);
  s.material.density_kg_per_m3 = 2650.0;
  s.walls = {demla::test::floor_wall(1.0)};
  s.walls[0].p0_m = {5.0, 0.0};  // far away at make_state
  s.walls[0].p1_m = {7.0, 0.0};
  State st = make_state(s);
  place_floor(s, st, -1.0, 1.0, 0.0);
  const ParticleStore& P = st.particles;
  EXPECT_DOUBLE_EQ(P.fx_N[0], 0.0);
  EXPECT_REL_NEAR(P.fy_N[0], -k * 0.5e-3, 1e-12);  // behind: pushed further behind
  EXPECT_EQ(P.fx_N[1], 0.0);
  EXPECT_EQ(P.fy_N[1], 0.0);                        // behind, not touching: nothing
  EXPECT_DOUBLE_EQ(P.fx_N[2], 0.0);
  EXPECT_REL_NEAR(P.fy_N[2], k * delta, 1e-9);      // in front: k * overlap along the normal
}

// The disc 0.5 mm behind the wall, left to move: it stays behind, and leaves with the
// energy of its overlap with the back face, k (r - 0.5 mm)^2 / 2 (what a disc pressed that
// far into the front would get); the small disc does not move at all. Before the fix both
// crossed to the front (the 1 mm disc at ~116 m/s, thrown metres in a few ms).
TEST(Walls, DiscBehindAWallIsNotThrownThroughIt) {
  const double k = 5.0e7, r = 1.0e-3, depth = 0.5e-3;
  Scene s = discs_scene({-0.2, 0.2}, {-depth, -depth}, {r, 0.4e-3}, k);
  s.material.density_kg_per_m3 = 2650.0;
  s.walls = {demla::test::floor_wall(1.0)};
  s.walls[0].p0_m = {5.0, 0.0};
  s.walls[0].p1_m = {7.0, 0.0};
  s.time_step.safety = 0.02;  // accurate energy across one collision
  State st = make_state(s);
  place_floor(s, st, -1.0, 1.0, 0.0);
  for (int n = 0; n < 5000; ++n) {
    step(s, st);
    ASSERT_LT(st.particles.y_m[0], 0.0) << "crossed the wall at step " << st.step;
    ASSERT_LT(st.particles.y_m[1], 0.0) << "crossed the wall at step " << st.step;
  }
  const double m = disc_mass(2650.0, r);
  const double v = st.particles.vy_m_per_s[0];
  EXPECT_LT(v, 0.0);
  EXPECT_REL_NEAR(0.5 * m * v * v, 0.5 * k * (r - depth) * (r - depth), 1e-3);
  EXPECT_EQ(st.particles.vy_m_per_s[1], 0.0);
  EXPECT_EQ(st.particles.y_m[1], -depth);
}

// The cliff withdraws walls while debris falls beside them.
// (a) The face wall (x = 0, y in [0, 0.1], soil on the left) slides down into the ground
//     while two discs (r = 2 mm) fall behind it: one with its centre 3 mm behind the wall's
//     line falls past it untouched (x unchanged); one 1 mm behind meets the wall's rounded
//     top end and is deflected off it. Neither crosses to the soil side, neither moves faster
//     than free fall plus twice the wall speed.
// (b) The front-ground wall (y = 0, x in [0, 0.1], foundation below) rises (withdrawn away
//     from the foundation) under a disc falling onto its back: the disc bounces on it and
//     stays above it, with the same speed bound.
// Before the fix both discs were catapulted through the wall (at ~100 m/s).
TEST(Walls, WallWithdrawnPastFallingDebrisDoesNotCatapultIt) {
  const double k = 5.0e7, r = 2.0e-3, g = 9.81, v_wall = 0.5;
  {
    Scene s = discs_scene({3.0e-3, 1.0e-3}, {0.12, 0.16}, {r, r}, k);
    s.material.density_kg_per_m3 = 2650.0;
    s.gravity_m_per_s2 = Vec2{0.0, -g};
    Wall face;
    face.name = "face";
    face.p0_m = {0.0, 0.0};
    face.p1_m = {0.0, 0.1};
    face.particles_on_left = true;  // soil at x < 0
    face.motion = WallMotion::velocity;
    face.velocity_m_per_s = {0.0, -v_wall};
    s.walls = {face};
    State st = make_state(s);
    double vmax = 0.0;
    while (st.time_s < 0.2) {
      step(s, st);
      for (std::uint32_t p = 0; p < 2; ++p) {
        ASSERT_GT(st.particles.x_m[p], 0.0) << "disc " << p << " crossed to the soil side at step " << st.step;
        vmax = std::max(vmax, std::hypot(st.particles.vx_m_per_s[p], st.particles.vy_m_per_s[p]));
      }
    }
    EXPECT_LT(vmax, g * st.time_s + 2.0 * v_wall);
    EXPECT_EQ(st.particles.x_m[0], 3.0e-3);  // fell past the wall untouched
    EXPECT_LT(st.particles.y_m[0], 0.1 - v_wall * st.time_s);
    EXPECT_GT(st.particles.x_m[1], r);       // deflected off the wall's end
  }
  {
    Scene s = discs_scene({0.05}, {0.02}, {r}, k);
    s.material.density_kg_per_m3 = 2650.0;
    s.gravity_m_per_s2 = Vec2{0.0, -g};
    Wall ground;
    ground.name = "front ground";
    ground.p0_m = {0.5, 0.0};  // placed under the disc after make_state
    ground.p1_m = {0.6, 0.0};
    ground.particles_on_left = false;  // foundation below
    ground.motion = WallMotion::velocity;
    ground.velocity_m_per_s = {0.0, 0.05};
    s.walls = {ground};
    State st = make_state(s);
    place_floor(s, st, 0.0, 0.1, 0.0);
    double vmax = 0.0;
    while (st.time_s < 0.3) {
      step(s, st);
      ASSERT_GT(st.particles.y_m[0], st.walls[0].p0_m.y) << "fell through the wall at step " << st.step;
      vmax = std::max(vmax, std::hypot(st.particles.vx_m_per_s[0], st.particles.vy_m_per_s[0]));
    }
    EXPECT_LT(vmax, std::sqrt(2.0 * g * 0.02) + 2.0 * 0.05 * 10.0);
  }
}
