#pragma once
// Independent reference computations for the limit-analysis tests. They share no code with
// the library's integrals: a block is integrated in polar coordinates about the spiral's
// centre (adaptive Gauss-Kronrod from Boost.Math, the profile found along each ray by root
// bracketing), and "inside the soil" is a ray-casting test against a dense polyline.
#include <boost/math/quadrature/gauss.hpp>
#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <boost/math/tools/roots.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "demla/la/mechanism.hpp"
#include "demla/la/profile.hpp"
#include "demla/la/sequence.hpp"

namespace demla::test {

using la::Vec2;

// The intact straight slope of face angle beta_deg and height 1, as the library builds it.
inline la::Profile unit_slope(double beta_deg) {
  la::SequenceScene s;
  s.beta_deg = beta_deg;
  s.phi_deg = 0.0;
  s.height_m = 1.0;
  return la::initial_profile(s);
}

inline Vec2 ray_dir(double theta) { return {std::cos(theta), -std::sin(theta)}; }
inline double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// All distances rho > 0 at which the ray O + rho e(theta) meets a profile piece.
inline void ray_hits(const la::Piece& piece, const Vec2& o, double theta, std::vector<double>& out) {
  const Vec2 e = ray_dir(theta);
  if (piece.kind == la::Piece::Kind::segment) {
    const Vec2 d = piece.end_m - piece.start_m;
    const double den = cross2(e, d);
    if (den == 0.0) return;
    const double t = cross2(e, o - piece.start_m) / den;
    if (t < -1e-13 || t > 1.0 + 1e-13) return;
    const double rho = e.dot(piece.start_m + t * d - o);
    if (rho > 0.0) out.push_back(rho);
    return;
  }
  // Arc: bracket the sign changes of cross(e, p(sigma) - O) on a fine sampling, then solve.
  const auto g = [&](double s) { return cross2(e, piece.spiral.point_m(s) - o); };
  const double s0 = piece.theta_start_rad;
  const double s1 = piece.theta_end_rad;
  constexpr int n = 400;
  double prev_s = s0;
  double prev_g = g(s0);
  for (int i = 1; i <= n; ++i) {
    const double s = s0 + (s1 - s0) * i / n;
    const double gv = g(s);
    if (prev_g == 0.0 || (prev_g < 0.0) != (gv < 0.0)) {
      double root = prev_s;
      if (prev_g != 0.0) {
        std::uintmax_t it = 200;
        const auto r = boost::math::tools::toms748_solve(g, std::min(prev_s, s), std::max(prev_s, s),
                                                         prev_s < s ? prev_g : gv, prev_s < s ? gv : prev_g,
                                                         boost::math::tools::eps_tolerance<double>(52), it);
        root = 0.5 * (r.first + r.second);
      }
      const double rho = e.dot(piece.spiral.point_m(root) - o);
      if (rho > 0.0) out.push_back(rho);
    }
    prev_s = s;
    prev_g = gv;
  }
}

struct PolarBlock {
  double area_m2 = 0.0;
  double first_moment_m3 = 0.0;  // about the vertical through the centre
  double dissipation_m2 = 0.0;   // integral of r^2 dtheta
  double vertical_moment_m3 = 0.0;  // integral of (y - y_centre) dA (when asked for)
};

// The block of mechanism m on profile p, integrated as {theta0 < theta < thetah,
// rho_profile(theta) < rho < r(theta)}. Requires the block to be star-shaped from the centre
// (one profile crossing per ray), else throws: the reference never silently guesses.
// adaptive: Gauss-Kronrod with error control (tests of the integrals); otherwise a fixed
// 30-point Gauss rule per smooth sub-interval (fast enough for brute-force searches).
inline PolarBlock polar_block(const la::Profile& p, const la::Mechanism& m, bool adaptive = true,
                              bool vertical = false) {
  const Vec2 o = m.spiral.centre_m;
  const double t0 = m.theta0_rad;
  const double th = m.thetah_rad;
  // The chain of pieces bounding the block, lower exit to upper exit.
  std::vector<la::Piece> chain;
  {
    la::Piece first = p.pieces()[m.lower_exit.piece];
    if (first.kind == la::Piece::Kind::segment) first.start_m = m.lower_exit.point_m;
    else first.theta_start_rad = m.lower_exit.param;
    chain.push_back(first);
    for (std::size_t i = m.lower_exit.piece + 1; i < p.top_piece(); ++i) chain.push_back(p.pieces()[i]);
    chain.push_back(la::Piece::segment(p.crest_m(), m.upper_exit.point_m));
  }
  auto rho_profile = [&](double theta) {
    std::vector<double> hits;
    for (const auto& piece : chain) ray_hits(piece, o, theta, hits);
    std::sort(hits.begin(), hits.end());
    // Hits at shared vertices are counted twice: merge them.
    std::vector<double> uniq;
    for (double h : hits) {
      if (uniq.empty() || h - uniq.back() > 1e-9 * (1.0 + h)) uniq.push_back(h);
    }
    if (uniq.size() != 1) throw std::runtime_error("polar_block: block not star-shaped from the centre");
    return uniq.front();
  };
  // Break the angle range where the ray passes a vertex of the chain.
  std::vector<double> knots{t0, th};
  const double mid = 0.5 * (t0 + th);
  for (const auto& piece : chain) {
    for (const Vec2& v : {piece.start_m, piece.end_m}) {
      double a = -std::atan2(v.y() - o.y(), v.x() - o.x());
      while (a < mid - std::numbers::pi) a += 2.0 * std::numbers::pi;
      while (a > mid + std::numbers::pi) a -= 2.0 * std::numbers::pi;
      if (a > t0 + 1e-12 && a < th - 1e-12) knots.push_back(a);
    }
  }
  std::sort(knots.begin(), knots.end());
  PolarBlock out;
  using GK = boost::math::quadrature::gauss_kronrod<double, 61>;
  using G30 = boost::math::quadrature::gauss<double, 30>;
  auto integrate = [&](auto f, double a, double b) {
    return adaptive ? GK::integrate(f, a, b, 10, 1e-13) : G30::integrate(f, a, b);
  };
  for (std::size_t i = 0; i + 1 < knots.size(); ++i) {
    const double a = knots[i];
    const double b = knots[i + 1];
    if (b - a < 1e-15) continue;
    out.area_m2 += integrate(
        [&](double t) {
          const double r = m.spiral.radius_m(t);
          const double q = rho_profile(t);
          return 0.5 * (r * r - q * q);
        },
        a, b);
    out.first_moment_m3 += integrate(
        [&](double t) {
          const double r = m.spiral.radius_m(t);
          const double q = rho_profile(t);
          return std::cos(t) * (r * r * r - q * q * q) / 3.0;
        },
        a, b);
    out.dissipation_m2 += integrate(
        [&](double t) {
          const double r = m.spiral.radius_m(t);
          return r * r;
        },
        a, b);
    // A point at angle t and distance rho from the centre has y - y_centre = -rho sin t.
    if (vertical) {
      out.vertical_moment_m3 += integrate(
          [&](double t) {
            const double r = m.spiral.radius_m(t);
            const double q = rho_profile(t);
            return -std::sin(t) * (r * r * r - q * q * q) / 3.0;
          },
          a, b);
    }
  }
  return out;
}

// "Is this point in the soil?" for a profile, by casting a ray straight down and counting
// the profile pieces it crosses (the soil is below the chain; far below, everything is soil).
// Arcs are split where x(sigma) turns (tan sigma = tan phi, every pi), and each monotone part
// is solved by bisection. Built once per profile.
class SoilTest {
 public:
  explicit SoilTest(const la::Profile& p) : p_(p) {
    for (const la::Piece& piece : p.pieces()) {
      Part part;
      part.piece = &piece;
      if (piece.kind == la::Piece::Kind::segment) {
        part.knots = {0.0, 1.0};
      } else {
        const double lo = std::min(piece.theta_start_rad, piece.theta_end_rad);
        const double hi = std::max(piece.theta_start_rad, piece.theta_end_rad);
        part.knots.push_back(lo);
        const double base = std::atan(piece.spiral.tan_phi);
        for (double t = base + std::ceil((lo - base) / std::numbers::pi) * std::numbers::pi; t < hi;
             t += std::numbers::pi)
          part.knots.push_back(t);
        part.knots.push_back(hi);
      }
      for (double k : part.knots) part.x_at_knot.push_back(piece.point_m(k).x());
      parts_.push_back(part);
    }
  }

