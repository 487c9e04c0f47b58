// Tests of the biaxial test's read-outs and loading phases (dem/experiments/src/biaxial.cpp): the
// read-outs against hand-computed values on a few discs pressed into four walls, the inertial
// number and the peak logic on a synthetic series, the servo holding p after isotropic
// compression, and the shape of a short biaxial test on a small specimen.
#include "demla/experiments/biaxial.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "demla/dem/monitors.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/dem/step.hpp"
#include "demla_test/dem_fixtures.hpp"

using namespace demla::dem;

namespace {

// Four discs of radius 1 cm, one pressed into each wall of a 0.1 x 0.08 m box by a known
// overlap, none touching another: each wall's force is k * overlap, its stress that force over
// the opposite walls' distance (W for bottom/top, H for left/right).
constexpr double kW = 0.1, kH = 0.08, kR = 0.01, kK = 1.0e6;
constexpr double kDb = 5.0e-4, kDt = 2.0e-4, kDl = 3.0e-4, kDr = 4.0e-4;  // overlaps, m

Scene hand_box(Vec2 v_top, Vec2 v_right) {
  Scene s = demla::test::discs_scene({0.05, 0.05, kR - kDl, kW - kR + kDr}, {kR - kDb, kH - kR + kDt, 0.04, 0.04},
                                     {kR, kR, kR, kR}, kK);
  s.walls = demla::test::box_walls(kW, kH, 0.02);  // bottom, right, top, left
  for (Wall& w : s.walls) w.loaded_length = LoadedLength::opposite_walls;
  s.walls[2].motion = WallMotion::velocity;
  s.walls[2].velocity_m_per_s = v_top;
  s.walls[1].motion = WallMotion::velocity;
  s.walls[1].velocity_m_per_s = v_right;
  return s;
}

}  // namespace

TEST(Biaxial, FindsTheFourWallsByName) {
  Scene s = hand_box({}, {});
  std::swap(s.walls[0], s.walls[3]);  // left first, bottom last
  const BiaxialWalls bw = find_biaxial_walls(s);
  EXPECT_EQ(bw.left, 0u);
  EXPECT_EQ(bw.bottom, 3u);
  EXPECT_EQ(bw.right, 1u);
  EXPECT_EQ(bw.top, 2u);
  s.walls[1].name = "east";
  EXPECT_THROW(find_biaxial_walls(s), std::invalid_argument);
}

