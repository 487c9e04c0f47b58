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

#include <complex>

#include "numerics.hpp"

namespace demla::la::detail {

AreaMoments segment_contribution(const Vec2& a_m, const Vec2& b_m, const Vec2& origin_m) {
  const Vec2 a = a_m - origin_m;
  const Vec2 b = b_m - origin_m;
  const double c = cross(a, b);
  return {0.5 * c, c * (a.x() + b.x()) / 6.0, c * (a.y() + b.y()) / 6.0};
}

AreaMoments arc_contribution(const LogSpiral& spiral, double theta_a_rad, double theta_b_rad,
                             const Vec2& origin_m) {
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

AreaMoments piece_contribution(const Piece& piece, double param_from, double param_to, const Vec2& origin_m) {
  if (piece.kind == Piece::Kind::segment) {
    return segment_contribution(piece.point_m(param_from), piece.point_m(param_to), origin_m);
  }
  return arc_contribution(piece.spiral, param_from, param_to, origin_m);
}

}  // namespace demla::la::detail
