// The time step (dem/src/step.cpp) against analytic results: free fall, elastic collision,
// local damping, second-order convergence, energy conservation of a stiff assembly, bonded
// and unbonded contact laws in the engine, rotation, the stable time step, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <random>
#include <thread>
#include <vector>

#include "demla/dem/monitors.hpp"
#include "demla/dem/neighbour.hpp"
#include "demla/dem/protocols.hpp"
#include "demla/dem/generate.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/dem/step.hpp"
#include "demla/dem/threads.hpp"
#include "demla_test/dem_fixtures.hpp"
#include "parallel.hpp"
#include "simd.hpp"
#include "demla_test/tolerance.hpp"

using namespace demla::dem;
using demla::test::disc_mass;
using demla::test::discs_scene;

namespace {

std::uint32_t index_of(const State& s, std::uint32_t id) {
  for (std::uint32_t p = 0; p < s.particles.size(); ++p) {
    if (s.particles.id[p] == id) return p;
  }
  ADD_FAILURE() << "no disc with id " << id;
  return 0;
}

// The contact between discs of ids a and b (index into the ContactStore), or -1.
long contact_of(const State& s, std::uint32_t a, std::uint32_t b) {
  const std::uint32_t pa = index_of(s, a), pb = index_of(s, b);
  const std::uint32_t i = std::min(pa, pb), j = std::max(pa, pb);
  for (std::uint32_t c = 0; c < s.contacts.size(); ++c) {
    if (s.contacts.i[c] == i && s.contacts.j[c] == j) return c;
  }
  return -1;
}

}  // namespace

TEST(Step, FreeFallIsExactUnderConstantGravity) {
  Scene s = discs_scene({0.0}, {1.0}, {0.01}, 1.0e3, 1.0e-3);
  s.gravity_m_per_s2 = Vec2{0.0, -9.81};
  State st = make_state(s);
  for (int k = 0; k < 1000; ++k) step(s, st);
  const double t = st.time_s;
  EXPECT_REL_NEAR(t, 1.0, 1e-12);
  // Velocity Verlet integrates a constant force exactly: y = y0 - g t^2 / 2, v = -g t.
  EXPECT_REL_NEAR(st.particles.y_m[0], 1.0 - 0.5 * 9.81 * t * t, 1e-12);
  EXPECT_REL_NEAR(st.particles.vy_m_per_s[0], -9.81 * t, 1e-12);
  EXPECT_EQ(st.particles.x_m[0], 0.0);
}

TEST(Step, HeadOnElasticCollisionKeepsMomentumAndEnergy) {
  // Disc 1 (r = 1 cm) at 1 m/s meets disc 2 (r = 1.5 cm) at -0.5 m/s, frictionless.
  const double r1 = 0.01, r2 = 0.015, v1 = 1.0, v2 = -0.5;
  Scene s = discs_scene({0.0, 0.05}, {0.0, 0.0}, {r1, r2}, 1.0e6);
  s.particles.vx_m_per_s = {v1, v2};
  s.particles.vy_m_per_s = {0.0, 0.0};
  s.time_step.safety = 0.05;
  State st = make_state(s);
  const double m1 = disc_mass(1000.0, r1), m2 = disc_mass(1000.0, r2);
  const double p0 = m1 * v1 + m2 * v2;
  const double e0 = 0.5 * m1 * v1 * v1 + 0.5 * m2 * v2 * v2;
  bool touched = false;
  for (int k = 0; k < 200000; ++k) {
    step(s, st);
    const double gap = std::abs(st.particles.x_m[1] - st.particles.x_m[0]) - (r1 + r2);
    if (gap < 0.0) touched = true;
    if (touched && gap > 1e-3) break;
  }
  ASSERT_TRUE(touched);
  const std::uint32_t a = index_of(st, 0), b = index_of(st, 1);
  const double u1 = st.particles.vx_m_per_s[a], u2 = st.particles.vx_m_per_s[b];
  EXPECT_NEAR(m1 * u1 + m2 * u2, p0, 1e-14 * (m1 + m2));  // momentum: exact
  EXPECT_REL_NEAR(0.5 * m1 * u1 * u1 + 0.5 * m2 * u2 * u2, e0, 1e-3);
  // Analytic elastic collision.
  EXPECT_NEAR(u1, ((m1 - m2) * v1 + 2.0 * m2 * v2) / (m1 + m2), 1e-3 * std::abs(v1));
  EXPECT_NEAR(u2, ((m2 - m1) * v2 + 2.0 * m1 * v1) / (m1 + m2), 1e-3 * std::abs(v1));
  EXPECT_EQ(st.particles.vy_m_per_s[a], 0.0);
}

// A disc resting on a floor wall under gravity oscillates about its equilibrium; with PFC
// local damping alpha the restoring stiffness is k (1 + alpha) moving away from equilibrium
// and k (1 - alpha) moving back, so the kinetic energy at successive passages through
// equilibrium falls by (1 - alpha) / (1 + alpha) per half cycle.
TEST(Step, LocalDampingDecayMatchesAnalyticRatio) {
  const double r = 0.01, k = 1.0e4, g = 9.81, alpha = 0.1;
  const double m = disc_mass(1000.0, r);
  const double d0 = m * g / k;  // equilibrium overlap
  Scene s = discs_scene({0.0}, {r - d0}, {r}, k);
  s.walls = {demla::test::floor_wall()};
  s.gravity_m_per_s2 = Vec2{0.0, -g};
  s.damping = LocalDamping{alpha};
  s.particles.vx_m_per_s = {0.0};
  s.particles.vy_m_per_s = {0.5 * d0 * std::sqrt(k / m)};  // amplitude 0.5 d0: stays in contact
  s.time_step.safety = 0.002;
  State st = make_state(s);
  std::vector<double> peaks;
  double prev2 = -1.0, prev1 = -1.0;
  for (int kk = 0; kk < 200000 && peaks.size() < 7; ++kk) {
    step(s, st);
    const double ke = 0.5 * m * st.particles.vy_m_per_s[0] * st.particles.vy_m_per_s[0];
    if (prev2 >= 0.0 && prev1 > prev2 && prev1 >= ke) peaks.push_back(prev1);
    prev2 = prev1;
    prev1 = ke;
  }
  ASSERT_GE(peaks.size(), 6u);
  const double expected = (1.0 - alpha) / (1.0 + alpha);
  for (std::size_t i = 1; i < peaks.size(); ++i) EXPECT_REL_NEAR(peaks[i] / peaks[i - 1], expected, 2e-3);
}