TEST(Biaxial, ReadoutsMatchHandComputedValues) {
  const Vec2 v_top{0.0, -1.0e-3}, v_right{5.0e-4, 0.0};
  const Scene s = hand_box(v_top, v_right);
  const State st = make_state(s);
  // A reference box other than the current one, so that every strain is non-zero.
  BiaxialReference ref;
  ref.height_m = 0.082;
  ref.width_m = 0.098;
  ref.confining_pressure_Pa = 4000.0;
  ref.mean_diameter_m = 2.0 * kR;
  const BiaxialReadout r = measure(s, st, ref);

  // Stresses by hand: k delta / (loaded length).
  const double sb = kK * kDb / kW, st_ = kK * kDt / kW, sl = kK * kDl / kH, sr = kK * kDr / kH;
  EXPECT_DOUBLE_EQ(sb, 5000.0);
  const double tol = 1e-9 * sb;
  EXPECT_NEAR(r.sigma_bottom_Pa, sb, tol);
  EXPECT_NEAR(r.sigma_top_Pa, st_, tol);
  EXPECT_NEAR(r.sigma_left_Pa, sl, tol);
  EXPECT_NEAR(r.sigma_right_Pa, sr, tol);
  const double sy = 0.5 * (5000.0 + 2000.0), sx = 0.5 * (3750.0 + 5000.0);
  EXPECT_NEAR(r.sy_Pa, sy, tol);
  EXPECT_NEAR(r.sx_Pa, sx, tol);
  EXPECT_NEAR(r.s_Pa, 0.5 * (sy + sx), tol);   // 3937.5
  EXPECT_NEAR(r.t_Pa, 0.5 * (sy - sx), tol);   // -437.5
  EXPECT_NEAR(r.sy_difference_rel, 3000.0 / 3500.0, 1e-9);
  EXPECT_NEAR(r.sx_difference_rel, 1250.0 / 4375.0, 1e-9);

  // Engineering strains against the reference box, compressive positive.
  EXPECT_NEAR(r.height_m, kH, 1e-15);
  EXPECT_NEAR(r.width_m, kW, 1e-15);
  const double ey = (0.082 - 0.08) / 0.082, ex = (0.098 - 0.1) / 0.098;
  EXPECT_NEAR(r.ey, ey, 1e-12);
  EXPECT_NEAR(r.ex, ex, 1e-12);
  EXPECT_NEAR(r.ev, ey + ex, 1e-12);
  EXPECT_NEAR(r.ed, ey - ex, 1e-12);

  // Rates from the wall velocities: the top moving down shortens H (ey grows), the right
  // moving out widens W (ex falls); I = ed_rate d sqrt(rho / p) = ... * 0.02 * sqrt(1000 / 4000).
  const double ed_rate = 1.0e-3 / 0.082 + 5.0e-4 / 0.098;
  EXPECT_NEAR(r.ed_rate_per_s, ed_rate, 1e-12);
  EXPECT_NEAR(r.inertial_number, ed_rate * 0.02 * 0.5, 1e-14);

  // Each disc feels only its wall's force: mean |resultant| / mean |contact force| = 1.
  EXPECT_NEAR(r.unbalanced_force_ratio, 1.0, 1e-12);
  EXPECT_NEAR(r.max_overlap_over_diameter, kDb / (2.0 * kR), 1e-12);
  EXPECT_EQ(r.bonds_intact + r.bonds_broken_tension + r.bonds_broken_shear, 0u);
  EXPECT_EQ(r.contacts_active, 0u);  // disc-disc contacts: none touch

  // The reference of this state: its own box, the number-mean diameter.
  const BiaxialReference own = make_biaxial_reference(s, st, 4000.0);
  EXPECT_NEAR(own.height_m, kH, 1e-15);
  EXPECT_NEAR(own.width_m, kW, 1e-15);
  EXPECT_NEAR(own.mean_diameter_m, 2.0 * kR, 1e-15);
  const BiaxialReadout r0 = measure(s, st, own);
  EXPECT_EQ(r0.ex, 0.0);
  EXPECT_EQ(r0.ey, 0.0);
}

// The inertial number of the quasi-static check (ed rate between records), the peak of t and
// its flags, on a synthetic series.
TEST(Biaxial, SeriesPeakFlagsAndInertialNumberByHand) {
  BiaxialSpec spec;
  BiaxialReference ref;
  ref.confining_pressure_Pa = 1.0e5;
  ref.mean_diameter_m = 6.0e-3;
  const double rho = 2650.0;
  BiaxialResult res;
  // ed grows by 1e-3 every 1e-3 s (rate 1 /s); t rises, peaks at record 3, drops by 20 %.
  const double t_Pa[6] = {0.0, 1.0e4, 1.8e4, 2.0e4, 1.7e4, 1.6e4};
  for (int k = 0; k < 6; ++k) {
    BiaxialReadout r;
    r.time_s = 1.0e-3 * k;
    r.ed = 1.0e-3 * k;
    r.t_Pa = t_Pa[k];
    r.s_Pa = 1.0e5 + t_Pa[k];
    res.series.push_back(r);
  }
  evaluate_biaxial_series(res, ref, spec, rho);
  EXPECT_EQ(res.peak_index, 3u);
  EXPECT_FALSE(res.peak_at_end);
  EXPECT_NEAR(res.drop_after_peak_rel, 0.2, 1e-12);
  EXPECT_NEAR(res.phi_deg, std::asin(2.0e4 / 1.2e5) * 180.0 / std::numbers::pi, 1e-12);
  // I = 1 /s * 6 mm * sqrt(2650 / 1e5) = 9.767e-4: below the 1e-3 limit.
  const double I = 1.0 * 6.0e-3 * std::sqrt(rho / 1.0e5);
  EXPECT_NEAR(res.quasi_static.max_inertial_number, I, 1e-12 * I);
  EXPECT_TRUE(res.quasi_static.inertial_ok);
  // Twice the rate: 1.95e-3, flagged.
  for (auto& r : res.series) r.ed *= 2.0;
  evaluate_biaxial_series(res, ref, spec, rho);
  EXPECT_NEAR(res.quasi_static.max_inertial_number, 2.0 * I, 1e-12 * I);
  EXPECT_FALSE(res.quasi_static.inertial_ok);
  EXPECT_FALSE(res.quasi_static.ok());
  EXPECT_NE(res.quasi_static.summary.find("NOT quasi-static"), std::string::npos);
  // Still rising at the last record: the t at ed_max, flagged as no clear peak.
  res.series.back().t_Pa = 2.5e4;
  evaluate_biaxial_series(res, ref, spec, rho);
  EXPECT_EQ(res.peak_index, 5u);
  EXPECT_TRUE(res.peak_at_end);
  EXPECT_EQ(res.drop_after_peak_rel, 0.0);
}

