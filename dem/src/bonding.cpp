// Bonding the touching contacts of a State (bonding.hpp).
#include "demla/dem/bonding.hpp"

#include <cmath>
#include <stdexcept>

namespace demla::dem {

std::uint32_t bond_contacts(const Scene& scene, State& s, double c_mu_N_per_m, BondAgain again) {
  if (!scene.bonds) throw std::invalid_argument("bond_contacts: the scene has no bonds component (scene.bonds)");
  if (!(c_mu_N_per_m >= 0.0) || !std::isfinite(c_mu_N_per_m)) {
    throw std::invalid_argument("bond_contacts: c_mu_N_per_m must be >= 0 and finite");
  }
  ContactStore& C = s.contacts;
  const ParticleStore& P = s.particles;
  std::uint32_t bonded = 0;
  constexpr std::uint8_t kNever = static_cast<std::uint8_t>(BondState::never_bonded);
  constexpr std::uint8_t kIntact = static_cast<std::uint8_t>(BondState::intact);
  constexpr std::uint8_t kTension = static_cast<std::uint8_t>(BondState::broken_tension);
  constexpr std::uint8_t kShear = static_cast<std::uint8_t>(BondState::broken_shear);
  for (std::uint32_t c = 0; c < C.size(); ++c) {
    // Never-bonded pairs, and broken ones only when asked (a bond byte carrying the
    // evaluation's just-broke flag is not yet counted: left alone).
    const std::uint8_t b = C.bond[c];
    const bool may = b == kNever || (again == BondAgain::broken && (b == kTension || b == kShear));
    if (!may) continue;
    const std::uint32_t i = C.i[c], j = C.j[c];
    const double d = std::hypot(P.x_m[j] - P.x_m[i], P.y_m[j] - P.y_m[i]);
    if (d < P.radius_m[i] + P.radius_m[j]) {
      C.bond[c] = kIntact;
      C.c_mu_N_per_m[c] = c_mu_N_per_m;
      ++bonded;
    }
  }
  return bonded;
}

}  // namespace demla::dem
