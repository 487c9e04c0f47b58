// The expansion method (dem/experiments/src/expansion.cpp): the paper's specimen settled with
// bounded overlaps, bit-identical for any thread count, the final equilibrium refused or
// reported as asked, guard trips naming the stages, and the states made from its discs.
#include "demla/experiments/expansion.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "demla/dem/monitors.hpp"
#include "demla/dem/step.hpp"
#include "demla_test/dem_fixtures.hpp"
#include "demla_test/refusal.hpp"

using namespace demla::dem;

// The paper's biaxial specimen (section 2.1: 0.2 m box of four frictionless
// walls, radii uniform in [1.5, 4.5] mm, n = 0.16, placement at 0.7 r, k = 5e4 kN/m) is grown
// in stages with cycles to equilibrium in between, so the run starts from a settled packing:
// porosity within 0.002 of 0.16, max overlap / smaller diameter below 1e-2, and the run goes
// on without a guard stop (the one-jump growth stopped at step 100 on the overlap guard with
// overlaps of 0.56 of the smaller diameter).
namespace {
Scene papers_specimen_scene() {
  Scene s;
  s.name = "paper_specimen";
  s.material.k_normal_N_per_m = 5.0e7;
  s.material.k_shear_N_per_m = 5.0e7;
  Generation g;
  g.box = {0.0, 0.0, 0.2, 0.2};
  g.r_min_m = 1.5e-3;
  g.r_max_m = 4.5e-3;
  g.porosity = 0.16;
  g.seed = 1;
  g.method = GenerationMethod::expansion;
  g.expansion_factor = 0.7;
  s.particles.generate = g;
  s.walls = demla::test::box_walls(0.2, 0.2);
  return s;
}
}  // namespace

TEST(Expansion, PapersSpecimenGeneratesSettledWithBoundedOverlap) {
  const Scene s = papers_specimen_scene();
  Specimen sp = generate_specimen_by_expansion(s);
  const ExpansionReport& rep = sp.report;
  std::printf("paper specimen (0.2 m box, r 1.5-4.5 mm, n 0.16, f 0.7): %u discs, %u stages of x%.4f, %llu steps, "
              "%.2f s; porosity %.5f, unbalanced-force ratio %.2e, max overlap / smaller diameter %.4f, mean wall "
              "stress %.3g Pa; peak max overlap after a growth %.4f\n",
              rep.discs, rep.stages, rep.growth_per_stage, static_cast<unsigned long long>(rep.steps), rep.seconds,
              rep.porosity, rep.unbalanced_force_ratio, rep.max_overlap_over_diameter, rep.mean_wall_stress_Pa,
              rep.max_overlap_after_growth);
  // The report is what the state holds: porosity, overlap, a stage count per stage.
  ASSERT_EQ(rep.stage_steps.size(), rep.stages + 1u);
  EXPECT_EQ(rep.stages, 19u);  // growth <= 2 % per stage from 0.7
  EXPECT_EQ(rep.discs, sp.state.particles.size());
  EXPECT_GT(rep.discs, 1000u);
  EXPECT_EQ(rep.stage_reached.back(), 1u);
  EXPECT_LT(rep.unbalanced_force_ratio, s.particles.generate->expansion_final_ratio);
  EXPECT_NEAR(porosity(sp.state.particles.radius_m, s.particles.generate->box), 0.16, 0.002);
  EXPECT_EQ(rep.porosity, porosity(sp.scene.particles.radius_m, s.particles.generate->box));
  // Bounded overlap throughout: a stage grows the radii by 1.89 %, so a pair touching before
  // it overlaps after it by at most 2 x 0.0189 of the smaller diameter (radius ratio 3), on
  // top of the near-equilibrium overlaps it started from (one jump from 0.7: 0.55).
  EXPECT_LT(rep.max_overlap_after_growth, 0.05);
  // Bounded overlap after the final equilibration: below 2e-2 of the smaller diameter (the
  // overlaps of a packing squeezed past jamming to n = 0.16; seeds 1-4 gave 0.010-0.015).
  const Monitors m0 = compute_monitors(sp.scene, sp.state);
  EXPECT_LT(m0.max_overlap_over_diameter, 2.0e-2);
  EXPECT_DOUBLE_EQ(m0.max_overlap_over_diameter, rep.max_overlap_over_diameter);
  // Confined about isotropically: every wall loaded, the four stresses within 25 %.
  double lo = 1e300, hi = 0.0;
  for (double sig : m0.wall_stress_Pa) {
    lo = std::min(lo, sig);
    hi = std::max(hi, sig);
  }
  EXPECT_GT(lo, 1.0e4);
  EXPECT_LT(hi / lo, 1.25);
  // The scene's own run (make_initial_state does the same expansion) starts from the same
  // discs and goes on without a guard stop; the overlaps stay bounded.
  State st = make_initial_state(s);
  EXPECT_EQ(st.step, 0u);
  EXPECT_EQ(st.particles.x_m, sp.state.particles.x_m);
  EXPECT_EQ(st.particles.radius_m, sp.state.particles.radius_m);
  const RunResult r = run(s, st, after_steps(st, 2000));
  EXPECT_EQ(r.status, RunStatus::reached_end_step) << r.message;
  EXPECT_LT(compute_monitors(s, st).max_overlap_over_diameter, 2.0e-2);
}

// The paper's specimen in a 0.06 m box (about 95 discs): seconds instead of minutes.
namespace {
Scene small_box_specimen_scene() {
  Scene s = papers_specimen_scene();
  s.particles.generate->box = {0.0, 0.0, 0.06, 0.06};
  s.walls = demla::test::box_walls(0.06, 0.06);
  return s;
}
}  // namespace

