// The stage runner (dem/src/stages.cpp): each action does what it says (against hand-computed
// or analytic values), each stop condition ends the stage where it should, scene_for_stage
// composes the edits in order, and a staged run resumed from a state taken between or inside
// stages equals the uninterrupted run bit for bit.
#include "demla/dem/stages.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <vector>

#include "demla/dem/monitors.hpp"
#include "demla/dem/output.hpp"
#include "demla/dem/protocols.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/dem/step.hpp"
#include "demla_test/dem_fixtures.hpp"
#include "demla_test/scratch.hpp"

using namespace demla::dem;

namespace {

// A loose column of ~150 discs in a box open at the top, under gravity, with bonds available
// (none formed) and damping, to settle.
Scene column_scene() {
  BedSpec b;
  b.tan_phi_mu = 0.5;
  Scene sc = bed_scene(b, 0.05, 0.2);
  Generation g;
  g.box = Box{0.0, 0.0, 0.05, 0.12};
  g.r_min_m = 1.5e-3;
  g.r_max_m = 2.5e-3;
  g.count = 150;
  g.seed = 3;
  sc.particles.generate = g;
  sc.damping = LocalDamping{0.3};
  sc.bonds = Bonds{BondModel::DF, 10.0, false};
  return sc;
}

Stage settle_stage(double ratio, std::uint64_t max_steps) {
  Stage st;
  st.name = "settle";
  st.until.equilibrium = Equilibrium{EquilibriumCriterion::unbalanced_force_ratio, ratio};
  st.until.max_steps = max_steps;
  return st;
}

Stage steps_stage(std::uint64_t n) {
  Stage st;
  st.until.steps = n;
  return st;
}

bool touching(const State& s, std::uint32_t c) {
  const ParticleStore& P = s.particles;
  const std::uint32_t i = s.contacts.i[c], j = s.contacts.j[c];
  return std::hypot(P.x_m[j] - P.x_m[i], P.y_m[j] - P.y_m[i]) < P.radius_m[i] + P.radius_m[j];
}

}  // namespace

// A disc sliding on a (locally flat) kinematic disc of radius 1000 m, rotation locked: with
// friction 0 it keeps its speed; once a stage sets tan_phi_mu = mu it decelerates at mu g.
// (The floor's curvature adds a tangential g x / R, x < 0.03 m: 3e-5 g, below the tolerances.)
TEST(Stages, SetFrictionDeceleratesASlidingDiscAtMuG) {
  const double R = 1000.0, r = 0.01, g = 10.0, k = 1.0e6, mu = 0.4, v0 = 0.5;
  const double m = demla::test::disc_mass(1000.0, r);
  const double delta = m * g / k;  // static overlap: no normal oscillation
  Scene sc = demla::test::discs_scene({0.0, 0.0}, {-R, r - delta}, {R, r}, k);
  sc.particles.fixed = {1, 0};
  sc.particles.vx_m_per_s = {0.0, v0};
  sc.particles.vy_m_per_s = {0.0, 0.0};
  sc.gravity_m_per_s2 = Vec2{0.0, -g};
  sc.stages = {steps_stage(100), steps_stage(500)};
  sc.stages[1].actions.tan_phi_mu = mu;
  State s = make_state(sc);
  std::vector<double> v_end, t_end;
  StageObserver obs;
  obs.on_stage_end = [&](const State& x, const StageResult&) {
    v_end.push_back(x.particles.vx_m_per_s[1]);
    t_end.push_back(x.time_s);
  };
  const auto res = run_stages(sc, s, obs);
  ASSERT_EQ(res.size(), 2u);
  EXPECT_EQ(res[0].status, StageStatus::reached_steps);
  EXPECT_EQ(res[1].status, StageStatus::reached_steps);
  EXPECT_EQ(res[1].end_step - res[1].start_step, 500u);
  EXPECT_NEAR(v_end[0], v0, 1e-6);  // frictionless stage
  const double expected_dv = mu * g * (t_end[1] - t_end[0]);
  ASSERT_LT(expected_dv, v0);  // still sliding at the end
  EXPECT_NEAR(v0 - v_end[1], expected_dv, 2e-3 * expected_dv);
  EXPECT_EQ(scene_for_stage(sc, 1).material.tan_phi_mu, mu);
}

// Equilibrium: the stage stops at the first check with the ratio below the value; the
// result says so and the state indeed has it below. max_steps: a cap that is too short
// ends the staged run cleanly (named reason) and the later stages do not run.
TEST(Stages, EquilibriumStopsBelowTheRatioAndMaxStepsStopsCleanly) {
  Scene sc = column_scene();
  sc.stages = {settle_stage(2e-3, 200000), steps_stage(10)};
  State s = make_state(sc);
  auto res = run_stages(sc, s);
  ASSERT_EQ(res.size(), 2u);
  EXPECT_EQ(res[0].status, StageStatus::equilibrium) << res[0].reason;
  EXPECT_EQ(res[0].end_step % sc.stages[0].until.check_every_steps, 0u);
  EXPECT_GT(res[0].end_step, 1000u);  // it did settle (starts loose)
  // The ratio at the end of stage 0 (stage 1 only took 10 steps: recompute on a rerun).
  State s2 = make_state(sc);
  Scene one = sc;
  one.stages.resize(1);
  auto r1 = run_stages(one, s2);
  ASSERT_EQ(r1.size(), 1u);
  EXPECT_EQ(r1[0].end_step, res[0].end_step);
  EXPECT_LT(compute_monitors(scene_for_stage(one, 0), s2).unbalanced_force_ratio, 2e-3);

  Scene capped = sc;
  capped.stages[0].until.max_steps = 300;
  State s3 = make_state(capped);
  auto rc = run_stages(capped, s3);
  ASSERT_EQ(rc.size(), 1u);  // stage 1 not run
  EXPECT_EQ(rc[0].status, StageStatus::max_steps_reached);
  EXPECT_FALSE(is_trouble(rc[0].run.status));
  EXPECT_EQ(s3.step, 300u);
  EXPECT_NE(rc[0].reason.find("max_steps = 300"), std::string::npos) << rc[0].reason;
}

