#pragma once
// Closed-form area and first moments of regions bounded by segments and log-spiral arcs, by
// Green's theorem: for a closed boundary traversed once,
//   area = 1/2 loop(x dy - y dx),  Sx = int x dA = 1/3 loop x (x dy - y dx),
//   Sy = int y dA = 1/3 loop y (x dy - y dx).
// Each piece contributes its part of the loop integral exactly (counter-clockwise loops give
// positive area). Coordinates are taken relative to an origin, so Sx about the origin is the
// first moment about the vertical through it.
#include "demla/la/geometry.hpp"

namespace demla::la::detail {

struct AreaMoments {
  double area_m2 = 0.0;
  double sx_m3 = 0.0;  // int x dA relative to the origin
  double sy_m3 = 0.0;  // int y dA relative to the origin

  AreaMoments& operator+=(const AreaMoments& o) {
    area_m2 += o.area_m2;
    sx_m3 += o.sx_m3;
    sy_m3 += o.sy_m3;
    return *this;
  }
  AreaMoments operator-() const { return {-area_m2, -sx_m3, -sy_m3}; }
};

// Straight piece from a to b (the polygon formulas).
AreaMoments segment_contribution(const Vec2& a_m, const Vec2& b_m, const Vec2& origin_m);

// Spiral arc from theta_a to theta_b (either order): the sliver between the arc and its
// chord (taken about the arc's start; a power series in the span for short arcs, whose
// closed form would cancel to O(span^3)) plus the chord. The second form takes the arc's end
// points as given (exact exits or snapped profile vertices) for the chord.
AreaMoments arc_contribution(const LogSpiral& spiral, double theta_a_rad, double theta_b_rad,
                             const Vec2& origin_m);
AreaMoments arc_contribution(const LogSpiral& spiral, double theta_a_rad, double theta_b_rad, const Vec2& pa_m,
                             const Vec2& pb_m, const Vec2& origin_m);

// Part of a profile piece, from param_from to param_to (segment t or arc theta).
AreaMoments piece_contribution(const Piece& piece, double param_from, double param_to, const Vec2& origin_m);

}  // namespace demla::la::detail
