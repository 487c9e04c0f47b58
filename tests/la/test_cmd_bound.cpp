// The `demla bound` command line, run as the built binary: JSON and table output, the files of
// --out, and one-line errors with a non-zero exit for every kind of bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "demla/compare/process.hpp"
#include "demla_test/cli.hpp"

namespace {

namespace fs = std::filesystem;

using demla::test::CliRun;
using demla::test::slurp;

// `demla bound ARGS...` (arguments verbatim, no shell); `prefix` goes before the binary.
CliRun run(const std::vector<std::string>& args, const std::vector<std::string>& prefix = {}) {
  std::vector<std::string> argv = {"bound"};
  argv.insert(argv.end(), args.begin(), args.end());
  return demla::test::run_demla(argv, prefix);
}

CliRun run(const std::string& args) { return run(demla::test::words(args)); }

int lines(const std::string& s) { return demla::test::count_lines(s); }

TEST(CmdBound, JsonForThePapersCliff) {
  const CliRun r = run("--phi-deg 34 --beta-deg 90 --height-m 40 --unit-weight-kN-m3 20 --failures 3 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["failures"].is_array());
  ASSERT_EQ(j["failures"].size(), 3u);
  const auto& f1 = j["failures"][0];
  EXPECT_NEAR(f1["gammaH_over_c"].get<double>(), 7.264, 7.264e-3);
  EXPECT_NEAR(f1["c_over_gammaH"].get<double>(), 0.13766, 1.4e-4);
  EXPECT_NEAR(f1["L_over_H"].get<double>(), 0.4622, 4.6e-4);
  EXPECT_NEAR(f1["cohesion_kPa"].get<double>(), 0.13766 * 20.0 * 40.0, 0.12);
  for (const char* key : {"centre_over_H", "r0_over_H", "theta0_deg", "thetah_deg", "upper_exit_over_H",
                          "lower_exit_over_H", "centre_m", "r0_m"})
    EXPECT_TRUE(f1["mechanism"].contains(key)) << key;
  EXPECT_NEAR(f1["mechanism"]["theta0_deg"].get<double>(), 48.12, 0.02);
  EXPECT_NEAR(f1["mechanism"]["thetah_deg"].get<double>(), 68.67, 0.02);
  EXPECT_EQ(f1["search"]["global"]["algorithm"], "GN_DIRECT_L");
  EXPECT_EQ(f1["search"]["box_growth"], 1.0);  // the paper's cliff: inside the first box
  EXPECT_GT(f1["search"]["evaluations_all_passes"].get<int>(), 0);
  // Failures in order, cohesion non-increasing, retreat increasing.
  for (std::size_t k = 1; k < 3; ++k) {
    EXPECT_EQ(j["failures"][k]["index"].get<int>(), static_cast<int>(k) + 1);
    EXPECT_LE(j["failures"][k]["c_over_gammaH"].get<double>(), j["failures"][k - 1]["c_over_gammaH"].get<double>());
    EXPECT_GT(j["failures"][k]["L_over_H"].get<double>(), j["failures"][k - 1]["L_over_H"].get<double>());
  }
  EXPECT_EQ(j["inputs"]["phi_deg"].get<double>(), 34.0);
  EXPECT_EQ(j["inputs"]["height_m"].get<double>(), 40.0);
  EXPECT_EQ(j["stop_reason"], "completed");
  EXPECT_GT(j["wall_time_s"].get<double>(), 0.0);
  EXPECT_GT(j["evaluations"].get<int>(), 0);
}

TEST(CmdBound, DimensionlessWithoutHeightAndUnitWeight) {
  const CliRun r = run("--phi-deg 20 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["failures"].size(), 1u);  // one failure by default
  EXPECT_FALSE(j["failures"][0].contains("cohesion_kPa"));
  EXPECT_FALSE(j["failures"][0]["mechanism"].contains("centre_m"));
  EXPECT_TRUE(j["inputs"]["height_m"].is_null());
  EXPECT_NEAR(j["failures"][0]["gammaH_over_c"].get<double>(), 5.505, 5.5e-3);  // Chen, phi = 20
}

TEST(CmdBound, HumanReadableTable) {
  const CliRun r = run("--phi-deg 34 --height-m 40 --unit-weight-kN-m3 20");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("7.2643"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("110.1"), std::string::npos) << r.out;  // kPa
  EXPECT_NE(r.out.find("stop: completed"), std::string::npos) << r.out;
}

TEST(CmdBound, OutFolderHoldsJsonCsvAndFigure) {
  const fs::path dir = fs::temp_directory_path() / ("demla_bound_out_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const CliRun r = run("--phi-deg 34 --height-m 40 --unit-weight-kN-m3 20 --failures 4 --json --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto printed = nlohmann::json::parse(r.out);
  const auto written = nlohmann::json::parse(slurp(dir / "bound.json"));
  EXPECT_EQ(printed["failures"], written["failures"]);
  const std::string csv = slurp(dir / "bound.csv");
  EXPECT_EQ(lines(csv), 5);  // header + 4 failures
  EXPECT_EQ(csv.rfind("index,c_over_gammaH,gammaH_over_c", 0), 0u);
  EXPECT_TRUE(fs::exists(dir / "bound.gp"));
  EXPECT_TRUE(fs::exists(dir / "bound_profiles.dat"));
  EXPECT_TRUE(fs::exists(dir / "bound_spirals.dat"));
  if (demla::compare::find_program("gnuplot")) {
    EXPECT_GT(fs::file_size(dir / "bound.png"), 1000u);
    EXPECT_GT(fs::file_size(dir / "bound.svg"), 1000u);
  } else {
    EXPECT_NE(r.err.find("gnuplot not found"), std::string::npos);
  }
  fs::remove_all(dir);
}

TEST(CmdBound, BadInputIsOneLineNamingTheOptionAndRange) {
  struct Case {
    const char* args;
    const char* option;
    const char* range;
  };
  const Case cases[] = {
      {"--phi-deg 90", "--phi-deg", "[0, 90)"},
      {"--phi-deg -0.5", "--phi-deg", "[0, 90)"},
      {"--phi-deg nan", "--phi-deg", "[0, 90)"},
      {"--phi-deg abc", "--phi-deg", "[0, 90)"},
      {"--phi-deg 34 --beta-deg 34", "--beta-deg", "(34, 90]"},
      {"--phi-deg 34 --beta-deg 95", "--beta-deg", "(0, 90]"},
      {"--phi-deg 34 --beta-deg 0", "--beta-deg", "(0, 90]"},
      {"--phi-deg 34 --height-m 0", "--height-m", "is not a finite number > 0"},
      {"--phi-deg 34 --height-m -40", "--height-m", "is not a finite number > 0"},
      {"--phi-deg 34 --height-m inf", "--height-m", "is not a finite number > 0"},
      {"--phi-deg 34 --unit-weight-kN-m3 0", "--unit-weight-kN-m3", "is not a finite number > 0"},
      {"--phi-deg 34 --unit-weight-kN-m3 NaN", "--unit-weight-kN-m3", "is not a finite number > 0"},
      {"--phi-deg 34 --failures 0", "--failures", "[1, 1000]"},
      {"--phi-deg 34 --failures 1.5", "--failures", "[1, 1000]"},
      {"--phi-deg 34 --failures ten", "--failures", "[1, 1000]"},
      {"--phi-deg 34 --no-such-option", "--no-such-option", ""},
      {"--beta-deg 60", "--phi-deg", ""},
  };
  for (const Case& c : cases) {
    const CliRun r = run(c.args);
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_TRUE(r.out.empty()) << c.args << ": " << r.out;
    EXPECT_EQ(lines(r.err), 1) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.option), std::string::npos) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.range), std::string::npos) << c.args << ": " << r.err;
  }
}

