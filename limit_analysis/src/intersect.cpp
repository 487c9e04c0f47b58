// Crossing tests of a failure spiral against profile pieces (see intersect.hpp for the method).
#include "intersect.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

#include <boost/math/tools/roots.hpp>

namespace demla::la::detail {
namespace {

constexpr double pi = std::numbers::pi;

void extend(Box& b, const Vec2& p) {
  b.x_min = std::min(b.x_min, p.x());
  b.x_max = std::max(b.x_max, p.x());
  b.y_min = std::min(b.y_min, p.y());
  b.y_max = std::max(b.y_max, p.y());
}

// f(theta) = n . (p(theta) - P) = n . (O - P) + r(theta) (n_x cos theta - n_y sin theta).
struct LineFunction {
  const LogSpiral& s;
  Vec2 n;
  double offset;
  double operator()(double theta) const {
    return offset + s.radius_m(theta) * (n.x() * std::cos(theta) - n.y() * std::sin(theta));
  }
};

// The one root of a monotone function with a sign change on [lo, hi].
template <class F>
double bracketed_root(const F& f, double lo, double hi, double f_lo, double f_hi) {
  std::uintmax_t iterations = 100;
  const auto r = boost::math::tools::toms748_solve(f, lo, hi, f_lo, f_hi,
                                                   boost::math::tools::eps_tolerance<double>(50), iterations);
  return 0.5 * (r.first + r.second);
}

}  // namespace

Box spiral_box(const LogSpiral& s, double theta_a, double theta_b) {
  const double lo = std::min(theta_a, theta_b);
  const double hi = std::max(theta_a, theta_b);
  const Vec2 p0 = s.point_m(lo);
  Box b{p0.x(), p0.x(), p0.y(), p0.y()};
  extend(b, s.point_m(hi));
  // x' = 0 where tan theta = a; y' = 0 a quarter turn later; both repeat every pi.
  const double base = std::atan(s.tan_phi);
  for (const double first : {base, base + 0.5 * pi}) {
    double t = first + std::ceil((lo - first) / pi) * pi;
    for (; t < hi; t += pi) extend(b, s.point_m(t));
  }
  return b;
}

Box segment_box(const Vec2& a, const Vec2& b) {
  return {std::min(a.x(), b.x()), std::max(a.x(), b.x()), std::min(a.y(), b.y()), std::max(a.y(), b.y())};
}

Box piece_box(const Piece& piece) {
  if (piece.kind == Piece::Kind::segment) return segment_box(piece.start_m, piece.end_m);
  return spiral_box(piece.spiral, piece.theta_start_rad, piece.theta_end_rad);
}

int line_roots(const LogSpiral& s, double theta_lo, double theta_hi, const Vec2& normal, const Vec2& point,
               double roots[2]) {
  const LineFunction f{s, normal, normal.dot(s.centre_m - point)};
  // Values below this are zero to rounding (terms of size |n| (r + |O - P|)).
  const double tol = 1e-11 * normal.norm() * (s.radius_m(theta_hi) + (s.centre_m - point).norm());
  // f' = r |n| sqrt(1 + a^2) cos(theta + psi + delta): zero at theta = pi/2 - psi - delta + k pi.
  const double psi = std::atan2(normal.y(), normal.x());
  const double delta = std::atan2(1.0, s.tan_phi);
  const double c0 = 0.5 * pi - psi - delta;
  const double crit = c0 + std::ceil((theta_lo - c0) / pi) * pi;
  std::array<double, 3> knots{theta_lo, theta_hi, theta_hi};
  int n_knots = 2;
  if (crit > theta_lo && crit < theta_hi) {
    knots = {theta_lo, crit, theta_hi};
    n_knots = 3;
  }
  int count = 0;
  double f_prev = f(knots[0]);
  for (int i = 1; i < n_knots; ++i) {
    const double f_next = f(knots[static_cast<std::size_t>(i)]);
    const bool lo_zero = std::abs(f_prev) <= tol && i == 1;
    const bool hi_zero = std::abs(f_next) <= tol && i == n_knots - 1;
    // A monotone piece holds at most one root; if an end of the arc is that root, there is no
    // other one in this piece.
    if (!lo_zero && !hi_zero && ((f_prev < 0.0) != (f_next < 0.0)) && f_prev != 0.0 && f_next != 0.0) {
      roots[count++] = bracketed_root(f, knots[static_cast<std::size_t>(i - 1)], knots[static_cast<std::size_t>(i)],
                                      f_prev, f_next);
    } else if (f_next == 0.0 && i < n_knots - 1) {
      roots[count++] = knots[static_cast<std::size_t>(i)];  // exact touch at the critical point
    }
    f_prev = f_next;
  }
  return count;
}

bool spiral_crosses_segment(const LogSpiral& s, double theta_lo, double theta_hi, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double len2 = d.squaredNorm();
  if (len2 == 0.0) return false;
  double roots[2];
  const int n = line_roots(s, theta_lo, theta_hi, Vec2(-d.y(), d.x()), a, roots);
  for (int i = 0; i < n; ++i) {
    const double t = (s.point_m(roots[i]) - a).dot(d) / len2;
    if (t >= -1e-12 && t <= 1.0 + 1e-12) return true;
  }
  return false;
}

bool spiral_crosses_arc(const LogSpiral& s, double theta_lo, double theta_hi, const LogSpiral& other,
                        double sigma_a, double sigma_b) {
  const double sig_lo = std::min(sigma_a, sigma_b);
  const double sig_hi = std::max(sigma_a, sigma_b);
  const double sig_mid = 0.5 * (sig_lo + sig_hi);
  const Vec2 c = other.centre_m;
  const Vec2 u_lo(std::cos(sig_lo), -std::sin(sig_lo));
  const Vec2 u_hi(std::cos(sig_hi), -std::sin(sig_hi));
  const Vec2 u_mid(std::cos(sig_mid), -std::sin(sig_mid));
  const Vec2 n_lo(-u_lo.y(), u_lo.x());  // cross(u, v) = n . v
  const Vec2 n_hi(-u_hi.y(), u_hi.x());
  auto in_wedge = [&](const Vec2& p) {
    const Vec2 v = p - c;
    return n_lo.dot(v) <= 0.0 && n_hi.dot(v) >= 0.0;
  };

  // Break the spiral where it crosses the wedge's two bounding lines.
  std::array<double, 8> knots{};
  int nk = 0;
  knots[static_cast<std::size_t>(nk++)] = theta_lo;
  double roots[2];
  int n = line_roots(s, theta_lo, theta_hi, n_lo, c, roots);
  for (int i = 0; i < n; ++i) knots[static_cast<std::size_t>(nk++)] = roots[i];
  n = line_roots(s, theta_lo, theta_hi, n_hi, c, roots);
  for (int i = 0; i < n; ++i) knots[static_cast<std::size_t>(nk++)] = roots[i];
  knots[static_cast<std::size_t>(nk++)] = theta_hi;

  const double a_new = s.tan_phi;
  const double a_old = other.tan_phi;
  // F: log of the radial distance from C relative to the old arc at the same angle.
  auto f_of = [&](double theta) {
    const Vec2 v = s.point_m(theta) - c;
    const double sigma = sig_mid - std::atan2(cross(u_mid, v), u_mid.dot(v));
    return std::log(v.norm() / other.r0_m) - a_old * (sigma - other.theta0_rad);
  };
  constexpr double f_zero = 1e-9;  // |F| below this at an end of the spiral: the end is on the arc

  if (std::abs(a_new - a_old) <= 1e-14 * (1.0 + a_new)) {
    // Same growth rate (every arc of one sequence): F' is proportional to -sin(angle between
    // the directions to O and to C), so F turns only where the spiral crosses the line OC:
    // splitting there too leaves monotone pieces with at most one root each. Exact.
    const Vec2 oc = c - s.centre_m;
    if (oc.norm() <= 1e-14 * (s.r0_m + c.norm())) return std::abs(f_of(0.5 * (theta_lo + theta_hi))) <= f_zero;
    n = line_roots(s, theta_lo, theta_hi, Vec2(-oc.y(), oc.x()), s.centre_m, roots);
    for (int i = 0; i < n; ++i) knots[static_cast<std::size_t>(nk++)] = roots[i];
    std::sort(knots.begin(), knots.begin() + nk);
    for (int k = 0; k + 1 < nk; ++k) {
      const double a = knots[static_cast<std::size_t>(k)];
      const double b = knots[static_cast<std::size_t>(k + 1)];
      if (!(b > a)) continue;
      if (!in_wedge(s.point_m(0.5 * (a + b)))) continue;
      const double fa = f_of(a);
      const double fb = f_of(b);
      // An end of the spiral lying on the arc is that monotone piece's only root.
      if ((k == 0 && std::abs(fa) <= f_zero) || (k + 2 == nk && std::abs(fb) <= f_zero)) continue;
      if ((fa < 0.0) != (fb < 0.0) || fa == 0.0 || fb == 0.0) return true;
    }
    return false;
  }
  // Different growth rates: a certified sign search with a Lipschitz bound on F'.
  std::sort(knots.begin(), knots.begin() + nk);
  const double grad_factor = std::sqrt(1.0 + a_old * a_old);
  const double speed_factor = std::sqrt(1.0 + a_new * a_new);
  auto big_f = [&](double theta, double& rho) {
    const Vec2 v = s.point_m(theta) - c;
    rho = v.norm();
    const double sigma = sig_mid - std::atan2(cross(u_mid, v), u_mid.dot(v));
    return std::log(rho / other.r0_m) - a_old * (sigma - other.theta0_rad);
  };
  const double end_slack = 1e-8;
  const double h_min = 1e-10 * (1.0 + std::abs(theta_hi - theta_lo));
  const double h_end = 1e-7 * (theta_hi - theta_lo);
  int budget = 4000;

  struct Node {
    double lo, hi, f_lo, f_hi, rho_lo, rho_hi;
  };
  std::array<Node, 128> stack{};
  for (int k = 0; k + 1 < nk; ++k) {
    const double a = knots[static_cast<std::size_t>(k)];
    const double b = knots[static_cast<std::size_t>(k + 1)];
    if (!(b > a)) continue;
    if (!in_wedge(s.point_m(0.5 * (a + b)))) continue;
    // Initial sampling about every 0.15 rad of the new spiral.
    const int pieces = std::max(2, static_cast<int>(std::ceil((b - a) / 0.15)));
    int top = 0;
    double rho_prev = 0.0;
    double f_prev = big_f(a, rho_prev);
    double t_prev = a;
    for (int i = 1; i <= pieces; ++i) {
      const double t = i == pieces ? b : a + (b - a) * i / pieces;
      double rho = 0.0;
      const double fv = big_f(t, rho);
      if (top < static_cast<int>(stack.size())) stack[static_cast<std::size_t>(top++)] = {t_prev, t, f_prev, fv, rho_prev, rho};
      else return true;
      t_prev = t;
      f_prev = fv;
      rho_prev = rho;
    }
    while (top > 0) {
      const Node nd = stack[static_cast<std::size_t>(--top)];
      if (--budget < 0) return true;  // conservative
      const bool lo_end = std::abs(nd.f_lo) <= f_zero && nd.lo - theta_lo <= end_slack;
      const bool hi_end = std::abs(nd.f_hi) <= f_zero && theta_hi - nd.hi <= end_slack;
      const double w = nd.hi - nd.lo;
      if (!lo_end && !hi_end) {
        if ((nd.f_lo < 0.0) != (nd.f_hi < 0.0) || nd.f_lo == 0.0 || nd.f_hi == 0.0) return true;
        // Lipschitz exclusion.
        const double r_max = std::max(s.radius_m(nd.lo), s.radius_m(nd.hi));
        const double speed = speed_factor * r_max;
        const double rho_min = std::min(nd.rho_lo, nd.rho_hi) - 0.5 * speed * w;
        if (rho_min > 0.0) {
          const double lip = grad_factor * speed / rho_min;
          if (std::abs(nd.f_lo) + std::abs(nd.f_hi) > lip * w) continue;
        }
        if (w < h_min) continue;  // a touch, not a crossing
      } else {
        if (w < h_end) continue;  // the end itself is on the arc: nothing to find that close
      }
      const double mid = 0.5 * (nd.lo + nd.hi);
      double rho_mid = 0.0;
      const double f_mid = big_f(mid, rho_mid);
      if (top + 2 > static_cast<int>(stack.size())) return true;
      stack[static_cast<std::size_t>(top++)] = {nd.lo, mid, nd.f_lo, f_mid, nd.rho_lo, rho_mid};
      stack[static_cast<std::size_t>(top++)] = {mid, nd.hi, f_mid, nd.f_hi, rho_mid, nd.rho_hi};
    }
  }
  return false;
}

bool spiral_crosses_piece(const LogSpiral& s, double theta_lo, double theta_hi, const Piece& piece) {
  if (piece.kind == Piece::Kind::segment) return spiral_crosses_segment(s, theta_lo, theta_hi, piece.start_m, piece.end_m);
  return spiral_crosses_arc(s, theta_lo, theta_hi, piece.spiral, piece.theta_start_rad, piece.theta_end_rad);
}

}  // namespace demla::la::detail
