// validate(Scene): every bad value is refused with a message naming the field and the range.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "demla/dem/scene.hpp"
#include "demla_test/dem_fixtures.hpp"
#include "demla_test/refusal.hpp"

using namespace demla::dem;

namespace {

Scene good_scene() { return demla::test::discs_scene({0.0, 0.01}, {0.0, 0.0}, {0.005, 0.005}); }

// validate() throws std::invalid_argument whose message contains every fragment.
::testing::AssertionResult refused(const Scene& s, std::initializer_list<const char*> fragments) {
  return demla::test::refused_with([&] { validate(s); }, fragments);
}

}  // namespace

TEST(Scene, DefaultsWithDiscsAreValid) { EXPECT_NO_THROW(validate(good_scene())); }

TEST(Scene, MaterialRanges) {
  Scene s = good_scene();
  s.material.k_normal_N_per_m = 0.0;
  EXPECT_TRUE(refused(s, {"material.k_normal_N_per_m", "> 0"}));
  s = good_scene();
  s.material.k_shear_N_per_m = -1.0;
  EXPECT_TRUE(refused(s, {"material.k_shear_N_per_m"}));
  s = good_scene();
  s.material.density_kg_per_m3 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(refused(s, {"material.density_kg_per_m3"}));
  s = good_scene();
  s.material.tan_phi_mu = -0.1;
  EXPECT_TRUE(refused(s, {"material.tan_phi_mu", ">= 0"}));
}

TEST(Scene, ParticleArrays) {
  Scene s = good_scene();
  s.particles.radius_m[1] = -0.001;
  EXPECT_TRUE(refused(s, {"particles.radius_m[1]", "> 0"}));
  s = good_scene();
  s.particles.y_m.pop_back();
  EXPECT_TRUE(refused(s, {"particles", "same length"}));
  s = good_scene();
  s.particles.vx_m_per_s = {1.0};
  EXPECT_TRUE(refused(s, {"particles.vx_m_per_s"}));
  s = good_scene();
  s.particles.x_m.clear();
  s.particles.y_m.clear();
  s.particles.radius_m.clear();
  EXPECT_TRUE(refused(s, {"particles", "no discs"}));
}

TEST(Scene, GenerationSpec) {
  Scene s = good_scene();
  Generation g;
  g.box = {0.0, 0.0, 1.0, 1.0};
  g.r_min_m = 0.02;
  g.r_max_m = 0.01;  // ratio below 1
  g.count = 10;
  s.particles.generate = g;
  EXPECT_TRUE(refused(s, {"particles", "not both"}));
  s.particles.x_m.clear();
  s.particles.y_m.clear();
  s.particles.radius_m.clear();
  EXPECT_TRUE(refused(s, {"particles.generate.r_max_m", "radius ratio"}));
  s.particles.generate->r_max_m = 0.03;
  s.particles.generate->porosity = 0.2;
  EXPECT_TRUE(refused(s, {"particles.generate", "exactly one of count and porosity"}));
  s.particles.generate->count.reset();
  s.particles.generate->porosity = 1.5;
  EXPECT_TRUE(refused(s, {"particles.generate.porosity", "(0, 1)"}));
  s.particles.generate->porosity = 0.3;
  EXPECT_NO_THROW(validate(s));
  // The expansion packs discs to their jamming density (porosity about 0.15-0.17 for these
  // radii) and below it only by overlapping them: a porosity under 0.12 is refused, by
  // porosity or by count (it was accepted and the packing burst its walls).
  Scene dense = s;
  dense.particles.generate->method = GenerationMethod::expansion;
  dense.particles.generate->porosity = 0.05;
  EXPECT_TRUE(refused(dense, {"particles.generate.porosity", "[0.12, 1)", "overlap"}));
  dense.particles.generate->porosity = 0.16;
  EXPECT_NO_THROW(validate(dense));
  dense.particles.generate->porosity.reset();
  dense.particles.generate->count = 460;  // solid fraction 0.915 of the 1 m box at r 0.02-0.03 m
  EXPECT_TRUE(refused(dense, {"particles.generate.count", "porosity", "[0.12, 1)"}));
  dense.particles.generate->count = 350;  // 0.70
  EXPECT_NO_THROW(validate(dense));
  // The expansion's stages and criteria: each out of range is refused naming its key and range.
  Scene e = s;
  e.particles.generate->expansion_stages = 10001;
  EXPECT_TRUE(refused(e, {"particles.generate.expansion_stages", "[0, 10000]"}));
  e = s;
  e.particles.generate->expansion_stage_ratio = 0.0;
  EXPECT_TRUE(refused(e, {"particles.generate.expansion_stage_ratio", "(0, 1)"}));
  e = s;
  e.particles.generate->expansion_final_ratio = 1.0;
  EXPECT_TRUE(refused(e, {"particles.generate.expansion_final_ratio", "(0, 1)"}));
  e = s;
  e.particles.generate->expansion_damping = 1.0;
  EXPECT_TRUE(refused(e, {"particles.generate.expansion_damping", "[0, 1)"}));
  e = s;
  e.particles.generate->expansion_max_steps_per_stage = 0;
  EXPECT_TRUE(refused(e, {"particles.generate.expansion_max_steps_per_stage", ">= 1"}));
  // A huge count is refused with the memory it would need (was a bare std::bad_alloc).
  e = s;
  e.particles.generate->porosity.reset();
  e.particles.generate->count = std::size_t{2000000000};
  EXPECT_TRUE(refused(e, {"particles.generate.count", "would need about 1200 GB", "600 bytes per disc"}));
}

