#pragma once
// Bonding the touching contacts of a State: the one operation make_state shares with the
// protocols (scene.bonds.bond_initial_contacts at t = 0, a bonding stage later on).
#include <cstdint>

#include "demla/dem/scene.hpp"
#include "demla/dem/state.hpp"

namespace demla::dem {

// Whether bond_contacts() may bond a pair whose bond broke earlier.
enum class BondAgain : std::uint8_t {
  never = 0,   // a broken bond stays broken (weathering never heals; the default)
  broken = 1,  // broken bonds that touch again are bonded anew (asked for explicitly)
};

// Bonds every contact that touches now (overlap > 0) and was never bonded, with cohesion
// c_mu = c_mu_N_per_m. RULE: a broken bond is never healed unless `again` says so (then broken
// pairs that touch are bonded again); an intact bond is never bonded twice (its cohesion,
// maybe weathered, stays). Pairs once bonded stay in the contact list at any gap (see
// neighbour.hpp), so a pair that broke, flew apart and came back is still known as broken.
// Requires scene.bonds (throws std::invalid_argument otherwise). Returns the number of
// contacts bonded by this call.
std::uint32_t bond_contacts(const Scene& scene, State& state, double c_mu_N_per_m, BondAgain again = BondAgain::never);

}  // namespace demla::dem