  bool inside(const Vec2& q) const {
    int crossings = 0;
    for (const Part& part : parts_) {
      for (std::size_t i = 0; i + 1 < part.knots.size(); ++i) {
        double a = part.knots[i];
        double b = part.knots[i + 1];
        double fa = part.x_at_knot[i] - q.x();
        double fb = part.x_at_knot[i + 1] - q.x();
        if ((fa < 0.0) == (fb < 0.0)) continue;  // half-open: a vertex counts once
        if (part.piece->kind == la::Piece::Kind::segment) {
          const Vec2 p0 = part.piece->start_m;
          const Vec2 p1 = part.piece->end_m;
          const double y = p0.y() + (p1.y() - p0.y()) * (q.x() - p0.x()) / (p1.x() - p0.x());
          if (y < q.y()) ++crossings;
          continue;
        }
        for (int it = 0; it < 60; ++it) {
          const double m = 0.5 * (a + b);
          const double fm = part.piece->point_m(m).x() - q.x();
          if ((fm < 0.0) == (fa < 0.0)) {
            a = m;
            fa = fm;
          } else {
            b = m;
          }
        }
        if (part.piece->point_m(0.5 * (a + b)).y() < q.y()) ++crossings;
      }
    }
    return crossings % 2 == 0;
  }

