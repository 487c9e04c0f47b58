// `demla tension` (compare/app/cmd_tension.cpp) as the built binary, on a small specimen: its
// JSON (sigma_t, the calibration's c of the same c_mu and their ratio), the table, and the
// refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "demla/experiments/calibration_fit.hpp"
#include "demla_test/cli.hpp"
#include "demla_test/scratch.hpp"

namespace {

namespace fs = std::filesystem;

using demla::test::run_demla;
using nlohmann::json;

// A 0.04 m specimen (about 60 discs): sigma_t > 0, the ratio is sigma_t over the paper's
// cohesion law's c of this c_mu (independently: c = K3 c_mu / tan^K4 with K3 = 775, K4 = 0.6).
TEST(CmdTension, SmallSpecimenGivesTheRatioOfTensionToCohesion) {
  const auto r = run_demla({"tension", "--tan-phi-mu", "0.3", "--c-mu-N-per-m", "100", "--side-m", "0.04",
                            "--calibration", "paper", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["schema"], "demla.tension/1");
  EXPECT_TRUE(j["peaked"].get<bool>());
  const double sigma = j["sigma_t_kPa"].get<double>();
  EXPECT_GT(sigma, 0.0);
  const double c_kPa = 775.0 * 100.0 / std::pow(0.3, 0.6) / 1e3;
  EXPECT_NEAR(j["cohesion_kPa"].get<double>(), c_kPa, 1e-9 * c_kPa);
  EXPECT_NEAR(j["tension_over_cohesion"].get<double>(), sigma / c_kPa, 1e-12);
  EXPECT_NEAR(j["t_mu_N_per_m"].get<double>(), 100.0 / 0.3, 1e-9);
  // The table, and --result: the same record in a file, as the calibration sweep reads it.
  const fs::path result = demla::test::scratch_dir("cmd_tension", "result") / "tension.json";
  fs::remove(result);
  const auto t = run_demla({"tension", "--tan-phi-mu", "0.3", "--c-mu-N-per-m", "100", "--side-m", "0.04",
                            "--calibration", "paper", "--result", result.string()});
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("T / c = "), std::string::npos) << t.out;
  const std::vector<demla::dem::calibration::TensionResult> back = demla::dem::calibration::load_tension_results({result});
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].sigma_t_kPa, sigma);
  EXPECT_EQ(back[0].tan_phi_mu, 0.3);
  EXPECT_TRUE(back[0].peaked);
}

TEST(CmdTension, BadInputExits2NamingTheOption) {
  const auto none = run_demla({"tension", "--tan-phi-mu", "0.3"});
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("--c-mu-N-per-m"), std::string::npos) << none.err;
  const auto zero = run_demla({"tension", "--tan-phi-mu", "0", "--c-mu-N-per-m", "500"});
  EXPECT_EQ(zero.code, 2);
  EXPECT_NE(zero.err.find("--tan-phi-mu"), std::string::npos) << zero.err;
  const auto cal = run_demla({"tension", "--tan-phi-mu", "0.3", "--c-mu-N-per-m", "500", "--calibration", "/nonexistent.txt"});
  EXPECT_EQ(cal.code, 2);
  EXPECT_NE(cal.err.find("--calibration"), std::string::npos) << cal.err;
}

}  // namespace
