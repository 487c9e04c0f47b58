#pragma once
// The names a scene file gives the scene's enumerations, one table per enumeration: the reader
// (toml_reader.cpp) accepts exactly these and the writer (scene_writer.cpp) writes them.
#include <cstddef>
#include <stdexcept>
#include <string>

#include "demla/dem/scene.hpp"

namespace demla::dem::scene_keys {

template <class E>
struct EnumName {
  E value;
  const char* name;
};
// The bond laws' names: the table in demla/dem/laws/bond_models.hpp.
inline constexpr EnumName<BondModel> kBondModels[] = {
#define DEMLA_BOND_LAW_KEY(e, name, type) {BondModel::e, name},
    DEMLA_BOND_LAWS(DEMLA_BOND_LAW_KEY)
#undef DEMLA_BOND_LAW_KEY
};
inline constexpr EnumName<WallMotion> kWallMotions[] = {
    {WallMotion::fixed, "fixed"}, {WallMotion::velocity, "velocity"}, {WallMotion::servo, "servo"}};
inline constexpr EnumName<GenerationMethod> kMethods[] = {{GenerationMethod::random_no_overlap, "random_no_overlap"},
                                                   {GenerationMethod::expansion, "expansion"}};
inline constexpr EnumName<MonitorId> kMonitors[] = {
    {MonitorId::kinetic_energy_J, "kinetic_energy_J"},
    {MonitorId::unbalanced_force_ratio, "unbalanced_force_ratio"},
    {MonitorId::bonds_intact, "bonds_intact"},
    {MonitorId::bonds_broken_tension, "bonds_broken_tension"},
    {MonitorId::bonds_broken_shear, "bonds_broken_shear"},
    {MonitorId::max_overlap_over_diameter, "max_overlap_over_diameter"},
    {MonitorId::wall_stress_Pa, "wall_stress_Pa"},
    {MonitorId::kinetic_energy_bonded_J, "kinetic_energy_bonded_J"}};
inline constexpr EnumName<EquilibriumCriterion> kCriteria[] = {
    {EquilibriumCriterion::unbalanced_force_ratio, "unbalanced_force_ratio"},
    {EquilibriumCriterion::kinetic_to_elastic_energy, "kinetic_to_elastic_energy"}};
inline constexpr EnumName<Crossing> kCrossings[] = {{Crossing::rises_above, "rises_above"},
                                             {Crossing::falls_below, "falls_below"}};

template <class E, std::size_t N>
const char* enum_name(const EnumName<E> (&table)[N], E v) {
  for (const auto& e : table) {
    if (e.value == v) return e.name;
  }
  throw std::invalid_argument("scene: enum value " + std::to_string(static_cast<int>(v)) + " has no name");
}

template <class E, std::size_t N>
std::string enum_names(const EnumName<E> (&table)[N]) {
  std::string s;
  for (const auto& e : table) s += (s.empty() ? "" : ", ") + std::string(e.name);
  return s;
}

}  // namespace demla::dem::scene_keys
