#pragma once
// The bond laws' table: the one place a law is registered. Each row X(enumerator, "name", Type)
// gives the BondModel enumerator, the name scene files, JSON and the command line use, and the
// law's type (law.hpp says what a law provides; dispatch.hpp includes the types). The engine's
// force pass, the monitors, the scene reader and writer, and the printed summaries all read
// this table: a new law is one header in laws/ and one row here.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

// A build may append rows from a header of its own (tests/dem/test_law_registry.cpp builds the
// engine with a test law): DEMLA_EXTRA_BOND_LAWS_HEADER names it, and it defines
// DEMLA_EXTRA_BOND_LAWS(X) and the law's type.
#ifdef DEMLA_EXTRA_BOND_LAWS_HEADER
#include DEMLA_EXTRA_BOND_LAWS_HEADER
#else
#define DEMLA_EXTRA_BOND_LAWS(X)
#endif

#define DEMLA_BOND_LAWS(X)               \
  X(DF, "DF", laws::DuctileFragile)      \
  X(FF, "FF", laws::FragileFragile)      \
  X(DD, "DD", laws::DuctileDuctile)      \
  DEMLA_EXTRA_BOND_LAWS(X)

namespace demla::dem {

// Bonded Mohr-Coulomb contact laws (paper, section 4, Table II); each one's header says what it
// does: DF (ductile_fragile.hpp, the paper's and the default), FF (fragile_fragile.hpp), DD
// (ductile_ductile.hpp).
enum class BondModel : std::uint8_t {
#define DEMLA_BOND_LAW_ENUMERATOR(e, name, type) e,
  DEMLA_BOND_LAWS(DEMLA_BOND_LAW_ENUMERATOR)
#undef DEMLA_BOND_LAW_ENUMERATOR
};

// Every registered law, in table order.
inline constexpr BondModel kAllBondModels[] = {
#define DEMLA_BOND_LAW_VALUE(e, name, type) BondModel::e,
    DEMLA_BOND_LAWS(DEMLA_BOND_LAW_VALUE)
#undef DEMLA_BOND_LAW_VALUE
};

// The law's name ("DF"); "?" for a value outside the table.
inline const char* bond_model_name(BondModel m) {
  switch (m) {
#define DEMLA_BOND_LAW_NAME(e, name, type) \
  case BondModel::e:                       \
    return name;
    DEMLA_BOND_LAWS(DEMLA_BOND_LAW_NAME)
#undef DEMLA_BOND_LAW_NAME
  }
  return "?";
}

// The law of a name, exactly as in the table; nothing for another name.
inline std::optional<BondModel> bond_model_of(std::string_view name) {
#define DEMLA_BOND_LAW_PARSE(e, n, type) \
  if (name == n) return BondModel::e;
  DEMLA_BOND_LAWS(DEMLA_BOND_LAW_PARSE)
#undef DEMLA_BOND_LAW_PARSE
  return std::nullopt;
}

// The names in table order, joined by ", " ("DF, FF, DD"): for messages and help.
inline std::string bond_model_names() {
  std::string out;
#define DEMLA_BOND_LAW_LIST(e, name, type) out += (out.empty() ? "" : ", ") + std::string(name);
  DEMLA_BOND_LAWS(DEMLA_BOND_LAW_LIST)
#undef DEMLA_BOND_LAW_LIST
  return out;
}

}  // namespace demla::dem
