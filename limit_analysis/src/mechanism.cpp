// Building and evaluating one trial mechanism: the spiral through the two exits, the
// admissibility checks (cheapest first) and the exact block integrals.
#include "demla/la/mechanism.hpp"

#include <boost/math/tools/roots.hpp>

#include <cmath>
#include <cstdint>
#include <numbers>

#include "intersect.hpp"
#include "moments.hpp"

namespace demla::la {
namespace {

constexpr double two_pi = 2.0 * std::numbers::pi;

// Clockwise angle from u to v, in [0, 2 pi).
double clockwise_angle(const Vec2& u, const Vec2& v) {
  double a = std::atan2(-cross(u, v), u.dot(v));
  if (a < 0.0) a += two_pi;
  return a;
}

// Does direction v, leaving the profile point pt, point into the soil (right of the chain)?
bool points_into_soil(const Profile& profile, const ProfilePoint& pt, const Vec2& v) {
  const auto& pieces = profile.pieces();
  const Piece& p = pieces[pt.piece];
  const double span = std::abs(p.end_param() - p.start_param());
  const double eps = 1e-12 * (1.0 + span);
  const bool at_start = std::abs(pt.param - p.start_param()) <= eps && pt.piece > 0;
  const bool at_end = std::abs(pt.param - p.end_param()) <= eps && pt.piece + 1 < pieces.size();
  constexpr double margin = 1e-12;  // directions along the profile itself are not "into"
  if (!at_start && !at_end) return cross(p.direction(pt.param), v) < -margin * v.norm();
  // At a vertex: the soil is the wedge swept clockwise from the outgoing direction to the
  // reverse of the incoming one.
  const Piece& before = at_start ? pieces[pt.piece - 1] : p;
  const Piece& after = at_start ? p : pieces[pt.piece + 1];
  const Vec2 t_in = before.direction(before.end_param());
  const Vec2 t_out = after.direction(after.start_param());
  const double wedge = clockwise_angle(t_out, -t_in);
  const double ang = clockwise_angle(t_out, v.normalized());
  return ang > margin && ang < wedge - margin;
}

}  // namespace

std::string_view to_string(Admissibility a) {
  switch (a) {
    case Admissibility::admissible: return "admissible";
    case Admissibility::bad_geometry: return "bad_geometry";
    case Admissibility::not_into_soil_at_top: return "not_into_soil_at_top";
    case Admissibility::not_from_soil_at_exit: return "not_from_soil_at_exit";
    case Admissibility::non_positive_area: return "non_positive_area";
    case Admissibility::non_positive_work: return "non_positive_work";
    case Admissibility::crosses_profile: return "crosses_profile";
    case Admissibility::below_toe_level: return "below_toe_level";
    case Admissibility::crack_too_deep: return "crack_too_deep";
    case Admissibility::crack_not_behind_crest: return "crack_not_behind_crest";
    case Admissibility::crack_closes: return "crack_closes";
  }
  return "unknown";
}

Mechanism scaled(const Mechanism& m, double f) {
  Mechanism out = m;
  out.spiral.centre_m *= f;
  out.spiral.r0_m *= f;
  out.lower_exit.point_m *= f;
  out.upper_exit.point_m *= f;
  out.area_m2 *= f * f;
  out.first_moment_m3 *= f * f * f;
  out.vertical_moment_m3 *= f * f * f;
  out.work_moment_m3 *= f * f * f;
  out.dissipation_m2 *= f * f;
  out.c_over_gamma_m *= f;
  out.crack_depth_m *= f;
  out.crack_tip_m *= f;
  out.crack_mouth_m *= f;
  out.crack_opening_m2 *= f * f;
  out.crack_dissipation_m2 *= f * f;
  out.crack_cutoff_work_m3 *= f * f * f;
  return out;
}

namespace {

// The spiral of a trial through its two exits, into m (exits, spiral, angles): the lower exit
// before the top and at the toe level or higher, the upper one strictly behind the crest, a
// finite spiral. admissible when placed (the other checks come after); shared by the intact and
// the cracked mechanism.
Admissibility place_spiral(const Profile& profile, const ProfilePoint& lower, double upper_x_m, double span_rad,
                           double tan_phi, Mechanism& m) {
  const std::size_t top = profile.top_piece();
  if (!(span_rad > 0.0 && span_rad < std::numbers::pi) || lower.piece >= top || !(tan_phi >= 0.0) ||
      !(upper_x_m > profile.crest_m().x() && upper_x_m < profile.top_end_x_m()) || !std::isfinite(lower.point_m.x()) ||
      !std::isfinite(lower.point_m.y()))
    return Admissibility::bad_geometry;
  if (lower.point_m.y() < profile.toe_m().y() - 1e-12 * profile.height_m()) return Admissibility::below_toe_level;
  m.lower_exit = lower;
  m.upper_exit = profile.top_point(upper_x_m);
  m.spiral = LogSpiral::through(m.upper_exit.point_m, lower.point_m, span_rad, tan_phi);
  m.theta0_rad = m.spiral.theta0_rad;
  m.thetah_rad = m.theta0_rad + span_rad;
  if (!std::isfinite(m.spiral.r0_m) || !(m.spiral.r0_m > 0.0) || !std::isfinite(m.spiral.centre_m.x()) ||
      !std::isfinite(m.spiral.centre_m.y()))
    return Admissibility::bad_geometry;
  return Admissibility::admissible;
}

// The block's boundary along the profile, from the lower exit to `to` on the top piece, as
// Green's-theorem moments about o (the loop's first part; the spiral, and a crack, close it).
detail::AreaMoments profile_part(const Profile& profile, const ProfilePoint& lower, const Vec2& to, const Vec2& o) {
  const auto& pieces = profile.pieces();
  const std::size_t top = profile.top_piece();
  detail::AreaMoments loop;
  loop += detail::piece_contribution(pieces[lower.piece], lower.param, pieces[lower.piece].end_param(), o);
  for (std::size_t i = lower.piece + 1; i < top; ++i) {
    loop += detail::piece_contribution(pieces[i], pieces[i].start_param(), pieces[i].end_param(), o);
  }
  loop += detail::segment_contribution(pieces[top].start_m, to, o);
  return loop;
}

// The block's area and moments about the spiral's centre into m, from its closed loop about o
// (clockwise: the block is minus the loop); kh as make_mechanism.
void set_block_moments(Mechanism& m, const detail::AreaMoments& loop, const Vec2& o, double kh) {
  const detail::AreaMoments block = -loop;
  m.area_m2 = block.area_m2;
  m.first_moment_m3 = block.sx_m3 + (o.x() - m.spiral.centre_m.x()) * block.area_m2;
  m.vertical_moment_m3 = block.sy_m3 + (o.y() - m.spiral.centre_m.y()) * block.area_m2;
  // kh = 0 takes the first moment itself (no 0 * vertical term: bit for bit the static value).
  m.work_moment_m3 = kh == 0.0 ? m.first_moment_m3 : m.first_moment_m3 - kh * m.vertical_moment_m3;
}

}  // namespace

MechanismTrial make_mechanism(const Profile& profile, const ProfilePoint& lower, double upper_x_m, double span_rad,
                              double tan_phi, double kh) {
  MechanismTrial out;
  Mechanism& m = out.mechanism;
  const auto& pieces = profile.pieces();
  if (const Admissibility a = place_spiral(profile, lower, upper_x_m, span_rad, tan_phi, m); a != Admissibility::admissible) {
    out.status = a;
    return out;
  }
  // Down into the soil at the upper exit (the top runs in +x, soil below it).
  const Vec2 d_top = m.spiral.derivative_m(m.theta0_rad);
  if (!points_into_soil(profile, m.upper_exit, d_top)) {
    out.status = Admissibility::not_into_soil_at_top;
    return out;
  }
  // Reaching the lower exit from inside the soil: the way back up the spiral goes into it.
  const Vec2 d_back = -m.spiral.derivative_m(m.thetah_rad);
  if (!points_into_soil(profile, lower, d_back)) {
    out.status = Admissibility::not_from_soil_at_exit;
    return out;
  }
  // Block integrals: the profile from the lower exit to the upper one, then the spiral back
  // down; that loop runs clockwise, so the block is its negative. They are taken about the
  // lower exit, where every term is of the block's size (about the centre, which recedes as
  // 1 / span, thin blocks lost ~eps / span^2), and moved to the centre's vertical after.
  const Vec2& o = lower.point_m;
  detail::AreaMoments loop = profile_part(profile, lower, m.upper_exit.point_m, o);
  loop += detail::arc_contribution(m.spiral, m.theta0_rad, m.thetah_rad, m.upper_exit.point_m, lower.point_m, o);
  set_block_moments(m, loop, o, kh);
  m.dissipation_m2 = m.spiral.r2_integral_m2(m.theta0_rad, m.thetah_rad);
  if (!std::isfinite(m.area_m2) || !std::isfinite(m.work_moment_m3) || !std::isfinite(m.dissipation_m2) ||
      !(m.dissipation_m2 > 0.0)) {
    out.status = Admissibility::bad_geometry;
    return out;
  }
  if (!(m.area_m2 > 0.0)) {
    out.status = Admissibility::non_positive_area;
    return out;
  }
  if (!(m.work_moment_m3 > 0.0)) {
    out.status = Admissibility::non_positive_work;
    return out;
  }
  // The spiral must stay inside the soil: no piece of the profile may cross it.
  const detail::Box box = detail::spiral_box(m.spiral, m.theta0_rad, m.thetah_rad);
  const double pad = 1e-9 * profile.height_m();
  for (const Piece& p : pieces) {
    if (!box.overlaps(detail::piece_box(p), pad)) continue;
    if (detail::spiral_crosses_piece(m.spiral, m.theta0_rad, m.thetah_rad, p)) {
      out.status = Admissibility::crosses_profile;
      return out;
    }
  }
  m.c_over_gamma_m = m.work_moment_m3 / m.dissipation_m2;
  out.status = Admissibility::admissible;
  return out;
}

namespace {

// Does the closed segment [a, b] cross the closed segment [p, q] (touching counts)?
bool segments_cross(const Vec2& a, const Vec2& b, const Vec2& p, const Vec2& q) {
  const double d1 = cross(b - a, p - a), d2 = cross(b - a, q - a);
  const double d3 = cross(q - p, a - p), d4 = cross(q - p, b - p);
  return ((d1 > 0.0) != (d2 > 0.0) || d1 == 0.0 || d2 == 0.0) && ((d3 > 0.0) != (d4 > 0.0) || d3 == 0.0 || d4 == 0.0);
}

// The cracked block from its tip on (m.spiral, theta_tip_rad, thetah_rad and the exits set):
// the crack, the integrals, the opening, the admissibility checks and c / gamma.
void finish_cracked(MechanismTrial& out, const Profile& profile, const ProfilePoint& lower, const Vec2& tip,
                    const CrackSpec& crack, double kh) {
  Mechanism& m = out.mechanism;
  const auto& pieces = profile.pieces();
  const std::size_t top = profile.top_piece();
  const double top_y = profile.height_m();
  const double d = crack.depth_m;
  m.crack_tip_m = tip;
  m.crack_mouth_m = Vec2(tip.x(), top_y);
  // A crack and a base shorter than rounding can resolve (1e-9 H: a block whose integrals are
  // rounding errors, e.g. a crack along a vertical face of its own depth) are refused.
  const double tiny = 1e-9 * profile.height_m();
  if (!(tip.x() > profile.crest_m().x() + (d > 0.0 ? tiny : 0.0) && tip.x() < profile.top_end_x_m())) {
    out.status = Admissibility::crack_not_behind_crest;
    return;
  }
  if (d > 0.0 && !((tip - lower.point_m).norm() > tiny)) {
    out.status = Admissibility::crack_too_deep;
    return;
  }
  const ProfilePoint mouth = d > 0.0 ? profile.top_point(tip.x()) : m.upper_exit;
  // Block integrals as make_mechanism's: profile from the lower exit to the mouth, the crack
  // down to the tip, the spiral from the tip to the lower exit (clockwise: the block is minus).
  const Vec2& o = lower.point_m;
  detail::AreaMoments loop = profile_part(profile, lower, mouth.point_m, o);
  loop += detail::segment_contribution(mouth.point_m, tip, o);
  loop += detail::arc_contribution(m.spiral, m.theta_tip_rad, m.thetah_rad, tip, lower.point_m, o);
  set_block_moments(m, loop, o, kh);
  m.dissipation_m2 = m.spiral.r2_integral_m2(m.theta_tip_rad, m.thetah_rad);
  // The crack opens by omega (y_centre - y): all of it only with the centre above its mouth.
  m.crack_opening_m2 = d * (m.spiral.centre_m.y() - top_y + 0.5 * d);
  if (d > 0.0 && !(m.spiral.centre_m.y() >= top_y)) {
    out.status = Admissibility::crack_closes;
    return;
  }
  m.crack_dissipation_m2 = d > 0.0 ? crack.tension_over_c * m.crack_opening_m2 : 0.0;
  const double held = d > 0.0 ? crack.tension_over_gamma_m * m.crack_opening_m2 : 0.0;  // work the cut-off takes
  m.crack_cutoff_work_m3 = held;
  const double dissipation = m.dissipation_m2 + m.crack_dissipation_m2;
  if (!std::isfinite(m.area_m2) || !std::isfinite(m.work_moment_m3) || !std::isfinite(dissipation) ||
      !(m.dissipation_m2 > 0.0)) {
    out.status = Admissibility::bad_geometry;
    return;
  }
  if (!(m.area_m2 > 0.0)) {
    out.status = Admissibility::non_positive_area;
    return;
  }
  if (!(m.work_moment_m3 - held > 0.0)) {
    out.status = Admissibility::non_positive_work;
    return;
  }
  // The spiral from the tip must stay inside the soil, and the crack too.
  const detail::Box box = detail::spiral_box(m.spiral, m.theta_tip_rad, m.thetah_rad);
  const double pad = 1e-9 * profile.height_m();
  for (const Piece& p : pieces) {
    if (!box.overlaps(detail::piece_box(p), pad)) continue;
    if (detail::spiral_crosses_piece(m.spiral, m.theta_tip_rad, m.thetah_rad, p)) {
      out.status = Admissibility::crosses_profile;
      return;
    }
  }
  if (d > 0.0) {
    const Vec2 just_below = m.crack_mouth_m - Vec2(0.0, 1e-9 * profile.height_m());
    for (std::size_t i = 0; i < top; ++i) {
      const Piece& p = pieces[i];
      const bool hit = p.kind == Piece::Kind::segment
                           ? segments_cross(p.start_m, p.end_m, just_below, tip)
                           : detail::spiral_crosses_segment(p.spiral, std::min(p.theta_start_rad, p.theta_end_rad),
                                                            std::max(p.theta_start_rad, p.theta_end_rad), just_below, tip);
      if (hit) {
        out.status = Admissibility::crosses_profile;
        return;
      }
    }
    // The block's own spiral beyond the tip must not come back across the crack.
    if (detail::spiral_crosses_segment(m.spiral, m.theta_tip_rad + 1e-9, m.thetah_rad, m.crack_mouth_m, tip)) {
      out.status = Admissibility::crosses_profile;
      return;
    }
  }
  m.c_over_gamma_m = (m.work_moment_m3 - held) / dissipation;
  out.status = Admissibility::admissible;
}

}  // namespace

MechanismTrial make_cracked_mechanism(const Profile& profile, const ProfilePoint& lower, double upper_x_m,
                                      double span_rad, double tan_phi, double kh, const CrackSpec& crack) {
  MechanismTrial out;
  if (!(crack.depth_m >= 0.0) || !std::isfinite(crack.depth_m) || !(crack.tension_over_c >= 0.0) ||
      !(crack.tension_over_gamma_m >= 0.0)) {
    out.status = Admissibility::bad_geometry;
    return out;
  }
  // The intact mechanism's checks at both exits, then the crack cut out of its spiral.
  Mechanism& m = out.mechanism;
  if (const Admissibility a = place_spiral(profile, lower, upper_x_m, span_rad, tan_phi, m); a != Admissibility::admissible) {
    out.status = a;
    return out;
  }
  if (!points_into_soil(profile, m.upper_exit, m.spiral.derivative_m(m.theta0_rad))) {
    out.status = Admissibility::not_into_soil_at_top;
    return out;
  }
  if (!points_into_soil(profile, lower, -m.spiral.derivative_m(m.thetah_rad))) {
    out.status = Admissibility::not_from_soil_at_exit;
    return out;
  }
  // The tip: the first angle past theta0 where the spiral is d below the top (sampled for the
  // first sign change, then TOMS 748); d = 0 is the upper exit itself.
  const double top_y = profile.height_m();
  const double d = crack.depth_m;
  m.crack_depth_m = d;
  m.theta_tip_rad = m.theta0_rad;
  Vec2 tip = m.upper_exit.point_m;
  if (d > 0.0) {
    const auto below = [&](double th) { return top_y - d - m.spiral.point_m(th).y(); };  // < 0 above the tip
    constexpr int n = 64;
    double a = m.theta0_rad, fa = -d;
    bool bracketed = false;
    double b = a, fb = fa;
    for (int i = 1; i <= n && !bracketed; ++i) {
      b = m.theta0_rad + span_rad * i / n;
      fb = below(b);
      if (fb >= 0.0) bracketed = true;
      else { a = b; fa = fb; }
    }
    if (!bracketed) {
      out.status = Admissibility::crack_too_deep;
      return out;
    }
    double th = b;
    if (fb > 0.0) {
      std::uintmax_t it = 100;
      const auto r = boost::math::tools::toms748_solve(below, a, b, fa, fb, boost::math::tools::eps_tolerance<double>(50), it);
      th = 0.5 * (r.first + r.second);
    }
    m.theta_tip_rad = th;
    tip = Vec2(m.spiral.point_m(th).x(), top_y - d);
  }
  finish_cracked(out, profile, lower, tip, crack, kh);
  return out;
}

MechanismTrial make_cracked_mechanism_through_tip(const Profile& profile, const ProfilePoint& lower, double crack_x_m,
                                                  double span_rad, double tan_phi, double kh, const CrackSpec& crack) {
  MechanismTrial out;
  Mechanism& m = out.mechanism;
  const std::size_t top = profile.top_piece();
  if (!(crack.depth_m > 0.0) || !std::isfinite(crack.depth_m) || !(crack.tension_over_c >= 0.0) ||
      !(crack.tension_over_gamma_m >= 0.0) || !(span_rad > 0.0 && span_rad < std::numbers::pi) || lower.piece >= top ||
      !(tan_phi >= 0.0) || !std::isfinite(crack_x_m) || !std::isfinite(lower.point_m.x()) ||
      !std::isfinite(lower.point_m.y())) {
    out.status = Admissibility::bad_geometry;
    return out;
  }
  if (lower.point_m.y() < profile.toe_m().y() - 1e-12 * profile.height_m()) {
    out.status = Admissibility::below_toe_level;
    return out;
  }
  const double top_y = profile.height_m();
  const Vec2 tip(crack_x_m, top_y - crack.depth_m);
  m.lower_exit = lower;
  m.upper_exit = profile.top_point(crack_x_m);
  m.spiral = LogSpiral::through(tip, lower.point_m, span_rad, tan_phi);
  m.theta0_rad = m.spiral.theta0_rad;
  m.theta_tip_rad = m.theta0_rad;
  m.thetah_rad = m.theta0_rad + span_rad;
  m.crack_depth_m = crack.depth_m;
  if (!std::isfinite(m.spiral.r0_m) || !(m.spiral.r0_m > 0.0) || !std::isfinite(m.spiral.centre_m.x()) ||
      !std::isfinite(m.spiral.centre_m.y())) {
    out.status = Admissibility::bad_geometry;
    return out;
  }
  if (!points_into_soil(profile, lower, -m.spiral.derivative_m(m.thetah_rad))) {
    out.status = Admissibility::not_from_soil_at_exit;
    return out;
  }
  finish_cracked(out, profile, lower, tip, crack, kh);
  return out;
}

}  // namespace demla::la