  // Distance from q to the profile, by fine sampling of the pieces near q.
  double distance(const Vec2& q) const {
    double d = std::numeric_limits<double>::infinity();
    for (const la::Piece& piece : p_.pieces()) {
      const int n = piece.kind == la::Piece::Kind::segment ? 1 : 4000;
      la::Vec2 prev = piece.point_m(piece.start_param());
      for (int i = 1; i <= n; ++i) {
        const la::Vec2 cur = piece.point_m(piece.start_param() + (piece.end_param() - piece.start_param()) * i / n);
        const la::Vec2 ab = cur - prev;
        const double t = ab.squaredNorm() > 0 ? std::clamp((q - prev).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
        d = std::min(d, (prev + t * ab - q).norm());
        prev = cur;
      }
    }
    return d;
  }

 private:
  struct Part {
    const la::Piece* piece = nullptr;
    std::vector<double> knots;
    std::vector<double> x_at_knot;
  };
  const la::Profile& p_;
  std::vector<Part> parts_;
};

// How far (metres) the open spiral of m gets outside the soil: 0 when it stays inside
// (points within touch_m of the profile count as on it). n samples; with stop_at_first the
// scan ends at the first point found outside (enough to prove a rejection).
inline double worst_excursion_outside(const SoilTest& soil, const la::Mechanism& m, int n, double touch_m,
                                      bool stop_at_first = false) {
  double worst = 0.0;
  for (int i = 1; i < n; ++i) {
    const double t = m.theta0_rad + (m.thetah_rad - m.theta0_rad) * i / n;
    const Vec2 q = m.spiral.point_m(t);
    if (!soil.inside(q)) {
      const double d = soil.distance(q);
      if (d > touch_m) {
        worst = std::max(worst, d);
        if (stop_at_first) break;
      }
    }
  }
  return worst;
}

inline double worst_excursion_outside(const la::Profile& p, const la::Mechanism& m, int n = 2000,
                                      double touch_m = 1e-9) {
  return worst_excursion_outside(SoilTest(p), m, n, touch_m);
}

// Brute force over toe mechanisms of a straight slope of height p.height_m(), parametrised
// as Chen does by (theta0, thetah) with the height fixing r0: c/(gamma H) = M / (H D) by polar
// quadrature, on a 1-degree grid then three 21 x 21 zooms around the best point. Shares no
// code with the library's search or integrals.
struct BruteToe {
  double c = -1.0, t0 = 0.0, th = 0.0;
};

// kh: pseudo-static seismic coefficient (horizontal body force kh gamma towards the face):
// c/(gamma H) = (M - kh V) / (H D), V the vertical moment about the centre.
inline double brute_toe_value(const la::Profile& p, double a, double t0, double th, double kh = 0.0) {
  if (!(th > t0)) return -1.0;
  const double h = p.height_m();
  const double k = std::exp(a * (th - t0));
  const double den = k * std::sin(th) - std::sin(t0);
  if (!(den > 0.0)) return -1.0;
  la::Mechanism m;
  m.spiral.r0_m = h / den;
  m.spiral.theta0_rad = t0;
  m.spiral.tan_phi = a;
  // Put the spiral's lower end on the toe.
  m.spiral.centre_m = Vec2(0.0, 0.0) - m.spiral.radius_m(th) * Vec2(std::cos(th), -std::sin(th));
  m.theta0_rad = t0;
  m.thetah_rad = th;
  const Vec2 upper = m.spiral.point_m(t0);
  if (!(upper.x() > p.crest_m().x() + 1e-9)) return -1.0;
  m.lower_exit = p.face_point(0.0);
  m.upper_exit = p.top_point(upper.x());
  if (worst_excursion_outside(p, m, 300, 1e-9) > 0.0) return -1.0;
  try {
    const PolarBlock b = polar_block(p, m, false, kh != 0.0);
    const double work = b.first_moment_m3 - kh * b.vertical_moment_m3;
    if (!(b.area_m2 > 0.0) || !(work > 0.0)) return -1.0;
    return work / (h * b.dissipation_m2);
  } catch (const std::runtime_error&) {
    return -1.0;
  }
}

inline BruteToe brute_force_toe(const la::Profile& p, double a, double kh = 0.0) {
  constexpr double deg = std::numbers::pi / 180.0;
  BruteToe best;
  double step = 1.0 * deg;
  const double c0 = 45.0 * deg;
  const double ch = 90.0 * deg;
  int half = 45;
  for (int level = 0; level < 4; ++level) {
    const double b0 = best.c > 0 ? best.t0 : c0;
    const double bh = best.c > 0 ? best.th : ch;
    for (int i = -half; i <= half; ++i) {
      for (int j = -half; j <= half; ++j) {
        const double t0 = b0 + i * step;
        const double th = bh + j * step;
        if (th - t0 > 2.0) continue;  // the library's span range
        const double v = brute_toe_value(p, a, t0, th, kh);
        if (v > best.c) best = {v, t0, th};
      }
    }
    step /= 10.0;
    half = 10;
  }
  return best;
}

}  // namespace demla::test

namespace demla::test {

// Brute-force search over phi = 0 circles on a straight slope of height 1 and face angle
// beta (toe at the origin, front ground y = 0, top y = 1), independent of the library: the
// lower exit on the front ground at x = -D (0 <= D <= max_front), the upper exit on the top
// at x = U, the centre at height yc >= 1 on the chord's bisector (so the arc between the
// exits is the lower branch y = yc - sqrt(R^2 - (x - xc)^2)). The block {arc < y < ground}
// is integrated in x (30-point Gauss per smooth piece); the arc must stay below the ground
// (checked on 400 points). c/(gamma H) = first moment about the centre / (R^2 span).
struct CircleBrute {
  double c_over_gammaH = -1.0;
  double front_D = 0.0, upper_U = 0.0, centre_y = 0.0;
};

inline double circle_value(double beta_rad, double D, double U, double yc) {
  const double cotb = beta_rad >= 0.5 * std::numbers::pi - 1e-12 ? 0.0 : 1.0 / std::tan(beta_rad);
  if (!(U > cotb) || D < 0.0 || yc < 1.0) return -1.0;
  const auto ground = [&](double x) { return x <= 0.0 ? 0.0 : x >= cotb ? 1.0 : x * std::tan(beta_rad); };
  const double xc = (U * U - D * D + 1.0 - 2.0 * yc) / (2.0 * (U + D));
  const double r = std::hypot(xc + D, yc);
  const auto arc = [&](double x) { return yc - std::sqrt(std::max(r * r - (x - xc) * (x - xc), 0.0)); };
  for (int i = 1; i < 400; ++i) {
    const double x = -D + (U + D) * i / 400.0;
    if (ground(x) - arc(x) < -1e-12) return -1.0;
  }
  using G30 = boost::math::quadrature::gauss<double, 30>;
  const auto f = [&](double x) { return (x - xc) * (ground(x) - arc(x)); };
  const double knots[4] = {-D, 0.0, cotb, U};
  double work = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (knots[i + 1] > knots[i]) work += G30::integrate(f, knots[i], knots[i + 1]);
  }
  const double span = std::atan2(1.0 - yc, U - xc) - std::atan2(-yc, -D - xc);
  if (!(span > 0.0) || !(work > 0.0)) return -1.0;
  return work / (r * r * span);
}

inline CircleBrute circle_brute_force(double beta_rad, double max_front) {
  const double cotb = beta_rad >= 0.5 * std::numbers::pi - 1e-12 ? 0.0 : 1.0 / std::tan(beta_rad);
  CircleBrute best;
  auto consider = [&](double D, double U, double yc) {
    const double v = circle_value(beta_rad, D, U, yc);
    if (v > best.c_over_gammaH) best = {v, D, U, yc};
  };
  // Log-spaced grid (D = 0 included), then six zooms of a 21^3 grid around the best point.
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 40; ++j)
      for (int k = 0; k <= 40; ++k)
        consider(i == 0 ? 0.0 : max_front * std::pow(1e-3, 1.0 - i / 40.0), cotb + 20.0 * std::pow(1e-3, 1.0 - j / 40.0),
                 1.0 + 30.0 * std::pow(1e-3, 1.0 - k / 40.0));
  for (int level = 0; level < 6; ++level) {
    const double s = 0.1 * std::pow(0.3, level);
    const CircleBrute b = best;
    for (int i = -10; i <= 10; ++i)
      for (int j = -10; j <= 10; ++j)
        for (int k = -10; k <= 10; ++k) {
          const double D = b.front_D == 0.0 ? (i <= 0 ? 0.0 : 1e-3 * std::exp(s * i)) : std::min(max_front, b.front_D * std::exp(s * i));
          consider(D, cotb + (b.upper_U - cotb) * std::exp(s * j), 1.0 + (b.centre_y - 1.0) * std::exp(s * k));
        }
  }
  return best;
}

