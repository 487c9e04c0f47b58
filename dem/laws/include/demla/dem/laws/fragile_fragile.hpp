#pragma once
// FF: fragile in both.
//   tension Fn < -t_mu: the bond breaks, Fn = Fs = 0;
//   shear |Fs| > Fn mu + c_mu: the bond breaks and the contact goes on as a slip contact:
//   Fs = sign(Fs) Fn mu if the discs overlap, else Fn = Fs = 0 (a slip contact carries no tension).
#include <cmath>
#include <cstdint>

#include "demla/dem/laws/breaking.hpp"

namespace demla::dem::laws {

struct FragileFragile {
  static BondEvent bonded(double overlap, double du_t, const LawParams& p, double c_mu_N_per_m, double& fn,
                          double& fs, std::uint8_t& bond) {
    bond_trial(overlap, du_t, p, fn, fs);
    if (too_tense(fn, p, c_mu_N_per_m)) return break_bond(BondState::broken_tension, fn, fs, bond);
    if (std::abs(fs) > shear_limit(fn, p, c_mu_N_per_m)) {
      if (overlap <= 0.0) return break_bond(BondState::broken_shear, fn, fs, bond);
      bond = static_cast<std::uint8_t>(BondState::broken_shear);
      fs = std::copysign(fn * p.mu, fs);  // a slip contact at its friction limit
      return BondEvent::broke_shear;
    }
    return BondEvent::none;
  }
  static double intact_fn(double overlap, const LawParams& p, double) { return p.kn_N_per_m * overlap; }
};

}  // namespace demla::dem::laws
