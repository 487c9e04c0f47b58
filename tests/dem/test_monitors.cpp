// Monitors and energies (dem/src/monitors.cpp) on configurations with known values.
#include "demla/dem/monitors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "demla/dem/protocols.hpp"
#include "demla/dem/step.hpp"
#include "demla_test/dem_fixtures.hpp"
#include "demla_test/tolerance.hpp"

using namespace demla::dem;
using demla::test::disc_mass;
using demla::test::discs_scene;

TEST(Monitors, EnergiesOfAPressedPair) {
  const double r = 0.01, k = 1.0e6, ov = 1e-4;
  Scene s = discs_scene({0.0, 2 * r - ov}, {0.5, 0.5}, {r, r}, k);
  s.material.k_shear_N_per_m = 4.0e5;
  s.gravity_m_per_s2 = Vec2{0.0, -10.0};
  s.particles.vx_m_per_s = {1.0, 0.0};
  s.particles.vy_m_per_s = {0.0, -2.0};
  s.free_rotation = true;
  State st = make_state(s);
  st.particles.omega_rad_per_s[0] = 3.0;
  st.contacts.fs_N[0] = 8.0;
  const double m = disc_mass(1000.0, r);
  const Energies e = compute_energies(s, st);
  EXPECT_REL_NEAR(e.kinetic_J, 0.5 * m * 1.0 + 0.5 * m * 4.0, 1e-12);
  EXPECT_REL_NEAR(e.rotational_J, 0.5 * (0.5 * m * r * r) * 9.0, 1e-12);
  EXPECT_REL_NEAR(e.normal_spring_J, 0.5 * k * ov * ov, 1e-6);
  EXPECT_REL_NEAR(e.shear_spring_J, 0.5 * 64.0 / 4.0e5, 1e-12);
  EXPECT_REL_NEAR(e.gravity_potential_J, 2.0 * m * 10.0 * 0.5, 1e-12);
  EXPECT_REL_NEAR(e.total_J, e.kinetic_J + e.rotational_J + e.normal_spring_J + e.shear_spring_J + e.gravity_potential_J,
                  1e-15);
  const Monitors mon = compute_monitors(s, st);
  EXPECT_EQ(mon.contacts_active, 1u);
  EXPECT_REL_NEAR(mon.kinetic_energy_J, e.kinetic_J + e.rotational_J, 1e-15);
  EXPECT_EQ(kinetic_energy_J(st), mon.kinetic_energy_J);  // the stop's one-pass value, the same bits
  EXPECT_REL_NEAR(mon.max_overlap_over_diameter, ov / (2 * r), 1e-6);
}

TEST(Monitors, UnbalancedForceRatio) {
  // One disc, nothing to touch: no contacts, unbalanced: +inf.
  Scene s = discs_scene({0.0}, {1.0}, {0.01});
  s.gravity_m_per_s2 = Vec2{0.0, -9.81};
  State st = make_state(s);
  EXPECT_TRUE(std::isinf(compute_monitors(s, st).unbalanced_force_ratio));
  // Two free discs pushing each other apart (no gravity): each resultant equals the contact
  // force, so the ratio is exactly 1.
  Scene p = discs_scene({0.0, 0.0199}, {0.0, 0.0}, {0.01, 0.01});
  State sp = make_state(p);
  EXPECT_REL_NEAR(compute_monitors(p, sp).unbalanced_force_ratio, 1.0, 1e-12);
}

TEST(Monitors, UnbalancedForceRatioAloneIsTheMonitorsBits) {
  // A small bonded heap on a floor under gravity, some bonds pulled, some pairs apart: the
  // one-pass ratio (what equilibrium stages evaluate) against every monitor's, bit for bit.
  std::vector<double> x, y, r;
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 6; ++col) {
      x.push_back(0.0197 * col + 0.0098 * (row % 2));
      y.push_back(0.0102 + 0.0168 * row);
      r.push_back(0.0100 + 0.0004 * ((row * 7 + col * 3) % 5));
    }
  }
  Scene s = discs_scene(x, y, r, 1.0e6);
  s.material.tan_phi_mu = 0.3;
  s.gravity_m_per_s2 = Vec2{0.0, -9.81};
  s.walls = {demla::test::floor_wall()};
  s.bonds = Bonds{BondModel::DF, 2.0e3, true};  // strong enough that most bonds hold
  State st = make_state(s);
  for (int k = 0; k < 300; ++k) {
    step(s, st);
    if (k % 100 == 0) {
      EXPECT_EQ(unbalanced_force_ratio(s, st), compute_monitors(s, st).unbalanced_force_ratio);
    }
  }
  const Monitors m = compute_monitors(s, st);
  EXPECT_GT(m.bonds_intact, 10u);
  EXPECT_GT(m.unbalanced_force_ratio, 0.0);
  EXPECT_EQ(unbalanced_force_ratio(s, st), m.unbalanced_force_ratio);
}

