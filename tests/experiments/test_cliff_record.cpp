// The records of a cliff run (dem/experiments/src/cliff_record.cpp): cliff.json and the
// weathering's progress file read back as written, every field bit for bit (every optional
// part present, numbers that need all 17 digits, a NaN); a file of another schema version is
// refused naming the version and the file; a file written before the schema key is read as
// version 1; a missing or mistyped key is refused naming it.
#include "demla/experiments/cliff_record.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>

#include "demla_test/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using namespace demla::dem;

// A value for each field, none of them a default, most needing 17 significant digits.
CliffRecord full_record() {
  double x = 0.1;
  const auto next = [&x] { return x = x * 1.0000001 + 1.0 / 3.0; };
  CliffRecord r;
  r.cliff = "cliff-uniform-small";
  r.lambda = next(), r.height_m = next(), r.unit_weight_kN_m3 = next(), r.phi_deg = next();
  r.calibration = "/data/calibration/demla.txt";
  r.tan_phi_mu = next(), r.density_kg_per_m3 = next();
  r.radii_m = {next(), next()};
  r.first_failure_cohesion_kPa = next(), r.first_failure_c_mu_N_per_m = next(), r.bond_c_mu_N_per_m = next();
  r.withdraw_speed_m_per_s = next(), r.withdraw_speed_over_wave_speed = next();
  r.complete = true;
  r.particles = 1894;
  r.porosity = next();
  r.run_file = "out/cliff-uniform-small.restart-1.h5";
  r.step = (std::uint64_t{1} << 40) + 3;
  r.time_s = next();
  r.stages = {{"expand 1/19", 0, 50, "equilibrium"}, {"rest", 50, std::nullopt, std::nullopt}};
  r.bonds_intact = 5123, r.bonds_broken_tension = 17;
  r.kinetic_energy_over_MgH = next();
  r.geostatic = CliffGeostaticEntry{{next(), next()}, next(), next(), next(), {{next(), next(), next(), next(), next()}}};
  r.slope_angle_deg = next();
  r.wall_time_s = next(), r.wall_time_this_invocation_s = next();
  r.invocations = 3;
  for (int k = 1; k <= 2; ++k) {
    CliffFailureEntry f;
    f.index = k;
    f.c_over_gammaH = next(), f.c_fail_over_gammaH = next(), f.c_stand_N_per_m = next(), f.c_fail_N_per_m = next();
    f.tolerance_rel = next(), f.cohesion_kPa = next();
    f.L_over_H = next(), f.crest_at_rest_over_H = next(), f.L_onset_over_H = next();
    f.moving_particles = 40u + k, f.removed_particles = 60u + k, f.particles_at_rest = 1800u + k;
    f.surface_slope_at_rest_deg = next();
    f.surface_slope_points = 5;
    f.onset_step = 1000u + k, f.rest_step = 2000u + k, f.follow_steps = 300u + k, f.quiet_steps = 50u + k;
    f.quiet_move_over_r_max = next();
    f.rest_by = "quiet phase";
    f.lowering_steps = 7, f.bisections = 6;
    f.step_fraction = next(), f.wall_time_bracket_s = next(), f.wall_time_follow_s = next();
    r.failures.push_back(f);
  }
  CliffWeatheringEntry w;
  w.erosion = "none";
  w.failures_requested = 2;
  w.stop = "2 failures, as asked";
  w.dem_steps = 123456;
  w.wall_time_s = next();
  w.snapshots = "out/cliff-uniform-small.weathering.h5";
  w.resumed_after_failure = 1;
  w.erosion_distance_over_r_max = next(), w.erosion_min_distance_over_H = next(), w.erosion_distance_m = next();
  w.onset_ke_ratio = next();
  w.onset_energy = "bonded";
  w.step_fraction = next(), w.settle_crossings = next(), w.tolerance_rel = next();
  w.min_follow_crossings = next(), w.max_follow_crossings = next(), w.rest_ke_fraction = next();
  w.rest_window_crossings = next(), w.rest_move_over_r_max = next(), w.rest_damping = next(), w.max_quiet_crossings = next();
  w.figures = {"failure-1-onset.png", "sequence.png"};
  w.debris_slope_deg = next();
  r.weathering = w;
  r.limit_analysis = CliffLaEntry{{{1, next(), next(), false}, {2, next(), next(), true}}, "3 failures"};
  return r;
}

fs::path write_text(const std::string& name, const std::string& text) {
  const fs::path p = demla::test::scratch_dir("cliff_record", name) / "cliff.json";
  std::ofstream(p) << text;
  return p;
}

// The message of what `fn` throws (empty when it does not throw).
template <class Fn> std::string thrown(Fn&& fn) {
  try {
    fn();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return {};
}

}  // namespace