// Second-order convergence of the integrator on a smooth nonlinear problem: a bonded pair
// (bond never fails) spinning and vibrating, rotation locked so the shear spring works too.
TEST(Step, IntegratorConvergesAtSecondOrder) {
  auto run_with = [](int steps) {
    Scene s = discs_scene({0.0, 0.0199}, {0.0, 0.0}, {0.01, 0.01}, 1.0e5);
    s.material.k_shear_N_per_m = 5.0e4;
    s.bonds = Bonds{BondModel::DF, 1.0e9, true};  // tan_phi_mu = 0: infinite tensile strength
    s.particles.vx_m_per_s = {0.0, 0.05};
    s.particles.vy_m_per_s = {-0.2, 0.2};
    const double t_end = 0.05;
    s.time_step.dt_s = t_end / steps;
    State st = make_state(s);
    for (int k = 0; k < steps; ++k) step(s, st);
    const std::uint32_t b = index_of(st, 1);
    return std::array<double, 2>{st.particles.x_m[b], st.particles.y_m[b]};
  };
  const auto ref = run_with(32 * 400);
  std::vector<double> err;
  for (int n : {400, 800, 1600}) {
    const auto p = run_with(n);
    err.push_back(std::hypot(p[0] - ref[0], p[1] - ref[1]));
  }
  const double order1 = std::log2(err[0] / err[1]);
  const double order2 = std::log2(err[1] / err[2]);
  EXPECT_NEAR(order1, 2.0, 0.15) << "errors " << err[0] << " " << err[1] << " " << err[2];
  EXPECT_NEAR(order2, 2.0, 0.15) << "errors " << err[0] << " " << err[1] << " " << err[2];
  EXPECT_GT(err[0], 1e-9);  // the problem is not trivially exact
}

// An undamped, frictionless, dense elastic assembly with the paper's stiffest contacts
// (k = 5e6 kN/m) in a box of walls: at the computed time step (default safety) the total
// energy stays within 1e-3 of its start value over 1e5 steps.
TEST(Step, StiffElasticAssemblyKeepsEnergyOver1e5Steps) {
  std::vector<double> x, y, r;
  demla::test::square_lattice(6, 6, 0.01, 0.001, x, y, r);
  Scene s = discs_scene(x, y, r, 5.0e9);
  const double w = x.back() + 0.01 * 0.999, h = y.back() + 0.01 * 0.999;
  s.walls = demla::test::box_walls(w, h);
  std::mt19937_64 rng(7);
  s.particles.vx_m_per_s.resize(x.size());
  s.particles.vy_m_per_s.resize(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    s.particles.vx_m_per_s[k] = 0.1 * (static_cast<double>(rng() >> 11) * 0x1.0p-53 - 0.5);
    s.particles.vy_m_per_s[k] = 0.1 * (static_cast<double>(rng() >> 11) * 0x1.0p-53 - 0.5);
  }
  State st = make_state(s);
  EXPECT_REL_NEAR(st.dt_s, s.time_step.safety * st.dt_critical_s, 1e-15);
  const double e0 = compute_energies(s, st).total_J;
  ASSERT_GT(e0, 0.0);
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const RunResult rr = run(s, st, after_steps(st, 100));
    ASSERT_FALSE(is_trouble(rr.status)) << rr.message;
    worst = std::max(worst, std::abs(compute_energies(s, st).total_J - e0) / e0);
  }
  EXPECT_EQ(st.step, 100000u);
  EXPECT_LT(worst, 1e-3);
  // Still an assembly (contacts kept), not a gas of separated discs.
  EXPECT_GT(compute_monitors(s, st).contacts_active, 40u);
}

// A kinematic pair held at fixed overlap; disc 1 spins at a constant rate (rotation on), so
// the shear spring loads at ks omega l per unit time with Fn fixed, l = r - overlap / 2 the
// branch vector from the centre to the contact point.
namespace {

struct ShearRig {
  Scene scene;
  State state;
  double fn, rate, arm;  // N, N per step, m
};

ShearRig shear_rig(std::optional<BondModel> model, double cohesion) {
  const double r = 0.01, k = 1.0e6, overlap = 1e-4, omega = 2.0;
  Scene s = discs_scene({0.0, 2 * r - overlap}, {0.0, 0.0}, {r, r}, k, 1e-5);
  s.material.tan_phi_mu = 0.3;
  s.particles.fixed = {1, 1};
  s.free_rotation = true;
  if (model) s.bonds = Bonds{*model, cohesion, true};
  const double arm = r - 0.5 * overlap;
  ShearRig rig{s, make_state(s), k * overlap, k * omega * arm * 1e-5, arm};
  rig.state.particles.omega_rad_per_s[index_of(rig.state, 1)] = omega;
  return rig;
}

}  // namespace

TEST(Step, UnbondedPairSlidesAtFnTanPhi) {
  ShearRig rig = shear_rig(std::nullopt, 0.0);
  const long c = contact_of(rig.state, 0, 1);
  ASSERT_GE(c, 0);
  const double limit = rig.fn * 0.3;  // 30 N
  for (int k = 1; k <= 200; ++k) {
    step(rig.scene, rig.state);
    const double fs = rig.state.contacts.fs_N[c];
    const double elastic = k * rig.rate;  // |fs| grows by ks omega l dt each step
    if (elastic < limit * (1 - 1e-9)) {
      EXPECT_REL_NEAR(std::abs(fs), elastic, 1e-9) << "step " << k;
    } else {
      EXPECT_REL_NEAR(std::abs(fs), limit, 1e-12) << "step " << k;
    }
  }
  EXPECT_REL_NEAR(rig.state.contacts.fn_N[c], rig.fn, 1e-9);
  // The torque on the spinning disc (-l fs) opposes its spin.
  const std::uint32_t p = index_of(rig.state, 1);
  EXPECT_LT(rig.state.particles.torque_N_m[p] * rig.state.particles.omega_rad_per_s[p], 0.0);
  EXPECT_REL_NEAR(std::abs(rig.state.particles.torque_N_m[p]), rig.arm * limit, 1e-9);
}

