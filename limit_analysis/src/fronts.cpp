// Weathering fronts' cohesion field and the log-spiral dissipation in a field by quadrature.
#include "demla/la/fronts.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <boost/math/quadrature/gauss_kronrod.hpp>

#include "validate.hpp"

namespace demla::la {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

double clip01(double v) { return std::clamp(v, 0.0, 1.0); }

int piece_of(double v) { return v <= 0.0 ? 0 : v >= 1.0 ? 2 : 1; }

// The ramps' arguments vD t - a (a = d_face / delta_x) and vD t - b (b = d_top / delta_y)
// without dividing by a zero speed: a and b are infinite where the ramp does not act.
struct RampOffsets {
  double a = inf;
  double b = inf;
};

// One 15-point Gauss-Kronrod estimate on [a, b] and its error (|Kronrod - Gauss|, at least 2 eps
// of the value), both scaled to the interval. (Boost's own adaptive driver compares the
// unscaled error with the scaled tolerance, so it never stops on intervals narrower than about
// 2 eps / tolerance: it would refine every kink down to its maximum depth.)
template <class F>
double gk15(const F& f, double a, double b, double& error) {
  double unscaled = 0.0;
  const double v = boost::math::quadrature::gauss_kronrod<double, 15>::integrate(f, a, b, 0, 0.0, &unscaled);
  error = unscaled * 0.5 * (b - a);
  return v;
}

// Bisects [a, b] until the estimated error is within abs_tol (halved with each bisection) or
// at rounding, or depth runs out; `value` and `error` are the estimate on [a, b] already made.
template <class F>
double adaptive_gk15(const F& f, double a, double b, double value, double error, int depth, double abs_tol) {
  if (depth <= 0 || error <= abs_tol || error <= 4.0 * std::numeric_limits<double>::epsilon() * std::abs(value)) return value;
  const double mid = 0.5 * (a + b);
  double e_lo = 0.0, e_hi = 0.0;
  const double lo = gk15(f, a, mid, e_lo);
  const double hi = gk15(f, mid, b, e_hi);
  return adaptive_gk15(f, a, mid, lo, e_lo, depth - 1, 0.5 * abs_tol) +
         adaptive_gk15(f, mid, b, hi, e_hi, depth - 1, 0.5 * abs_tol);
}

}  // namespace

void WeatheringFronts::validate() const {
  if (!(c_ini_Pa > 0.0) || !std::isfinite(c_ini_Pa)) detail::throw_invalid("fronts.c_ini_Pa", c_ini_Pa, "finite and > 0");
  if (!(vx_m_per_yr >= 0.0) || !std::isfinite(vx_m_per_yr))
    detail::throw_invalid("fronts.vx_m_per_yr", vx_m_per_yr, "finite and >= 0");
  if (!(vy_m_per_yr >= 0.0) || !std::isfinite(vy_m_per_yr))
    detail::throw_invalid("fronts.vy_m_per_yr", vy_m_per_yr, "finite and >= 0");
  if (!(vD_per_yr > 0.0) || !std::isfinite(vD_per_yr)) detail::throw_invalid("fronts.vD_per_yr", vD_per_yr, "finite and > 0");
}

FrontsField::FrontsField(const WeatheringFronts& fronts, double height_m, double beta_rad)
    : fronts_(fronts), height_m_(height_m), cot_beta_(0.0) {
  fronts.validate();
  if (!(height_m > 0.0) || !std::isfinite(height_m)) detail::throw_invalid("height_m", height_m, "finite and > 0");
  if (!(beta_rad > 0.0 && beta_rad <= 0.5 * std::numbers::pi)) detail::throw_invalid("beta_rad", beta_rad, "in (0, pi/2]");
  cot_beta_ = beta_rad == 0.5 * std::numbers::pi ? 0.0 : 1.0 / std::tan(beta_rad);
}

namespace {

RampOffsets offsets(const WeatheringFronts& f, double height_m, double cot_beta, const Vec2& p) {
  RampOffsets o;
  const double d_face = p.x() - p.y() * cot_beta;
  const double d_top = height_m - p.y();
  // a = d_face / delta_x = d_face vD / vx (the face reaches down to the toe level only; the top
  // reaches back from the original face only).
  if (f.vx_m_per_yr > 0.0 && p.y() >= 0.0) o.a = d_face * f.vD_per_yr / f.vx_m_per_yr;
  if (f.vy_m_per_yr > 0.0 && d_face >= 0.0) o.b = d_top * f.vD_per_yr / f.vy_m_per_yr;
  return o;
}

}  // namespace

Damage FrontsField::damage(const Vec2& p_m, double t_yr) const {
  const RampOffsets o = offsets(fronts_, height_m_, cot_beta_, p_m);
  const double s = fronts_.vD_per_yr * t_yr;
  Damage d;
  d.Dx = o.a == inf ? 0.0 : clip01(s - o.a);
  d.Dy = o.b == inf ? 0.0 : clip01(s - o.b);
  d.D = std::min(1.0, std::hypot(d.Dx, d.Dy));
  return d;
}

int FrontsField::branch(const Vec2& p_m, double t_yr) const {
  const Damage d = damage(p_m, t_yr);
  return piece_of(d.Dx) + 3 * piece_of(d.Dy) + 9 * (std::hypot(d.Dx, d.Dy) >= 1.0 ? 1 : 0);
}

