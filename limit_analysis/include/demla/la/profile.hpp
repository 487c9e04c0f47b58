#pragma once
// The current surface of a slope as a chain of exact pieces (segments and log-spiral arcs):
// the front ground (horizontal, y = 0) up to the toe, the face from the toe to the crest
// (straight at first, then the arcs left by successive failures), and the horizontal top
// from the crest backwards. Soil lies on the right of the direction of travel (below the
// ground and the top, behind the face).
//
// Invariants (checked by the constructor): at least three pieces; consecutive pieces share
// their end points; the first piece is the front ground segment and ends at the toe; the last
// piece is the top segment (horizontal, y = height) and starts at the crest.
#include <cstddef>
#include <vector>

#include "demla/la/geometry.hpp"

namespace demla::la {

// A point on the profile: which piece, the parameter on it, and its coordinates.
struct ProfilePoint {
  std::size_t piece = 0;
  double param = 0.0;
  Vec2 point_m{0.0, 0.0};
};

class Profile {
 public:
  // A straight slope of height_m and face angle beta_rad in (0, pi/2] with its toe at the
  // origin; the front ground reaches front_m in front of the toe and the top back_m behind the
  // crest (both far enough for every mechanism searched).
  static Profile straight_slope(double height_m, double beta_rad, double front_m, double back_m);

  // toe_piece: index of the first face piece (the pieces before it are the front ground).
  Profile(std::vector<Piece> pieces, std::size_t toe_piece);

  const std::vector<Piece>& pieces() const { return pieces_; }
  std::size_t toe_piece() const { return toe_piece_; }
  std::size_t top_piece() const { return pieces_.size() - 1; }
  Vec2 toe_m() const { return pieces_[toe_piece_].start_m; }
  Vec2 crest_m() const { return pieces_.back().start_m; }
  double height_m() const { return pieces_.back().start_m.y(); }
  double top_end_x_m() const { return pieces_.back().end_m.x(); }
  double front_start_x_m() const { return pieces_.front().start_m.x(); }
  // True while the face is the original single straight segment.
  bool is_straight() const { return top_piece() - toe_piece_ == 1 && pieces_[toe_piece_].kind == Piece::Kind::segment; }

  // Arc length of the face, toe to crest.
  double face_length_m() const;
  // The point of the face at an arc length from the toe (clamped to [0, face length]).
  ProfilePoint face_point(double length_from_toe_m) const;
  // The point of the front ground at a distance in front of the toe (clamped).
  ProfilePoint front_point(double distance_in_front_m) const;
  // The point of the top at abscissa x_m (clamped to the top piece).
  ProfilePoint top_point(double x_m) const;

  // The profile left when the block between `lower` (on the front ground or the face),
  // the spiral from angle thetah_rad (at lower) to theta0_rad (at upper) and `upper` (on the
  // top) is removed: the chain up to lower, the spiral arc, the top from upper on.
  Profile with_block_removed(const ProfilePoint& lower, const LogSpiral& spiral, double theta0_rad,
                             double thetah_rad, const ProfilePoint& upper) const;
  // The same for a block behind which a vertical crack ran (mechanism.hpp): the spiral from
  // thetah_rad up to the crack's tip at theta_tip_rad, the crack's face from the tip straight up
  // to `mouth` (on the top: the new crest), the top from there on.
  Profile with_cracked_block_removed(const ProfilePoint& lower, const LogSpiral& spiral, double theta_tip_rad,
                                     double thetah_rad, const Vec2& tip_m, const ProfilePoint& mouth) const;

  // The same profile with every length multiplied by factor > 0 (arc parameters, which are
  // angles, are unchanged).
  Profile scaled(double factor) const;

  // Points along the chain for plotting (arcs sampled every max_angle_step_rad); the exact
  // pieces are what every computation uses.
  std::vector<Vec2> sample(double max_angle_step_rad = 0.01) const;

 private:
  std::vector<Piece> pieces_;
  std::size_t toe_piece_ = 1;
  std::vector<double> face_cumulative_m_;  // arc length from the toe to the end of each face piece
};

}  // namespace demla::la
