#pragma once
// What one event of a weathering cliff did, measured as the limit analysis means it: on the
// rest profile, from the discs that moved during the event (docs/design.md, "Events: failures,
// slips and remnants"). Pure functions of states, so that they are tested on built states.
//
// A disc MOVED in an event when, at rest, it lies more than move_m from where it was at the
// start of the trial that failed (not at the onset's detection: the measure does not depend on
// when the onset is seen), or erosion deleted it. The event's
//  - CREST: the top layer (discs whose top is within band_m of the surface far behind the
//    face) in strips of strip_m from the back wall towards the face; a strip belongs to the
//    crest when it holds a top-layer disc with an intact bond that moved neither in this event
//    nor in an earlier one; the crest runs from the back until two strips in a row do not
//    (one strip alone is an outlier, passed over); its front is the smallest centre x of the
//    crest discs in its front-most strip. L/H = (that x - the original face x) / H;
//  - MECHANISM REAR: the largest x, at the trial's start, of a moved disc of the top layer
//    there, in the rearmost strip that has a moved top-layer disc and whose neighbour in front
//    has one too (a lone moved strip is an outlier); none when no two such strips touch;
//  - DETACHED AREA: the moved discs' area over (1 - porosity), the bulk area the limit
//    analysis's block would have; REMNANT AREA: the part of it from discs that had moved in an
//    earlier event and were left in place (erosion did not delete them).
// Its KIND: "failure" when its FRESH area (the detached area less the remnant area: what had
// not moved before) is at least min_failure_area_over_H2 H^2 and the crest moved back by at
// least one strip (a new block, even one that carries an earlier failure's debris with it);
// else "remnant" when the remnant area is more than max_remnant_fraction of the detached area
// (what slides is an earlier failure's debris); else "slip" (a few discs, or a slide low in
// the face that leaves the crest where it was).
// Slips and remnants are recorded and drawn, never paired with a limit-analysis failure.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "demla/dem/state.hpp"

namespace demla::dem {

// Per disc index: 1 when the disc has at least one intact bond.
std::vector<std::uint8_t> has_intact_bond(const State& s);

struct EventGeometry {
  double x_face_m = 0.0;       // the original face
  double width_m = 0.0;        // the back wall's x
  double height_m = 0.0;       // H
  double porosity = 0.16;      // of the packing: bulk area = disc area / (1 - porosity)
  double strip_m = 0.0;        // strip width of the crest (2 r_max)
  double band_m = 0.0;         // the top layer's depth (2 r_max)
  double move_m = 0.0;         // a disc moved beyond this (crest_move_over_r_max r_max)
};

struct EventMeasure {
  double crest_x_m = 0.0;                  // the crest's front at rest
  std::optional<double> mechanism_rear_x_m;  // none: no two touching strips of moved top discs
  std::uint32_t moved = 0;                 // discs moved (erosion's deletions included)
  double detached_area_m2 = 0.0;           // bulk, per metre
  double remnant_area_m2 = 0.0;            // of it, from discs moved in an earlier event
  std::vector<std::uint32_t> left_in_place_ids;  // ids of the moved discs still present at rest, ascending
};

// `start`: the state at the start of the trial that failed; `rest`: the state at rest;
// `removed_ids`: ids of the discs erosion deleted during the event; `moved_before`: per disc id,
// 1 when it moved in an earlier event (shorter than the ids: 0 beyond).
EventMeasure measure_event(const State& start, const State& rest, const std::vector<std::uint32_t>& removed_ids,
                           const std::vector<std::uint8_t>& moved_before, const EventGeometry& g);

// The crest (as above) of a state with nothing moved in it but what `moved_before` marks.
double crest_x_m(const State& s, const std::vector<std::uint8_t>& moved_before, const EventGeometry& g);

// The crest of the surface profile alone (no bonds, no moves): per strip from the back wall
// towards the face the highest disc top; a strip is top when that is within band_m of the
// surface far behind the face (surface_height_m over the last H); walked from the back until
// two strips in a row are not (one alone is passed over); the crest is the smallest centre x
// of the discs whose top is within band_m of it in the front-most top strip. A cohesionless
// layer that creeps in place keeps it; a layer that has run off moves it. (The fronts' second
// reading of the retreat, beside crest_x_m.)
double surface_crest_x_m(const State& s, const EventGeometry& g);

// The kind rule's name, kept with each event's kind: "fresh" (the fresh part decides a failure,
// 2026-12-25). Records without it used "remnant-first" (the remnant test came first).
inline constexpr const char* kEventKindRule = "fresh";

struct EventKindRule {
  double min_failure_area_over_H2 = 0.0;
  double max_remnant_fraction = 0.5;
};
// "failure", "slip" or "remnant" (as above); previous_crest_x_m: the crest before the event.
std::string event_kind(const EventMeasure& m, double previous_crest_x_m, const EventGeometry& g, const EventKindRule& rule);
// The same from the measures in H units, as a record keeps them: the detached area / H^2, the
// remnant fraction of it, how far the crest moved back / H, and the strip / H.
std::string event_kind_of(double detached_area_over_H2, double remnant_fraction, double crest_move_over_H,
                          double strip_over_H, const EventKindRule& rule);

// ---- The weathering fronts' event kinds (cliff_fronts.hpp): scratch or wedge ----------------
//
// Of the discs an event moved (moved_ids: erosion's deletions and those moved at rest), at the
// event's ONSET (state `onset`, when its kinetic energy crossed the threshold, before the
// motion broke what it breaks): the bonds that HOLD, intact with c_mu > 0 (a fully weathered
// bond, c_mu = 0, holds nothing: it breaks at any tension), between two moved discs, and the
// clusters they join (connected components). A wedge is a bonded block sliding (its discs
// still bonded to each other), a scratch discs falling from a debonded layer one by one or in
// small groups: the measure is the largest cluster's bulk area (disc area / (1 - porosity)).
struct DetachedBonds {
  std::uint32_t moved = 0;                // moved discs present at the onset
  double detached_area_m2 = 0.0;          // their bulk area
  double bonded_fraction = 0.0;           // of that area, discs with a holding bond to another moved disc
  double largest_cluster_area_m2 = 0.0;   // the largest cluster's bulk area (a lone disc is a cluster of 1)
  std::uint32_t largest_cluster_discs = 0;
};
DetachedBonds detached_bonds(const State& onset, const std::vector<std::uint32_t>& moved_ids, double porosity);

// "wedge" when the largest cluster is at least wedge_min_area_over_H2 H^2 and the crest moved
// back by at least one strip (crest_move_m >= strip_m: as a uniform failure, a wedge moves the
// crest), "scratch" otherwise, "none" when nothing moved.
std::string fronts_event_kind(const DetachedBonds& b, double height_m, double wedge_min_area_over_H2, double crest_move_m,
                              double strip_m);

// The crest's move an event's kind is judged by (m, positive backwards): the bonded crest's
// (crest_x_m) when it has one before and after the event, else the surface's
// (surface_crest_x_m). A fully weathered top layer keeps no bonded top disc (crest_x_m NaN):
// a bonded block that slides off below it moves the surface's crest alone.
double fronts_crest_move_m(double bonded_before_m, double bonded_after_m, double surface_before_m, double surface_after_m);

}  // namespace demla::dem
