// Building and evaluating one trial mechanism: the spiral through the two exits, the
// admissibility checks (cheapest first) and the exact block integrals.
#include "demla/la/mechanism.hpp"

#include <cmath>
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
  return out;
}

MechanismTrial make_mechanism(const Profile& profile, const ProfilePoint& lower, double upper_x_m, double span_rad,
                              double tan_phi, double kh) {
  MechanismTrial out;
  Mechanism& m = out.mechanism;
  const auto& pieces = profile.pieces();
  const std::size_t top = profile.top_piece();
  // Exits: the lower one before the top, the upper one strictly behind the crest.
  if (!(span_rad > 0.0 && span_rad < std::numbers::pi) || lower.piece >= top || !(tan_phi >= 0.0) ||
      !(upper_x_m > profile.crest_m().x() && upper_x_m < profile.top_end_x_m()) || !std::isfinite(lower.point_m.x()) ||
      !std::isfinite(lower.point_m.y())) {
    out.status = Admissibility::bad_geometry;
    return out;
  }
  if (lower.point_m.y() < profile.toe_m().y() - 1e-12 * profile.height_m()) {
    out.status = Admissibility::below_toe_level;
    return out;
  }
  m.lower_exit = lower;
  m.upper_exit = profile.top_point(upper_x_m);
  m.spiral = LogSpiral::through(m.upper_exit.point_m, lower.point_m, span_rad, tan_phi);
  m.theta0_rad = m.spiral.theta0_rad;
  m.thetah_rad = m.theta0_rad + span_rad;
  if (!std::isfinite(m.spiral.r0_m) || !(m.spiral.r0_m > 0.0) || !std::isfinite(m.spiral.centre_m.x()) ||
      !std::isfinite(m.spiral.centre_m.y())) {
    out.status = Admissibility::bad_geometry;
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
  detail::AreaMoments loop;
  loop += detail::piece_contribution(pieces[lower.piece], lower.param, pieces[lower.piece].end_param(), o);
  for (std::size_t i = lower.piece + 1; i < top; ++i) {
    loop += detail::piece_contribution(pieces[i], pieces[i].start_param(), pieces[i].end_param(), o);
  }
  loop += detail::segment_contribution(pieces[top].start_m, m.upper_exit.point_m, o);
  loop += detail::arc_contribution(m.spiral, m.theta0_rad, m.thetah_rad, m.upper_exit.point_m, lower.point_m, o);
  const detail::AreaMoments block = -loop;
  m.area_m2 = block.area_m2;
  m.first_moment_m3 = block.sx_m3 + (o.x() - m.spiral.centre_m.x()) * block.area_m2;
  m.vertical_moment_m3 = block.sy_m3 + (o.y() - m.spiral.centre_m.y()) * block.area_m2;
  // kh = 0 takes the first moment itself (no 0 * vertical term: bit for bit the static value).
  m.work_moment_m3 = kh == 0.0 ? m.first_moment_m3 : m.first_moment_m3 - kh * m.vertical_moment_m3;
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

}  // namespace demla::la
