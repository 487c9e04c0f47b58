// Neighbour search (dem/src/neighbour.cpp): complete candidate lists, history kept across
// rebuilds and re-sorts, bonded pairs kept at any gap, rebuilds only when needed.
#include "demla/dem/neighbour.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <utility>
#include <vector>

#include "demla/dem/protocols.hpp"
#include "demla/dem/step.hpp"
#include "demla_test/dem_fixtures.hpp"
#include "demla_test/tolerance.hpp"

using namespace demla::dem;

namespace {

// A dense packing with contact history: a small gravity-settled bed (frictional), its
// scene with or without the bonds component.
struct Packing {
  Scene scene;
  State state;
};

Packing packing(std::uint32_t count, bool bonds) {
  BedSpec b;
  b.count = count;
  b.seed = 3;
  Bed bed = make_settled_bed(b);
  Packing p{bed.scene, std::move(bed.state)};
  if (bonds) p.scene.bonds = Bonds{BondModel::DF, 1.0, false};
  p.scene.time_step.safety = 0.3;
  conform_state(p.scene, p.state);
  return p;
}

using Key = std::pair<std::uint32_t, std::uint32_t>;
struct History {
  double fs;
  std::uint8_t bond;
  double cohesion;
};

std::map<Key, History> history_by_ids(const State& s) {
  std::map<Key, History> h;
  for (std::uint32_t c = 0; c < s.contacts.size(); ++c) {
    std::uint32_t a = s.particles.id[s.contacts.i[c]], b = s.particles.id[s.contacts.j[c]];
    if (a > b) std::swap(a, b);
    h[{a, b}] = {s.contacts.fs_N[c], s.contacts.bond.empty() ? std::uint8_t{0} : s.contacts.bond[c],
                 s.contacts.c_mu_N_per_m.empty() ? 0.0 : s.contacts.c_mu_N_per_m[c]};
  }
  return h;
}

::testing::AssertionResult list_invariants(const State& s) {
  const ContactStore& C = s.contacts;
  for (std::uint32_t c = 0; c < C.size(); ++c) {
    if (!(C.i[c] < C.j[c])) return ::testing::AssertionFailure() << "i >= j at " << c;
    if (c > 0 && !(C.i[c - 1] < C.i[c] || (C.i[c - 1] == C.i[c] && C.j[c - 1] < C.j[c]))) {
      return ::testing::AssertionFailure() << "not sorted at " << c;
    }
  }
  const std::uint32_t n = s.particles.size();
  for (std::uint32_t p = 0; p < n; ++p) {
    for (std::uint32_t c = C.row_start[p]; c < C.row_start[p + 1]; ++c) {
      if (C.i[c] != p) return ::testing::AssertionFailure() << "row_start wrong for " << p;
    }
  }
  if (C.row_start[n] != C.size()) return ::testing::AssertionFailure() << "CSR size";
  return ::testing::AssertionSuccess();
}

}  // namespace

TEST(Neighbour, CandidateListIsCompleteAgainstBruteForce) {
  auto [s, st] = packing(600, false);
  for (int k = 0; k < 300; ++k) step(s, st);
  rebuild_neighbours(s, st, Resort::never);
  ASSERT_TRUE(list_invariants(st));
  const auto& P = st.particles;
  const double skin = st.neighbour.skin_m;
  std::size_t expected = 0;
  const auto h = history_by_ids(st);
  for (std::uint32_t a = 0; a < P.size(); ++a) {
    for (std::uint32_t b = a + 1; b < P.size(); ++b) {
      const double d = std::hypot(P.x_m[b] - P.x_m[a], P.y_m[b] - P.y_m[a]);
      std::uint32_t ia = P.id[a], ib = P.id[b];
      if (ia > ib) std::swap(ia, ib);
      const bool listed = h.count({ia, ib}) > 0;
      if (d < P.radius_m[a] + P.radius_m[b] + skin) {
        ++expected;
        EXPECT_TRUE(listed) << "pair " << ia << "," << ib << " missing";
      } else {
        EXPECT_FALSE(listed) << "pair " << ia << "," << ib << " listed beyond the skin";
      }
    }
  }
  EXPECT_EQ(st.contacts.size(), expected);
  EXPECT_GT(expected, 300u);
}

TEST(Neighbour, RebuildAndResortKeepHistory) {
  auto [s, st] = packing(500, true);
  bond_contacts(s, st, 1.0);
  for (int k = 0; k < 50; ++k) step(s, st);
  const auto before = history_by_ids(st);
  std::size_t loaded = 0;
  for (const auto& [key, h] : before) loaded += h.fs != 0.0;
  ASSERT_GT(loaded, 50u);  // a real shear history to keep
  for (Resort r : {Resort::never, Resort::now}) {
    rebuild_neighbours(s, st, r);
    ASSERT_TRUE(list_invariants(st));
    const auto after = history_by_ids(st);
    for (const auto& [key, h] : before) {
      if (h.fs == 0.0 && h.bond == 0) continue;  // a non-touching candidate may drop out
      auto it = after.find(key);
      ASSERT_NE(it, after.end()) << "pair " << key.first << "," << key.second << " lost";
      EXPECT_EQ(it->second.fs, h.fs);
      EXPECT_EQ(it->second.bond, h.bond);
      EXPECT_EQ(it->second.cohesion, h.cohesion);
    }
  }
}

