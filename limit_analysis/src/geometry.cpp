// Log spirals and profile pieces: points, tangents, lengths and the closed-form integrals
// that every other computation builds on.
#include "demla/la/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

#include "numerics.hpp"

namespace demla::la {

double LogSpiral::radius_m(double theta_rad) const {
  return r0_m * std::exp((theta_rad - theta0_rad) * tan_phi);
}

Vec2 LogSpiral::point_m(double theta_rad) const {
  const double r = radius_m(theta_rad);
  return centre_m + r * Vec2(std::cos(theta_rad), -std::sin(theta_rad));
}

// d/dtheta of r (cos, -sin) = r (a cos - sin, -a sin - cos) with a = tan phi.
Vec2 LogSpiral::derivative_m(double theta_rad) const {
  const double r = radius_m(theta_rad);
  const double c = std::cos(theta_rad);
  const double s = std::sin(theta_rad);
  return r * Vec2(tan_phi * c - s, -tan_phi * s - c);
}

// r(theta_a)^2 * integral_0^h exp(2 a t) dt, h = theta_b - theta_a.
double LogSpiral::r2_integral_m2(double theta_a_rad, double theta_b_rad) const {
  const double ra = radius_m(theta_a_rad);
  return ra * ra * detail::exp_integral(2.0 * tan_phi, theta_b_rad - theta_a_rad);
}

// |dp/dtheta| = r sqrt(1 + a^2), so the length is sqrt(1 + a^2) r_a (e^{a h} - 1) / a.
double LogSpiral::arc_length_m(double theta_a_rad, double theta_b_rad) const {
  return std::sqrt(1.0 + tan_phi * tan_phi) * radius_m(theta_a_rad) *
         detail::exp_integral(tan_phi, theta_b_rad - theta_a_rad);
}

double LogSpiral::theta_after_length(double theta_a_rad, double length_m) const {
  const double l = length_m / (std::sqrt(1.0 + tan_phi * tan_phi) * radius_m(theta_a_rad));
  if (tan_phi == 0.0) return theta_a_rad + l;
  return theta_a_rad + std::log1p(tan_phi * l) / tan_phi;
}

// With complex points, lower - O = w (upper - O), w = k e^{-i span}: O = upper + (lower -
// upper) / (1 - w). 1 - w is formed without cancellation for small spans.
LogSpiral LogSpiral::through(const Vec2& upper_m, const Vec2& lower_m, double span_rad, double tan_phi) {
  const double k_minus_1 = std::expm1(tan_phi * span_rad);
  const double k = 1.0 + k_minus_1;
  const double half_sin = std::sin(0.5 * span_rad);
  const std::complex<double> one_minus_w(-k_minus_1 * std::cos(span_rad) + 2.0 * half_sin * half_sin,
                                         k * std::sin(span_rad));
  const std::complex<double> chord(lower_m.x() - upper_m.x(), lower_m.y() - upper_m.y());
  const std::complex<double> to_centre = chord / one_minus_w;  // O - upper
  LogSpiral s;
  s.centre_m = upper_m + Vec2(to_centre.real(), to_centre.imag());
  s.r0_m = std::abs(to_centre);
  // upper - O = -to_centre = r0 (cos theta0, -sin theta0): theta0 = -arg(upper - O).
  s.theta0_rad = -std::arg(-to_centre);
  s.tan_phi = tan_phi;
  return s;
}

Piece Piece::segment(const Vec2& start_m, const Vec2& end_m) {
  Piece p;
  p.kind = Kind::segment;
  p.start_m = start_m;
  p.end_m = end_m;
  return p;
}

Piece Piece::arc(const LogSpiral& spiral, double theta_start_rad, double theta_end_rad) {
  Piece p;
  p.kind = Kind::arc;
  p.spiral = spiral;
  p.theta_start_rad = theta_start_rad;
  p.theta_end_rad = theta_end_rad;
  p.start_m = spiral.point_m(theta_start_rad);
  p.end_m = spiral.point_m(theta_end_rad);
  return p;
}

Vec2 Piece::point_m(double param) const {
  if (kind == Kind::segment) return start_m + param * (end_m - start_m);
  return spiral.point_m(param);
}

Vec2 Piece::direction(double param) const {
  if (kind == Kind::segment) return (end_m - start_m).normalized();
  const Vec2 d = spiral.derivative_m(param).normalized();
  return theta_end_rad >= theta_start_rad ? d : Vec2(-d);
}

double Piece::length_m() const {
  if (kind == Kind::segment) return (end_m - start_m).norm();
  return std::abs(spiral.arc_length_m(theta_start_rad, theta_end_rad));
}

double Piece::param_at_length(double length_m) const {
  const double total = this->length_m();
  const double l = std::clamp(length_m, 0.0, total);
  if (kind == Kind::segment) return total > 0.0 ? l / total : 0.0;
  const double sign = theta_end_rad >= theta_start_rad ? 1.0 : -1.0;
  const double theta = spiral.theta_after_length(theta_start_rad, sign * l);
  // Keep the result inside the range despite rounding.
  return std::clamp(theta, std::min(theta_start_rad, theta_end_rad), std::max(theta_start_rad, theta_end_rad));
}

bool Piece::contains_param(double param, double slack) const {
  const double lo = std::min(start_param(), end_param());
  const double hi = std::max(start_param(), end_param());
  return param >= lo - slack && param <= hi + slack;
}

}  // namespace demla::la
