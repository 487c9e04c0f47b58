#pragma once
// Geometric primitives of the limit analysis: points, log spirals, and the pieces (straight
// segments and log-spiral arcs) a slope profile is made of. Lengths in metres, angles in
// radians.
//
// Frame (Chen 1975): x horizontal pointing into the soil (behind the face), y up; the toe of
// the original slope is the origin. Spiral angles theta are measured CLOCKWISE from the +x
// axis, so a spiral point is  centre + r(theta) (cos theta, -sin theta), and the radius grows
// with theta: a failure spiral runs from its upper exit (theta0, radius r0) down to its lower
// exit (thetah > theta0).
#include <Eigen/Core>

namespace demla::la {

using Vec2 = Eigen::Vector2d;

// Log spiral r(theta) = r0_m exp((theta - theta0_rad) tan_phi) about centre_m; tan_phi = 0 is
// the circle of radius r0_m. Every formula below is continuous in tan_phi -> 0.
struct LogSpiral {
  Vec2 centre_m{0.0, 0.0};
  double r0_m = 1.0;        // radius at theta0_rad
  double theta0_rad = 0.0;  // reference angle (the upper exit of a failure spiral)
  double tan_phi = 0.0;     // growth rate: tangent of the friction angle, >= 0

  double radius_m(double theta_rad) const;
  Vec2 point_m(double theta_rad) const;
  // dp/dtheta (not normalised): the direction of travel towards larger theta.
  Vec2 derivative_m(double theta_rad) const;
  // Signed integral of r^2 dtheta from theta_a to theta_b (m^2): the dissipation of the
  // velocity jump along the arc per unit cohesion and unit angular velocity.
  double r2_integral_m2(double theta_a_rad, double theta_b_rad) const;
  // Signed arc length from theta_a to theta_b.
  double arc_length_m(double theta_a_rad, double theta_b_rad) const;
  // The angle reached from theta_a after a signed arc length (inverse of arc_length_m).
  double theta_after_length(double theta_a_rad, double length_m) const;

  // The spiral of growth tan_phi that leaves `upper` (at theta0) and, after turning clockwise
  // by span_rad in (0, pi), reaches `lower` (at theta0 + span_rad). Closed form: lower - O =
  // k e^{-i span} (upper - O) with k = exp(span tan_phi).
  static LogSpiral through(const Vec2& upper_m, const Vec2& lower_m, double span_rad, double tan_phi);
};

// One piece of a profile, traversed in profile order (from the front ground, through the toe
// and up the face, to the top). A segment is parametrised by t in [0, 1]; an arc by its
// spiral angle, from theta_start_rad to theta_end_rad (either order).
struct Piece {
  enum class Kind { segment, arc };
  Kind kind = Kind::segment;
  Vec2 start_m{0.0, 0.0};
  Vec2 end_m{0.0, 0.0};
  LogSpiral spiral;              // arc only
  double theta_start_rad = 0.0;  // arc only
  double theta_end_rad = 0.0;    // arc only

  static Piece segment(const Vec2& start_m, const Vec2& end_m);
  static Piece arc(const LogSpiral& spiral, double theta_start_rad, double theta_end_rad);

  double start_param() const { return kind == Kind::segment ? 0.0 : theta_start_rad; }
  double end_param() const { return kind == Kind::segment ? 1.0 : theta_end_rad; }
  Vec2 point_m(double param) const;
  // Unit tangent in profile order at param.
  Vec2 direction(double param) const;
  double length_m() const;
  // Parameter at a distance length_m from the start, along the piece.
  double param_at_length(double length_m) const;
  // Whether param lies within the piece's range (with a relative slack).
  bool contains_param(double param, double slack = 0.0) const;
};

// z-component of the cross product a x b.
inline double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace demla::la