TEST(CliffRecord, WrittenThenReadIsTheSameRecord) {
  const CliffRecord r = full_record();
  const fs::path file = demla::test::scratch_dir("cliff_record", "round-trip") / "cliff.json";
  write_cliff_record(file, r);
  EXPECT_EQ(read_cliff_record(file), r);
  // The optional parts absent (a preparation stopped early, no weathering) stay absent.
  CliffRecord bare = r;
  bare.geostatic.reset();
  bare.slope_angle_deg.reset();
  bare.weathering.reset();
  bare.limit_analysis.reset();
  bare.failures.clear();
  const CliffRecord back = parse_cliff_record(cliff_record_text(bare), "bare");
  EXPECT_EQ(back, bare);
  EXPECT_FALSE(back.geostatic || back.weathering || back.limit_analysis);
  // A NaN (written as null) reads back as a NaN.
  CliffRecord nan = r;
  nan.kinetic_energy_over_MgH = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isnan(parse_cliff_record(cliff_record_text(nan), "nan").kinetic_energy_over_MgH));
  // The text names its schema.
  EXPECT_NE(cliff_record_text(r).find("\"schema\": \"demla.cliff/1\""), std::string::npos);
}

TEST(CliffRecord, AnotherSchemaVersionIsRefusedNamingIt) {
  std::string text = cliff_record_text(full_record());
  const std::string v1 = "\"schema\": \"demla.cliff/1\"";
  text.replace(text.find(v1), v1.size(), "\"schema\": \"demla.cliff/2\"");
  const fs::path file = write_text("v2", text);
  const std::string why = thrown([&] { read_cliff_record(file); });
  EXPECT_NE(why.find(file.string()), std::string::npos) << why;
  EXPECT_NE(why.find("demla.cliff/2"), std::string::npos) << why;
  EXPECT_NE(why.find("demla.cliff/1"), std::string::npos) << why;
}

// A record from before the schema key (and before the wall time counted the invocations) is
// version 1: read, with one invocation.
TEST(CliffRecord, RecordWithoutASchemaIsVersion1) {
  std::string text = cliff_record_text(full_record());
  for (const std::string key : {"\"schema\": \"demla.cliff/1\",", "\"invocations\": 3,"}) {
    ASSERT_NE(text.find(key), std::string::npos) << key;
    text.erase(text.find(key), key.size());
  }
  const CliffRecord r = parse_cliff_record(text, "old");
  EXPECT_EQ(r.invocations, 1);
  CliffRecord want = full_record();
  want.invocations = 1;
  EXPECT_EQ(r, want);
}

TEST(CliffRecord, MissingOrMistypedKeyIsRefusedNamingIt) {
  const std::string text = cliff_record_text(full_record());
  std::string no_rest = text;
  const std::string rest = "\"rest_step\": 2002,";
  ASSERT_NE(no_rest.find(rest), std::string::npos);
  no_rest.erase(no_rest.find(rest), rest.size());
  std::string why = thrown([&] { parse_cliff_record(no_rest, "here.json"); });
  EXPECT_NE(why.find("here.json"), std::string::npos) << why;
  EXPECT_NE(why.find("'failures[1].rest_step'"), std::string::npos) << why;
  std::string text_lambda = text;
  const std::string complete = "\"complete\": true";
  text_lambda.replace(text_lambda.find(complete), complete.size(), "\"complete\": \"yes\"");
  why = thrown([&] { parse_cliff_record(text_lambda, "here.json"); });
  EXPECT_NE(why.find("'complete'"), std::string::npos) << why;
  EXPECT_NE(thrown([&] { parse_cliff_record("{not json", "here.json"); }).find("here.json"), std::string::npos);
}