// The kinetic-to-elastic criterion: stops at the first check where KE / elastic < value.
TEST(Stages, KineticToElasticEquilibriumStopsBelowItsValue) {
  Scene sc = column_scene();
  Stage st;
  st.until.equilibrium = Equilibrium{EquilibriumCriterion::kinetic_to_elastic_energy, 1e-4};
  st.until.max_steps = 200000;
  st.until.check_every_steps = 50;
  sc.stages = {st};
  State s = make_state(sc);
  auto res = run_stages(sc, s);
  ASSERT_EQ(res.size(), 1u);
  EXPECT_EQ(res[0].status, StageStatus::equilibrium) << res[0].reason;
  const Energies e = compute_energies(sc, s);
  const double ratio = (e.kinetic_J + e.rotational_J) / (e.normal_spring_J + e.shear_spring_J + e.wall_spring_J);
  EXPECT_LT(ratio, 1e-4);
  EXPECT_EQ(s.step % 50, 0u);
}

// The kinetic-to-elastic criterion counts the rotational energy: a disc spinning in place on
// a frictionless floor (at its static overlap, so it does not translate) is not at rest, and
// the stage runs to its max_steps; locked, the same disc is at rest at the first check.
TEST(Stages, KineticToElasticEquilibriumCountsTheRotation) {
  const double r = 0.01, k = 1.0e6, g = 9.81;
  const double m = demla::test::disc_mass(1000.0, r);
  Scene sc = demla::test::discs_scene({0.0}, {r - m * g / k}, {r}, k);
  sc.walls = {demla::test::floor_wall()};
  sc.gravity_m_per_s2 = Vec2{0.0, -g};
  sc.free_rotation = true;
  Stage st;
  st.until.equilibrium = Equilibrium{EquilibriumCriterion::kinetic_to_elastic_energy, 1e-3};
  st.until.max_steps = 2000;
  st.until.check_every_steps = 50;
  sc.stages = {st};
  State s = make_state(sc);
  s.particles.omega_rad_per_s[0] = 10.0;
  const auto spinning = run_stages(sc, s);
  ASSERT_EQ(spinning.size(), 1u);
  EXPECT_EQ(spinning[0].status, StageStatus::max_steps_reached) << spinning[0].reason;
  const Energies e = compute_energies(sc, s);
  EXPECT_GT(e.rotational_J, 1e3 * e.kinetic_J);  // it spins, it does not move
  EXPECT_GT(e.rotational_J, 1e-3 * e.wall_spring_J);

  State still = make_state(sc);  // the same disc, not spinning
  const auto at_rest = run_stages(sc, still);
  ASSERT_EQ(at_rest.size(), 1u);
  EXPECT_EQ(at_rest[0].status, StageStatus::equilibrium) << at_rest[0].reason;
  EXPECT_EQ(at_rest[0].end_step, 50u);
}

// A monitor stop counts not_before_step from the stage's start.
TEST(Stages, MonitorStopCountsFromTheStageStart) {
  Scene sc = column_scene();
  Stage st;
  MonitorStop ms;
  ms.monitor = MonitorId::kinetic_energy_J;
  ms.crossing = Crossing::rises_above;
  ms.value = -1.0;  // always true: stops at the first check allowed
  ms.not_before_step = 250;
  st.until.monitor = ms;
  st.until.max_steps = 10000;
  sc.stages = {steps_stage(130), st};
  State s = make_state(sc);
  auto res = run_stages(sc, s);
  ASSERT_EQ(res.size(), 2u);
  EXPECT_EQ(res[1].status, StageStatus::monitor_crossed);
  EXPECT_EQ(res[1].start_step, 130u);
  EXPECT_EQ(res[1].end_step, 400u);  // first multiple of 100 at or after 130 + 250
}

// remove_in_box removes exactly the discs whose centre lies in the box, nothing else.
TEST(Stages, RemoveInBoxRemovesExactlyTheDiscsInTheBox) {
  Scene sc = column_scene();
  sc.stages = {steps_stage(1), steps_stage(1)};
  const Box box{0.0, 0.03, 0.05, 0.05};
  sc.stages[1].actions.remove_in_box = box;
  State s = make_state(sc);
  // The state at the start of stage 1 (before its actions) names the discs to remove.
  std::set<std::uint32_t> expected_gone, all;
  StageObserver obs;
  obs.on_stage_end = [&](const State& x, const StageResult& r) {
    if (r.stage != 0) return;
    for (std::uint32_t p = 0; p < x.particles.size(); ++p) {
      all.insert(x.particles.id[p]);
      const double px = x.particles.x_m[p], py = x.particles.y_m[p];
      if (px >= box.x_min_m && px <= box.x_max_m && py >= box.y_min_m && py <= box.y_max_m) {
        expected_gone.insert(x.particles.id[p]);
      }
    }
  };
  auto res = run_stages(sc, s, obs);
  ASSERT_EQ(res.size(), 2u);
  ASSERT_GT(expected_gone.size(), 10u);
  EXPECT_EQ(res[1].discs_removed, expected_gone.size());
  std::set<std::uint32_t> left(s.particles.id.begin(), s.particles.id.end());
  EXPECT_EQ(left.size() + expected_gone.size(), all.size());
  for (std::uint32_t id : expected_gone) EXPECT_EQ(left.count(id), 0u) << id;
  EXPECT_EQ(s.counters.particles_removed, expected_gone.size());
}

// bond with bond_in_box bonds the touching contacts whose midpoint is in the box and no other;
// then set_c_mu_N_per_m and scale_cohesion (same stage, in that order) give c = 3 * 0.5.
TEST(Stages, BondInBoxOnlyThenSetAndScaleCohesion) {
  Scene sc = column_scene();
  sc.stages = {settle_stage(5e-3, 200000), steps_stage(1)};
  const Box box{0.0, 0.0, 0.025, 0.1};
  StageActions& a = sc.stages[1].actions;
  a.bond = true;
  a.bond_in_box = box;
  a.bond_c_mu_N_per_m = 7.0;
  State s = make_state(sc);
  std::uint32_t touching_in = 0, touching_out = 0;
  StageObserver obs;
  obs.on_stage_start = [&](const State& x, const StageCursor& c, const Stage&) {
    if (c.stage != 1) return;
    // Right after the actions: every intact bond in the box, every touching pair in it bonded.
    const ContactStore& C = x.contacts;
    for (std::uint32_t k = 0; k < C.size(); ++k) {
      const double xm = 0.5 * (x.particles.x_m[C.i[k]] + x.particles.x_m[C.j[k]]);
      const double ym = 0.5 * (x.particles.y_m[C.i[k]] + x.particles.y_m[C.j[k]]);
      const bool in = xm >= box.x_min_m && xm <= box.x_max_m && ym >= box.y_min_m && ym <= box.y_max_m;
      const bool bonded = C.bond[k] == static_cast<std::uint8_t>(BondState::intact);
      if (in && touching(x, k)) {
        ++touching_in;
        EXPECT_TRUE(bonded);
        EXPECT_EQ(C.c_mu_N_per_m[k], 7.0);
      } else {
        if (touching(x, k)) ++touching_out;
        EXPECT_FALSE(bonded);
      }
    }
  };
  auto res = run_stages(sc, s, obs);
  ASSERT_EQ(res.size(), 2u);
  EXPECT_GT(touching_in, 30u);
  EXPECT_GT(touching_out, 30u);
  EXPECT_EQ(res[1].bonds_formed, touching_in);

  // Bond all, set 3, scale 0.5.
  Scene sc2 = column_scene();
  sc2.stages = {settle_stage(5e-3, 200000), steps_stage(1)};
  sc2.stages[1].actions.bond = true;
  sc2.stages[1].actions.set_c_mu_N_per_m = 3.0;
  sc2.stages[1].actions.scale_cohesion = 0.5;
  State s2 = make_state(sc2);
  auto res2 = run_stages(sc2, s2);
  ASSERT_EQ(res2.size(), 2u);
  EXPECT_GT(res2[1].bonds_formed, touching_in);
  std::uint32_t intact = 0;
  for (std::uint32_t k = 0; k < s2.contacts.size(); ++k) {
    if (s2.contacts.bond[k] != static_cast<std::uint8_t>(BondState::intact)) continue;
    ++intact;
    EXPECT_EQ(s2.contacts.c_mu_N_per_m[k], 1.5);
  }
  EXPECT_EQ(intact, res2[1].bonds_formed);  // none broke in one step at rest
}

