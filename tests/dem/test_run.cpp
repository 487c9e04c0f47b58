// run() (dem/src/run.cpp): stop conditions and clean stops on numerical trouble; the
// observer only ever sees states that passed the guards.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "demla/dem/monitors.hpp"
#include "demla/dem/protocols.hpp"
#include "demla/dem/step.hpp"
#include "demla_test/dem_fixtures.hpp"
#include "demla_test/tolerance.hpp"

using namespace demla::dem;
using demla::test::discs_scene;

namespace {

Scene falling_disc() {
  Scene s = discs_scene({0.0}, {1.0}, {0.01}, 1.0e3, 1.0e-3);
  s.gravity_m_per_s2 = Vec2{0.0, -9.81};
  s.walls = {demla::test::floor_wall()};
  s.guards.domain = Box{-2.0, -2.0, 2.0, 2.0};
  return s;
}

}  // namespace

TEST(Run, StopsAtEndStepAndEndTime) {
  const Scene s = falling_disc();
  State st = make_state(s);
  RunResult r = run(s, st, after_steps(st, 123));
  EXPECT_EQ(r.status, RunStatus::reached_end_step);
  EXPECT_EQ(r.steps_run, 123u);
  EXPECT_EQ(st.step, 123u);
  StopCondition t;
  t.end_time_s = 0.2;
  r = run(s, st, t);
  EXPECT_EQ(r.status, RunStatus::reached_end_time);
  EXPECT_EQ(st.step, 200u);  // 0.2 s at dt = 1 ms, despite the rounding of the time sum
  EXPECT_THROW(run(s, st, StopCondition{}), std::invalid_argument);
}

TEST(Run, StopsWhenAMonitorCrossesItsValue) {
  const Scene s = falling_disc();
  State st = make_state(s);
  StopCondition c;
  c.end_step = 100000;
  c.check_every_steps = 10;
  c.monitor = MonitorStop{MonitorId::kinetic_energy_J, 0, Crossing::rises_above, 1.0, 0};
  const RunResult r = run(s, st, c);
  EXPECT_EQ(r.status, RunStatus::monitor_crossed);
  EXPECT_NE(r.message.find("kinetic_energy_J"), std::string::npos) << r.message;
  // Free fall: KE = m g^2 t^2 / 2 passes 1 J at t = sqrt(2 / m) / g; checked every 10 steps.
  const double m = demla::test::disc_mass(1000.0, 0.01);
  const double t_cross = std::sqrt(2.0 / m) / 9.81;
  EXPECT_GE(st.time_s, t_cross);
  EXPECT_LT(st.time_s, t_cross + 10.5e-3);
  EXPECT_EQ(st.step % 10, 0u);
  EXPECT_GT(compute_monitors(s, st).kinetic_energy_J, 1.0);
}

TEST(Run, ObserverSeesGoodStatesAndCanStop) {
  const Scene s = falling_disc();
  State st = make_state(s);
  std::vector<std::uint64_t> seen;
  Observer obs{25, [&](const State& z) {
                 seen.push_back(z.step);
                 return z.step < 100;
               }};
  const RunResult r = run(s, st, after_steps(st, 1000), obs);
  EXPECT_EQ(r.status, RunStatus::stopped_by_observer);
  EXPECT_EQ(seen, (std::vector<std::uint64_t>{25, 50, 75, 100}));
  // At the end of a normal run the observer gets the final state once.
  seen.clear();
  Observer obs2{1000, [&](const State& z) {
                  seen.push_back(z.step);
                  return true;
                }};
  run(s, st, after_steps(st, 30), obs2);
  EXPECT_EQ(seen, (std::vector<std::uint64_t>{130}));
}