TEST(Scene, WallsZeroLengthAndOverlapping) {
  Scene s = good_scene();
  Wall w = demla::test::floor_wall();
  w.p1_m = w.p0_m;
  s.walls = {w};
  EXPECT_TRUE(refused(s, {"walls[0] ('floor').p1_m", "zero length"}));
  // Two collinear walls sharing a stretch.
  Wall a = demla::test::floor_wall(1.0);
  Wall b = demla::test::floor_wall(0.5);
  b.name = "floor2";
  s.walls = {a, b};
  EXPECT_TRUE(refused(s, {"walls[1] ('floor2')", "overlaps walls[0]"}));
  // Walls meeting at a corner are fine.
  s.walls = demla::test::box_walls(1.0, 1.0, 0.1);
  EXPECT_NO_THROW(validate(s));
  s.walls[2].motion = WallMotion::servo;
  s.walls[2].servo.gain_alpha = 1.5;
  EXPECT_TRUE(refused(s, {"walls[2] ('top').servo.gain_alpha", "(0, 1]"}));
}

TEST(Scene, ComponentsAndControls) {
  Scene s = good_scene();
  s.damping = LocalDamping{1.0};
  EXPECT_TRUE(refused(s, {"damping.alpha", "[0, 1)"}));
  s = good_scene();
  s.bonds = Bonds{BondModel::DF, -1.0, false};
  EXPECT_TRUE(refused(s, {"bonds.c_mu_N_per_m"}));
  s = good_scene();
  s.time_step.safety = 1.0;
  EXPECT_TRUE(refused(s, {"time_step.safety", "(0, 1)"}));
  s = good_scene();
  s.time_step.dt_s = 0.0;
  EXPECT_TRUE(refused(s, {"time_step.dt_s"}));
  s = good_scene();
  s.threads = 0;
  EXPECT_TRUE(refused(s, {"threads", "[1, 1024]"}));
  s = good_scene();
  s.output.snapshot_fields = {"x_m", "pressure"};
  EXPECT_TRUE(refused(s, {"output.snapshot_fields[1]", "unknown field 'pressure'", "allowed: x_m"}));
  s = good_scene();
  s.stop.monitor = MonitorStop{MonitorId::wall_stress_Pa, 3, Crossing::rises_above, 1.0, 0};
  EXPECT_TRUE(refused(s, {"stop.monitor.wall", "number of walls 0"}));
  s = good_scene();
  s.guards.max_overlap_over_diameter = 0.0;
  EXPECT_TRUE(refused(s, {"guards.max_overlap_over_diameter"}));
  s = good_scene();
  s.neighbour.skin_m = -1.0;
  EXPECT_TRUE(refused(s, {"neighbour.skin_m"}));
}

TEST(Scene, TensileStrength) {
  EXPECT_DOUBLE_EQ(tensile_strength_N(100.0, 0.2), 500.0);
  EXPECT_TRUE(std::isinf(tensile_strength_N(100.0, 0.0)));
}