// scale_radii multiplies every radius (hand-checked on each disc); a wall given a velocity
// moves by v * (time of the stage).
TEST(Stages, ScaleRadiiAndWallVelocity) {
  Scene sc = column_scene();
  sc.stages = {steps_stage(5), steps_stage(200)};
  sc.stages[1].actions.scale_radii = 0.98;
  StageWallAction wa;
  wa.wall = 2;  // the right wall of bed_scene (bottom, left, right)
  wa.motion = WallMotion::velocity;
  wa.velocity_m_per_s = Vec2{0.01, 0.0};
  sc.stages[1].actions.walls = {wa};
  ASSERT_EQ(sc.walls[2].name, "right");
  State s = make_state(sc);
  std::vector<double> r0;
  double x0 = 0.0, t0 = 0.0;
  StageObserver obs;
  obs.on_stage_end = [&](const State& x, const StageResult& r) {
    if (r.stage != 0) return;
    r0 = x.particles.radius_m;
    x0 = x.walls[2].p0_m.x;
    t0 = x.time_s;
  };
  run_stages(sc, s, obs);
  ASSERT_EQ(r0.size(), s.particles.size());
  for (std::size_t p = 0; p < r0.size(); ++p) EXPECT_EQ(s.particles.radius_m[p], r0[p] * 0.98);
  EXPECT_NEAR(s.walls[2].p0_m.x - x0, 0.01 * (s.time_s - t0), 1e-12);
  EXPECT_EQ(s.walls[0].p0_m.x, sc.walls[0].p0_m.x);  // the others stay
}

// scene_for_stage applies the edits of stages 0..k in order, later ones winning.
TEST(Stages, SceneForStageComposesTheEditsInOrder) {
  Scene sc = column_scene();
  sc.stages = {steps_stage(1), steps_stage(1), steps_stage(1)};
  sc.stages[0].actions.tan_phi_mu = 0.3;
  StageWallAction wa;
  wa.wall = 1;
  wa.motion = WallMotion::servo;
  wa.target_stress_Pa = 5.0e4;
  sc.stages[1].actions.walls = {wa};
  sc.stages[2].actions.tan_phi_mu = 0.6;
  EXPECT_EQ(scene_for_stage(sc, 0).material.tan_phi_mu, 0.3);
  EXPECT_EQ(scene_for_stage(sc, 0).walls[1].motion, WallMotion::fixed);
  const Scene s1 = scene_for_stage(sc, 1);
  EXPECT_EQ(s1.material.tan_phi_mu, 0.3);
  EXPECT_EQ(s1.walls[1].motion, WallMotion::servo);
  EXPECT_EQ(s1.walls[1].servo.target_stress_Pa, 5.0e4);
  const Scene s2 = scene_for_stage(sc, 2);
  EXPECT_EQ(s2.material.tan_phi_mu, 0.6);
  EXPECT_EQ(s2.walls[1].motion, WallMotion::servo);
  EXPECT_THROW(scene_for_stage(sc, 3), std::out_of_range);
  validate(sc);
}

// validate() refuses bad stages, naming the field.
TEST(Stages, ValidateRefusesBadStages) {
  auto refused = [](const Scene& sc, const std::string& field) {
    try {
      validate(sc);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what()).find(field) != std::string::npos ? ::testing::AssertionSuccess()
                                                                     : ::testing::AssertionFailure() << e.what();
    }
    return ::testing::AssertionFailure() << "not refused";
  };
  Scene base = column_scene();
  {
    Scene sc = base;
    sc.stages = {Stage{}};
    EXPECT_TRUE(refused(sc, "stages[0].until"));
  }
  {
    Scene sc = base;
    sc.stages = {settle_stage(1e-3, 100)};
    sc.stages[0].until.max_steps.reset();
    EXPECT_TRUE(refused(sc, "stages[0].until.max_steps"));
  }
  {
    Scene sc = base;
    sc.stages = {steps_stage(1)};
    sc.stages[0].actions.tan_phi_mu = -1.0;
    EXPECT_TRUE(refused(sc, "stages[0].tan_phi_mu"));
  }
  {
    Scene sc = base;
    sc.bonds.reset();
    sc.stages = {steps_stage(1)};
    sc.stages[0].actions.bond = true;
    EXPECT_TRUE(refused(sc, "stages[0].bond"));
  }
  {
    Scene sc = base;
    sc.stages = {steps_stage(1)};
    sc.stop.end_step = 10;
    EXPECT_TRUE(refused(sc, "stop"));
  }
  {
    Scene sc = base;
    sc.stages = {steps_stage(1)};
    StageWallAction wa;
    wa.wall = 7;
    sc.stages[0].actions.walls = {wa};
    EXPECT_TRUE(refused(sc, "stages[0].walls"));
  }
}

