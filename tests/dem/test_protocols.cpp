// Protocol operations (dem/src/protocols.cpp): bonding, cohesion changes, disc removal that
// keeps the other contacts' history, radius growth, conform_state, the settled bed.
#include "demla/dem/protocols.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "demla/dem/monitors.hpp"
#include "demla/dem/neighbour.hpp"
#include "demla/dem/step.hpp"
#include "demla_test/dem_fixtures.hpp"
#include "demla_test/tolerance.hpp"

using namespace demla::dem;

namespace {

// A small gravity-settled frictional bed (contact history included), with bonds available.
struct Packing {
  Scene scene;
  State state;
};

Packing bonded_packing() {
  BedSpec b;
  b.count = 400;
  b.seed = 9;
  Bed bed = make_settled_bed(b);
  Packing p{bed.scene, std::move(bed.state)};
  p.scene.bonds = Bonds{BondModel::DF, 2.0, false};
  p.scene.time_step.safety = 0.3;
  conform_state(p.scene, p.state);
  return p;
}

using Key = std::pair<std::uint32_t, std::uint32_t>;
std::map<Key, std::pair<double, double>> by_ids(const State& s) {
  std::map<Key, std::pair<double, double>> h;
  for (std::uint32_t c = 0; c < s.contacts.size(); ++c) {
    std::uint32_t a = s.particles.id[s.contacts.i[c]], b = s.particles.id[s.contacts.j[c]];
    if (a > b) std::swap(a, b);
    h[{a, b}] = {s.contacts.fs_N[c], s.contacts.c_mu_N_per_m[c]};
  }
  return h;
}

}  // namespace

TEST(Protocols, BondContactsAndCohesion) {
  auto [s, st] = bonded_packing();
  const std::uint32_t n = bond_contacts(s, st, 2.0);
  const Monitors m = compute_monitors(s, st);
  EXPECT_GT(n, 100u);
  EXPECT_EQ(m.bonds_intact, n);
  EXPECT_EQ(bond_contacts(s, st, 2.0), 0u);  // already bonded
  scale_cohesion(st, 0.5);
  for (std::uint32_t c = 0; c < st.contacts.size(); ++c) {
    if (st.contacts.bond[c] == static_cast<std::uint8_t>(BondState::intact)) {
      EXPECT_EQ(st.contacts.c_mu_N_per_m[c], 1.0);
    }
  }
  set_cohesion(st, 0.25);
  set_cohesion_by(st, [](std::uint32_t, double x, double, double c) { return x < 0.075 ? c : 0.0; });
  for (std::uint32_t c = 0; c < st.contacts.size(); ++c) {
    if (st.contacts.bond[c] != static_cast<std::uint8_t>(BondState::intact)) continue;
    const double xm = 0.5 * (st.particles.x_m[st.contacts.i[c]] + st.particles.x_m[st.contacts.j[c]]);
    EXPECT_EQ(st.contacts.c_mu_N_per_m[c], xm < 0.075 ? 0.25 : 0.0);
  }
  Scene unbonded = s;
  unbonded.bonds.reset();
  EXPECT_THROW(bond_contacts(unbonded, st, 1.0), std::invalid_argument);
}

