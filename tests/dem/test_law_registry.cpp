// A contact law added in laws/ alone: the engine built with a test law (test_law/elastic_bond.hpp,
// registered through the table's DEMLA_EXTRA_BOND_LAWS) names it, dispatches the force pass and
// the monitors to it, and keeps the shipped laws as they were. This file links that build of the
// engine (demla_dem_with_test_law), not demla::dem.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

#include "demla/dem/laws/dispatch.hpp"
#include "demla/dem/monitors.hpp"
#include "demla/dem/step.hpp"

using namespace demla::dem;

namespace {

// Two touching discs (overlap 0.1 um) (r = 1 cm, kn = ks = 1e6 N/m, tan phi_mu = 0.5), bonded at t = 0 with the
// given law and c_mu = 1 N/m (t_mu = 2 N); disc 0 held, disc 1 pulled along x at 1 mm/s.
Scene pulled_pair(BondModel model) {
  Scene s;
  s.material.density_kg_per_m3 = 1000.0;
  s.material.k_normal_N_per_m = 1.0e6;
  s.material.k_shear_N_per_m = 1.0e6;
  s.material.tan_phi_mu = 0.5;
  s.particles.x_m = {0.0, 0.02 - 1e-7};  // 0.1 um overlap: a contact at t = 0
  s.particles.y_m = {0.0, 0.0};
  s.particles.radius_m = {0.01, 0.01};
  s.particles.fixed = {1, 1};
  s.particles.vx_m_per_s = {0.0, 1e-3};
  s.particles.vy_m_per_s = {0.0, 0.0};
  s.bonds = Bonds{model, 1.0, true};
  return s;
}

}  // namespace

TEST(LawRegistry, ATestLawIsNamedParsedAndListedFromTheTableAlone) {
  EXPECT_STREQ(bond_model_name(BondModel::EL), "EL");
  EXPECT_EQ(bond_model_of("EL"), BondModel::EL);
  EXPECT_EQ(bond_model_of("DF"), BondModel::DF);
  EXPECT_FALSE(bond_model_of("el").has_value());
  EXPECT_EQ(bond_model_names(), "DF, FF, DD, EL");
  ASSERT_EQ(std::size(kAllBondModels), 4u);
  EXPECT_EQ(kAllBondModels[3], BondModel::EL);
  const bool elastic = with_bond_law(BondModel::EL, []<class Law>() { return std::is_same_v<Law, laws::ElasticBond>; });
  EXPECT_TRUE(elastic);
}

// The force pass runs the test law: the pulled pair's bond carries Fn = kn overlap (tension)
// far beyond t_mu and stays intact, where DF, in the same build, breaks at t_mu.
TEST(LawRegistry, TheForcePassAndTheMonitorsUseTheTestLaw) {
  for (const BondModel model : {BondModel::EL, BondModel::DF}) {
    const Scene scene = pulled_pair(model);
    State st = make_state(scene);
    ASSERT_EQ(st.contacts.size(), 1u);
    for (int k = 0; k < 20000; ++k) step(scene, st);
    const double gap_m = std::hypot(st.particles.x_m[1] - st.particles.x_m[0], st.particles.y_m[1] - st.particles.y_m[0]) - 0.02;
    const double t_mu_N = 1.0 / 0.5;
    ASSERT_GT(1.0e6 * gap_m, 10 * t_mu_N) << "pulled well past t_mu";
    if (model == BondModel::EL) {
      ASSERT_EQ(st.contacts.size(), 1u);
      EXPECT_EQ(st.contacts.bond[0], static_cast<std::uint8_t>(BondState::intact));
      EXPECT_EQ(st.counters.bonds_broken_tension, 0u);
      // The force of the last step, from the positions before its drift: kn times that overlap,
      // within the one step's displacement (1e-3 m/s x dt).
      EXPECT_NEAR(st.contacts.fn_N[0], -1.0e6 * gap_m, 1.0e6 * 1e-3 * st.dt_s * 1.01);
      // The monitors' normal force of an intact bond is the law's: kn overlap now.
      const Energies e = compute_energies(scene, st);
      EXPECT_NEAR(e.normal_spring_J, 0.5 * 1.0e6 * gap_m * gap_m, 1e-9 * e.normal_spring_J);
      EXPECT_NE(describe_setup(scene, st).line.find("EL bonds"), std::string::npos) << describe_setup(scene, st).line;
    } else {
      EXPECT_EQ(st.counters.bonds_broken_tension, 1u);
      for (std::uint32_t c = 0; c < st.contacts.size(); ++c) EXPECT_EQ(st.contacts.fn_N[c], 0.0);
    }
  }
}
