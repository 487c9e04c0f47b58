#pragma once
// The direct tension test: the macro tensile strength of a bonded specimen, beside the biaxial
// test (biaxial.hpp), for the limit analysis with a tension cut-off (la: a crack formed against
// a tensile strength T). The calibration specimen (the biaxial box's: expansion, isotropic
// compression to p, then friction and bonds on the contacts present, as the biaxial loading
// sets them) is released from its walls (every wall moves away), rests, and is pulled apart by
// GRIPS: the discs whose centre lies within grip_depth of its bottom (held still) and of its top
// (moving up at strain_rate H0), made kinematic. The tensile stress is the force the rest of
// the specimen pulls the top grip back with, over the specimen's width: the sum over the
// contacts between a top-grip disc and a disc outside the grip of the force on the grip disc,
// y component, negated, over W (Pa, per metre of thickness; contact forces, so local damping on
// the grips does not enter it). Strain: the top grip's travel over H0. The test ends at
// max_strain, or once the stress has fallen below stop_after_peak_fraction of its peak.
// In full: docs/design.md, "The tension test as built".
#include <cstdint>
#include <string>
#include <vector>

#include "demla/experiments/biaxial.hpp"

namespace demla::dem {

// The pull itself, on any bonded state (its bounding box, grips, records).
struct TensionPull {
  double grip_depth_m = 0.0;             // > 0: discs centred within this of the bottom / top are grips
  double strain_rate_per_s = 0.05;       // top grip speed / H0, 1/s; > 0
  double max_strain = 0.02;              // > 0
  double stop_after_peak_fraction = 0.3;  // [0, 1): 0 = run to max_strain
  std::uint64_t record_every_steps = 100;  // >= 1
  std::uint64_t max_steps = 20000000;    // >= 1
};

struct TensionRecord {
  std::uint64_t step = 0;
  double strain = 0.0;     // top grip travel / H0
  double stress_Pa = 0.0;  // tension positive
  std::uint64_t bonds_intact = 0, bonds_broken_tension = 0, bonds_broken_shear = 0;
};

struct TensionResult {
  RunStatus status = RunStatus::reached_end_step;  // trouble: stopped cleanly, series kept
  std::string message;
  double width_m = 0.0, height_m = 0.0;  // the specimen's bounding box at the pull's start
  std::uint32_t top_grip = 0, bottom_grip = 0;  // discs in each grip
  std::vector<TensionRecord> series;     // the first at the pull's start
  double peak_stress_Pa = 0.0;           // the tensile strength: max of stress_Pa
  double strain_at_peak = 0.0;
  bool peaked = false;                   // the stress fell below stop_after_peak_fraction of its peak
  std::uint64_t steps = 0;
  double seconds = 0.0;
};

// Pulls `state` apart in `scene` (walls, if any, must already be clear of it). Throws
// std::invalid_argument naming the TensionPull field out of range, or when a grip is empty.
TensionResult pull_apart(const Scene& scene, State& state, const TensionPull& pull);

// The whole test on the biaxial specimen. specimen: as the biaxial test's (box, radii,
// porosity, seed, k, damping, the isotropic compression to confining_pressure_Pa, tan_phi_mu
// and bonds: required).
struct TensionSpec {
  BiaxialSpec specimen;
  double grip_depth_over_r_max = 2.0;   // > 0
  std::uint64_t release_steps = 20000;   // free rest after the walls move away, >= 0
  TensionPull pull;                      // grip_depth_m is set from grip_depth_over_r_max
};

struct TensionTest {
  IsotropicResult isotropic;
  std::uint32_t bonds_formed = 0;
  TensionResult pull;
  double bond_tensile_strength_N_per_m = 0.0;  // t_mu = c_mu / tan(phi_mu)
  double mean_diameter_m = 0.0;
};

// Throws std::invalid_argument naming the field (no bonds, a bad pull or grip).
TensionTest run_tension_test(const TensionSpec& spec);

}  // namespace demla::dem