TEST(Neighbour, ResortIsAPermutationOfTheDiscs) {
  auto [s, st] = packing(400, false);
  for (int k = 0; k < 200; ++k) step(s, st);
  std::map<std::uint32_t, std::tuple<double, double, double, double>> by_id;
  for (std::uint32_t p = 0; p < st.particles.size(); ++p) {
    by_id[st.particles.id[p]] = {st.particles.x_m[p], st.particles.y_m[p], st.particles.vx_m_per_s[p],
                                 st.particles.fx_N[p]};
  }
  // Reverse the order explicitly, then a cell re-sort.
  std::vector<std::uint32_t> rev(st.particles.size());
  for (std::uint32_t k = 0; k < rev.size(); ++k) rev[k] = static_cast<std::uint32_t>(rev.size() - 1 - k);
  permute_particles(st, rev);
  ASSERT_TRUE(list_invariants(st));
  rebuild_neighbours(s, st, Resort::now);
  ASSERT_TRUE(list_invariants(st));
  ASSERT_EQ(by_id.size(), st.particles.size());
  for (std::uint32_t p = 0; p < st.particles.size(); ++p) {
    const auto& t = by_id.at(st.particles.id[p]);
    EXPECT_EQ(std::get<0>(t), st.particles.x_m[p]);
    EXPECT_EQ(std::get<1>(t), st.particles.y_m[p]);
    EXPECT_EQ(std::get<2>(t), st.particles.vx_m_per_s[p]);
    EXPECT_EQ(std::get<3>(t), st.particles.fx_N[p]);
  }
  // Sorted by cell: consecutive discs are mostly close to each other.
  double mean_jump = 0.0;
  for (std::uint32_t p = 1; p < st.particles.size(); ++p) {
    mean_jump += std::hypot(st.particles.x_m[p] - st.particles.x_m[p - 1], st.particles.y_m[p] - st.particles.y_m[p - 1]);
  }
  mean_jump /= st.particles.size() - 1;
  const double width = s.walls[0].p1_m.x;
  EXPECT_LT(mean_jump, 0.1 * width);  // random order would give about half the width
}

TEST(Neighbour, BondedPairKeptAtAnyGapUntilBroken) {
  // A DD bond (never breaks in tension) pulled to a gap of many skins.
  const double r = 0.01;
  Scene s = demla::test::discs_scene({0.0, 2 * r - 1e-6}, {0.0, 0.0}, {r, r}, 1.0e6, 1e-4);
  s.material.tan_phi_mu = 0.5;
  s.bonds = Bonds{BondModel::DD, 10.0, true};
  s.particles.fixed = {1, 1};
  s.particles.vx_m_per_s = {0.0, 0.1};
  s.particles.vy_m_per_s = {0.0, 0.0};
  State st = make_state(s);
  ASSERT_EQ(st.contacts.size(), 1u);
  for (int k = 0; k < 1000; ++k) step(s, st);  // moved 1 cm = 30 skins
  EXPECT_GT(st.neighbour.rebuilds, 5u);
  ASSERT_EQ(st.contacts.size(), 1u);
  EXPECT_EQ(st.contacts.bond[0], static_cast<std::uint8_t>(BondState::intact));
  EXPECT_DOUBLE_EQ(st.contacts.fn_N[0], -10.0 / 0.5);  // clamped at -t_mu
  // Without the bond the pair leaves the list once beyond the skin.
  Scene u = s;
  u.bonds.reset();
  State su = make_state(u);
  for (int k = 0; k < 1000; ++k) step(u, su);
  EXPECT_EQ(su.contacts.size(), 0u);
}

TEST(Neighbour, RebuildsOnlyWhenADiscMovedHalfTheSkin) {
  const double r = 0.01;
  Scene s = demla::test::discs_scene({0.0, 0.1}, {0.0, 0.0}, {r, r}, 1.0e6, 1e-4);
  s.neighbour.skin_m = 0.00201;
  s.particles.vx_m_per_s = {0.0, 0.1};  // 1e-5 m per step: half the skin after 100.5 steps
  s.particles.vy_m_per_s = {0.0, 0.0};
  State st = make_state(s);
  const std::uint64_t r0 = st.neighbour.rebuilds;
  for (int k = 0; k < 100; ++k) step(s, st);
  EXPECT_EQ(st.neighbour.rebuilds, r0);  // 1.000 mm moved < skin / 2 = 1.005 mm: not yet
  step(s, st);
  EXPECT_EQ(st.neighbour.rebuilds, r0 + 1);
  EXPECT_FALSE(needs_rebuild(st));
}