// Settle to equilibrium, bond all, lower the cohesion, load by a wall: resumed from a state
// taken inside a stage, or between stages, with the cursor of that moment, the run ends bit
// for bit as the uninterrupted one.
TEST(Stages, RestartBetweenOrInsideStagesIsBitIdentical) {
  Scene sc = column_scene();
  sc.stages = {settle_stage(5e-3, 200000), steps_stage(300), steps_stage(400)};
  sc.stages[1].actions.bond = true;
  sc.stages[1].actions.tan_phi_mu = 0.3;
  sc.stages[2].actions.scale_cohesion = 0.1;
  StageWallAction wa;
  wa.wall = 2;
  wa.motion = WallMotion::velocity;
  wa.velocity_m_per_s = Vec2{-0.02, 0.0};
  sc.stages[2].actions.walls = {wa};

  struct Taken {
    State state;
    StageCursor cursor;
  };
  std::vector<Taken> taken;
  StageObserver obs;
  obs.every_steps = 250;
  obs.on_state = [&](const State& x, const StageCursor& c) {
    taken.push_back({x, c});
    return true;
  };
  State full = make_state(sc);
  const auto res = run_stages(sc, full, obs);
  ASSERT_EQ(res.size(), 3u);
  for (const auto& r : res) EXPECT_TRUE(stage_done(r.status)) << r.reason;

  // One state inside stage 1, one inside stage 2, and the state between stages 0 and 1
  // (handed over at the end of stage 0 with the cursor of stage 1, not started).
  std::optional<std::size_t> in1, in2, between;
  for (std::size_t k = 0; k < taken.size(); ++k) {
    const StageCursor& c = taken[k].cursor;
    if (c.stage == 1 && c.started && !in1) in1 = k;
    if (c.stage == 2 && c.started && !in2) in2 = k;
    if (c.stage == 1 && !c.started) between = k;
  }
  ASSERT_TRUE(in1 && in2 && between);
  EXPECT_EQ(taken[*between].state.step, res[0].end_step);
  for (std::size_t k : {*in1, *in2, *between}) {
    State s = taken[k].state;
    const auto rr = run_stages(sc, s, {}, taken[k].cursor);
    ASSERT_FALSE(rr.empty());
    EXPECT_EQ(rr.back().status, res.back().status);
    EXPECT_TRUE(demla::test::states_bit_identical(s, full)) << "resumed from step " << taken[k].state.step;
  }
}

// --- scene files: [[stages]] (dem/io/src/toml_reader.cpp) ----------------------------------

namespace {

const char* kStaged = R"(name = "staged"
[material]
stiffness_kN_per_m = 5.0e4
tan_phi_mu = 0.0
[bonds]
c_mu_N_per_m = 20.0
[particles.generate]
box_m = [0.0, 0.0, 0.1, 0.1]
r_min_mm = 1.5
r_max_mm = 4.5
count = 50
[[walls]]
name = "bottom"
p0_m = [0.0, 0.0]
p1_m = [0.1, 0.0]
[[walls]]
name = "top"
p0_m = [0.1, 0.1]
p1_m = [0.0, 0.1]

[[stages]]
name = "settle"
[stages.until]
equilibrium = "unbalanced_force_ratio"
equilibrium_value = 1e-3
max_steps = 5000
check_every_steps = 50

[[stages]]
name = "bond and load"
tan_phi_mu = 0.5
bond = true
bond_in_box_mm = [0.0, 0.0, 100.0, 50.0]
bond_cohesion_kN = 0.03
scale_cohesion = 0.5
remove_in_box_m = [0.0, 0.09, 0.1, 0.1]
scale_radii = 0.99
[stages.walls.top]
motion = "velocity"
velocity_mm_per_s = [0.0, -10.0]
[stages.until]
time_ms = 20.0
[stages.until.monitor]
monitor = "wall_stress_Pa"
wall = "top"
value = 1e5

[[stages]]
set_cohesion_kN = 0.001
[stages.walls.1]
motion = "servo"
target_stress_kPa = 50.0
[stages.until]
steps = 100
)";

Scene parse(const std::string& text) { return parse_scene(text, "staged.toml"); }

