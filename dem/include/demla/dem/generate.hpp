#pragma once
// The initial discs of a run: random generation (paper, section 2.1) and the checks every
// initial set of discs passes before a run may start from it. Pure geometry: nothing here
// steps. The expansion method, which grows the discs by running the engine, is an experiment
// (demla/experiments/expansion.hpp).
//
// Random placement: radii uniform in [r_min, r_max], centres placed at random without
// overlap inside a box (random sequential addition over a cell grid, largest disc first).
// Deterministic: the same Generation (seed included) gives the same discs on every machine
// (own uniform-deviate mapping of std::mt19937_64, no std:: distributions).
#include <cstdint>
#include <string>
#include <vector>

#include "demla/dem/scene.hpp"

namespace demla::dem {

struct Discs {
  std::vector<double> x_m;       // [n] centre x, m
  std::vector<double> y_m;       // [n] centre y, m
  std::vector<double> radius_m;  // [n] radius, m
};

// Random sequential placement of a Generation spec at the placement radii: the drawn radii
// for random_no_overlap, expansion_factor * the drawn radii for expansion (radius_m holds
// the placement radii). Throws std::invalid_argument naming the scene field for a bad spec,
// and when a disc cannot be placed within max_attempts_per_disc tries (too dense for random
// placement): 'particles.generate.porosity' / '.count' for random_no_overlap (use the
// expansion method), 'particles.generate.expansion_factor' for expansion (lower it).
Discs place_discs(const Generation& spec);

// The discs a run of `scene` starts from before they are checked (make_state(scene) uses it):
// the arrays it gives, or random placement of its generate spec. A spec asking for the
// expansion is refused (std::invalid_argument naming 'particles.generate.method'): it runs
// the engine; make its discs with demla/experiments/expansion.hpp, then make_state(scene, discs).
Discs initial_discs(const Scene& scene);

// Refuses initial discs a run cannot start from, which would otherwise run on and end later
// as left_domain or overlap_limit. Disc ids are indices into the arrays (the ids make_state
// gives). Refused:
//   - two discs whose centres coincide (closer than 1e-9 of the sum of their radii: the
//     contact direction is undefined);
//   - two discs overlapping by more than guards.max_overlap_over_diameter of the smaller
//     diameter (the run's overlap guard);
//   - a disc whose centre lies on a wall (within 1e-9 r of the segment, ends included) or
//     behind it: on the side opposite to the one particles_on_left names, where the centre
//     projects inside the segment, at any depth (the wall would throw it back);
//   - a disc overlapping a wall by more than guards.max_overlap_over_diameter of its diameter;
//   - a disc centred outside guards.domain, when the scene gives one.
// Throws std::invalid_argument "scene field '<field>': ..." listing the first few problems
// (disc ids, wall index and name, the amount) and how many there are. O(n log n + n walls).
void check_initial_discs(const Scene& scene, const std::vector<double>& x_m, const std::vector<double>& y_m,
                         const std::vector<double>& radius_m, const std::string& field);

// Memory a generation needs, estimated from the number of discs it makes (count, or porosity
// * box area / mean disc area) at kGenerationBytesPerDisc each. validate(Scene) refuses a spec
// whose estimate exceeds the machine's physical memory, naming 'particles.generate.count' or
// '.porosity' and the bytes it would need (a bare std::bad_alloc otherwise).
inline constexpr double kGenerationBytesPerDisc = 600.0;  // placement arrays (~60 B), the
    // generating State with its contacts (~240 B, bench/results/peer_lammps.txt) and the
    // run's State made from the result (~240 B), rounded up
double generation_disc_estimate(const Generation& spec);
double generation_memory_bytes(const Generation& spec);
void check_generation_memory(const Generation& spec);  // throws std::invalid_argument

// Porosity of discs in a box: 1 - (sum pi r^2) / box area.
double porosity(const std::vector<double>& radius_m, const Box& box);

}  // namespace demla::dem
