// `demla compare` (compare/app/cmd_compare.cpp) on the small cliff, as the built binary: the
// project's gate file passes (exit 0) with the whole report and every figure; a gate with an
// impossible tolerance fails (exit 1) naming the gate and by how much; a malformed gate file
// exits 2 naming the file, line and key before anything runs; JUnit XML; the regression tier's
// refresh; --run, a run folder made elsewhere. One DEM run (about a minute) serves every step:
// the runs are cached by their inputs.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "demla/dem/output.hpp"
#include "demla/text/number.hpp"
#include "demla_test/cli.hpp"
#include "demla_test/scratch.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using demla::test::run_demla;
using demla::test::slurp;
using nlohmann::json;

const std::string kSource = DEMLA_SOURCE_DIR;
const std::string kSmall = kSource + "/data/scenes/cliff-uniform-small.toml";
const std::string kPhysics = kSource + "/data/gates/cliff-uniform-small.physics.toml";
const std::string kRegression = kSource + "/data/gates/cliff-uniform-small.regression.toml";

// A malformed gate file is refused before any run, naming the file, the line and the key.
TEST(CmdCompare, MalformedGateFileExits2NamingTheKey) {
  const fs::path dir = demla::test::scratch_dir("cmd_compare", "malformed-" + std::to_string(::getpid()));
  std::ofstream(dir / "bad.toml") << "tier = \"physics\"\n[[gates]]\nfailure = 1\nquantity = \"c_over_gammaH\"\n"
                                     "reference = \"la\"\ntolerence_rel = 0.1\n";
  const auto r = run_demla({"compare", kSmall, "--gates", (dir / "bad.toml").string(), "--out", (dir / "out").string()});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("bad.toml:6"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("tolerence_rel"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out" / "runs" / "logs")) << "a run was started";
}

// --ladder-add is refused before any run: without --ladder, and for a file that is not a compare
// report (named).
TEST(CmdCompare, LadderAddIsRefusedBeforeAnyRun) {
  const fs::path dir = demla::test::scratch_dir("cmd_compare", "ladder-add-" + std::to_string(::getpid()));
  std::ofstream(dir / "not-a-report.json") << "{\"dem\": {}}\n";
  const auto alone = run_demla({"compare", kSmall, "--ladder-add", (dir / "not-a-report.json").string(), "--out",
                                (dir / "out").string()});
  EXPECT_EQ(alone.code, 2) << alone.err;
  EXPECT_NE(alone.err.find("give --ladder too"), std::string::npos) << alone.err;
  const auto bad = run_demla({"compare", kSmall, "--ladder", "--ladder-lambda", "400", "--no-ladder-settings", "--ladder-add",
                              (dir / "not-a-report.json").string(), "--out", (dir / "out").string()});
  EXPECT_EQ(bad.code, 2) << bad.err;
  EXPECT_NE(bad.err.find("not-a-report.json: not a demla compare report"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "out" / "runs" / "logs")) << "a run was started";
}

// A cliff under the weathering fronts (the small scene with set (b)'s smooth transition,
// delta_y = 80 m, to 8 000 yr): the report pairs the DEM's wedge with the LA's first failure in
// time and L/H, keeps the DEM's events (as cliff.json has them) beside the LA's failures, and
// gives the crest's retreat rate.
TEST(CmdCompare, FrontsScenePairsTheDemsWedgeWithTheLaInTime) {
  const fs::path dir = demla::test::scratch_dir("cmd_compare", "fronts-" + std::to_string(::getpid()));
  const auto r = run_demla({"compare", kSource + "/data/scenes/cliff-nonuniform-small.toml", "--out", (dir / "out").string(),
                            "--cache", (dir / "cache").string(), "--set", "fronts.c_ini_kPa=150", "--set",
                            "fronts.vy_m_per_yr=0.007", "--set", "fronts.vx_m_per_yr=0.0035", "--set",
                            "fronts.vD_per_yr=8.75e-5", "--set", "fronts.time_scale_C=3e9", "--set", "fronts.max_years=8000",
                            "--set", "fronts.series_every_years=50", "--threads", "2"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const json rep = json::parse(slurp(dir / "out" / "report.json"));
  EXPECT_EQ(rep["scene"]["policy"], "fronts");
  ASSERT_GE(rep["la_fronts"]["failures"].size(), 1u) << rep["la_fronts"].dump();
  const double la_t1 = rep["la_fronts"]["failures"][0]["time_yr"].get<double>();
  EXPECT_GT(la_t1, 4000.0);  // demla bound's 4 464 yr at vD = 8.8e-5 /yr (docs/guide/limit-analysis.md)
  EXPECT_LT(la_t1, 5000.0);
  ASSERT_EQ(rep["fronts_pairs"].size(), 1u) << rep["fronts_pairs"].dump();
  const json& p = rep["fronts_pairs"][0];
  EXPECT_EQ(p["la_index"], 1);
  EXPECT_EQ(p["la_time_yr"].get<double>(), la_t1);
  EXPECT_NEAR(p["time_error_rel"].get<double>(), p["dem_time_yr"].get<double>() / la_t1 - 1.0, 1e-12);
  // The DEM's events are cliff.json's.
  fs::path run_dir;
  for (const auto& e : fs::directory_iterator(dir / "cache"))
    if (fs::exists(e.path() / "cliff.json")) run_dir = e.path();
  ASSERT_FALSE(run_dir.empty());
  const json cliff = json::parse(slurp(run_dir / "cliff.json"));
  ASSERT_EQ(rep["dem_fronts"]["events"].size(), cliff["fronts"]["events"].size());
  for (std::size_t k = 0; k < cliff["fronts"]["events"].size(); ++k)
    EXPECT_EQ(rep["dem_fronts"]["events"][k]["time_yr"], cliff["fronts"]["events"][k]["time_yr"]);
  EXPECT_TRUE(rep["fronts_rates"]["dem_crest_retreat_m_per_yr"].is_number());
  EXPECT_NE(slurp(dir / "out" / "report.md").find("Weathering fronts: DEM against limit analysis in time"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "out" / "fronts_events.csv"));
  EXPECT_NE(r.out.find("wedge: DEM event"), std::string::npos) << r.out;
}

TEST(CmdCompare, SmallSceneReportGatesJunitAndRefresh) {
  const fs::path dir = demla::test::scratch_dir("cmd_compare", "small-" + std::to_string(::getpid()));
  const fs::path cache = dir / "cache", out = dir / "out";
  // An earlier report's figure files in the folder (a longer sequence's, an older layout's
  // script beside index.html) go.
  fs::create_directories(out);
  for (const char* f : {"failure-9-spiral.png", "sequence.gp", "sequence_la.dat"}) std::ofstream(out / f) << "stale";
  // 1. The project's physics gates pass: exit 0, the whole report.
  auto r = run_demla({"compare", kSmall, "--gates", kPhysics, "--out", out.string(), "--cache", cache.string(), "--junit",
                      (dir / "gates.xml").string(), "--threads", "2"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  for (const char* f : {"index.html", "report.md", "report.json", "failures.csv", "gates.csv"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  const json rep = json::parse(slurp(out / "report.json"));
  EXPECT_EQ(rep["scene"]["particles"].get<int>(), 1894);
  ASSERT_GE(rep["dem"]["failures"].size(), 2u);
  ASSERT_GE(rep["la"]["failures"].size(), 2u);
  EXPECT_NEAR(rep["la"]["failures"][0]["c_over_gammaH"].get<double>(), 0.137659, 1e-5);
  ASSERT_TRUE(rep.contains("la_on_dem_profile"));
  EXPECT_TRUE(rep["la_on_dem_profile"]["failures"][0]["found"].get<bool>());
  // The small cliff uses data/calibration/demla.txt: the calibration's band on each DEM
  // c/(gamma H) (its factors on c) and on the LA's over phi's band, and the LA's place in it.
  ASSERT_TRUE(rep.contains("calibration_band")) << rep["scene"].dump();
  const json& band = rep["calibration_band"];
  for (std::size_t k = 0; k < 2; ++k) {
    const double c = rep["dem"]["failures"][k]["c_over_gammaH"].get<double>();
    const json& ci = rep["dem"]["failures"][k]["c_over_gammaH_calibration_ci"];
    EXPECT_DOUBLE_EQ(ci[0].get<double>(), c * (1.0 + band["c_rel_ci"][0].get<double>()));
    EXPECT_DOUBLE_EQ(ci[1].get<double>(), c * (1.0 + band["c_rel_ci"][1].get<double>()));
    const double la_c = rep["la"]["failures"][k]["c_over_gammaH"].get<double>();
    const json& la_ci = rep["la"]["failures"][k]["c_over_gammaH_phi_ci"];
    EXPECT_LT(la_ci[0].get<double>(), la_c);  // a larger phi, a smaller critical c
    EXPECT_GT(la_ci[1].get<double>(), la_c);
    EXPECT_EQ(rep["pairs"][k]["errors"]["la_in_dem_calibration_band"].get<bool>(), ci[0] <= la_c && la_c <= ci[1]);
    // The LA on the DEM's profile at the band's ends too.
    const json& p = rep["la_on_dem_profile"]["failures"][k];
    if (p["found"].get<bool>()) {
      ASSERT_TRUE(p.contains("c_over_gammaH_phi_ci")) << p.dump();
      EXPECT_LT(p["c_over_gammaH_phi_ci"][0].get<double>(), p["c_over_gammaH"].get<double>());
      EXPECT_GT(p["c_over_gammaH_phi_ci"][1].get<double>(), p["c_over_gammaH"].get<double>());
      EXPECT_TRUE(p.contains("L_over_H_phi_ci"));
    }
  }
  EXPECT_NE(r.out.find("calibration's 95 % band at tan phi_mu"), std::string::npos) << r.out;
  EXPECT_EQ(rep["gates"].size(), 3u);  // the physics file: failure 1 c and L, failure 2 L
  for (const json& g : rep["gates"]) EXPECT_TRUE(g["passed"].get<bool>()) << g.dump();
  // Every figure listed exists (PNG and SVG) when gnuplot is installed.
  if (!rep["figures"].empty()) {
    for (const json& f : rep["figures"]) {
      EXPECT_TRUE(fs::exists(out / f["file"].get<std::string>())) << f.dump();
    }
  }
  // The figures' gnuplot scripts, data and logs are in out/gnuplot, not beside index.html.
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string ext = e.path().extension().string();
    EXPECT_TRUE(ext != ".gp" && ext != ".dat" && ext != ".log") << e.path();
  }
  EXPECT_TRUE(fs::exists(out / "gnuplot" / "sequence.gp"));
  EXPECT_FALSE(fs::exists(out / "failure-9-spiral.png"));
  EXPECT_TRUE(fs::exists(out / "gnuplot" / "failure-1-spiral.gp"));
  const std::string xml = slurp(dir / "gates.xml");
  EXPECT_NE(xml.find("<testsuites"), std::string::npos);
  EXPECT_EQ(xml.find("<failure"), std::string::npos) << xml;

  // 2. An impossible tolerance fails: exit 1, the gate named on stderr with its figures; the
  // DEM run is reused from the cache (no second run).
  std::ofstream(dir / "tight.toml") << "tier = \"physics\"\n[[gates]]\nname = \"impossible\"\nfailure = 1\n"
                                       "quantity = \"c_over_gammaH\"\nreference = \"la\"\ntolerance_rel = 1e-6\n";
  r = run_demla({"compare", kSmall, "--gates", (dir / "tight.toml").string(), "--out", (dir / "out2").string(), "--cache",
                 cache.string(), "--no-figures", "--junit", (dir / "tight.xml").string()});
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("impossible"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("against LA"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cached"), std::string::npos) << r.err;
  EXPECT_NE(slurp(dir / "tight.xml").find("<failure"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "out2" / "index.html"));  // the report is written all the same

  // 3. The regression tier: a copy with placeholders fails, a refresh says what changed and
  // then it passes.
  fs::copy_file(kRegression, dir / "regression.toml");
  {
    // The copy's scene path is relative to its folder: point it at the project's scene.
    std::string t = slurp(dir / "regression.toml");
    const std::string from = "scene = \"../scenes/cliff-uniform-small.toml\"";
    const auto at = t.find(from);
    ASSERT_NE(at, std::string::npos);
    t.replace(at, from.size(), "scene = \"" + kSmall + "\"");
    std::string zeroed;
    std::istringstream in(t);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("value = ", 0) == 0) line = "value = 0            # placeholder";
      zeroed += line + "\n";
    }
    std::ofstream(dir / "regression.toml") << zeroed;
  }
  r = run_demla({"compare", kSmall, "--gates", (dir / "regression.toml").string(), "--out", (dir / "out3").string(),
                 "--cache", cache.string(), "--no-figures"});
  EXPECT_EQ(r.code, 1) << r.err;
  r = run_demla({"compare", kSmall, "--refresh-gates", (dir / "regression.toml").string(), "--out", (dir / "out3").string(),
                 "--cache", cache.string(), "--no-figures"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("changed"), std::string::npos) << r.out;
  EXPECT_NE(slurp(dir / "regression.toml").find("# placeholder"), std::string::npos);  // comments kept
  r = run_demla({"compare", kSmall, "--gates", (dir / "regression.toml").string(), "--out", (dir / "out3").string(),
                 "--cache", cache.string(), "--no-figures"});
  EXPECT_EQ(r.code, 0) << r.out << r.err;

  // 4. --run: a run folder made elsewhere (here the cache's own, with an empty cache beside)
  // is compared as it is, nothing rerun; one of another cliff is refused (exit 2, the key named).
  fs::path made;
  for (const auto& e : fs::directory_iterator(cache)) {
    if (fs::exists(e.path() / "cliff.json")) made = e.path();
  }
  ASSERT_FALSE(made.empty());
  const fs::path empty_cache = dir / "empty-cache";
  r = run_demla({"compare", kSmall, "--run", made.string(), "--gates", kPhysics, "--out", (dir / "out4").string(),
                 "--cache", empty_cache.string(), "--no-figures"});
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("cached"), std::string::npos) << r.err;
  const json rep4 = json::parse(slurp(dir / "out4" / "report.json"));
  EXPECT_EQ(fs::path(rep4["dem"]["run_dir"].get<std::string>()), made);
  EXPECT_EQ(rep4["dem"]["failures"], rep["dem"]["failures"]);
  for (const auto& e : fs::directory_iterator(empty_cache)) {
    EXPECT_FALSE(fs::exists(e.path() / "cliff.json")) << "a run was made in the cache: " << e.path();
  }
  r = run_demla({"compare", kSmall, "--run", made.string(), "--lambda", "300", "--out", (dir / "out5").string(),
                 "--cache", empty_cache.string(), "--no-figures"});
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("lambda"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out5" / "report.json"));

  // 5. --calibration: the same run judged with another calibration, here the shipped one with
  // K1 one degree higher and K3 doubled (no fit beside it, so no band). The run's tan(phi_mu)
  // is then phi + 1 deg (the LA at 35 deg: a smaller critical c) and every DEM cohesion doubles
  // exactly (c per c_mu is K3 / tan^K4); nothing is rerun. A file that is no calibration is
  // refused before any run (exit 2).
  {
    const std::string cal = slurp(fs::path(DEMLA_SOURCE_DIR) / "data/calibration/demla.txt");
    std::string edited;
    std::istringstream in(cal);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("K1_deg = ", 0) == 0) line = "K1_deg = " + demla::text::number(std::stod(line.substr(9)) + 1.0);
      if (line.rfind("K3_per_m = ", 0) == 0) line = "K3_per_m = " + demla::text::number(2.0 * std::stod(line.substr(11)));
      edited += line + "\n";
    }
    std::ofstream(dir / "judge.txt") << edited;
  }
  r = run_demla({"compare", kSmall, "--calibration", (dir / "judge.txt").string(), "--out", (dir / "out6").string(),
                 "--cache", cache.string(), "--no-figures"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("cached"), std::string::npos) << r.err;
  const json rep6 = json::parse(slurp(dir / "out6" / "report.json"));
  ASSERT_TRUE(rep6.contains("judged_with"));
  EXPECT_NEAR(rep6["judged_with"]["phi_deg"].get<double>(), 35.0, 1e-9);
  EXPECT_NEAR(rep6["judged_with"]["c_factor"].get<double>(), 2.0, 1e-12);
  EXPECT_FALSE(rep6.contains("calibration_band"));
  for (std::size_t k = 0; k < rep["dem"]["failures"].size(); ++k) {
    EXPECT_NEAR(rep6["dem"]["failures"][k]["c_over_gammaH"].get<double>(),
                2.0 * rep["dem"]["failures"][k]["c_over_gammaH"].get<double>(), 1e-15);
    EXPECT_EQ(rep6["dem"]["failures"][k]["L_over_H"], rep["dem"]["failures"][k]["L_over_H"]);
  }
  // The LA reference is the bound at 35 deg (gamma H / c = 7.42, against 7.26 at 34).
  const auto b35 = run_demla({"bound", "--phi-deg", "35", "--json"});
  ASSERT_EQ(b35.code, 0) << b35.err;
  EXPECT_NEAR(rep6["la"]["failures"][0]["c_over_gammaH"].get<double>(),
              json::parse(b35.out)["failures"][0]["c_over_gammaH"].get<double>(), 1e-9);
  EXPECT_LT(rep6["la"]["failures"][0]["c_over_gammaH"].get<double>(), rep["la"]["failures"][0]["c_over_gammaH"].get<double>() - 0.002);
  EXPECT_NE(slurp(dir / "out6" / "report.md").find("Judged with the calibration"), std::string::npos);
  // --tension-over-cohesion calibration: the T / c law of the judging calibration at the runs'
  // friction (here a constant 0.8: B = 0); refused before any run when it has none.
  r = run_demla({"compare", kSmall, "--calibration", (dir / "judge.txt").string(), "--tension-over-cohesion",
                 "calibration", "--out", (dir / "out8").string(), "--cache", cache.string(), "--no-figures"});
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("no T/c law"), std::string::npos) << r.err;
  std::ofstream(dir / "judge.txt", std::ios::app) << "tension_over_cohesion = 0.8 0\n";
  r = run_demla({"compare", kSmall, "--calibration", (dir / "judge.txt").string(), "--tension-over-cohesion",
                 "calibration", "--out", (dir / "out8").string(), "--cache", cache.string(), "--no-figures"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const json rep8 = json::parse(slurp(dir / "out8" / "report.json"));
  ASSERT_TRUE(rep8.contains("la_tension_cutoff"));
  EXPECT_EQ(rep8["la_tension_cutoff"]["tension_over_cohesion"].get<double>(), 0.8);
  EXPECT_EQ(rep8["la_tension_cutoff"]["tension_over_cohesion_from"].get<std::string>(), (dir / "judge.txt").string());
  std::ofstream(dir / "not-a-calibration.txt") << "format = nothing\n";
  r = run_demla({"compare", kSmall, "--calibration", (dir / "not-a-calibration.txt").string(), "--out",
                 (dir / "out7").string(), "--cache", cache.string(), "--no-figures"});
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("not-a-calibration.txt"), std::string::npos) << r.err;
}

// A run resumed for more failures keeps its later onsets and rests in
// <name>.weathering.restart-K.h5, not in <name>.weathering.h5: the report reads each
// checkpoint from whichever weathering file holds it (the LA on the DEM profile before
// failure 2 and the spiral of onset 2 come from the restart file).
TEST(CmdCompare, ResumedRunReadsItsCheckpointsFromEveryWeatheringFile) {
  const fs::path dir = demla::test::scratch_dir("cmd_compare", "resumed-" + std::to_string(::getpid()));
  const fs::path run = dir / "run";
  auto r = run_demla({"cliff", kSmall, "--out", run.string(), "--failures", "1", "--no-figures", "--threads", "2", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_demla({"cliff", kSmall, "--out", run.string(), "--failures", "2", "--resume", "--no-figures", "--threads", "2",
                 "--quiet", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(run / "cliff-uniform-small.weathering.restart-1.h5"));
  r = run_demla({"compare", kSmall, "--run", run.string(), "--failures", "2", "--out", (dir / "out").string(), "--cache",
                 (dir / "cache").string(), "--no-figures"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const json rep = json::parse(slurp(dir / "out" / "report.json"));
  ASSERT_EQ(rep["dem"]["failures"].size(), 2u);
  ASSERT_EQ(rep["la_on_dem_profile"]["failures"].size(), 2u);
  EXPECT_TRUE(rep["la_on_dem_profile"]["failures"][1]["found"].get<bool>()) << rep["la_on_dem_profile"].dump();
  EXPECT_TRUE(rep["dem"]["failures"][1].contains("spiral_fit"));
}

// `demla ARGS` in a process group of its own (as a terminal's foreground job), stdout and
// stderr to files; returns its pid (the group's id).
pid_t spawn_group(const std::vector<std::string>& args, const fs::path& out, const fs::path& err) {
  std::vector<std::string> a = {DEMLA_BINARY};
  a.insert(a.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, DEMLA_BINARY, &fa, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  return rc == 0 ? pid : -1;
}

// Ctrl-C (SIGINT to the foreground group, as a terminal sends it) during the DEM run: the run
// checkpoints and stops, compare exits 130 saying what was kept (the run folder, its log) and
// how to resume (the same command); the kept run resumes from its checkpoint.
TEST(CmdCompare, CtrlCKeepsTheRunAndSaysHowToResume) {
  const fs::path dir = demla::test::scratch_dir("cmd_compare", "ctrl-c-" + std::to_string(::getpid()));
  const fs::path cache = dir / "cache";
  const pid_t pid = spawn_group({"compare", kSmall, "--out", (dir / "out").string(), "--cache", cache.string(),
                                 "--no-figures"}, dir / "stdout", dir / "stderr");
  ASSERT_GT(pid, 0);
  // Interrupted once the run file holds a few checkpoints (every 5000 steps).
  fs::path h5_tmp;
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  bool exited = false;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120) && h5_tmp.empty()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      break;
    }
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(cache, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (it->path().filename() == "cliff-uniform-small.h5.tmp" && it->file_size(ec) > 1'500'000) h5_tmp = it->path();
    }
  }
  ASSERT_FALSE(exited) << "compare ended before it was interrupted";
  ASSERT_FALSE(h5_tmp.empty()) << "no run file grew";
  ASSERT_EQ(kill(-pid, SIGINT), 0);
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by the signal instead of stopping cleanly";
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const std::string err = slurp(dir / "stderr");
  const fs::path run_dir = h5_tmp.parent_path();
  EXPECT_NE(err.find("interrupted"), std::string::npos) << err;
  EXPECT_NE(err.find("kept " + run_dir.string()), std::string::npos) << err;
  EXPECT_NE(err.find("run the same command again"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "out" / "report.json"));
  // What was kept resumes: the run file has its checkpoints, and `demla cliff --resume` (the
  // job compare runs) goes on from the last.
  // (a run stopped by Ctrl-C commits its file; one killed leaves it .tmp)
  const fs::path h5 = fs::exists(h5_tmp) ? h5_tmp : run_dir / "cliff-uniform-small.h5";
  const std::vector<std::uint64_t> cps = demla::dem::list_checkpoints(h5);
  ASSERT_FALSE(cps.empty());
  const auto resumed = run_demla({"cliff", kSmall, "--out", run_dir.string(), "--resume", "--stop-at-step",
                                  std::to_string(cps.back() + 100), "--json"});
  EXPECT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("resuming " + h5.string() + " at step " + std::to_string(cps.back())), std::string::npos)
      << resumed.err;
}

}  // namespace

// Outside the checkout (another working folder), the shipped scenes and gates are found by
// name in the project's data, and a cliff runs with the project's calibration: `demla compare`
// with its default scene lists its DEM run, `demla cliff cliff-uniform-small` starts.
TEST(CmdCompare, ShippedScenesAndGatesWorkOutsideTheCheckout) {
  const fs::path dir = demla::test::scratch_dir("cmd_compare", "away-" + std::to_string(::getpid()));
  const std::vector<std::string> in_dir{"/usr/bin/env", "-C", dir.string()};
  const auto jobs = run_demla({"compare", "--gates", "cliff-uniform-small.physics", "--emit-jobs", "jobs", "--out", "o"},
                              in_dir);
  ASSERT_EQ(jobs.code, 0) << jobs.err;
  EXPECT_NE(slurp(dir / "jobs" / "jobs.txt").find("cliff-uniform-small"), std::string::npos) << slurp(dir / "jobs" / "jobs.txt");
  const auto cliff =
      run_demla({"cliff", "cliff-uniform-small", "--stop-at-step", "1", "--no-figures", "--out", "c"}, in_dir);
  ASSERT_EQ(cliff.code, 0) << cliff.err;
  EXPECT_NE(cliff.err.find("(calibration " + fs::path(kSource + "/data/calibration/demla.txt").lexically_normal().string() + ")"),
            std::string::npos)
      << cliff.err;
  const auto none = run_demla({"cliff", "no-such-cliff", "--out", "c"}, in_dir);
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("no such file 'no-such-cliff'"), std::string::npos) << none.err;
}

// --packings N: N packings (the file's seed, then the next), run as jobs two at once, judged
// together: report.json's verdicts (per failure, quantity and reference, over the packings that
// have it, with the word), the packings' runs with their events, verdicts.csv, the report's first
// section the verdict, and the text's verdict lines. One failure each keeps it short. --run with
// --packings is refused.
TEST(CmdCompare, PackingsAreJudgedTogether) {
  const fs::path dir = demla::test::scratch_dir("cmd_compare", "packings-" + std::to_string(::getpid()));
  const auto r = run_demla({"compare", kSmall, "--packings", "2", "--workers", "2", "--failures", "1", "--no-figures",
                            "--out", (dir / "out").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const json rep = json::parse(slurp(dir / "out" / "report.json"));
  ASSERT_EQ(rep["packings"]["packings"], 2);
  ASSERT_EQ(rep["packings"]["runs"].size(), 2u);
  EXPECT_EQ(rep["packings"]["runs"][0]["seed"], 1);
  EXPECT_EQ(rep["packings"]["runs"][1]["seed"], 2);
  ASSERT_FALSE(rep["verdicts"].empty());
  bool first_c = false;
  for (const json& v : rep["verdicts"]) {
    EXPECT_TRUE(v["verdict"] == "agrees" || v["verdict"] == "disagrees" || v["verdict"] == "unresolved") << v.dump();
    EXPECT_LE(v["ci_lo"].get<double>(), v["ci_hi"].get<double>());
    if (v["failure"] == 1 && v["quantity"] == "c_over_gammaH" && v["reference"] == "la") {
      first_c = true;
      EXPECT_EQ(v["packings"], 2);
      EXPECT_FALSE(v["dem_sd"].is_null());
    }
  }
  EXPECT_TRUE(first_c) << rep["verdicts"].dump();
  EXPECT_TRUE(fs::exists(dir / "out" / "verdicts.csv"));
  const std::string md = slurp(dir / "out" / "report.md");
  const auto verdict_at = md.find("## Verdict"), failures_at = md.find("## Failures"), provenance_at = md.find("## Provenance");
  ASSERT_NE(verdict_at, std::string::npos) << md;
  EXPECT_LT(verdict_at, failures_at);
  EXPECT_LT(failures_at, provenance_at);
  EXPECT_NE(r.out.find("verdict over 2 packing(s)"), std::string::npos) << r.out;

  const auto refused = run_demla({"compare", kSmall, "--packings", "2", "--run", (dir / "out").string()});
  EXPECT_EQ(refused.code, 2) << refused.err;
  EXPECT_NE(refused.err.find("--packings"), std::string::npos) << refused.err;
}