// A broken bond stays broken. Two kinematic discs bonded (DF), pulled
// apart until the bond breaks in tension, carried `away_steps` steps of 10 um outwards (1 mm:
// inside the 3 mm skin, the pair stays listed; 30 mm: ten skins, through rebuilds), then
// brought back into contact: bond_contacts() leaves the pair broken; asked explicitly
// (BondAgain::broken) it bonds it again.
TEST(Protocols, BondContactsNeverHealsABrokenBond) {
  const double r = 0.01;
  for (int away_steps : {100, 3000}) {
    SCOPED_TRACE(away_steps);
    Scene s = demla::test::discs_scene({0.0, 2 * r - 1e-6}, {0.0, 0.0}, {r, r}, 1.0e6, 1e-4);
    s.material.tan_phi_mu = 0.5;
    s.bonds = Bonds{BondModel::DF, 10.0, false};  // t_mu = 20 N: breaks at a 20 um gap
    s.particles.fixed = {1, 1};
    s.particles.vx_m_per_s = {0.0, 0.1};  // 1e-5 m per step
    s.particles.vy_m_per_s = {0.0, 0.0};
    State st = make_state(s);
    ASSERT_EQ(bond_contacts(s, st, 10.0), 1u);
    for (int k = 0; k < away_steps; ++k) step(s, st);
    ASSERT_EQ(st.counters.bonds_broken_tension, 1u);
    const std::uint64_t rebuilds_away = st.neighbour.rebuilds;
    st.particles.vx_m_per_s[1] = -0.1;
    auto touching = [&] { return st.particles.x_m[1] - st.particles.x_m[0] < 2 * r; };
    for (int k = 0; k < away_steps + 10 && !touching(); ++k) step(s, st);
    ASSERT_TRUE(touching());
    step(s, st);  // in contact, a slip contact now
    if (away_steps > 1000) {
      EXPECT_GT(st.neighbour.rebuilds, rebuilds_away);
    }
    ASSERT_EQ(st.contacts.size(), 1u);
    EXPECT_GT(st.contacts.fn_N[0], 0.0);
    EXPECT_EQ(bond_contacts(s, st, 10.0), 0u);
    EXPECT_EQ(st.contacts.bond[0], static_cast<std::uint8_t>(BondState::broken_tension));
    EXPECT_EQ(compute_monitors(s, st).bonds_intact, 0u);
    // Asked: bonded again, with the new cohesion.
    EXPECT_EQ(bond_contacts(s, st, 7.0, BondAgain::broken), 1u);
    EXPECT_EQ(st.contacts.bond[0], static_cast<std::uint8_t>(BondState::intact));
    EXPECT_EQ(st.contacts.c_mu_N_per_m[0], 7.0);
    // An intact bond is never bonded twice (its weathered cohesion stays).
    EXPECT_EQ(bond_contacts(s, st, 9.0, BondAgain::broken), 0u);
    EXPECT_EQ(st.contacts.c_mu_N_per_m[0], 7.0);
  }
}

