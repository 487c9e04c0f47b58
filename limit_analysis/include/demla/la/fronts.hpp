#pragma once
// Non-uniform weathering (Utili & Nova 2008, section 5.4, eqs. 4-7): a cohesion field c(x, y, t)
// set by two weathering fronts moving inwards from the ORIGINAL exposed surfaces, and the
// log-spiral dissipation in such a field by quadrature (the weight's work is unchanged).
//
// Frame: the limit analysis's own (geometry.hpp, profile.hpp): x horizontal pointing into the
// soil, y up, the original toe at the origin; the original face runs from the toe to the
// original crest (H cot beta, H), the original top is y = H behind it; soil lies behind the face
// (x > y cot beta) and below the top. The field is fixed in this frame: failures move the
// profile, never the fronts.
//
// The fronts (eq. 4): the vertical front is at the horizontal distance vx t behind the original
// face, the horizontal one at the depth vy t below the original top. For a point at the
// horizontal distance d_face = x - y cot(beta) behind the original face and the depth d_top =
// H - y below the original top (eqs. 5, 7):
//   Dx = clip((vx t - d_face) / delta_x, 0, 1),  delta_x = vx / vD,
//   Dy = clip((vy t - d_top) / delta_y, 0, 1),   delta_y = vy / vD,
//   D = min(1, sqrt(Dx^2 + Dy^2)),  c = c_ini (1 - D)  (eq. 6).
// The paper writes Dx = (x_front - x) / delta_x with x measured from the original face into the
// soil and Dy = (y - y_front) / delta_y with y_front = H - vy t: the same ramps. Where it differs
// from the brief's wording it is followed: D is the paper's sqrt(Dx^2 + Dy^2), capped at 1 (the
// paper only says D is 1 in the fully weathered zone; without the cap c would turn negative).
// A zero speed makes its ramp zero everywhere. The paper weathers the cliff (the face and the
// top); outside it, this extension: the vertical front acts only at the toe level or above
// (y >= 0: the face does not reach lower), the horizontal one only behind the original face
// (d_face >= 0: the top does not reach in front of it); the ground in front of and below the
// toe (x < 0, y < 0) stays intact.
#include <limits>

#include "demla/la/geometry.hpp"
#include "demla/la/mechanism.hpp"
#include "demla/la/profile.hpp"

namespace demla::la {

// The paper's four parameters: plain data with defaults (the clay of set (a), vx = 0.5 vy),
// validated once.
struct WeatheringFronts {
  double c_ini_Pa = 500.0e3;   // initial (intact) cohesion, > 0
  double vx_m_per_yr = 0.35;   // vertical front's speed, inwards from the original face, >= 0
  double vy_m_per_yr = 0.7;    // horizontal front's speed, down from the original top, >= 0
  double vD_per_yr = 0.61;     // damage rate (eq. 7), > 0

  double delta_x_m() const { return vx_m_per_yr / vD_per_yr; }  // ramp width behind the vertical front
  double delta_y_m() const { return vy_m_per_yr / vD_per_yr; }  // ramp width below the horizontal front
  // Throws std::invalid_argument("fronts.<field> = <value>: must be <range>").
  void validate() const;
};

// The damage at a point and time: each front's ramp and their combination.
struct Damage {
  double Dx = 0.0;  // vertical front's ramp, [0, 1]
  double Dy = 0.0;  // horizontal front's ramp, [0, 1]
  double D = 0.0;   // min(1, sqrt(Dx^2 + Dy^2))
};

// A cohesion that varies in space and falls in time: c(p, t) = c_ref * relative_cohesion(p, t),
// non-increasing in t at every point. Points in metres in the frame above, times in years.
class CohesionField {
 public:
  virtual ~CohesionField() = default;
  virtual double reference_cohesion_Pa() const = 0;  // c_ref (> 0)
  // c / c_ref in [0, 1].
  virtual double relative_cohesion(const Vec2& p_m, double t_yr) const = 0;
  // A label of the smooth piece of the field p lies on at t: where it changes along a path the
  // field has a kink (or a jump), where the quadrature splits.
  virtual int branch(const Vec2& p_m, double t_yr) const = 0;
  // The earliest time >= 0 at which c(p) = 0 (infinity: never).
  virtual double zero_time_yr(const Vec2& p_m) const = 0;
};

// The fronts' field of a slope of height_m and face angle beta_rad (the header's formulas).
class FrontsField final : public CohesionField {
 public:
  // Validates fronts; height_m > 0, beta_rad in (0, pi/2] (std::invalid_argument).
  FrontsField(const WeatheringFronts& fronts, double height_m, double beta_rad);
  double reference_cohesion_Pa() const override { return fronts_.c_ini_Pa; }
  double relative_cohesion(const Vec2& p_m, double t_yr) const override { return 1.0 - damage(p_m, t_yr).D; }
  // Branch: Dx's piece (0 zero, 1 ramp, 2 one) + 3 * Dy's + 9 * (the cap at 1 holds).
  int branch(const Vec2& p_m, double t_yr) const override;
  // Closed form: with a = d_face / delta_x and b = d_top / delta_y (infinite for a zero speed or
  // outside the front's reach), D reaches 1 at vD t = min(a, b) + 1 when |a - b| >= 1, else at
  // ((a + b) + sqrt(2 - (a - b)^2)) / 2 (both ramps on: (vD t - a)^2 + (vD t - b)^2 = 1).
  double zero_time_yr(const Vec2& p_m) const override;
  Damage damage(const Vec2& p_m, double t_yr) const;
  const WeatheringFronts& fronts() const { return fronts_; }

