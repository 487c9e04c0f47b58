#pragma once
// Protocol operations on a State between steps: bonding (bonding.hpp), weathering (lowering
// cohesion), removing discs (strong erosion), growing radii (expansion method), and
// ready-made scenes (a gravity-settled dense bed for benchmarks).
#include <cstdint>
#include <functional>
#include <vector>

#include "demla/dem/bonding.hpp"
#include "demla/dem/scene.hpp"
#include "demla/dem/state.hpp"
#include "demla/dem/step.hpp"

namespace demla::dem {

// Sets the cohesion of every intact bond to c_mu_N_per_m (uniform weathering).
void set_cohesion(State& state, double c_mu_N_per_m);

// Multiplies the cohesion of every intact bond by factor (>= 0).
void scale_cohesion(State& state, double factor);

// Sets each intact bond's cohesion to f(contact index, x_mid, y_mid, current cohesion), with
// (x_mid, y_mid) the midpoint of the two centres (non-uniform weathering fronts).
void set_cohesion_by(State& state, const std::function<double(std::uint32_t, double, double, double)>& f);

// Deletes the discs with remove[p] != 0 (remove has one entry per disc). The other discs keep
// their order and ids, the other contacts keep their history (shear force, bond, cohesion)
// and order. Then re-evaluates every force (evaluate_forces(): discs, contacts, walls' read-
// out, servo velocities), so the next half kick uses the forces of the configuration without
// the removed discs, not stale sums that still hold their contacts. Returns the number removed.
std::uint32_t remove_particles(const Scene& scene, State& state, const std::vector<std::uint8_t>& remove);

// Multiplies every radius by factor (> 0), updating masses; rebuilds the contact list and
// re-evaluates the forces. Used by the expansion method to grow discs in stages.
void scale_radii(const Scene& scene, State& state, double factor);

// Makes a State fit a changed scene (a protocol's next phase, a benchmark variant) while
// keeping everything else, contact history included: allocates (zeroed) or drops the
// rotation arrays for scene.free_rotation and the bond arrays for scene.bonds, re-evaluates
// the time step and the derived arrays. The walls must match in number. Throws
// std::invalid_argument (bad scene, wall count, user dt above the critical one).
void conform_state(const Scene& scene, State& state);

// The scene with its initial discs replaced by the state's current ones (positions, radii,
// velocities, kinematic flags), e.g. to start variants of a scene from a settled bed.
Scene scene_from_state(const Scene& base, const State& state);

// A dense gravity-settled bed of unbonded discs in a box of three fixed walls (bottom, left,
// right), as the peer benchmark against LAMMPS uses: radii uniform in [r_min, r_max], random
// non-overlapping placement in a loose column, then settling under gravity with local
// damping until the unbalanced-force ratio falls below settle_ratio.
struct BedSpec {
  std::uint32_t count = 20000;          // number of discs
  double r_min_m = 1.0e-3;              // radii uniform in [r_min, r_max], m
  double r_max_m = 3.0e-3;
  double width_m = 0.0;                 // box width, m; 0 = chosen so the bed is about square
  double density_kg_per_m3 = 2650.0;
  double k_normal_N_per_m = 1.0e6;      // kn, N/m per m
  double k_shear_N_per_m = 1.0e6;       // ks, N/m per m
  double tan_phi_mu = 0.5;              // friction coefficient
  bool free_rotation = false;           // settle (and keep) the bed with free rotation
  double gravity_m_per_s2 = 9.81;       // downwards
  double loose_solid_fraction = 0.47;   // solid fraction of the loose column it starts from
  double settle_damping = 0.2;          // local damping while settling (more damping slows
                                        // the fall: local damping also resists gravity)
  double settle_skin_over_r_min = 1.0;  // Verlet skin while settling / r_min (the bed scene
                                        // itself keeps the default skin)
  double settle_ratio = 1.0e-3;         // stop settling below this unbalanced-force ratio
  std::uint64_t max_settle_steps = 400000;
  std::uint64_t seed = 1;
  int threads = 1;
};

struct Bed {
  Scene scene;        // the bed's scene (walls, gravity, friction; no damping), discs given as
                      // arrays = the settled configuration at rest (no contact history:
                      // make_state(scene) starts from positions only, as a peer code would)
  State state;        // the settled state itself, conformed to `scene`: velocities zeroed,
                      // contact shear history kept (so it is in equilibrium)
  std::uint64_t settle_steps = 0;     // steps the settling took
  double settle_ratio_reached = 0.0;  // unbalanced-force ratio at the end of settling
  RunStatus settle_status = RunStatus::reached_end_step;
};

Bed make_settled_bed(const BedSpec& spec);

// The bed's scene without discs: material, gravity, rotation switch and the three fixed
// walls (bottom y = 0 from x = 0 to width, left x = 0 and right x = width up to wall_top),
// a guard domain around them. make_settled_bed() uses it; so can code that reloads a bed.
Scene bed_scene(const BedSpec& spec, double width_m, double wall_top_m);

}  // namespace demla::dem