// After remove_particles() the remaining discs' forces are those of the
// configuration without the removed discs: bitwise a fresh evaluate_forces() of the result,
// and (independently) the old force minus the removed contacts' forces (the bed has no
// damping, so a disc's force is the plain sum of its contacts, walls and gravity).
TEST(Protocols, RemovingDiscsLeavesNoStaleForces) {
  auto [s, st] = bonded_packing();
  bond_contacts(s, st, 2.0);
  for (int k = 0; k < 100; ++k) step(s, st);
  ASSERT_FALSE(s.damping.has_value());
  const State before = st;
  const std::uint32_t n0 = st.particles.size();
  double ytop = 0.0;
  for (double y : st.particles.y_m) ytop = std::max(ytop, y);
  std::vector<std::uint8_t> rm(n0, 0);
  for (std::uint32_t p = 0; p < n0; ++p) rm[p] = st.particles.y_m[p] > 0.6 * ytop;
  // Independent expectation, by id: old force minus the removed neighbours' contact forces.
  std::map<std::uint32_t, std::pair<double, double>> expect;
  std::map<std::uint32_t, double> scale;  // sum of |contributions| (rounding scale)
  for (std::uint32_t p = 0; p < n0; ++p) {
    if (rm[p]) continue;
    expect[before.particles.id[p]] = {before.particles.fx_N[p], before.particles.fy_N[p]};
    scale[before.particles.id[p]] = std::abs(before.particles.fx_N[p]) + std::abs(before.particles.fy_N[p]);
  }
  std::size_t touched = 0;
  const ContactStore& C = before.contacts;
  for (std::uint32_t c = 0; c < C.size(); ++c) {
    const std::uint32_t i = C.i[c], j = C.j[c];
    if (rm[i] == rm[j]) continue;
    const std::uint32_t kept = rm[i] ? j : i;
    const double sign = kept == j ? 1.0 : -1.0;  // fx_N, fy_N: the force on j
    auto& e = expect[before.particles.id[kept]];
    e.first -= sign * C.fx_N[c];
    e.second -= sign * C.fy_N[c];
    scale[before.particles.id[kept]] += std::abs(C.fx_N[c]) + std::abs(C.fy_N[c]);
    touched += C.fx_N[c] != 0.0 || C.fy_N[c] != 0.0;
  }
  ASSERT_GT(touched, 10u);  // removed neighbours that did push on kept discs
  ASSERT_GT(remove_particles(s, st, rm), 10u);
  State fresh = st;
  evaluate_forces(s, fresh);
  std::size_t changed = 0;
  for (std::uint32_t p = 0; p < st.particles.size(); ++p) {
    EXPECT_EQ(st.particles.fx_N[p], fresh.particles.fx_N[p]) << "disc " << st.particles.id[p];
    EXPECT_EQ(st.particles.fy_N[p], fresh.particles.fy_N[p]) << "disc " << st.particles.id[p];
    const auto& e = expect.at(st.particles.id[p]);
    const double tol = 1e-12 * scale.at(st.particles.id[p]);
    EXPECT_NEAR(st.particles.fx_N[p], e.first, tol) << "disc " << st.particles.id[p];
    EXPECT_NEAR(st.particles.fy_N[p], e.second, tol) << "disc " << st.particles.id[p];
    const std::uint32_t p0 = static_cast<std::uint32_t>(std::find(before.particles.id.begin(), before.particles.id.end(),
                                                                  st.particles.id[p]) -
                                                        before.particles.id.begin());
    changed += std::abs(before.particles.fy_N[p0] - e.second) > 1e-6 * scale.at(st.particles.id[p]);
  }
  EXPECT_GT(changed, 10u);
  // The walls' read-out is of the configuration without the removed discs too.
  for (std::size_t w = 0; w < st.walls.size(); ++w) EXPECT_EQ(st.walls[w].normal_force_N, fresh.walls[w].normal_force_N);
}

TEST(Protocols, RemovingDiscsKeepsTheOtherContactsHistory) {
  auto [s, st] = bonded_packing();
  bond_contacts(s, st, 2.0);
  for (int k = 0; k < 100; ++k) step(s, st);
  const auto before = by_ids(st);
  const std::uint32_t n0 = st.particles.size();
  // Remove every disc in the upper part (strong erosion of a region).
  double ytop = 0.0;
  for (double y : st.particles.y_m) ytop = std::max(ytop, y);
  std::vector<std::uint8_t> rm(n0, 0);
  std::vector<std::uint32_t> removed_ids;
  for (std::uint32_t p = 0; p < n0; ++p) {
    if (st.particles.y_m[p] > 0.6 * ytop) {
      rm[p] = 1;
      removed_ids.push_back(st.particles.id[p]);
    }
  }
  ASSERT_GT(removed_ids.size(), 10u);
  ASSERT_LT(removed_ids.size(), n0 - 10u);
  std::sort(removed_ids.begin(), removed_ids.end());
  EXPECT_EQ(remove_particles(s, st, rm), removed_ids.size());
  EXPECT_EQ(st.particles.size(), n0 - removed_ids.size());
  EXPECT_EQ(st.counters.particles_removed, removed_ids.size());
  const auto after = by_ids(st);
  std::size_t kept = 0;
  for (const auto& [key, h] : before) {
    const bool gone = std::binary_search(removed_ids.begin(), removed_ids.end(), key.first) ||
                      std::binary_search(removed_ids.begin(), removed_ids.end(), key.second);
    auto it = after.find(key);
    if (gone) {
      EXPECT_EQ(it, after.end());
    } else {
      ASSERT_NE(it, after.end());
      EXPECT_EQ(it->second, h);
      ++kept;
    }
  }
  EXPECT_GT(kept, 50u);
  for (std::uint32_t p = 1; p < st.particles.size(); ++p) EXPECT_NE(st.particles.id[p], st.particles.id[p - 1]);
  // The run goes on, rebuilds included.
  rebuild_neighbours(s, st, Resort::now);
  const RunResult r = run(s, st, after_steps(st, 200));
  EXPECT_FALSE(is_trouble(r.status)) << r.message;
}

