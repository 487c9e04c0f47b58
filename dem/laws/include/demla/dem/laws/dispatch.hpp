#pragma once
// A bond law chosen at run time, called as a type: with_bond_law(model, f) returns
// f.template operator()<Law>() for the law the table (bond_models.hpp) registers under model,
// so a force pass is compiled once per law. Throws std::invalid_argument for a value outside
// the table.
#include <stdexcept>

#include "demla/dem/laws/bond_models.hpp"
#include "demla/dem/laws/ductile_ductile.hpp"
#include "demla/dem/laws/ductile_fragile.hpp"
#include "demla/dem/laws/fragile_fragile.hpp"
#include "demla/dem/laws/slip.hpp"

namespace demla::dem {

template <class F>
decltype(auto) with_bond_law(BondModel model, F&& f) {
  switch (model) {
#define DEMLA_BOND_LAW_CASE(e, name, type) \
  case BondModel::e:                       \
    return f.template operator()<type>();
    DEMLA_BOND_LAWS(DEMLA_BOND_LAW_CASE)
#undef DEMLA_BOND_LAW_CASE
  }
  throw std::invalid_argument("with_bond_law: not a registered bond model");
}

}  // namespace demla::dem
