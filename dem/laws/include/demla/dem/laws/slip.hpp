#pragma once
// The unbonded (slip) contact: exists while overlap > 0 (history reset once apart);
// Fn = kn overlap, incremental Fs clamped to |Fs| <= Fn mu. Units as in law.hpp.
// Written without branches: the force pass runs it on every candidate pair, touching or not.
// The positive part is taken as (o + |o|) / 2, exactly o for o > 0 and +0 otherwise (an overlap
// is never -0), i.e. bit for bit std::max(o, 0.0), which GCC 12 compiles into a compare and a
// branch that mispredicts on every other apart pair (docs/measurements/benchmarks.md).
#include <algorithm>
#include <cmath>

#include "demla/dem/laws/law.hpp"

namespace demla::dem::laws {

inline void slip_law(double overlap, double du_t, const LawParams& p, double& fn, double& fs) {
  fn = p.kn_N_per_m * (0.5 * (overlap + std::abs(overlap)));  // apart: 0
  const double lim = p.mu * fn;                                // apart: 0, so the clamp resets fs to (+-)0
  fs = std::min(std::max(fs - p.ks_N_per_m * du_t, -lim), lim);
}

}  // namespace demla::dem::laws