TEST(Step, BondedPairDFYieldsAtFnTanPhiPlusCAndKeepsBond) {
  const double c_mu = 20.0;
  ShearRig rig = shear_rig(BondModel::DF, c_mu);
  const long c = contact_of(rig.state, 0, 1);
  ASSERT_GE(c, 0);
  ASSERT_EQ(rig.state.contacts.bond[c], static_cast<std::uint8_t>(BondState::intact));
  const double limit = rig.fn * 0.3 + c_mu;  // 50 N
  int yielded_at = -1;
  for (int k = 1; k <= 400; ++k) {
    step(rig.scene, rig.state);
    const double fs = std::abs(rig.state.contacts.fs_N[c]);
    if (k * rig.rate < limit * (1 - 1e-9)) {
      EXPECT_REL_NEAR(fs, k * rig.rate, 1e-9) << "step " << k;
    } else {
      if (yielded_at < 0) yielded_at = k;
      EXPECT_REL_NEAR(fs, limit, 1e-12) << "step " << k;
    }
  }
  EXPECT_EQ(yielded_at, static_cast<int>(std::ceil(limit / rig.rate - 1e-9)));
  EXPECT_EQ(rig.state.contacts.bond[c], static_cast<std::uint8_t>(BondState::intact));
  EXPECT_EQ(rig.state.counters.bonds_broken_shear, 0u);
}

TEST(Step, BondedPairFFBreaksInShearToFriction) {
  const double c_mu = 20.0;
  ShearRig rig = shear_rig(BondModel::FF, c_mu);
  const long c = contact_of(rig.state, 0, 1);
  const double limit = rig.fn * 0.3 + c_mu;
  double peak = 0.0;
  for (int k = 1; k <= 400; ++k) {
    step(rig.scene, rig.state);
    peak = std::max(peak, std::abs(rig.state.contacts.fs_N[c]));
  }
  EXPECT_LE(peak, limit);
  EXPECT_GT(peak, limit - 1.01 * rig.rate);  // reached the limit before breaking
  EXPECT_EQ(rig.state.contacts.bond[c], static_cast<std::uint8_t>(BondState::broken_shear));
  EXPECT_EQ(rig.state.counters.bonds_broken_shear, 1u);
  EXPECT_EQ(rig.state.counters.bonds_broken_tension, 0u);
  EXPECT_REL_NEAR(std::abs(rig.state.contacts.fs_N[c]), rig.fn * 0.3, 1e-12);  // now sliding
  for (std::uint16_t nb : rig.state.particles.bonds_broken) EXPECT_EQ(nb, 1u);
}

// A 3 x 4 block of bonded discs: left column held, right column pulled at a slow constant
// velocity. Each row is a chain in series, so the pull force is 3 t_mu when the bonds fail.
namespace {

struct PullResult {
  double peak_pull_N = 0.0;
  double last_fn_before_break = 0.0;  // most tensile bond force in the step before the first break
  std::uint64_t broken = 0;
  bool any_intact_at_end = false;
};

PullResult pull_block(BondModel model) {
  const int rows = 3, cols = 4;
  const double r = 0.01, c_mu = 50.0, mu = 0.5;  // t_mu = 100 N
  std::vector<double> x, y, rad;
  demla::test::square_lattice(rows, cols, r, 1e-9, x, y, rad);
  Scene s = discs_scene(x, y, rad, 1.0e6);
  s.material.tan_phi_mu = mu;
  s.bonds = Bonds{model, c_mu, true};
  s.particles.fixed.assign(x.size(), 0);
  s.particles.vx_m_per_s.assign(x.size(), 0.0);
  s.particles.vy_m_per_s.assign(x.size(), 0.0);
  for (int i = 0; i < rows; ++i) {
    s.particles.fixed[i * cols] = 1;
    s.particles.fixed[i * cols + cols - 1] = 1;
    s.particles.vx_m_per_s[i * cols + cols - 1] = 0.002;
  }
  s.time_step.safety = 0.1;
  State st = make_state(s);
  PullResult out;
  double most_tensile_prev = 0.0;
  for (int k = 0; k < 20000; ++k) {
    step(s, st);
    // Pull force: minus the x force the contacts exert on the pulled column.
    double pull = 0.0, most_tensile = 0.0;
    for (std::uint32_t c = 0; c < st.contacts.size(); ++c) {
      const std::uint32_t i = st.contacts.i[c], j = st.contacts.j[c];
      const bool i_pulled = st.particles.id[i] % cols == static_cast<std::uint32_t>(cols - 1);
      const bool j_pulled = st.particles.id[j] % cols == static_cast<std::uint32_t>(cols - 1);
      if (i_pulled != j_pulled) pull += i_pulled ? st.contacts.fx_N[c] : -st.contacts.fx_N[c];
      if (st.contacts.bond[c] == static_cast<std::uint8_t>(BondState::intact)) {
        most_tensile = std::min(most_tensile, st.contacts.fn_N[c]);
      }
    }
    out.peak_pull_N = std::max(out.peak_pull_N, pull);
    if (out.broken == 0 && st.counters.bonds_broken_tension > 0) out.last_fn_before_break = most_tensile_prev;
    out.broken = st.counters.bonds_broken_tension;
    most_tensile_prev = most_tensile;
  }
  for (std::uint8_t b : st.contacts.bond) out.any_intact_at_end |= b == static_cast<std::uint8_t>(BondState::intact);
  return out;
}

}  // namespace