TEST(Monitors, BondCountsAndMonitorValue) {
  Scene s = discs_scene({0.0, 0.0199, 0.0398}, {0.0, 0.0, 0.0}, {0.01, 0.01, 0.01});
  s.bonds = Bonds{BondModel::DF, 1.0, true};
  State st = make_state(s);
  Monitors m = compute_monitors(s, st);
  EXPECT_EQ(m.bonds_intact, 2u);
  EXPECT_EQ(monitor_value(m, MonitorId::bonds_intact, 0), 2.0);
  st.counters.bonds_broken_tension = 3;
  m = compute_monitors(s, st);
  EXPECT_EQ(monitor_value(m, MonitorId::bonds_broken_tension, 0), 3.0);
  EXPECT_THROW(monitor_value(m, MonitorId::wall_stress_Pa, 0), std::invalid_argument);
}

// The bonded discs' kinetic energy: three discs in a row, the first two bonded, the third
// touching the second without a bond; each moving. Only the first two count (translation and
// rotation), by hand; without bonds at all it is 0; a stop condition can watch it.
TEST(Monitors, KineticEnergyOfTheBondedDiscsOnly) {
  const double r = 0.01;
  Scene s = discs_scene({0.0, 0.0199, 0.0398}, {0.0, 0.0, 0.0}, {r, r, r});
  s.bonds = Bonds{BondModel::DF, 1.0, true};
  s.free_rotation = true;
  State st = make_state(s);
  ASSERT_EQ(st.contacts.size(), 2u);
  // The second contact (discs 1-2) is a slip contact: not bonded.
  for (std::uint32_t c = 0; c < st.contacts.size(); ++c) {
    if (st.contacts.i[c] + st.contacts.j[c] == 3u) st.contacts.bond[c] = static_cast<std::uint8_t>(BondState::broken_tension);
  }
  st.particles.vx_m_per_s = {1.0, 0.0, 5.0};
  st.particles.vy_m_per_s = {0.0, -2.0, 0.0};
  st.particles.omega_rad_per_s = {0.0, 4.0, 9.0};
  const double m = disc_mass(1000.0, r);
  const double bonded = 0.5 * m * 1.0 + 0.5 * m * 4.0 + 0.5 * (0.5 * m * r * r) * 16.0;
  const Monitors mon = compute_monitors(s, st);
  EXPECT_REL_NEAR(mon.kinetic_energy_bonded_J, bonded, 1e-14);
  EXPECT_REL_NEAR(mon.kinetic_energy_J - mon.kinetic_energy_bonded_J, 0.5 * m * 25.0 + 0.5 * (0.5 * m * r * r) * 81.0, 1e-12);
  EXPECT_EQ(monitor_value(mon, MonitorId::kinetic_energy_bonded_J, 0), mon.kinetic_energy_bonded_J);
  Scene unbonded = discs_scene({0.0, 0.0199}, {0.0, 0.0}, {r, r});
  unbonded.particles.vx_m_per_s = {1.0, 1.0};
  const State su = make_state(unbonded);
  EXPECT_EQ(compute_monitors(unbonded, su).kinetic_energy_bonded_J, 0.0);
  // A stop on it: the free disc's energy alone does not trip a threshold above the bonded one.
  StopCondition stop;
  stop.end_step = st.step + 200;
  stop.check_every_steps = 10;
  stop.monitor = MonitorStop{MonitorId::kinetic_energy_bonded_J, 0, Crossing::rises_above, 2.0 * bonded, 0};
  EXPECT_EQ(run(s, st, stop).status, RunStatus::reached_end_step);
}