// The best circle of circle_value whose front exit lies exactly D in front of the toe: log
// grids over the upper exit and the centre's height, both scaled with D + cot(beta) (the
// circle's size), then eight zooms.
inline double best_circle_at(double beta_rad, double D) {
  const double cotb = beta_rad >= 0.5 * std::numbers::pi - 1e-12 ? 0.0 : 1.0 / std::tan(beta_rad);
  const double size = 3.0 * (D + cotb + 1.0);
  double best = -1.0, bu = 0.0, by = 0.0;
  for (int j = 0; j <= 60; ++j)
    for (int k = 0; k <= 60; ++k) {
      const double u = cotb + size * std::pow(1e-3, 1.0 - j / 60.0);
      const double yc = 1.0 + size * std::pow(1e-3, 1.0 - k / 60.0);
      const double v = circle_value(beta_rad, D, u, yc);
      if (v > best) best = v, bu = u, by = yc;
    }
  for (int level = 0; level < 8; ++level) {
    const double s = 0.1 * std::pow(0.4, level);
    const double u0 = bu, y0 = by;
    for (int j = -10; j <= 10; ++j)
      for (int k = -10; k <= 10; ++k) {
        const double u = cotb + (u0 - cotb) * std::exp(s * j);
        const double yc = 1.0 + (y0 - 1.0) * std::exp(s * k);
        const double v = circle_value(beta_rad, D, u, yc);
        if (v > best) best = v, bu = u, by = yc;
      }
  }
  return best;
}