TEST(Step, BondedBlockDFBreaksInTensionAtTmu) {
  const PullResult res = pull_block(BondModel::DF);
  const double t_mu = 100.0;
  EXPECT_GT(res.broken, 0u);
  // The breaking bond carried t_mu (to the force increment of one step) just before.
  EXPECT_LE(-res.last_fn_before_break, t_mu);
  EXPECT_GT(-res.last_fn_before_break, 0.999 * t_mu);
  // Quasi-static: the block fails at 3 rows x t_mu (small elastic-wave overshoot allowed).
  EXPECT_REL_NEAR(res.peak_pull_N, 3.0 * t_mu, 0.01);
}

TEST(Step, BondedBlockDDClampsAtTmuWithoutBreaking) {
  const PullResult res = pull_block(BondModel::DD);
  EXPECT_EQ(res.broken, 0u);
  EXPECT_TRUE(res.any_intact_at_end);
  EXPECT_REL_NEAR(res.peak_pull_N, 300.0, 0.01);  // plateau at 3 t_mu
}

TEST(Step, FrictionalSpinDownKeepsAngularMomentum) {
  // Two free discs touching; disc 1 spins. Friction spins disc 0 up and disc 1 down; the
  // total angular momentum about the origin is kept to rounding: both torque arms end at the
  // one contact point (branch vectors r - overlap / 2). With the full radii
  // as arms (LAMMPS gran/hooke/history) it drifted by about overlap / radius (~1e-4 here).
  const double r = 0.01;
  Scene s = discs_scene({0.0, 2 * r - 1e-5}, {0.0, 0.0}, {r, r}, 1.0e6);
  s.material.tan_phi_mu = 0.5;
  s.free_rotation = true;
  s.time_step.safety = 0.05;
  State st = make_state(s);
  st.particles.omega_rad_per_s[index_of(st, 1)] = 10.0;
  auto ang = [&](const State& z) {
    double L = 0.0;
    for (std::uint32_t p = 0; p < z.particles.size(); ++p) {
      const double m = 1.0 / z.particles.inv_mass_per_kg[p];
      L += m * (z.particles.x_m[p] * z.particles.vy_m_per_s[p] - z.particles.y_m[p] * z.particles.vx_m_per_s[p]) +
           0.5 * m * z.particles.radius_m[p] * z.particles.radius_m[p] * z.particles.omega_rad_per_s[p];
    }
    return L;
  };
  const double L0 = ang(st);
  const double e0 = compute_energies(s, st).total_J;
  for (int k = 0; k < 2000; ++k) step(s, st);
  EXPECT_GT(std::abs(st.particles.omega_rad_per_s[index_of(st, 0)]), 0.5);  // friction acted
  EXPECT_NEAR(ang(st), L0, 1e-12 * std::abs(L0));
  EXPECT_LE(compute_energies(s, st).total_J, e0 * (1 + 1e-6));  // friction does not create energy
}

TEST(Step, UserTimeStepAboveCriticalIsRefused) {
  Scene s = discs_scene({0.0, 0.0199}, {0.0, 0.0}, {0.01, 0.01}, 1.0e6);
  const State st = make_state(s);
  // Critical for the pair: sqrt(m / kn) (each disc has one contact along x).
  EXPECT_REL_NEAR(st.dt_critical_s, std::sqrt(disc_mass(1000.0, 0.01) / 1.0e6), 1e-12);
  s.time_step.dt_s = 1.01 * st.dt_critical_s;
  try {
    make_state(s);
    FAIL() << "a dt above the critical one was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("time_step.dt_s"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("critical time step"), std::string::npos) << e.what();
  }
  s.time_step.dt_s = 0.99 * st.dt_critical_s;
  EXPECT_NO_THROW(make_state(s));
}

namespace {

// A generated dense packing (placed at 0.8 r and grown back in one jump: large overlaps that
// relax), gravity-loaded, bonded, damped, rotating, in a box: every component on. The discs
// are given as arrays: the expansion method of make_state now grows them in stages to
// equilibrium (generate.hpp), which would leave nothing moving.
Scene busy_scene(std::size_t count, int threads) {
  Scene s;
  s.material.k_normal_N_per_m = 1.0e6;
  s.material.k_shear_N_per_m = 1.0e6;
  s.material.tan_phi_mu = 0.4;
  const double side = std::sqrt(static_cast<double>(count) * 3.06e-5 / 0.75);
  Generation g;
  g.box = {0.0, 0.0, side, side};
  g.r_min_m = 1.5e-3;
  g.r_max_m = 4.5e-3;
  g.porosity = 0.25;
  g.method = GenerationMethod::expansion;
  g.expansion_factor = 0.8;
  g.seed = 42;
  const Discs placed = place_discs(g);
  s.particles.x_m = placed.x_m;
  s.particles.y_m = placed.y_m;
  for (double r : placed.radius_m) s.particles.radius_m.push_back(r / g.expansion_factor);
  s.guards.max_overlap_over_diameter = 1.0;  // the one-jump overlaps reach about 0.5
  s.walls = demla::test::box_walls(side, side, 0.01);
  s.gravity_m_per_s2 = Vec2{0.0, -9.81};
  s.bonds = Bonds{BondModel::DF, 5.0, false};
  s.damping = LocalDamping{0.05};
  s.free_rotation = true;
  s.threads = threads;
  s.time_step.safety = 0.3;
  return s;
}

}  // namespace

TEST(Step, SameSceneAndSeedIsBitIdenticalRunToRun) {
  const Scene s = busy_scene(400, 1);
  auto go = [&]() {
    State st = make_state(s);
    for (int k = 0; k < 1500; ++k) {
      step(s, st);
      if (k == 800) bond_contacts(s, st, 5.0);
    }
    return st;
  };
  const State a = go(), b = go();
  EXPECT_GT(a.neighbour.rebuilds, 2u);
  EXPECT_TRUE(demla::test::states_bit_identical(a, b));
}