// The expansion is deterministic and bit-identical for any thread count (a small box).
TEST(Expansion, ExpansionIsBitIdenticalForOneAndTwoThreads) {
  Scene s = small_box_specimen_scene();
  Scene s2 = s;
  s2.threads = 2;
  const Specimen a = generate_specimen_by_expansion(s), b = generate_specimen_by_expansion(s2);
  EXPECT_GT(a.report.discs, 80u);
  EXPECT_EQ(a.report.steps, b.report.steps);
  EXPECT_TRUE(demla::test::bits_equal(a.scene.particles.x_m, b.scene.particles.x_m, "x"));
  EXPECT_TRUE(demla::test::bits_equal(a.scene.particles.y_m, b.scene.particles.y_m, "y"));
  EXPECT_TRUE(demla::test::bits_equal(a.scene.particles.radius_m, b.scene.particles.radius_m, "r"));
}

// A 0.4 m specimen's frictionless packing at n = 0.16 may keep
// rearranging past the final equilibration's budget (seeds 2-4: unbalanced-force ratio
// 0.005-0.12 after 100000-400000 cycles), while the biaxial test's isotropic stage reaches its
// own equilibrium from it. expansion_final_required = false reports the unreached final ratio
// (final_reached(), the ratio) instead of refusing the scene; the default refuses it, naming the
// key. Here an unreachable final ratio on a small box stands for it.
TEST(Expansion, AnUnreachedFinalEquilibriumIsRefusedOrReportedAsAsked) {
  Scene s = small_box_specimen_scene();
  s.particles.generate->expansion_final_ratio = 1e-14;
  s.particles.generate->expansion_max_steps_per_stage = 3000;
  EXPECT_TRUE(demla::test::refused_with([&] { (void)generate_specimen_by_expansion(s); },
                                        {"'particles.generate.expansion_max_steps_per_stage'",
                                         "expansion_final_required = false"}));
  s.particles.generate->expansion_final_required = false;
  const Specimen sp = generate_specimen_by_expansion(s);
  EXPECT_FALSE(sp.report.final_reached());
  EXPECT_EQ(sp.report.stage_reached.back(), 0u);
  EXPECT_EQ(sp.report.stage_steps.back(), 3000u);  // the whole budget was spent
  EXPECT_GT(sp.report.unbalanced_force_ratio, 1e-14);
  // The default run reaches its final ratio and says so; both have the same discs (the
  // porosity is the radii's, not the equilibrium's: on this small box 0.158 for 0.16).
  const Specimen done = generate_specimen_by_expansion(small_box_specimen_scene());
  EXPECT_TRUE(done.report.final_reached());
  EXPECT_EQ(sp.report.discs, done.report.discs);
  EXPECT_EQ(sp.report.porosity, done.report.porosity);
  EXPECT_NEAR(sp.report.porosity, 0.16, 0.003);
}

// A guard trip while growing is refused naming the stages: with the overlap guard at 0.05
// the staged growth passes (previous test: peak 0.037) but one jump from 0.7 (0.55) does not.
TEST(Expansion, ExpansionInOneJumpIsRefusedNamingTheStages) {
  Scene s = papers_specimen_scene();
  s.guards.max_overlap_over_diameter = 0.05;
  s.particles.generate->expansion_stages = 1;
  EXPECT_TRUE(demla::test::refused_with(
      [&] { (void)make_initial_state(s); },
      {"'particles.generate.expansion_stages'", "stage 1 of 1", "max_overlap_over_diameter", "use more stages"}));
}

// make_initial_state is make_state of the expanded discs: the specimen's state to the bit,
// the same report; a scene without the expansion gets make_state's own state.
TEST(Expansion, MakeInitialStateIsMakeStateOfTheExpandedDiscs) {
  const Scene s = small_box_specimen_scene();
  ExpansionReport rep;
  const State st = make_initial_state(s, &rep);
  const Specimen sp = generate_specimen_by_expansion(s);
  EXPECT_TRUE(demla::test::states_bit_identical(st, sp.state));
  EXPECT_EQ(st.step, 0u);
  EXPECT_EQ(rep.steps, sp.report.steps);
  EXPECT_EQ(rep.stage_steps, sp.report.stage_steps);
  EXPECT_EQ(rep.discs, st.particles.size());
  // The discs are the expansion's (id order; the state holds them sorted by cell), taken as
  // they are, and the scene with them as arrays gives the same state.
  const Expansion grown = expand_discs(s);
  const ParticleStore& P = st.particles;
  ASSERT_EQ(grown.discs.x_m.size(), P.size());
  std::vector<double> x(P.size()), y(P.size()), r(P.size());
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    x[P.id[p]] = P.x_m[p];
    y[P.id[p]] = P.y_m[p];
    r[P.id[p]] = P.radius_m[p];
  }
  EXPECT_TRUE(demla::test::bits_equal(grown.discs.x_m, x, "x"));
  EXPECT_TRUE(demla::test::bits_equal(grown.discs.y_m, y, "y"));
  EXPECT_TRUE(demla::test::bits_equal(grown.discs.radius_m, r, "r"));
  EXPECT_TRUE(demla::test::states_bit_identical(make_state(sp.scene), st));
  // Not an expansion: make_state itself.
  Scene placed = s;
  placed.particles.generate->method = GenerationMethod::random_no_overlap;
  placed.particles.generate->porosity = 0.5;
  ExpansionReport none;
  EXPECT_TRUE(demla::test::states_bit_identical(make_initial_state(placed, &none), make_state(placed)));
  EXPECT_EQ(none.steps, 0u);
  EXPECT_FALSE(none.final_reached());
  EXPECT_TRUE(demla::test::refused_with([&] { (void)expand_discs(placed); }, {"'particles.generate.method'"}));
}