std::string refusal(const std::string& text, std::string* key = nullptr, std::uint32_t* line = nullptr) {
  try {
    (void)parse(text);
  } catch (const SceneFileError& e) {
    if (key) *key = e.key;
    if (line) *line = e.line;
    return e.what();
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return {};
}

std::string with(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

}  // namespace

TEST(StagesToml, ReadsEveryKeyInSIAndRoundTrips) {
  const Scene s = parse(kStaged);
  ASSERT_EQ(s.stages.size(), 3u);
  const Stage& a = s.stages[0];
  EXPECT_EQ(a.name, "settle");
  ASSERT_TRUE(a.until.equilibrium);
  EXPECT_EQ(a.until.equilibrium->criterion, EquilibriumCriterion::unbalanced_force_ratio);
  EXPECT_EQ(a.until.equilibrium->value, 1e-3);
  EXPECT_EQ(a.until.max_steps, 5000u);
  EXPECT_EQ(a.until.check_every_steps, 50u);
  const Stage& b = s.stages[1];
  EXPECT_EQ(b.actions.tan_phi_mu, 0.5);
  EXPECT_TRUE(b.actions.bond);
  ASSERT_TRUE(b.actions.bond_in_box);
  EXPECT_EQ(b.actions.bond_in_box->x_max_m, 0.1);
  EXPECT_EQ(b.actions.bond_in_box->y_max_m, 0.05);
  EXPECT_EQ(b.actions.bond_c_mu_N_per_m, 30.0);
  EXPECT_EQ(b.actions.scale_cohesion, 0.5);
  ASSERT_TRUE(b.actions.remove_in_box);
  EXPECT_EQ(b.actions.remove_in_box->y_min_m, 0.09);
  EXPECT_EQ(b.actions.scale_radii, 0.99);
  ASSERT_EQ(b.actions.walls.size(), 1u);
  EXPECT_EQ(b.actions.walls[0].wall, 1u);
  EXPECT_EQ(b.actions.walls[0].motion, WallMotion::velocity);
  EXPECT_EQ(b.actions.walls[0].velocity_m_per_s.y, -0.01);
  EXPECT_EQ(b.until.time_s, 0.02);
  ASSERT_TRUE(b.until.monitor);
  EXPECT_EQ(b.until.monitor->monitor, MonitorId::wall_stress_Pa);
  EXPECT_EQ(b.until.monitor->wall, 1u);
  EXPECT_EQ(b.until.monitor->value, 1e5);
  const Stage& c = s.stages[2];
  EXPECT_EQ(c.actions.set_c_mu_N_per_m, 1.0);
  ASSERT_EQ(c.actions.walls.size(), 1u);
  EXPECT_EQ(c.actions.walls[0].motion, WallMotion::servo);
  EXPECT_EQ(c.actions.walls[0].target_stress_Pa, 5.0e4);
  EXPECT_EQ(c.until.steps, 100u);

  // Written and read back: the same scene (the text is a fixed point).
  const std::string text = scene_to_toml(s);
  const Scene back = parse(text);
  EXPECT_EQ(scene_to_toml(back), text);
  ASSERT_EQ(back.stages.size(), 3u);
  EXPECT_EQ(back.stages[1].actions.walls[0].velocity_m_per_s.y, -0.01);
  EXPECT_EQ(back.stages[2].actions.walls[0].target_stress_Pa, 5.0e4);
  EXPECT_EQ(back.stages[1].until.monitor->wall, 1u);
  EXPECT_EQ(back.stages[0].until.equilibrium->value, 1e-3);
  // Every stage key is flattened for the run file's /scene attributes.
  bool found = false;
  for (const SceneField& f : flatten_scene(s)) found = found || f.key == "stages[1].walls.top.velocity_m_per_s";
  EXPECT_TRUE(found);
}

TEST(StagesToml, RefusalsNameTheKeyAndLine) {
  std::string key;
  std::uint32_t line = 0;
  // An unknown key lists the allowed ones.
  std::string w = refusal(with(kStaged, "scale_radii = 0.99", "scale_radius = 0.99"), &key);
  EXPECT_EQ(key, "stages[1].scale_radius");
  EXPECT_NE(w.find("scale_radii"), std::string::npos) << w;
  // No until.
  w = refusal(with(kStaged, "[stages.until]\nsteps = 100\n", ""), &key);
  EXPECT_EQ(key, "stages[2].until");
  // A wall that does not exist.
  w = refusal(with(kStaged, "[stages.walls.top]", "[stages.walls.roof]"), &key);
  EXPECT_EQ(key, "stages[1].walls.roof");
  // An equilibrium criterion without its value, an unknown criterion.
  w = refusal(with(kStaged, "equilibrium_value = 1e-3\n", ""), &key);
  EXPECT_EQ(key, "stages[0].until.equilibrium_value");
  w = refusal(with(kStaged, "\"unbalanced_force_ratio\"", "\"calm\""), &key);
  EXPECT_EQ(key, "stages[0].until.equilibrium");
  // Ranges from validate(), with the TOML key and its line.
  w = refusal(with(kStaged, "scale_radii = 0.99", "scale_radii = -0.99"), &key, &line);
  EXPECT_EQ(key, "stages[1].scale_radii");
  EXPECT_EQ(line, 37u);
  w = refusal(with(kStaged, "max_steps = 5000\n", ""), &key);
  EXPECT_EQ(key, "stages[0].until") << w;
  // A wall velocity with a servo motion; a staged scene with a [stop] end.
  w = refusal(with(kStaged, "motion = \"velocity\"", "motion = \"servo\""), &key);
  EXPECT_EQ(key, "stages[1].walls.top.motion");
  w = refusal(std::string(kStaged) + "[stop]\nend_step = 10\n", &key);
  EXPECT_EQ(key, "stop");
}

// The route `demla dem run --restart` takes: a run file with checkpoints and /stages/<k>
// records; a checkpoint inside a stage or at a boundary, loaded and resumed at the cursor the
// records give, ends bit for bit as the uninterrupted run.
TEST(Stages, RestartFromARunFileCheckpointIsBitIdentical) {
  Scene sc = column_scene();
  sc.stages = {settle_stage(5e-3, 200000), steps_stage(300), steps_stage(400)};
  sc.stages[1].actions.bond = true;
  sc.stages[1].actions.tan_phi_mu = 0.3;
  sc.stages[2].actions.scale_cohesion = 0.1;
  sc.output.checkpoint_every_steps = 100;
  const auto path = demla::test::scratch_dir("stages", "restart_file") / "run.h5";
  State full = make_state(sc);
  {
    RunOutput out(path, sc, IfExists::overwrite);
    const Observer w = out.observer();
    StageObserver obs;
    obs.every_steps = w.every_steps;
    obs.on_state = [&](const State& s, const StageCursor&) { return w.on_state(s); };
    obs.on_stage_start = [&](const State&, const StageCursor& c, const Stage& st) {
      out.write_stage(StageRecord{c.stage, st.name, c.start_step, c.start_time_s, std::nullopt, 0.0, "", "", 0, 0});
    };
    obs.on_stage_end = [&](const State& s, const StageResult& r) {
      out.write_stage(StageRecord{r.stage, r.name, r.start_step, r.start_time_s, r.end_step, s.time_s,
                                  to_string(r.status), r.reason, r.discs_removed, r.bonds_formed});
    };
    out.observe(full);
    const auto res = run_stages(sc, full, obs);
    ASSERT_EQ(res.size(), 3u);
    out.finish(full, res.back().run);
  }
  const auto recs = read_stage_records(path);
  ASSERT_EQ(recs.size(), 3u);
  ASSERT_TRUE(recs[0].end_step);
  EXPECT_EQ(recs[0].status, "equilibrium");
  EXPECT_EQ(recs[1].start_step, *recs[0].end_step);
  const std::uint64_t b0 = *recs[0].end_step;
  // Inside stage 0, at the boundary 0 -> 1, inside stage 1, inside stage 2.
  for (std::uint64_t step : {b0 / 200 * 100, b0, b0 + 100, b0 + 300 + 200}) {
    SCOPED_TRACE(step);
    Scene saved;
    State s = load_checkpoint(path, saved, step);
    const StageCursor c = stage_cursor_at(recs, step);
    EXPECT_EQ(c.stage, step < b0 ? 0u : step == b0 ? 1u : step < b0 + 300 ? 1u : 2u);
    EXPECT_EQ(c.started, step != b0);
    run_stages(saved, s, {}, c);
    EXPECT_TRUE(demla::test::states_bit_identical(s, full));
  }
}

// The cursor of a checkpoint from the run file's stage records: a stage stopped by Ctrl-C
// (stopped_by_observer) at step S is resumed inside, not skipped.
TEST(Stages, CursorFromRecordsResumesAnInterruptedStageInside) {
  std::vector<StageRecord> recs(2);
  recs[0] = StageRecord{0, "a", 0, 0.0, 500, 0.5, "equilibrium", "", 0, 0};
  recs[1] = StageRecord{1, "b", 500, 0.5, 800, 0.8, "stopped_by_observer", "", 0, 0};
  EXPECT_FALSE(stage_cursor_at(recs, 0).started);
  EXPECT_EQ(stage_cursor_at(recs, 0).stage, 0u);
  EXPECT_TRUE(stage_cursor_at(recs, 300).started);
  EXPECT_EQ(stage_cursor_at(recs, 500).stage, 1u);  // boundary: before stage 1's actions
  EXPECT_FALSE(stage_cursor_at(recs, 500).started);
  const StageCursor c = stage_cursor_at(recs, 800);  // the Ctrl-C checkpoint
  EXPECT_EQ(c.stage, 1u);
  EXPECT_TRUE(c.started);
  EXPECT_EQ(c.start_step, 500u);
  EXPECT_EQ(c.start_time_s, 0.5);
  recs[1].status = "reached_steps";
  EXPECT_EQ(stage_cursor_at(recs, 800).stage, 2u);
  EXPECT_THROW(stage_cursor_at(recs, 900), std::runtime_error);
}

// A wall switched to servo with a target above its stress: the State's control changes
// (motion, target) and the wall moves towards the discs (inward normal), as the PFC servo
// v = G (sigma - target) says for sigma < target; back to fixed, it stops where it is.
TEST(Stages, WallToServoMovesItTowardsItsTargetThenFixedStopsIt) {
  Scene sc = column_scene();
  sc.stages = {settle_stage(5e-3, 200000), steps_stage(200), steps_stage(50)};
  StageWallAction servo;
  servo.wall = 2;  // right wall, inward normal -x
  servo.motion = WallMotion::servo;
  servo.target_stress_Pa = 2.0e4;
  sc.stages[1].actions.walls = {servo};
  StageWallAction fixed;
  fixed.wall = 2;
  fixed.motion = WallMotion::fixed;
  sc.stages[2].actions.walls = {fixed};
  State s = make_state(sc);
  std::vector<double> x_end, stress_end;
  StageObserver obs;
  obs.on_stage_end = [&](const State& x, const StageResult&) {
    x_end.push_back(x.walls[2].p0_m.x);
    stress_end.push_back(x.walls[2].stress_Pa);
  };
  obs.on_stage_start = [&](const State& x, const StageCursor& c, const Stage&) {
    if (c.stage == 1) {
      EXPECT_EQ(x.walls[2].motion, WallMotion::servo);
      EXPECT_EQ(x.walls[2].target_stress_Pa, 2.0e4);
      EXPECT_LT(x.walls[2].velocity_m_per_s.x, 0.0);  // the servo's first output: inward
    }
    if (c.stage == 2) {
      EXPECT_EQ(x.walls[2].velocity_m_per_s.x, 0.0);
    }
  };
  const auto res = run_stages(sc, s, obs);
  ASSERT_EQ(res.size(), 3u);
  ASSERT_LT(stress_end[0], 2.0e4);             // the settled column presses less than the target
  EXPECT_LT(x_end[1], x_end[0]);               // so the servo pushed the wall in
  EXPECT_GT(stress_end[1], stress_end[0]);     // and the stress rose
  EXPECT_EQ(x_end[2], x_end[1]);               // fixed again: it did not move
  EXPECT_EQ(s.walls[2].motion, WallMotion::fixed);
}

// An equilibrium with a servo stress tolerance holds only when BOTH hold: with a criterion
// value no state misses (1e9), the stage without a tolerance ends at its first check, the one
// with it only once the servo wall is within 2 % of its target.
TEST(Stages, ServoStressToleranceMustHoldWithTheEquilibrium) {
  Scene sc = column_scene();
  sc.stages = {settle_stage(5e-3, 200000), Stage{}};
  StageWallAction servo;
  servo.wall = 2;  // right wall
  servo.motion = WallMotion::servo;
  servo.target_stress_Pa = 2.0e4;
  Stage& st = sc.stages[1];
  st.actions.walls = {servo};
  st.until.equilibrium = Equilibrium{EquilibriumCriterion::unbalanced_force_ratio, 1.0e9, std::nullopt, std::nullopt};
  st.until.check_every_steps = 100;
  st.until.max_steps = 200000;
  Scene without = sc;
  st.until.equilibrium->servo_stress_tolerance_rel = 0.02;
  validate(sc);
  State s0 = make_state(sc);
  const auto r0 = run_stages(without, s0);
  ASSERT_EQ(r0.size(), 2u);
  EXPECT_EQ(r0[1].status, StageStatus::equilibrium);
  EXPECT_EQ(r0[1].end_step, (r0[1].start_step / 100 + 1) * 100);  // the first check
  const double off0 = std::abs(s0.walls[2].stress_Pa - 2.0e4);
  State s = make_state(sc);
  const auto r = run_stages(sc, s);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[1].status, StageStatus::equilibrium) << r[1].reason;
  EXPECT_NE(r[1].reason.find("servo"), std::string::npos) << r[1].reason;
  EXPECT_LE(std::abs(s.walls[2].stress_Pa - 2.0e4), 0.02 * 2.0e4);
  EXPECT_GT(off0, 0.02 * 2.0e4);            // the first check was outside the tolerance
  EXPECT_GT(r[1].end_step, r0[1].end_step);  // so the stage ran on
  EXPECT_EQ(r[1].end_step % 100, 0u);
  // An absolute tolerance alone works the same way (target 0: only |stress| <= tolerance).
  Scene abs_only = sc;
  abs_only.stages[1].until.equilibrium->servo_stress_tolerance_rel.reset();
  abs_only.stages[1].until.equilibrium->servo_stress_tolerance_Pa = 0.02 * 2.0e4;
  State sa = make_state(abs_only);
  const auto ra = run_stages(abs_only, sa);
  EXPECT_EQ(ra[1].end_step, r[1].end_step);
}