TEST(Step, OneAndTwoThreadsGiveBitIdenticalResults) {
  // Large enough that every pass really splits over two threads (>= 2 x 2048 items); few
  // steps, with a forced rebuild and re-sort, so it stays fast on a loaded machine.
  const demla::test::KeepEveryThread keep;
  const Scene s1 = busy_scene(4400, 1), s2 = busy_scene(4400, 2);
  State a = make_state(s1), b = make_state(s2);
  for (int k = 0; k < 80; ++k) {
    step(s1, a);
    step(s2, b);
    if (k == 40) {
      bond_contacts(s1, a, 5.0);
      bond_contacts(s2, b, 5.0);
      rebuild_neighbours(s1, a, Resort::now);
      rebuild_neighbours(s2, b, Resort::now);
    }
  }
  EXPECT_GT(a.neighbour.rebuilds, 1u);
  EXPECT_GT(a.contacts.size(), 4096u);
  EXPECT_TRUE(demla::test::states_bit_identical(a, b));
}

TEST(Step, AnyThreadCutGivesBitIdenticalResults) {
  // The load balance moves the cut between the threads' blocks (State::split) with their
  // measured speed (the step's passes and the neighbour rebuild); the results must not
  // depend on where it lies. Force very uneven cuts, changed every step, against the serial
  // run, with rebuilds among the steps.
  const demla::test::KeepEveryThread keep;
  const Scene s1 = busy_scene(4400, 1), s2 = busy_scene(4400, 2);
  State a = make_state(s1), b = make_state(s2);
  const double cuts[] = {0.07, 0.5, 0.93, 0.3, 0.71};
  for (int k = 0; k < 60; ++k) {
    b.split.cut = {0.0, cuts[k % 5], 1.0};
    step(s1, a);
    step(s2, b);
    if (k == 30) {
      bond_contacts(s1, a, 5.0);
      bond_contacts(s2, b, 5.0);
    }
  }
  EXPECT_GT(b.neighbour.rebuilds, 2u);
  EXPECT_TRUE(demla::test::states_bit_identical(a, b));
  // The balancer leaves a valid cut: 0 = cut[0] < cut[1] < cut[2] = 1.
  for (int k = 0; k < 20; ++k) step(s2, b);
  ASSERT_EQ(b.split.cut.size(), 3u);
  EXPECT_EQ(b.split.cut[0], 0.0);
  EXPECT_EQ(b.split.cut[2], 1.0);
  EXPECT_GT(b.split.cut[1], 0.0);
  EXPECT_LT(b.split.cut[1], 1.0);
}

TEST(Step, PassesGoingToOneThreadAndBackMidRunGiveBitIdenticalResults) {
  // A thread seen preempted sends the passes to one thread for the back-off (threads.hpp),
  // then they return to two: mid-run, with the two-thread cut of the load balance kept
  // meanwhile. Against the serial run, with rebuilds among the steps.
  const Scene s1 = busy_scene(4400, 1), s2 = busy_scene(4400, 2);
  ThreadWait w = thread_wait();
  const ThreadWait saved = w;
  w.back_off = true;
  w.back_off_ms = 60'000.0;  // until cleared below
  set_thread_wait(w);
  State a = make_state(s1), b = make_state(s2);
  bool one_thread_seen = false;
  for (int k = 0; k < 90; ++k) {
    if (k == 30) {
      // A pass whose second block is 20 ms late: as a thread preempted by another job.
      detail::parallel_blocks(2u, [](std::uint32_t blk) {
        if (blk == 1) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      });
    }
    if (k == 60) {  // two threads again (and kept: without back-off, whatever the load)
      ThreadWait keep = w;
      keep.back_off = false;
      set_thread_wait(keep);
    }
    if (k >= 30 && k < 60) one_thread_seen = one_thread_seen || detail::threads_for(s2.threads, 1'000'000) == 1;
    step(s1, a);
    step(s2, b);
    if (k == 45) {
      bond_contacts(s1, a, 5.0);
      bond_contacts(s2, b, 5.0);
    }
  }
  const bool two_threads_after = detail::threads_for(s2.threads, 1'000'000) == 2;
  set_thread_wait(saved);
  EXPECT_TRUE(one_thread_seen);
#if defined(DEMLA_HAVE_THREADS)
  EXPECT_TRUE(two_threads_after);
#endif
  EXPECT_GT(b.neighbour.rebuilds, 2u);
  EXPECT_TRUE(demla::test::states_bit_identical(a, b));
}

TEST(Step, ComponentsLeftOutAllocateNothing) {
  const Scene s = discs_scene({0.0, 0.0199}, {0.0, 0.0}, {0.01, 0.01});
  const State st = make_state(s);
  EXPECT_TRUE(st.particles.omega_rad_per_s.empty());
  EXPECT_TRUE(st.particles.torque_N_m.empty());
  EXPECT_TRUE(st.contacts.bond.empty());
  EXPECT_TRUE(st.contacts.c_mu_N_per_m.empty());
  EXPECT_TRUE(st.particles.bonds_broken.empty());
}

// The restart invariant: the primary arrays and scalars of the State are everything that
// determines the future. Copy only those into a fresh State (derived arrays dropped),
// rebuild_derived(), continue: bit-identical to the uninterrupted run.
TEST(Step, RestartFromPrimaryArraysIsBitIdentical) {
  const Scene s = busy_scene(400, 1);
  State a = make_state(s);
  for (int k = 0; k < 700; ++k) step(s, a);
  bond_contacts(s, a, 5.0);
  for (int k = 0; k < 100; ++k) step(s, a);
  State b = a;  // the "checkpoint"
  // Drop every derived array, as a checkpoint holding only primary data would.
  for (auto* v : {&b.contacts.fn_N, &b.contacts.fx_N, &b.contacts.fy_N}) std::vector<double>().swap(*v);
  std::vector<std::uint32_t>().swap(b.contacts.row_start);
  for (WallState& w : b.walls) {
    w.force_N = {};
    w.normal_force_N = w.stress_Pa = w.spring_energy_J = 0.0;
    w.n_contacts = 0;
  }
  rebuild_derived(s, b);
  for (int k = 0; k < 500; ++k) {
    step(s, a);
    step(s, b);
  }
  EXPECT_GT(a.neighbour.rebuilds, 3u);
  EXPECT_TRUE(demla::test::states_bit_identical(a, b));
}

