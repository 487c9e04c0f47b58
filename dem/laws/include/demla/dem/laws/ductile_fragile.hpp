#pragma once
// DF, the paper's bond (section 4) and the default: fragile in tension, ductile in shear.
//   tension Fn < -t_mu: the bond breaks, Fn = Fs = 0, a slip contact from the next step;
//   shear |Fs| > Fn mu + c_mu: Fs = sign(Fs) (Fn mu + c_mu), the bond stays.
#include <cmath>
#include <cstdint>

#include "demla/dem/laws/breaking.hpp"

namespace demla::dem::laws {

struct DuctileFragile {
  static BondEvent bonded(double overlap, double du_t, const LawParams& p, double c_mu_N_per_m, double& fn,
                          double& fs, std::uint8_t& bond) {
    bond_trial(overlap, du_t, p, fn, fs);
    if (too_tense(fn, p, c_mu_N_per_m)) return break_bond(BondState::broken_tension, fn, fs, bond);
    const double lim = shear_limit(fn, p, c_mu_N_per_m);
    if (std::abs(fs) > lim) fs = std::copysign(lim, fs);
    return BondEvent::none;
  }
  static double intact_fn(double overlap, const LawParams& p, double) { return p.kn_N_per_m * overlap; }
};

}  // namespace demla::dem::laws
