// Profile construction, lookup of points by arc length, and the update after a failure.
#include "demla/la/profile.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <numbers>
#include <string>

namespace demla::la {
namespace {

// Pieces shorter than this fraction of the height are dropped when a profile is cut.
constexpr double min_piece_over_height = 1e-12;

}  // namespace

Profile Profile::straight_slope(double height_m, double beta_rad, double front_m, double back_m) {
  if (!(height_m > 0.0) || !std::isfinite(height_m)) throw std::invalid_argument("straight_slope: height_m must be > 0");
  if (!(beta_rad > 0.0 && beta_rad <= 0.5 * std::numbers::pi + 1e-15))
    throw std::invalid_argument("straight_slope: beta_rad must be in (0, pi/2]");
  if (!(front_m > 0.0) || !(back_m > 0.0)) throw std::invalid_argument("straight_slope: front_m and back_m must be > 0");
  // cos(pi/2) is 6e-17, not 0: a vertical face gets an exactly vertical segment.
  const double run = beta_rad >= 0.5 * std::numbers::pi ? 0.0 : height_m / std::tan(beta_rad);
  const Vec2 toe(0.0, 0.0);
  const Vec2 crest(run, height_m);
  std::vector<Piece> pieces{Piece::segment(Vec2(-front_m, 0.0), toe), Piece::segment(toe, crest),
                            Piece::segment(crest, Vec2(run + back_m, height_m))};
  return Profile(std::move(pieces), 1);
}

Profile::Profile(std::vector<Piece> pieces, std::size_t toe_piece) : pieces_(std::move(pieces)), toe_piece_(toe_piece) {
  if (pieces_.size() < 3) throw std::invalid_argument("Profile: needs at least 3 pieces (front, face, top)");
  if (toe_piece_ < 1 || toe_piece_ >= pieces_.size() - 1)
    throw std::invalid_argument("Profile: toe_piece must index a face piece");
  const double h = pieces_.back().start_m.y();
  if (!(h > 0.0)) throw std::invalid_argument("Profile: the top must be above the front ground");
  const double tol = 1e-9 * h;
  for (std::size_t i = 0; i + 1 < pieces_.size(); ++i) {
    if ((pieces_[i].end_m - pieces_[i + 1].start_m).norm() > tol)
      throw std::invalid_argument("Profile: pieces " + std::to_string(i) + " and " + std::to_string(i + 1) +
                                  " do not meet");
  }
  const Piece& top = pieces_.back();
  if (top.kind != Piece::Kind::segment || std::abs(top.end_m.y() - h) > tol || !(top.end_m.x() > top.start_m.x()))
    throw std::invalid_argument("Profile: the last piece must be the horizontal top, running backwards");
  for (std::size_t i = 0; i < toe_piece_; ++i) {
    const Piece& p = pieces_[i];
    if (p.kind != Piece::Kind::segment || std::abs(p.start_m.y()) > tol || std::abs(p.end_m.y()) > tol)
      throw std::invalid_argument("Profile: the front ground must be horizontal segments at y = 0");
  }
  double acc = 0.0;
  face_cumulative_m_.clear();
  for (std::size_t i = toe_piece_; i < pieces_.size() - 1; ++i) {
    acc += pieces_[i].length_m();
    face_cumulative_m_.push_back(acc);
  }
}

double Profile::face_length_m() const { return face_cumulative_m_.empty() ? 0.0 : face_cumulative_m_.back(); }

ProfilePoint Profile::face_point(double length_from_toe_m) const {
  const double l = std::clamp(length_from_toe_m, 0.0, face_length_m());
  const auto it = std::lower_bound(face_cumulative_m_.begin(), face_cumulative_m_.end(), l);
  const std::size_t k = static_cast<std::size_t>(std::min<std::ptrdiff_t>(
      it - face_cumulative_m_.begin(), static_cast<std::ptrdiff_t>(face_cumulative_m_.size()) - 1));
  const double before = k == 0 ? 0.0 : face_cumulative_m_[k - 1];
  const std::size_t index = toe_piece_ + k;
  const Piece& p = pieces_[index];
  ProfilePoint out;
  out.piece = index;
  if (l <= before) {
    out.param = p.start_param();
    out.point_m = p.start_m;
  } else if (l >= face_cumulative_m_[k]) {
    out.param = p.end_param();
    out.point_m = p.end_m;
  } else {
    out.param = p.param_at_length(l - before);
    out.point_m = p.point_m(out.param);
  }
  return out;
}

ProfilePoint Profile::front_point(double distance_in_front_m) const {
  // Walk back from the toe over the front-ground segments.
  double remaining = std::max(0.0, distance_in_front_m);
  for (std::size_t i = toe_piece_; i-- > 0;) {
    const Piece& p = pieces_[i];
    const double len = p.length_m();
    if (remaining <= len || i == 0) {
      const double t = len > 0.0 ? std::clamp(1.0 - remaining / len, 0.0, 1.0) : 0.0;
      return {i, t, p.point_m(t)};
    }
    remaining -= len;
  }
  return {0, 0.0, pieces_.front().start_m};
}

ProfilePoint Profile::top_point(double x_m) const {
  const Piece& top = pieces_.back();
  const double t = std::clamp((x_m - top.start_m.x()) / (top.end_m.x() - top.start_m.x()), 0.0, 1.0);
  return {pieces_.size() - 1, t, top.point_m(t)};
}

Profile Profile::with_block_removed(const ProfilePoint& lower, const LogSpiral& spiral, double theta0_rad,
                                    double thetah_rad, const ProfilePoint& upper) const {
  if (lower.piece >= pieces_.size() - 1 || upper.piece != pieces_.size() - 1)
    throw std::invalid_argument("with_block_removed: the lower exit must be before the top, the upper on the top");
  const double min_len = min_piece_over_height * height_m();
  std::vector<Piece> out;
  out.reserve(lower.piece + 3);
  for (std::size_t i = 0; i < lower.piece; ++i) out.push_back(pieces_[i]);
  // The piece holding the lower exit, cut there.
  const Piece& cut = pieces_[lower.piece];
  Piece head = cut;
  if (cut.kind == Piece::Kind::segment) {
    head.end_m = lower.point_m;
  } else {
    head.theta_end_rad = lower.param;
    head.end_m = cut.spiral.point_m(lower.param);
  }
  std::size_t toe = toe_piece_;
  if (head.length_m() > min_len || out.empty()) out.push_back(head);
  // A lower exit on the front ground makes the new arc the first face piece.
  if (lower.piece < toe_piece_) toe = out.size();
  // The new face arc, from the lower exit (thetah) up to the upper exit (theta0); its ends
  // are snapped onto the neighbours so the chain stays continuous to the last bit.
  Piece arc = Piece::arc(spiral, thetah_rad, theta0_rad);
  arc.start_m = out.back().end_m;
  arc.end_m = upper.point_m;
  out.push_back(arc);
  out.push_back(Piece::segment(upper.point_m, pieces_.back().end_m));
  // A lower exit at the toe removes the whole face: the arc is then the first face piece.
  return Profile(std::move(out), std::min(toe, out.size() - 2));
}

Profile Profile::with_cracked_block_removed(const ProfilePoint& lower, const LogSpiral& spiral, double theta_tip_rad,
                                            double thetah_rad, const Vec2& tip_m, const ProfilePoint& mouth) const {
  if (mouth.piece != pieces_.size() - 1)
    throw std::invalid_argument("with_cracked_block_removed: the crack's mouth must be on the top");
  // The block removed up to the mouth, as if the spiral reached it; then the arc ends at the
  // tip and the crack's face rises from there (a crack shorter than the shortest piece kept is
  // left out: the arc is snapped onto the mouth).
  Profile p = with_block_removed(lower, spiral, theta_tip_rad, thetah_rad, mouth);
  const double min_len = min_piece_over_height * height_m();
  if ((mouth.point_m - tip_m).norm() <= min_len) return p;
  std::vector<Piece> out = p.pieces();
  Piece& arc = out[out.size() - 2];
  arc.end_m = tip_m;
  out.insert(out.end() - 1, Piece::segment(tip_m, mouth.point_m));
  return Profile(std::move(out), p.toe_piece());
}

Profile Profile::scaled(double factor) const {
  std::vector<Piece> out = pieces_;
  for (Piece& p : out) {
    p.start_m *= factor;
    p.end_m *= factor;
    p.spiral.centre_m *= factor;
    p.spiral.r0_m *= factor;
  }
  return Profile(std::move(out), toe_piece_);
}

std::vector<Vec2> Profile::sample(double max_angle_step_rad) const {
  std::vector<Vec2> pts;
  pts.push_back(pieces_.front().start_m);
  for (const Piece& p : pieces_) {
    if (p.kind == Piece::Kind::arc) {
      const double span = p.theta_end_rad - p.theta_start_rad;
      const int n = std::max(1, static_cast<int>(std::ceil(std::abs(span) / max_angle_step_rad)));
      for (int i = 1; i < n; ++i) pts.push_back(p.spiral.point_m(p.theta_start_rad + span * i / n));
    }
    pts.push_back(p.end_m);
  }
  return pts;
}

}  // namespace demla::la
