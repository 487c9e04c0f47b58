// What an event of a weathering cliff did (dem/experiments/src/cliff_events.cpp), on built
// states: a square block of bonded discs standing for the cliff's top, with parts of it moved
// as a failure would move them. The crest, the mechanism's rear, the detached and remnant
// areas and the kind against what the rules give by hand.
#include "demla/experiments/cliff_events.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

using namespace demla::dem;

namespace {

constexpr double kR = 0.5;      // disc radius (r_max), m
constexpr int kCols = 40;       // columns of discs, x from the face at 0 to 40 m
constexpr int kRows = 20;       // rows, y from 0 to 20 m (the top row is the top layer)

// Discs of radius kR on a square grid of spacing 2 kR, bottom-left centre (kR, kR); every
// pair of neighbours bonded (intact); ids = indices.
State block() {
  State s;
  ParticleStore& P = s.particles;
  for (int i = 0; i < kRows; ++i) {
    for (int j = 0; j < kCols; ++j) {
      P.x_m.push_back(kR + 2.0 * kR * j);
      P.y_m.push_back(kR + 2.0 * kR * i);
      P.radius_m.push_back(kR);
      P.id.push_back(static_cast<std::uint32_t>(P.id.size()));
    }
  }
  ContactStore& C = s.contacts;
  auto bond = [&](int a, int b) {
    C.i.push_back(static_cast<std::uint32_t>(a));
    C.j.push_back(static_cast<std::uint32_t>(b));
    C.bond.push_back(static_cast<std::uint8_t>(BondState::intact));
  };
  for (int i = 0; i < kRows; ++i) {
    for (int j = 0; j < kCols; ++j) {
      const int p = i * kCols + j;
      if (j + 1 < kCols) bond(p, p + 1);
      if (i + 1 < kRows) bond(p, p + kCols);
    }
  }
  return s;
}

int index(int row, int col) { return row * kCols + col; }

EventGeometry geometry() {
  EventGeometry g;
  g.x_face_m = 0.0;
  g.width_m = 2.0 * kR * kCols;
  g.height_m = 20.0;
  g.porosity = 0.16;
  g.strip_m = 2.0 * kR;  // one column per strip
  g.band_m = 2.0 * kR;
  g.move_m = 0.25 * kR;
  return g;
}

// Moves the discs of columns [0, cols) (all rows at or above `from_row`) by (dx, dy).
void slide(State& s, int cols, double dx, double dy, int from_row = 0) {
  for (int i = from_row; i < kRows; ++i) {
    for (int j = 0; j < cols; ++j) {
      s.particles.x_m[index(i, j)] += dx;
      s.particles.y_m[index(i, j)] += dy;
    }
  }
}

double disc_bulk_area() { return std::numbers::pi * kR * kR / (1.0 - 0.16); }

}  // namespace

// Nothing moved: the crest is the front column (centre kR from the face), no mechanism, no
// detached area; the crest of the state alone is the same.
TEST(CliffEvents, NothingMovedLeavesTheCrestAtTheFace) {
  const State s = block();
  const EventMeasure m = measure_event(s, s, {}, {}, geometry());
  EXPECT_DOUBLE_EQ(m.crest_x_m, kR);
  EXPECT_FALSE(m.mechanism_rear_x_m);
  EXPECT_EQ(m.moved, 0u);
  EXPECT_EQ(m.detached_area_m2, 0.0);
  EXPECT_TRUE(m.left_in_place_ids.empty());
  EXPECT_DOUBLE_EQ(crest_x_m(s, {}, geometry()), kR);
}

