#pragma once
// A law the engine does not ship, registered only in a test build of the engine
// (tests/dem/CMakeLists.txt, demla_dem_with_test_law): an elastic bond that neither breaks nor
// slips, Fn = kn overlap at any gap, Fs = -ks times the tangential displacement. It is written
// as any law in dem/laws/ is: a struct with bonded() and intact_fn() (law.hpp), and a row of
// the table (bond_models.hpp), here through DEMLA_EXTRA_BOND_LAWS.
#include <cstdint>

#include "demla/dem/laws/law.hpp"

namespace demla::dem::laws {

struct ElasticBond {
  static BondEvent bonded(double overlap, double du_t, const LawParams& p, double, double& fn, double& fs,
                          std::uint8_t&) {
    bond_trial(overlap, du_t, p, fn, fs);
    return BondEvent::none;
  }
  static double intact_fn(double overlap, const LawParams& p, double) { return p.kn_N_per_m * overlap; }
};

}  // namespace demla::dem::laws

#define DEMLA_EXTRA_BOND_LAWS(X) X(EL, "EL", laws::ElasticBond)
