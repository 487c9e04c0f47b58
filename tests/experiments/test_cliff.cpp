// The cliff of figure 20 (dem/experiments/src/cliff.cpp) on the small scene (data/scenes/
// cliff-uniform-small.toml, lambda = 400, about 1 900 discs): the scene against hand-computed
// values, and the preparation's outcomes against what it must reach: the target porosity,
// geostatic stress gamma z, a cohesive cliff that stands undamped, a cohesionless one that
// collapses to a slope near phi. The preparation runs once (about 15 s) for all tests.
#include "demla/experiments/cliff.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <optional>

#include "demla/dem/monitors.hpp"
#include "demla/dem/protocols.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/dem/stages.hpp"
#include "demla/dem/step.hpp"
#include "demla_test/dem_fixtures.hpp"
#include "demla_test/scratch.hpp"

using namespace demla::dem;

namespace {

const std::filesystem::path kSmall = std::filesystem::path(DEMLA_SOURCE_DIR) / "data/scenes/cliff-uniform-small.toml";

// The small cliff with the paper's laws (whatever calibration file the repository holds).
CliffSpec small_spec() {
  CliffSpec s = load_cliff_spec(kSmall);
  s.calibration = calibration::paper_calibration();
  s.calibration_source = "paper";
  return s;
}

struct Prepared {
  CliffSpec spec;
  Scene scene;
  std::optional<State> expanded, settled;
  State final;
  std::vector<StageResult> results;
};

// The preparation of the small cliff, run once; the states after "expanded" and "gravity" kept.
const Prepared& prepared() {
  static const Prepared p = [] {
    Prepared q;
    q.spec = small_spec();
    q.scene = cliff_scene(q.spec);
    State s = make_state(q.scene);
    StageObserver obs;
    obs.on_stage_end = [&](const State& x, const StageResult& r) {
      if (r.name == "expanded") q.expanded = x;
      if (r.name == "gravity") q.settled = x;
    };
    q.results = run_stages(q.scene, s, obs);
    q.final = std::move(s);
    return q;
  }();
  return p;
}

}  // namespace

// The scene against figure 20 and the hand-computed micro parameters (paper's laws: phi_mu =
// (34 - 11.2) / 1.9 deg, c_cont = lambda c tan^0.6 / 775 with c = 0.137659 x 20 kN/m^3 x 40 m).
TEST(Cliff, SceneIsFigure20WithTheCalibratedMicroParameters) {
  const CliffSpec spec = small_spec();
  EXPECT_EQ(spec.lambda, 400.0);
  EXPECT_EQ(spec.height_m, 40.0);
  const CliffDerived d = derive(spec);
  const double H = 40.0;
  EXPECT_DOUBLE_EQ(d.density_kg_per_m3, 20.0e3 / (9.81 * 0.84));
  const double tan_mu = std::tan((34.0 - 11.2) / 1.90 * std::numbers::pi / 180.0);
  EXPECT_NEAR(d.tan_phi_mu, tan_mu, 1e-12);
  EXPECT_NEAR(d.tan_phi_mu, 0.214, 0.002);  // the paper's rounded value
  const double c1 = 0.137659 * 20.0e3 * H;
  EXPECT_NEAR(d.first_failure_c_mu_N_per_m, 400.0 * c1 * std::pow(tan_mu, 0.6) / 775.0, 1e-9 * c1);
  EXPECT_DOUBLE_EQ(d.bond_c_mu_N_per_m, 10.0 * d.first_failure_c_mu_N_per_m);
  EXPECT_DOUBLE_EQ(d.r_min_m, 0.6);
  EXPECT_DOUBLE_EQ(d.r_max_m, 1.8);

  const Scene sc = cliff_scene(spec);
  ASSERT_EQ(sc.walls.size(), 6u);
  // Foundation y = 0 over 4H, back x = 4H up to 2H, top y = 2H from the face, face x = H,
  // front ground y = H over [0, H], left x = 0.
  EXPECT_EQ(sc.walls[kCliffFoundation].p1_m.x, 4 * H);
  EXPECT_EQ(sc.walls[kCliffBack].p1_m.y, 2 * H);
  EXPECT_EQ(sc.walls[kCliffTop].p1_m.x, H);
  EXPECT_EQ(sc.walls[kCliffFace].p0_m.x, H);
  EXPECT_EQ(sc.walls[kCliffFace].p1_m.y, H);
  EXPECT_EQ(sc.walls[kCliffFrontGround].p0_m.y, H);
  EXPECT_EQ(sc.walls[kCliffFrontGround].p1_m.x, 0.0);
  EXPECT_EQ(sc.walls[kCliffLeft].p1_m.y, 0.0);
  // The disc count: (1 - n) of the L's area 7 H^2 over the mean disc area pi (a^2 + ab + b^2) / 3.
  const double mean_area = std::numbers::pi * (0.36 + 0.6 * 1.8 + 3.24) / 3.0;
  const double expected = 0.84 * 7 * H * H / mean_area;
  EXPECT_NEAR(double(sc.particles.radius_m.size()), expected, 0.05 * expected);
  EXPECT_EQ(sc.stages.front().name, "expand 1/19");
  EXPECT_NO_THROW(cliff_stage(sc, "withdraw"));
  EXPECT_EQ(sc.stages[cliff_stage(sc, "gravity")].actions.tan_phi_mu, d.tan_phi_mu);
  EXPECT_EQ(sc.stages[cliff_stage(sc, "gravity")].actions.gravity_m_per_s2->y, -9.81);
}