// A bond broken by whichever function evaluates the law (a step,
// evaluate_forces, rebuild_derived, conform_state, scale_radii) is counted once: the
// counters rise by the number of bonds that left the intact state, every bond byte is a
// BondState again, and each disc's bonds_broken counts its broken bonds.
namespace {

// A 3 x 3 block of bonded discs (c = 50 N, mu = 0.5: t_mu = 100 N) pulled apart by 1e-5 m
// per gap: 10 N of tension in each of its 12 bonds, which holds until the cohesion drops.
struct PulledBlock {
  Scene scene;
  State state;
};

PulledBlock pulled_block() {
  std::vector<double> x, y, r;
  demla::test::square_lattice(3, 3, 0.01, 1e-6, x, y, r);
  Scene s = discs_scene(x, y, r, 1.0e6);
  s.material.tan_phi_mu = 0.5;
  s.bonds = Bonds{BondModel::DF, 50.0, true};
  State st = make_state(s);
  for (std::uint32_t p = 0; p < st.particles.size(); ++p) {
    const std::uint32_t id = st.particles.id[p];
    st.particles.x_m[p] += (id % 3) * 1.0e-5 + (id % 3) * 2e-8;  // from touching (2e-8) to 1e-5 apart
    st.particles.y_m[p] += (id / 3) * 1.0e-5 + (id / 3) * 2e-8;
  }
  return {s, std::move(st)};
}

std::uint32_t intact_bonds(const State& st) {
  std::uint32_t n = 0;
  for (std::uint8_t b : st.contacts.bond) n += b == static_cast<std::uint8_t>(BondState::intact);
  return n;
}

void expect_breaks_counted(const State& st, std::uint32_t intact_before, const char* who) {
  const std::uint32_t left = intact_before - intact_bonds(st);
  EXPECT_GT(left, 0u) << who << ": the test must break bonds";
  EXPECT_EQ(st.counters.bonds_broken_tension + st.counters.bonds_broken_shear, left) << who;
  std::uint64_t per_disc = 0;
  for (std::uint16_t b : st.particles.bonds_broken) per_disc += b;
  EXPECT_EQ(per_disc, 2u * left) << who;
  for (std::uint8_t b : st.contacts.bond) EXPECT_LE(b, static_cast<std::uint8_t>(BondState::broken_shear)) << who;
}

}  // namespace

TEST(Step, BondBreaksAreCountedWhicheverFunctionEvaluatesTheLaw) {
  {
    PulledBlock b = pulled_block();
    evaluate_forces(b.scene, b.state);
    ASSERT_EQ(intact_bonds(b.state), 12u);  // 10 N < t_mu: all hold
    set_cohesion(b.state, 2.0);             // t_mu = 4 N < 10 N
    evaluate_forces(b.scene, b.state);
    expect_breaks_counted(b.state, 12, "evaluate_forces");
    EXPECT_EQ(b.state.counters.bonds_broken_tension, 12u);
  }
  {
    PulledBlock b = pulled_block();
    set_cohesion(b.state, 2.0);
    rebuild_derived(b.scene, b.state);
    expect_breaks_counted(b.state, 12, "rebuild_derived");
  }
  {
    PulledBlock b = pulled_block();
    set_cohesion(b.state, 2.0);
    conform_state(b.scene, b.state);
    expect_breaks_counted(b.state, 12, "conform_state");
  }
  {
    PulledBlock b = pulled_block();
    scale_radii(b.scene, b.state, 0.999);  // 2e-5 m more per gap: 30 N
    set_cohesion(b.state, 10.0);           // t_mu = 20 N: breaks at the next evaluation
    scale_radii(b.scene, b.state, 1.0);
    expect_breaks_counted(b.state, 12, "scale_radii");
  }
  {
    PulledBlock b = pulled_block();
    set_cohesion(b.state, 2.0);
    step(b.scene, b.state);
    expect_breaks_counted(b.state, 12, "step");
  }
}

// The force pass's four-lane form (AVX2, where the CPU has it) against the two-lane and
// scalar forms: every lane performs the same IEEE operations, so the states must be the same
// bits, with and without rotation, before the bonds (the slip quads), with bonds in mixed
// states (intact beside broken) and with bonds breaking (in tension: the DF law yields in shear).
TEST(Step, FourLaneForcePassGivesTheBitsOfTheTwoLanePass) {
#if DEMLA_DEM_AVX2
  detail::simd::set_avx2(true);
  if (!detail::simd::avx2_on()) GTEST_SKIP() << "this CPU has no AVX2";
  for (const bool rotation : {true, false}) {
    Scene s = busy_scene(1200, 1);
    s.free_rotation = rotation;
    auto go = [&](bool avx2) {
      detail::simd::set_avx2(avx2);
      State st = make_state(s);
      for (int k = 0; k < 900; ++k) {
        step(s, st);
        if (k == 300) bond_contacts(s, st, 1.0e4);
        if (k == 500) set_cohesion(st, 50.0);  // below the loads of the most pulled bonds
      }
      detail::simd::set_avx2(true);
      return st;
    };
    const State four = go(true), two = go(false);
    EXPECT_GT(four.counters.bonds_broken_tension, 0u) << "rotation " << rotation;
    EXPECT_GT(intact_bonds(four), 0u) << "rotation " << rotation;
    EXPECT_TRUE(demla::test::states_bit_identical(four, two)) << "rotation " << rotation;
  }
#else
  GTEST_SKIP() << "built without the four-lane form";
#endif
}