// A block of the front 12 columns slid 0.4 r_max down and out and stopped with its bonds (what
// erosion leaves in place when it moved less than the erosion distance): its top still lies in
// the top layer, so the older measure (the front-most bonded top disc) read the crest at the
// face; the rest-profile crest is the first column that did not move, x = 12 diameters + r,
// and the mechanism's rear at the start is column 11. Every slid disc is detached, in place.
TEST(CliffEvents, ASlidBlockThatStayedIsNotTheCrest) {
  const State start = block();
  State rest = start;
  slide(rest, 12, -0.3 * kR, -0.25 * kR);  // |move| = 0.39 r_max
  const EventMeasure m = measure_event(start, rest, {}, {}, geometry());
  EXPECT_DOUBLE_EQ(m.crest_x_m, kR + 2.0 * kR * 12);
  ASSERT_TRUE(m.mechanism_rear_x_m);
  EXPECT_DOUBLE_EQ(*m.mechanism_rear_x_m, kR + 2.0 * kR * 11);
  EXPECT_EQ(m.moved, 12u * kRows);
  EXPECT_NEAR(m.detached_area_m2, 12 * kRows * disc_bulk_area(), 1e-9);
  EXPECT_EQ(m.left_in_place_ids.size(), 12u * kRows);
  EXPECT_EQ(m.remnant_area_m2, 0.0);
  // Below the move threshold (0.2 r_max < 0.25): nothing moved, the crest at the face (where
  // the front column now is).
  State elastic = start;
  slide(elastic, 12, -0.2 * kR, 0.0);
  const EventMeasure e = measure_event(start, elastic, {}, {}, geometry());
  EXPECT_DOUBLE_EQ(e.crest_x_m, kR - 0.2 * kR);
  EXPECT_EQ(e.moved, 0u);
}

// Erosion deleted the front 10 columns' top 8 rows (ids given): those are detached (and not
// left in place), the crest is column 10; a moved disc at rest counts from its start radius.
TEST(CliffEvents, ErodedDiscsAreDetachedAndNotLeftInPlace) {
  const State start = block();
  State rest;
  std::vector<std::uint32_t> removed;
  for (std::uint32_t p = 0; p < start.particles.size(); ++p) {
    const int row = static_cast<int>(p) / kCols, col = static_cast<int>(p) % kCols;
    if (col < 10 && row >= kRows - 8) {
      removed.push_back(start.particles.id[p]);
      continue;
    }
  }
  // The rest state: the start with the removed discs gone (bonds to them dropped).
  rest = start;
  {
    State r2;
    std::vector<int> new_index(start.particles.size(), -1);
    for (std::uint32_t p = 0; p < start.particles.size(); ++p) {
      const int row = static_cast<int>(p) / kCols, col = static_cast<int>(p) % kCols;
      if (col < 10 && row >= kRows - 8) continue;
      new_index[p] = static_cast<int>(r2.particles.x_m.size());
      r2.particles.x_m.push_back(start.particles.x_m[p]);
      r2.particles.y_m.push_back(start.particles.y_m[p]);
      r2.particles.radius_m.push_back(start.particles.radius_m[p]);
      r2.particles.id.push_back(start.particles.id[p]);
    }
    for (std::uint32_t c = 0; c < start.contacts.size(); ++c) {
      const int a = new_index[start.contacts.i[c]], b = new_index[start.contacts.j[c]];
      if (a < 0 || b < 0) continue;
      r2.contacts.i.push_back(static_cast<std::uint32_t>(a));
      r2.contacts.j.push_back(static_cast<std::uint32_t>(b));
      r2.contacts.bond.push_back(start.contacts.bond[c]);
    }
    rest = std::move(r2);
  }
  const EventMeasure m = measure_event(start, rest, removed, {}, geometry());
  EXPECT_EQ(m.moved, 80u);
  EXPECT_NEAR(m.detached_area_m2, 80 * disc_bulk_area(), 1e-9);
  EXPECT_TRUE(m.left_in_place_ids.empty());
  EXPECT_DOUBLE_EQ(m.crest_x_m, kR + 2.0 * kR * 10);
  ASSERT_TRUE(m.mechanism_rear_x_m);
  EXPECT_DOUBLE_EQ(*m.mechanism_rear_x_m, kR + 2.0 * kR * 9);
}

