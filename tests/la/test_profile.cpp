// Profiles: the straight slope, lookup of points by arc length, the chain invariants, and the
// update after a failure (continuity, toe, crest, top).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "demla/la/profile.hpp"

namespace demla::la {
namespace {

constexpr double deg = std::numbers::pi / 180.0;

TEST(Profile, VerticalAndInclinedStraightSlopes) {
  const Profile v = Profile::straight_slope(40.0, 90.0 * deg, 200.0, 300.0);
  EXPECT_EQ(v.pieces().size(), 3u);
  EXPECT_TRUE(v.is_straight());
  EXPECT_EQ(v.crest_m(), Vec2(0.0, 40.0));  // exactly vertical
  EXPECT_DOUBLE_EQ(v.face_length_m(), 40.0);
  EXPECT_DOUBLE_EQ(v.top_end_x_m(), 300.0);
  EXPECT_DOUBLE_EQ(v.front_start_x_m(), -200.0);

  const Profile s = Profile::straight_slope(10.0, 30.0 * deg, 50.0, 50.0);
  EXPECT_NEAR(s.crest_m().x(), 10.0 / std::tan(30.0 * deg), 1e-12);
  EXPECT_NEAR(s.face_length_m(), 20.0, 1e-12);
  const ProfilePoint mid = s.face_point(10.0);
  EXPECT_EQ(mid.piece, 1u);
  EXPECT_NEAR(mid.point_m.y(), 5.0, 1e-12);
}

TEST(Profile, PointLookupsClampToTheirPieces) {
  const Profile p = Profile::straight_slope(1.0, 60.0 * deg, 5.0, 5.0);
  EXPECT_EQ(p.face_point(-1.0).point_m, p.toe_m());
  EXPECT_NEAR((p.face_point(99.0).point_m - p.crest_m()).norm(), 0.0, 1e-15);
  const ProfilePoint f = p.front_point(2.0);
  EXPECT_EQ(f.piece, 0u);
  EXPECT_NEAR(f.point_m.x(), -2.0, 1e-15);
  const ProfilePoint t = p.top_point(p.crest_m().x() + 1.0);
  EXPECT_EQ(t.piece, 2u);
  EXPECT_NEAR(t.point_m.x(), p.crest_m().x() + 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(t.point_m.y(), 1.0);
}

TEST(Profile, ConstructorRejectsBrokenChains) {
  std::vector<Piece> gap{Piece::segment(Vec2(-1, 0), Vec2(0, 0)), Piece::segment(Vec2(0.1, 0), Vec2(0, 1)),
                         Piece::segment(Vec2(0, 1), Vec2(2, 1))};
  EXPECT_THROW(Profile(gap, 1), std::invalid_argument);
  std::vector<Piece> sloped_top{Piece::segment(Vec2(-1, 0), Vec2(0, 0)), Piece::segment(Vec2(0, 0), Vec2(0, 1)),
                                Piece::segment(Vec2(0, 1), Vec2(2, 1.5))};
  EXPECT_THROW(Profile(sloped_top, 1), std::invalid_argument);
  std::vector<Piece> ok{Piece::segment(Vec2(-1, 0), Vec2(0, 0)), Piece::segment(Vec2(0, 0), Vec2(0, 1)),
                        Piece::segment(Vec2(0, 1), Vec2(2, 1))};
  EXPECT_THROW(Profile(ok, 0), std::invalid_argument);
  EXPECT_THROW(Profile(ok, 2), std::invalid_argument);
  EXPECT_NO_THROW(Profile(ok, 1));
  EXPECT_THROW(Profile::straight_slope(-1.0, 1.0, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(Profile::straight_slope(1.0, 0.0, 1.0, 1.0), std::invalid_argument);
}

// The spiral through the toe of a vertical cliff reaching the top at x = 18.49 m.
LogSpiral toe_spiral(const Vec2& lower, double x_top, double span) {
  return LogSpiral::through(Vec2(x_top, 40.0), lower, span, std::tan(34.0 * deg));
}

TEST(Profile, BlockRemovalAtTheToeReplacesTheFace) {
  const Profile p = Profile::straight_slope(40.0, 90.0 * deg, 200.0, 300.0);
  const ProfilePoint toe = p.face_point(0.0);
  const LogSpiral s = toe_spiral(toe.point_m, 18.49, 0.3587);
  const ProfilePoint upper = p.top_point(18.49);
  const Profile q = p.with_block_removed(toe, s, s.theta0_rad, s.theta0_rad + 0.3587, upper);
  ASSERT_EQ(q.pieces().size(), 3u);
  EXPECT_EQ(q.toe_piece(), 1u);
  EXPECT_EQ(q.pieces()[1].kind, Piece::Kind::arc);
  EXPECT_FALSE(q.is_straight());
  EXPECT_NEAR(q.crest_m().x(), 18.49, 1e-12);
  EXPECT_EQ(q.toe_m(), Vec2(0.0, 0.0));
  EXPECT_DOUBLE_EQ(q.top_end_x_m(), 300.0);
  EXPECT_NEAR(q.face_length_m(), std::abs(s.arc_length_m(s.theta0_rad, s.theta0_rad + 0.3587)), 1e-9);
}

TEST(Profile, BlockRemovalHigherUpKeepsTheLowerFace) {
  const Profile p = Profile::straight_slope(40.0, 90.0 * deg, 200.0, 300.0);
  const ProfilePoint b = p.face_point(10.0);
  const LogSpiral s = toe_spiral(b.point_m, 14.0, 0.35);
  const Profile q = p.with_block_removed(b, s, s.theta0_rad, s.theta0_rad + 0.35, p.top_point(14.0));
  ASSERT_EQ(q.pieces().size(), 4u);
  EXPECT_EQ(q.pieces()[1].kind, Piece::Kind::segment);
  EXPECT_NEAR(q.pieces()[1].end_m.y(), 10.0, 1e-12);
  EXPECT_EQ(q.pieces()[2].kind, Piece::Kind::arc);
  // Cutting again on the arc keeps the arc's lower part.
  const ProfilePoint on_arc = q.face_point(10.0 + 0.5 * q.pieces()[2].length_m());
  ASSERT_EQ(on_arc.piece, 2u);
  const LogSpiral s2 = toe_spiral(on_arc.point_m, 20.0, 0.4);
  const Profile r = q.with_block_removed(on_arc, s2, s2.theta0_rad, s2.theta0_rad + 0.4, q.top_point(20.0));
  ASSERT_EQ(r.pieces().size(), 5u);
  EXPECT_NEAR(r.pieces()[2].length_m(), 0.5 * q.pieces()[2].length_m(), 1e-9);
  EXPECT_NEAR(r.crest_m().x(), 20.0, 1e-12);
}

TEST(Profile, BlockRemovalInFrontOfTheToeMovesTheToe) {
  const Profile p = Profile::straight_slope(10.0, 30.0 * deg, 50.0, 50.0);
  const ProfilePoint b = p.front_point(3.0);
  const LogSpiral s = LogSpiral::through(Vec2(p.crest_m().x() + 5.0, 10.0), b.point_m, 1.5, 0.0);
  const Profile q = p.with_block_removed(b, s, s.theta0_rad, s.theta0_rad + 1.5, p.top_point(p.crest_m().x() + 5.0));
  EXPECT_EQ(q.toe_piece(), 1u);
  EXPECT_NEAR(q.toe_m().x(), -3.0, 1e-12);
  EXPECT_EQ(q.pieces()[1].kind, Piece::Kind::arc);
}

TEST(Profile, SampleFollowsTheArcs) {
  const Profile p = Profile::straight_slope(40.0, 90.0 * deg, 200.0, 300.0);
  const ProfilePoint toe = p.face_point(0.0);
  const LogSpiral s = toe_spiral(toe.point_m, 18.49, 0.3587);
  const Profile q = p.with_block_removed(toe, s, s.theta0_rad, s.theta0_rad + 0.3587, p.top_point(18.49));
  const auto pts = q.sample(0.01);
  EXPECT_GT(pts.size(), 36u);
  for (const Vec2& v : pts) {
    if (v.y() > 1e-9 && v.y() < 40.0 - 1e-9) {
      const double th = -std::atan2(v.y() - s.centre_m.y(), v.x() - s.centre_m.x());
      EXPECT_NEAR((v - s.centre_m).norm(), s.radius_m(th), 1e-9);
    }
  }
}

}  // namespace
}  // namespace demla::la
