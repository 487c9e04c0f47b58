#pragma once
// Exact-in-principle tests of whether a new failure spiral crosses a profile piece between
// its two exits (the open arc: its end points are where it is meant to meet the profile).
//
// Segment: along the spiral, f(theta) = n . (p(theta) - P) has f' = r |n| sqrt(1+a^2) cos(...),
// so f has at most one critical point per pi of theta: the arc (span < pi) splits into at
// most two monotone pieces, each with at most one root, found by bracketing. No sampling.
//
// Arc (an older spiral about centre C): the older arc's angular wedge seen from C is the
// intersection of two half-planes, so the new spiral's parts inside it are found exactly as
// above; inside the wedge, F(theta) = ln(rho_C / r_old(sigma_C)) vanishes exactly where the
// spiral meets the old arc. Sign changes of F are searched with a Lipschitz bound on F'
// (|F'| <= sqrt(1+a'^2) |p'| / rho_C), so a sub-interval is discarded only when a root in it
// is impossible; the search refines where F comes near zero and gives up conservatively
// (reports a crossing) past a work budget.
#include "demla/la/geometry.hpp"

namespace demla::la::detail {

struct Box {
  double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;
  bool overlaps(const Box& o, double pad) const {
    return x_min <= o.x_max + pad && o.x_min <= x_max + pad && y_min <= o.y_max + pad && o.y_min <= y_max + pad;
  }
};

// Exact bounding box of the spiral arc between two angles (either order).
Box spiral_box(const LogSpiral& spiral, double theta_a_rad, double theta_b_rad);
Box segment_box(const Vec2& a_m, const Vec2& b_m);
Box piece_box(const Piece& piece);

// Roots in (theta_lo, theta_hi) of n . (p(theta) - P) on spiral, theta_hi - theta_lo < pi;
// an end where the function is zero to rounding is not reported. Returns the count (<= 2).
int line_roots(const LogSpiral& spiral, double theta_lo, double theta_hi, const Vec2& normal, const Vec2& point,
               double roots[2]);

// Does the open spiral arc (theta_lo, theta_hi) cross the closed segment [a, b]?
bool spiral_crosses_segment(const LogSpiral& spiral, double theta_lo, double theta_hi, const Vec2& a_m,
                            const Vec2& b_m);

// Does the open spiral arc (theta_lo, theta_hi) cross the arc of `other` between sigma_a and
// sigma_b (either order, span < pi)?
bool spiral_crosses_arc(const LogSpiral& spiral, double theta_lo, double theta_hi, const LogSpiral& other,
                        double sigma_a_rad, double sigma_b_rad);

// Dispatch on the piece kind (the whole piece).
bool spiral_crosses_piece(const LogSpiral& spiral, double theta_lo, double theta_hi, const Piece& piece);

}  // namespace demla::la::detail