// Brute force over log-spiral mechanisms of a straight slope whose lower exit lies on the
// front ground D in front of the toe (D = 0: the toe) and whose upper exit is on the top at
// x = U, turning clockwise by span. The spiral is built here: with z = x + i y and clockwise
// angles a point is O + r e^{-i theta}, so P_lower - O = e^{a span} e^{-i span} (P_upper - O).
// The block by polar quadrature, admissibility by dense sampling, kh as in brute_toe_value.
struct SpiralBrute {
  double c = -1.0, D = 0.0, U = 0.0, span = 0.0;
};

inline double spiral_value(const la::Profile& p, double a, double D, double U, double span, double kh = 0.0) {
  const double h = p.height_m();
  if (!(U > p.crest_m().x()) || D < 0.0 || !(span > 0.0 && span < std::numbers::pi)) return -1.0;
  const std::complex<double> pu(U, h), pl(-D, 0.0);
  const std::complex<double> q = std::exp(a * span) * std::exp(std::complex<double>(0.0, -span));
  const std::complex<double> o = (q * pu - pl) / (q - 1.0);
  la::Mechanism m;
  m.spiral.centre_m = Vec2(o.real(), o.imag());
  m.spiral.r0_m = std::abs(pu - o);
  m.spiral.theta0_rad = -std::arg(pu - o);
  m.spiral.tan_phi = a;
  m.theta0_rad = m.spiral.theta0_rad;
  m.thetah_rad = m.theta0_rad + span;
  m.lower_exit = D == 0.0 ? p.face_point(0.0) : p.front_point(D);
  m.upper_exit = p.top_point(U);
  if (worst_excursion_outside(p, m, 400, 1e-9) > 0.0) return -1.0;
  try {
    const PolarBlock b = polar_block(p, m, false, kh != 0.0);
    const double work = b.first_moment_m3 - kh * b.vertical_moment_m3;
    if (!(b.area_m2 > 0.0) || !(work > 0.0)) return -1.0;
    return work / (h * b.dissipation_m2);
  } catch (const std::runtime_error&) {
    return -1.0;
  }
}

