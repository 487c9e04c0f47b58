#pragma once
// Random generation of initial discs (paper, section 2.1): radii uniform in [r_min, r_max],
// centres placed at random without overlap inside a box (random sequential addition over a
// cell grid), and the expansion method (placement at reduced radii, then growth back).
// Deterministic: the same Generation (seed included) gives the same discs on every machine
// (own uniform-deviate mapping of std::mt19937_64, no std:: distributions).
#include <cstdint>
#include <vector>

#include "demla/dem/scene.hpp"

namespace demla::dem {

struct Discs {
  std::vector<double> x_m;       // [n] centre x, m
  std::vector<double> y_m;       // [n] centre y, m
  std::vector<double> radius_m;  // [n] radius, m (for the expansion method: the grown radii)
};

// Generates the discs of a Generation spec. Throws std::invalid_argument (naming the field)
// for a bad spec, and std::runtime_error when a disc cannot be placed within
// max_attempts_per_disc tries (too dense for random placement: use the expansion method).
Discs generate_discs(const Generation& spec);

// Porosity of discs in a box: 1 - (sum pi r^2) / box area.
double porosity(const std::vector<double>& radius_m, const Box& box);

}  // namespace demla::dem
