// Exact loop integrals of the Green's-theorem forms of area and first moments.
//
// Segment p(t) = a + t (b - a): p x dp = (a x b) dt, so area = (a x b)/2 and the complex first
// moment integral int p (p x dp) = (a x b)(a + b)/2.
//
// Arc (complex notation, clockwise angles): q(theta) = p - C = r(theta) e^{-i theta} =
// q_a e^{lambda (theta - theta_a)}, lambda = a - i, a = tan phi, C the spiral centre relative
// to the origin. With p x dp = Im(conj(p) dp), |q|^2 = r^2 and Im(conj(q) dq) = -r^2 dtheta:
//   int p x dp      = Im(conj(C) (q_b - q_a)) - E2,                 E2 = int r^2 dtheta
//   int p (p x dp)  = C Im(conj(C) dq) - C E2
//                     + [conj(C) (q_b^2 - q_a^2)/2 - C conj(lambda) E2] / (2i) - J3,
//   J3 = int r^2 q dtheta = r_a^2 q_a (e^{(3a - i) h} - 1) / (3a - i),   h = theta_b - theta_a.
// Only E2 has a growth-rate denominator, handled by exp_integral (exact at a = 0).
#include "moments.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>

#include "numerics.hpp"

namespace demla::la::detail {

AreaMoments segment_contribution(const Vec2& a_m, const Vec2& b_m, const Vec2& origin_m) {
  const Vec2 a = a_m - origin_m;
  const Vec2 b = b_m - origin_m;
  const double c = cross(a, b);
  return {0.5 * c, c * (a.x() + b.x()) / 6.0, c * (a.y() + b.y()) / 6.0};
}

namespace {

// The closed forms above, about any origin. Their terms are of the size of the spiral's
// radius: for a short arc (span h small against 1 / |lambda|) they cancel to O(h^3), so they
// are used only about the arc's own start and for arcs that are not short.
AreaMoments arc_closed_form(const LogSpiral& spiral, double theta_a_rad, double theta_b_rad, const Vec2& origin_m) {
  using cd = std::complex<double>;
  const double a = spiral.tan_phi;
  const double h = theta_b_rad - theta_a_rad;
  const double ra = spiral.radius_m(theta_a_rad);
  const double rb = spiral.radius_m(theta_b_rad);
  const cd centre(spiral.centre_m.x() - origin_m.x(), spiral.centre_m.y() - origin_m.y());
  const cd qa = std::polar(ra, -theta_a_rad);
  const cd qb = std::polar(rb, -theta_b_rad);
  const cd dq = qb - qa;
  const double e2 = ra * ra * exp_integral(2.0 * a, h);
  const cd mu(3.0 * a, -1.0);
  const cd j3 = ra * ra * qa * expm1(mu * h) / mu;
  const double im_cdq = (std::conj(centre) * dq).imag();
  const cd lambda_conj(a, 1.0);
  const cd two_i(0.0, 2.0);
  const cd p = centre * im_cdq - centre * e2 +
               (std::conj(centre) * (qb * qb - qa * qa) * 0.5 - centre * lambda_conj * e2) / two_i - j3;
  return {0.5 * (im_cdq - e2), p.real() / 3.0, p.imag() / 3.0};
}

// The sliver between a short arc and its chord, about the arc's start A, by power series in
// the span h. With u(t) = q_a (e^{lambda t} - 1) the point relative to A (t = theta - theta_a),
// u x du = r_a^2 g(t) dt, g(t) = Im(lambda (e^{2 a t} - e^{lambda t})) = sum_{n>=2} c_n t^n / n!,
// c_n = -(2a)^n - Im(lambda^{n+1}) (c_0 = c_1 = 0: the sliver is O(h^3)). Then
//   area   = r_a^2 / 2 sum_n c_n h^{n+1} / (n+1)!,
//   Sx + i Sy = r_a^2 q_a / 3 sum_{m>=1, n>=2} lambda^m c_n h^{m+n+1} / (m! n! (m+n+1)).
// Used for z = max(|lambda|, 2a) |h| <= short_arc_z: terms fall like z^k / k!, so 12 of each
// reach rounding.
constexpr double short_arc_z = 0.1;
constexpr int short_arc_terms = 12;

AreaMoments short_arc_sliver(const LogSpiral& spiral, double theta_a_rad, double h) {
  using cd = std::complex<double>;
  const double a = spiral.tan_phi;
  const cd lambda(a, -1.0);
  const double ra = spiral.radius_m(theta_a_rad);
  const cd qa = std::polar(ra, -theta_a_rad);
  // pm[m] = (lambda h)^m / m!, cn[n] = c_n h^n / n!.
  std::array<cd, short_arc_terms + 1> pm{};
  std::array<double, short_arc_terms + 3> cn{};
  pm[0] = 1.0;
  for (int m = 1; m <= short_arc_terms; ++m) pm[static_cast<std::size_t>(m)] = pm[static_cast<std::size_t>(m - 1)] * lambda * h / static_cast<double>(m);
  cd lam_pow = lambda;  // lambda^{n+1} h^n / n! built with the (2a)^n part
  double two_a_pow = 1.0;
  for (int n = 0; n <= short_arc_terms + 2; ++n) {
    // c_n h^n / n! = -(2 a h)^n / n! - Im(lambda (lambda h)^n / n!)
    cn[static_cast<std::size_t>(n)] = -two_a_pow - lam_pow.imag();
    two_a_pow *= 2.0 * a * h / static_cast<double>(n + 1);
    lam_pow *= lambda * h / static_cast<double>(n + 1);
  }
  double area_sum = 0.0;
  for (int n = 2; n <= short_arc_terms + 2; ++n) area_sum += cn[static_cast<std::size_t>(n)] / static_cast<double>(n + 1);
  cd mom_sum = 0.0;
  for (int m = 1; m <= short_arc_terms; ++m) {
    for (int n = 2; n + m <= short_arc_terms + 2; ++n) {
      mom_sum += pm[static_cast<std::size_t>(m)] * (cn[static_cast<std::size_t>(n)] / static_cast<double>(m + n + 1));
    }
  }
  const cd mom = ra * ra * qa * h * mom_sum / 3.0;
  return {0.5 * ra * ra * h * area_sum, mom.real(), mom.imag()};
}

}  // namespace

// The open arc about origin P = (the closed loop arc + chord back, about the arc's start A,
// moved to P) + (the chord A -> B about P). The loop about A is the sliver: small numbers,
// exact by series for short arcs; the chord is a segment. Given end points (the exits, or a
// profile's snapped vertices) are used for the chord: a spiral point computed from a far
// centre carries an absolute error of eps times the radius.
AreaMoments arc_contribution(const LogSpiral& spiral, double theta_a_rad, double theta_b_rad, const Vec2& pa_m,
                             const Vec2& pb_m, const Vec2& origin_m) {
  const double h = theta_b_rad - theta_a_rad;
  const double z = std::max(std::hypot(spiral.tan_phi, 1.0), 2.0 * spiral.tan_phi) * std::abs(h);
  const AreaMoments sliver = z <= short_arc_z ? short_arc_sliver(spiral, theta_a_rad, h)
                                              : arc_closed_form(spiral, theta_a_rad, theta_b_rad, spiral.point_m(theta_a_rad));
  const Vec2 shift = pa_m - origin_m;
  AreaMoments out{sliver.area_m2, sliver.sx_m3 + shift.x() * sliver.area_m2, sliver.sy_m3 + shift.y() * sliver.area_m2};
  out += segment_contribution(pa_m, pb_m, origin_m);
  return out;
}

AreaMoments arc_contribution(const LogSpiral& spiral, double theta_a_rad, double theta_b_rad,
                             const Vec2& origin_m) {
  return arc_contribution(spiral, theta_a_rad, theta_b_rad, spiral.point_m(theta_a_rad), spiral.point_m(theta_b_rad),
                          origin_m);
}

AreaMoments piece_contribution(const Piece& piece, double param_from, double param_to, const Vec2& origin_m) {
  if (piece.kind == Piece::Kind::segment) {
    return segment_contribution(piece.point_m(param_from), piece.point_m(param_to), origin_m);
  }
  // The piece's own end points where the range reaches them (they are snapped onto the chain).
  const auto end_point = [&](double param) {
    return param == piece.theta_start_rad ? piece.start_m : param == piece.theta_end_rad ? piece.end_m : piece.point_m(param);
  };
  return arc_contribution(piece.spiral, param_from, param_to, end_point(param_from), end_point(param_to), origin_m);
}

}  // namespace demla::la::detail
