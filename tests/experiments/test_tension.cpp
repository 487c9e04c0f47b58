// The direct tension test (dem/experiments/src/tension.cpp): on a square lattice of bonded
// discs, whose tensile strength is known in closed form (every vertical bond of a row carries
// F, and they break together at t_mu = c_mu / tan(phi_mu): sigma_t = t_mu / (2 r)), and on the
// calibration specimen, whose strength must scale with c_mu (the bond's strength is the only
// strength in tension) and be reproducible.
#include "demla/experiments/tension.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "demla/dem/monitors.hpp"
#include "demla_test/dem_fixtures.hpp"

using namespace demla::dem;

namespace {

constexpr double kR = 0.01;      // m
constexpr double kCmu = 2000.0;  // N/m
constexpr double kTan = 0.5;     // t_mu = 4000 N/m

// A lattice of rows x cols discs of radius kR, touching with 0.1 % overlap, every contact
// bonded (DF), frictionless apart from the bond's tan(phi_mu), damped.
struct Lattice {
  Scene scene;
  State state;
};
Lattice lattice(int rows, int cols) {
  std::vector<double> x, y, r;
  demla::test::square_lattice(rows, cols, kR, 1e-3, x, y, r);
  Lattice l;
  l.scene = demla::test::discs_scene(x, y, r, 1.0e7);
  l.scene.material.tan_phi_mu = kTan;
  Bonds b;
  b.model = BondModel::DF;
  b.c_mu_N_per_m = kCmu;
  b.bond_initial_contacts = true;
  l.scene.bonds = b;
  l.scene.damping = LocalDamping{0.7};
  l.state = make_state(l.scene);
  return l;
}

}  // namespace

// The lattice's strength is t_mu / (2 r) (to the lattice's 0.1 % overlap and the pull's
// dynamics: 1 %), every vertical bond of one row breaks in tension, none in shear.
TEST(Tension, LatticeBreaksAtTheBondsTensileStrength) {
  Lattice l = lattice(12, 8);
  TensionPull pull;
  pull.grip_depth_m = 1.5 * kR;  // one row each
  pull.strain_rate_per_s = 0.02;
  pull.max_strain = 0.05;
  pull.record_every_steps = 20;
  const TensionResult r = pull_apart(l.scene, l.state, pull);
  ASSERT_FALSE(is_trouble(r.status)) << r.message;
  EXPECT_EQ(r.top_grip, 8u);
  EXPECT_EQ(r.bottom_grip, 8u);
  EXPECT_TRUE(r.peaked) << r.message;
  const double width = 2.0 * kR * 8 * (1.0 - 1e-3) + 2.0 * kR * 1e-3;  // the bounding box
  EXPECT_NEAR(r.width_m, width, 1e-12);
  const double expected = 8 * (kCmu / kTan) / width;
  EXPECT_NEAR(r.peak_stress_Pa, expected, 0.01 * expected) << r.message;
  EXPECT_GE(r.series.back().bonds_broken_tension, 8u);
  EXPECT_EQ(r.series.back().bonds_broken_shear, 0u);
  // Strain starts at zero, the stress at the lattice's preload: each vertical contact's
  // overlap 2 r 1e-3 pushes with k 2 r 1e-3 (compression: negative tension).
  EXPECT_NEAR(r.series.front().strain, 0.0, 1e-15);
  EXPECT_NEAR(r.series.front().stress_Pa, -8 * 1.0e7 * 2.0 * kR * 1e-3 / width, 1e-6 * expected);
}

// Bad pulls are refused naming the field.
TEST(Tension, BadPullIsRefusedNamingTheField) {
  Lattice l = lattice(4, 4);
  TensionPull bad;
  bad.grip_depth_m = 0.0;
  try {
    pull_apart(l.scene, l.state, bad);
    ADD_FAILURE() << "grip_depth_m = 0 was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("grip_depth_m"), std::string::npos) << e.what();
  }
  TensionSpec none;
  try {
    run_tension_test(none);
    ADD_FAILURE() << "a test without bonds was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("specimen.bonds"), std::string::npos) << e.what();
  }
}

// The calibration specimen (a small one: 0.04 m, about 150 discs): bonded, released, pulled;
// it peaks, its strength doubles with c_mu (to 10 %: what breaks first depends on the force
// network, which c_mu does not change before the first break), and a second run gives the
// same doubles.
TEST(Tension, SpecimenStrengthScalesWithTheBondsCohesion) {
  TensionSpec s;
  s.specimen.box_side_m = 0.04;
  s.specimen.confining_pressure_Pa = 10.0e3;
  s.specimen.tan_phi_mu = 0.3;
  Bonds b;
  b.c_mu_N_per_m = 500.0;
  s.specimen.bonds = b;
  s.pull.strain_rate_per_s = 0.05;
  s.pull.max_strain = 0.1;
  const TensionTest a = run_tension_test(s);
  ASSERT_FALSE(is_trouble(a.pull.status)) << a.pull.message;
  EXPECT_TRUE(a.isotropic.reached);
  EXPECT_GT(a.bonds_formed, 0u);
  EXPECT_TRUE(a.pull.peaked) << a.pull.message;
  EXPECT_GT(a.pull.peak_stress_Pa, 0.0);
  std::printf("tension: %u bonds, sigma_t = %.1f kPa at strain %.2e (t_mu / d_mean = %.1f kPa), %llu steps, %.2f s; %s\n",
              a.bonds_formed, a.pull.peak_stress_Pa / 1e3, a.pull.strain_at_peak,
              a.bond_tensile_strength_N_per_m / a.mean_diameter_m / 1e3, static_cast<unsigned long long>(a.pull.steps),
              a.pull.seconds, a.pull.message.c_str());
  TensionSpec s2 = s;
  s2.specimen.bonds->c_mu_N_per_m = 2.0 * b.c_mu_N_per_m;
  const TensionTest twice = run_tension_test(s2);
  ASSERT_TRUE(twice.pull.peaked) << twice.pull.message;
  EXPECT_NEAR(twice.pull.peak_stress_Pa / a.pull.peak_stress_Pa, 2.0, 0.2);
  const TensionTest again = run_tension_test(s);
  EXPECT_EQ(again.pull.peak_stress_Pa, a.pull.peak_stress_Pa);
  EXPECT_EQ(again.pull.steps, a.pull.steps);
}