namespace {

// A small specimen of the paper's material: a 0.06 m box (about 90 discs) or 0.1 m (about 280).
BiaxialSpec small_spec(double side_m) {
  BiaxialSpec spec;
  spec.box_side_m = side_m;
  spec.confining_pressure_Pa = 1.0e5;
  return spec;
}

}  // namespace

// Isotropic compression ends with both servo walls at p; held on, the servo keeps the stress
// on each loaded face (the walls' normal force over the opposite walls' distance) within 1 %
// of p, and the fixed walls opposite agree with it within 2 % (at an unbalanced-force ratio
// below 1e-3 the walls' force difference, bounded by the sum of the discs' resultants, is at
// most n 1e-3 mean contact force: about 1 % of a wall's force here).
TEST(Biaxial, ServoHoldsConfiningPressureOnTheLoadedFace) {
  const BiaxialSpec spec = small_spec(0.06);
  Specimen sp = build_biaxial_specimen(spec);
  ASSERT_GT(sp.state.particles.size(), 60u);
  const double p = spec.confining_pressure_Pa;
  const IsotropicResult iso = compress_isotropically(sp.scene, sp.state, spec);
  ASSERT_TRUE(iso.reached) << iso.message;
  std::printf("isotropic compression of %u discs to %.0f Pa: %llu steps, sigma top %.2f right %.2f bottom %.2f left "
              "%.2f Pa, unbalanced-force ratio %.2e\n",
              sp.state.particles.size(), p, static_cast<unsigned long long>(iso.steps), iso.final.sigma_top_Pa,
              iso.final.sigma_right_Pa, iso.final.sigma_bottom_Pa, iso.final.sigma_left_Pa,
              iso.final.unbalanced_force_ratio);
  EXPECT_NEAR(iso.final.sigma_top_Pa, p, spec.iso_stress_tolerance_rel * p);
  EXPECT_NEAR(iso.final.sigma_right_Pa, p, spec.iso_stress_tolerance_rel * p);
  EXPECT_LT(iso.final.unbalanced_force_ratio, spec.iso_unbalanced_ratio);
  // The stress is over the loaded face: the walls' read-out equals force / width (height).
  const BiaxialWalls bw = find_biaxial_walls(sp.scene);
  EXPECT_NEAR(sp.state.walls[bw.top].stress_Pa * iso.reference.width_m, sp.state.walls[bw.top].normal_force_N,
              1e-9 * sp.state.walls[bw.top].normal_force_N);
  EXPECT_NEAR(sp.state.walls[bw.right].stress_Pa * iso.reference.height_m, sp.state.walls[bw.right].normal_force_N,
              1e-9 * sp.state.walls[bw.right].normal_force_N);
  // Held for 20 000 more steps, checked every 100.
  double worst_servo = 0.0, worst_fixed = 0.0;
  Observer obs;
  obs.every_steps = 100;
  obs.on_state = [&](const State& st) {
    const BiaxialReadout r = measure(sp.scene, st, iso.reference);
    worst_servo = std::max({worst_servo, std::abs(r.sigma_top_Pa - p) / p, std::abs(r.sigma_right_Pa - p) / p});
    worst_fixed = std::max({worst_fixed, std::abs(r.sigma_bottom_Pa - p) / p, std::abs(r.sigma_left_Pa - p) / p});
    return true;
  };
  const RunResult rr = run(sp.scene, sp.state, after_steps(sp.state, 20000), obs);
  ASSERT_EQ(rr.status, RunStatus::reached_end_step) << rr.message;
  std::printf("held 20000 steps: servo walls within %.2e of p, fixed walls within %.2e\n", worst_servo, worst_fixed);
  EXPECT_LT(worst_servo, 0.01);
  EXPECT_LT(worst_fixed, 0.02);
}

