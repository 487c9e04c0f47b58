#pragma once
// Force-displacement laws of one disc-disc contact (paper, sections 3-4; docs/design.md "DEM
// model"). Pure functions of the contact's history (fs, bond) and the kinematics of this
// step, so they are unit-tested on their own and inlined into the force pass.
//
// Inputs: overlap = r_i + r_j - |x_j - x_i| (m, negative = gap), du_t = relative tangential
// displacement increment of this step (m, along t = z x n). In/out: fs (N, shear force
// history), bond (BondState). Out: fn (N, compression positive).
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "demla/dem/scene.hpp"
#include "demla/dem/state.hpp"

namespace demla::dem::detail {

struct LawParams {
  double kn_N_per_m;  // normal stiffness
  double ks_N_per_m;  // shear stiffness
  double mu;          // tan(phi_mu)
};

// What happened to a bond this step.
enum class BondEvent : std::uint8_t { none = 0, broke_tension = 1, broke_shear = 2 };

// Unbonded (slip) contact: exists while overlap > 0 (history reset once apart);
// Fn = kn overlap, incremental Fs clamped to |Fs| <= Fn mu. Written without branches (the
// force pass runs it on every candidate pair, touching or not).
// The positive part is taken as (o + |o|) / 2, exactly o for o > 0 and +0 otherwise (an
// overlap is never -0: rsum - d of equal values is +0), i.e. bit for bit std::max(o, 0.0),
// which GCC 12 compiles into a compare and a branch: it mispredicts on every other apart
// pair and, coming after the sqrt, resolves late (this loop ran ~35 % slower with it).
inline void slip_law(double overlap, double du_t, const LawParams& p, double& fn, double& fs) {
  fn = p.kn_N_per_m * (0.5 * (overlap + std::abs(overlap)));  // apart: 0
  const double lim = p.mu * fn;                // apart: 0, so the clamp resets fs to (+-)0
  fs = std::min(std::max(fs - p.ks_N_per_m * du_t, -lim), lim);
}

// Intact bond (bond == intact on entry), Mohr-Coulomb in the (Fn, Fs) plane with cohesion c.
// Elastic trial Fn = kn overlap (negative in tension), Fs -= ks du_t; then, in this order:
//  1. tension: Fn < -t_mu (t_mu = c / mu, tested as Fn mu < -c so mu = 0 means infinite
//     strength when c > 0; c = 0 means t_mu = 0 whatever mu, tested as Fn < 0: a bond of
//     zero cohesion carries no tension, issue 7 item 5, where Fn mu < -c read 0 < -0):
//     DF, FF: the bond breaks, Fn = Fs = 0, from now on a slip contact;
//     DD: Fn = -t_mu, Fs = 0, the bond stays.
//  2. shear: |Fs| > Fn mu + c:
//     DF, DD: Fs = sign(Fs) (Fn mu + c), the bond stays;
//     FF: the bond breaks and the contact continues as a slip contact: Fs = sign(Fs) Fn mu
//         if the discs overlap, else Fn = Fs = 0 (a slip contact carries no tension).
template <BondModel kModel>
inline BondEvent bonded_law(double overlap, double du_t, const LawParams& p, double cohesion_N, double& fn,
                            double& fs, std::uint8_t& bond) {
  fn = p.kn_N_per_m * overlap;
  fs -= p.ks_N_per_m * du_t;
  const bool too_tense = cohesion_N > 0.0 ? fn * p.mu < -cohesion_N : fn < 0.0;
  if (too_tense) {
    if constexpr (kModel == BondModel::DD) {
      fn = cohesion_N > 0.0 ? -cohesion_N / p.mu : 0.0;  // c > 0 here needs mu > 0 (fn mu < -c < 0)
      fs = 0.0;
      return BondEvent::none;
    } else {
      fn = 0.0;
      fs = 0.0;
      bond = static_cast<std::uint8_t>(BondState::broken_tension);
      return BondEvent::broke_tension;
    }
  }
  const double lim = fn * p.mu + cohesion_N;  // >= 0 after the tension check
  if (std::abs(fs) > lim) {
    if constexpr (kModel == BondModel::FF) {
      bond = static_cast<std::uint8_t>(BondState::broken_shear);
      if (overlap > 0.0) {
        fs = std::copysign(fn * p.mu, fs);
      } else {
        fn = 0.0;
        fs = 0.0;
      }
      return BondEvent::broke_shear;
    } else {
      fs = std::copysign(lim, fs);
    }
  }
  return BondEvent::none;
}

}  // namespace demla::dem::detail