// A wall moved at a strain rate of its gap to a parallel wall: v = rate * L0 along its inward
// normal (hand value); a strain stop on ed = e(bottom, top) - e(left, right) ends the stage at
// the first check with ed >= value, ed read here from the wall positions.
TEST(Stages, StrainRateWallAndStrainStopEndAtTheStrain) {
  constexpr double W = 0.1, H = 0.08, rate = 2.0, v_right = 0.05, value = 0.01;
  Scene sc = demla::test::discs_scene({0.05}, {0.04}, {0.01}, 1.0e6);
  sc.walls = demla::test::box_walls(W, H, 0.02);  // bottom, right, top, left
  Stage st;
  StageWallAction top;
  top.wall = 2;
  top.motion = WallMotion::velocity;
  top.strain_rate_per_s = rate;
  top.strain_rate_towards = 0;
  StageWallAction right;
  right.wall = 1;
  right.motion = WallMotion::velocity;
  right.velocity_m_per_s = {v_right, 0.0};
  st.actions.walls = {top, right};
  StrainStop e;
  e.walls = {0, 2};
  e.minus_walls = std::array<std::uint32_t, 2>{3, 1};
  e.value = value;
  st.until.strain = e;
  st.until.check_every_steps = 10;
  st.until.max_steps = 100000;
  sc.stages = {st};
  validate(sc);
  State s = make_state(sc);
  auto ed_of = [&](const State& x) {
    const double h = x.walls[2].p0_m.y - x.walls[0].p0_m.y, w = x.walls[1].p0_m.x - x.walls[3].p0_m.x;
    return (H - h) / H - (W - w) / W;
  };
  std::vector<std::pair<std::uint64_t, double>> seen;
  StageObserver obs;
  obs.every_steps = 10;
  obs.on_stage_start = [&](const State& x, const StageCursor&, const Stage&) {
    EXPECT_EQ(x.walls[2].velocity_m_per_s.y, -rate * H);  // 0.16 m/s down, exactly
    EXPECT_EQ(x.walls[2].velocity_m_per_s.x, 0.0);
    EXPECT_EQ(x.walls[1].velocity_m_per_s.x, v_right);
  };
  obs.on_state = [&](const State& x, const StageCursor&) {
    seen.emplace_back(x.step, ed_of(x));
    return true;
  };
  const auto r = run_stages(sc, s, obs);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].status, StageStatus::monitor_crossed) << r[0].reason;
  EXPECT_NE(r[0].reason.find("strain"), std::string::npos) << r[0].reason;
  ASSERT_GE(seen.size(), 2u);
  EXPECT_EQ(seen.back().first, s.step);
  EXPECT_GE(seen.back().second, value);
  for (std::size_t k = 0; k + 1 < seen.size(); ++k) EXPECT_LT(seen[k].second, value) << seen[k].first;
  // ed = (rate + v_right / W) t from the two walls' motions.
  EXPECT_NEAR(ed_of(s), (rate + v_right / W) * s.time_s, 1e-9);
  EXPECT_GT(s.step, 20u);
  // Resuming inside this stage needs the gaps at its start: refused without them.
  StageCursor inside;
  inside.stage = 0;
  inside.started = true;
  inside.start_step = 0;
  State s2 = make_state(sc);
  EXPECT_THROW(run_stages(sc, s2, {}, inside), std::invalid_argument);
}