// calibration = "auto" reads <folder>/../calibration/demla.txt when present (and names it),
// the paper's laws otherwise; a bad key is refused naming it.
TEST(Cliff, CalibrationFileIsUsedWhenPresentAndKeysAreChecked) {
  const auto dir = demla::test::scratch_dir("cliff", "calibration");
  std::filesystem::create_directories(dir / "scenes");
  std::filesystem::remove_all(dir / "calibration");
  std::filesystem::copy_file(kSmall, dir / "scenes" / "c.toml", std::filesystem::copy_options::overwrite_existing);
  // A cliff file anywhere runs with the project's calibration (it ran with the paper's laws
  // when no calibration folder sat beside it).
  const std::filesystem::path project = std::filesystem::path(DEMLA_SOURCE_DIR) / "data/calibration/demla.txt";
  const CliffSpec away = load_cliff_spec(dir / "scenes" / "c.toml");
  EXPECT_EQ(std::filesystem::weakly_canonical(away.calibration_source), std::filesystem::weakly_canonical(project));
  EXPECT_EQ(away.calibration.K2, calibration::load_calibration_file(project).K2);
  EXPECT_NE(away.calibration.K2, calibration::paper_calibration().K2);
  // Another calibration only when the file names it: one beside it is not picked up unnamed.
  calibration::Calibration cal = calibration::paper_calibration();
  cal.K1_deg = 10.0;
  cal.commit = "test";
  std::filesystem::create_directories(dir / "calibration");
  std::ofstream(dir / "calibration" / "demla.txt") << calibration::to_text(cal);
  EXPECT_EQ(load_cliff_spec(dir / "scenes" / "c.toml").calibration.K2, away.calibration.K2);
  const CliffSpec s = load_cliff_spec(dir / "scenes" / "c.toml", {"cliff.calibration=../calibration/demla.txt"});
  EXPECT_NE(s.calibration_source.find("demla.txt"), std::string::npos);
  EXPECT_EQ(s.calibration.K1_deg, 10.0);
  EXPECT_NEAR(derive(s).tan_phi_mu, std::tan(24.0 / 1.9 * std::numbers::pi / 180.0), 1e-12);
  EXPECT_EQ(load_cliff_spec(dir / "scenes" / "c.toml", {"cliff.calibration=paper"}).calibration_source, "paper");
  // The project's calibration that cannot be found is an error naming the key.
  ::setenv("DEMLA_DATA_DIR", (dir / "nowhere").c_str(), 1);
  try {
    load_cliff_spec(dir / "scenes" / "c.toml");
    ADD_FAILURE() << "a missing project calibration accepted";
  } catch (const SceneFileError& e) {
    EXPECT_EQ(e.key, "cliff.calibration");
    EXPECT_NE(std::string(e.what()).find("DEMLA_DATA_DIR"), std::string::npos) << e.what();
  }
  ::unsetenv("DEMLA_DATA_DIR");

  std::ofstream(dir / "scenes" / "bad.toml") << "[cliff]\nporosity = 1.5\n";
  try {
    load_cliff_spec(dir / "scenes" / "bad.toml");
    FAIL() << "porosity 1.5 accepted";
  } catch (const SceneFileError& e) {
    EXPECT_EQ(e.key, "cliff.porosity");
    EXPECT_EQ(e.line, 2u);
  }
  // A porosity no packing of discs reaches (it ran, the cliff bulging: c/(gamma H) 1.2, L/H
  // -0.05) is refused with the range the expansion reaches.
  std::ofstream(dir / "scenes" / "dense.toml") << "[cliff]\nporosity = 0.05\n";
  try {
    load_cliff_spec(dir / "scenes" / "dense.toml");
    FAIL() << "porosity 0.05 accepted";
  } catch (const SceneFileError& e) {
    EXPECT_EQ(e.key, "cliff.porosity");
    EXPECT_NE(std::string(e.what()).find("[0.12, 1)"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "scenes" / "bad2.toml") << "[cliff]\nlamda = 3\n";
  EXPECT_THROW(load_cliff_spec(dir / "scenes" / "bad2.toml"), SceneFileError);
}

// The weathering's settings are keys of the file ([weathering]) and can be overridden like any
// key (`demla cliff --set KEY=VALUE`); bad values are refused naming the key (and "--set").
TEST(Cliff, WeatheringKeysAndOverridesAreReadAndChecked) {
  const auto dir = demla::test::scratch_dir("cliff", "weathering_keys");
  std::ofstream(dir / "w.toml") << "[weathering]\nstep_fraction = 0.2\ntolerance_rel = 0.005\n"
                                   "failures = 3\nerosion = \"none\"\nonset_ke_ratio = 2e-5\n";
  const CliffSpec s = load_cliff_spec(dir / "w.toml");
  EXPECT_EQ(s.weathering.weathering.step_fraction, 0.2);
  EXPECT_EQ(s.weathering.weathering.tolerance_rel, 0.005);
  EXPECT_EQ(s.weathering.weathering.onset_ke_ratio, 2e-5);
  EXPECT_EQ(s.weathering.failures, 3u);
  EXPECT_EQ(s.weathering.erosion, Erosion::none);
  // The committed scenes state the defaults.
  const CliffSpec small = load_cliff_spec(kSmall);
  const SuccessiveSpec def;
  EXPECT_EQ(small.weathering.weathering.tolerance_rel, def.weathering.tolerance_rel);
  EXPECT_EQ(small.weathering.erosion, Erosion::strong);
  EXPECT_EQ(small.weathering.failures, def.failures);

  const CliffSpec o = load_cliff_spec(dir / "w.toml", {"weathering.tolerance_rel=0.02", "cliff.lambda=300",
                                                       "weathering.erosion=strong"});
  EXPECT_EQ(o.weathering.weathering.tolerance_rel, 0.02);
  EXPECT_EQ(o.lambda, 300.0);
  EXPECT_EQ(o.weathering.erosion, Erosion::strong);
  EXPECT_EQ(o.weathering.weathering.step_fraction, 0.2);  // untouched keys stay the file's

  std::ofstream(dir / "bad.toml") << "[weathering]\n\ntolerance_rel = 1.5\n";
  try {
    load_cliff_spec(dir / "bad.toml");
    FAIL() << "tolerance_rel 1.5 accepted";
  } catch (const SceneFileError& e) {
    EXPECT_EQ(e.key, "weathering.tolerance_rel");
    EXPECT_EQ(e.line, 3u);
  }
  try {
    load_cliff_spec(dir / "w.toml", {"weathering.step_fraction=0"});
    FAIL() << "step_fraction 0 accepted";
  } catch (const SceneFileError& e) {
    EXPECT_EQ(e.key, "weathering.step_fraction");
    EXPECT_EQ(e.file, "--set");
  }
  EXPECT_THROW(load_cliff_spec(dir / "w.toml", {"weathering.tolerence_rel=0.1"}), SceneFileError);
  EXPECT_THROW(load_cliff_spec(dir / "w.toml", {"weathering.erosion=weak"}), SceneFileError);
  EXPECT_THROW(load_cliff_spec(dir / "w.toml", {"no_equals_sign"}), SceneFileError);
}

// An unknown key, of the file or of --set, gets its nearest names ("did you mean"), as a
// mistyped command-line option does, not the file's fifty-odd keys; a key given in the wrong
// table gets the table's that has it; a key of no table is in an unknown table, so named.
TEST(Cliff, UnknownKeysAndTablesGetTheNearestNames) {
  const auto dir = demla::test::scratch_dir("cliff", "unknown_keys");
  // The message of load_cliff_spec's refusal (empty when it loads).
  const auto refusal = [&](const std::filesystem::path& file, const std::vector<std::string>& set) -> SceneFileError {
    try {
      (void)load_cliff_spec(file, set);
    } catch (const SceneFileError& e) {
      return e;
    }
    ADD_FAILURE() << file << " loaded";
    return SceneFileError("", "", 0, 0, "");
  };
  std::ofstream(dir / "typo.toml") << "[cliff]\nheight_m = 40.0\nstifness_kN_per_m = 5.0e4\n";
  const SceneFileError typo = refusal(dir / "typo.toml", {});
  EXPECT_EQ(typo.key, "cliff.stifness_kN_per_m");
  EXPECT_EQ(typo.line, 3u);
  EXPECT_EQ(typo.reason, "unknown key; did you mean 'cliff.stiffness_kN_per_m'?");

  std::ofstream(dir / "ok.toml") << "[cliff]\nheight_m = 40.0\n";
  const SceneFileError set = refusal(dir / "ok.toml", {"weathering.tolerence_rel=0.005"});
  EXPECT_EQ(set.file, "--set");
  EXPECT_EQ(set.reason, "unknown key; did you mean 'weathering.tolerance_rel'?");
  const SceneFileError moved = refusal(dir / "ok.toml", {"cliff.tolerance_rel=0.005"});
  EXPECT_EQ(moved.reason, "unknown key; did you mean 'weathering.tolerance_rel'?");
  // Near none: the keys of its own table, not every key.
  const SceneFileError far = refusal(dir / "ok.toml", {"weathering.zzzz=1"});
  EXPECT_NE(far.reason.find("unknown key (keys of [weathering]: "), std::string::npos) << far.reason;
  EXPECT_NE(far.reason.find("tolerance_rel"), std::string::npos) << far.reason;
  EXPECT_EQ(far.reason.find("height_m"), std::string::npos) << far.reason;

  std::ofstream(dir / "table.toml") << "[cliff]\nheight_m = 40.0\n[weatherin]\nstep_fraction = 0.2\n";
  const SceneFileError table = refusal(dir / "table.toml", {});
  EXPECT_EQ(table.key, "weatherin.step_fraction");
  EXPECT_EQ(table.line, 4u);
  EXPECT_EQ(table.reason, "unknown table [weatherin]; did you mean [weathering]?");
  const SceneFileError nowhere = refusal(dir / "ok.toml", {"zzzz.qqqq=1"});
  EXPECT_EQ(nowhere.reason, "unknown table [zzzz] (tables: cliff, fronts, output, preparation, weathering)");
  const SceneFileError top = refusal(dir / "ok.toml", {"nmae=x"});
  EXPECT_EQ(top.reason, "unknown key; did you mean 'name'?");
}

// Strong erosion deletes a disc once it moved more than max(erosion_distance_over_r_max r_max,
// erosion_min_distance_over_H H) since the onset. Why the floor: in 2D the assembly's modulus
// is about the contact stiffness whatever the disc size, so the cliff's own elastic motion after
// a failure (the rebound of the ground unloaded by the wedge) is the same in metres at every
// lambda, while r_max halves with it. At lambda = 33.3 (r_max 0.15 m) the discs of the ground
// below the toe moved by up to 0.12 m within 0.6 s of the first onset; with 1 r_max the
// erosion then ate the ground under the wedge, then the ground beside it, until 19 discs of
// 276 948 were left ("the cliff is gone"). With 0.30 m (the lambda = 66.7 r_max) the wedge
// went (10 472 discs) and the ground's motion peaked at 0.11 m and decayed.
TEST(Cliff, ErosionDistanceIsNotBelowAFractionOfTheHeight) {
  const SuccessiveSpec def;
  EXPECT_EQ(def.erosion_min_distance_over_H, 0.0075);
  EXPECT_DOUBLE_EQ(erosion_distance_m(def, 0.15, 40.0), 0.30);     // lambda 33.3: the floor
  EXPECT_DOUBLE_EQ(erosion_distance_m(def, 0.30015, 40.0), 0.30015);  // lambda 66.7: 1 r_max, as before
  EXPECT_DOUBLE_EQ(erosion_distance_m(def, 0.9, 40.0), 0.9);       // lambda 200
  SuccessiveSpec none = def;
  none.erosion_min_distance_over_H = 0.0;
  EXPECT_DOUBLE_EQ(erosion_distance_m(none, 0.15, 40.0), 0.15);
  // The key: read, and refused below 0 naming it.
  const auto dir = demla::test::scratch_dir("cliff", "erosion_floor");
  std::ofstream(dir / "e.toml") << "[weathering]\nerosion_min_distance_over_H = 0.02\n";
  EXPECT_EQ(load_cliff_spec(dir / "e.toml").weathering.erosion_min_distance_over_H, 0.02);
  try {
    load_cliff_spec(dir / "e.toml", {"weathering.erosion_min_distance_over_H=-1"});
    FAIL() << "a negative erosion floor accepted";
  } catch (const SceneFileError& e) {
    EXPECT_EQ(e.key, "weathering.erosion_min_distance_over_H");
  }
}

// The resolution is bounded both ways at load, naming cliff.lambda: lambda = 1 would place
// about 3e8 discs (allocating tens of GB before the first step), lambda = 2000 a cliff 4.4
// largest radii high. The default scene's lambda and the paper's 66.7 pass.
TEST(Cliff, LambdaOutsideWhatTheCliffCanHoldIsRefusedNamingIt) {
  for (const char* bad : {"cliff.lambda=1", "cliff.lambda=2000"}) {
    try {
      load_cliff_spec(kSmall, {bad});
      FAIL() << bad << " accepted";
    } catch (const SceneFileError& e) {
      EXPECT_EQ(e.key, "cliff.lambda") << bad;
      EXPECT_EQ(e.file, "--set");
    }
  }
  EXPECT_NO_THROW(load_cliff_spec(kSmall, {"cliff.lambda=66.7"}));
  EXPECT_NO_THROW(load_cliff_spec(kSmall, {"cliff.lambda=880"}));  // H / (10 r_max) = 888.9
  // max_particles raises the floor: 7 623 discs at lambda = 200 is above 5000.
  EXPECT_THROW(load_cliff_spec(kSmall, {"cliff.lambda=200", "cliff.max_particles=5000"}), SceneFileError);
}

// Generation: after the staged expansion the discs fill the L at the target porosity: the
// disc area over the domain area is 1 - n to within one disc (the placement's guarantee,
// kept by the growth), the solid fraction sampled in windows inside the foundation and the
// cliff is 1 - n within 0.02 (no void, no crowding), every centre lies inside the L, the
// final equilibrium was reached and the overlaps are small (< 2 % of the smaller diameter).
TEST(Cliff, ExpansionReachesTheTargetPorosity) {
  const Prepared& p = prepared();
  ASSERT_TRUE(p.expanded);
  const std::size_t k = cliff_stage(p.scene, "expanded");
  ASSERT_GT(p.results.size(), k);
  EXPECT_EQ(p.results[k].status, StageStatus::equilibrium);
  const State& s = *p.expanded;
  const CliffDerived d = derive(p.spec);
  const double one_disc = std::numbers::pi * d.r_max_m * d.r_max_m / d.domain_area_m2;
  EXPECT_NEAR(cliff_porosity(p.spec, s), 0.16, 2.0 * one_disc);
  const double h = 0.1;  // sampling grid, m (r_min / 6)
  EXPECT_NEAR(solid_fraction_in_box(s, Box{5.0, 5.0, 155.0, 35.0}, h), 0.84, 0.02);   // foundation
  EXPECT_NEAR(solid_fraction_in_box(s, Box{45.0, 45.0, 155.0, 75.0}, h), 0.84, 0.02);  // cliff
  const ParticleStore& P = s.particles;
  for (std::uint32_t q = 0; q < P.size(); ++q) {
    const bool in_foundation = P.x_m[q] > 0 && P.x_m[q] < d.width_m && P.y_m[q] > 0 && P.y_m[q] < d.y_ground_m;
    const bool in_cliff = P.x_m[q] > d.x_face_m && P.x_m[q] < d.width_m && P.y_m[q] >= d.y_ground_m && P.y_m[q] < d.y_top_m;
    ASSERT_TRUE(in_foundation || in_cliff) << "disc " << q << " at " << P.x_m[q] << ", " << P.y_m[q];
  }
  EXPECT_LT(compute_monitors(p.scene, s).max_overlap_over_diameter, 0.02);
}

// Geostatic check: after the preparation every Love-Weber band behind the face (x from 2H
// to the back wall) carries sigma_v within 10 % of gamma times its depth below the surface.
TEST(Cliff, GeostaticStressIsGammaTimesDepth) {
  const Prepared& p = prepared();
  ASSERT_EQ(p.results.size(), p.scene.stages.size());
  for (const StageResult& r : p.results) EXPECT_TRUE(stage_done(r.status)) << r.name << ": " << r.reason;
  const GeostaticCheck g = geostatic_check(p.spec, p.final);
  ASSERT_EQ(g.bands.size(), 6u);
  for (const GeostaticBand& b : g.bands) {
    EXPECT_GT(b.discs, 100u);
    EXPECT_NEAR(b.sigma_v_Pa / b.gamma_z_Pa, 1.0, 0.10) << "depth " << b.depth_m << " m";
    EXPECT_GT(b.sigma_h_Pa, 0.0);
    EXPECT_LT(b.sigma_h_Pa, b.sigma_v_Pa);  // K0 < 1 under gravity
  }
  EXPECT_LT(g.max_abs_rel_error, 0.10);
  // The surface: the cliff top (2H) less the settlement under gravity (< 1 largest diameter).
  EXPECT_LT(g.surface_y_m, 80.0);
  EXPECT_GT(g.surface_y_m, 80.0 - 2 * 1.8);
}

// A cliff bonded with 10x the first failure's cohesion stands once the walls are gone: run
// on undamped (as the weathering will) for 20 000 steps (about 22 s, some 90 crossing times
// of H): the kinetic energy stays below 1e-6 of M g H (a failing wedge of a few % of the mass
// moving at 0.5 m/s has ~1e-5), no bond breaks, and no disc of the cliff (above the front
// ground) moves by more than 1 % of the smallest radius.
TEST(Cliff, HighCohesionCliffStandsAfterTheWallsAreWithdrawn) {
  const Prepared& p = prepared();
  ASSERT_EQ(p.results.size(), p.scene.stages.size());
  const CliffDerived d = derive(p.spec);
  State s = p.final;
  // The walls held nothing at the end: the face is free.
  EXPECT_EQ(s.walls[kCliffFace].n_contacts, 0u);
  EXPECT_EQ(s.walls[kCliffFrontGround].n_contacts, 0u);
  Scene sc = scene_for_stage(p.scene, p.scene.stages.size() - 1);
  sc.stages.clear();
  sc.damping.reset();
  conform_state(sc, s);
  const std::vector<double> x0 = s.particles.x_m, y0 = s.particles.y_m;
  const std::uint64_t broken0 = s.counters.bonds_broken_tension + s.counters.bonds_broken_shear;
  double ke_max = 0.0;
  StopCondition stop;
  stop.end_step = s.step + 20000;
  Observer o;
  o.every_steps = 100;
  o.on_state = [&](const State& x) {
    ke_max = std::max(ke_max, compute_monitors(sc, x).kinetic_energy_J);
    return true;
  };
  ASSERT_EQ(run(sc, s, stop, o).status, RunStatus::reached_end_step);
  EXPECT_LT(ke_max / cliff_energy_scale_J(p.spec, s), 1e-6);
  EXPECT_EQ(s.counters.bonds_broken_tension + s.counters.bonds_broken_shear, broken0);
  double dmax = 0.0;
  for (std::uint32_t q = 0; q < s.particles.size(); ++q) {
    if (y0[q] < d.y_ground_m) continue;
    dmax = std::max(dmax, std::hypot(s.particles.x_m[q] - x0[q], s.particles.y_m[q] - y0[q]));
  }
  EXPECT_LT(dmax, 0.01 * d.r_min_m);
  // Still a vertical face: no slope in front of the crest.
  EXPECT_GT(surface_slope(p.spec, s).angle_deg, 80.0);
}

// Without cohesion the same cliff (from the same settled state, bond stage forming no bond)
// cannot stand: it follows the withdrawing face, collapses once the walls have left and comes
// to rest as a slope. The slope of its surface between 25 % and 75 % of the height is phi =
// 34 deg within 6 deg: the calibration's phi is the biaxial peak angle at 0-500 kPa, the
// heap's is an angle of repose after a (damped, 0.2) collapse of rotation-locked discs, and
// the fit spans a few strips of 2 r_max at lambda = 400. Measured: 31.3 deg over 9 strips
// (38.1 deg over 7 with an earlier preparation whose final expansion went on to a ratio of
// 1e-3: the angle of one coarse heap scatters by a few degrees).
TEST(Cliff, CohesionlessCliffCollapsesToASlopeNearPhi) {
  const Prepared& p = prepared();
  ASSERT_TRUE(p.settled);
  CliffSpec spec = p.spec;
  spec.bond_cohesion_factor = 0.0;
  const Scene sc = cliff_scene(spec);
  State s = *p.settled;
  const std::size_t k = cliff_stage(sc, "bond");
  const std::vector<StageResult> res = run_stages(sc, s, {}, StageCursor{k, false, 0, 0.0});
  ASSERT_EQ(res.size(), sc.stages.size() - k);
  for (const StageResult& r : res) EXPECT_TRUE(stage_done(r.status)) << r.name << ": " << r.reason;
  EXPECT_EQ(compute_monitors(sc, s).bonds_intact, 0u);
  const SlopeFit f = surface_slope(spec, s);
  EXPECT_GE(f.points, 4u);
  EXPECT_NEAR(f.angle_deg, 34.0, 6.0);
  std::printf("collapsed slope: %.2f deg over %u strips\n", f.angle_deg, f.points);
  // The debris stays in the domain: no disc left of the left wall or below the foundation.
  for (std::uint32_t q = 0; q < s.particles.size(); ++q) {
    EXPECT_GT(s.particles.x_m[q], 0.0);
    EXPECT_GT(s.particles.y_m[q], 0.0);
  }
}

// Uniform weathering to the first failure (undamped, steps of 10 %, onset at a kinetic
// energy of 1e-5 M g H): the onset is bracketed to 1 % of c (c_fail < c_stand <= 1.01
// c_fail), the bracket is reproducible (a second search gives the same doubles, the same
// onset state), something moves at onset. The value is printed, not checked: on this coarse
// cliff (H = 11 mean diameters) it is 0.7367, 5.4 times the limit analysis's 0.1377 (an open
// question, see the report; the accuracy targets are for lambda <= 200).
TEST(Cliff, WeatheringBracketsTheFirstFailureTo1PercentReproducibly) {
  const Prepared& p = prepared();
  ASSERT_EQ(p.results.size(), p.scene.stages.size());
  const FirstFailure a = weather_to_first_failure(p.spec, p.scene, p.final);
  ASSERT_TRUE(a.found) << a.message;
  EXPECT_LT(a.c_fail_N_per_m, a.c_stand_N_per_m);
  EXPECT_LE(a.c_stand_N_per_m - a.c_fail_N_per_m, 0.01 * a.c_stand_N_per_m);
  EXPECT_GT(a.moving_particles, 0u);
  EXPECT_GT(a.c_over_gammaH, 0.0);
  EXPECT_GE(a.L_onset_over_H, 0.0);
  std::printf("first failure: %s; c/(gamma H) = %.4f, L/H = %.3f, %u moving, %llu DEM steps, %.2f s\n", a.message.c_str(),
              a.c_over_gammaH, a.L_onset_over_H, a.moving_particles, static_cast<unsigned long long>(a.dem_steps), a.seconds);
  const FirstFailure b = weather_to_first_failure(p.spec, p.scene, p.final);
  EXPECT_EQ(a.c_stand_N_per_m, b.c_stand_N_per_m);
  EXPECT_EQ(a.c_fail_N_per_m, b.c_fail_N_per_m);
  EXPECT_EQ(a.moving_particles, b.moving_particles);
  EXPECT_EQ(a.onset_state.particles.x_m, b.onset_state.particles.x_m);
}

namespace {

// Discs centred in front of the original face by more than r_max, above the front ground:
// debris that reached the ground before the face (strong erosion deletes it before).
std::uint32_t debris_in_front(const CliffSpec& spec, const State& s) {
  const CliffDerived d = derive(spec);
  std::uint32_t n = 0;
  for (std::uint32_t q = 0; q < s.particles.size(); ++q) {
    if (s.particles.x_m[q] < d.x_face_m - d.r_max_m && s.particles.y_m[q] > d.y_ground_m) ++n;
  }
  return n;
}

}  // namespace

// Successive failures under uniform weathering with strong erosion (weather_successive): at
// least two failures, each bracketed to 1 % of c, c falling and the crest retreating (L/H
// growing) from one to the next; the first one's bracket is the one weather_to_first_failure
// finds (same doubles: the same deterministic search). Strong erosion: the first failure
// deletes discs, and at every rest no disc lies in front of the face above the front ground
// (the counterpart, NoErosion... below, finds debris there); the discs at rest are the
// previous count less those deleted; the events come as onset, rest, onset, ... in step order;
// a second run of two failures reproduces them (brackets, removals, rest steps, L).
// Measured (paper's laws, lambda 400): c/(gamma H) 0.7367, 0.4800, 0.2693 at L/H 0.399, 0.486,
// 0.898, 67, 27, 58 discs removed.
TEST(Cliff, SuccessiveFailuresUnderStrongErosionRetreatTheCrest) {
  const Prepared& p = prepared();
  ASSERT_EQ(p.results.size(), p.scene.stages.size());
  SuccessiveSpec w;
  w.failures = 3;
  std::vector<std::string> events;
  std::vector<std::uint64_t> steps;
  std::vector<std::uint32_t> in_front_at_rest;
  const SuccessiveResult r = weather_successive(p.spec, p.scene, p.final, w,
                                                [&](const char* what, const SuccessiveFailure&, const State& s) {
                                                  events.push_back(what);
                                                  steps.push_back(s.step);
                                                  if (events.back() == "rest") in_front_at_rest.push_back(debris_in_front(p.spec, s));
                                                });
  std::printf("%s\n", r.stop_message.c_str());
  ASSERT_GE(r.failures.size(), 2u) << r.stop_message;
  std::uint32_t particles = p.final.particles.size();
  for (std::size_t k = 0; k < r.failures.size(); ++k) {
    const SuccessiveFailure& f = r.failures[k];
    std::printf("failure %d: c/(gamma H) = %.4f (%.4f), L/H = %.3f (onset %.3f), %u moving, %u removed, %llu follow steps\n",
                f.index, f.c_over_gammaH, f.c_fail_over_gammaH, f.L_over_H, f.L_onset_over_H, f.moving_particles,
                f.removed_particles, static_cast<unsigned long long>(f.follow_steps));
    EXPECT_LT(f.c_fail_N_per_m, f.c_stand_N_per_m);
    EXPECT_LE(f.c_stand_N_per_m - f.c_fail_N_per_m, 0.01 * f.c_stand_N_per_m);
    EXPECT_GT(f.moving_particles, 0u);
    EXPECT_EQ(f.particles_at_rest, particles - f.removed_particles);
    particles = f.particles_at_rest;
    if (k > 0) {
      EXPECT_LT(f.c_stand_N_per_m, r.failures[k - 1].c_fail_N_per_m);
      EXPECT_LT(f.c_over_gammaH, r.failures[k - 1].c_over_gammaH);
      EXPECT_GT(f.L_over_H, r.failures[k - 1].L_over_H);
    }
  }
  EXPECT_GT(r.failures[0].removed_particles, 0u);
  ASSERT_EQ(in_front_at_rest.size(), r.failures.size());
  for (std::uint32_t n : in_front_at_rest) EXPECT_EQ(n, 0u);
  ASSERT_EQ(events.size(), 2 * r.failures.size());
  for (std::size_t e = 0; e < events.size(); ++e) {
    EXPECT_EQ(events[e], e % 2 == 0 ? "onset" : "rest");
    if (e > 0) {
      EXPECT_GT(steps[e], steps[e - 1]);
    }
  }
  const FirstFailure first = weather_to_first_failure(p.spec, p.scene, p.final);
  EXPECT_EQ(first.c_stand_N_per_m, r.failures[0].c_stand_N_per_m);
  EXPECT_EQ(first.c_fail_N_per_m, r.failures[0].c_fail_N_per_m);
  // The same onset, not only the same bracket: what moves and where the crest is.
  EXPECT_EQ(first.moving_particles, r.failures[0].moving_particles);
  EXPECT_EQ(first.L_onset_over_H, r.failures[0].L_onset_over_H);
  // Reproducible: a second sequence of two failures gives the same brackets, the same discs
  // removed and the same rest states (positions bit for bit).
  SuccessiveSpec w2 = w;
  w2.failures = 2;
  const SuccessiveResult again = weather_successive(p.spec, p.scene, p.final, w2);
  ASSERT_EQ(again.failures.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(again.failures[k].c_stand_N_per_m, r.failures[k].c_stand_N_per_m);
    EXPECT_EQ(again.failures[k].c_fail_N_per_m, r.failures[k].c_fail_N_per_m);
    EXPECT_EQ(again.failures[k].removed_particles, r.failures[k].removed_particles);
    EXPECT_EQ(again.failures[k].rest_step, r.failures[k].rest_step);
    EXPECT_EQ(again.failures[k].L_over_H, r.failures[k].L_over_H);
  }
}

// The crest retreat must not depend on when the onset is seen: a seeded fault (the onset's
// threshold raised tenfold) once moved the test cliff's first-failure L/H from 0.296 to 0.418
// (the rearmost moving top disc at a later detection) at the same cohesion, and no test
// failed. L/H is now measured on the rest profile from the failing trial's start
// (cliff_events.hpp): with the threshold x10 it stays within one strip (2 r_max / H) of the
// default's, while the onset-based L moves. Each event is classified, and the first one here
// is a failure that detached discs.
TEST(Cliff, CrestRetreatDoesNotDependOnWhenTheOnsetIsSeen) {
  const Prepared& p = prepared();
  ASSERT_EQ(p.results.size(), p.scene.stages.size());
  const CliffDerived d = derive(p.spec);
  SuccessiveSpec w;
  w.failures = 1;
  SuccessiveSpec late = w;
  late.weathering.onset_ke_ratio *= 10.0;
  const SuccessiveResult a = weather_successive(p.spec, p.scene, p.final, w);
  const SuccessiveResult b = weather_successive(p.spec, p.scene, p.final, late);
  ASSERT_EQ(a.failures.size(), 1u) << a.stop_message;
  ASSERT_EQ(b.failures.size(), 1u) << b.stop_message;
  const SuccessiveFailure& fa = a.failures[0];
  const SuccessiveFailure& fb = b.failures[0];
  std::printf("onset x1: c/(gamma H) %.4f, L/H %.3f (onset %.3f, older %.3f), rear %.3f, detached %.4f H^2, %s\n",
              fa.c_over_gammaH, fa.L_over_H, fa.L_onset_over_H, fa.crest_at_rest_over_H, fa.mechanism_rear_over_H,
              fa.detached_area_over_H2, fa.kind.c_str());
  std::printf("onset x10: c/(gamma H) %.4f, L/H %.3f (onset %.3f, older %.3f), rear %.3f, detached %.4f H^2, %s\n",
              fb.c_over_gammaH, fb.L_over_H, fb.L_onset_over_H, fb.crest_at_rest_over_H, fb.mechanism_rear_over_H,
              fb.detached_area_over_H2, fb.kind.c_str());
  EXPECT_NEAR(fa.L_over_H, fb.L_over_H, 2.0 * d.r_max_m / p.spec.height_m);
  EXPECT_EQ(fa.kind, "failure");
  EXPECT_GT(fa.detached_area_over_H2, w.min_failure_area_over_H2);
  EXPECT_GT(fa.moved_particles, 0u);
  EXPECT_GE(fa.mechanism_rear_over_H, fa.L_over_H - 2.0 * d.r_max_m / p.spec.height_m);
}

// Resumed after failure 1 from its rest state and record (what `demla cliff --resume` does
// from the weathering's rest checkpoint): failure 2 and the final state are the uninterrupted
// sequence's, bit for bit. And a failure whose follow ran out of crossing times (not at rest)
// is finished first by the resumed sequence, its follow steps adding up. The trial callback
// sees every lowering step and bisection, the last standing one at the bracket's top.
TEST(Cliff, ResumedSequenceEqualsTheUninterruptedOne) {
  const Prepared& p = prepared();
  ASSERT_EQ(p.results.size(), p.scene.stages.size());
  SuccessiveSpec w1;
  w1.failures = 1;
  int trials = 0, failed_trials = 0;  // on_trial: one call per lowering step and bisection
  double c_last_standing = 0.0;
  const SuccessiveResult one =
      weather_successive(p.spec, p.scene, p.final, w1, {}, nullptr, [&](int index, double c, bool stood, const State&) {
        EXPECT_EQ(index, 1);
        ++trials;
        failed_trials += !stood;
        if (stood) c_last_standing = c;
      });
  ASSERT_EQ(one.failures.size(), 1u) << one.stop_message;
  EXPECT_EQ(trials, static_cast<int>(one.failures[0].lowering_steps + one.failures[0].bisections));
  EXPECT_GE(failed_trials, 1);
  EXPECT_EQ(c_last_standing, one.failures[0].c_over_gammaH);
  SuccessiveSpec w2 = w1;
  w2.failures = 2;
  const SuccessiveResult two = weather_successive(p.spec, p.scene, p.final, w2);
  ASSERT_EQ(two.failures.size(), 2u) << two.stop_message;
  SuccessiveStart start;
  start.done = one.failures;
  start.c_stand_N_per_m = one.failures.back().c_fail_N_per_m;
  std::vector<std::string> events;
  const SuccessiveResult resumed = weather_successive(
      p.spec, p.scene, one.final_state, w2, [&](const char* what, const SuccessiveFailure&, const State&) { events.push_back(what); },
      &start);
  ASSERT_EQ(resumed.failures.size(), 2u) << resumed.stop_message;
  EXPECT_EQ(events, (std::vector<std::string>{"onset", "rest"}));  // failure 2 only
  EXPECT_EQ(resumed.failures[0].c_stand_N_per_m, two.failures[0].c_stand_N_per_m);
  EXPECT_EQ(resumed.failures[1].c_stand_N_per_m, two.failures[1].c_stand_N_per_m);
  EXPECT_EQ(resumed.failures[1].c_fail_N_per_m, two.failures[1].c_fail_N_per_m);
  EXPECT_EQ(resumed.failures[1].rest_step, two.failures[1].rest_step);
  EXPECT_EQ(resumed.failures[1].L_over_H, two.failures[1].L_over_H);
  EXPECT_EQ(resumed.failures[1].removed_particles, two.failures[1].removed_particles);
  EXPECT_TRUE(demla::test::states_bit_identical(resumed.final_state, two.final_state));

  // Not at rest: the follow cut at 1 crossing time (the minimum 0.5), then resumed.
  SuccessiveSpec cut = w1;
  cut.min_follow_crossings = 0.5;
  cut.max_follow_crossings = 1.0;
  const SuccessiveResult short_follow = weather_successive(p.spec, p.scene, p.final, cut);
  ASSERT_EQ(short_follow.failures.size(), 1u);
  ASSERT_TRUE(short_follow.failures[0].rest_by.empty()) << short_follow.stop_message;
  EXPECT_NE(short_follow.stop_message.find("not at rest"), std::string::npos) << short_follow.stop_message;
  SuccessiveStart from_cut;
  from_cut.done = short_follow.failures;
  from_cut.c_stand_N_per_m = short_follow.failures[0].c_fail_N_per_m;
  const SuccessiveResult finished = weather_successive(p.spec, p.scene, short_follow.final_state, w2, {}, &from_cut);
  ASSERT_GE(finished.failures.size(), 2u) << finished.stop_message;
  EXPECT_FALSE(finished.failures[0].rest_by.empty());
  EXPECT_GT(finished.failures[0].follow_steps, short_follow.failures[0].follow_steps);
  EXPECT_LT(finished.failures[1].c_over_gammaH, finished.failures[0].c_over_gammaH);
}

// Resumed inside a bracket (a killed run resumes where it stopped, not at the bracket's
// start: at lambda = 33.3 one bracket is about an hour): from the state and BracketStart that
// on_lowering reported after a standing lowering step of failure 1, and of failure 2 (with
// failure 1's record), the sequence equals the uninterrupted one bit for bit, its lowering
// step counts included. A lowering resumed without the failures before it is refused.
TEST(Cliff, BracketResumedFromAStandingLoweringStepEqualsTheUninterruptedOne) {
  const Prepared& p = prepared();
  ASSERT_EQ(p.results.size(), p.scene.stages.size());
  SuccessiveSpec w;
  w.failures = 2;
  std::vector<std::pair<BracketStart, State>> stood;
  const SuccessiveResult whole = weather_successive(p.spec, p.scene, p.final, w, {}, nullptr, {},
                                                    [&](const BracketStart& at, const State& s) { stood.emplace_back(at, s); });
  ASSERT_EQ(whole.failures.size(), 2u) << whole.stop_message;
  // One report per standing lowering step: all but the failing one of each bracket.
  ASSERT_EQ(stood.size(), whole.failures[0].lowering_steps - 1 + whole.failures[1].lowering_steps - 1);
  ASSERT_GE(whole.failures[0].lowering_steps, 3u);
  for (int index : {1, 2}) {
    // The second-to-last standing lowering step of that bracket.
    std::size_t pick = stood.size();
    for (std::size_t i = 0; i < stood.size(); ++i) {
      if (stood[i].first.index == index && i + 1 < stood.size() && stood[i + 1].first.index == index) pick = i;
    }
    ASSERT_LT(pick, stood.size()) << "failure " << index << " has fewer than 2 standing lowering steps";
    SuccessiveStart start;
    if (index == 2) start.done = {whole.failures[0]};
    start.lowering = stood[pick].first;
    EXPECT_EQ(start.lowering->index, index);
    const SuccessiveResult resumed = weather_successive(p.spec, p.scene, stood[pick].second, w, {}, &start);
    ASSERT_EQ(resumed.failures.size(), 2u) << resumed.stop_message;
    for (std::size_t k = 0; k < 2; ++k) {
      EXPECT_EQ(resumed.failures[k].c_stand_N_per_m, whole.failures[k].c_stand_N_per_m) << "failure " << k + 1;
      EXPECT_EQ(resumed.failures[k].c_fail_N_per_m, whole.failures[k].c_fail_N_per_m) << "failure " << k + 1;
      EXPECT_EQ(resumed.failures[k].lowering_steps, whole.failures[k].lowering_steps) << "failure " << k + 1;
      EXPECT_EQ(resumed.failures[k].bisections, whole.failures[k].bisections) << "failure " << k + 1;
      EXPECT_EQ(resumed.failures[k].onset_step, whole.failures[k].onset_step) << "failure " << k + 1;
      EXPECT_EQ(resumed.failures[k].rest_step, whole.failures[k].rest_step) << "failure " << k + 1;
      EXPECT_EQ(resumed.failures[k].L_over_H, whole.failures[k].L_over_H) << "failure " << k + 1;
    }
    EXPECT_TRUE(demla::test::states_bit_identical(resumed.final_state, whole.final_state)) << "resumed in failure " << index;
  }
  // Failure 2's lowering without failure 1's record: refused.
  SuccessiveStart bad;
  bad.lowering = BracketStart{2, whole.failures[0].c_fail_N_per_m, 1};
  EXPECT_THROW((void)weather_successive(p.spec, p.scene, p.final, w, {}, &bad), std::invalid_argument);
}

// No erosion: the debris stays (no disc deleted, debris in front of the face above the front
// ground after the first failure, the contrast of the strong-erosion test's check). The
// surface's angle at rest is printed, not checked here: with the paper's laws (tan(phi_mu)
// 0.214, which gives our contacts less than phi = 34 deg) it is 26.0 deg after the first
// failure; the angle near phi is checked with demla's calibration in test_cmd_cliff.cpp
// (CliffCommand.NoErosionKeepsTheDebris...).
TEST(Cliff, NoErosionKeepsTheDebris) {
  const Prepared& p = prepared();
  ASSERT_EQ(p.results.size(), p.scene.stages.size());
  SuccessiveSpec w;
  w.failures = 1;
  w.erosion = Erosion::none;
  const SuccessiveResult r = weather_successive(p.spec, p.scene, p.final, w);
  ASSERT_EQ(r.failures.size(), 1u) << r.stop_message;
  const SuccessiveFailure& f = r.failures[0];
  EXPECT_EQ(f.removed_particles, 0u);
  EXPECT_EQ(r.final_state.particles.size(), p.final.particles.size());
  EXPECT_GT(debris_in_front(p.spec, r.final_state), 0u);
  std::printf("no erosion: c/(gamma H) = %.4f, L/H = %.3f, debris slope %.2f deg over %u strips\n", f.c_over_gammaH,
              f.L_over_H, f.debris_slope_deg, f.debris_slope_points);
}

// ---- follow_to_rest: elastic ringing is quieted, a flow is not ------------------------------
//
// A free block of 8 x 8 bonded discs (no gravity, no walls), made with 1 % overlap: released,
// it breathes, and undamped (no friction sliding, no bond breaking: every contact is a linear
// spring) the breathing never decays: its kinetic energy oscillates about half the initial
// spring energy, forever. That is the ringing the lambda = 66.7 cliff kept after its first
// failure (the comment over RestSpec). The rest level is put at 1e-3 of the spring energy:
// the old criterion (kinetic energy only, quiet_damping = 0) never reaches it; the quiet phase
// does, and moves no disc by more than the ringing's amplitude. The same block drifting
// at a uniform velocity (a flow) is never "stopped": it is not at rest, and says why.
namespace {

struct BreathingBlock {
  Scene scene;
  State state;
  RestSpec rest;
  double r_m = 0.05;
};

BreathingBlock breathing_block(double drift_m_per_s) {
  BreathingBlock b;
  std::vector<double> x, y, r;
  demla::test::square_lattice(8, 8, b.r_m, 0.01, x, y, r);
  b.scene = demla::test::discs_scene(x, y, r, 1.0e6);
  b.scene.bonds = Bonds{};
  b.scene.bonds->c_mu_N_per_m = 1.0e9;
  b.scene.bonds->bond_initial_contacts = true;
  b.scene.material.tan_phi_mu = 0.5;
  b.state = make_state(b.scene);
  for (double& v : b.state.particles.vx_m_per_s) v = drift_m_per_s;
  // Crossing time of the block: 8 contacts of stiffness k between discs of mass m.
  const double m = demla::test::disc_mass(1000.0, b.r_m);
  const double crossing_s = 8.0 / std::sqrt(1.0e6 / m);
  double spring_J = 0.0;  // the initial spring energy: 112 contacts of overlap 2 r 1 %
  spring_J = 112.0 * 0.5 * 1.0e6 * std::pow(0.02 * b.r_m, 2);
  b.rest.min_follow_s = 2.0 * crossing_s;
  b.rest.max_follow_s = 200.0 * crossing_s;
  b.rest.rest_ke_J_per_kg = 1.0e-3 * spring_J / (64.0 * m);
  b.rest.window_s = 5.0 * crossing_s;
  b.rest.move_m = b.r_m;
  b.rest.quiet_damping = 0.2;
  b.rest.max_quiet_s = 50.0 * crossing_s;
  return b;
}

}  // namespace

TEST(CliffRest, ElasticRingingIsQuietedWithoutMovingTheDiscs) {
  // Undamped only (the criterion before the quiet phase): never at rest.
  {
    BreathingBlock b = breathing_block(0.0);
    ASSERT_EQ(b.state.contacts.size(), 112u);
    b.rest.quiet_damping = 0.0;
    const RestOutcome o = follow_to_rest(b.scene, b.state, b.rest);
    EXPECT_FALSE(o.rested);
    EXPECT_NE(o.reason.find("kinetic energy"), std::string::npos) << o.reason;
    EXPECT_EQ(o.quiet_steps, 0u);
  }
  BreathingBlock b = breathing_block(0.0);
  const std::vector<double> x0 = b.state.particles.x_m, y0 = b.state.particles.y_m;
  const RestOutcome o = follow_to_rest(b.scene, b.state, b.rest);
  ASSERT_TRUE(o.rested) << o.reason;
  EXPECT_EQ(o.rest_by, "quiet phase");
  EXPECT_GT(o.quiet_steps, 0u);
  EXPECT_LT(compute_monitors(b.scene, b.state).kinetic_energy_J,
            b.rest.rest_ke_J_per_kg * 64.0 * demla::test::disc_mass(1000.0, b.r_m));
  EXPECT_LE(o.window_move_m, b.rest.move_m);
  // Damping moves the discs no more than the ringing's own amplitude, what the released
  // overlap allows: a corner disc is 3.5 gaps of 2 r 1 % from the centre in x and in y.
  EXPECT_LT(o.quiet_move_m, 3.5 * std::sqrt(2.0) * 0.02 * b.r_m);
  // The block's centre has not moved (breathing has no net motion), and no bond broke.
  double cx = 0.0, cy = 0.0, cx0 = 0.0, cy0 = 0.0;
  for (std::size_t p = 0; p < x0.size(); ++p) {
    cx += b.state.particles.x_m[p], cy += b.state.particles.y_m[p], cx0 += x0[p], cy0 += y0[p];
  }
  EXPECT_LT(std::hypot(cx - cx0, cy - cy0) / x0.size(), 1e-3 * b.r_m);
  EXPECT_EQ(b.state.counters.bonds_broken_tension + b.state.counters.bonds_broken_shear, 0u);
}

TEST(CliffRest, ADriftingBlockIsNeverAtRest) {
  BreathingBlock b0 = breathing_block(0.0);
  // Drift: 4 radii per window, beyond move_m = 1 radius.
  BreathingBlock b = breathing_block(4.0 * b0.r_m / b0.rest.window_s);
  b.rest.max_follow_s = 6.0 * b.rest.window_s;  // 24 radii of travel, inside the domain
  const RestOutcome o = follow_to_rest(b.scene, b.state, b.rest);
  EXPECT_FALSE(o.rested);
  EXPECT_EQ(o.quiet_steps, 0u);
  EXPECT_GT(o.window_move_m, 3.0 * b.r_m);
  EXPECT_NE(o.reason.find("still moving"), std::string::npos) << o.reason;
}

// weathering.onset_energy = "bonded": one crest disc detached (its bonds broken) and put
// H / 2 above the middle of the front ground, at rest. Watching every disc's kinetic energy
// (the paper's) the first trial below the bonding cohesion already "fails" (the disc falls):
// a bogus first failure at the bonding cohesion's 0.9; watching the cliff body's (bonded discs
// above the ground), that trial stands and the first failure comes at a lower cohesion, with
// a block of discs moving. (Not at the undisturbed cliff's 0.737: measured 0.978, the cliff
// having lost its crest disc and taken the impact's waves.)
TEST(Cliff, OnsetOnTheBondedDiscsIgnoresADetachedDiscFalling) {
  const Prepared& p = prepared();
  ASSERT_EQ(p.results.size(), p.scene.stages.size());
  const CliffDerived d = derive(p.spec);
  State s = p.final;
  // The crest disc: the highest centre within 2 r_max of the face.
  std::uint32_t crest = 0;
  for (std::uint32_t q = 0; q < s.particles.size(); ++q) {
    if (s.particles.x_m[q] > d.x_face_m + 2.0 * d.r_max_m) continue;
    if (s.particles.y_m[q] > s.particles.y_m[crest] || s.particles.x_m[crest] > d.x_face_m + 2.0 * d.r_max_m) crest = q;
  }
  for (std::uint32_t c = 0; c < s.contacts.size(); ++c) {
    if (s.contacts.i[c] == crest || s.contacts.j[c] == crest) s.contacts.bond[c] = static_cast<std::uint8_t>(BondState::broken_tension);
  }
  s.particles.x_m[crest] = d.x_face_m - 0.5 * p.spec.height_m;
  s.particles.y_m[crest] = d.y_ground_m + 0.5 * p.spec.height_m;
  s.particles.vx_m_per_s[crest] = s.particles.vy_m_per_s[crest] = 0.0;
  WeatheringSpec all;
  const FirstFailure bogus = weather_to_first_failure(p.spec, p.scene, s, all);
  ASSERT_TRUE(bogus.found) << bogus.message;
  EXPECT_EQ(bogus.lowering_steps, 1u) << bogus.message;  // the first trial "failed"
  WeatheringSpec bonded = all;
  bonded.onset_bonded_only = true;
  const FirstFailure real = weather_to_first_failure(p.spec, p.scene, s, bonded);
  const FirstFailure undisturbed = weather_to_first_failure(p.spec, p.scene, p.final, bonded);
  ASSERT_TRUE(real.found) << real.message;
  ASSERT_TRUE(undisturbed.found) << undisturbed.message;
  std::printf("bogus %.4f, bonded %.4f, undisturbed %.4f (c/(gamma H))\n", bogus.c_over_gammaH, real.c_over_gammaH,
              undisturbed.c_over_gammaH);
  EXPECT_GT(real.lowering_steps, 1u) << real.message;  // the first trial stood
  EXPECT_LT(real.c_over_gammaH, 0.9 * bogus.c_over_gammaH);
  EXPECT_GE(real.c_over_gammaH, undisturbed.c_over_gammaH);
  EXPECT_GT(real.moving_particles, 10u);
}
