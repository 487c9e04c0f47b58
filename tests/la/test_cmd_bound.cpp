// The `demla bound` command line, run as the built binary: JSON and table output, the files of
// --out, and one-line errors with a non-zero exit for every kind of bad input.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <sys/wait.h>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int code = -1;
  std::string out;
  std::string err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CliRun run(const std::string& args) {
  const fs::path dir = fs::temp_directory_path() / ("demla_bound_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string cmd = std::string(DEMLA_BINARY) + " bound " + args + " > " + (dir / "out").string() + " 2> " +
                          (dir / "err").string();
  CliRun r;
  const int status = std::system(cmd.c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(dir / "out");
  r.err = slurp(dir / "err");
  return r;
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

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
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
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
      {"--phi-deg 34 --height-m 0", "--height-m", "(0, inf)"},
      {"--phi-deg 34 --height-m -40", "--height-m", "(0, inf)"},
      {"--phi-deg 34 --height-m inf", "--height-m", "(0, inf)"},
      {"--phi-deg 34 --unit-weight-kN-m3 0", "--unit-weight-kN-m3", "(0, inf)"},
      {"--phi-deg 34 --unit-weight-kN-m3 NaN", "--unit-weight-kN-m3", "(0, inf)"},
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

}  // namespace
