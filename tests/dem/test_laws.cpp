// The force-displacement laws of one contact (dem/laws/include/demla/dem/laws/) against their
// definitions (paper, section 4, Table II; docs/design.md "DEM model").
#include "demla/dem/laws/dispatch.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace demla::dem;
using demla::dem::laws::BondEvent;
using demla::dem::laws::LawParams;

namespace {
constexpr LawParams kLaw{1.0e6, 5.0e5, 0.2};  // kn, ks, mu
constexpr auto kIntact = static_cast<std::uint8_t>(BondState::intact);
}  // namespace

TEST(SlipLaw, ApartMeansNoForceAndNoHistory) {
  double fn = 7.0, fs = 3.0;
  laws::slip_law(-1e-6, 1e-6, kLaw, fn, fs);
  EXPECT_EQ(fn, 0.0);
  EXPECT_EQ(fs, 0.0);
  fn = 7.0;
  fs = 3.0;
  laws::slip_law(0.0, 1e-6, kLaw, fn, fs);  // touching exactly: no contact
  EXPECT_EQ(fs, 0.0);
}

TEST(SlipLaw, ElasticThenCoulomb) {
  double fn = 0.0, fs = 0.0;
  const double overlap = 1e-4;  // fn = 100 N, limit 20 N
  laws::slip_law(overlap, 1e-5, kLaw, fn, fs);
  EXPECT_DOUBLE_EQ(fn, 100.0);
  EXPECT_DOUBLE_EQ(fs, -5.0);  // -ks du
  for (int k = 0; k < 10; ++k) laws::slip_law(overlap, 1e-5, kLaw, fn, fs);
  EXPECT_DOUBLE_EQ(fs, -20.0);  // |fs| = fn mu
  laws::slip_law(overlap, -2e-5, kLaw, fn, fs);  // unloading is elastic again
  EXPECT_DOUBLE_EQ(fs, -10.0);
}

TEST(BondedLawDF, BreaksInTensionJustPastTmu) {
  const double c = 10.0, t_mu = c / kLaw.mu;  // 50 N
  // Just below t_mu holds; just past it breaks with Fn = Fs = 0.
  std::uint8_t bond = kIntact;
  double fn = 0.0, fs = 1.0;
  EXPECT_EQ(laws::DuctileFragile::bonded(-0.9999 * t_mu / kLaw.kn_N_per_m, 0.0, kLaw, c, fn, fs, bond),
            BondEvent::none);
  EXPECT_DOUBLE_EQ(fn, -0.9999 * t_mu);
  EXPECT_EQ(bond, kIntact);
  fs = 1.0;
  EXPECT_EQ(laws::DuctileFragile::bonded(-1.0001 * t_mu / kLaw.kn_N_per_m, 0.0, kLaw, c, fn, fs, bond),
            BondEvent::broke_tension);
  EXPECT_EQ(fn, 0.0);
  EXPECT_EQ(fs, 0.0);
  EXPECT_EQ(bond, static_cast<std::uint8_t>(BondState::broken_tension));
}

TEST(BondedLawDF, ShearClampedAtFnTanPhiPlusC) {
  const double c = 10.0;
  std::uint8_t bond = kIntact;
  double fn = 0.0, fs = 0.0;
  const double overlap = 5e-5;  // fn = 50 N, limit 50 * 0.2 + 10 = 20 N
  for (int k = 0; k < 100; ++k) laws::DuctileFragile::bonded(overlap, 1e-6, kLaw, c, fn, fs, bond);
  EXPECT_DOUBLE_EQ(fs, -20.0);
  EXPECT_EQ(bond, kIntact);
  // In tension the limit shrinks linearly: fn = -25 N -> limit 5 N.
  laws::DuctileFragile::bonded(-2.5e-5, 0.0, kLaw, c, fn, fs, bond);
  EXPECT_DOUBLE_EQ(fn, -25.0);
  EXPECT_DOUBLE_EQ(fs, -5.0);
  EXPECT_EQ(bond, kIntact);
}