TEST(Run, NaNStopsCleanlyWithMessage) {
  const Scene s = falling_disc();
  State st = make_state(s);
  run(s, st, after_steps(st, 50));
  st.particles.vx_m_per_s[0] = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t last_seen = 0;
  Observer obs{10, [&](const State& z) {
                 last_seen = z.step;
                 return true;
               }};
  const RunResult r = run(s, st, after_steps(st, 1000), obs);
  EXPECT_EQ(r.status, RunStatus::nan_detected);
  EXPECT_TRUE(is_trouble(r.status));
  EXPECT_NE(r.message.find("non-finite"), std::string::npos) << r.message;
  EXPECT_EQ(last_seen, 0u);  // the observer never saw the bad state
  EXPECT_EQ(r.last_good_step, 50u);
}

TEST(Run, DiscLeavingTheDomainStops) {
  Scene s = discs_scene({0.0}, {0.0}, {0.01}, 1.0e3, 1.0e-3);
  s.particles.vx_m_per_s = {10.0};
  s.particles.vy_m_per_s = {0.0};
  s.guards.domain = Box{-1.0, -1.0, 1.0, 1.0};
  s.guards.check_every_steps = 1;
  State st = make_state(s);
  const RunResult r = run(s, st, after_steps(st, 1000));
  EXPECT_EQ(r.status, RunStatus::left_domain);
  EXPECT_NE(r.message.find("left the domain"), std::string::npos) << r.message;
  EXPECT_NEAR(st.particles.x_m[0], 1.0, 0.011);
}

TEST(Run, OverlapBeyondTheLimitStops) {
  // Two soft discs thrown at each other far too fast for their stiffness.
  Scene s = discs_scene({0.0, 0.03}, {0.0, 0.0}, {0.01, 0.01}, 10.0, 1e-4);
  s.particles.vx_m_per_s = {5.0, -5.0};
  s.particles.vy_m_per_s = {0.0, 0.0};
  s.guards.check_every_steps = 1;
  State st = make_state(s);
  const RunResult r = run(s, st, after_steps(st, 100000));
  EXPECT_EQ(r.status, RunStatus::overlap_limit);
  EXPECT_NE(r.message.find("max_overlap_over_diameter"), std::string::npos) << r.message;
}

TEST(Run, OverlapGuardTripsAtTheStepOfTheExactTest) {
  // The guard pre-tests overlaps with sqrt and decides with std::hypot: it must stop at the
  // first step whose hypot overlap is beyond the limit, as a test of every pair with hypot.
  Scene s = discs_scene({0.0, 0.0203}, {0.0, 0.0007}, {0.01, 0.0102}, 1.0e-3, 1e-4);
  s.particles.vx_m_per_s = {0.013, -0.011};
  s.particles.vy_m_per_s = {0.0, -0.0003};
  s.guards.check_every_steps = 1;
  s.guards.max_overlap_over_diameter = 0.01;
  State ref = make_state(s);
  std::uint64_t exact_step = 0;
  for (int k = 0; k < 200000 && exact_step == 0; ++k) {
    step(s, ref);
    const ParticleStore& P = ref.particles;
    const double ov = P.radius_m[0] + P.radius_m[1] - std::hypot(P.x_m[1] - P.x_m[0], P.y_m[1] - P.y_m[0]);
    if (ov > s.guards.max_overlap_over_diameter * 2.0 * std::min(P.radius_m[0], P.radius_m[1])) exact_step = ref.step;
  }
  ASSERT_GT(exact_step, 1u);
  State st = make_state(s);
  const RunResult r = run(s, st, after_steps(st, 200000));
  EXPECT_EQ(r.status, RunStatus::overlap_limit);
  EXPECT_EQ(st.step, exact_step);
}

TEST(Run, EnergyGrowthStops) {
  // An undamped elastic pair integrated with a time step far above the stability limit
  // (forced into the state, past make_state's check): the energy blows up.
  Scene s = discs_scene({0.0, 0.0199}, {0.0, 0.0}, {0.01, 0.01}, 1.0e6);
  s.bonds = Bonds{BondModel::DF, 1.0e9, true};  // bonded: they keep interacting
  s.particles.vx_m_per_s = {0.01, -0.01};
  s.particles.vy_m_per_s = {0.0, 0.0};
  s.guards.max_energy_growth_rel = 0.01;
  s.guards.check_every_steps = 1;
  State st = make_state(s);
  st.dt_s = 2.5 * st.dt_critical_s;
  const RunResult r = run(s, st, after_steps(st, 10000));
  EXPECT_TRUE(r.status == RunStatus::energy_growth || r.status == RunStatus::overlap_limit) << to_string(r.status);
  EXPECT_EQ(r.status, RunStatus::energy_growth) << r.message;
  EXPECT_LT(r.steps_run, 100u);
}