// Log grids over D (0 and [1e-3, d_max]) and U - crest ([1e-3, u_max]), a linear one over
// span ([0.05, 3]), then six zooms around the best point. p must reach d_max in front of the
// toe and u_max behind the crest.
inline SpiralBrute spiral_brute_force(const la::Profile& p, double a, double d_max, double u_max, double kh = 0.0) {
  SpiralBrute best;
  const double crest = p.crest_m().x();
  auto consider = [&](double D, double U, double span) {
    const double v = spiral_value(p, a, D, U, span, kh);
    if (v > best.c) best = {v, D, U, span};
  };
  constexpr int n = 24;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      for (int k = 0; k <= n; ++k)
        consider(i == 0 ? 0.0 : d_max * std::pow(1e-3, 1.0 - double(i) / n),
                 crest + u_max * std::pow(1e-3, 1.0 - double(j) / n), 0.05 + 2.95 * k / n);
  for (int level = 0; level < 6; ++level) {
    const double s = 0.15 * std::pow(0.35, level);
    const SpiralBrute b = best;
    for (int i = -5; i <= 5; ++i)
      for (int j = -5; j <= 5; ++j)
        for (int k = -5; k <= 5; ++k) {
          const double D = b.D == 0.0 ? (i <= 0 ? 0.0 : 1e-3 * std::exp(s * i)) : b.D * std::exp(s * i);
          consider(D, crest + (b.U - crest) * std::exp(s * j), std::min(3.1, b.span * std::exp(s * k)));
        }
  }
  return best;
}

// Culmann's plane wedge through the toe of a straight slope: gamma H / c.
inline double culmann_gammaH_over_c(double phi_rad, double beta_rad) {
  return 4.0 * std::sin(beta_rad) * std::cos(phi_rad) / (1.0 - std::cos(beta_rad - phi_rad));
}

}  // namespace demla::test
