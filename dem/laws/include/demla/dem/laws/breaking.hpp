#pragma once
// The break of a bond, shared by the laws that break (ductile_fragile.hpp, fragile_fragile.hpp).
// Apart from law.hpp because it needs BondState (state.hpp), which law.hpp, read by the table
// of laws (bond_models.hpp) through scene.hpp, must not include.
#include <cstdint>

#include "demla/dem/laws/law.hpp"
#include "demla/dem/state.hpp"

namespace demla::dem::laws {

// A bond that breaks this step: Fn = Fs = 0, the bond byte set to `how` (broken_tension or
// broken_shear); the contact is a slip contact from the next step.
inline BondEvent break_bond(BondState how, double& fn, double& fs, std::uint8_t& bond) {
  fn = 0.0;
  fs = 0.0;
  bond = static_cast<std::uint8_t>(how);
  return how == BondState::broken_tension ? BondEvent::broke_tension : BondEvent::broke_shear;
}

}  // namespace demla::dem::laws