// A short biaxial test on about 280 discs. Its shape: t starts from ~0 (the isotropic state,
// within the servo tolerance), rises, and peaks; the right wall keeps sx near p; friction
// raises the strength. Printed: the peak phi of frictionless discs (the literature reports
// ~10 deg for frictionless 2D assemblies, the paper's intercept is 11.2 deg) and with
// tan phi_mu = 0.2 (the paper's law gives 1.90 x 11.3 + 11.2 = 32.7 deg).
TEST(Biaxial, ShortBiaxialTestRisesToAPeak) {
  BiaxialSpec spec = small_spec(0.1);
  spec.axial_strain_rate_per_s = 0.3;
  spec.ed_max = 0.06;
  spec.record_every_steps = 1000;
  Specimen sp = build_biaxial_specimen(spec);
  const IsotropicResult iso = compress_isotropically(sp.scene, sp.state, spec);
  ASSERT_TRUE(iso.reached) << iso.message;
  double phi_deg[2] = {0.0, 0.0};
  const double tan_phi_mu[2] = {0.0, 0.2};
  for (int c = 0; c < 2; ++c) {
    Scene sc = sp.scene;
    State st = sp.state;
    spec.tan_phi_mu = tan_phi_mu[c];
    const BiaxialResult r = load_biaxially(sc, st, iso.reference, spec);
    ASSERT_TRUE(r.reached_ed_max) << r.message;
    EXPECT_EQ(sc.material.tan_phi_mu, tan_phi_mu[c]);
    std::printf("tan phi_mu %.2f, %u discs, p %.0f kPa, axial rate %.2f /s: %llu steps, %.2f s; peak t %.2f kPa at ed "
                "%.4f, s %.2f kPa, phi %.2f deg%s, drop after peak %.3f\n  %s\n",
                tan_phi_mu[c], st.particles.size(), spec.confining_pressure_Pa / 1e3, spec.axial_strain_rate_per_s,
                static_cast<unsigned long long>(r.steps), r.seconds, r.peak.t_Pa / 1e3, r.peak.ed, r.peak.s_Pa / 1e3,
                r.phi_deg, r.peak_at_end ? " (no clear peak: t at ed_max)" : "", r.drop_after_peak_rel,
                r.quasi_static.summary.c_str());
    const double p = spec.confining_pressure_Pa;
    ASSERT_GT(r.series.size(), 10u);
    EXPECT_EQ(r.series.front().ed, 0.0);
    EXPECT_LT(std::abs(r.series.front().t_Pa), 0.01 * p);  // from the isotropic state
    EXPECT_GE(r.series.back().ed, spec.ed_max);
    EXPECT_GT(r.peak.t_Pa, 0.05 * p);                        // it rose
    EXPECT_GT(r.peak.ed, 0.0);
    EXPECT_GT(r.phi_deg, 0.0);
    EXPECT_LT(r.phi_deg, 90.0);
    phi_deg[c] = r.phi_deg;
    // The dense frictional specimen peaks before ed_max and softens after (the frictionless
    // one, rearranging in bursts, may still be at its maximum at ed_max: flagged, not failed).
    if (tan_phi_mu[c] > 0.0) {
      EXPECT_FALSE(r.peak_at_end);
      EXPECT_GT(r.drop_after_peak_rel, 0.0);
      EXPECT_TRUE(r.quasi_static.unbalanced_ok) << r.quasi_static.summary;
      EXPECT_TRUE(r.quasi_static.walls_ok) << r.quasi_static.summary;
    }
  }
  EXPECT_GT(phi_deg[1], phi_deg[0]);  // friction raises the strength
}

