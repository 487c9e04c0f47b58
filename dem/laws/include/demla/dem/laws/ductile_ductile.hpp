#pragma once
// DD: ductile in both; the bond never breaks.
//   tension Fn < -t_mu: Fn = -t_mu (0 when c_mu = 0), Fs = 0;
//   shear |Fs| > Fn mu + c_mu: Fs = sign(Fs) (Fn mu + c_mu).
#include <cmath>
#include <cstdint>

#include "demla/dem/laws/law.hpp"

namespace demla::dem::laws {

struct DuctileDuctile {
  static BondEvent bonded(double overlap, double du_t, const LawParams& p, double c_mu_N_per_m, double& fn,
                          double& fs, std::uint8_t&) {
    bond_trial(overlap, du_t, p, fn, fs);
    if (too_tense(fn, p, c_mu_N_per_m)) {
      fn = c_mu_N_per_m > 0.0 ? -c_mu_N_per_m / p.mu : 0.0;  // c > 0 here needs mu > 0 (fn mu < -c < 0)
      fs = 0.0;
      return BondEvent::none;
    }
    const double lim = shear_limit(fn, p, c_mu_N_per_m);
    if (std::abs(fs) > lim) fs = std::copysign(lim, fs);
    return BondEvent::none;
  }
  // The tension clamp as the monitors always computed it (Fn mu < -c_mu: Fn = -c_mu / mu).
  static double intact_fn(double overlap, const LawParams& p, double c_mu_N_per_m) {
    const double fn = p.kn_N_per_m * overlap;
    return fn * p.mu < -c_mu_N_per_m ? -c_mu_N_per_m / p.mu : fn;
  }
};

}  // namespace demla::dem::laws