// Single outliers: one unmoved top disc in a moved region (column 5 of a slid front of 12) is
// not crest (the two moved columns behind it end the walk first); one moved column (20) inside
// the crest is passed over (a lone strip), and a lone moved top disc is not a mechanism.
TEST(CliffEvents, LoneStripsArePassedOver) {
  const State start = block();
  State rest = start;
  slide(rest, 12, -0.5 * kR, 0.0);
  rest.particles.x_m[index(kRows - 1, 5)] = start.particles.x_m[index(kRows - 1, 5)];  // one stayed
  for (int i = 0; i < kRows; ++i) rest.particles.y_m[index(i, 20)] -= 0.5 * kR;  // column 20 settled
  const EventMeasure m = measure_event(start, rest, {}, {}, geometry());
  EXPECT_DOUBLE_EQ(m.crest_x_m, kR + 2.0 * kR * 12);
  ASSERT_TRUE(m.mechanism_rear_x_m);
  EXPECT_DOUBLE_EQ(*m.mechanism_rear_x_m, kR + 2.0 * kR * 11);  // not 20: lone

  State lone = start;
  lone.particles.y_m[index(kRows - 1, 30)] += 0.5 * kR;
  const EventMeasure l = measure_event(start, lone, {}, {}, geometry());
  EXPECT_FALSE(l.mechanism_rear_x_m);
  EXPECT_DOUBLE_EQ(l.crest_x_m, kR);
  EXPECT_EQ(l.moved, 1u);
}

// A disc without an intact bond is never crest: the top row of the front 6 columns debonded
// (rattlers left lying on the block) moves the crest back by 6 columns, when the top layer is
// that row (band 2 r_max: the second row's top lies exactly 2 r_max down, outside); a band of
// 3 r_max takes in the bonded second row, and the crest is at the face again.
TEST(CliffEvents, DebondedTopDiscsAreNotCrest) {
  State s = block();
  for (std::uint32_t c = 0; c < s.contacts.size(); ++c) {
    const int a = static_cast<int>(s.contacts.i[c]), b = static_cast<int>(s.contacts.j[c]);
    auto top_front = [](int p) { return p / kCols >= kRows - 1 && p % kCols < 6; };
    if (top_front(a) || top_front(b)) s.contacts.bond[c] = static_cast<std::uint8_t>(BondState::broken_tension);
  }
  EXPECT_DOUBLE_EQ(crest_x_m(s, {}, geometry()), kR + 2.0 * kR * 6);
  EventGeometry thick = geometry();
  thick.band_m = 3.0 * kR;
  EXPECT_DOUBLE_EQ(crest_x_m(s, {}, thick), kR);
}

// The kind: a failure detaches enough and moves the crest back by a strip or more; the same
// block with a threshold above its area is a slip, as is a block that did not move the crest
// (a slide low in the face); material that had moved in an earlier event makes a remnant, and
// those discs are never crest again.
TEST(CliffEvents, KindsFollowTheAreaTheCrestAndTheHistory) {
  const EventGeometry g = geometry();
  const State start = block();
  State rest = start;
  slide(rest, 12, -0.6 * kR, -0.3 * kR);
  const EventMeasure m = measure_event(start, rest, {}, {}, g);
  const double area_over_H2 = m.detached_area_m2 / (g.height_m * g.height_m);  // 240 discs
  EXPECT_NEAR(area_over_H2, 240 * disc_bulk_area() / 400.0, 1e-12);
  const double crest_before = crest_x_m(start, {}, g);
  EXPECT_EQ(event_kind(m, crest_before, g, {0.5 * area_over_H2, 0.5}), "failure");
  EXPECT_EQ(event_kind(m, crest_before, g, {2.0 * area_over_H2, 0.5}), "slip");

  // A slide of the lower 10 rows of the front 12 columns: the top layer stays, a slip.
  State low = start;
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 12; ++j) low.particles.x_m[index(i, j)] -= 0.6 * kR;
  }
  const EventMeasure ml = measure_event(start, low, {}, {}, g);
  EXPECT_DOUBLE_EQ(ml.crest_x_m, kR);
  EXPECT_EQ(event_kind(ml, crest_before, g, {0.0, 0.5}), "slip");

  // The first slide's discs moved before: they slide again (all of them, further out) in a
  // second event, which is a remnant; its crest ignores them, and so does the state's crest.
  std::vector<std::uint8_t> before(start.particles.size(), 0);
  for (std::uint32_t id : m.left_in_place_ids) before[id] = 1;
  State again = rest;
  slide(again, 12, -1.0 * kR, -0.5 * kR);
  const EventMeasure mr = measure_event(rest, again, {}, before, g);
  EXPECT_DOUBLE_EQ(mr.remnant_area_m2, mr.detached_area_m2);
  EXPECT_EQ(event_kind(mr, crest_x_m(rest, before, g), g, {0.0, 0.5}), "remnant");
  EXPECT_DOUBLE_EQ(crest_x_m(rest, before, g), kR + 2.0 * kR * 12);
}

