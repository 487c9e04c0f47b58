// Disc generation (dem/src/generate.cpp): no overlap, inside the box, radii in range,
// counts and porosity, determinism, clear failure when too dense, expansion method.
#include "demla/dem/generate.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "demla/dem/monitors.hpp"
#include "demla/dem/step.hpp"
#include "demla_test/dem_fixtures.hpp"
#include "demla_test/tolerance.hpp"

using namespace demla::dem;

namespace {

Generation spec() {
  Generation g;
  g.box = {0.0, 0.0, 0.2, 0.2};
  g.r_min_m = 1.5e-3;
  g.r_max_m = 4.5e-3;
  g.count = 800;
  g.seed = 11;
  return g;
}

double min_gap(const Discs& d, double factor) {
  double worst = 1e9;
  for (std::size_t a = 0; a < d.x_m.size(); ++a) {
    for (std::size_t b = a + 1; b < d.x_m.size(); ++b) {
      worst = std::min(worst, std::hypot(d.x_m[b] - d.x_m[a], d.y_m[b] - d.y_m[a]) -
                                  factor * (d.radius_m[a] + d.radius_m[b]));
    }
  }
  return worst;
}

}  // namespace

TEST(Generate, NoOverlapInsideBoxRadiiInRange) {
  const Generation g = spec();
  const Discs d = generate_discs(g);
  ASSERT_EQ(d.x_m.size(), 800u);
  EXPECT_GE(min_gap(d, 1.0), 0.0);
  double rmin = 1e9, rmax = 0.0, mean = 0.0;
  for (std::size_t k = 0; k < d.x_m.size(); ++k) {
    const double r = d.radius_m[k];
    rmin = std::min(rmin, r);
    rmax = std::max(rmax, r);
    mean += r / d.x_m.size();
    EXPECT_GE(d.x_m[k] - r, 0.0);
    EXPECT_LE(d.x_m[k] + r, 0.2);
    EXPECT_GE(d.y_m[k] - r, 0.0);
    EXPECT_LE(d.y_m[k] + r, 0.2);
  }
  EXPECT_GE(rmin, 1.5e-3);
  EXPECT_LE(rmax, 4.5e-3);
  EXPECT_NEAR(mean, 3.0e-3, 0.1e-3);  // uniform in [1.5, 4.5] mm (800 draws)
}

TEST(Generate, SameSeedSameDiscsOtherSeedOthers) {
  Generation g = spec();
  const Discs a = generate_discs(g), b = generate_discs(g);
  EXPECT_EQ(a.x_m, b.x_m);
  EXPECT_EQ(a.radius_m, b.radius_m);
  g.seed = 12;
  EXPECT_NE(generate_discs(g).x_m, a.x_m);
}

TEST(Generate, PorosityTarget) {
  Generation g = spec();
  g.count.reset();
  g.porosity = 0.6;
  const Discs d = generate_discs(g);
  // Drawn until the solid fraction reaches 1 - n: within one largest disc of the target.
  const double n = porosity(d.radius_m, g.box);
  EXPECT_LE(n, 0.6);
  EXPECT_GT(n, 0.6 - 3.1416 * 4.5e-3 * 4.5e-3 / 0.04);
}

TEST(Generate, TooDenseFailsWithAClearMessage) {
  Generation g = spec();
  g.count.reset();
  g.porosity = 0.16;  // the paper's porosity: beyond random placement
  g.max_attempts_per_disc = 200;
  try {
    generate_discs(g);
    FAIL() << "generation at porosity 0.16 by random placement should fail";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("expansion"), std::string::npos) << e.what();
  }
}

TEST(Generate, ExpansionMethodReachesThePapersPorosity) {
  Generation g = spec();
  g.count.reset();
  g.porosity = 0.16;
  g.method = GenerationMethod::expansion;
  g.expansion_factor = 0.65;
  const Discs d = generate_discs(g);
  EXPECT_NEAR(porosity(d.radius_m, g.box), 0.16, 0.01);
  EXPECT_GE(min_gap(d, 0.65), 0.0);  // placed without overlap at the reduced radii
  EXPECT_LT(min_gap(d, 1.0), 0.0);   // overlapping once grown
}

// The paper's biaxial specimen (section 2.1): expansion to n = 0.16 in a 0.2 m box of four
// frictionless walls, k = 5e4 kN/m; the large overlaps after growth relax (damped) into an
// isotropic, confined packing.
TEST(Generate, ExpansionSpecimenRelaxesIntoAnIsotropicPacking) {
  Scene s;
  s.material.k_normal_N_per_m = 5.0e7;
  s.material.k_shear_N_per_m = 5.0e7;
  Generation g = spec();
  g.count.reset();
  g.porosity = 0.16;
  g.method = GenerationMethod::expansion;
  g.expansion_factor = 0.65;
  s.particles.generate = g;
  s.walls = demla::test::box_walls(0.2, 0.2, 0.01);
  s.damping = LocalDamping{0.3};
  s.guards.max_overlap_over_diameter = 1.0;  // the grown discs overlap a lot at first
  s.time_step.recompute_every_steps = 200;
  State st = make_state(s);
  StopCondition stop;
  stop.end_step = 60000;
  stop.check_every_steps = 200;
  stop.monitor = MonitorStop{MonitorId::unbalanced_force_ratio, 0, Crossing::falls_below, 1e-2, 1000};
  const RunResult r = run(s, st, stop);
  ASSERT_EQ(r.status, RunStatus::monitor_crossed) << r.message;
  const Monitors m = compute_monitors(s, st);
  EXPECT_NEAR(porosity(st.particles.radius_m, g.box), 0.16, 0.01);
  EXPECT_LT(m.max_overlap_over_diameter, 0.05);
  double lo = 1e300, hi = 0.0;
  for (double sig : m.wall_stress_Pa) {
    lo = std::min(lo, sig);
    hi = std::max(hi, sig);
  }
  EXPECT_GT(lo, 1.0e4);       // confined: the packing pushes on every wall
  EXPECT_LT(hi / lo, 1.25);   // and about isotropically
}
