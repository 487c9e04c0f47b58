// Crossing tests of a spiral against segments and older arcs: constructed cases (two
// crossings between the ends of a piece, ends lying on the piece, near misses) and random
// configurations checked against a brute-force polyline intersection.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "intersect.hpp"

namespace demla::la::detail {
namespace {

LogSpiral spiral(const Vec2& c, double r0, double t0, double a) {
  LogSpiral s;
  s.centre_m = c;
  s.r0_m = r0;
  s.theta0_rad = t0;
  s.tan_phi = a;
  return s;
}

bool segments_cross(const Vec2& p1, const Vec2& p2, const Vec2& q1, const Vec2& q2) {
  const double d1 = cross(p2 - p1, q1 - p1);
  const double d2 = cross(p2 - p1, q2 - p1);
  const double d3 = cross(q2 - q1, p1 - q1);
  const double d4 = cross(q2 - q1, p2 - q1);
  return ((d1 < 0) != (d2 < 0)) && ((d3 < 0) != (d4 < 0));
}

std::vector<Vec2> polyline(const LogSpiral& s, double a, double b, int n) {
  std::vector<Vec2> pts;
  for (int i = 0; i <= n; ++i) pts.push_back(s.point_m(a + (b - a) * i / n));
  return pts;
}

TEST(Intersect, SpiralBoxContainsDenseSamplesTightly) {
  const LogSpiral s = spiral(Vec2(1, 2), 3.0, 0.2, 0.5);
  const Box b = spiral_box(s, -0.5, 2.6);
  Box dense{1e300, -1e300, 1e300, -1e300};
  for (const Vec2& p : polyline(s, -0.5, 2.6, 20000)) {
    dense.x_min = std::min(dense.x_min, p.x());
    dense.x_max = std::max(dense.x_max, p.x());
    dense.y_min = std::min(dense.y_min, p.y());
    dense.y_max = std::max(dense.y_max, p.y());
  }
  EXPECT_NEAR(b.x_min, dense.x_min, 1e-6);
  EXPECT_NEAR(b.x_max, dense.x_max, 1e-6);
  EXPECT_NEAR(b.y_min, dense.y_min, 1e-6);
  EXPECT_NEAR(b.y_max, dense.y_max, 1e-6);
  EXPECT_LE(b.x_min, dense.x_min);
  EXPECT_GE(b.y_max, dense.y_max);
}

TEST(Intersect, LineRootsFindsBothCrossingsOfAChord) {
  const LogSpiral s = spiral(Vec2(0, 0), 1.0, 0.0, 0.6745);
  const Vec2 p1 = s.point_m(0.5);
  const Vec2 p2 = s.point_m(1.7);
  const Vec2 d = p2 - p1;
  double roots[2];
  const int n = line_roots(s, 0.1, 2.2, Vec2(-d.y(), d.x()), p1, roots);
  ASSERT_EQ(n, 2);
  EXPECT_NEAR(std::min(roots[0], roots[1]), 0.5, 1e-12);
  EXPECT_NEAR(std::max(roots[0], roots[1]), 1.7, 1e-12);
}

TEST(Intersect, SegmentBetweenTwoPointsOfTheArcIsCrossedAlthoughItsEndsAreOutside) {
  // The segment's ends both lie beyond the spiral (radially outside), yet the arc dips through
  // it between them: a vertex test alone would call this inside.
  const LogSpiral s = spiral(Vec2(0, 0), 1.0, 0.0, 0.3);
  const Vec2 p1 = s.point_m(0.6);
  const Vec2 p2 = s.point_m(1.4);
  const Vec2 a = p1 + 0.3 * (p1 - p2);  // extend the chord beyond both crossings
  const Vec2 b = p2 + 0.3 * (p2 - p1);
  EXPECT_TRUE(spiral_crosses_segment(s, 0.2, 2.0, a, b));
  // The same chord shortened to lie strictly between the crossings: inside the spiral, no crossing.
  EXPECT_FALSE(spiral_crosses_segment(s, 0.2, 2.0, p1 + 0.1 * (p2 - p1), p2 - 0.1 * (p2 - p1)));
  // A parallel line pushed outwards misses.
  const Vec2 out = 0.5 * (p1 + p2).normalized();
  EXPECT_FALSE(spiral_crosses_segment(s, 0.2, 2.0, a + out, b + out));
}

TEST(Intersect, ArcEndsOnTheSegmentAreNotCrossings) {
  const LogSpiral s = spiral(Vec2(0, 0), 1.0, 0.0, 0.6745);
  const Vec2 p1 = s.point_m(0.5);
  const Vec2 p2 = s.point_m(1.7);
  // The arc from 0.5 (on the segment) to 1.2: only its own end touches the segment.
  EXPECT_FALSE(spiral_crosses_segment(s, 0.5, 1.2, p1 - (p2 - p1), p1 + 0.2 * (p2 - p1)));
  // Arc from 0.5 to 1.9 crosses the chord again at 1.7.
  EXPECT_TRUE(spiral_crosses_segment(s, 0.5, 1.9, p1, p2 + 0.1 * (p2 - p1)));
  // Arc 0.5 -> 1.7 with both ends on the segment, nothing in between.
  EXPECT_FALSE(spiral_crosses_segment(s, 0.5, 1.7, p1 - 0.1 * (p2 - p1), p2 + 0.1 * (p2 - p1)));
}

TEST(Intersect, OlderArcDippingBetweenItsEndsIsDetected) {
  // New spiral about the origin; an older arc about a different centre whose two ends are both
  // outside the new spiral but whose middle bulges across it.
  const LogSpiral s = spiral(Vec2(0, 0), 1.0, 0.0, 0.4);
  const LogSpiral old = spiral(Vec2(-0.3, 0.9), 1.55, 0.5, 0.6745);
  const double sa = 0.55;
  const double sb = 1.45;
  // Both ends of the old arc farther from the origin than the new spiral at their angle.
  for (double sig : {sa, sb}) {
    const Vec2 p = old.point_m(sig);
    const double th = -std::atan2(p.y(), p.x());
    ASSERT_GT(p.norm(), s.radius_m(th));
  }
  const auto a_new = polyline(s, 0.05, 2.0, 1500);
  const auto a_old = polyline(old, sa, sb, 1500);
  bool brute = false;
  for (std::size_t i = 0; i + 1 < a_new.size() && !brute; ++i)
    for (std::size_t j = 0; j + 1 < a_old.size() && !brute; ++j)
      brute = segments_cross(a_new[i], a_new[i + 1], a_old[j], a_old[j + 1]);
  ASSERT_TRUE(brute) << "construction does not cross";
  EXPECT_TRUE(spiral_crosses_arc(s, 0.05, 2.0, old, sa, sb));
  EXPECT_TRUE(spiral_crosses_arc(s, 0.05, 2.0, old, sb, sa));  // either order
}

TEST(Intersect, ArcEndingOnAnOlderArcIsNotACrossing) {
  const LogSpiral old = spiral(Vec2(-0.5, 1.2), 1.6, 0.6, 0.6745);
  const Vec2 b = old.point_m(1.2);  // the new spiral's lower exit, on the old arc
  const Vec2 a(1.4, 0.9);
  // A spiral through a and b that lies beyond the old arc (deeper): span chosen large enough.
  const LogSpiral s = LogSpiral::through(a, b, 0.9, 0.6745);
  // Brute force away from the shared end: the construction touches the old arc only at b.
  const auto a_new = polyline(s, s.theta0_rad, s.theta0_rad + 0.9 - 1e-3, 1500);
  const auto a_old = polyline(old, 0.6, 1.6, 1500);
  for (std::size_t i = 0; i + 1 < a_new.size(); ++i)
    for (std::size_t j = 0; j + 1 < a_old.size(); ++j)
      ASSERT_FALSE(segments_cross(a_new[i], a_new[i + 1], a_old[j], a_old[j + 1])) << "construction crosses";
  EXPECT_FALSE(spiral_crosses_arc(s, s.theta0_rad, s.theta0_rad + 0.9, old, 0.6, 1.6));
  // Continued past b, the spiral goes on through the old arc: that is a crossing.
  EXPECT_TRUE(spiral_crosses_arc(s, s.theta0_rad, s.theta0_rad + 1.3, old, 0.6, 1.6));
}

// Brute-force verdict on two polylines: whether any two segments cross, and the smallest
// distance between every 4th vertex of each (to skip grazing pairs the polylines cannot
// decide). Segments are tested only where the bounding boxes of their 16-segment chunks
// overlap: exact pruning (segments in disjoint boxes cannot cross), which keeps the test
// fast under the sanitizers.
struct BruteVerdict {
  bool cross = false;
  double min_distance = 1e300;
};

BruteVerdict brute_force(const std::vector<Vec2>& pa, const std::vector<Vec2>& pb) {
  constexpr std::size_t kChunk = 16;
  auto chunk_boxes = [](const std::vector<Vec2>& p) {
    std::vector<Box> boxes;
    for (std::size_t i = 0; i + 1 < p.size(); i += kChunk) {
      Box b{1e300, -1e300, 1e300, -1e300};
      for (std::size_t k = i; k <= std::min(i + kChunk, p.size() - 1); ++k) {
        b.x_min = std::min(b.x_min, p[k].x());
        b.x_max = std::max(b.x_max, p[k].x());
        b.y_min = std::min(b.y_min, p[k].y());
        b.y_max = std::max(b.y_max, p[k].y());
      }
      boxes.push_back(b);
    }
    return boxes;
  };
  const std::vector<Box> ba = chunk_boxes(pa), bb = chunk_boxes(pb);
  BruteVerdict v;
  for (std::size_t ca = 0; ca < ba.size() && !v.cross; ++ca) {
    for (std::size_t cb = 0; cb < bb.size() && !v.cross; ++cb) {
      if (!ba[ca].overlaps(bb[cb], 0.0)) continue;
      for (std::size_t i = ca * kChunk; i < std::min((ca + 1) * kChunk, pa.size() - 1) && !v.cross; ++i) {
        for (std::size_t j = cb * kChunk; j < std::min((cb + 1) * kChunk, pb.size() - 1); ++j) {
          if (segments_cross(pa[i], pa[i + 1], pb[j], pb[j + 1])) {
            v.cross = true;
            break;
          }
        }
      }
    }
  }
  for (std::size_t i = 0; i + 1 < pa.size(); i += 4) {
    for (std::size_t j = 0; j + 1 < pb.size(); j += 4) v.min_distance = std::min(v.min_distance, (pa[i] - pb[j]).norm());
  }
  return v;
}

// Random pairs (new spiral, older arc) checked against the brute-force verdict. With
// one_growth_rate both arcs share tan phi (as all arcs of one failure sequence do: the exact
// monotone-piece path); otherwise the growth rates differ.
void check_random_arc_pairs(unsigned seed, bool one_growth_rate) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0;
  int crossings = 0;
  for (int trial = 0; trial < 300; ++trial) {
    double a = 0.0;
    LogSpiral s;
    if (one_growth_rate) {
      a = trial % 3 == 0 ? 0.0 : u(rng) * 0.9;
      s = spiral(Vec2(0, 0), 1.0, u(rng) * 0.5, a);
    } else {
      s = spiral(Vec2(0, 0), 1.0, u(rng) * 0.5, u(rng) * 0.8);
    }
    const double t0 = s.theta0_rad;
    const double t1 = t0 + 0.2 + 2.0 * u(rng);
    const LogSpiral old =
        one_growth_rate
            ? spiral(Vec2(-1.0 + 2.0 * u(rng), -0.5 + 2.0 * u(rng)), 0.5 + 1.5 * u(rng), u(rng) * 2.0, a)
            : spiral(Vec2(-1.0 + 2.0 * u(rng), -0.5 + 2.0 * u(rng)), 0.5 + 1.5 * u(rng), u(rng) * 2.0,
                     u(rng) * 0.8);
    const double sa = old.theta0_rad - 1.0 + 2.0 * u(rng);
    const double sb = sa + 0.2 + 2.5 * u(rng);
    const BruteVerdict brute = brute_force(polyline(s, t0, t1, 600), polyline(old, sa, sb, 600));
    // Skip grazing cases the polylines cannot decide.
    if (!brute.cross && brute.min_distance < 1e-3) continue;
    ++checked;
    crossings += brute.cross ? 1 : 0;
    EXPECT_EQ(spiral_crosses_arc(s, t0, t1, old, sa, sb), brute.cross) << "trial " << trial;
  }
  EXPECT_GT(checked, 200);
  // Both verdicts are exercised (about 24 crossings among 250 decided pairs with seed 12345).
  EXPECT_GT(crossings, 15);
  EXPECT_LT(crossings, checked - 15);
}

TEST(Intersect, RandomArcPairsAgreeWithBruteForce) { check_random_arc_pairs(12345, false); }

TEST(Intersect, RandomArcPairsWithOneGrowthRateAgreeWithBruteForce) { check_random_arc_pairs(2024, true); }

TEST(Intersect, NearlyTangentArrivalOnAnOlderArcIsNotACrossing) {
  // A new spiral that ends on an older arc almost tangentially (F ~ distance^2 near the end):
  // a sign search by Lipschitz bounds alone cannot certify this; the exact path must.
  const double a = std::tan(34.0 * std::numbers::pi / 180.0);
  const LogSpiral old = spiral(Vec2(-0.4, 1.3), 1.5, 0.7, a);
  const double sb = 1.4;
  const Vec2 b = old.point_m(sb);
  // Spirals through b and an upper point, slightly deeper than the old arc near b.
  for (double span : {0.55, 0.6, 0.7}) {
    const Vec2 up = old.point_m(0.75) + Vec2(0.02, 0.0);
    const LogSpiral s = LogSpiral::through(up, b, span, a);
    const auto pa = polyline(s, s.theta0_rad, s.theta0_rad + span * (1 - 1e-4), 2000);
    const auto pb = polyline(old, 0.7, 1.6, 2000);
    bool brute = false;
    for (std::size_t i = 0; i + 1 < pa.size() && !brute; ++i)
      for (std::size_t j = 0; j + 1 < pb.size() && !brute; ++j) brute = segments_cross(pa[i], pa[i + 1], pb[j], pb[j + 1]);
    EXPECT_EQ(spiral_crosses_arc(s, s.theta0_rad, s.theta0_rad + span, old, 0.7, 1.6), brute) << span;
  }
}

TEST(Intersect, RandomSegmentsAgreeWithBruteForce) {
  std::mt19937 rng(777);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  int checked = 0;
  int crossings = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const LogSpiral s = spiral(Vec2(0, 0), 1.0, 0.3, 0.5 + 0.4 * u(rng));
    const double t1 = 0.3 + 0.2 + (u(rng) + 1.5);
    const Vec2 a(u(rng), u(rng));
    const Vec2 b(u(rng), u(rng));
    const auto pa = polyline(s, 0.3, t1, 4000);
    bool brute = false;
    double min_d = 1e300;
    for (std::size_t i = 0; i + 1 < pa.size(); ++i) {
      if (!brute) brute = segments_cross(pa[i], pa[i + 1], a, b);
      const Vec2 ab = b - a;
      const double t = std::clamp((pa[i] - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      min_d = std::min(min_d, (a + t * ab - pa[i]).norm());
    }
    if (!brute && min_d < 1e-4) continue;
    ++checked;
    crossings += brute ? 1 : 0;
    EXPECT_EQ(spiral_crosses_segment(s, 0.3, t1, a, b), brute) << "trial " << trial;
  }
  EXPECT_GT(checked, 300);
  EXPECT_GT(crossings, 30);  // about 45 with this seed
}

}  // namespace
}  // namespace demla::la::detail
