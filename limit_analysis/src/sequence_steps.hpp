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
// Shortens a front ground and top that a grown search lengthened back to twice the room a
// first box needs.
Profile trimmed(const Profile& p, double top_m, double front_m);
// Every number of the mechanism is finite.
bool finite_mechanism(const Mechanism& m);

}  // namespace detail
}  // namespace demla::la
