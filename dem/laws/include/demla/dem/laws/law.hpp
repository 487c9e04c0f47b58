#pragma once
// What every contact law shares: its parameters, what a step did to a bond, and the steps of
// the Mohr-Coulomb bond (elastic trial, tension test, shear limit) that the bond laws compose.
// A law is a struct with two static functions (ductile_fragile.hpp is the model):
//   BondEvent bonded(overlap_m, du_t_m, const LawParams&, c_mu_N_per_m, fn_N&, fs_N&, bond&)
//     one step of an intact bond (bond == BondState::intact on entry): the forces, and bond
//     set to broken_tension / broken_shear if it breaks (then a slip contact from the next step);
//   double intact_fn(overlap_m, const LawParams&, c_mu_N_per_m)
//     the normal force (N) an intact bond carries at this overlap (the monitors' energies).
// It is registered in bond_models.hpp (name, enumerator) and nowhere else.
//
// Units: overlap = r_i + r_j - |x_j - x_i| (m, negative = gap); du_t = relative tangential
// displacement of this step (m, along t = z x n); fn (N, compression positive), fs (N, the shear
// force history); c_mu, the contact cohesion (N per m of disc thickness: a 2D force).
#include <cmath>
#include <cstdint>

namespace demla::dem::laws {

struct LawParams {
  double kn_N_per_m;  // normal stiffness
  double ks_N_per_m;  // shear stiffness
  double mu;          // tan(phi_mu), >= 0
};

// What happened to a bond this step.
enum class BondEvent : std::uint8_t { none = 0, broke_tension = 1, broke_shear = 2 };

// The elastic trial of a bond: Fn = kn overlap (negative in tension), Fs -= ks du_t.
inline void bond_trial(double overlap, double du_t, const LawParams& p, double& fn, double& fs) {
  fn = p.kn_N_per_m * overlap;
  fs -= p.ks_N_per_m * du_t;
}

// Tension beyond t_mu = c_mu / mu, tested as Fn mu < -c_mu so that mu = 0 is an infinite
// strength when c_mu > 0; c_mu = 0 is t_mu = 0 whatever mu, tested as Fn < 0 (Fn mu < -c would
// read 0 < -0: a bond of zero cohesion carries no tension).
inline bool too_tense(double fn, const LawParams& p, double c_mu_N_per_m) {
  return c_mu_N_per_m > 0.0 ? fn * p.mu < -c_mu_N_per_m : fn < 0.0;
}

// The bond's shear strength at Fn: Fn mu + c_mu (>= 0 once the tension test passed).
inline double shear_limit(double fn, const LawParams& p, double c_mu_N_per_m) { return fn * p.mu + c_mu_N_per_m; }

}  // namespace demla::dem::laws