// Bonded loading (DF): the contacts touching at the start of the loading are bonded, and at
// every record intact + broken = bonded (DF breaks in tension only, no new bonds form).
TEST(Biaxial, BondedLoadingCountsItsBonds) {
  BiaxialSpec spec = small_spec(0.06);
  spec.tan_phi_mu = 0.2;
  spec.bonds = Bonds{BondModel::DF, 100.0, false};  // t_mu = 500 N/m: some break
  spec.axial_strain_rate_per_s = 0.5;
  spec.ed_max = 0.04;
  spec.record_every_steps = 500;
  Specimen sp = build_biaxial_specimen(spec);
  const IsotropicResult iso = compress_isotropically(sp.scene, sp.state, spec);
  ASSERT_TRUE(iso.reached) << iso.message;
  const std::uint32_t touching = compute_monitors(sp.scene, sp.state).contacts_active;
  const BiaxialResult r = load_biaxially(sp.scene, sp.state, iso.reference, spec);
  ASSERT_TRUE(r.reached_ed_max) << r.message;
  ASSERT_TRUE(sp.scene.bonds.has_value());
  EXPECT_EQ(sp.scene.bonds->model, BondModel::DF);
  EXPECT_EQ(r.bonds_formed, touching);
  EXPECT_GT(r.bonds_formed, 100u);
  EXPECT_EQ(r.series.front().bonds_intact, r.bonds_formed);
  for (const BiaxialReadout& q : r.series) {
    EXPECT_EQ(q.bonds_intact + q.bonds_broken_tension + q.bonds_broken_shear, r.bonds_formed);
    EXPECT_EQ(q.bonds_broken_shear, 0u);
  }
  EXPECT_GT(r.series.back().bonds_broken_tension, 0u);  // the identity is not trivially 0 + 0
  std::printf("DF c_mu 100 N/m, tan phi_mu 0.2, %u discs: %u bonds, %llu broken in tension by ed %.3f; peak t %.1f kPa "
              "at ed %.4f (s %.1f kPa)\n",
              sp.state.particles.size(), r.bonds_formed,
              static_cast<unsigned long long>(r.series.back().bonds_broken_tension), r.series.back().ed,
              r.peak.t_Pa / 1e3, r.peak.ed, r.peak.s_Pa / 1e3);
}

// ---- The test as a staged scene -------------------------------------------------------------

namespace {

// The command's small case (tests/compare/test_cmd_biaxial.cpp): about 90 discs, ed to 0.01.
BiaxialSpec staged_small_spec() {
  BiaxialSpec spec = small_spec(0.06);
  spec.tan_phi_mu = 0.5;
  spec.axial_strain_rate_per_s = 0.5;
  spec.ed_max = 0.01;
  return spec;
}

void expect_same_test(const BiaxialTest& a, const BiaxialTest& b) {
  EXPECT_EQ(a.generation.discs, b.generation.discs);
  EXPECT_EQ(a.generation.steps, b.generation.steps);
  EXPECT_EQ(a.isotropic.reached, b.isotropic.reached);
  EXPECT_EQ(a.isotropic.steps, b.isotropic.steps);
  EXPECT_EQ(a.isotropic.reference.height_m, b.isotropic.reference.height_m);
  EXPECT_EQ(a.isotropic.reference.width_m, b.isotropic.reference.width_m);
  EXPECT_EQ(a.loading.reached_ed_max, b.loading.reached_ed_max);
  EXPECT_EQ(a.loading.steps, b.loading.steps);
  EXPECT_EQ(a.loading.bonds_formed, b.loading.bonds_formed);
  ASSERT_EQ(a.loading.series.size(), b.loading.series.size());
  for (std::size_t k = 0; k < a.loading.series.size(); ++k) {
    EXPECT_EQ(a.loading.series[k].step, b.loading.series[k].step) << k;
    EXPECT_EQ(a.loading.series[k].t_Pa, b.loading.series[k].t_Pa) << k;
    EXPECT_EQ(a.loading.series[k].ed, b.loading.series[k].ed) << k;
  }
  EXPECT_EQ(a.loading.peak.t_Pa, b.loading.peak.t_Pa);  // bit for bit
  EXPECT_EQ(a.loading.peak.s_Pa, b.loading.peak.s_Pa);
  EXPECT_EQ(a.loading.phi_deg, b.loading.phi_deg);
  EXPECT_EQ(a.loading.quasi_static.max_inertial_number, b.loading.quasi_static.max_inertial_number);
}

}  // namespace