// --- the set-up banner (describe_setup) ------------------------------------------------

namespace {

bool has(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

std::string fmt3(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

}  // namespace

TEST(Setup, BannerSaysWhatTheRunDoes) {
  // A bonded pair pressed together on a floor, with gravity, damping, rotation, a servo wall.
  const double r = 0.01;
  Scene s = discs_scene({0.0, 2 * r - 1e-4, 0.5}, {r - 1e-5, r - 1e-5, r - 1e-5}, {r, r, r}, 1.0e6);
  s.bonds = Bonds{BondModel::DF, 1.0e3, true};
  s.gravity_m_per_s2 = Vec2{0.0, -9.81};
  s.damping = LocalDamping{0.05};
  s.free_rotation = true;
  s.walls = {demla::test::floor_wall()};
  Wall top;
  top.p0_m = {1.0, 0.1};
  top.p1_m = {-1.0, 0.1};
  top.motion = WallMotion::servo;
  s.walls.push_back(top);
  s.particles.fixed = {0, 0, 1};
  const State st = make_state(s);
  const SetupSummary d = describe_setup(s, st);
  EXPECT_EQ(d.line.find('\n'), std::string::npos) << d.line;
  EXPECT_TRUE(has(d.line, "3 discs (1 fixed)")) << d.line;
  EXPECT_TRUE(has(d.line, "1 contacts, 3 on walls")) << d.line;
  EXPECT_TRUE(has(d.line, "1 bonds formed (bonds.bond_initial_contacts)")) << d.line;
  EXPECT_TRUE(has(d.line, "dt " + fmt3(st.dt_s) + " s = 0.2 x critical " + fmt3(st.dt_critical_s) + " s (time_step.safety)"))
      << d.line;
  EXPECT_TRUE(has(d.line, "gravity [0, -9.81] m/s2")) << d.line;
  EXPECT_TRUE(has(d.line, "DF bonds c_mu 1e+03 N/m")) << d.line;
  EXPECT_TRUE(has(d.line, "damping 0.05")) << d.line;
  EXPECT_TRUE(has(d.line, "free rotation")) << d.line;
  EXPECT_TRUE(has(d.line, "2 walls (1 servo)")) << d.line;
  EXPECT_TRUE(d.warnings.empty());

  // The bare minimum: a user dt, nothing switched on.
  Scene bare = discs_scene({0.0}, {0.0}, {r}, 1.0e6, 1.0e-5);
  const SetupSummary b = describe_setup(bare, make_state(bare));
  EXPECT_TRUE(has(b.line, "1 discs")) << b.line;
  EXPECT_TRUE(has(b.line, "dt 1e-05 s (time_step.dt_s; critical ")) << b.line;
  EXPECT_TRUE(has(b.line, "on: nothing")) << b.line;
  EXPECT_FALSE(has(b.line, "bonds")) << b.line;
}

TEST(Setup, BondingDiscsThatDoNotTouchWarns) {
  // Generated without overlap, the discs do not touch: bond_initial_contacts forms 0 bonds,
  // which used to pass in silence.
  Scene s;
  s.bonds = Bonds{BondModel::DF, 1.0e3, true};
  Generation g;
  g.box = Box{0.0, 0.0, 0.05, 0.05};
  g.r_min_m = 1.5e-3;
  g.r_max_m = 3e-3;
  g.count = 40;
  s.particles.generate = g;
  const State st = make_state(s);
  const SetupSummary d = describe_setup(s, st);
  EXPECT_TRUE(has(d.line, "0 bonds formed")) << d.line;
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_TRUE(has(d.warnings[0], "bonds.bond_initial_contacts")) << d.warnings[0];
  EXPECT_TRUE(has(d.warnings[0], "0 bonds")) << d.warnings[0];
  EXPECT_TRUE(has(d.warnings[0], "random_no_overlap")) << d.warnings[0];
  // Touching discs bond and do not warn.
  Scene pair = discs_scene({0.0, 0.0199}, {0.0, 0.0}, {0.01, 0.01}, 1.0e6);
  pair.bonds = Bonds{BondModel::DF, 1.0e3, true};
  EXPECT_TRUE(describe_setup(pair, make_state(pair)).warnings.empty());
}