double FrontsField::zero_time_yr(const Vec2& p_m) const {
  const RampOffsets o = offsets(fronts_, height_m_, cot_beta_, p_m);
  double s = inf;  // vD t at which D reaches 1
  if (o.a == inf && o.b == inf) return inf;
  if (o.a == inf) s = o.b + 1.0;
  else if (o.b == inf) s = o.a + 1.0;
  else if (std::abs(o.a - o.b) >= 1.0) s = std::min(o.a, o.b) + 1.0;
  else s = 0.5 * ((o.a + o.b) + std::sqrt(2.0 - (o.a - o.b) * (o.a - o.b)));
  return std::max(0.0, s) / fronts_.vD_per_yr;
}

UniformDecayField::UniformDecayField(double c_ini_Pa, double rate_per_yr) : c_ini_Pa_(c_ini_Pa), rate_per_yr_(rate_per_yr) {
  if (!(c_ini_Pa > 0.0) || !std::isfinite(c_ini_Pa)) detail::throw_invalid("c_ini_Pa", c_ini_Pa, "finite and > 0");
  if (!(rate_per_yr >= 0.0) || !std::isfinite(rate_per_yr))
    detail::throw_invalid("rate_per_yr", rate_per_yr, "finite and >= 0");
}

double UniformDecayField::relative_cohesion(const Vec2& /*p_m*/, double t_yr) const {
  return std::max(0.0, 1.0 - rate_per_yr_ * t_yr);
}

int UniformDecayField::branch(const Vec2& /*p_m*/, double t_yr) const { return rate_per_yr_ * t_yr >= 1.0 ? 1 : 0; }

double UniformDecayField::zero_time_yr(const Vec2& /*p_m*/) const { return rate_per_yr_ > 0.0 ? 1.0 / rate_per_yr_ : inf; }

void FieldQuadrature::validate() const {
  if (samples < 2 || samples > 100000) detail::throw_invalid("quadrature.samples", samples, "an integer in [2, 100000]");
  if (!(tolerance_rel > 0.0 && tolerance_rel <= 1e-3))
    detail::throw_invalid("quadrature.tolerance_rel", tolerance_rel, "in (0, 1e-3]");
  if (max_depth < 1 || max_depth > 30) detail::throw_invalid("quadrature.max_depth", max_depth, "an integer in [1, 30]");
}

double field_r2_integral(const Mechanism& m, const CohesionField& field, double t_yr, double length_unit_m,
                         const FieldQuadrature& q) {
  q.validate();
  if (m.cracked())
    throw std::invalid_argument("mechanism: cracked mechanisms are not supported in a cohesion field (a crack's "
                                "tension cut-off in a field is not implemented)");
  if (!(length_unit_m > 0.0) || !std::isfinite(length_unit_m))
    detail::throw_invalid("length_unit_m", length_unit_m, "finite and > 0");
  const LogSpiral& sp = m.spiral;
  const auto at = [&](double theta) { return Vec2(sp.point_m(theta) * length_unit_m); };
  const auto integrand = [&](double theta) {
    const double r = sp.radius_m(theta);
    return field.relative_cohesion(at(theta), t_yr) * r * r;
  };
  const double a = m.theta0_rad;
  const double b = m.thetah_rad;
  if (!(b > a)) return 0.0;
  // Split the arc where the field's branch changes between samples.
  std::vector<double> cuts{a};
  double prev_theta = a;
  int prev_branch = field.branch(at(a), t_yr);
  for (int i = 1; i <= q.samples; ++i) {
    const double theta = i == q.samples ? b : a + (b - a) * i / q.samples;
    const int br = field.branch(at(theta), t_yr);
    if (br != prev_branch) {
      double lo = prev_theta, hi = theta;
      for (int it = 0; it < 64 && hi - lo > 4.0 * std::numeric_limits<double>::epsilon() * std::abs(hi); ++it) {
        const double mid = 0.5 * (lo + hi);
        (field.branch(at(mid), t_yr) == prev_branch ? lo : hi) = mid;
      }
      if (hi > cuts.back() && hi < b) cuts.push_back(hi);
    }
    prev_theta = theta;
    prev_branch = br;
  }
  cuts.push_back(b);
  double sum = 0.0;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    double error = 0.0;
    const double first = gk15(integrand, cuts[i], cuts[i + 1], error);
    sum += adaptive_gk15(integrand, cuts[i], cuts[i + 1], first, error, q.max_depth, q.tolerance_rel * std::abs(first));
  }
  return sum;
}

FaceZero steep_face_zero(const Profile& profile, double tan_phi, const CohesionField& field, double length_unit_m) {
  FaceZero best;
  const double sin_phi = std::sin(std::atan(tan_phi));
  const auto& pieces = profile.pieces();
  constexpr int n = 64;
  for (std::size_t i = profile.toe_piece(); i < profile.top_piece(); ++i) {
    const Piece& piece = pieces[i];
    for (int k = 0; k <= n; ++k) {
      const double u = piece.start_param() + (piece.end_param() - piece.start_param()) * k / n;
      // Steeper than phi: the face's unit tangent rises more than sin(phi) (rounding slack).
      if (!(std::abs(piece.direction(u).y()) > sin_phi * (1.0 + 1e-9))) continue;
      const Vec2 p = piece.point_m(u) * length_unit_m;
      const double t = field.zero_time_yr(p);
      if (t < best.time_yr) {
        best.time_yr = t;
        best.point_m = p;
      }
    }
  }
  return best;
}

}  // namespace demla::la
