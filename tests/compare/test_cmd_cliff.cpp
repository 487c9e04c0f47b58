// `demla cliff` (compare/app/cmd_cliff.cpp) on the small cliff: the preparation runs as the
// built binary, its JSON says what the run file holds, and a run stopped (--stop-at-step) or
// killed (SIGKILL) and continued with --resume ends in the same state as the uninterrupted
// run, bit for bit (the runs compared all stop at step 60 000, inside the expansion, so that
// each test takes seconds). ctest runs each test in a process of its own, in parallel: every
// test works in folders named by its process id.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "demla/experiments/cliff.hpp"
#include "demla/experiments/cliff_record.hpp"
#include "demla/dem/output.hpp"
#include "demla/dem/state.hpp"
#include "demla_test/cli.hpp"
#include "demla_test/scratch.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using demla::test::run_demla;
using nlohmann::json;

const std::string kSmall = DEMLA_SOURCE_DIR "/data/scenes/cliff-uniform-small.toml";
const std::string kName = "cliff-uniform-small";

// A scratch folder of this process (ctest runs tests in parallel processes).
fs::path own_dir(const std::string& name) {
  const fs::path d = demla::test::scratch_dir("cmd_cliff", name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

// The uninterrupted run up to step 60 000 (the reference of the resume tests).
fs::path reference_run() {
  const fs::path d = own_dir("reference");
  const auto r = run_demla({"cliff", kSmall, "--out", d.string(), "--stop-at-step", "60000", "--quiet"});
  EXPECT_EQ(r.code, 0) << r.err;
  return d;
}

// The last checkpoint of a run file.
demla::dem::State final_state(const fs::path& h5) {
  demla::dem::Scene sc;
  return demla::dem::load_checkpoint(h5, sc);
}

// Every primary array and scalar of two states equal bit for bit.
void expect_same_state(const demla::dem::State& a, const demla::dem::State& b) {
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.time_s, b.time_s);
  EXPECT_EQ(a.dt_s, b.dt_s);
  EXPECT_EQ(a.particles.x_m, b.particles.x_m);
  EXPECT_EQ(a.particles.y_m, b.particles.y_m);
  EXPECT_EQ(a.particles.vx_m_per_s, b.particles.vx_m_per_s);
  EXPECT_EQ(a.particles.vy_m_per_s, b.particles.vy_m_per_s);
  EXPECT_EQ(a.particles.fx_N, b.particles.fx_N);
  EXPECT_EQ(a.particles.radius_m, b.particles.radius_m);
  EXPECT_EQ(a.particles.id, b.particles.id);
  EXPECT_EQ(a.contacts.i, b.contacts.i);
  EXPECT_EQ(a.contacts.j, b.contacts.j);
  EXPECT_EQ(a.contacts.fs_N, b.contacts.fs_N);
  EXPECT_EQ(a.contacts.bond, b.contacts.bond);
  EXPECT_EQ(a.contacts.c_mu_N_per_m, b.contacts.c_mu_N_per_m);
  ASSERT_EQ(a.walls.size(), b.walls.size());
  for (std::size_t w = 0; w < a.walls.size(); ++w) {
    EXPECT_EQ(a.walls[w].p0_m.x, b.walls[w].p0_m.x);
    EXPECT_EQ(a.walls[w].p0_m.y, b.walls[w].p0_m.y);
  }
  EXPECT_EQ(a.counters.bonds_broken_tension, b.counters.bonds_broken_tension);
}

}  // namespace