// The staged path (biaxial_scene + run_stages) reproduces the C++ phases (compress_isotropically,
// load_biaxially) bit for bit: the same steps, records and peak, unbonded and bonded (FF).
TEST(BiaxialScene, StagedPathReproducesTheCppPhasesBitForBit) {
  for (int bonded = 0; bonded < 2; ++bonded) {
    BiaxialSpec spec = staged_small_spec();
    if (bonded) spec.bonds = Bonds{BondModel::FF, 20.0, false};
    const BiaxialTest phases = run_biaxial_phases(spec);
    const BiaxialTest staged = run_biaxial_scene(biaxial_scene(spec), spec);
    ASSERT_TRUE(phases.loading.reached_ed_max) << phases.loading.message;
    ASSERT_TRUE(staged.loading.reached_ed_max) << staged.loading.message;
    ASSERT_EQ(staged.stages.size(), 2u);
    EXPECT_EQ(staged.loading_stage, 1u);
    if (bonded) {
      EXPECT_GT(staged.loading.bonds_formed, 50u);
    }
    std::printf("%s: peak t %.17g Pa (phases) %.17g Pa (staged), %zu records\n", bonded ? "FF c_mu 20" : "unbonded",
                phases.loading.peak.t_Pa, staged.loading.peak.t_Pa, staged.loading.series.size());
    expect_same_test(phases, staged);
  }
}

// The preset written to TOML and read back is the same scene (text fixed point), and runs to
// the same result bit for bit; the spec read off the scene is the spec.
TEST(BiaxialScene, PresetSceneRoundTripsThroughTomlAndGivesTheSameRun) {
  BiaxialSpec spec = staged_small_spec();
  spec.bonds = Bonds{BondModel::DF, 30.0, false};
  spec.k_N_per_m = 4.0e7;
  spec.damping_alpha = 0.07;
  const Scene sc = biaxial_scene(spec);
  const std::string text = scene_to_toml(sc);
  const Scene back = parse_scene(text, "biaxial.toml");
  EXPECT_EQ(scene_to_toml(back), text);
  const BiaxialSpec read = biaxial_spec_of_scene(back);
  EXPECT_EQ(read.box_side_m, spec.box_side_m);
  EXPECT_EQ(read.r_min_m, spec.r_min_m);
  EXPECT_EQ(read.r_max_m, spec.r_max_m);
  EXPECT_EQ(read.seed, spec.seed);
  EXPECT_EQ(read.k_N_per_m, spec.k_N_per_m);
  EXPECT_EQ(read.damping_alpha, spec.damping_alpha);
  EXPECT_EQ(read.tan_phi_mu, spec.tan_phi_mu);
  ASSERT_TRUE(read.bonds);
  EXPECT_EQ(read.bonds->model, BondModel::DF);
  EXPECT_EQ(read.bonds->c_mu_N_per_m, 30.0);
  EXPECT_EQ(read.confining_pressure_Pa, spec.confining_pressure_Pa);
  EXPECT_EQ(read.axial_strain_rate_per_s, spec.axial_strain_rate_per_s);
  EXPECT_EQ(read.ed_max, spec.ed_max);
  EXPECT_EQ(read.record_every_steps, spec.record_every_steps);
  EXPECT_EQ(read.iso_stress_tolerance_rel, spec.iso_stress_tolerance_rel);
  EXPECT_EQ(read.iso_unbalanced_ratio, spec.iso_unbalanced_ratio);
  const BiaxialTest a = run_biaxial_scene(sc, spec);
  const BiaxialTest b = run_biaxial_scene(back, spec);
  ASSERT_TRUE(a.loading.reached_ed_max) << a.loading.message;
  expect_same_test(a, b);
}