// The contact's lever arms are the branch vectors from each centre to the
// contact point (PFC: x_c = x_i + (r_i - overlap / 2) n), not the full radii. Two equal discs
// in rigid rotation at Omega (orbiting their common centre, each spinning at Omega) have a
// relative velocity 0 at the contact point (analytic), so the shear spring must stay
// unloaded. With the full radii vt = -Omega overlap loaded it by ks Omega overlap dt per step.
namespace {

struct CoRotation {
  Scene scene;
  State state;
  double omega;     // rad/s
  double old_rate;  // |fs| per step with the full radii as arms: ks Omega |overlap| dt, N
};

// Centres d = 2 r - overlap apart on the x axis (overlap < 0: a gap), velocities v = Omega z x x
// about the midpoint, spins Omega. With bonds, the pair is bonded touching, then moved.
CoRotation co_rotation(double overlap, double omega, std::optional<Bonds> bonds) {
  const double r = 0.01, kn = 1.0e6, dt = 1e-6, d = 2.0 * r - overlap;
  Scene s = discs_scene({-r + 1e-9, r - 1e-9}, {0.0, 0.0}, {r, r}, kn, dt);
  s.material.tan_phi_mu = 0.5;
  s.free_rotation = true;
  s.bonds = bonds;
  State st = make_state(s);
  for (std::uint32_t p = 0; p < 2; ++p) {
    const double side = st.particles.id[p] == 0 ? -1.0 : 1.0;
    st.particles.x_m[p] = side * 0.5 * d;
    st.particles.vx_m_per_s[p] = 0.0;
    st.particles.vy_m_per_s[p] = side * omega * 0.5 * d;
    st.particles.omega_rad_per_s[p] = omega;
  }
  evaluate_forces(s, st);
  return {s, std::move(st), omega, kn * omega * std::abs(overlap) * dt};
}

}  // namespace

TEST(Step, RigidCoRotationOfOverlappingDiscsHasNoTangentialSlip) {
  // One step of two overlapping discs (1e-4 m) in rigid rotation at 100 rad/s: the shear
  // increment is 0 up to the turn of the contact frame within the step, O((Omega dt)^2).
  CoRotation cr = co_rotation(1e-4, 100.0, std::nullopt);
  const long c = contact_of(cr.state, 0, 1);
  ASSERT_GE(c, 0);
  step(cr.scene, cr.state);
  EXPECT_LT(std::abs(cr.state.contacts.fs_N[c]), 1e-4 * cr.old_rate)
      << cr.state.contacts.fs_N[c] << " N; the full radii give " << cr.old_rate << " N";
}

TEST(Step, RigidlyCoRotatingBondedPairKeepsItsShearUnloaded) {
  // A bonded pair 1e-4 m apart held in orbit by its bond's tension (kn gap = m Omega^2 d / 2):
  // over a quarter turn it stays rigid, the shear force near 0 and the spins at Omega. With
  // the full radii the spurious slip (Omega gap) loaded fs to ~4 N and changed the spins.
  const double r = 0.01, gap = 1e-4, kn = 1.0e6;
  const double m = disc_mass(1000.0, r);
  const double omega = std::sqrt(kn * gap / (m * (r + 0.5 * gap)));  // ~178 rad/s
  CoRotation cr = co_rotation(-gap, omega, Bonds{BondModel::DF, 1.0e4, true});
  const long c = contact_of(cr.state, 0, 1);
  ASSERT_GE(c, 0);
  ASSERT_EQ(cr.state.contacts.bond[c], static_cast<std::uint8_t>(BondState::intact));
  const double fn = kn * gap;  // 100 N of tension
  const auto quarter = static_cast<int>(0.5 * std::numbers::pi / omega / cr.scene.time_step.dt_s.value());
  double worst_fs = 0.0;
  for (int k = 0; k < quarter; ++k) {
    step(cr.scene, cr.state);
    worst_fs = std::max(worst_fs, std::abs(cr.state.contacts.fs_N[c]));
  }
  EXPECT_LT(worst_fs, 1e-4 * fn);
  for (double w : cr.state.particles.omega_rad_per_s) EXPECT_REL_NEAR(w, omega, 1e-6);
  const ParticleStore& P = cr.state.particles;
  const double d = std::hypot(P.x_m[1] - P.x_m[0], P.y_m[1] - P.y_m[0]);
  EXPECT_NEAR(d, 2.0 * r + gap, 1e-2 * gap);                          // the orbit holds its gap
  EXPECT_NEAR(P.y_m[index_of(cr.state, 1)], r + 0.5 * gap, 1e-3 * r);  // and has turned by 90 degrees
}

// The time step covers every contact a disc can form before the next
// neighbour rebuild (the candidate list) and every wall it can reach (its wall candidates,
// with the wall's stiffness); it is re-evaluated at each rebuild; a user dt above it is
// refused at load, or stops run() cleanly naming time_step.dt_s.
namespace {

// A hexagonal lattice of equal discs (r = 1 cm, kn = ks = 1e6 N/m, tan phi_mu 0.5), centres
// a apart, the lowest row `lift` above a floor, in a box of four walls (the side walls a hair
// beyond the lattice), under gravity, with small random velocities (amplitude 1 mm/s).
Scene hex_pile(int rows, int cols, double a, double lift, double dt) {
  const double r = 0.01;
  std::vector<double> x, y, rad;
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols - (i % 2); ++j) {
      x.push_back(r + j * a + (i % 2) * 0.5 * a);
      y.push_back(r + lift + i * a * std::sqrt(3.0) / 2.0);
      rad.push_back(r);
    }
  }
  Scene s = discs_scene(x, y, rad, 1.0e6, dt);
  s.material.tan_phi_mu = 0.5;
  s.gravity_m_per_s2 = Vec2{0.0, -9.81};
  s.walls = demla::test::box_walls(2.0 * r + (cols - 1) * a + 1e-8, 2.0 * y.back(), 0.01);
  s.guards.max_energy_growth_rel = 0.5;  // a blow-up shows as energy growth (the box holds the discs)
  std::mt19937_64 rng(11);
  auto u = [&rng]() { return static_cast<double>(rng() >> 11) * 0x1.0p-53 - 0.5; };
  for (std::size_t k = 0; k < x.size(); ++k) {
    s.particles.vx_m_per_s.push_back(1e-3 * u());
    s.particles.vy_m_per_s.push_back(1e-3 * u());
  }
  return s;
}