// The whole preparation: exit 0, the JSON's keys (particles, wall_time_s, lambda, failures,
// the stages with their steps, the geostatic check) agree with the run file and the
// geostatic check passes; cliff.json holds the same object.
TEST(CliffCommand, PreparesTheSmallCliffAndSaysWhatItDid) {
  const fs::path dir = own_dir("full");
  const auto run = run_demla({"cliff", kSmall, "--out", dir.string(), "--json", "--failures", "0"});
  ASSERT_EQ(run.code, 0) << run.err;
  const json j = json::parse(demla::test::slurp(dir / "cliff.json"));
  EXPECT_EQ(json::parse(run.out), j);
  EXPECT_TRUE(j["complete"].get<bool>());
  EXPECT_EQ(j["lambda"].get<double>(), 400.0);
  EXPECT_TRUE(j["failures"].is_array());
  EXPECT_TRUE(j["failures"].empty());
  EXPECT_GT(j["wall_time_s"].get<double>(), 0.0);
  EXPECT_EQ(j["invocations"].get<int>(), 1);
  EXPECT_EQ(j["wall_time_s"].get<double>(), j["wall_time_this_invocation_s"].get<double>());
  EXPECT_TRUE(j.contains("calibration"));
  const demla::dem::State s = final_state(dir / (kName + ".h5"));
  EXPECT_EQ(j["particles"].get<std::uint32_t>(), s.particles.size());
  EXPECT_EQ(j["step"].get<std::uint64_t>(), s.step);
  // One entry per stage; their steps add up to the run's.
  ASSERT_EQ(j["stages"].size(), 25u);
  std::uint64_t steps = 0;
  for (const json& st : j["stages"]) steps += st["steps"].get<std::uint64_t>();
  EXPECT_EQ(steps, s.step);
  EXPECT_EQ(j["stages"].back()["name"], "rest");
  const auto records = demla::dem::read_stage_records(dir / (kName + ".h5"));
  ASSERT_EQ(records.size(), 25u);
  EXPECT_EQ(*records.back().end_step, s.step);
  EXPECT_LT(j["geostatic"]["max_abs_rel_error"].get<double>(), 0.10);
  EXPECT_EQ(j["geostatic"]["bands"].size(), 6u);
  EXPECT_TRUE(fs::exists(dir / (kName + ".xmf")));
  // A second run into the same folder is refused (the first is kept) and names --resume.
  const auto again = run_demla({"cliff", kSmall, "--out", dir.string()});
  EXPECT_EQ(again.code, 2);
  EXPECT_NE(again.err.find("--resume"), std::string::npos) << again.err;

  // --failures 2 on the prepared run (--resume: nothing is left to prepare; the weathering
  // runs from its last checkpoint): two failures with the keys the issue names, each onset
  // bracketed to 1 % of c, c falling and L growing (strong erosion, the default); a snapshot
  // and a checkpoint at each onset and rest in <name>.weathering.h5 (+ .xmf); the figures
  // (when gnuplot renders them) and their scripts; the limit-analysis sequence beside.
  const auto ff = run_demla({"cliff", kSmall, "--out", dir.string(), "--resume", "--failures", "2", "--json"});
  ASSERT_EQ(ff.code, 0) << ff.err;
  const json jf = json::parse(ff.out);
  ASSERT_EQ(jf["failures"].size(), 2u) << jf["weathering"].dump();
  for (const json& f : jf["failures"]) {
    for (const char* k : {"c_over_gammaH", "L_over_H", "cohesion_kPa", "moving_particles", "onset_bracket"}) {
      EXPECT_TRUE(f.contains(k)) << k;
    }
    const double lo = f["onset_bracket"]["c_mu_N_per_m"][0].get<double>(), hi = f["onset_bracket"]["c_mu_N_per_m"][1].get<double>();
    EXPECT_LT(lo, hi);
    EXPECT_LE(hi - lo, 0.01 * hi);
    EXPECT_EQ(f["c_over_gammaH"].get<double>(), f["onset_bracket"]["c_over_gammaH"][1].get<double>());
  }
  EXPECT_LT(jf["failures"][1]["c_over_gammaH"].get<double>(), jf["failures"][0]["c_over_gammaH"].get<double>());
  EXPECT_GT(jf["failures"][1]["L_over_H"].get<double>(), jf["failures"][0]["L_over_H"].get<double>());
  EXPECT_EQ(jf["weathering"]["erosion"], "strong");
  EXPECT_GT(jf["failures"][0]["removed_particles"].get<unsigned>(), 0u);
  const fs::path wh5 = dir / (kName + ".weathering.h5");
  EXPECT_EQ(demla::dem::list_checkpoints(wh5).size(), 4u);
  EXPECT_TRUE(fs::exists(dir / (kName + ".weathering.xmf")));
  // The figures' scripts and data in DIR/gnuplot, the PNG and SVG in DIR.
  for (const char* f : {"failure-1-onset.gp", "failure-1-rest.gp", "failure-2-onset.gp", "sequence.gp"}) {
    EXPECT_TRUE(fs::exists(dir / "gnuplot" / f)) << f;
    EXPECT_FALSE(fs::exists(dir / f)) << f;
  }
  for (const json& f : jf["weathering"]["figures"]) EXPECT_TRUE(fs::exists(dir / f.get<std::string>())) << f;
  // The arrows at a fixed speed (compare::velocity_arrows: the rest test's limit is 2 r_max),
  // said in the key: at rest they are short and few (measured: the fastest disc at rest moves
  // at 0.15 of that speed), at onset not.
  {
    const demla::dem::CliffSpec spec = demla::dem::load_cliff_spec(kSmall);
    const double r_max = spec.lambda * spec.r_max_m;
    const auto arrows = [&](const std::string& fig) {
      std::vector<double> out;
      std::ifstream in(dir / "gnuplot" / (fig + "_arrows.dat"));
      for (std::string line; std::getline(in, line);) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream ls(line);
        double x, y, dx, dy;
        ls >> x >> y >> dx >> dy;
        out.push_back(std::hypot(dx, dy));
      }
      return out;
    };
    const std::vector<double> rest = arrows("failure-1-rest"), onset = arrows("failure-1-onset");
    EXPECT_LT(rest.size(), jf["failures"][0]["particles_at_rest"].get<std::size_t>() / 10);
    for (const double l : rest) EXPECT_LT(l, r_max);
    ASSERT_FALSE(onset.empty());
    EXPECT_GT(*std::max_element(onset.begin(), onset.end()), r_max);
    EXPECT_NE(demla::test::slurp(dir / "gnuplot" / "failure-1-rest.gp").find(" m/s"), std::string::npos);
  }
  // Its progress: each failure of how many, and the time left.
  EXPECT_NE(ff.err.find("failure 1 of 2 at rest"), std::string::npos) << ff.err;
  EXPECT_NE(ff.err.find("ETA"), std::string::npos) << ff.err;
  ASSERT_GE(jf["limit_analysis"]["failures"].size(), 2u);
  EXPECT_NEAR(jf["limit_analysis"]["failures"][0]["c_over_gammaH"].get<double>(), 0.1377, 5e-4);
  EXPECT_NEAR(jf["limit_analysis"]["failures"][0]["L_over_H"].get<double>(), 0.462, 2e-3);
  EXPECT_EQ(jf["stages"], j["stages"]);  // the preparation was not redone
  // The run's wall time is the preparation's invocation plus this one.
  EXPECT_EQ(jf["invocations"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(jf["wall_time_s"].get<double>(), j["wall_time_s"].get<double>() + jf["wall_time_this_invocation_s"].get<double>());

  // --resume --failures 3: the weathering goes on after failure 2 from its rest checkpoint
  // (the progress file <name>.weathering.json), into <name>.weathering.restart-1.h5; failures
  // 1 and 2 are the earlier run's records, failure 3 and the final state are those of an
  // uninterrupted three-failure sequence from the same prepared state (weather_successive
  // here), bit for bit.
  // First stopped inside failure 3's bracket, as a kill after its 4th trial would
  // (--stop-after-trials, exit 130, the run file left .tmp), with a checkpoint after each
  // lowering step that stood (--lowering-checkpoint-s 0): the progress file then says where
  // the bracket stands, and the resume goes on from there, into restart-2 (the 1st is the
  // stopped run's), with the same failure 3 as the uninterrupted sequence.
  ASSERT_TRUE(fs::exists(dir / (kName + ".weathering.json")));
  double s3_wall_s = 0.0;
  const auto s3 = run_demla({"cliff", kSmall, "--out", dir.string(), "--resume", "--failures", "3", "--stop-after-trials",
                             "4", "--lowering-checkpoint-s", "0", "--json"});
  ASSERT_EQ(s3.code, 130) << s3.err;
  EXPECT_NE(s3.err.find("resuming the weathering after failure 2"), std::string::npos) << s3.err;
  EXPECT_NE(s3.err.find("--stop-after-trials"), std::string::npos) << s3.err;
  {
    std::ifstream in(dir / (kName + ".weathering.json"));
    const json pj = json::parse(in);
    ASSERT_TRUE(pj.contains("lowering")) << pj.dump();
    EXPECT_EQ(pj["lowering"]["index"].get<int>(), 3);
    EXPECT_EQ(pj["lowering"]["lowering_steps"].get<int>(), 3);
    EXPECT_EQ(pj["failures"].size(), 2u);
    // The stopped invocation wrote no cliff.json; its time to the last checkpoint is here.
    EXPECT_EQ(pj["invocations"].get<int>(), 3);
    EXPECT_GT(pj["wall_time_total_s"].get<double>(), jf["wall_time_s"].get<double>());
    s3_wall_s = pj["wall_time_total_s"].get<double>();
  }
  const auto f3 = run_demla({"cliff", kSmall, "--out", dir.string(), "--resume", "--failures", "3", "--json"});
  ASSERT_EQ(f3.code, 0) << f3.err;
  EXPECT_NE(f3.err.find("resuming the weathering inside failure 3's bracket (after 3 lowering steps)"), std::string::npos)
      << f3.err;
  const json j3 = json::parse(f3.out);
  ASSERT_EQ(j3["failures"].size(), 3u) << j3["weathering"].dump();
  EXPECT_EQ(j3["failures"][0], jf["failures"][0]);
  EXPECT_EQ(j3["failures"][1], jf["failures"][1]);
  EXPECT_EQ(j3["weathering"]["resumed_after_failure"].get<int>(), 2);
  EXPECT_EQ(j3["invocations"].get<int>(), 4);
  EXPECT_DOUBLE_EQ(j3["wall_time_s"].get<double>(), s3_wall_s + j3["wall_time_this_invocation_s"].get<double>());
  const fs::path wh5r = dir / (kName + ".weathering.restart-2.h5");
  ASSERT_TRUE(fs::exists(wh5r));
  EXPECT_EQ(demla::dem::list_checkpoints(wh5r).size(), 2u);  // failure 3's onset and rest (default: no lowering checkpoint within 600 s)
  const demla::dem::CliffSpec spec = demla::dem::load_cliff_spec(kSmall);
  const demla::dem::Scene scene = demla::dem::cliff_scene(spec);
  demla::dem::SuccessiveSpec ws = spec.weathering;
  ws.failures = 3;
  const demla::dem::SuccessiveResult straight =
      demla::dem::weather_successive(spec, scene, final_state(dir / (kName + ".h5")), ws);
  ASSERT_EQ(straight.failures.size(), 3u) << straight.stop_message;
  const json& g3 = j3["failures"][2];
  EXPECT_EQ(g3["onset_bracket"]["c_mu_N_per_m"][0].get<double>(), straight.failures[2].c_fail_N_per_m);
  EXPECT_EQ(g3["onset_bracket"]["c_mu_N_per_m"][1].get<double>(), straight.failures[2].c_stand_N_per_m);
  EXPECT_EQ(g3["L_over_H"].get<double>(), straight.failures[2].L_over_H);
  EXPECT_EQ(g3["rest_step"].get<std::uint64_t>(), straight.failures[2].rest_step);
  EXPECT_EQ(g3["onset_step"].get<std::uint64_t>(), straight.failures[2].onset_step);
  EXPECT_EQ(g3["lowering_steps"].get<std::uint32_t>(), straight.failures[2].lowering_steps);
  EXPECT_EQ(g3["removed_particles"].get<std::uint32_t>(), straight.failures[2].removed_particles);
  expect_same_state(final_state(wh5r), straight.final_state);
}

// Stopped at step 30 000 (inside an expansion stage), then resumed to step 60 000: the same
// state as the uninterrupted run to 60 000, bit for bit, in <name>.restart-1.h5.
TEST(CliffCommand, StoppedAndResumedRunEqualsTheUninterruptedOne) {
  const fs::path ref = reference_run();
  const fs::path dir = own_dir("stopped");
  const auto first = run_demla({"cliff", kSmall, "--out", dir.string(), "--stop-at-step", "30000", "--json"});
  ASSERT_EQ(first.code, 0) << first.err;
  const json j1 = json::parse(first.out);
  EXPECT_FALSE(j1["complete"].get<bool>());
  EXPECT_EQ(j1["step"].get<std::uint64_t>(), 30000u);
  const auto second =
      run_demla({"cliff", kSmall, "--out", dir.string(), "--resume", "--stop-at-step", "60000", "--json"});
  ASSERT_EQ(second.code, 0) << second.err;
  const json j2 = json::parse(second.out);
  EXPECT_EQ(j2["step"].get<std::uint64_t>(), 60000u);
  ASSERT_TRUE(fs::exists(dir / (kName + ".restart-1.h5")));
  expect_same_state(final_state(dir / (kName + ".restart-1.h5")), final_state(ref / (kName + ".h5")));
  const json jr = json::parse(demla::test::slurp(ref / "cliff.json"));
  EXPECT_EQ(j2["stages"], jr["stages"]);
  // A resume with another lambda is refused: the file holds another cliff.
  const auto other = run_demla({"cliff", kSmall, "--out", dir.string(), "--resume", "--lambda", "500"});
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.err.find("another cliff"), std::string::npos) << other.err;
}

