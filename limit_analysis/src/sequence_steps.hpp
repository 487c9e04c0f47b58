#pragma once
// The profile steps of a failure sequence (sequence.cpp), shared with the sequence in time of a
// cohesion field (fronts_sequence.cpp): the same operations in the same order.
#include "demla/la/critical.hpp"
#include "demla/la/mechanism.hpp"
#include "demla/la/profile.hpp"

namespace demla::la {

// The room the search needs behind the crest, in units of H.
double top_room_over_H(const SearchOptions& o);

namespace detail {

// Lengthens the top piece so that the search box behind the crest stays on it.
Profile with_top_room(const Profile& p, double needed_m);
// Lengthens the front ground so that the below-toe search box stays on it.
Profile with_front_room(const Profile& p, double needed_m);
// Every number of the mechanism is finite.
bool finite_mechanism(const Mechanism& m);
// The profile after mechanism m's block is removed from `profile` (the one m lies on: the
// lengthened one when the search grew), with the block's cracked form when m has a crack, the
// front ground and top trimmed back when the search lengthened them. Throws what the profile
// operations throw.
Profile after_failure(const Profile& profile, const Mechanism& m, bool lengthened, const SearchOptions& search);

}  // namespace detail
}  // namespace demla::la
