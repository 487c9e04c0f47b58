#pragma once
// Successive failures in time of a slope whose cohesion is a field falling in time (fronts.hpp:
// the weathering fronts, or any CohesionField), with strong erosion as in sequence.hpp: a
// mechanism fails when its work reaches its dissipation, so failure k happens at the earliest
// time t >= t_(k-1) at which the critical search in the field at t (critical.hpp,
// find_critical_mechanism with a DissipationField) needs c_ref / (gamma H) >= the field's
// c_ref / (gamma H): a root in t (TOMS 748 on that ratio minus 1, which does not decrease in t:
// the field never rises). Its block is removed, the profile updated, and the fields go on in
// time from the original surfaces; a profile already unstable at t_(k-1) fails at once (a
// cascade, at the same time).
//
// Cohesionless layer: once a point of the current face steeper than phi is cohesionless
// (steep_face_zero), mechanisms inside the zero-cohesion zone there do work and dissipate
// nothing: for phi < 90 deg a cohesionless layer on such a face cannot stand, the thin-layer
// mechanisms are critical as soon as it exists. The bound then predicts ravelling (the paper's
// "scratch" regime), not a wedge: the run ends with StopReason::cohesionless_layer and
// CohesionlessLayer (its onset and, for the fronts, the retreat rates the fronts set), instead
// of a time root past that onset. Before it the ratio above is searched up to just below the
// onset (1e-9 relative): a wedge that fails earlier is found as usual.
#include <optional>
#include <string>
#include <vector>

#include "demla/la/fronts.hpp"
#include "demla/la/sequence.hpp"

namespace demla::la {

// How the times are found: plain data with defaults, validated once.
struct TimeSearch {
  FieldQuadrature quadrature;         // the dissipation's quadrature
  double max_time_yr = 1.0e7;         // horizon: no failure later than this is looked for, > 0
  double time_tolerance_rel = 1e-12;  // each time root's bracket, relative to its end: [1e-15, 1e-3]
  void validate() const;              // std::invalid_argument naming the field and range
};

// The fronts' run: the cliff, its fronts, and the time search.
struct FrontsScene {
  // phi (> 0 here: no deep-circle limit is taken in a field), beta, H, gamma, failures,
  // min_block_area_over_H2 and the search (search.crack.mode none); min_c_over_gammaH is not
  // used (the cohesion is a field).
  SequenceScene cliff;
  WeatheringFronts fronts;
  TimeSearch time;
  void validate() const;
};

struct TimedFailure {
  int index = 0;                   // 1, 2, ...
  double time_yr = 0.0;            // when it happens
  bool cascade = false;            // at once, at the previous failure's time
  double c_ref_over_gammaH_needed = 0.0;  // the profile's critical c_ref / (gamma H) at time_yr
                                   //   (the field's own, to the time tolerance; above it in a cascade)
  double mean_relative_cohesion = 0.0;    // field dissipation / integral of r^2 dtheta: the r^2-weighted
                                          //   mean of c / c_ref along its spiral at time_yr
  double L_over_H = 0.0;           // crest retreat from the ORIGINAL crest / H, as the sequence reports it
  double block_area_over_H2 = 0.0;
  bool at_search_bound = false;    // the optimum at time_yr sits on an outer bound of the search box
  Mechanism mechanism;             // in metres, on the profile before this failure; c_over_gamma_m is c_ref / gamma
  PassResult search;               // the governing search pass at time_yr
  int evaluations = 0;             // objective evaluations over all its time root's searches
  int searches = 0;                // critical searches its time root ran
};

// The cohesionless layer that ends a run (StopReason::cohesionless_layer).
struct CohesionlessLayer {
  double onset_time_yr = 0.0;      // the first time a steep face point of the current profile is cohesionless
  Vec2 point_m{0.0, 0.0};          // that point
  double L_over_H = 0.0;           // the crest retreat then (the last failure's; 0 before any)
  // The fronts' retreat in the ravelling that follows (the geometry of the D = 1 zone, not a
  // bound): the face's D = 1 line moves in at vx; the cohesionless top layer (growing at vy once
  // vD t > 1) stands at phi from the bonded corner, so the crest moves back at vx + vy cot(phi).
  // Zero for a field that is not the fronts'.
  double face_retreat_rate_m_per_yr = 0.0;
  double crest_retreat_rate_m_per_yr = 0.0;
};

struct TimedSequenceResult {
  SequenceScene cliff;
  std::vector<TimedFailure> failures;
  std::vector<Profile> profiles;   // profiles[0] the intact slope, profiles[k] after failure k (metres)
  std::optional<CohesionlessLayer> cohesionless_layer;  // the run ended on one
  StopReason stop = StopReason::completed;
  std::string stop_message;        // one line: what stopped the run
  double wall_time_s = 0.0;
  int evaluations = 0;
  int searches = 0;
  bool computed_nothing() const { return failures.empty() && !cohesionless_layer; }
};

// The failures in time of the cliff under a field whose reference cohesion is c_ref (validates
// the cliff as SequenceScene::validate does, phi > 0 and no crack; std::invalid_argument).
TimedSequenceResult run_field_sequence(const SequenceScene& cliff, const CohesionField& field, const TimeSearch& time);

// The same under the scene's weathering fronts (FrontsField of the cliff's H and beta), with the
// cohesionless layer's retreat rates filled in.
TimedSequenceResult run_fronts_sequence(const FrontsScene& scene);

}  // namespace demla::la
