#pragma once
// The mutable simulation state (MuJoCo's "data"), apart from the immutable Scene.
//
// INVARIANT (restart): the State holds everything that influences the future of the run:
// positions, velocities, the forces of the last kick, the contact list IN ITS ORDER with its
// shear-force history, bond states and cohesions, the skin reference positions, the wall
// positions and controls, time, step and dt. A checkpoint is a dump of the arrays marked
// "primary" below plus the scalars; after loading them, rebuild_derived() (step.hpp)
// recomputes the "derived" arrays and the run continues bit-identically.
//
// Layout: struct of arrays, one std::vector per field, shape noted as [n] (discs) or [nc]
// (contacts). Hot fields (read or written every step) first, cold ones apart. Indices are
// 32-bit. No heap object per disc or per contact.
#include <cstdint>
#include <limits>
#include <vector>

#include "demla/dem/scene.hpp"

namespace demla::dem {

// Bond state of a contact (uint8 per contact).
enum class BondState : std::uint8_t {
  never_bonded = 0,    // a slip contact
  intact = 1,          // bonded: interacts at any gap until broken
  broken_tension = 2,  // was bonded, broke at Fn < -t_mu (DF, FF); now a slip contact
  broken_shear = 3,    // was bonded, broke at the shear limit (FF only); now a slip contact
};

// Discs, struct of arrays. Index p in [0, n) changes on removal and re-sort; id[p] does not.
struct ParticleStore {
  // Hot, primary.
  std::vector<double> x_m;             // [n] centre x, m
  std::vector<double> y_m;             // [n] centre y, m
  std::vector<double> vx_m_per_s;      // [n] velocity x at time_s (synchronous), m/s
  std::vector<double> vy_m_per_s;      // [n] velocity y at time_s, m/s
  std::vector<double> fx_N;            // [n] force of the last kick (contacts + walls + body
  std::vector<double> fy_N;            //     force, after local damping), N per m
  std::vector<double> radius_m;        // [n] radius, m
  std::vector<double> inv_mass_per_kg;  // [n] 1 / (density pi r^2 * 1 m); 0 = kinematic disc
  // Rotation, primary; allocated ([n]) only when scene.free_rotation, empty otherwise.
  // Moment of inertia I = m r^2 / 2 (uniform disc), so 1/I = 2 inv_mass / r^2.
  std::vector<double> omega_rad_per_s;  // [n] angular velocity (counter-clockwise +), rad/s
  std::vector<double> torque_N_m;       // [n] torque of the last kick, N m per m
  std::vector<double> theta_rad;        // [n] accumulated rotation angle, rad
  // Cold, primary.
  std::vector<std::uint32_t> id;  // [n] stable id: the index at make_state, never reused
  std::vector<std::uint16_t> bonds_broken;  // [n] bonds of this disc broken so far (tension or
                                            // shear); allocated only when scene.bonds is set

  std::uint32_t size() const { return static_cast<std::uint32_t>(x_m.size()); }
};

// Contacts (pairs within the Verlet skin plus bonded pairs at any gap), struct of arrays.
// Sign conventions: n = (x_j - x_i) / |x_j - x_i| points from i to j, t = (-n_y, n_x);
// the contact force on j is fn n + fs t, on i its opposite; torques -l_i fs on i, -l_j fs on j,
// l = r - overlap / 2 the branch-vector length from a centre to the contact point (PFC).
// INVARIANT: i[c] < j[c], and the list is sorted by (i, j) without duplicates.
struct ContactStore {
  // Primary.
  std::vector<std::uint32_t> i;   // [nc] first disc, i < j
  std::vector<std::uint32_t> j;   // [nc] second disc
  std::vector<double> fs_N;       // [nc] shear force history (incremental, kept across steps
                                  //      and rebuilds), N per m; 0 while the discs are apart
  // Bonds, primary; allocated ([nc]) only when scene.bonds is set, empty otherwise.
  std::vector<std::uint8_t> bond;  // [nc] BondState
  std::vector<double> c_mu_N_per_m;  // [nc] c_mu of this contact (protocols lower it), N per m
  // Derived: recomputed by every force pass from positions and fs_N (valid at step
  // boundaries; after a protocol's rebuild_neighbours() only once the next pass ran).
  std::vector<double> fn_N;        // [nc] normal force, compression positive, N per m
  std::vector<double> fx_N;        // [nc] force on j (x), N per m
  std::vector<double> fy_N;        // [nc] force on j (y), N per m
  // Derived from i by the neighbour search (rebuild_adjacency()): the rows of the list.
  std::vector<std::uint32_t> row_start;  // [n+1] contacts with i == p: [row_start[p], row_start[p+1])