TEST(WeatheringProgress, WrittenThenReadIsTheSameAndAnotherSchemaIsRefused) {
  WeatheringProgress p;
  p.key = "0123abcd";
  SuccessiveFailure f;
  f.index = 1;
  f.c_stand_N_per_m = 1.0 / 3.0, f.c_fail_N_per_m = 2.0 / 7.0, f.c_stand_Pa = 1.0e4 / 3.0, f.c_fail_Pa = 1.0e4 / 7.0;
  f.c_over_gammaH = 0.1 + 0.2, f.c_fail_over_gammaH = 0.3 / 1.1, f.L_over_H = 0.4 / 1.3, f.crest_at_rest_over_H = 0.7 / 1.9;
  f.L_onset_over_H = 0.11 / 0.7, f.moving_particles = 40, f.lowering_steps = 7, f.bisections = 6, f.removed_particles = 9;
  f.particles_at_rest = 1800, f.debris_slope_deg = 33.0 + 1.0 / 9.0, f.debris_slope_points = 4, f.onset_step = 101;
  f.rest_step = 202, f.follow_steps = 303, f.quiet_steps = 44, f.quiet_move_over_r_max = 0.015 / 1.7;
  f.rest_by = "kinetic energy", f.seconds_bracket = 1.0 / 17.0, f.seconds_follow = 2.0 / 19.0;
  p.failures = {f};
  p.c_stand_N_per_m = 5.0 / 11.0;
  p.lowering = WeatheringLowering{2, 3};
  p.checkpoint_step = 999;
  p.checkpoint_file = "out/x.weathering.h5";
  p.wall_time_total_s = 12.0 / 13.0;
  p.invocations = 2;
  const WeatheringProgress back = parse_weathering_progress(weathering_progress_text(p), "p");
  EXPECT_EQ(back.key, p.key);
  EXPECT_EQ(back.failures, p.failures);
  EXPECT_EQ(back.c_stand_N_per_m, p.c_stand_N_per_m);
  EXPECT_EQ(back.lowering, p.lowering);
  EXPECT_EQ(back.checkpoint_step, p.checkpoint_step);
  EXPECT_EQ(back.checkpoint_file, p.checkpoint_file);
  EXPECT_EQ(back.wall_time_total_s, p.wall_time_total_s);
  EXPECT_EQ(back.invocations, p.invocations);
  std::string text = weathering_progress_text(p);
  const std::string v1 = "\"demla.cliff-weathering/1\"";
  text.replace(text.find(v1), v1.size(), "\"demla.cliff-weathering/7\"");
  EXPECT_NE(thrown([&] { parse_weathering_progress(text, "p.json"); }).find("demla.cliff-weathering/7"), std::string::npos);
}

// The contact cohesions' keys are *_c_mu_N_per_m; a record of the version before
// (first_failure_c_cont_N, bond_cohesion_N) reads the same.
TEST(CliffRecord, ARecordWithTheOldCohesionKeysReadsTheSame) {
  std::string text = cliff_record_text(full_record());
  for (const auto& [now, old] : {std::pair<std::string, std::string>{"\"first_failure_c_mu_N_per_m\"", "\"first_failure_c_cont_N\""},
                                 {"\"bond_c_mu_N_per_m\"", "\"bond_cohesion_N\""}}) {
    ASSERT_NE(text.find(now), std::string::npos) << now;
    text.replace(text.find(now), now.size(), old);
  }
  EXPECT_EQ(parse_cliff_record(text, "old"), full_record());
}

// The weathering fronts' entry (a run of weathering.policy = "fronts"): every field back bit
// for bit, its events and retreat series included; a record without it reads without it.
TEST(CliffRecord, FrontsEntryWrittenThenReadIsTheSame) {
  double x = 0.2;
  const auto next = [&x] { return x = x * 1.0000001 + 1.0 / 7.0; };
  CliffRecord r = full_record();
  r.failures.clear();
  r.weathering.reset();
  r.limit_analysis.reset();
  CliffFrontsEntry f;
  f.c_ini_kPa = next(), f.vx_m_per_yr = next(), f.vy_m_per_yr = next(), f.vD_per_yr = next();
  f.delta_x_m = next(), f.delta_y_m = next(), f.time_scale_C = next();
  f.update_every_steps = 50, f.max_years = next(), f.max_events = 200;
  f.series_every_years = next(), f.wedge_min_area_over_H2 = next(), f.c_ini_mu_N_per_m = next();
  f.erosion = "none", f.onset_energy = "all", f.onset_ke_ratio = next();
  f.fully_weathered_yr = next(), f.time_yr = next();
  f.stop = "fully_weathered", f.stop_message = "fully weathered at 58.8 yr";
  f.dem_steps = 195300, f.weathering_steps = 56000, f.follow_steps = 139300, f.cohesion_updates = 1120;
  f.wall_time_s = next();
  f.snapshots = "out/cliff-nonuniform-small.weathering.h5";
  f.figures = {"fronts-event-1-onset.png", "retreat.png"};
  for (int k = 1; k <= 2; ++k) {
    CliffFrontsEventEntry e;
    e.index = k;
    e.time_yr = next(), e.L_over_H = next(), e.L_surface_over_H = next();
    e.kind = k == 1 ? "scratch" : "wedge";
    e.detached_area_over_H2 = next(), e.detached_mass_kg_per_m = next();
    e.moved_particles = 5u + k, e.bonded_fraction = next(), e.largest_cluster_area_over_H2 = next();
    e.largest_cluster_discs = 2u + k, e.removed_particles = 0, e.particles_at_rest = 1894, e.bonds_holding_at_rest = 3000u + k;
    e.onset_step = 112300u + k, e.rest_step = 119400u + k, e.onset_time_s = next(), e.rest_time_s = next();
    e.follow_steps = 7000, e.quiet_steps = 100, e.rest_by = "quiet phase", e.wall_time_follow_s = next();
    f.events.push_back(e);
  }
  f.series = {{0.0, next(), next(), 108550}, {next(), next(), next(), 112300}};
  r.fronts = f;
  EXPECT_EQ(parse_cliff_record(cliff_record_text(r), "fronts"), r);
  // Never fully weathered (a zero speed): written as null, read as NaN.
  CliffRecord never = r;
  never.fronts->fully_weathered_yr = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isnan(parse_cliff_record(cliff_record_text(never), "never").fronts->fully_weathered_yr));
  EXPECT_FALSE(parse_cliff_record(cliff_record_text(full_record()), "uniform").fronts);
}