namespace {

// The bonded pair of EnergyGrowthStops under gravity, its centres at height y0.
RunResult blow_up_at_height(double y0, std::uint64_t& step_out) {
  Scene s = discs_scene({0.0, 0.0199}, {y0, y0}, {0.01, 0.01}, 1.0e6);
  s.bonds = Bonds{BondModel::DF, 1.0e9, true};
  s.gravity_m_per_s2 = Vec2{0.0, -9.81};
  s.particles.vx_m_per_s = {0.01, -0.01};
  s.particles.vy_m_per_s = {0.0, 0.0};
  s.guards.max_energy_growth_rel = 0.01;
  s.guards.check_every_steps = 1;
  State st = make_state(s);
  st.dt_s = 2.5 * st.dt_critical_s;
  const RunResult r = run(s, st, after_steps(st, 10000));
  step_out = st.step;
  return r;
}

// Three discs at rest in a row on a floor wall at height y0 (undamped, energy guard on).
Scene row_on_floor(double y0) {
  Scene s = discs_scene({0.0, 0.02, 0.04}, {y0 + 0.01, y0 + 0.01, y0 + 0.01}, {0.01, 0.01, 0.01}, 1.0e6);
  s.gravity_m_per_s2 = Vec2{0.0, -9.81};
  Wall floor = demla::test::floor_wall();
  floor.p0_m.y = floor.p1_m.y = y0;
  s.walls = {floor};
  s.guards.max_energy_growth_rel = 0.01;
  s.guards.check_every_steps = 1;
  return s;
}

}  // namespace

TEST(Run, EnergyGuardDoesNotDependOnTheOrigin) {
  // The same blow-up 1000 m higher (or lower) trips the same guard at the same step: the
  // guard's energy scale and its gravity potential do not depend on where y = 0 is.
  std::uint64_t at0 = 0, up = 0, down = 0;
  const RunResult r0 = blow_up_at_height(0.0, at0);
  const RunResult r1 = blow_up_at_height(1000.0, up);
  const RunResult r2 = blow_up_at_height(-1000.0, down);
  ASSERT_EQ(r0.status, RunStatus::energy_growth) << r0.message;
  EXPECT_LT(at0, 100u);
  EXPECT_EQ(r1.status, RunStatus::energy_growth) << r1.message;
  EXPECT_EQ(r2.status, RunStatus::energy_growth) << r2.message;
  EXPECT_EQ(up, at0);
  EXPECT_EQ(down, at0);
}

TEST(Run, RemovingDiscsDoesNotTripTheEnergyGuardWhereverTheOriginIs) {
  // Removing a disc takes its energy away; with the gravity potential measured from y = 0 a
  // disc far below the origin carried a large negative potential, and removing it looked
  // like an energy gain. The guard's potential is measured from the bottom of the guard
  // domain, so a removal never raises the guard's energy.
  for (double y0 : {0.0, -1000.0, 1000.0}) {
    const Scene s = row_on_floor(y0);
    State st = make_state(s);
    RunResult r = run(s, st, after_steps(st, 300));
    ASSERT_EQ(r.status, RunStatus::reached_end_step) << "y0 = " << y0 << ": " << r.message;
    ASSERT_EQ(remove_particles(s, st, {0, 1, 0}), 1u);
    r = run(s, st, after_steps(st, 300));
    EXPECT_EQ(r.status, RunStatus::reached_end_step) << "y0 = " << y0 << ": " << r.message;
  }
}