namespace {

const char* kStrainStaged = R"(
name = "strain stages"
[material]
stiffness_N_per_m = 1.0e6
[particles]
x_m = [0.05]
y_m = [0.04]
radius_m = [0.01]
[[walls]]
name = "bottom"
p0_m = [-0.02, 0.0]
p1_m = [0.12, 0.0]
[[walls]]
name = "right"
p0_m = [0.1, -0.02]
p1_m = [0.1, 0.1]
[[walls]]
name = "top"
p0_m = [0.12, 0.08]
p1_m = [-0.02, 0.08]
[[walls]]
p0_m = [0.0, 0.1]
p1_m = [0.0, -0.02]

[[stages]]
name = "isotropic"
[stages.walls.top]
motion = "servo"
target_stress_kPa = 10.0
[stages.until]
equilibrium = "unbalanced_force_ratio"
equilibrium_value = 1e-3
servo_stress_tolerance_rel = 0.005
servo_stress_tolerance_kPa = 0.1
max_steps = 1000

[[stages]]
name = "loading"
[stages.walls.top]
motion = "velocity"
strain_rate_per_s = 0.5
strain_rate_towards = "bottom"
[stages.until]
max_steps = 1000
[stages.until.strain]
walls = ["bottom", "top"]
minus_walls = ["3", "right"]
value = 0.1
)";

}  // namespace

TEST(StagesToml, ServoToleranceStrainRateAndStrainStopReadAndRoundTrip) {
  const Scene s = parse(kStrainStaged);
  ASSERT_EQ(s.stages.size(), 2u);
  const Equilibrium& eq = *s.stages[0].until.equilibrium;
  EXPECT_EQ(eq.servo_stress_tolerance_rel, 0.005);
  EXPECT_EQ(eq.servo_stress_tolerance_Pa, 100.0);
  const StageWallAction& top = s.stages[1].actions.walls.at(0);
  EXPECT_EQ(top.wall, 2u);
  EXPECT_EQ(top.strain_rate_per_s, 0.5);
  EXPECT_EQ(top.strain_rate_towards, 0u);
  ASSERT_TRUE(s.stages[1].until.strain);
  const StrainStop& e = *s.stages[1].until.strain;
  EXPECT_EQ(e.walls[0], 0u);
  EXPECT_EQ(e.walls[1], 2u);
  ASSERT_TRUE(e.minus_walls);
  EXPECT_EQ((*e.minus_walls)[0], 3u);  // the unnamed wall by its index
  EXPECT_EQ((*e.minus_walls)[1], 1u);
  EXPECT_EQ(e.crossing, Crossing::rises_above);
  EXPECT_EQ(e.value, 0.1);
  const std::string text = scene_to_toml(s);
  const Scene back = parse(text);
  EXPECT_EQ(scene_to_toml(back), text);
  EXPECT_EQ(back.stages[1].until.strain->minus_walls->at(0), 3u);
  EXPECT_EQ(back.stages[1].actions.walls[0].strain_rate_towards, 0u);
  EXPECT_EQ(back.stages[0].until.equilibrium->servo_stress_tolerance_Pa, 100.0);
}

TEST(StagesToml, ServoToleranceStrainRateAndStrainRefusalsNameTheKey) {
  std::string key;
  // A tolerance without an equilibrium.
  std::string w = refusal(with(kStrainStaged, "equilibrium = \"unbalanced_force_ratio\"\nequilibrium_value = 1e-3\n", ""),
                          &key);
  EXPECT_EQ(key, "stages[0].until.equilibrium") << w;
  // A negative tolerance (validate, mapped to the TOML key).
  w = refusal(with(kStrainStaged, "servo_stress_tolerance_rel = 0.005", "servo_stress_tolerance_rel = -0.005"), &key);
  EXPECT_EQ(key, "stages[0].until.servo_stress_tolerance_rel") << w;
  // A strain rate without its wall, towards a wall that is not parallel, with a velocity.
  w = refusal(with(kStrainStaged, "strain_rate_towards = \"bottom\"\n", ""), &key);
  EXPECT_EQ(key, "stages[1].walls.top.strain_rate_towards") << w;
  w = refusal(with(kStrainStaged, "strain_rate_towards = \"bottom\"", "strain_rate_towards = \"right\""), &key);
  EXPECT_EQ(key, "stages[1].walls.top.strain_rate_towards") << w;
  w = refusal(with(kStrainStaged, "strain_rate_per_s = 0.5", "strain_rate_per_s = 0.5\nvelocity_m_per_s = [0.0, -1.0]"),
              &key);
  EXPECT_EQ(key, "stages[1].walls.top.strain_rate_per_s") << w;
  // Strain walls: not parallel, unknown, one wall, no value.
  w = refusal(with(kStrainStaged, "walls = [\"bottom\", \"top\"]", "walls = [\"bottom\", \"right\"]"), &key);
  EXPECT_EQ(key, "stages[1].until.strain.walls") << w;
  w = refusal(with(kStrainStaged, "walls = [\"bottom\", \"top\"]", "walls = [\"bottom\", \"roof\"]"), &key);
  EXPECT_EQ(key, "stages[1].until.strain.walls") << w;
  EXPECT_NE(w.find("roof"), std::string::npos) << w;
  w = refusal(with(kStrainStaged, "walls = [\"bottom\", \"top\"]", "walls = [\"bottom\"]"), &key);
  EXPECT_EQ(key, "stages[1].until.strain.walls") << w;
  w = refusal(with(kStrainStaged, "value = 0.1\n", ""), &key);
  EXPECT_EQ(key, "stages[1].until.strain.value") << w;
  // A strain stop caps by max_steps like a monitor.
  w = refusal(with(kStrainStaged, "max_steps = 1000\n[stages.until.strain]", "[stages.until.strain]"), &key);
  EXPECT_EQ(key, "stages[1].until") << w;
}