// A record of the earlier kind rule (no kind_rule: the remnant test came first) is re-judged
// from its measures with the fresh-part rule, the crest before each event being the previous
// event's crest at rest (the first: the face): event 2, a new block carrying more old debris
// (0.6) than fresh material, was a remnant and is a failure (fresh 0.04 H^2 >= 0.01, the crest
// 0.2 H back); event 3, mostly debris and the crest still, stays a remnant; event 4, a small
// fresh slide, stays a slip. An entry judged by the rule is left alone.
TEST(CliffRecord, EventsOfTheEarlierKindRuleAreRejudgedFromTheirMeasures) {
  auto entry = [](const char* kind, double area, double rf, double L) {
    CliffFailureEntry e;
    e.kind = kind;
    e.detached_area_over_H2 = area;
    e.remnant_fraction = rf;
    e.L_over_H = L;
    return e;
  };
  std::vector<CliffFailureEntry> f = {entry("failure", 0.05, 0.0, 0.3), entry("remnant", 0.1, 0.6, 0.5),
                                      entry("remnant", 0.02, 0.9, 0.5), entry("slip", 0.005, 0.0, 0.52)};
  const EventKindRule rule{0.01, 0.5};
  const KindRejudging r = rejudge_event_kinds(f, 0.01, rule);
  EXPECT_EQ(r.rejudged, 4);
  EXPECT_EQ(r.changed, 1);
  EXPECT_EQ(f[0].kind, "failure");
  EXPECT_EQ(f[1].kind, "failure");
  EXPECT_EQ(f[2].kind, "remnant");
  EXPECT_EQ(f[3].kind, "slip");
  for (const CliffFailureEntry& e : f) EXPECT_EQ(e.kind_rule, std::string(kEventKindRule) + " (re-judged)");
  EXPECT_DOUBLE_EQ(f[1].crest_before_over_H, 0.3);
  // Judged by the rule already: untouched, its own crest before used by nobody.
  std::vector<CliffFailureEntry> g = {entry("remnant", 0.1, 0.6, 0.5)};
  g[0].kind_rule = kEventKindRule;
  EXPECT_EQ(rejudge_event_kinds(g, 0.01, rule).rejudged, 0);
  EXPECT_EQ(g[0].kind, "remnant");
}

// The fronts' progress file: written then read is the same, its doubles to the last bit (a
// resume continues bit for bit from them); another schema is refused naming it.
TEST(FrontsProgress, WrittenThenReadIsTheSameAndAnotherSchemaIsRefused) {
  FrontsProgress p;
  p.key = "abc";
  FrontsEvent e;
  e.index = 1;
  e.time_yr = 3.9612345678901234;
  e.kind = "scratch";
  e.left_in_place_ids = {4, 17, 1893};
  e.rest_by = "quiet";
  e.onset_step = 120000;
  e.seconds = 0.25;
  p.at.events = {e};
  p.at.series = {{0.0, 0.0, 0.0, 108550}, {3.9612345678901234, 0.021, 0.0213, 125000}};
  p.at.time_yr = 3.9612345678901234;
  p.at.next_series_yr = 4.5;
  p.at.cohesion_updates = 321;
  p.checkpoint_step = 125000;
  p.checkpoint_file = "/x/y.weathering.h5";
  p.wall_time_total_s = 12.5;
  p.invocations = 2;
  EXPECT_EQ(parse_fronts_progress(fronts_progress_text(p), "p"), p);
  std::string other = fronts_progress_text(p);
  other.replace(other.find("demla.cliff-fronts/1"), 20, "demla.cliff-fronts/9");
  EXPECT_THROW((void)parse_fronts_progress(other, "p"), std::runtime_error);
}
