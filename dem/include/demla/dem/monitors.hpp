#pragma once
// Monitors: global read-outs of a State (kinetic energy, unbalanced-force ratio, bond counts,
// max overlap / diameter, wall stresses) and the energy accounting used by the energy
// tests. Computed on demand (not in the step loop), serially in a fixed order, so the
// values are the same whatever the thread count.
#include <cstdint>
#include <string>
#include <vector>

#include "demla/dem/scene.hpp"
#include "demla/dem/state.hpp"

namespace demla::dem {

// Energies, J per m of thickness.
struct Energies {
  double kinetic_J = 0.0;            // sum m v^2 / 2 (kinematic discs excluded)
  double rotational_J = 0.0;         // sum I omega^2 / 2
  double normal_spring_J = 0.0;      // sum kn delta^2 / 2 over touching or bonded contacts
  double shear_spring_J = 0.0;       // sum fs^2 / (2 ks)
  double wall_spring_J = 0.0;        // sum k_wall delta^2 / 2
  double gravity_potential_J = 0.0;  // - sum m g . (x - datum), datum = the origin unless
                                     // given (zero without gravity)
  double total_J = 0.0;              // sum of the above
};

struct Monitors {
  double time_s = 0.0;
  std::uint64_t step = 0;
  std::uint32_t particles = 0;
  std::uint32_t contacts_active = 0;  // touching or bonded contacts
  double kinetic_energy_J = 0.0;      // translational + rotational
  double kinetic_energy_bonded_J = 0.0;  // the same over the discs with at least one intact
                                         // bond (the material, not detached debris)
  double unbalanced_force_ratio = 0.0;  // mean |resultant force on a free disc| / mean |contact
                                        // force| (disc-disc and disc-wall); +inf without contacts
  std::uint64_t bonds_intact = 0;
  std::uint64_t bonds_broken_tension = 0;  // cumulative
  std::uint64_t bonds_broken_shear = 0;    // cumulative
  double max_overlap_over_diameter = 0.0;  // max overlap / smaller diameter of the pair (or the
                                           // disc's diameter on a wall)
  std::vector<double> wall_stress_Pa;      // per wall, compressive positive
  Energies energy;
};

Monitors compute_monitors(const Scene& scene, const State& state);
Energies compute_energies(const Scene& scene, const State& state);
// The same with the gravity potential measured from `potential_datum_m` (a point, m): the
// energy-growth guard measures it from the guard domain's lowest corner, so that its
// verdict does not depend on where the origin is (run.cpp).
Energies compute_energies(const Scene& scene, const State& state, Vec2 potential_datum_m);

// The value a MonitorStop watches.
double monitor_value(const Monitors& m, MonitorId id, std::uint32_t wall);

// Monitors::kinetic_energy_J alone (the same bits), in one pass over the discs: what run()
// evaluates for a kinetic-energy stop instead of every monitor (which costs far more:
// docs/measurements/benchmarks.md, "Cliff"). With `include` (one flag per disc), the same sum
// over the flagged discs only (Monitors::kinetic_energy_bonded_J, the cliff's body); empty =
// every disc.
double kinetic_energy_J(const State& state, const std::vector<std::uint8_t>& include = {});

// Monitors::unbalanced_force_ratio alone (the same bits), without the energies and the bonded
// discs' kinetic energy: what an equilibrium stage or an unbalanced-force stop evaluates (every
// monitor costs about twice as much: docs/measurements/cliff.md, "Where the time goes").
double unbalanced_force_ratio(const Scene& scene, const State& state);

// What a run is about to do, for the one banner line a run command prints before it starts
// (as LAMMPS prints its set-up), and the things the scene asked for that did not happen.
struct SetupSummary {
  // "N discs (F fixed) | C contacts, W on walls | B bonds formed (bonds.bond_initial_contacts)
  //  | dt X s = S x critical Y s (time_step.safety) | on: gravity [gx, gy] m/s2, DF bonds
  //  c_mu Z N/m, damping A, free rotation, K walls (1 servo) | threads T": contacts are
  // touching or bonded pairs; "bonds intact" instead of "formed" after step 0; a user dt
  // reads "dt X s (time_step.dt_s; critical Y s)"; "on: nothing" when no component is on.
  std::string line;
  // One sentence each, naming the scene key: bonds.bond_initial_contacts forming 0 bonds
  // (the discs do not touch at t = 0).
  std::vector<std::string> warnings;
};
SetupSummary describe_setup(const Scene& scene, const State& state);

}  // namespace demla::dem