 private:
  WeatheringFronts fronts_;
  double height_m_;
  double cot_beta_;
};

// A cohesion uniform in space and linear in time, c = c_ini max(0, 1 - k t): uniform weathering
// at a constant rate, the closed-form check of the time root (t_k = (1 - c_k gamma H / c_ini) / k).
class UniformDecayField final : public CohesionField {
 public:
  // c_ini_Pa > 0, rate_per_yr >= 0 (std::invalid_argument).
  UniformDecayField(double c_ini_Pa, double rate_per_yr);
  double reference_cohesion_Pa() const override { return c_ini_Pa_; }
  double relative_cohesion(const Vec2& p_m, double t_yr) const override;
  int branch(const Vec2& p_m, double t_yr) const override;
  double zero_time_yr(const Vec2& p_m) const override;

 private:
  double c_ini_Pa_;
  double rate_per_yr_;
};

// How field_r2_integral integrates: the arc is sampled at `samples` + 1 equally spaced angles,
// each change of the field's branch between neighbours is located by bisection (to rounding in
// theta) and the arc split there; each smooth piece is integrated by 15-point Gauss-Kronrod
// (Boost.Math's rule), bisected while its error estimate exceeds tolerance_rel of the piece's
// first estimate (halved with each bisection), up to max_depth times. A kink the samples miss
// (two changes between neighbours) is still resolved by the bisections, only more slowly.
struct FieldQuadrature {
  int samples = 64;              // [2, 100000]
  double tolerance_rel = 1e-10;  // (0, 1e-3]
  int max_depth = 15;            // Gauss-Kronrod bisections per piece, [1, 30]
  void validate() const;         // std::invalid_argument naming the field and range
};

// The dissipation of a mechanism per unit c_ref and unit angular velocity in a field at time
// t_yr: the integral of (c / c_ref)(x(theta), y(theta), t) r(theta)^2 dtheta along its spiral
// from theta0 to thetah (the velocity jump omega r makes the angle phi with the spiral: it
// dissipates c cos(phi) omega r per unit length, and an arc is r dtheta / cos(phi) long, so
// c omega r^2 dtheta; the closed form takes c out of the integral). The mechanism's lengths
// are in units of length_unit_m (the searches run in units of H), the field is evaluated at its
// points times length_unit_m, and the result is in length_unit_m^2. A uniform field c_ref gives
// dissipation_m2. Cracked mechanisms are refused (std::invalid_argument): a crack's tension
// cut-off in a field is not implemented.
double field_r2_integral(const Mechanism& mechanism, const CohesionField& field, double t_yr,
                         double length_unit_m = 1.0, const FieldQuadrature& quadrature = {});

// The earliest time at which a point of the profile's face (toe to crest, the crest included)
// whose face is steeper than atan(tan_phi) is cohesionless, and that point; the face is sampled
// at 64 equally spaced parameters per piece. A cohesionless layer on a face steeper than phi
// cannot stand: mechanisms inside it dissipate nothing. Profile in units of length_unit_m.
struct FaceZero {
  double time_yr = std::numeric_limits<double>::infinity();  // infinity: never
  Vec2 point_m{0.0, 0.0};                                    // in metres
};
FaceZero steep_face_zero(const Profile& profile, double tan_phi, const CohesionField& field,
                         double length_unit_m = 1.0);

}  // namespace demla::la
