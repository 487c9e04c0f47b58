#pragma once
// The cliff under the weathering fronts (Utili & Nova 2008, section 5.4): the policy "fronts"
// of the cliff's weathering (weathering.policy, cliff.hpp), from the same prepared cliff as the
// uniform weathering, with its onset measure, follow to rest, erosion and crest (cliff.hpp,
// cliff_events.hpp). The damage and the time scaling: weathering_fronts.hpp.
//
// The run, undamped as the uniform weathering:
//  0. at t = 0 every intact bond gets c_mu(c_ini) (the bonds of the preparation held
//     bond_cohesion_factor x the first failure's; the fronts start from an intact cliff);
//  1. WEATHERING, in chunks of update_every_steps steps: before each chunk every intact bond's
//     c_mu is set to min(its c_mu, c_mu(c_ini (1 - D))), D at its contact point (on the line
//     of centres, r_i + gap / 2 from disc i) at the chunk's real time t; so a bond never
//     regains cohesion when its discs move inwards. The micro value is the calibration's
//     linear map the uniform case uses (c_mu = c x first_failure_c_mu / first_failure_c,
//     i.e. lambda c tan(phi_mu)^K4 / K3), the tensile strength the engine's c_mu / tan(phi_mu).
//     The chunk advances t by its simulated time x C (years_per_sim_second);
//  2. ONSET after a chunk: the kinetic energy above onset_ke_ratio M g H (every disc, or with
//     weathering.onset_energy = "bonded" the cliff body's; M the discs present), as the
//     uniform case; the WEATHERING PAUSES (t and every c_mu frozen) from the onset until
//     REST, followed by follow_to_rest with the uniform case's RestSpec and erosion; then it
//     resumes at the t of the onset;
//  3. each EVENT is measured on its rest profile against the state at the previous rest (the
//     weathering's start for the first): crest L/H, detached area and mass (measure_event),
//     and its kind (detached_bonds at the onset, the crest's move at rest: fronts_event_kind,
//     scratch or wedge; the move is the bonded crest's, or the surface's once the bonded crest
//     is none: fronts_crest_move_m);
//  4. the RETREAT SERIES: (t, L/H of the crest, crest_x_m, and of the surface profile's crest,
//     surface_crest_x_m: a cohesionless top layer that crept in place has left the first,
//     not the second) at every rest and, between events,
//     at the first chunk at or after each multiple of series_every_years.
// STOPS: t reaches max_years; max_events events; the cliff gone (the SURFACE's crest at rest
// less than H from the back wall: the bonded crest leaves a cohesionless top layer that only
// crept, and on the small scene read 2.5 H while the surface's crest was at 0.33 H); the cliff fully weathered (t past
// fronts_fully_weathered_yr, nothing left to weather) at rest; an event not at rest after
// max_follow_crossings. Deterministic and the same for any thread count (the engine's
// fixed-order sums; every step here is serial); a run resumed from a rest state with the
// events and series so far (FrontsStart) continues bit for bit.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "demla/dem/scene.hpp"
#include "demla/dem/state.hpp"
#include "demla/experiments/cliff.hpp"

