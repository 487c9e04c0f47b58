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

}  // namespace demla::la
