#pragma once
// A log-spiral rotational mechanism cut from a profile: a rigid block bounded by the profile
// (from the lower exit up to the upper exit on the top) and the spiral, rotating about the
// spiral's centre. Work of gravity = gamma * omega * (first moment of the block about the
// vertical through the centre); dissipation = c * omega * integral of r^2 dtheta. Both are
// exact: closed-form Green's-theorem integrals over the block's boundary pieces.
#include <string_view>

#include "demla/la/geometry.hpp"
#include "demla/la/profile.hpp"

namespace demla::la {

// Why a trial mechanism is or is not admissible.
enum class Admissibility {
  admissible,
  bad_geometry,          // non-finite centre/radius, span outside (0, pi), exits in wrong places
  not_into_soil_at_top,  // the spiral does not go down into the soil at its upper exit
  not_from_soil_at_exit, // the spiral does not reach its lower exit from inside the soil
  non_positive_area,     // the block is empty (or the boundary is not simple)
  non_positive_work,     // gravity would do no work: the block cannot move out this way
  crosses_profile,       // the spiral leaves the soil between its two exits
  below_toe_level,       // the lower exit lies below the toe (in a pit left by an earlier
                         //   failure): docs/design.md's rule, a lower exit is at the toe level or higher
  crack_too_deep,        // (cracked) the spiral does not reach the crack's depth before its lower exit
  crack_not_behind_crest,  // (cracked) the crack's mouth is not on the top behind the crest
  crack_closes,          // (cracked) part of the crack would close: the centre lies below its mouth
};
std::string_view to_string(Admissibility a);

struct Mechanism {
  LogSpiral spiral;          // spiral.theta0_rad / r0_m at the upper exit
  double theta0_rad = 0.0;   // angle of the upper exit (on the top)
  double thetah_rad = 0.0;   // angle of the lower exit (toe or higher, or in front of the toe)
  ProfilePoint lower_exit;   // where the spiral leaves the profile (old profile)
  ProfilePoint upper_exit;   // where it reaches the top (old profile)
  double area_m2 = 0.0;             // block area (per metre of thickness)
  double first_moment_m3 = 0.0;     // integral of (x - x_centre) dA over the block
  double vertical_moment_m3 = 0.0;  // integral of (y - y_centre) dA (< 0: block below the centre)
  double work_moment_m3 = 0.0;      // work / (gamma omega) = first_moment - kh * vertical_moment
  double dissipation_m2 = 0.0;      // integral of r^2 dtheta from theta0 to thetah
  double c_over_gamma_m = 0.0;      // critical cohesion / unit weight = work moment / dissipation
  // A vertical crack behind the block (make_cracked_mechanism; all zero without one). The
  // spiral of the block then runs from the crack's tip (theta_tip_rad) to the lower exit;
  // theta0 and upper_exit stay those of the spiral's continuation up to the top (where it would
  // have met it), and dissipation_m2 is the spiral's from the tip.
  double crack_depth_m = 0.0;         // d: from the top down to the tip
  double theta_tip_rad = 0.0;         // spiral angle of the tip (theta0 without a crack)
  Vec2 crack_tip_m{0.0, 0.0};         // (crack abscissa, top - d)
  Vec2 crack_mouth_m{0.0, 0.0};       // (crack abscissa, top)
  double crack_opening_m2 = 0.0;      // integral over the crack of the opening (y_centre - y) dy,
                                      //   per unit omega: d (y_centre - top + d / 2)
  double crack_dissipation_m2 = 0.0;  // the tension cut-off's dissipation / (c omega) of a cut-off
                                      //   given as T / c: (T / c) crack_opening_m2
  double crack_cutoff_work_m3 = 0.0;  // the same / (gamma omega) of one given as T / gamma:
                                      //   (T / gamma) crack_opening_m2 (taken off the work moment)
  bool cracked() const { return crack_depth_m > 0.0; }
};

struct MechanismTrial {
  Admissibility status = Admissibility::bad_geometry;
  Mechanism mechanism;
  bool admissible() const { return status == Admissibility::admissible; }
};

// The same mechanism with every length multiplied by factor (area by factor^2, first moment
// by factor^3: these may overflow or underflow for extreme factors; ratios do not).
Mechanism scaled(const Mechanism& m, double factor);

// Builds the spiral of growth tan_phi from `lower` (a point of the front ground or the face)
// to the top at abscissa upper_x_m, turning by span_rad, and evaluates it: admissibility,
// area, first moment, dissipation and critical c / gamma. A lower exit below the toe level
// (y < toe y) is refused (below_toe_level): the ground in front of the toe is the level y = 0,
// and a pit that an earlier spiral dug under it is air that no later block may start from.
// Cheap (no allocation): it is the optimiser's objective.
// kh: pseudo-static seismic coefficient, a horizontal body force kh gamma towards the face
// (-x). The block rotates about the centre (clockwise, out of the face), so that force does
// work -kh gamma omega int (y - y_centre) dA, positive for a block below its centre: the
// critical c / gamma = (first_moment - kh vertical_moment) / dissipation. kh = 0: exactly the
// static value.
MechanismTrial make_mechanism(const Profile& profile, const ProfilePoint& lower, double upper_x_m,
                              double span_rad, double tan_phi, double kh = 0.0);

// A vertical crack from the top down to the spiral (Utili 2013; Michalowski 2013), and what
// its opening dissipates under a tension cut-off T (0: an open crack, nothing).
struct CrackSpec {
  double depth_m = 0.0;            // d >= 0: top to tip (0: the mechanism of make_mechanism, bit for bit)
  double tension_over_c = 0.0;     // T / c >= 0: a cut-off proportional to the cohesion
  double tension_over_gamma_m = 0.0;  // T / gamma >= 0 (m): a cut-off of given strength
};

// The spiral of make_mechanism (lower exit, upper exit on the top at upper_x_m, turn span_rad)
// cut by a vertical crack where it first reaches the depth d below the top, going down from
// its upper exit: the block is the profile from the lower exit up to the crack's mouth, the
// crack down to its tip, and the spiral from the tip back to the lower exit. Work as
// make_mechanism's over that block; dissipation c omega int r^2 dtheta along the spiral from
// the tip only, plus the opening of the crack against the cut-off. Kinematics: the block
// rotates clockwise about the centre, so a point at height y moves horizontally by
// omega (y - y_centre): on a crack below the centre, towards the face (-x), away from the soil
// behind; the crack opens by omega (y_centre - y) >= 0 (a centre below the mouth would close
// part of it: crack_closes), and the cut-off dissipates T omega int (y_centre - y) dy =
// T omega crack_opening_m2 (the slip along the crack, omega (x_crack - x_centre), dissipates
// nothing: the faces are apart). Then
//   c / gamma = (work_moment - (T / gamma) opening) / (int r^2 dtheta + (T / c) opening).
MechanismTrial make_cracked_mechanism(const Profile& profile, const ProfilePoint& lower, double upper_x_m,
                                      double span_rad, double tan_phi, double kh, const CrackSpec& crack);

// The same block with the crack placed directly: its tip at (crack_x_m, top - d), the spiral
// through the tip and the lower exit turning by span_rad (theta0 = theta_tip, upper_exit the
// mouth; no continuation to the top is asked for). depth_m > 0. For the L window at a fixed
// crack (window.hpp); the searches use make_cracked_mechanism.
MechanismTrial make_cracked_mechanism_through_tip(const Profile& profile, const ProfilePoint& lower, double crack_x_m,
                                                  double span_rad, double tan_phi, double kh, const CrackSpec& crack);

}  // namespace demla::la