double sqrt_m_over_kn() { return std::sqrt(disc_mass(1000.0, 0.01) / 1.0e6); }

}  // namespace

TEST(Step, UserDtAboveTheContactsThatCanFormIsRefusedAtLoad) {
  // Seen: a lattice a hair apart with dt = 0.95 sqrt(m / kn) was accepted (no contact at
  // t = 0) and blew up once each disc had its six contacts (stable only below 2/3 sqrt(m/kn)).
  const Scene s = hex_pile(8, 8, 0.02 * (1.0 + 1e-6), 1e-8, 0.95 * sqrt_m_over_kn());
  try {
    State st = make_state(s);
    const RunResult rr = run(s, st, after_steps(st, 300));
    ADD_FAILURE() << "accepted; then: " << to_string(rr.status) << ": " << rr.message;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("time_step.dt_s"), std::string::npos) << e.what();
  }
}

TEST(Step, UserDtAtTheCriticalStepIsStableOnceEveryContactFormed) {
  // The accepted bound is a stable step: the same lattice, rotation and friction on (the
  // coupled case), at 0.999 of the critical step, runs on without trouble.
  Scene s = hex_pile(8, 8, 0.02 * (1.0 + 1e-6), 1e-8, 0.0);
  s.free_rotation = true;
  s.material.tan_phi_mu = 0.5;
  const double crit = make_state(s).dt_critical_s;
  s.time_step.dt_s = 0.999 * crit;
  State st = make_state(s);
  const double e0 = compute_energies(s, st).total_J;
  const RunResult rr = run(s, st, after_steps(st, 3000));
  EXPECT_EQ(rr.status, RunStatus::reached_end_step);
  EXPECT_FALSE(is_trouble(rr.status)) << rr.message;
  EXPECT_GT(compute_monitors(s, st).contacts_active, 100u);  // a pile, not a gas
  EXPECT_LT(compute_energies(s, st).total_J, e0 + 1e-3 * std::abs(e0));  // no growth (friction dissipates)
  // Weight of 8 rows: overlap ~ 8 m g / kn = 1.2e-3 of a diameter at rest; no blow-up.
  EXPECT_LT(compute_monitors(s, st).max_overlap_over_diameter, 5e-3);
}

TEST(Step, UserDtStopsTheRunCleanlyWhenContactsFormAboveIt) {
  // The lattice 5 mm apart and above the floor (beyond the 3 mm skin) falling into a pile:
  // dt = 0.95 sqrt(m / kn) is valid at load (no contact can form before the next rebuild),
  // not once the discs pile up.
  const Scene s = hex_pile(8, 8, 0.025, 0.005, 0.95 * sqrt_m_over_kn());
  State st = make_state(s);
  StopCondition stop = after_steps(st, 2000);
  const RunResult rr = run(s, st, stop);
  EXPECT_NE(rr.status, RunStatus::overlap_limit) << rr.message;
  EXPECT_NE(rr.message.find("time_step.dt_s"), std::string::npos) << to_string(rr.status) << ": " << rr.message;
  EXPECT_LT(rr.steps_run, 2000u);
  EXPECT_GT(rr.steps_run, 20u);  // accepted at load
  EXPECT_EQ(rr.status, RunStatus::dt_above_critical);
  EXPECT_TRUE(is_trouble(rr.status));
}

TEST(Step, StiffWallCountsInTheTimeStepBeforeItIsTouched) {
  // Seen: settling_bed.toml with a bottom wall 1000x stiffer than the discs, computed dt at
  // safety 0.2, ejected a disc at step 3300 (dt from the disc contacts; no disc touched the
  // wall at t = 0).
  Scene s = load_scene(std::string(DEMLA_SOURCE_DIR) + "/data/scenes/settling_bed.toml");
  s.output = OutputRequest{};
  ASSERT_EQ(s.walls[0].name, "bottom");
  s.walls[0].k_normal_N_per_m = 5.0e10;  // 5e7 kN/m
  s.time_step.safety = 0.2;
  State st = make_state(s);
  StopCondition stop;
  stop.end_time_s = 0.016;  // the old dt ejected a disc at t = 0.0128 s
  std::uint32_t most_on_wall = 0;
  const Observer obs{50, [&](const State& z) {
                       most_on_wall = std::max(most_on_wall, z.walls[0].n_contacts);
                       return true;
                     }};
  const RunResult rr = run(s, st, stop, obs);
  EXPECT_FALSE(is_trouble(rr.status)) << "at step " << st.step << ": " << rr.message;
  EXPECT_GE(most_on_wall, 1u) << "the bed must reach the wall";
  RecordProperty("steps", std::to_string(st.step));
}

// The components a scene's loop is compiled for follow the scene's switches exactly (the
// compare report lists them per run): nothing on by default but contacts.
TEST(Step, StepComponentsFollowTheScenesSwitches) {
  Scene sc;
  StepComponents c = step_components(sc);
  EXPECT_FALSE(c.bonds || c.free_rotation || c.walls || c.gravity || c.damping);
  EXPECT_EQ(describe(c), "contacts");
  sc.bonds = Bonds{};
  sc.bonds->model = BondModel::FF;
  sc.gravity_m_per_s2 = Vec2{0.0, -9.81};
  sc.damping = LocalDamping{};
  sc.walls.push_back(Wall{});
  sc.free_rotation = true;
  c = step_components(sc);
  EXPECT_TRUE(c.bonds && c.free_rotation && c.walls && c.gravity && c.damping);
  EXPECT_EQ(c.bond_model, BondModel::FF);
  EXPECT_EQ(describe(c), "contacts, bonds (FF), free rotation, walls, gravity, local damping");
}