TEST(BondedLawFF, ShearFailureBreaksToFriction) {
  const double c = 10.0;
  std::uint8_t bond = kIntact;
  double fn = 0.0, fs = -19.9;
  const double overlap = 5e-5;  // limit 20 N
  EXPECT_EQ(laws::FragileFragile::bonded(overlap, 1e-7, kLaw, c, fn, fs, bond), BondEvent::none);
  EXPECT_DOUBLE_EQ(fs, -19.95);
  EXPECT_EQ(laws::FragileFragile::bonded(overlap, 1e-6, kLaw, c, fn, fs, bond), BondEvent::broke_shear);
  EXPECT_EQ(bond, static_cast<std::uint8_t>(BondState::broken_shear));
  EXPECT_DOUBLE_EQ(fn, 50.0);
  EXPECT_DOUBLE_EQ(fs, -10.0);  // fn mu
  // Shear failure in tension: a slip contact carries nothing.
  bond = kIntact;
  fs = 4.9;
  EXPECT_EQ(laws::FragileFragile::bonded(-2.5e-5, -1e-6, kLaw, c, fn, fs, bond), BondEvent::broke_shear);
  EXPECT_EQ(fn, 0.0);
  EXPECT_EQ(fs, 0.0);
}

TEST(BondedLawDD, TensionClampedBondStays) {
  const double c = 10.0, t_mu = 50.0;
  std::uint8_t bond = kIntact;
  double fn = 0.0, fs = 3.0;
  EXPECT_EQ(laws::DuctileDuctile::bonded(-1e-3, 0.0, kLaw, c, fn, fs, bond), BondEvent::none);
  EXPECT_DOUBLE_EQ(fn, -t_mu);
  EXPECT_EQ(fs, 0.0);
  EXPECT_EQ(bond, kIntact);
}

TEST(BondedLaw, ZeroFrictionMeansInfiniteTensileStrength) {
  const LawParams law{1.0e6, 1.0e6, 0.0};
  std::uint8_t bond = kIntact;
  double fn = 0.0, fs = 0.0;
  EXPECT_EQ(laws::DuctileFragile::bonded(-1.0, 0.0, law, 10.0, fn, fs, bond), BondEvent::none);
  EXPECT_DOUBLE_EQ(fn, -1.0e6);
  // Shear limit is then c alone.
  for (int k = 0; k < 10; ++k) laws::DuctileFragile::bonded(0.0, 1e-5, law, 10.0, fn, fs, bond);
  EXPECT_DOUBLE_EQ(fs, -10.0);
  EXPECT_EQ(bond, kIntact);
}

// t_mu = c / mu is 0 for c = 0 whatever mu (0 / 0 included): a bond of zero
// cohesion carries no tension. With c = 0 and mu = 0 the old test fn mu < -c read 0 < -0
// (false) and held any tension, so a frictionless phase or weathering down to c = 0 glued
// the discs together.
TEST(BondedLaw, ZeroCohesionCarriesNoTensionWhateverTheFriction) {
  for (const double mu : {0.0, 0.2}) {
    const LawParams law{1.0e6, 1.0e6, mu};
    for (const double overlap : {-1e-12, -1e-6, -1.0}) {
      std::uint8_t bond = kIntact;
      double fn = 0.0, fs = 0.0;
      EXPECT_EQ(laws::DuctileFragile::bonded(overlap, 0.0, law, 0.0, fn, fs, bond), BondEvent::broke_tension)
          << "mu " << mu << " overlap " << overlap;
      EXPECT_EQ(bond, static_cast<std::uint8_t>(BondState::broken_tension));
      EXPECT_EQ(fn, 0.0);
      EXPECT_EQ(fs, 0.0);
      bond = kIntact;
      EXPECT_EQ(laws::FragileFragile::bonded(overlap, 0.0, law, 0.0, fn, fs, bond), BondEvent::broke_tension);
      EXPECT_EQ(fn, 0.0);
      // DD is ductile in tension: it stays bonded but at t_mu = 0 it carries nothing.
      bond = kIntact;
      fs = 3.0;
      EXPECT_EQ(laws::DuctileDuctile::bonded(overlap, 0.0, law, 0.0, fn, fs, bond), BondEvent::none);
      EXPECT_EQ(bond, kIntact);
      EXPECT_EQ(fn, 0.0);
      EXPECT_EQ(fs, 0.0);
    }
    // In compression a zero-cohesion bond is a friction contact: |fs| <= fn mu, no break.
    std::uint8_t bond = kIntact;
    double fn = 0.0, fs = 0.0;
    for (int k = 0; k < 20; ++k) laws::DuctileFragile::bonded(5e-5, 1e-5, law, 0.0, fn, fs, bond);
    EXPECT_EQ(bond, kIntact);
    EXPECT_DOUBLE_EQ(fn, 50.0);
    EXPECT_DOUBLE_EQ(fs, -50.0 * mu);
  }
}