// data/scenes/biaxial.toml is the preset of `demla biaxial` with its default options (the
// paper's specimen, p = 100 kPa, the command's rate 0.1 /s, unbonded, tan phi_mu 0).
TEST(BiaxialScene, DataSceneIsTheCommandsDefaultPreset) {
  BiaxialSpec spec;
  spec.axial_strain_rate_per_s = 0.1;  // the command's default (cmd_biaxial.cpp)
  const Scene file = load_scene(DEMLA_SOURCE_DIR "/data/scenes/biaxial.toml");
  Scene preset = biaxial_scene(spec);
  preset.name = file.name;
  EXPECT_EQ(scene_to_toml(file), scene_to_toml(preset));
  EXPECT_EQ(biaxial_loading_stage(file), 1u);
}

// The loading stage: the one named "loading", else the last.
TEST(BiaxialScene, LoadingStageIsNamedLoadingOrTheLast) {
  Scene sc = biaxial_scene(staged_small_spec());
  EXPECT_EQ(biaxial_loading_stage(sc), 1u);
  sc.stages[1].name = "shear";
  EXPECT_EQ(biaxial_loading_stage(sc), 1u);
  sc.stages[0].name = "loading";
  EXPECT_EQ(biaxial_loading_stage(sc), 0u);
  sc.stages.clear();
  EXPECT_THROW(biaxial_loading_stage(sc), std::invalid_argument);
}

// The expansion's cycle budget grows with the specimen's width in diameters: the paper's 0.2 m
// keeps the generation default 50000, a smaller one too, 0.4 m (four times the discs) doubles
// it, 0.4 m with doubled radii is back at 50000. (A 0.4 m specimen's final equilibration
// needed more than 50000 cycles: `demla biaxial --side-m 0.4` was refused.)
TEST(BiaxialScene, ExpansionBudgetScalesWithTheSpecimen) {
  auto budget = [](double side, double r_min, double r_max) {
    BiaxialSpec spec;
    spec.box_side_m = side;
    spec.r_min_m = r_min;
    spec.r_max_m = r_max;
    return biaxial_specimen_scene(spec).particles.generate->expansion_max_steps_per_stage;
  };
  EXPECT_EQ(budget(0.2, 1.5e-3, 4.5e-3), 50000u);
  EXPECT_EQ(budget(0.06, 1.5e-3, 4.5e-3), 50000u);
  EXPECT_EQ(budget(0.4, 1.5e-3, 4.5e-3), 100000u);
  EXPECT_EQ(budget(0.8, 1.5e-3, 4.5e-3), 200000u);
  EXPECT_EQ(budget(0.4, 3.0e-3, 9.0e-3), 50000u);
  BiaxialSpec fixed;
  fixed.box_side_m = 0.4;
  fixed.expansion_max_steps_per_stage = 1234;
  EXPECT_EQ(biaxial_scene(fixed).particles.generate->expansion_max_steps_per_stage, 1234u);
}

// The isotropic stage's cycle budget grows as sqrt(k / 5e4 kN/m): the time step is
// sqrt(m / k), so a stiffer contact needs that many more cycles for the same settling time.
// (At k = 5e6 kN/m and p = 100-300 kPa, tan 0.04, the fixed 400000 cycles ended the stage at an
// unbalanced-force ratio of 0.0016 against 0.001: `demla calibrate --study friction-stiffness`
// failed two tests.) At most k the paper's 5e4 keeps 400000; an explicit budget is kept.
TEST(BiaxialScene, IsotropicBudgetScalesWithTheTimeStep) {
  auto budget = [](double k_kN_per_m) {
    BiaxialSpec spec;
    spec.k_N_per_m = k_kN_per_m * 1e3;
    const Scene sc = biaxial_scene(spec);
    return *sc.stages.at(biaxial_loading_stage(sc) - 1).until.max_steps;
  };
  EXPECT_EQ(budget(5e4), 400000u);
  EXPECT_EQ(budget(5e3), 400000u);
  EXPECT_EQ(budget(5e6), 4000000u);
  EXPECT_EQ(budget(5e5), 1264912u);  // ceil(400000 sqrt(10))
  BiaxialSpec fixed;
  fixed.k_N_per_m = 5e9;
  fixed.iso_max_steps = 1234;
  const Scene sc = biaxial_scene(fixed);
  EXPECT_EQ(*sc.stages.at(biaxial_loading_stage(sc) - 1).until.max_steps, 1234u);
}