  std::uint32_t size() const { return static_cast<std::uint32_t>(i.size()); }
};

// Disc-wall candidate pairs (discs within radius + skin of a wall at the last rebuild).
// Walls are frictionless, so these carry no history. Primary (they depend on the positions
// at the last rebuild); sorted by (particle, wall), which the force pass walks per disc.
struct WallContactStore {
  std::vector<std::uint32_t> particle;  // [nw] disc index
  std::vector<std::uint32_t> wall;      // [nw] wall index
  std::uint32_t size() const { return static_cast<std::uint32_t>(particle.size()); }
};

// One wall: geometry, control (protocols may change it between phases) and read-out.
struct WallState {
  // Primary.
  Vec2 p0_m;                   // current first endpoint, m
  Vec2 p1_m;                   // current second endpoint, m
  Vec2 normal;                 // inward unit normal (towards the particles), constant
  double k_normal_N_per_m = 0.0;  // wall spring stiffness, N/m per m
  WallMotion motion = WallMotion::fixed;
  Vec2 velocity_m_per_s;       // current velocity (prescribed, or the servo's last output)
  double target_stress_Pa = 0.0;   // servo target, compressive positive
  double gain_alpha = 0.5;         // servo alpha [-]
  double max_speed_m_per_s = std::numeric_limits<double>::infinity();  // servo speed cap
  Vec2 ref_p0_m;               // p0 at the last neighbour rebuild (skin test), m
  // Read-out of the last force pass (derived).
  Vec2 force_N;                // total force the discs exert on the wall, N per m
  double normal_force_N = 0.0;  // sum of the spring forces (compressive positive), N per m
  double stress_Pa = 0.0;       // normal_force / loaded_length, Pa
  double loaded_length_m = 0.0;  // the length of specimen face it loads (Wall::loaded_length),
                                 // m; also the servo gain's; not in checkpoints (every force
                                 // pass sets it before a servo reads it)
  std::uint32_t n_contacts = 0;  // discs touching the wall
  double spring_energy_J = 0.0;  // sum of k delta^2 / 2 over its contacts, J per m
};

// Neighbour-search bookkeeping (primary: it decides when the next rebuild happens).
struct NeighbourState {
  double skin_m = 0.0;                // Verlet skin, m
  std::vector<double> x_ref_m;        // [n] x at the last rebuild, m
  std::vector<double> y_ref_m;        // [n] y at the last rebuild, m
  std::uint64_t rebuilds = 0;         // rebuilds so far
  std::uint32_t rebuilds_since_resort = 0;
  bool rebuild_requested = false;     // set by protocols (radius change, insertion): rebuild
                                      // before the next force pass
};

// Cumulative counters (primary).
struct Counters {
  std::uint64_t bonds_broken_tension = 0;  // bonds broken at Fn < -t_mu so far
  std::uint64_t bonds_broken_shear = 0;    // bonds broken at the shear limit (FF) so far
  std::uint64_t particles_removed = 0;     // discs deleted by remove_particles()
  double work_by_walls_J = 0.0;            // work the walls' motion did on the discs, J per m
};

// Scheduling, not physics: where the step's parallel passes cut the discs among the threads
// (contiguous blocks, thread t taking [n cut[t], n cut[t+1])). Every cut gives bit-identical
// results (the force sums run in a fixed order, see step.cpp), so the cut only moves work
// between cores: step() moves it towards each thread's measured speed, because the cores of
// a shared machine do not run equally fast (docs/measurements/benchmarks.md, "Threads"). Not
// saved in checkpoints; empty = an even cut.
struct ThreadSplit {
  std::vector<double> cut;  // [threads + 1] fractions of n: 0 = cut[0] < cut[1] < ... < cut[nt] = 1
};

// The whole mutable state of a run.
struct State {
  ParticleStore particles;
  ContactStore contacts;
  std::vector<WallState> walls;     // [number of scene walls], same order as Scene::walls
  WallContactStore wall_contacts;
  NeighbourState neighbour;
  Counters counters;
  double time_s = 0.0;              // simulated time, s
  std::uint64_t step = 0;           // steps done
  double dt_s = 0.0;                // time step in use, s
  double dt_critical_s = 0.0;       // critical time step at the last evaluation, s
  Box domain;                       // guard domain: discs must stay inside (scene's, or
                                    // the default computed by make_state), m
  double energy_reference_J = std::numeric_limits<double>::quiet_NaN();  // energy-growth
                                    // guard: its energy (gravity potential from the domain's
                                    // lowest corner) when the first run() started, J per m
  double energy_scale_J = std::numeric_limits<double>::quiet_NaN();  // its scale: max(kinetic
                                    // + elastic, gravity potential above the lowest disc) at
                                    // that moment, J per m (run.cpp)
  ThreadSplit split;                // scheduling hint (above); no effect on results
};

}  // namespace demla::dem