// A new block that carries an earlier failure's debris with it is a failure, not a remnant:
// the front 12 columns moved before; now they slide again with the 8 columns behind them, the
// crest moving back 8 strips. 12 of the 20 columns had moved (remnant fraction 0.6, above
// max_remnant_fraction 0.5), but the fresh part, 8 columns x 20 rows = 160 discs, is above a
// threshold of 120 discs: a failure. With the threshold above the fresh part (but below all
// it detached) it is the debris's event again, a remnant; without the earlier debris in it,
// below the threshold, a slip. The same from the measures in H units (event_kind_of), what a
// record keeps.
TEST(CliffEvents, ANewBlockCarryingOldDebrisIsAFailureByItsFreshPart) {
  const EventGeometry g = geometry();
  const double H2 = g.height_m * g.height_m;
  const State start = block();
  State rest = start;
  slide(rest, 12, -0.6 * kR, -0.3 * kR);
  const EventMeasure m1 = measure_event(start, rest, {}, {}, g);
  std::vector<std::uint8_t> before(start.particles.size(), 0);
  for (std::uint32_t id : m1.left_in_place_ids) before[id] = 1;
  State again = rest;
  slide(again, 20, -1.0 * kR, -0.5 * kR);
  const EventMeasure m2 = measure_event(rest, again, {}, before, g);
  EXPECT_NEAR(m2.remnant_area_m2 / m2.detached_area_m2, 0.6, 1e-12);
  const double crest_before = crest_x_m(rest, before, g);
  EXPECT_DOUBLE_EQ(m2.crest_x_m - crest_before, 8.0 * g.strip_m);
  const double disc = disc_bulk_area() / H2;  // one disc's bulk area over H^2
  EXPECT_EQ(event_kind(m2, crest_before, g, {120.0 * disc, 0.5}), "failure");
  EXPECT_EQ(event_kind(m2, crest_before, g, {200.0 * disc, 0.5}), "remnant");
  EXPECT_EQ(event_kind(m1, crest_x_m(start, {}, g), g, {300.0 * disc, 0.5}), "slip");
  // In H units: detached area 400 discs, remnant fraction 0.6, the crest 8 strips back.
  const double strip_over_H = g.strip_m / g.height_m;
  EXPECT_EQ(event_kind_of(400.0 * disc, 0.6, 8.0 * strip_over_H, strip_over_H, {120.0 * disc, 0.5}), "failure");
  EXPECT_EQ(event_kind_of(400.0 * disc, 0.6, 8.0 * strip_over_H, strip_over_H, {200.0 * disc, 0.5}), "remnant");
  // The crest short of a strip: never a failure, however much is fresh.
  EXPECT_EQ(event_kind_of(400.0 * disc, 0.6, 0.5 * strip_over_H, strip_over_H, {120.0 * disc, 0.5}), "remnant");
  EXPECT_EQ(event_kind_of(400.0 * disc, 0.0, 0.5 * strip_over_H, strip_over_H, {120.0 * disc, 0.5}), "slip");
}

// ---- The weathering fronts' kinds: scratch or wedge (detached_bonds, fronts_event_kind) -----