// Killed by SIGKILL part-way (its <name>.h5.tmp holds the checkpoints flushed so far), then
// resumed to step 60 000: again the uninterrupted run's state, bit for bit.
TEST(CliffCommand, KilledRunResumesBitForBit) {
  const fs::path ref = reference_run();
  const fs::path dir = own_dir("killed");
  fs::create_directories(dir);
  const std::string out = dir.string();
  std::vector<std::string> args = {DEMLA_BINARY, "--quiet", "cliff", kSmall, "--out", out, "--stop-at-step", "60000"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, DEMLA_BINARY, nullptr, nullptr, argv.data(), environ), 0);
  // Kill it once its file holds a few checkpoints (every 5000 steps; about 80 kB per 1000
  // steps of series, snapshots and checkpoints).
  const fs::path tmp = dir / (kName + ".h5.tmp");
  const auto t0 = std::chrono::steady_clock::now();
  bool killed = false;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) break;  // finished before: nothing to kill
    std::error_code ec;
    if (fs::exists(tmp, ec) && fs::file_size(tmp, ec) > 1'500'000) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      killed = WIFSIGNALED(status);
      break;
    }
  }
  ASSERT_TRUE(killed) << "the run was not killed part-way";
  ASSERT_TRUE(fs::exists(tmp));
  const auto resumed = run_demla({"cliff", kSmall, "--out", out, "--resume", "--stop-at-step", "60000", "--json"});
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("resuming"), std::string::npos) << resumed.err;
  EXPECT_EQ(json::parse(resumed.out)["step"].get<std::uint64_t>(), 60000u);
  expect_same_state(final_state(dir / (kName + ".restart-1.h5")), final_state(ref / (kName + ".h5")));
}