// Resumed inside a strain stage from a state and the cursor the observer handed over (which
// carries the gaps at the stage's start), the run ends bit for bit as the uninterrupted one.
TEST(Stages, RestartInsideAStrainStageWithTheObserversCursorIsBitIdentical) {
  Scene sc = demla::test::discs_scene({0.03, 0.07}, {0.04, 0.04}, {0.012, 0.012}, 1.0e6);
  sc.walls = demla::test::box_walls(0.1, 0.08, 0.02);
  sc.particles.vx_m_per_s = {0.5, -0.3};  // the discs collide with each other and the walls
  sc.particles.vy_m_per_s = {0.2, -0.4};
  Stage st;
  StageWallAction top;
  top.wall = 2;
  top.motion = WallMotion::velocity;
  top.strain_rate_per_s = 5.0;
  top.strain_rate_towards = 0;
  st.actions.walls = {top};
  StrainStop e;
  e.walls = {0, 2};
  e.value = 0.5;
  st.until.strain = e;
  st.until.check_every_steps = 10;
  st.until.max_steps = 1000000;
  sc.stages = {steps_stage(50), st};
  State full = make_state(sc);
  std::optional<State> mid;
  StageCursor mid_cursor;
  StageObserver obs;
  obs.every_steps = 100;
  obs.on_state = [&](const State& x, const StageCursor& c) {
    if (!mid && c.stage == 1 && c.started && x.step >= 400) {
      mid = x;
      mid_cursor = c;
    }
    return true;
  };
  const auto r = run_stages(sc, full, obs);
  ASSERT_EQ(r.size(), 2u);
  ASSERT_EQ(r[1].status, StageStatus::monitor_crossed) << r[1].reason;
  ASSERT_TRUE(mid);
  ASSERT_GT(full.step, mid->step);
  EXPECT_TRUE(std::isfinite(mid_cursor.strain_gap0_m[0]));
  State resumed = *mid;
  const auto rr = run_stages(sc, resumed, {}, mid_cursor);
  ASSERT_EQ(rr.size(), 1u);
  EXPECT_EQ(rr[0].status, StageStatus::monitor_crossed);
  EXPECT_EQ(resumed.step, full.step);
  EXPECT_EQ(resumed.walls[2].p0_m.y, full.walls[2].p0_m.y);
  for (std::uint32_t p = 0; p < full.particles.size(); ++p) {
    EXPECT_EQ(resumed.particles.x_m[p], full.particles.x_m[p]);
    EXPECT_EQ(resumed.particles.y_m[p], full.particles.y_m[p]);
  }
}

// Gravity and damping as stage edits (scene_for_stage): a free disc at rest stays at rest
// without gravity; a stage switching gravity on makes it fall at g; one adding local damping
// alpha at (1 - alpha) g (PFC damping of the weight: F = -m g + alpha m g while it falls);
// one switching both off ([0, 0] and 0) leaves its velocity constant. Read from TOML too.
TEST(Stages, GravityAndDampingSwitchedByStages) {
  const double g = 9.0, alpha = 0.25;
  Scene sc = demla::test::discs_scene({0.0}, {0.0}, {0.01}, 1.0e6);
  sc.stages = {steps_stage(50), steps_stage(200), steps_stage(200), steps_stage(100)};
  sc.stages[1].actions.gravity_m_per_s2 = Vec2{0.0, -g};
  sc.stages[2].actions.damping_alpha = alpha;
  sc.stages[3].actions.gravity_m_per_s2 = Vec2{0.0, 0.0};
  sc.stages[3].actions.damping_alpha = 0.0;
  State s = make_state(sc);
  std::vector<double> v_end, t_end;
  StageObserver obs;
  obs.on_stage_end = [&](const State& x, const StageResult&) {
    v_end.push_back(x.particles.vy_m_per_s[0]);
    t_end.push_back(x.time_s);
  };
  ASSERT_EQ(run_stages(sc, s, obs).size(), 4u);
  EXPECT_EQ(v_end[0], 0.0);
  EXPECT_NEAR(v_end[1], -g * (t_end[1] - t_end[0]), 1e-12);
  EXPECT_NEAR(v_end[2] - v_end[1], -(1.0 - alpha) * g * (t_end[2] - t_end[1]), 1e-12);
  EXPECT_EQ(v_end[3], v_end[2]);
  EXPECT_FALSE(scene_for_stage(sc, 0).gravity_m_per_s2);
  EXPECT_TRUE(scene_for_stage(sc, 2).damping);
  EXPECT_FALSE(scene_for_stage(sc, 3).gravity_m_per_s2);
  EXPECT_FALSE(scene_for_stage(sc, 3).damping);

  // The TOML keys, their round trip and a refusal.
  const std::string text = scene_to_toml(sc);
  EXPECT_NE(text.find("gravity_m_per_s2 = [0.0, -9.0]"), std::string::npos) << text;
  EXPECT_NE(text.find("damping_alpha = 0.25"), std::string::npos) << text;
  const Scene back = parse_scene(text, "g.toml");
  EXPECT_EQ(scene_to_toml(back), text);
  EXPECT_EQ(back.stages[1].actions.gravity_m_per_s2->y, -g);
  Scene bad = sc;
  bad.stages[2].actions.damping_alpha = 1.0;
  EXPECT_THROW(validate(bad), std::invalid_argument);
}