// --out is a folder name, never shell text. A name built to break out of
// single quotes must not run its command, and the figure lands in the folder so named.
TEST(CmdBound, OutFolderNameIsNeverRunAsAShellCommand) {
  const fs::path base = fs::temp_directory_path() / ("demla_bound_inject_" + std::to_string(::getpid()));
  fs::remove_all(base);
  fs::create_directories(base);
  const fs::path marker = base / "PWNED";
  const fs::path out = base / ("x'; touch " + marker.string() + "; echo '");
  const CliRun r = run({"--phi-deg", "34", "--out", out.string()});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(marker)) << "the --out value was run as a shell command";
  EXPECT_TRUE(fs::exists(out / "bound.json"));
  if (demla::compare::find_program("gnuplot")) {
    EXPECT_GT(fs::file_size(out / "bound.png"), 1000u) << r.err;
  }
  fs::remove_all(base);
}

TEST(CmdBound, OutFolderWithAnApostropheGetsItsFigure) {
  if (!demla::compare::find_program("gnuplot")) GTEST_SKIP() << "gnuplot not installed";
  const fs::path base = fs::temp_directory_path() / ("demla_bound_quote_" + std::to_string(::getpid()));
  fs::remove_all(base);
  const fs::path out = base / "O'Brien's cliff";
  const CliRun r = run({"--phi-deg", "34", "--failures", "2", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(fs::file_size(out / "bound.png"), 1000u);
  EXPECT_GT(fs::file_size(out / "bound.svg"), 1000u);
  fs::remove_all(base);
}

// An --out that cannot be written is refused before anything is computed or printed; the
// error names the option.
TEST(CmdBound, UnwritableOutIsRefusedBeforeTheRun) {
  const fs::path base = fs::temp_directory_path() / ("demla_bound_unwritable_" + std::to_string(::getpid()));
  fs::remove_all(base);
  fs::create_directories(base);
  { std::ofstream(base / "a_file") << "not a folder\n"; }
  const CliRun r = run({"--phi-deg", "34", "--failures", "3", "--out", (base / "a_file" / "sub").string()});
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(r.out.empty()) << "results were printed before --out was checked: " << r.out;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  fs::remove_all(base);
}

// Without gnuplot, no figure of an earlier run stays beside the new JSON.
TEST(CmdBound, NoStaleFigureWhenGnuplotIsMissing) {
  const fs::path dir = fs::temp_directory_path() / ("demla_bound_stale_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* f : {"bound.png", "bound.svg", "bound_gnuplot.log"}) std::ofstream(dir / f) << "stale\n";
  const fs::path empty_path = dir / "empty_path";
  fs::create_directories(empty_path);
  const CliRun r = run({"--phi-deg", "34", "--out", dir.string()}, {"/usr/bin/env", "PATH=" + empty_path.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("gnuplot not found"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir / "bound.json"));
  EXPECT_FALSE(fs::exists(dir / "bound.png")) << "a figure of an earlier run was left beside the new results";
  EXPECT_FALSE(fs::exists(dir / "bound.svg"));
  EXPECT_FALSE(fs::exists(dir / "bound_gnuplot.log"));
  fs::remove_all(dir);
}

// A unit weight whose SI value overflows is refused naming the option.
TEST(CmdBound, OverflowingUnitWeightNamesTheOption) {
  const CliRun r = run("--phi-deg 34 --height-m 40 --unit-weight-kN-m3 1e306");
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--unit-weight-kN-m3"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("unit_weight_N_per_m3"), std::string::npos) << r.err;
}

// The factor of safety on the command line. Its reduced strengths are just critical
// by an independent `demla bound` run at the reduced friction.
TEST(CmdBound, FactorOfSafetyModeAndItsReducedStrengthsAreCritical) {
  const CliRun r = run("--phi-deg 20 --beta-deg 60 --height-m 10 --unit-weight-kN-m3 20 --cohesion-kPa 50 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("factor_of_safety"));
  const double f = j["factor_of_safety"].get<double>();
  EXPECT_GT(f, 1.0);
  const auto& d = j["factor_of_safety_details"];
  const double phi_f = d["phi_factored_deg"].get<double>();
  EXPECT_NEAR(d["cohesion_factored_kPa"].get<double>(), 50.0 / f, 1e-12);
  EXPECT_EQ(d["strengths"], "reduced");  // F > 1
  char args[128];
  std::snprintf(args, sizeof args, "--phi-deg %.17g --beta-deg 60 --json", phi_f);
  const CliRun at = run(args);
  ASSERT_EQ(at.code, 0) << at.err;
  const double n = nlohmann::json::parse(at.out)["failures"][0]["c_over_gammaH"].get<double>();
  EXPECT_NEAR(50.0 / f / (20.0 * 10.0), n, 1e-6 * n);
  // The cohesion drop to the first failure at the slope's own phi.
  const double c1 = j["failures"][0]["cohesion_kPa"].get<double>();
  EXPECT_NEAR(d["cohesion_drop_to_first_failure_kPa"].get<double>(), 50.0 - c1, 1e-9);
  EXPECT_NEAR(d["cohesion_drop_fraction"].get<double>(), (50.0 - c1) / 50.0, 1e-12);
  // The table says the same.
  const CliRun t = run("--phi-deg 20 --beta-deg 60 --height-m 10 --unit-weight-kN-m3 20 --cohesion-kPa 50");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("F = "), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("first failure at c = "), std::string::npos) << t.out;
}

TEST(CmdBound, CriticalHeightOfThePapersCliff) {
  const CliRun r = run("--phi-deg 34 --cohesion-kPa 110.127 --unit-weight-kN-m3 20 --solve height --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["critical_height_m"].get<double>(), 40.0, 40.0 * 1e-5);
  EXPECT_NEAR(j["failures"][0]["cohesion_kPa"].get<double>(), 110.127, 1e-6);  // fails at its own c
}

TEST(CmdBound, ChartPointsEqualSingleRuns) {
  const fs::path dir = fs::temp_directory_path() / ("demla_bound_chart_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const CliRun r = run("--chart --phi-deg 0:40:20 --beta-deg 30:90:30 --json --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["points"].size(), 9u);
  for (const auto& p : j["points"]) {
    const double phi = p["phi_deg"].get<double>(), beta = p["beta_deg"].get<double>();
    if (!(beta > phi)) {
      EXPECT_TRUE(p["gammaH_over_c"].is_null());
      continue;
    }
    char args[96];
    std::snprintf(args, sizeof args, "--phi-deg %g --beta-deg %g --json", phi, beta);
    const CliRun one = run(args);
    ASSERT_EQ(one.code, 0) << one.err;
    // phi = 0 on a gentle face: the single run's first failure is the circle of unbounded depth.
    const auto single = nlohmann::json::parse(one.out);
    const auto& first = single["failures"].empty() ? single["unbounded_failure"] : single["failures"][0];
    EXPECT_EQ(p["gammaH_over_c"].get<double>(), first["gammaH_over_c"].get<double>()) << phi << " " << beta;
  }
  EXPECT_EQ(lines(slurp(dir / "chart.csv")), 10);
  EXPECT_EQ(nlohmann::json::parse(slurp(dir / "chart.json"))["points"], j["points"]);
  if (demla::compare::find_program("gnuplot")) {
    EXPECT_GT(fs::file_size(dir / "chart.png"), 1000u);
    EXPECT_GT(fs::file_size(dir / "chart.svg"), 1000u);
  }
  fs::remove_all(dir);
}

TEST(CmdBound, PracticeModesRefuseInputsThatDoNotFit) {
  struct Case {
    const char* args;
    const char* names;
  };
  for (const Case& c : {Case{"--phi-deg 0:40:5", "needs --chart"},
                        Case{"--chart --phi-deg 0:40:5 --cohesion-kPa 10", "--chart"},
                        Case{"--phi-deg 30 --cohesion-kPa 10 --unit-weight-kN-m3 20 --solve height --height-m 5",
                             "--height-m"},
                        Case{"--phi-deg 30 --cohesion-kPa 10 --height-m 5", "--unit-weight-kN-m3"},
                        Case{"--phi-deg 30 --solve factor", "--cohesion-kPa"},
                        Case{"--phi-deg 30 --solve nonsense", "--solve"},
                        Case{"--chart --phi-deg 10:0:5", "--phi-deg"}}) {
    const CliRun r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << c.args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.args;
  }
}

// --kh, the pseudo-static seismic coefficient: 0 is today's result, more lowers
// gamma H / c; out of range refused naming the option and the range; charts take it too.
TEST(CmdBound, SeismicCoefficient) {
  const auto first = [](const CliRun& r) { return nlohmann::json::parse(r.out)["failures"][0]; };
  const CliRun none = run("--phi-deg 34 --json");
  const CliRun zero = run("--phi-deg 34 --kh 0 --json");
  const CliRun some = run("--phi-deg 34 --kh 0.15 --json");
  ASSERT_EQ(none.code, 0);
  ASSERT_EQ(zero.code, 0);
  ASSERT_EQ(some.code, 0) << some.err;
  EXPECT_EQ(first(zero)["gammaH_over_c"], first(none)["gammaH_over_c"]);
  EXPECT_LT(first(some)["gammaH_over_c"].get<double>(), first(zero)["gammaH_over_c"].get<double>());
  EXPECT_EQ(nlohmann::json::parse(some.out)["inputs"]["kh"].get<double>(), 0.15);
  const CliRun bad = run("--phi-deg 34 --kh 1");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--kh"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("[0, 1)"), std::string::npos) << bad.err;
  const CliRun chart = run("--chart --phi-deg 34 --beta-deg 90 --kh 0.15 --json");
  ASSERT_EQ(chart.code, 0) << chart.err;
  EXPECT_EQ(nlohmann::json::parse(chart.out)["points"][0]["gammaH_over_c"], first(some)["gammaH_over_c"]);
}

// The same inputs from a TOML file (--scene); options win; bad keys refused with
// the file, line and key.
TEST(CmdBound, SceneFileGivesTheSameInputs) {
  const fs::path dir = fs::temp_directory_path() / ("demla_bound_scene_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "slope.toml") << "# a slope\nphi_deg = 20\nbeta_deg = 60.0\nheight_m = 10\n"
                                       "unit_weight_kN_m3 = 20\ncohesion_kPa = 50\nfailures = 2\n";
  const CliRun file = run({"--scene", (dir / "slope.toml").string(), "--json"});
  const CliRun opts = run("--phi-deg 20 --beta-deg 60 --height-m 10 --unit-weight-kN-m3 20 --cohesion-kPa 50 "
                          "--failures 2 --json");
  ASSERT_EQ(file.code, 0) << file.err;
  ASSERT_EQ(opts.code, 0) << opts.err;
  const auto jf = nlohmann::json::parse(file.out), jo = nlohmann::json::parse(opts.out);
  EXPECT_EQ(jf["factor_of_safety"], jo["factor_of_safety"]);
  EXPECT_EQ(jf["failures"].size(), 2u);
  EXPECT_EQ(jf["failures"][1]["c_over_gammaH"], jo["failures"][1]["c_over_gammaH"]);
  // An option wins over the file.
  const CliRun over = run({"--scene", (dir / "slope.toml").string(), "--failures", "1", "--json"});
  ASSERT_EQ(over.code, 0) << over.err;
  EXPECT_EQ(nlohmann::json::parse(over.out)["failures"].size(), 1u);
  // Refusals name the file, line, column and key.
  std::ofstream(dir / "bad_key.toml") << "phi_deg = 20\nbeta = 60\n";
  const CliRun k = run({"--scene", (dir / "bad_key.toml").string()});
  EXPECT_EQ(k.code, 2);
  EXPECT_NE(k.err.find((dir / "bad_key.toml").string() + ":2:"), std::string::npos) << k.err;
  EXPECT_NE(k.err.find("key 'beta': unknown key; did you mean 'beta_deg'?"), std::string::npos) << k.err;
  std::ofstream(dir / "bad_value.toml") << "phi_deg = 20\n\nfailures = 0\n";
  const CliRun v = run({"--scene", (dir / "bad_value.toml").string()});
  EXPECT_EQ(v.code, 2);
  EXPECT_NE(v.err.find(":3:"), std::string::npos) << v.err;
  EXPECT_NE(v.err.find("key 'failures'"), std::string::npos) << v.err;
  EXPECT_NE(v.err.find("[1, 1000]"), std::string::npos) << v.err;
  std::ofstream(dir / "syntax.toml") << "phi_deg = = 20\n";
  const CliRun y = run({"--scene", (dir / "syntax.toml").string()});
  EXPECT_EQ(y.code, 2);
  EXPECT_NE(y.err.find("syntax.toml:1:"), std::string::npos) << y.err;
  EXPECT_EQ(lines(y.err), 1) << y.err;
  fs::remove_all(dir);
}

}  // namespace

namespace {

std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

// phi = 0 on gentle slopes: the supremum is Taylor's deep circle, approached as the circle
// deepens without bound; it is reported as such, never as the value on the edge of a box
// (before: 8.05 at beta 0.1, 5.60 at 20.5, "(at search bound)"), and a sequence ends there
// (before: 1000 failures, 991 cascades, L/H = 1110, exit 0).
TEST(CmdBound, ZeroFrictionGentleSlopeIsTaylorsCircleOfUnboundedDepth) {
  for (const char* beta : {"0.1", "20.5"}) {
    const CliRun r = run(std::string("--phi-deg 0 --beta-deg ") + beta + " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(j["failures"].empty()) << beta;
    ASSERT_TRUE(j["unbounded_failure"].is_object()) << beta;
    EXPECT_NEAR(j["unbounded_failure"]["gammaH_over_c"].get<double>(), 5.5202, 1e-4) << beta;
    EXPECT_EQ(j["unbounded_failure"]["index"], 1);
    EXPECT_EQ(j["stop_reason"], "infinite_mechanism");
    EXPECT_EQ(r.err.find("search bound"), std::string::npos) << r.err;
  }
  const CliRun t = run("--phi-deg 0 --beta-deg 20.5 --height-m 10 --unit-weight-kN-m3 20");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("5.5202"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("unbounded depth"), std::string::npos) << t.out;
  EXPECT_EQ(t.out.find("search bound"), std::string::npos) << t.out;
  const CliRun s = run("--phi-deg 0 --failures 1000 --json");
  ASSERT_EQ(s.code, 0) << s.err;
  const auto js = nlohmann::json::parse(s.out);
  ASSERT_EQ(js["failures"].size(), 1u);
  EXPECT_NEAR(js["failures"][0]["gammaH_over_c"].get<double>(), 3.8313, 1e-4);
  EXPECT_LT(js["failures"][0]["L_over_H"].get<double>(), 1.0);
  EXPECT_EQ(js["unbounded_failure"]["index"], 2);
  EXPECT_EQ(js["stop_reason"], "infinite_mechanism");
}

// kh > tan(phi): the level ground itself fails, no cohesion holds the slope. A single run
// refuses with the reason (before: 5.318 at phi 5, kh 0.1; 1.975 at phi 34, kh 0.99, exit 0);
// a chart says so at those points and computes the others.
TEST(CmdBound, SeismicCoefficientBeyondTanPhiIsRefusedWithTheReason) {
  for (const char* args : {"--phi-deg 5 --beta-deg 60 --kh 0.1", "--phi-deg 34 --kh 0.99",
                           "--phi-deg 5 --beta-deg 60 --kh 0.1 --cohesion-kPa 10 --unit-weight-kN-m3 20 --solve height"}) {
    const CliRun r = run(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_TRUE(r.out.empty()) << args << ": " << r.out;
    EXPECT_EQ(lines(r.err), 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find("--kh"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("tan(phi)"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("level ground"), std::string::npos) << r.err;
  }
  const CliRun c = run("--chart --phi-deg 0:10:5 --beta-deg 60 --kh 0.1 --json");
  ASSERT_EQ(c.code, 0) << c.err;
  const auto j = nlohmann::json::parse(c.out);
  ASSERT_EQ(j["points"].size(), 3u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_TRUE(j["points"][k]["gammaH_over_c"].is_null());
    EXPECT_EQ(j["points"][k]["extent"], "unbounded");
    EXPECT_NE(j["points"][k]["reason"].get<std::string>().find("tan(phi)"), std::string::npos);
  }
  EXPECT_GT(j["points"][2]["gammaH_over_c"].get<double>(), 0.0);
  const CliRun t = run("--chart --phi-deg 0:10:5 --beta-deg 60 --kh 0.1");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("unbounded"), std::string::npos) << t.out;
}

// The factor of safety with kh: at c = 0 the pseudo-static infinite slope (before: kh ignored,
// 0.3333); small cohesions solved (before: "could not be bracketed"); beta <= phi accepted,
// since the load makes it fail (before: refused).
TEST(CmdBound, FactorOfSafetyWithSeismicLoad) {
  const auto fos = [](const std::string& args) {
    const CliRun r = run(args + " --height-m 10 --unit-weight-kN-m3 20 --json");
    EXPECT_EQ(r.code, 0) << args << ": " << r.err;
    return r.code == 0 ? nlohmann::json::parse(r.out)["factor_of_safety"].get<double>() : -1.0;
  };
  const double b = 60.0 * std::numbers::pi / 180.0, kh = 0.2;
  const double slab = std::tan(30.0 * std::numbers::pi / 180.0) * (std::cos(b) - kh * std::sin(b)) /
                      (std::sin(b) + kh * std::cos(b));
  EXPECT_NEAR(fos("--phi-deg 30 --beta-deg 60 --kh 0.2 --cohesion-kPa 0"), slab, 1e-12);
  const double f1 = fos("--phi-deg 30 --beta-deg 60 --kh 0.2 --cohesion-kPa 1");
  EXPECT_GT(f1, slab);
  EXPECT_LT(f1, 1.0);
  const double f35 = fos("--phi-deg 35 --beta-deg 35 --kh 0.2 --cohesion-kPa 2");
  EXPECT_GT(f35, 0.0);
  EXPECT_LT(f35, 1.0);
  // Static beta <= phi: the classic cohesionless F = tan(phi) / tan(beta) > 1.
  EXPECT_NEAR(fos("--phi-deg 35 --beta-deg 30 --cohesion-kPa 0"), std::tan(35.0 * std::numbers::pi / 180.0) /
                                                                     std::tan(30.0 * std::numbers::pi / 180.0), 1e-12);
  // A strong slope: F stops where the level ground fails, tan(phi) / kh, and says why.
  const CliRun strong = run("--phi-deg 30 --beta-deg 60 --kh 0.2 --cohesion-kPa 1000 --height-m 10 --unit-weight-kN-m3 20");
  ASSERT_EQ(strong.code, 0) << strong.err;
  EXPECT_NE(strong.out.find("level ground"), std::string::npos) << strong.out;
}

// gamma H that overflows (or underflows) is refused naming the options (before: "inf" kPa
// with exit 0, or a leaked "phi_deg = 90: must be in [0, 90)").
TEST(CmdBound, GammaHOutOfRangeIsRefusedNamingTheOptions) {
  for (const char* args : {"--phi-deg 34 --height-m 1e300 --unit-weight-kN-m3 1e300",
                           "--phi-deg 34 --height-m 1e300 --unit-weight-kN-m3 1e300 --cohesion-kPa 100",
                           "--phi-deg 34 --height-m 1e-300 --unit-weight-kN-m3 1e-300"}) {
    const CliRun r = run(args);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_TRUE(r.out.empty()) << args << ": " << r.out;
    EXPECT_EQ(lines(r.err), 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find("--height-m"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--unit-weight-kN-m3"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("phi_deg"), std::string::npos) << r.err;
  }
  const CliRun c = run("--phi-deg 34 --height-m 1e10 --unit-weight-kN-m3 1e10 --cohesion-kPa 1e-300");
  EXPECT_EQ(c.code, 2);
  EXPECT_NE(c.err.find("--cohesion-kPa"), std::string::npos) << c.err;
}

// A chart too big for the memory is refused before anything is allocated, with the memory it
// needs (before: std::bad_alloc); a big chart shows its progress on stderr.
TEST(CmdBound, BigChartsAreRefusedUpFrontOrShowProgress) {
  const CliRun r = run("--chart --phi-deg 0:89:0.01 --beta-deg 0.01:90:0.01");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--chart"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("GB"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("80109000 points"), std::string::npos) << r.err;  // 8901 x 9000
  const CliRun big = run("--chart --phi-deg 30:40:1 --beta-deg 45:90:0.5 --json");  // 11 x 91 = 1001 points
  ASSERT_EQ(big.code, 0) << big.err;
  EXPECT_EQ(nlohmann::json::parse(big.out)["points"].size(), 1001u);
  EXPECT_NE(big.err.find("1001 of 1001 points"), std::string::npos) << big.err;
}

// The terminal chart table marks what the CSV flags: a point on an outer bound of the largest
// search box (phi = 1e-12 deg on a 0.001 deg slope: the spiral's optimum lies farther than the
// largest box), and a supremum approached by circles of unbounded depth.
TEST(CmdBound, ChartTableMarksBoundAndUnboundedDepthPoints) {
  const CliRun j = run("--chart --phi-deg 1e-12 --beta-deg 0.001 --json");
  ASSERT_EQ(j.code, 0) << j.err;
  ASSERT_EQ(nlohmann::json::parse(j.out)["points"][0]["at_search_bound"], true);
  const CliRun t = run("--chart --phi-deg 1e-12 --beta-deg 0.001");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("*"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("search box"), std::string::npos) << t.out;
  const CliRun d = run("--chart --phi-deg 0:10:10 --beta-deg 30");
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_NE(d.out.find("5.5202^"), std::string::npos) << d.out;
  EXPECT_NE(d.out.find("unbounded depth"), std::string::npos) << d.out;
  EXPECT_EQ(d.out.find("*"), std::string::npos) << d.out;
}

// A bad value in a --scene file is reported at its FILE:LINE:COL with the key (before: as the
// command-line option).
TEST(CmdBound, SceneFileValuesAreRefusedAtTheirLine) {
  const fs::path dir = fs::temp_directory_path() / ("demla_bound_scene_values_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  struct Case {
    const char* text;
    const char* at;
    const char* key;
  };
  for (const Case& c : {Case{"phi_deg = 95\n", ":1:", "phi_deg"}, Case{"\nphi_deg = \"abc\"\n", ":2:", "phi_deg"},
                        Case{"phi_deg = 34\nbeta_deg = 20\n", ":2:", "beta_deg"},
                        Case{"phi_deg = 34\nkh = 0.9\n", ":2:", "kh"},
                        Case{"phi_deg = 34\nheight_m = 1e300\nunit_weight_kN_m3 = 1e300\n", ":2:", "height_m"}}) {
    std::ofstream(dir / "s.toml") << c.text;
    const CliRun r = run({"--scene", (dir / "s.toml").string()});
    EXPECT_EQ(r.code, 2) << c.text;
    EXPECT_EQ(lines(r.err), 1) << c.text << r.err;
    EXPECT_NE(r.err.find((dir / "s.toml").string() + c.at), std::string::npos) << c.text << r.err;
    EXPECT_NE(r.err.find(std::string("key '") + c.key + "'"), std::string::npos) << c.text << r.err;
  }
  fs::remove_all(dir);
}

// F < 1: the just-critical strengths are higher than the slope's own; the labels must not say
// "reduced", and the JSON no negative cohesion drop (before: both).
TEST(CmdBound, FactorBelowOneIsLabelledAsIncreasedStrengths) {
  const std::string args = "--phi-deg 20 --beta-deg 60 --height-m 10 --unit-weight-kN-m3 20 --cohesion-kPa 10";
  const CliRun r = run(args + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const double f = j["factor_of_safety"].get<double>();
  ASSERT_LT(f, 1.0);
  const auto& d = j["factor_of_safety_details"];
  EXPECT_NEAR(d["cohesion_factored_kPa"].get<double>(), 10.0 / f, 1e-12);
  EXPECT_GT(d["phi_factored_deg"].get<double>(), 20.0);
  EXPECT_EQ(d["strengths"], "increased");
  EXPECT_TRUE(d["cohesion_drop_to_first_failure_kPa"].is_null());
  EXPECT_NEAR(d["cohesion_shortfall_kPa"].get<double>(), d["critical_cohesion_kPa"].get<double>() - 10.0, 1e-9);
  EXPECT_GT(d["cohesion_shortfall_kPa"].get<double>(), 0.0);
  for (auto it = d.begin(); it != d.end(); ++it) EXPECT_EQ(it.key().find("reduced"), std::string::npos) << it.key();
  const CliRun t = run(args);
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_EQ(t.out.find("reduced"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("increased"), std::string::npos) << t.out;
}

// A factor-of-safety run prints the factor, not a weathering table it was not asked for
// (before: the table of the first failure followed); --failures asks for it.
TEST(CmdBound, FactorOfSafetyRunPrintsNoUnrequestedWeatheringTable) {
  const std::string args = "--phi-deg 20 --beta-deg 60 --height-m 10 --unit-weight-kN-m3 20 --cohesion-kPa 50";
  const CliRun r = run(args);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("F = "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("c/(gamma H)   gamma H/c"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("stop: "), std::string::npos) << r.out;
  const CliRun w = run(args + " --failures 2");
  ASSERT_EQ(w.code, 0) << w.err;
  EXPECT_NE(w.out.find("c/(gamma H)   gamma H/c"), std::string::npos) << w.out;
}

// The optimiser statuses in bound.csv (MAXEVAL_REACHED: the global pass spent its budget, as
// designed) are explained beside it (before: not at all).
TEST(CmdBound, CsvStatusesAreExplained) {
  const fs::path dir = fs::temp_directory_path() / ("demla_bound_columns_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const CliRun r = run("--phi-deg 34 --failures 2 --out " + dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string csv = slurp(dir / "bound.csv");
  ASSERT_NE(csv.find("MAXEVAL_REACHED"), std::string::npos) << csv;
  const std::string doc = slurp(dir / "bound_columns.txt");
  EXPECT_NE(doc.find("MAXEVAL_REACHED"), std::string::npos) << doc;
  const std::string header = first_line(csv);
  for (std::size_t a = 0, b = 0; a < header.size(); a = b + 1) {
    b = std::min(header.find(',', a), header.size());
    EXPECT_NE(doc.find(header.substr(a, b - a)), std::string::npos) << header.substr(a, b - a);
  }
  fs::remove_all(dir);
}

}  // namespace

// --L-window F: each failure's L window in the table and the JSON ("L_over_H_window"), for the
// first failure and each of a sequence; F outside (0, 1) is refused naming the option, and the
// scene key L_window sets it.
TEST(CmdBound, LWindowPerFailureInTheJsonAndTheTable) {
  const CliRun r = run("--phi-deg 34 --failures 3 --L-window 0.01 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["inputs"]["L_window"].get<double>(), 0.01);
  ASSERT_EQ(j["failures"].size(), 3u);
  double prev_lo = 0.0;
  for (const auto& f : j["failures"]) {
    ASSERT_TRUE(f["L_over_H_window"].is_array()) << f.dump();
    const double lo = f["L_over_H_window"][0].get<double>(), hi = f["L_over_H_window"][1].get<double>();
    EXPECT_LT(lo, f["L_over_H"].get<double>());
    EXPECT_GT(hi, f["L_over_H"].get<double>());
    EXPECT_GT(lo, prev_lo);  // each window behind the last one's start
    EXPECT_EQ(f["L_over_H_window_details"]["ends"][0], "root");
    EXPECT_FALSE(f["L_over_H_window_details"]["second_region"].get<bool>());
    prev_lo = lo;
  }
  EXPECT_NEAR(j["failures"][0]["L_over_H_window"][0].get<double>(), 0.3932, 1e-4);
  EXPECT_NEAR(j["failures"][0]["L_over_H_window"][1].get<double>(), 0.5334, 1e-4);
  const CliRun t = run("--phi-deg 34 --L-window 0.01");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("L/H within 1 %"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("[0.3932, 0.5334]"), std::string::npos) << t.out;
  // Without it: no window key at all.
  const auto none = nlohmann::json::parse(run("--phi-deg 34 --json").out);
  EXPECT_FALSE(none["failures"][0].contains("L_over_H_window"));
  EXPECT_TRUE(none["inputs"]["L_window"].is_null());
  for (const char* bad : {"0", "1", "-0.1", "1.5", "abc", "nan"}) {
    const CliRun b = run({"--phi-deg", "34", "--L-window", bad});
    EXPECT_EQ(b.code, 2) << bad;
    EXPECT_EQ(lines(b.err), 1) << bad << b.err;
    EXPECT_NE(b.err.find("--L-window"), std::string::npos) << bad << b.err;
  }
  const fs::path dir = fs::temp_directory_path() / ("demla_bound_L_window_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "w.toml") << "phi_deg = 34\nL_window = 0.05\n";
  const CliRun s = run({"--scene", (dir / "w.toml").string(), "--json"});
  ASSERT_EQ(s.code, 0) << s.err;
  const auto js = nlohmann::json::parse(s.out);
  EXPECT_EQ(js["inputs"]["L_window"].get<double>(), 0.05);
  EXPECT_LT(js["failures"][0]["L_over_H_window"][0].get<double>(), 0.3932);
  std::ofstream(dir / "w.toml") << "phi_deg = 34\nL_window = 2\n";
  const CliRun sb = run({"--scene", (dir / "w.toml").string()});
  EXPECT_EQ(sb.code, 2);
  EXPECT_NE(sb.err.find("key 'L_window'"), std::string::npos) << sb.err;
  fs::remove_all(dir);
}

// Cracks: --crack-depth-over-H 0 is the intact result bit for bit; --crack open at phi = 34,
// beta = 75 finds the inner optimum (d = 0.4195 H, gamma H/c = 9.4239); a cut-off of 0 kPa is
// the open crack; the JSON names the crack of each failure; bad or clashing inputs are refused
// naming the option.
TEST(CmdBound, CracksInTheTableAndTheJson) {
  const auto intact = nlohmann::json::parse(run("--phi-deg 34 --failures 2 --json").out);
  const CliRun zero = run("--phi-deg 34 --failures 2 --crack-depth-over-H 0 --json");
  ASSERT_EQ(zero.code, 0) << zero.err;
  const auto jz = nlohmann::json::parse(zero.out);
  for (std::size_t k = 0; k < 2; ++k)
    EXPECT_EQ(jz["failures"][k]["c_over_gammaH"].get<double>(), intact["failures"][k]["c_over_gammaH"].get<double>());
  EXPECT_TRUE(jz["failures"][0]["crack"].is_null());
  EXPECT_FALSE(intact["failures"][0].contains("crack"));
  EXPECT_EQ(intact["inputs"]["crack"]["mode"], "none");
  const CliRun open = run("--phi-deg 34 --beta-deg 75 --crack open --json");
  ASSERT_EQ(open.code, 0) << open.err;
  const auto jo = nlohmann::json::parse(open.out);
  EXPECT_EQ(jo["inputs"]["crack"]["mode"], "free_depth");
  const auto& f = jo["failures"][0];
  EXPECT_NEAR(f["gammaH_over_c"].get<double>(), 9.4239, 1e-3);
  EXPECT_NEAR(f["crack"]["depth_over_H"].get<double>(), 0.4195, 2e-3);
  EXPECT_FALSE(f["crack"]["depth_at_search_bound"].get<bool>());
  EXPECT_NEAR(f["crack"]["tip_over_H"][1].get<double>(), 1.0 - f["crack"]["depth_over_H"].get<double>(), 1e-9);
  EXPECT_NEAR(f["L_over_H"].get<double>(), f["crack"]["mouth_over_H"][0].get<double>() - std::tan(15.0 * std::numbers::pi / 180.0), 1e-9);
  const auto jt = nlohmann::json::parse(
      run("--phi-deg 34 --beta-deg 75 --tension-cutoff-kPa 0 --height-m 10 --unit-weight-kN-m3 20 --json").out);
  EXPECT_EQ(jt["failures"][0]["c_over_gammaH"].get<double>(), f["c_over_gammaH"].get<double>());
  // The L window of a cracked failure is about its mouth.
  const auto jw = nlohmann::json::parse(run("--phi-deg 34 --crack-depth-over-H 0.3 --L-window 0.01 --json").out);
  EXPECT_NEAR(jw["failures"][0]["L_over_H_window"][0].get<double>(), 0.3176, 1e-4);
  EXPECT_NEAR(jw["failures"][0]["L_over_H_window"][1].get<double>(), 0.4054, 1e-4);
  const CliRun table = run("--phi-deg 34 --crack-depth-over-H 0.3");
  EXPECT_NE(table.out.find("crack d/H = 0.3 (open)"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("5.7388"), std::string::npos) << table.out;
  struct Bad {
    const char* args;
    const char* option;
  };
  for (const Bad& b : {Bad{"--phi-deg 34 --crack-depth-over-H 1", "--crack-depth-over-H"},
                       Bad{"--phi-deg 34 --crack-depth-over-H -0.1", "--crack-depth-over-H"},
                       Bad{"--phi-deg 34 --crack shut", "--crack"},
                       Bad{"--phi-deg 34 --crack open --crack-depth-over-H 0.2", "--crack"},
                       Bad{"--phi-deg 34 --tension-cutoff-kPa 10", "--tension-cutoff-kPa"},
                       Bad{"--phi-deg 34 --tension-cutoff-kPa -1 --height-m 10 --unit-weight-kN-m3 20", "--tension-cutoff-kPa"},
                       Bad{"--chart --phi-deg 34 --tension-cutoff-kPa 1", "--chart"}}) {
    const CliRun r = run(b.args);
    EXPECT_EQ(r.code, 2) << b.args;
    EXPECT_EQ(lines(r.err), 1) << b.args << r.err;
    EXPECT_NE(r.err.find(b.option), std::string::npos) << b.args << r.err;
  }
}

// A chart with a crack: each point equals a single run with the same crack bit for bit.
TEST(CmdBound, ChartWithACrackEqualsSingleRuns) {
  for (const std::string crack : {"--crack-depth-over-H 0.3", "--crack open"}) {
    const CliRun r = run("--chart --phi-deg 20:34:14 --beta-deg 75:90:15 --json " + crack);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["crack"]["mode"], crack == "--crack open" ? "free_depth" : "given_depth");
    ASSERT_EQ(j["points"].size(), 4u);
    for (const auto& p : j["points"]) {
      char args[96];
      std::snprintf(args, sizeof args, "--phi-deg %g --beta-deg %g --json ", p["phi_deg"].get<double>(),
                    p["beta_deg"].get<double>());
      const auto single = nlohmann::json::parse(run(args + crack).out);
      EXPECT_EQ(p["gammaH_over_c"].get<double>(), single["failures"][0]["gammaH_over_c"].get<double>()) << args << crack;
      EXPECT_EQ(p["crack_depth_over_H"].get<double>(), single["failures"][0]["crack"]["depth_over_H"].get<double>());
    }
  }
  const CliRun t = run("--chart --phi-deg 34 --beta-deg 75 --crack open");
  EXPECT_NE(t.out.find("an open crack of the most critical depth"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("9.4239"), std::string::npos) << t.out;
}

// The factor of safety with a crack: depth 0 is the intact F bit for bit; a crack lowers F, a
// cut-off (T/c kept) lies between the open crack of free depth and the intact slope.
TEST(CmdBound, FactorOfSafetyWithACrack) {
  const std::string slope = "--phi-deg 34 --height-m 40 --unit-weight-kN-m3 20 --cohesion-kPa 150 --json ";
  const auto fos = [&](const std::string& more) {
    const CliRun r = run(slope + more);
    EXPECT_EQ(r.code, 0) << more << r.err;
    return nlohmann::json::parse(r.out)["factor_of_safety"].get<double>();
  };
  const double intact = fos("");
  EXPECT_EQ(fos("--crack-depth-over-H 0"), intact);
  const double cracked = fos("--crack-depth-over-H 0.3");
  EXPECT_LT(cracked, intact);
  const double open = fos("--crack open");
  const double cut = fos("--tension-cutoff-kPa 75");
  EXPECT_LT(open, cut);
  EXPECT_LT(cut, intact);
}

// The crack options as --scene keys, and a bad one refused at its line.
TEST(CmdBound, CrackSceneKeys) {
  const fs::path dir = fs::temp_directory_path() / ("demla_bound_crack_scene_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "c.toml") << "phi_deg = 34\ncrack_depth_over_H = 0.3\n";
  const CliRun given = run({"--scene", (dir / "c.toml").string(), "--json"});
  ASSERT_EQ(given.code, 0) << given.err;
  EXPECT_NEAR(nlohmann::json::parse(given.out)["failures"][0]["gammaH_over_c"].get<double>(), 5.7388, 1e-4);
  std::ofstream(dir / "o.toml") << "phi_deg = 34\nbeta_deg = 75\ncrack = \"open\"\n";
  const CliRun open = run({"--scene", (dir / "o.toml").string(), "--json"});
  ASSERT_EQ(open.code, 0) << open.err;
  EXPECT_EQ(nlohmann::json::parse(open.out)["inputs"]["crack"]["mode"], "free_depth");
  std::ofstream(dir / "t.toml") << "phi_deg = 34\nheight_m = 40\nunit_weight_kN_m3 = 20\ntension_cutoff_kPa = 11\n";
  const CliRun cut = run({"--scene", (dir / "t.toml").string(), "--json"});
  ASSERT_EQ(cut.code, 0) << cut.err;
  EXPECT_NEAR(nlohmann::json::parse(cut.out)["inputs"]["crack"]["tension_over_gammaH"].get<double>(), 11.0 / 800.0, 1e-15);
  std::ofstream(dir / "b.toml") << "phi_deg = 34\ncrack = \"closed\"\n";
  const CliRun bad = run({"--scene", (dir / "b.toml").string()});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find((dir / "b.toml").string() + ":2:"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("key 'crack'"), std::string::npos) << bad.err;
  fs::remove_all(dir);
}

// Weathering fronts: per failure the time in years and L/H (table and --json), the
// cohesionless layer of sharp fronts with its closed-form onset, the same keys in a --scene
// file, and bad input refused naming the option (exit 2).
namespace {

TEST(CmdBound, WeatheringFrontsPrintTheFailuresInTime) {
  const std::string cliff = "--phi-deg 34 --height-m 40 --unit-weight-kN-m3 20 --failures 3 ";
  const std::string smooth = "--fronts-c-ini-kPa 150 --fronts-vy-m-per-yr 0.007 --fronts-vx-m-per-yr 0.0035 --fronts-vD-per-yr 8.8e-5";
  const CliRun j = run(cliff + smooth + " --json");
  ASSERT_EQ(j.code, 0) << j.err;
  const auto rec = nlohmann::json::parse(j.out);
  ASSERT_GE(rec["failures"].size(), 1u);
  double t_prev = 0.0, l_prev = 0.0;
  for (const auto& f : rec["failures"]) {
    EXPECT_GT(f["time_yr"].get<double>(), t_prev);
    EXPECT_GT(f["L_over_H"].get<double>(), l_prev);
    // At its time the profile needs exactly the fronts' c_ini / (gamma H) = 150 / 800.
    EXPECT_NEAR(f["c_ini_over_gammaH_needed"].get<double>(), 0.1875, 1e-9);
    t_prev = f["time_yr"].get<double>();
    l_prev = f["L_over_H"].get<double>();
  }
  EXPECT_NEAR(rec["fronts"]["delta_y_m"].get<double>(), 0.007 / 8.8e-5, 1e-9);
  const CliRun t = run(cliff + smooth);
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("time_yr"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("L/H"), std::string::npos) << t.out;
  // Sharp fronts (the paper's clay): a cohesionless layer at the crest at sqrt(2) vD t = 1.
  const CliRun sharp = run(cliff + "--fronts-c-ini-kPa 500 --fronts-vy-m-per-yr 0.7 --fronts-vx-m-per-yr 0.35 "
                                   "--fronts-vD-per-yr 0.61 --json");
  ASSERT_EQ(sharp.code, 0) << sharp.err;
  const auto s = nlohmann::json::parse(sharp.out);
  EXPECT_EQ(s["stop"], "cohesionless_layer");
  EXPECT_TRUE(s["failures"].empty());
  EXPECT_NEAR(s["cohesionless_layer"]["onset_time_yr"].get<double>(), 1.0 / (std::sqrt(2.0) * 0.61), 1e-9);
  EXPECT_DOUBLE_EQ(s["cohesionless_layer"]["face_retreat_rate_m_per_yr"].get<double>(), 0.35);
  // The same inputs from a --scene file.
  const fs::path scene = fs::temp_directory_path() / ("demla_fronts_" + std::to_string(::getpid()) + ".toml");
  {
    std::ofstream out(scene);
    out << "phi_deg = 34\nheight_m = 40\nunit_weight_kN_m3 = 20\nfailures = 3\nfronts_c_ini_kPa = 500\n"
           "fronts_vy_m_per_yr = 0.7\nfronts_vx_m_per_yr = 0.35\nfronts_vD_per_yr = 0.61\n";
  }
  const CliRun from_file = run({"--scene", scene.string(), "--json"});
  fs::remove(scene);
  ASSERT_EQ(from_file.code, 0) << from_file.err;
  EXPECT_EQ(nlohmann::json::parse(from_file.out)["cohesionless_layer"], s["cohesionless_layer"]);
}

TEST(CmdBound, WeatheringFrontsRefuseBadInputNamingTheOption) {
  const std::string cliff = "--phi-deg 34 --height-m 40 --unit-weight-kN-m3 20 ";
  struct Case {
    std::string args;
    const char* option;
  };
  const Case cases[] = {
      {cliff + "--fronts-c-ini-kPa 0 --fronts-vD-per-yr 0.61", "--fronts-c-ini-kPa"},
      {cliff + "--fronts-c-ini-kPa 500 --fronts-vD-per-yr 0", "--fronts-vD-per-yr"},
      {cliff + "--fronts-c-ini-kPa 500 --fronts-vD-per-yr 0.61 --fronts-vx-m-per-yr -1", "--fronts-vx-m-per-yr"},
      {cliff + "--fronts-c-ini-kPa 500 --fronts-vD-per-yr 0.61 --fronts-vy-m-per-yr nan", "--fronts-vy-m-per-yr"},
      {cliff + "--fronts-c-ini-kPa 500", "--fronts-vD-per-yr"},
      {"--phi-deg 34 --unit-weight-kN-m3 20 --fronts-c-ini-kPa 500 --fronts-vD-per-yr 0.61", "--height-m"},
      {cliff + "--fronts-c-ini-kPa 500 --fronts-vD-per-yr 0.61 --cohesion-kPa 100", "--fronts-c-ini-kPa"},
  };
  for (const Case& c : cases) {
    const CliRun r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.args << ": " << r.out;
    EXPECT_EQ(lines(r.err), 1) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.option), std::string::npos) << c.args << ": " << r.err;
  }
}

}  // namespace

// --cliff FILE: the LA of a DEM cliff file, its H, gamma, phi and fronts, the same record as
// the options that say them (the shipped set (b) scene, delta_y = 80 m: vD = vy / 80); an
// option wins over the file; a uniform cliff file gives its H, gamma and phi alone; and --cliff
// with --scene is refused.
TEST(CmdBound, CliffFileGivesTheLaOfTheSameCliffAndFronts) {
  const std::string b80 = std::string(DEMLA_SOURCE_DIR) + "/data/scenes/cliff-nonuniform-b-dy80.toml";
  const CliRun a = run({"--cliff", b80, "--failures", "2", "--json"});
  ASSERT_EQ(a.code, 0) << a.err;
  const CliRun b = run("--phi-deg 34 --height-m 40 --unit-weight-kN-m3 20 --failures 2 --fronts-c-ini-kPa 150 "
                       "--fronts-vy-m-per-yr 0.007 --fronts-vx-m-per-yr 0.0035 --fronts-vD-per-yr 8.75e-5 --json");
  ASSERT_EQ(b.code, 0) << b.err;
  const nlohmann::json ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
  ASSERT_EQ(ja["failures"].size(), 2u) << a.out;
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_NEAR(ja["failures"][k]["time_yr"].get<double>(), jb["failures"][k]["time_yr"].get<double>(), 1e-9);
    EXPECT_EQ(ja["failures"][k]["L_over_H"], jb["failures"][k]["L_over_H"]);
  }
  const CliRun c = run({"--cliff", b80, "--phi-deg", "30", "--failures", "1", "--json"});
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_EQ(nlohmann::json::parse(c.out)["phi_deg"], 30.0) << c.out;
  const CliRun u = run({"--cliff", std::string(DEMLA_SOURCE_DIR) + "/data/scenes/cliff-uniform-small.toml", "--json"});
  ASSERT_EQ(u.code, 0) << u.err;
  EXPECT_NEAR(nlohmann::json::parse(u.out)["failures"][0]["c_over_gammaH"].get<double>(), 0.137659, 1e-5) << u.out;
  const CliRun x = run({"--cliff", b80, "--scene", b80});
  EXPECT_EQ(x.code, 2);
  EXPECT_NE(x.err.find("--scene"), std::string::npos) << x.err;
}
