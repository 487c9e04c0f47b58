// `demla calibrate`: the fit from result files (--collect) recovers the laws that made them
// (synthetic biaxial results built from the paper's laws, exact), with its flag rule, per
// friction set slopes and Table III; --write-data writes the calibration file; the job list
// route writes runnable jobs; Ctrl-C keeps the finished tests and says how to resume; bad
// input is refused. The real sweep (--quick) is the benchmark's job.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "demla/compare/process.hpp"
#include "demla/experiments/biaxial_record.hpp"
#include "demla/experiments/calibration.hpp"
#include "demla_test/cli.hpp"
#include "demla_test/scratch.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
constexpr double deg = std::numbers::pi / 180.0;

// A biaxial record (the library's writer, as `demla biaxial --result` writes it) with the
// micro set, the peak and the quasi-static flag given; the rest at the record's defaults.
void write_record(const fs::path& file, double tan, double c_mu, double p_kPa, double s_kPa, double t_kPa,
                  double phi_deg, bool quasi_static) {
  demla::dem::BiaxialRecord r;
  r.micro.tan_phi_mu = tan;
  r.micro.c_mu_N_per_m = c_mu;
  r.micro.p_kPa = p_kPa;
  r.failure.s_kPa = s_kPa;
  r.failure.t_kPa = t_kPa;
  r.failure.phi_deg = phi_deg;
  r.quasi_static.passed = quasi_static;
  std::ofstream(file) << demla::dem::biaxial_record_text(r);
}

// A biaxial result at failure on the paper's laws: sx = p, t = (p sin(phi) + c cos(phi)) /
// (1 - sin(phi)), s = p + t.
void write_result(const fs::path& file, double tan, double c_mu, double p_kPa, bool quasi_static = true) {
  const double phi = (11.2 + 1.90 * std::atan(tan) / deg) * deg;
  const double c_kPa = c_mu > 0 ? 775.0 * c_mu / std::pow(tan, 0.6) / 1e3 : 0.0;
  const double t = (p_kPa * std::sin(phi) + c_kPa * std::cos(phi)) / (1.0 - std::sin(phi));
  write_record(file, tan, c_mu, p_kPa, p_kPa + t, t, std::asin(t / (p_kPa + t)) / deg, quasi_static);
}