// Far-flung discs. A lattice of 6400 discs (r = 1 mm, 2.1 mm apart) and the same lattice with
// debris hundreds of metres away: the cells stay sized by the discs (2 r_max + skin), the grid
// stores O(n) cells and a rebuild makes O(n) distance tests, whatever the spread. (The old grid coarsened to fit the bounding box: with one disc at
// 300 m each disc tested thousands of pairs.)
TEST(Neighbour, FarFlungDiscsKeepTheRebuildLinear) {
  const double r = 1.0e-3, a = 2.1e-3;
  std::vector<double> x, y, rad;
  for (int row = 0; row < 80; ++row) {
    for (int col = 0; col < 80; ++col) {
      x.push_back(col * a);
      y.push_back(row * a);
      rad.push_back(r);
    }
  }
  const std::uint64_t n = x.size();
  const Scene near = demla::test::discs_scene(x, y, rad);
  State sn = make_state(near);
  const RebuildStats ref = rebuild_neighbours(near, sn, Resort::never);
  const double h = 2.0 * r + sn.neighbour.skin_m;
  EXPECT_DOUBLE_EQ(ref.cell_size_m, h);
  EXPECT_LE(ref.pairs_tested, 40 * n);
  const std::vector<std::vector<std::pair<double, double>>> debris = {
      {{300.0, 0.05}},                                     // one disc 300 m away (same origin)
      {{-300.0, 0.05}, {0.05, 300.0}, {300.0, -300.0}},    // spread in x and y, both signs
      {},                                                  // + a far 3 x 3 cluster (below)
  };
  for (const auto& far : debris) {
    SCOPED_TRACE(far.size());
    Scene f = near;
    for (const auto& [fx, fy] : far) {
      f.particles.x_m.push_back(fx);
      f.particles.y_m.push_back(fy);
      f.particles.radius_m.push_back(r);
    }
    // A debris cluster 3 x 3 at the lattice spacing, 250 m left and 200 m up: 12 pairs in
    // rows and columns across the sparse cells (none on the diagonals: 2.97 mm > 2.3 mm).
    const bool cluster = far.empty();
    for (int k = 0; cluster && k < 9; ++k) {
      f.particles.x_m.push_back(-250.0 + (k % 3) * a);
      f.particles.y_m.push_back(200.0 + (k / 3) * a);
      f.particles.radius_m.push_back(r);
    }
    State sf = make_state(f);
    const std::uint64_t nf = sf.particles.size();
    // Two threads (the rebuild cuts 6400+ discs in two blocks): the same list, the same order.
    const demla::test::KeepEveryThread keep;
    Scene f2 = f;
    f2.threads = 2;
    State s2 = make_state(f2);
    rebuild_neighbours(f2, s2, Resort::now);
    State s1 = sf;
    rebuild_neighbours(f, s1, Resort::now);
    EXPECT_EQ(s1.particles.id, s2.particles.id);
    EXPECT_EQ(s1.contacts.i, s2.contacts.i);
    EXPECT_EQ(s1.contacts.j, s2.contacts.j);
    for (Resort rs : {Resort::never, Resort::now}) {
      const RebuildStats st = rebuild_neighbours(f, sf, rs);
      ASSERT_TRUE(list_invariants(sf));
      EXPECT_DOUBLE_EQ(st.cell_size_m, h);              // bounded by the disc size
      EXPECT_LE(st.grid_cells, 2 * nf + 16);            // memory O(n)
      EXPECT_LE(st.sort_buckets, 8 * nf + 256);
      EXPECT_LE(st.pairs_tested, 40 * nf);              // work O(n)
      EXPECT_GT(st.sort_buckets, 0u);
      if (far.size() == 1) {
        EXPECT_LE(st.pairs_tested, ref.pairs_tested + 16);  // same cells
      }
      // The same pairs as without the debris, plus the cluster's: ids are the indices at
      // make_state, the lattice's first.
      ASSERT_EQ(sf.contacts.size(), sn.contacts.size() + (cluster ? 12u : 0u));
      auto pairs_f = history_by_ids(sf);
      const auto pairs_n = history_by_ids(sn);
      for (std::uint32_t k = 0; cluster && k < 9; ++k) {  // the cluster's own pairs (ids n + k)
        const std::uint32_t id = static_cast<std::uint32_t>(n) + k;
        if (k % 3 < 2) {
          EXPECT_EQ(pairs_f.erase({id, id + 1}), 1u) << k;
        }
        if (k / 3 < 2) {
          EXPECT_EQ(pairs_f.erase({id, id + 3}), 1u) << k;
        }
      }
      auto same_keys = [](const auto& u, const auto& v) {
        return u.size() == v.size() &&
               std::equal(u.begin(), u.end(), v.begin(), [](const auto& p, const auto& q) { return p.first == q.first; });
      };
      EXPECT_TRUE(same_keys(pairs_f, pairs_n));
    }
  }
}
