#pragma once
// The critical-mechanism search's box and objective (critical.cpp), shared with the searches
// built on it (window.cpp): one parametrisation of the exits and the turn angle.
#include <span>

#include "demla/la/critical.hpp"
#include "demla/la/mechanism.hpp"
#include "demla/la/profile.hpp"

namespace demla::la::detail {

// The search box of one attempt: the options' lower bounds, divided by `shrink` (1 at first,
// larger when an attempt found nothing: mechanisms smaller than the box had reached), and its
// outer size bounds (the farthest exits) multiplied by `grow` (1 at first, larger while the best
// mechanism of a pass reaches them: bigger mechanisms may need more cohesion).
struct Box {
  double min_face_fraction, min_exit_offset, max_exit_offset, min_front, max_front, min_span, max_span;
  // Arc length from the toe to where the face rises for good to the toe level or above (0
  // unless an earlier spiral dug a pit in front of the old toe).
  double face_start_m = 0.0;
  double kh = 0.0;  // the seismic coefficient the mechanisms are evaluated with
  double grow = 1.0;
  bool cracked = false;  // every mechanism is make_cracked_mechanism's with this crack (metres)
  CrackSpec crack;
  // A cohesion field (critical.hpp, DissipationField): every admissible mechanism's
  // c_over_gamma_m is its work moment over the field's dissipation; null: the closed form.
  const DissipationField* dissipation = nullptr;
};

Box box_for(const Profile& profile, double tan_phi, const SearchOptions& o, double shrink, double grow = 1.0);

// The objective's value for an inadmissible mechanism: below every admissible value (> 0),
// graded by how far it is from admissible.
double penalty(const Profile& profile, const MechanismTrial& t);

// v's coordinate in [0, 1] on the log scale from lo to hi (clamped).
double unit_log(double v, double lo, double hi);

// The lower exit at box coordinate x0 in [0, 1]: on the face, from the toe (0) to
// min_face_fraction of the face below the crest (1), log-scaled; below_toe, on the front ground
// from min_front to max_front in front of the toe (reach: that distance, else 0).
ProfilePoint lower_exit_at(const Profile& profile, const Box& b, bool below_toe, double x0, double& reach);

// The mechanism at box point x = (lower exit, upper exit offset, span) in [0, 1]^3.
MechanismTrial trial_at(const Profile& profile, double tan_phi, const Box& b, bool below_toe,
                        std::span<const double> x);

}  // namespace demla::la::detail
