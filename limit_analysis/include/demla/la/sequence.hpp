#pragma once
// Successive failures of a slope under uniform weathering with strong erosion (Utili & Nova
// 2008, section 5; docs/design.md "Limit analysis"): cohesion falls uniformly; each failure
// removes its block, the profile becomes toe + spiral arcs + top, and the next critical
// mechanism of the new profile gives the next failure; one already unstable at the current
// cohesion fails at once, at the same c (a cascade). The ground in front of the toe is soil to
// any depth below y = 0; a later mechanism leaves from the toe level or higher
// (Admissibility::below_toe_level). At phi = 0 circles of unbounded depth then govern after
// the first failure of a steep face (and the first of a gentle one), approaching c/(gamma H) =
// 0.181153 (Taylor's gamma H / c = 5.52): no finite block falls, the ground fails as a whole
// and the sequence ends there (StopReason::infinite_mechanism, unbounded_failure).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "demla/la/critical.hpp"
#include "demla/la/profile.hpp"

namespace demla::la {

// Inputs of a sequence run: plain data with defaults (the paper's cliff), validated once.
struct SequenceScene {
  double phi_deg = 34.0;                 // friction angle, [0, 90)
  double beta_deg = 90.0;                // face angle, (phi - atan(kh), 90] (face_needs_cohesion)
  double height_m = 40.0;                // cliff height H, > 0 (reference length)
  double unit_weight_N_per_m3 = 20.0e3;  // gamma, > 0
  int failures = 10;                     // failures requested, [1, 1000]
  // The sequence stops when a later block or critical c / (gamma H) is smaller (from failure 2
  // on: the first failure is always reported, e.g. c / (gamma H) ~ 1e-8 for phi -> beta).
  double min_block_area_over_H2 = 1e-6;  // [0, 1)
  double min_c_over_gammaH = 1e-6;       // [0, 1)
  SearchOptions search;

  // Throws std::invalid_argument("<field> = <value>: must be in <range>").
  void validate() const;
};

enum class StopReason {
  completed,                // the requested number of failures
  search_gave_up,           // no admissible mechanism found in any search box tried (the box is
                            //   widened max_widenings times first): the search gave up; this is
                            //   not a proof that none exists, and no stop reason claims that
  block_too_small,          // the next block is below min_block_area_over_H2
  cohesion_too_small,       // the next critical c / (gamma H) is below min_c_over_gammaH
  optimizer_failure,        // the optimiser reported an error
  numerical_trouble,        // a non-finite value or a mechanism that failed re-verification
  infinite_mechanism,       // the next failure is a mechanism of unbounded size (phi = 0: a circle
                            //   deepening without bound): SequenceResult::unbounded_failure
  unbounded_cohesion,       // kh > tan(phi): the level ground itself fails, no cohesion holds it
  cohesionless_layer,       // (in time, fronts_sequence.hpp) a cohesionless layer on a face steeper
                            //   than phi: ravelling, not a wedge
  no_failure_by_horizon,    // (in time) the field leaves the slope standing up to the time horizon
};
std::string_view to_string(StopReason reason);

struct FailureRecord {
  int index = 0;                          // 1, 2, ...
  double c_over_gammaH = 0.0;             // cohesion at which this failure happens
  double gammaH_over_c = 0.0;             // its inverse (the stability number)
  double critical_c_over_gammaH = 0.0;    // the profile's own critical value (> c when cascading)
  bool cascade = false;                   // failed at once, at the previous failure's cohesion
  double cohesion_Pa = 0.0;               // c_over_gammaH * gamma * H
  double L_over_H = 0.0;                  // crest retreat from the ORIGINAL crest / H
  double block_area_over_H2 = 0.0;
  bool at_search_bound = false;           // the optimum sits on an outer bound of the search box
  Mechanism mechanism;                    // on the profile before this failure
  PassResult search;                      // the governing search pass (name, optimiser reports)
  int evaluations = 0;                    // over all passes searched
  int widenings = 0;                      // how often the search box was widened to find it
  double crack_depth_over_H = 0.0;        // its crack's depth / H (search.crack; 0: none)
  bool crack_depth_at_bound = false;      // free depth: the best is the deepest searched (-> H)
};

// A failure by a mechanism of unbounded size (StopReason::infinite_mechanism): the cohesion at
// which it happens is finite, its block and retreat are not.
struct UnboundedFailure {
  int index = 0;                        // the failure it would be: 1, 2, ...
  double c_over_gammaH = 0.0;           // cohesion at which it happens
  double gammaH_over_c = 0.0;
  double critical_c_over_gammaH = 0.0;  // the supremum the mechanisms approach (> c when cascading)
  bool cascade = false;                 // at the previous failure's cohesion
  double cohesion_Pa = 0.0;
};

// Profiles and mechanisms are in metres (computed in units of H and scaled: for extreme H
// the mechanisms' area_m2 / first_moment_m3 / dissipation_m2 may overflow or underflow; the
// dimensionless fields of FailureRecord never do).
struct SequenceResult {
  SequenceScene scene;
  std::vector<FailureRecord> failures;
  std::vector<Profile> profiles;  // profiles[0] is the intact slope, profiles[k] after failure k (the
                                  //   one failure k + 1's mechanism lies on: lengthened when its
                                  //   search grew past the front ground or top)
  std::optional<UnboundedFailure> unbounded_failure;  // the run ended on one
  StopReason stop = StopReason::completed;
  std::string stop_message;       // one line: what stopped the run
  double wall_time_s = 0.0;
  int evaluations = 0;
  // The run computed no failure at all, finite or not (whatever the reason): a caller should
  // exit non-zero.
  bool computed_nothing() const { return failures.empty() && !unbounded_failure; }
  // The run stopped because the search gave up (not because it completed, or a limit of the
  // scene was reached, or an error).
  bool gave_up() const { return stop == StopReason::search_gave_up; }
};

// Whether a straight face of angle beta_deg needs cohesion to stand at friction phi_deg under
// a horizontal seismic coefficient kh (its load turns the resultant body force by atan(kh)):
// beta + atan(kh) > phi, in degrees.
bool face_needs_cohesion(double phi_deg, double beta_deg, double kh);

// Validates the scene, then runs failures until the requested count or a clean stop. Never
// returns a non-finite number or an unverified mechanism.
SequenceResult run_failure_sequence(const SequenceScene& scene);

// The intact straight slope of a scene (front ground and top long enough for the search).
Profile initial_profile(const SequenceScene& scene);

}  // namespace demla::la