namespace {

constexpr double kStrip = 2.0 * kR;  // the crest's strip (geometry())

// The block with every bond holding (c_mu = 1 N/m).
State holding_block() {
  State s = block();
  s.contacts.c_mu_N_per_m.assign(s.contacts.size(), 1.0);
  return s;
}

// Ids of the discs of columns [0, cols), every row.
std::vector<std::uint32_t> columns(int cols) {
  std::vector<std::uint32_t> ids;
  for (int i = 0; i < kRows; ++i) {
    for (int j = 0; j < cols; ++j) ids.push_back(static_cast<std::uint32_t>(index(i, j)));
  }
  return ids;
}

}  // namespace

// A bonded block of 10 columns slides: one cluster of its 200 discs, all bonded, a wedge
// (the crest moved back by its 10 strips). The same cluster with the crest moved back by less
// than a strip (a bonded block low in the face, or a few discs at the toe) is a scratch: like a
// uniform failure, a wedge moves the crest.
TEST(CliffEvents, ABondedBlockThatMovedIsAWedge) {
  const State s = holding_block();
  const DetachedBonds b = detached_bonds(s, columns(10), 0.16);
  EXPECT_EQ(b.moved, 200u);
  EXPECT_NEAR(b.detached_area_m2, 200 * disc_bulk_area(), 1e-9);
  EXPECT_DOUBLE_EQ(b.bonded_fraction, 1.0);
  EXPECT_EQ(b.largest_cluster_discs, 200u);
  EXPECT_NEAR(b.largest_cluster_area_m2, 200 * disc_bulk_area(), 1e-9);
  EXPECT_EQ(fronts_event_kind(b, 20.0, 0.01, 10.0 * kStrip, kStrip), "wedge");
  EXPECT_EQ(fronts_event_kind(b, 20.0, 0.01, 0.5 * kStrip, kStrip), "scratch");
}

// The same discs from a fully weathered layer (c_mu = 0 on their bonds, bonds still intact in
// compression) but one pair: clusters of one disc and one of two, a scratch.
TEST(CliffEvents, DiscsFromADebondedLayerAreAScratch) {
  State s = holding_block();
  ContactStore& C = s.contacts;
  const std::uint32_t keep_i = static_cast<std::uint32_t>(index(5, 3)), keep_j = static_cast<std::uint32_t>(index(5, 4));
  for (std::uint32_t c = 0; c < C.size(); ++c) {
    if (s.particles.x_m[C.i[c]] < 20.0 && !(C.i[c] == keep_i && C.j[c] == keep_j)) C.c_mu_N_per_m[c] = 0.0;
  }
  const DetachedBonds b = detached_bonds(s, columns(10), 0.16);
  EXPECT_EQ(b.moved, 200u);
  EXPECT_EQ(b.largest_cluster_discs, 2u);
  EXPECT_NEAR(b.largest_cluster_area_m2, 2 * disc_bulk_area(), 1e-9);
  EXPECT_NEAR(b.bonded_fraction, 2.0 / 200.0, 1e-12);
  EXPECT_EQ(fronts_event_kind(b, 20.0, 0.01, 10.0 * kStrip, kStrip), "scratch");  // 2 discs = 1.9 m^2 < 0.01 x 20^2 = 4 m^2
  // Broken bonds hold nothing either.
  State t = holding_block();
  for (std::uint32_t c = 0; c < t.contacts.size(); ++c) t.contacts.bond[c] = static_cast<std::uint8_t>(BondState::broken_tension);
  const DetachedBonds u = detached_bonds(t, columns(10), 0.16);
  EXPECT_EQ(u.largest_cluster_discs, 1u);
  EXPECT_EQ(u.bonded_fraction, 0.0);
  EXPECT_EQ(fronts_event_kind(u, 20.0, 0.01, 10.0 * kStrip, kStrip), "scratch");
}

