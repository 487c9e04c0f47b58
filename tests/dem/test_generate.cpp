// Disc generation (dem/src/generate.cpp): no overlap, inside the box, radii in range,
// counts and porosity, determinism, clear failure when too dense, placement at the
// expansion's reduced radii, the initial-disc checks and make_state's discs.
#include "demla/dem/generate.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <stdexcept>
#include <string>

#include "demla/dem/monitors.hpp"
#include "demla/dem/step.hpp"
#include "demla_test/dem_fixtures.hpp"
#include "demla_test/refusal.hpp"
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
  const Discs d = place_discs(g);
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
  const Discs a = place_discs(g), b = place_discs(g);
  EXPECT_EQ(a.x_m, b.x_m);
  EXPECT_EQ(a.radius_m, b.radius_m);
  g.seed = 12;
  EXPECT_NE(place_discs(g).x_m, a.x_m);
}

TEST(Generate, PorosityTarget) {
  Generation g = spec();
  g.count.reset();
  g.porosity = 0.6;
  const Discs d = place_discs(g);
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
    place_discs(g);
    FAIL() << "generation at porosity 0.16 by random placement should fail";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'particles.generate.porosity'"), std::string::npos) << m;
    EXPECT_NE(m.find("method = \"expansion\""), std::string::npos) << m;
  }
}

TEST(Generate, ExpansionPlacesAtTheReducedRadii) {
  Generation g = spec();
  g.count.reset();
  g.porosity = 0.16;
  g.method = GenerationMethod::expansion;
  g.expansion_factor = 0.65;
  const Discs d = place_discs(g);
  std::vector<double> grown = d.radius_m;
  for (double& r : grown) r /= 0.65;
  EXPECT_NEAR(porosity(grown, g.box), 0.16, 0.01);
  EXPECT_GE(min_gap(d, 1.0), 0.0);  // placed without overlap at the reduced radii
  for (double r : d.radius_m) {
    EXPECT_GE(r, 0.65 * 1.5e-3 * (1 - 1e-12));
    EXPECT_LE(r, 0.65 * 4.5e-3 * (1 + 1e-12));
  }
}

// The placement failure of the expansion names expansion_factor and does not suggest the
// method in use.
TEST(Generate, ExpansionPlacementFailureNamesTheFactor) {
  Generation g = spec();
  g.count.reset();
  g.porosity = 0.16;
  g.method = GenerationMethod::expansion;
  g.expansion_factor = 0.97;
  g.max_attempts_per_disc = 100;
  try {
    (void)place_discs(g);
    FAIL() << "placement at 0.97 r to n = 0.16 should fail";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'particles.generate.expansion_factor'"), std::string::npos) << m;
    EXPECT_NE(m.find("lower particles.generate.expansion_factor"), std::string::npos) << m;
    EXPECT_EQ(m.find("use method"), std::string::npos) << m;
  }
}

// The initial-disc checks through make_state (the library path): generated discs are checked too.
TEST(Generate, MakeStateRefusesDiscsARunCannotStartFrom) {
  // Given discs: one centred behind the floor (it would be thrown back at ~77 m/s).
  Scene s = demla::test::discs_scene({0.0, 0.1}, {-0.001, 0.05}, {0.005, 0.005});
  s.walls = {demla::test::floor_wall()};
  try {
    (void)make_state(s);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("disc 0 at (0, -0.001) m is centred behind wall 0 ('floor')"), std::string::npos)
        << e.what();
  }
  // Generated discs in a box that reaches below the floor: some lie behind it.
  Scene g = demla::test::discs_scene({}, {}, {});
  g.walls = {demla::test::floor_wall()};
  Generation gen = spec();
  gen.box = {-0.1, -0.05, 0.1, 0.15};
  gen.count = 100;
  g.particles.generate = gen;
  try {
    (void)make_state(g);
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'particles.generate'"), std::string::npos) << m;
    EXPECT_NE(m.find("centred behind wall 0 ('floor')"), std::string::npos) << m;
    EXPECT_NE(m.find("more"), std::string::npos) << m;  // about a quarter of 100: listed and counted
  }
  // Far-flung discs do not slow the pair check (sorted cells, not a bounding-box grid).
  std::vector<double> x, y, r;
  demla::test::square_lattice(100, 100, 1e-3, 0.0, x, y, r);
  x.push_back(300.0);
  y.push_back(300.0);
  r.push_back(1e-3);
  Scene far = demla::test::discs_scene(x, y, r);
  EXPECT_NO_THROW(check_initial_discs(far, x, y, r, "particles"));
}

// make_state never steps: a scene asking for the expansion (which grows the discs by running
// the engine) is refused, naming the method and where the expansion lives; it does not run.
TEST(Generate, MakeStateRefusesTheExpansionMethod) {
  Scene s = demla::test::discs_scene({}, {}, {});
  Generation g = spec();
  g.count.reset();
  g.porosity = 0.16;
  g.method = GenerationMethod::expansion;
  s.particles.generate = g;
  s.walls = demla::test::box_walls(0.2, 0.2);
  EXPECT_TRUE(demla::test::refused_with([&] { (void)make_state(s); }, {"'particles.generate.method'", "make_initial_state"}));
}

// make_state(scene, discs) starts from the discs it is given: the same state, to the bit, as
// the scene with those discs as arrays, and the scene's per-disc arrays must fit them.
TEST(Generate, MakeStateTakesTheDiscsItIsGiven) {
  Scene gen = demla::test::discs_scene({}, {}, {});
  gen.walls = demla::test::box_walls(0.2, 0.2);
  Generation g = spec();
  g.count = 300;
  gen.particles.generate = g;
  gen.bonds = Bonds{BondModel::DF, 5.0, true};
  const Discs d = place_discs(g);
  Scene given = gen;
  given.particles = ParticleInit{};
  given.particles.x_m = d.x_m;
  given.particles.y_m = d.y_m;
  given.particles.radius_m = d.radius_m;
  const State a = make_state(gen, d), b = make_state(given), c = make_state(gen);
  EXPECT_TRUE(demla::test::states_bit_identical(a, b));
  EXPECT_TRUE(demla::test::states_bit_identical(a, c));  // the scene's own placement: the same discs
  EXPECT_EQ(a.step, 0u);
  // Given velocities must give one per disc.
  given.particles.vx_m_per_s.assign(d.x_m.size(), 0.0);
  Discs fewer = d;
  for (auto* v : {&fewer.x_m, &fewer.y_m, &fewer.radius_m}) v->pop_back();
  EXPECT_TRUE(demla::test::refused_with([&] { (void)make_state(given, fewer); },
                                        {"'particles.vx_m_per_s': length 300 must be 0 or 299"}));
  // Discs with arrays of different lengths, or a radius that is not > 0, are refused.
  Discs ragged = d;
  ragged.y_m.pop_back();
  EXPECT_TRUE(demla::test::refused_with([&] { (void)make_state(gen, ragged); }, {"same length", "(300, 299, 300)"}));
  Discs flat = d;
  flat.radius_m[7] = 0.0;
  EXPECT_TRUE(demla::test::refused_with([&] { (void)make_state(gen, flat); }, {"disc 7", "radius > 0"}));
}