// A scene of its own discs (no generation) and a top wall at a plain velocity: the read-out
// takes the discs as they are (porosity in the walls' box) and the axial rate from the
// velocity over the loading stage's reference height.
TEST(BiaxialScene, GivenDiscsAndAPlainVelocityAreReadOut) {
  const BiaxialSpec spec = staged_small_spec();
  const Specimen sp = build_biaxial_specimen(spec);  // the discs, as arrays
  Scene sc = biaxial_scene(spec);
  sc.particles = sp.scene.particles;
  for (StageWallAction& a : sc.stages[1].actions.walls) {
    if (a.wall != find_biaxial_walls(sc).top) continue;
    a.strain_rate_per_s.reset();
    a.velocity_m_per_s = {0.0, -0.03};
  }
  validate(sc);
  const BiaxialTest t = run_biaxial_scene(sc, spec);
  ASSERT_TRUE(t.loading.reached_ed_max) << t.loading.message;
  EXPECT_EQ(t.generation.discs, sp.state.particles.size());
  EXPECT_EQ(t.generation.steps, 0u);
  EXPECT_NEAR(t.generation.porosity, porosity(sp.scene.particles.radius_m, Box{0.0, 0.0, 0.06, 0.06}), 1e-15);
  EXPECT_NEAR(t.spec.axial_strain_rate_per_s, 0.03 / t.isotropic.reference.height_m, 1e-9);
  EXPECT_EQ(t.spec.ed_max, spec.ed_max);
  EXPECT_GE(t.loading.series.back().ed, spec.ed_max);
}

// check_biaxial_scene takes the preset's scene and the shipped biaxial scene, and refuses a
// scene without the box's walls or without stages saying which.
TEST(BiaxialScene, CheckTakesABiaxialSceneAndSaysWhatAnotherLacks) {
  EXPECT_NO_THROW(check_biaxial_scene(biaxial_scene(staged_small_spec())));
  EXPECT_NO_THROW(check_biaxial_scene(load_scene(DEMLA_SOURCE_DIR "/data/scenes/biaxial.toml")));
  try {
    check_biaxial_scene(load_scene(DEMLA_SOURCE_DIR "/data/scenes/settling_bed.toml"));
    ADD_FAILURE() << "no refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("a biaxial box needs a wall named"), std::string::npos) << e.what();
  }
  Scene no_stages = biaxial_scene(staged_small_spec());
  no_stages.stages.clear();
  EXPECT_THROW(check_biaxial_scene(no_stages), std::invalid_argument);
}

// A test is incomplete when its isotropic compression found no equilibrium or its loading
// stopped before ed_max (trouble, or its cap); a failed quasi-static check is not incomplete.
TEST(BiaxialScene, IncompleteTestsSayWhichPhaseStopped) {
  BiaxialTest t;
  t.isotropic.reached = true;
  t.loading.status = RunStatus::reached_end_step;
  t.loading.reached_ed_max = true;
  EXPECT_EQ(biaxial_test_failure(t), "");
  t.isotropic.reached = false;
  t.isotropic.message = "step cap 1000 reached";
  EXPECT_EQ(biaxial_test_failure(t), "isotropic compression did not reach equilibrium: step cap 1000 reached");
  t.isotropic.reached = true;
  t.loading.reached_ed_max = false;
  EXPECT_EQ(biaxial_test_failure(t), "biaxial loading stopped before ed_max: reached_end_step");
  t.loading.status = RunStatus::overlap_limit;
  t.loading.reached_ed_max = true;  // trouble, whatever the strain
  t.loading.message = "overlap 0.6 of a diameter";
  EXPECT_EQ(biaxial_test_failure(t), "biaxial loading stopped before ed_max: overlap_limit (overlap 0.6 of a diameter)");
}