// Only bonds between two moved discs join a cluster: one moved column keeps its vertical bonds
// (a cluster of its 20 discs), not those to the column behind it that stayed.
TEST(CliffEvents, BondsToDiscsThatStayedJoinNoCluster) {
  const State s = holding_block();
  const DetachedBonds b = detached_bonds(s, columns(1), 0.16);
  EXPECT_EQ(b.moved, 20u);
  EXPECT_EQ(b.largest_cluster_discs, 20u);
  const double area = 20 * disc_bulk_area();  // 18.7 m^2
  EXPECT_EQ(fronts_event_kind(b, 20.0, 0.9 * area / 400.0, kStrip, kStrip), "wedge");
  EXPECT_EQ(fronts_event_kind(b, 20.0, 1.1 * area / 400.0, kStrip, kStrip), "scratch");
  EXPECT_EQ(fronts_event_kind(detached_bonds(s, {}, 0.16), 20.0, 0.01, 0.0, kStrip), "none");
}

// The surface profile's crest: at the front column while the top stands; behind the columns
// whose top three rows have gone; unmoved by a top layer that crept sideways in place.
TEST(CliffEvents, SurfaceCrestIsWhereTheTopSurfaceEnds) {
  State s = block();
  const EventGeometry g = geometry();
  EXPECT_DOUBLE_EQ(surface_crest_x_m(s, g), kR);
  State gone = s;
  for (int i = kRows - 3; i < kRows; ++i) {
    for (int j = 0; j < 10; ++j) gone.particles.y_m[index(i, j)] = -100.0;
  }
  EXPECT_DOUBLE_EQ(surface_crest_x_m(gone, g), kR + 2.0 * kR * 10);
  State crept = s;
  for (int j = 0; j < 10; ++j) crept.particles.x_m[index(kRows - 1, j)] += 0.3;
  EXPECT_DOUBLE_EQ(surface_crest_x_m(crept, g), kR + 0.3);  // the front strip's top disc, where it crept to
  // The bonded-crest reading differs: those top discs moved, a crest of unmoved discs behind them.
  std::vector<std::uint8_t> moved_before(s.particles.size(), 0);
  for (int j = 0; j < 10; ++j) moved_before[index(kRows - 1, j)] = 1;
  EXPECT_DOUBLE_EQ(crest_x_m(crept, moved_before, g), kR + 2.0 * kR * 10);
}

// A weathered top layer keeps no bonded disc (the full scene a-vx05 from its 8th event): the
// bonded crest is none (NaN) and an event's crest move is read on the surface's crest, so a
// bonded block that slid off below that layer is still a wedge. With a bonded crest before and
// after, the bonded crest's move decides, as before.
TEST(CliffEvents, WithoutABondedCrestTheKindReadsTheSurfacesCrest) {
  State s = holding_block();
  for (std::uint32_t c = 0; c < s.contacts.size(); ++c) {
    const std::uint32_t i = s.contacts.i[c], j = s.contacts.j[c];
    if (i >= static_cast<std::uint32_t>(index(kRows - 1, 0)) || j >= static_cast<std::uint32_t>(index(kRows - 1, 0)))
      s.contacts.bond[c] = static_cast<std::uint8_t>(BondState::broken_tension);  // the top row's bonds
  }
  EXPECT_TRUE(std::isnan(crest_x_m(s, {}, geometry())));
  EXPECT_DOUBLE_EQ(surface_crest_x_m(s, geometry()), kR);  // the top row is still there
  const double nan = std::nan("");
  EXPECT_DOUBLE_EQ(fronts_crest_move_m(nan, nan, kR, kR + 10.0 * kStrip), 10.0 * kStrip);
  EXPECT_DOUBLE_EQ(fronts_crest_move_m(kR, nan, kR, kR + 3.0 * kStrip), 3.0 * kStrip);
  EXPECT_DOUBLE_EQ(fronts_crest_move_m(kR, kR + kStrip, kR, kR), kStrip);
  const DetachedBonds b = detached_bonds(holding_block(), columns(10), 0.16);
  EXPECT_EQ(fronts_event_kind(b, 20.0, 0.01, fronts_crest_move_m(nan, nan, kR, kR + 10.0 * kStrip), kStrip), "wedge");
}