TEST(Protocols, ScaleRadiiUpdatesMassesAndContacts) {
  Scene s = demla::test::discs_scene({0.0, 0.03}, {0.0, 0.0}, {0.01, 0.01});
  State st = make_state(s);
  EXPECT_EQ(st.contacts.size(), 0u);
  scale_radii(s, st, 1.6);
  EXPECT_DOUBLE_EQ(st.particles.radius_m[0], 0.016);
  EXPECT_REL_NEAR(1.0 / st.particles.inv_mass_per_kg[0], demla::test::disc_mass(1000.0, 0.016), 1e-12);
  EXPECT_EQ(st.contacts.size(), 1u);  // now overlapping
}

TEST(Protocols, ConformStateKeepsHistoryAndSwitchesComponents) {
  auto [s, st0] = bonded_packing();
  Scene plain = s;
  plain.bonds.reset();
  State st = st0;
  conform_state(plain, st);
  EXPECT_TRUE(st.contacts.bond.empty());
  std::vector<double> fs = st.contacts.fs_N;
  Scene rot = s;
  rot.free_rotation = true;
  conform_state(rot, st);
  EXPECT_EQ(st.particles.omega_rad_per_s.size(), st.particles.size());
  EXPECT_EQ(st.contacts.bond.size(), st.contacts.size());
  EXPECT_EQ(st.contacts.fs_N, fs);
  EXPECT_LT(st.dt_critical_s, st0.dt_critical_s);  // free rotation lowers the critical step
  const RunResult r = run(rot, st, after_steps(st, 100));
  EXPECT_FALSE(is_trouble(r.status)) << r.message;
  Scene few_walls = s;
  few_walls.walls.pop_back();
  EXPECT_THROW(conform_state(few_walls, st), std::invalid_argument);
}

TEST(Protocols, SettledBedIsAtRestInsideItsBox) {
  BedSpec b;
  b.count = 300;
  const Bed bed = make_settled_bed(b);
  EXPECT_EQ(bed.settle_status, RunStatus::monitor_crossed);
  EXPECT_LT(bed.settle_ratio_reached, b.settle_ratio);
  EXPECT_EQ(bed.state.particles.size(), 300u);
  const double width = bed.scene.walls[0].p1_m.x;
  double ymax = 0.0;
  for (std::uint32_t p = 0; p < 300; ++p) {
    EXPECT_EQ(bed.state.particles.vx_m_per_s[p], 0.0);
    EXPECT_GT(bed.state.particles.x_m[p], 0.0);
    EXPECT_LT(bed.state.particles.x_m[p], width);
    EXPECT_GT(bed.state.particles.y_m[p], 0.0);
    ymax = std::max(ymax, bed.state.particles.y_m[p] + bed.state.particles.radius_m[p]);
  }
  // Compacted: solid fraction of the discs centred in a window inside the bed (away from the
  // walls and the rough top) well above the loose column's 0.47 (about 0.7 is measured for
  // this frictional deposit; the window holds only ~100 discs, so the bound is loose).
  double solid = 0.0;
  const double x0 = 0.2 * width, x1 = 0.8 * width, y0 = 0.15 * ymax, y1 = 0.6 * ymax;
  for (std::uint32_t p = 0; p < 300; ++p) {
    const double x = bed.state.particles.x_m[p], y = bed.state.particles.y_m[p], r = bed.state.particles.radius_m[p];
    if (x > x0 && x < x1 && y > y0 && y < y1) solid += 3.14159265 * r * r;
  }
  EXPECT_GT(solid / ((x1 - x0) * (y1 - y0)), 0.62);
  EXPECT_FALSE(bed.scene.damping.has_value());
  EXPECT_EQ(bed.scene.particles.x_m.size(), 300u);
}