namespace demla::dem {

struct FrontsEvent {
  int index = 0;                       // 1, 2, ...
  double time_yr = 0.0;                // real time at the onset (= at rest: the weathering pauses)
  double onset_time_s = 0.0, rest_time_s = 0.0;  // simulated
  std::uint64_t onset_step = 0, rest_step = 0;
  double L_over_H = 0.0;               // the crest on the rest profile (crest_x_m) - the original face, / H; NaN: none
  double L_surface_over_H = 0.0;       // the surface profile's crest (surface_crest_x_m) at rest, the same way
  std::string kind;                    // "scratch", "wedge" or "none" (nothing moved)
  double detached_area_over_H2 = 0.0;  // bulk area of the moved discs / H^2 (measure_event)
  double detached_mass_kg_per_m = 0.0;  // their mass
  std::uint32_t moved_particles = 0;
  double bonded_fraction = 0.0;        // detached_bonds at the onset
  double largest_cluster_area_over_H2 = 0.0;
  std::uint32_t largest_cluster_discs = 0;
  std::uint32_t removed_particles = 0;  // by erosion
  std::uint32_t particles_at_rest = 0;
  std::uint32_t bonds_holding_at_rest = 0;  // intact with c_mu > 0
  std::vector<std::uint32_t> left_in_place_ids;  // moved and still present at rest
  std::string rest_by;                 // RestOutcome::rest_by ("" when not at rest)
  std::uint64_t follow_steps = 0, quiet_steps = 0;
  double seconds = 0.0;                // wall time of its follow
  bool operator==(const FrontsEvent&) const = default;
};

struct RetreatPoint {
  double time_yr = 0.0;
  double L_over_H = 0.0;               // crest_x_m (bonded, unmoved top discs); NaN: none
  double L_surface_over_H = 0.0;       // surface_crest_x_m
  std::uint64_t step = 0;
  bool operator==(const RetreatPoint&) const = default;
};

struct FrontsResult {
  std::vector<FrontsEvent> events;
  std::vector<RetreatPoint> series;
  double time_yr = 0.0;                 // real time reached
  double fully_weathered_yr = 0.0;      // fronts_fully_weathered_yr of the cliff
  std::string stop;                     // "max_years", "max_events", "cliff_gone", "fully_weathered", "not_at_rest"
  std::string stop_message;             // one line
  std::uint64_t dem_steps = 0, weathering_steps = 0, follow_steps = 0;
  std::uint64_t cohesion_updates = 0;
  double c_ini_mu_N_per_m = 0.0;        // c_mu(c_ini)
  double seconds = 0.0;
  State final_state;
};

// Where a resumed run starts: the events and series so far, its state a rest state (the last
// event's rest, or the weathering's start with none) at real time time_yr.
struct FrontsStart {
  std::vector<FrontsEvent> events;
  std::vector<RetreatPoint> series;
  double time_yr = 0.0;
  double next_series_yr = 0.0;          // the next multiple of series_every_years
  std::uint64_t cohesion_updates = 0;
  bool operator==(const FrontsStart&) const = default;
};

struct FrontsHooks {
  // At each onset ("onset", the state at detection) and rest ("rest").
  std::function<void(const char* what, const FrontsEvent& e, const State& s)> on_event;
  // At each point of the retreat series between events.
  std::function<void(const RetreatPoint& p, const State& s)> on_series;
  // After each rest: where a resume would start (and its state, for a checkpoint).
  std::function<void(const FrontsStart& at, const State& s)> on_rest;
};

// c_mu of an intact bond between discs i and j of s at real time t_yr (the header's rule
// before the min): the contact point's damage.
double fronts_bond_c_mu_N_per_m(const CliffSpec& spec, const CliffDerived& d, const State& s, std::uint32_t contact,
                                double t_yr);

// When the cliff of `spec` is fully weathered: fronts_fully_weathered_yr of its fronts, its H
// and the body behind its face (the run's stop rule and the progress line's horizon).
double cliff_fully_weathered_yr(const CliffSpec& spec);

// The bonded crest's L/H (FrontsEvent, RetreatPoint::L_over_H) as the progress and summary
// lines print it: three decimals, or "none" when no bonded top disc is left (NaN: crest_x_m
// found none; the record writes null). The surface's crest is then the retreat.
std::string bonded_crest_text(double L_over_H);

// `prepared` is the scene of cliff_scene(spec) and a state after its last stage (or, with
// `resume`, its rest state). Uses spec.fronts and spec.weathering (the onset, follow, erosion
// and event-measure keys; not the lowering's). Throws std::invalid_argument naming a bad key,
// std::runtime_error on numerical trouble.
FrontsResult weather_fronts(const CliffSpec& spec, const Scene& prepared, const State& state, const FrontsHooks& hooks = {},
                            const FrontsStart* resume = nullptr);

}  // namespace demla::dem
