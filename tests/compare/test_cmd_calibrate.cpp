// `demla calibrate`: the fit from result files (--collect) recovers the laws that made them
// (synthetic biaxial results built from the paper's laws, exact), the job list route writes
// runnable jobs, and bad input is refused. The real sweep (--quick) is the benchmark's job.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include <nlohmann/json.hpp>

#include "demla_test/cli.hpp"
#include "demla_test/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
constexpr double deg = std::numbers::pi / 180.0;

// A biaxial result as `demla biaxial --result` writes it, at failure on the paper's laws:
// sx = p, t = (p sin(phi) + c cos(phi)) / (1 - sin(phi)), s = p + t.
void write_result(const fs::path& file, double tan, double c_mu, double p_kPa) {
  const double phi = (11.2 + 1.90 * std::atan(tan) / deg) * deg;
  const double c_kPa = c_mu > 0 ? 775.0 * c_mu / std::pow(tan, 0.6) / 1e3 : 0.0;
  const double t = (p_kPa * std::sin(phi) + c_kPa * std::cos(phi)) / (1.0 - std::sin(phi));
  const json j = {{"micro", {{"tan_phi_mu", tan}, {"cohesion_N", c_mu}, {"p_kPa", p_kPa}}},
                  {"failure", {{"s_kPa", p_kPa + t}, {"t_kPa", t}, {"phi_deg", std::asin(t / (p_kPa + t)) / deg},
                               {"peak_at_end", false}}},
                  {"quasi_static", {{"passed", true}}}};
  std::ofstream(file) << j.dump() << '\n';
}

TEST(CmdCalibrate, CollectRecoversTheLawsOfItsResults) {
  const fs::path dir = demla::test::scratch_dir("calibrate", "collect");
  fs::create_directories(dir / "sweep" / "results");
  int k = 0;
  for (double tan : {0.1, 0.2, 0.3})
    for (double c_mu : {0.0, 20.0, 40.0})
      for (double p : {50.0, 150.0, 300.0}) write_result(dir / "sweep" / "results" / (std::to_string(k++) + ".json"), tan, c_mu, p);
  const auto r = demla::test::run_demla(
      {"calibrate", "--collect", (dir / "sweep").string(), "--out", (dir / "out").string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_NEAR(j["K1_deg"].get<double>(), 11.2, 1e-9);
  EXPECT_NEAR(j["K2"].get<double>(), 1.90, 1e-9);
  EXPECT_NEAR(j["K3_per_m2"].get<double>(), 775.0, 1e-6);
  EXPECT_NEAR(j["K4"].get<double>(), 0.6, 1e-9);
  EXPECT_EQ(j["sets"].size(), 9u);
  for (const auto& s : j["sets"]) EXPECT_EQ(s["failure_points"].size(), 3u);
  // The synthetic envelopes are all parallel: c_lim is a lower bound, the largest c tested.
  EXPECT_TRUE(j["c_lim_is_lower_bound"].get<bool>());
  EXPECT_NEAR(j["c_lim_kPa"].get<double>(), 775.0 * 40.0 / std::pow(0.3, 0.6) / 1e3, 1e-6);
  // The calibration file and the figures' data are written.
  EXPECT_NE(demla::test::slurp(dir / "out" / "calibration.txt").find("format = demla-calibration-1"), std::string::npos);
  EXPECT_EQ(json::parse(demla::test::slurp(dir / "out" / "calibration.json"))["K2"], j["K2"]);
  EXPECT_EQ(demla::test::count_lines(demla::test::slurp(dir / "out" / "points.csv")), 28);
  if (demla::compare::find_program("gnuplot")) {
    EXPECT_GT(fs::file_size(dir / "out" / "calibration.png"), 1000u);
    EXPECT_GT(fs::file_size(dir / "out" / "calibration.svg"), 1000u);
  }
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