// --lambda overrides the file (a quarter of the discs at twice the radii); bad values are
// refused with exit 2.
TEST(CliffCommand, LambdaOptionAndRefusals) {
  const fs::path dir = own_dir("lambda");
  const auto r = run_demla({"cliff", kSmall, "--out", dir.string(), "--lambda", "800", "--stop-at-step", "1", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["lambda"].get<double>(), 800.0);
  EXPECT_NEAR(j["particles"].get<double>(), 1894.0 / 4.0, 0.1 * 1894.0 / 4.0);
  EXPECT_EQ(run_demla({"cliff", kSmall, "--lambda", "0"}).code, 2);
  EXPECT_EQ(run_demla({"cliff", kSmall, "--lambda", "abc"}).code, 2);
}


// --erosion none: the debris is kept (no disc removed) and, after the second failure, lies as a
// slope at phi = 34 deg within 6 deg (the paper: 34 deg; the tolerance and its reasons as in
// Cliff.CohesionlessCliffCollapsesToASlopeNearPhi: one coarse heap's angle over a few strips
// of 2 r_max scatters by a few degrees). With the repository's calibration (tan(phi_mu) from
// demla's own laws). Measured: 34.4 deg (32.6 after the first failure).
TEST(CliffCommand, NoErosionKeepsTheDebrisAtASlopeNearPhi) {
  const fs::path dir = own_dir("no-erosion");
  const auto r = run_demla({"cliff", kSmall, "--out", dir.string(), "--failures", "2", "--erosion", "none", "--no-figures", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["failures"].size(), 2u) << j["weathering"].dump();
  EXPECT_EQ(j["weathering"]["erosion"], "none");
  for (const json& f : j["failures"]) EXPECT_EQ(f["removed_particles"].get<unsigned>(), 0u);
  EXPECT_EQ(j["failures"][1]["particles_at_rest"].get<std::uint32_t>(), j["particles"].get<std::uint32_t>());
  EXPECT_GE(j["failures"][1]["surface_slope_points"].get<unsigned>(), 4u);
  EXPECT_NEAR(j["weathering"]["debris_slope_deg"].get<double>(), 34.0, 6.0);
  EXPECT_LT(j["failures"][1]["c_over_gammaH"].get<double>(), j["failures"][0]["c_over_gammaH"].get<double>());
}

// The weathering fronts' small scene for its first 8 years: exit 0, the record's "fronts" with
// its events (scratch from the sharp transition) and series, no uniform failures, the
// weathering file written; cliff.json reads back as the JSON printed.
TEST(CliffCommand, FrontsSceneRecordsEventsInYears) {
  const fs::path dir = own_dir("fronts");
  const std::string scene = DEMLA_SOURCE_DIR "/data/scenes/cliff-nonuniform-small.toml";
  const auto r = run_demla({"cliff", scene, "--out", dir.string(), "--no-figures", "--json", "--set", "fronts.max_years=8"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_TRUE(j["failures"].empty());
  EXPECT_FALSE(j.contains("weathering"));
  const json& f = j["fronts"];
  EXPECT_EQ(f["stop"], "max_years") << f["stop_message"];
  EXPECT_GE(f["time_yr"].get<double>(), 8.0);
  EXPECT_DOUBLE_EQ(f["c_ini_kPa"].get<double>(), 500.0);
  ASSERT_FALSE(f["events"].empty());
  for (const json& e : f["events"]) {
    EXPECT_GT(e["time_yr"].get<double>(), 1.0);
    EXPECT_LE(e["time_yr"].get<double>(), f["time_yr"].get<double>());
    EXPECT_EQ(e["kind"], "scratch");
  }
  EXPECT_GT(f["series"].size(), f["events"].size());
  EXPECT_TRUE(fs::exists(f["snapshots"].get<std::string>()));
  EXPECT_NE(r.err.find("weathering fronts"), std::string::npos);
  EXPECT_EQ(demla::dem::read_cliff_record(dir / "cliff.json"), demla::dem::parse_cliff_record(r.out, "stdout"));
}

// A fronts run to 8 years, resumed with max_years 12 (`--resume --set fronts.max_years=12`),
// continues from its last event's rest (the progress file <name>.fronts.json) and ends as one
// run straight to 12 years: the same events (their wall times aside), series, time reached
// and final state, bit for bit. Another fronts setting is not resumed, and says why.
TEST(CliffCommand, FrontsRunResumedFromItsLastRestEqualsTheStraightOne) {
  const std::string scene = DEMLA_SOURCE_DIR "/data/scenes/cliff-nonuniform-small.toml";
  const fs::path dir = own_dir("fronts-resume"), straight = own_dir("fronts-straight");
  const auto first = run_demla({"cliff", scene, "--out", dir.string(), "--no-figures", "--quiet", "--set", "fronts.max_years=8"});
  ASSERT_EQ(first.code, 0) << first.err;
  ASSERT_TRUE(fs::exists(dir / "cliff-nonuniform-small.fronts.json"));
  const auto resumed = run_demla({"cliff", scene, "--out", dir.string(), "--no-figures", "--resume", "--json", "--set",
                                  "fronts.max_years=12"});
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("resuming the fronts after event"), std::string::npos) << resumed.err;
  const auto ref = run_demla({"cliff", scene, "--out", straight.string(), "--no-figures", "--json", "--set", "fronts.max_years=12"});
  ASSERT_EQ(ref.code, 0) << ref.err;
  const json a = json::parse(resumed.out)["fronts"], b = json::parse(ref.out)["fronts"];
  const auto timeless = [](json events) {
    for (json& e : events) e.erase("wall_time_follow_s");
    return events;
  };
  ASSERT_FALSE(b["events"].empty());
  EXPECT_EQ(timeless(a["events"]), timeless(b["events"]));
  EXPECT_EQ(a["series"], b["series"]);
  EXPECT_EQ(a["time_yr"], b["time_yr"]);
  EXPECT_EQ(a["stop"], b["stop"]);
  expect_same_state(final_state(a["snapshots"].get<std::string>()), final_state(b["snapshots"].get<std::string>()));
  // Another front speed: the progress file is not this run's.
  const auto other = run_demla({"cliff", scene, "--out", dir.string(), "--no-figures", "--resume", "--set",
                                "fronts.max_years=2", "--set", "fronts.vy_m_per_yr=0.6"});
  EXPECT_EQ(other.code, 0) << other.err;
  EXPECT_NE(other.err.find("not resumed: it was made with another cliff, preparation or fronts setting"), std::string::npos)
      << other.err;
}