TEST(CmdCalibrate, CollectRecoversTheLawsOfItsResults) {
  const fs::path dir = demla::test::scratch_dir("calibrate", "collect");
  fs::create_directories(dir / "sweep" / "results");
  int k = 0;
  for (double tan : {0.1, 0.2, 0.3})
    for (double c_mu : {0.0, 20.0, 40.0})
      for (double p : {50.0, 150.0, 300.0}) {
        // One test flagged not quasi-static (the rule: it stays in its envelope, flagged).
        const bool qs = !(tan == 0.2 && c_mu == 20.0 && p == 150.0);
        write_result(dir / "sweep" / "results" / (std::to_string(k++) + ".json"), tan, c_mu, p, qs);
      }
  const auto r = demla::test::run_demla(
      {"calibrate", "--collect", (dir / "sweep").string(), "--out", (dir / "out").string(), "--json", "--at", "34"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_NEAR(j["K1_deg"].get<double>(), 11.2, 1e-9);
  // The laws' bands at Table III's phi and at --at 34: the friction law's tan_phi_mu for phi,
  // the law's c / c_mu there; exact data, so each band is its value (the band's width is
  // Calibration.LawBandsAgainstTheCentredFormAndTheirCoverage's).
  ASSERT_EQ(j["law_bands"].size(), 5u);
  const json& b34 = j["law_bands"][4];
  EXPECT_EQ(b34["phi_deg"].get<double>(), 34.0);
  const double tan34 = std::tan((34.0 - 11.2) / 1.90 * deg);
  EXPECT_NEAR(b34["tan_phi_mu"].get<double>(), tan34, 1e-9);
  EXPECT_NEAR(b34["phi_ci_deg"][0].get<double>(), 34.0, 1e-6);
  EXPECT_NEAR(b34["phi_ci_deg"][1].get<double>(), 34.0, 1e-6);
  EXPECT_NEAR(b34["c_per_c_mu_Pa_per_N_per_m"].get<double>(), 775.0 / std::pow(tan34, 0.6), 1e-6);
  EXPECT_NEAR(b34["c_rel_ci"][0].get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(b34["c_rel_ci"][1].get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(j["K2"].get<double>(), 1.90, 1e-9);
  EXPECT_NEAR(j["K3_per_m2"].get<double>(), 775.0, 1e-6);
  EXPECT_NEAR(j["K4"].get<double>(), 0.6, 1e-9);
  EXPECT_EQ(j["sets"].size(), 9u);
  for (const auto& s : j["sets"]) EXPECT_EQ(s["failure_points"].size(), 3u);
  // The synthetic envelopes are all parallel: c_lim is a lower bound, the largest c tested.
  EXPECT_TRUE(j["c_lim_is_lower_bound"].get<bool>());
  EXPECT_NEAR(j["c_lim_kPa"].get<double>(), 775.0 * 40.0 / std::pow(0.3, 0.6) / 1e3, 1e-6);
  // The flagged test is counted and kept; its set's quasi-static-only envelope (2 points) agrees.
  EXPECT_EQ(j["tests_not_quasi_static"].get<int>(), 1);
  for (const auto& s : j["sets"])
    if (s["tan_phi_mu"] == 0.2 && s["c_mu_N_per_m"] == 20.0) {
      EXPECT_EQ(s["not_quasi_static"].get<int>(), 1);
      EXPECT_NEAR(s["phi_qs_deg"].get<double>(), s["phi_deg"].get<double>(), 1e-9);
    }
  // Per friction set, the c - c_mu slope is the law's K3 / tan^K4 (exact data).
  ASSERT_EQ(j["friction_sets"].size(), 3u);
  for (const auto& fr : j["friction_sets"])
    EXPECT_NEAR(fr["c_slope_Pa_per_N_per_m"].get<double>(), 775.0 / std::pow(fr["tan_phi_mu"].get<double>(), 0.6), 1e-6);
  // Table III: 16 targets; ours (here the paper's laws) against an independent evaluation,
  // e.g. phi 33, c 20 kPa: phi_mu = (33 - 11.2) / 1.9, c_mu = 20e3 tan(phi_mu)^0.6 / 775.
  ASSERT_EQ(j["table_iii"].size(), 16u);
  for (const auto& row : j["table_iii"]) {
    const double phi_mu = (row["phi_deg"].get<double>() - 11.2) / 1.90;
    EXPECT_NEAR(row["phi_mu_deg"].get<double>(), phi_mu, 1e-9);
    EXPECT_NEAR(row["paper_law_phi_mu_deg"].get<double>(), phi_mu, 1e-9);
    const double c_mu = row["c_kPa"].get<double>() * 1e3 * std::pow(std::tan(phi_mu * deg), 0.6) / 775.0;
    EXPECT_NEAR(row["c_mu_extrapolated_N_per_m"].get<double>(), c_mu, 1e-9 * c_mu);
    // c_lim at the row's friction: the smaller of the two friction sets around it (the nearest
    // outside 0.1-0.3), each set's own c_lim its largest c (all parallel): 775 * 40 / tan^0.6.
    const double tan_mu = std::tan(phi_mu * deg);
    auto set_c_lim_kPa = [](double t) { return 775.0 * 40.0 / std::pow(t, 0.6) / 1e3; };
    double lo = 0.1, hi = 0.3;  // largest set at or below tan_mu, smallest at or above
    for (double t : {0.1, 0.2, 0.3})
      if (t <= tan_mu) lo = t;
    for (double t : {0.3, 0.2, 0.1})
      if (t >= tan_mu) hi = t;
    if (tan_mu > 0.3) lo = hi = 0.3;
    if (tan_mu < 0.1) lo = hi = 0.1;
    const double c_lim_kPa = std::min(set_c_lim_kPa(lo), set_c_lim_kPa(hi));
    if (row["c_kPa"].get<double>() <= c_lim_kPa) {
      EXPECT_EQ(row["status"], "ok");
      EXPECT_NEAR(row["c_mu_N_per_m"].get<double>(), c_mu, 1e-9 * c_mu);
    } else {
      EXPECT_EQ(row["status"], "cohesion_above_c_lim");
      EXPECT_TRUE(row["c_mu_N_per_m"].is_null());
    }
  }
  EXPECT_DOUBLE_EQ(j["table_iii"][2]["paper_c_mu_N_per_m"].get<double>(), 9.7);  // phi 33, c 20 kPa: 9.7e-3 kN
  EXPECT_EQ(demla::test::count_lines(demla::test::slurp(dir / "out" / "table_iii.csv")), 17);
  // The calibration file and the figures' data are written.
  EXPECT_NE(demla::test::slurp(dir / "out" / "calibration.txt").find("format = demla-calibration-1"), std::string::npos);
  EXPECT_EQ(json::parse(demla::test::slurp(dir / "out" / "calibration.json"))["K2"], j["K2"]);
  EXPECT_EQ(demla::test::count_lines(demla::test::slurp(dir / "out" / "points.csv")), 28);
  if (demla::compare::find_program("gnuplot")) {
    for (const char* fig : {"calibration_envelopes", "calibration_phi", "calibration_c", "calibration_slope"}) {
      EXPECT_GT(fs::file_size(dir / "out" / (std::string(fig) + ".png")), 1000u) << fig;
      EXPECT_GT(fs::file_size(dir / "out" / (std::string(fig) + ".svg")), 1000u) << fig;
    }
  }
}

// c_lim and the cohesion law per friction set: at tan 0.1 the c_mu = 80 set is made
// non-parallel (phi 8 deg above the law), so that friction set brackets c_lim between its
// c_mu = 40 and 80 envelopes and its slope of c against c_mu uses c_mu 0-40 only; tan 0.2 stays
// parallel. Four pressures with a residual pattern (+d, -d, -d, +d) on t, orthogonal to the
// envelope's regressors, leave the fitted lines exact but their standard errors finite.
TEST(CmdCalibrate, CLimIsBracketedAndItsSetLeavesTheCohesionLaw) {
  const fs::path dir = demla::test::scratch_dir("calibrate", "c_lim");
  fs::create_directories(dir / "sweep" / "results");
  int k = 0;
  const double pattern[] = {1.0, -1.0, -1.0, 1.0};
  for (double tan : {0.1, 0.2})
    for (double c_mu : {0.0, 20.0, 40.0, 80.0})
      for (int ip = 0; ip < 4; ++ip) {
        const double p = 50.0 + 100.0 * ip;
        const bool off = tan == 0.1 && c_mu == 80.0;
        const double phi = (11.2 + 1.90 * std::atan(tan) / deg + (off ? 8.0 : 0.0)) * deg;
        const double c_kPa = c_mu > 0 ? 775.0 * c_mu / std::pow(tan, 0.6) / 1e3 : 0.0;
        const double t = (p * std::sin(phi) + c_kPa * std::cos(phi)) / (1.0 - std::sin(phi));
        write_record(dir / "sweep" / "results" / (std::to_string(k++) + ".json"), tan, c_mu, p, p + t,
                     t + 0.5 * pattern[ip], 0.0, true);
      }
  const auto r = demla::test::run_demla(
      {"calibrate", "--collect", (dir / "sweep").string(), "--out", (dir / "out").string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  auto set_c_kPa = [&](double tan, double c_mu) {
    for (const auto& s : j["sets"])
      if (s["tan_phi_mu"] == tan && s["c_mu_N_per_m"] == c_mu) return s["c_kPa"].get<double>();
    ADD_FAILURE() << "no set " << tan << " " << c_mu;
    return 0.0;
  };
  EXPECT_FALSE(j["c_lim_is_lower_bound"].get<bool>());
  EXPECT_EQ(j["c_lim_tan_phi_mu"].get<double>(), 0.1);
  EXPECT_NEAR(j["c_lim_kPa"].get<double>(), set_c_kPa(0.1, 40.0), 1e-9);
  EXPECT_NEAR(j["c_lim_bracket_kPa"][1].get<double>(), set_c_kPa(0.1, 80.0), 1e-9);
  EXPECT_NEAR(set_c_kPa(0.1, 40.0), 775.0 * 40.0 / std::pow(0.1, 0.6) / 1e3, 1e-6);  // the lines are exact
  ASSERT_EQ(j["friction_sets"].size(), 2u);
  EXPECT_EQ(j["friction_sets"][0]["c_lim_status"], "ok");
  EXPECT_EQ(j["friction_sets"][1]["c_lim_status"], "all_parallel");
  EXPECT_EQ(j["friction_sets"][0]["c_slope_points"].get<int>(), 3);  // c_mu 0, 20, 40
  EXPECT_EQ(j["friction_sets"][1]["c_slope_points"].get<int>(), 4);
  for (const auto& s : j["sets"])
    EXPECT_EQ(s["in_cohesion_law"].get<bool>(), !(s["tan_phi_mu"] == 0.1 && s["c_mu_N_per_m"] == 80.0)) << s["c_mu_N_per_m"];
  // The law through the two slopes is the paper's, exactly (the non-parallel set left out).
  EXPECT_NEAR(j["K3_per_m2"].get<double>(), 775.0, 1e-6);
  EXPECT_NEAR(j["K4"].get<double>(), 0.6, 1e-9);
}

// --write-data DIR writes the calibration file the cliff reads (load_calibration_file) and its
// JSON; it is refused with the reduced or resized sweeps.
TEST(CmdCalibrate, WriteDataWritesTheCalibrationFile) {
  const fs::path dir = demla::test::scratch_dir("calibrate", "write_data");
  fs::create_directories(dir / "sweep" / "results");
  int k = 0;
  for (double tan : {0.1, 0.3})
    for (double c_mu : {0.0, 40.0})
      for (double p : {50.0, 150.0, 300.0}) write_result(dir / "sweep" / "results" / (std::to_string(k++) + ".json"), tan, c_mu, p);
  const auto r = demla::test::run_demla({"calibrate", "--collect", (dir / "sweep").string(), "--out",
                                         (dir / "out").string(), "--write-data", (dir / "data").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto cal = demla::dem::calibration::load_calibration_file((dir / "data" / "demla.txt").string());
  EXPECT_NEAR(cal.K2, 1.90, 1e-9);
  EXPECT_NEAR(cal.K3_per_m, 775.0, 1e-6);
  EXPECT_NE(cal.settings.find("collected from"), std::string::npos) << cal.settings;
  EXPECT_FALSE(cal.commit.empty());
  EXPECT_EQ(json::parse(demla::test::slurp(dir / "data" / "demla.json"))["K4"].get<double>(), cal.K4);
  const auto quick = demla::test::run_demla({"calibrate", "--quick", "--write-data", (dir / "q").string()});
  EXPECT_EQ(quick.code, 2) << quick.err;
  EXPECT_NE(quick.err.find("--write-data"), std::string::npos) << quick.err;
  EXPECT_FALSE(fs::exists(dir / "q"));
}

TEST(CmdCalibrate, EmitJobsWritesOneJobPerTest) {
  const fs::path dir = demla::test::scratch_dir("calibrate", "emit");
  const auto r = demla::test::run_demla({"calibrate", "--quick", "--emit-jobs", (dir / "jobs").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string list = demla::test::slurp(dir / "jobs" / "jobs.txt");
  EXPECT_EQ(demla::test::count_lines(list), 27);  // 3 friction x 3 cohesion x 3 pressures
  EXPECT_NE(list.find("'biaxial'"), std::string::npos);
  EXPECT_NE(list.find("'--result'"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "jobs" / "slurm_array.sh"));
}

// The GNU parallel route gives the same fit as the local pool: a real --quick sweep on a
// tiny specimen (0.04 m, 1 /s: seconds) run once by `demla calibrate` itself and once as an
// emitted job list run by GNU parallel, then --collect: the same tests, bit-identical results
// and laws (the runs are deterministic and the result files are named by their arguments).
TEST(CmdCalibrate, GnuParallelRouteGivesTheSameFitAsTheLocalPool) {
  if (!demla::compare::find_program("parallel")) GTEST_SKIP() << "GNU parallel not installed (scripts/deps.sh installs it)";
  const fs::path dir = demla::test::scratch_dir("calibrate", "parallel_route");
  const std::vector<std::string> sweep = {"calibrate", "--quick", "--side-m", "0.04", "--rate-per-s", "1"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = sweep;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const auto pool = demla::test::run_demla(with({"--out", (dir / "pool").string(), "--json", "--workers", "2"}));
  ASSERT_EQ(pool.code, 0) << pool.err;
  const auto emit = demla::test::run_demla(with({"--emit-jobs", (dir / "list").string()}));
  ASSERT_EQ(emit.code, 0) << emit.err;
  demla::compare::ProcessOptions po;
  po.output_log = dir / "parallel.log";
  const auto pr = demla::compare::run_program(
      {"parallel", "--will-cite", "--jobs", "2", "-a", (dir / "list" / "jobs.txt").string()}, po);
  ASSERT_TRUE(pr.ok()) << demla::test::slurp(dir / "parallel.log");
  const auto collect = demla::test::run_demla(
      {"calibrate", "--collect", (dir / "list").string(), "--out", (dir / "collected").string(), "--json"});
  ASSERT_EQ(collect.code, 0) << collect.err;
  // Everything but the wall-clock times (wall_time_s), which no two runs share.
  std::function<void(json&)> drop_times = [&](json& j) {
    if (j.is_object()) {
      j.erase("wall_time_s");
      for (auto& [k, v] : j.items()) drop_times(v);
    } else if (j.is_array()) {
      for (auto& v : j) drop_times(v);
    }
  };
  json a = json::parse(pool.out), b = json::parse(collect.out);
  drop_times(a);
  drop_times(b);
  for (const char* key : {"K1_deg", "K2", "K3_per_m2", "K4", "c_lim_kPa", "K1_ci_deg", "K2_ci"})
    EXPECT_EQ(a[key], b[key]) << key;
  ASSERT_EQ(a["sets"].size(), 9u);
  EXPECT_EQ(a["sets"], b["sets"]);  // every envelope and failure point, bit for bit
  // Each route ran each of the 27 tests once: 27 result files each, pairwise identical.
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir / "list" / "results")) {
    if (e.path().extension() != ".json") continue;
    ++n;
    json x = json::parse(demla::test::slurp(e.path()));
    json y = json::parse(demla::test::slurp(dir / "pool" / "results" / e.path().filename()));
    drop_times(x);
    drop_times(y);
    EXPECT_EQ(x, y) << e.path().filename();
  }
  EXPECT_EQ(n, 27u);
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

std::size_t results_in(const fs::path& dir) {
  std::size_t n = 0;
  std::error_code ec;
  for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec))
    n += it->path().extension() == ".json";
  return n;
}

// Ctrl-C (SIGINT to the foreground group, as a terminal sends it) in the middle of a sweep:
// exit 130, the finished tests' results kept and said so, with how to resume (the same
// command); the progress lines carried an ETA. The same command then runs only the rest.
TEST(CmdCalibrate, CtrlCKeepsTheFinishedTestsAndSaysHowToResume) {
  const fs::path dir = demla::test::scratch_dir("calibrate", "ctrl_c");
  const std::vector<std::string> sweep = {"calibrate", "--quick", "--side-m", "0.04", "--rate-per-s", "1",
                                          "--workers", "1", "--out", (dir / "out").string()};
  const pid_t pid = spawn_group(sweep, dir / "stdout", dir / "stderr");
  ASSERT_GT(pid, 0);
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  bool exited = false;
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120) && results_in(dir / "out" / "results") < 3) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (waitpid(pid, &status, WNOHANG) == pid) {
      exited = true;
      break;
    }
  }
  ASSERT_FALSE(exited) << "the sweep ended before it was interrupted";
  ASSERT_EQ(kill(-pid, SIGINT), 0);
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by the signal instead of stopping cleanly";
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const std::string err = demla::test::slurp(dir / "stderr");
  const std::size_t kept = results_in(dir / "out" / "results");
  EXPECT_GE(kept, 3u);
  EXPECT_LT(kept, 27u);
  EXPECT_NE(err.find("interrupted"), std::string::npos) << err;
  EXPECT_NE(err.find("kept " + std::to_string(kept) + " of 27 biaxial test results in " + (dir / "out" / "results").string()),
            std::string::npos) << err;
  EXPECT_NE(err.find("run the same command again"), std::string::npos) << err;
  EXPECT_NE(err.find("ETA"), std::string::npos) << err;
  // The same command: the kept tests are cached, the rest run.
  const auto again = demla::test::run_demla(sweep);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.out.find("27 tests (" + std::to_string(kept) + " cached)"), std::string::npos) << again.out;
}

TEST(CmdCalibrate, BadInputIsRefused) {
  const fs::path dir = demla::test::scratch_dir("calibrate", "bad");
  const auto none = demla::test::run_demla({"calibrate", "--collect", (dir / "nothing").string()});
  EXPECT_EQ(none.code, 2) << none.err;
  fs::create_directories(dir / "s" / "results");
  std::ofstream(dir / "s" / "results" / "x.json") << "{\"not\": \"a result\"}\n";
  const auto bad = demla::test::run_demla({"calibrate", "--collect", (dir / "s").string(), "--out", (dir / "o").string()});
  EXPECT_EQ(bad.code, 2) << bad.err;
  EXPECT_NE(bad.err.find("x.json"), std::string::npos) << bad.err;
  const auto w = demla::test::run_demla({"calibrate", "--workers", "-1"});
  EXPECT_EQ(w.code, 2);
}

}  // namespace
