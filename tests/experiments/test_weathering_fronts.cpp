// The weathering fronts' damage and keys (dem/experiments/src/weathering_fronts.cpp): the
// damage at chosen points against the paper's eqs. 4-7 written out by hand, the reach of each
// front, the cap, zero speeds, the fully weathered time; the cliff file's [fronts] keys
// (cliff.cpp reads them) and their refusals naming the key.
#include "demla/experiments/weathering_fronts.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <limits>
#include <stdexcept>
#include <string>

#include "demla/dem/scene_io.hpp"
#include "demla/experiments/cliff.hpp"
#include "demla_test/scratch.hpp"

using namespace demla::dem;

namespace {

constexpr double kH = 40.0;

FrontsSpec clay() {
  FrontsSpec f;  // set (a): vy = 0.7 m/yr, vx = 0.5 vy, vD = 0.61 /yr
  f.c_ini_Pa = 500e3;
  f.vx_m_per_yr = 0.35;
  f.vy_m_per_yr = 0.7;
  f.vD_per_yr = 0.61;
  return f;
}

// Eq. 5 with eq. 7 as the paper writes it: (front - distance) / delta, clipped.
double ramp(double v, double vD, double t, double distance) {
  const double delta = v / vD;
  return std::clamp((v * t - distance) / delta, 0.0, 1.0);
}

}  // namespace

TEST(WeatheringFronts, RampWidthsAreTheSpeedsOverTheDamageRate) {
  const FrontsSpec f = clay();
  EXPECT_DOUBLE_EQ(f.delta_x_m(), 0.35 / 0.61);
  EXPECT_DOUBLE_EQ(f.delta_y_m(), 0.7 / 0.61);
  FrontsSpec g = f;
  g.time_scale_C = 1e8;
  EXPECT_DOUBLE_EQ(g.years_per_sim_second(), 1e8 / (365.25 * 86400.0));
}

// Points inside each ramp, in both, beyond both, and where the combination is capped.
TEST(WeatheringFronts, DamageAtChosenPointsIsThePapersFormula) {
  const FrontsSpec f = clay();
  const double t = 10.0;  // vx t = 3.5 m, vy t = 7 m; delta_x = 0.574 m, delta_y = 1.148 m
  // Only the vertical front: deep below the top's front (d_top = 20 m), in the face's ramp.
  {
    const FrontsDamage d = fronts_damage(f, kH, 3.2, 20.0, t);
    EXPECT_NEAR(d.Dx, ramp(0.35, 0.61, t, 3.2), 1e-12);
    EXPECT_GT(d.Dx, 0.0);
    EXPECT_LT(d.Dx, 1.0);
    EXPECT_EQ(d.Dy, 0.0);
    EXPECT_NEAR(d.D, d.Dx, 1e-15);
  }
  // Only the horizontal front: far behind the face (d_face = 30 m), in the top's ramp.
  {
    const FrontsDamage d = fronts_damage(f, kH, 30.0, 6.5, t);
    EXPECT_EQ(d.Dx, 0.0);
    EXPECT_NEAR(d.Dy, ramp(0.7, 0.61, t, 6.5), 1e-12);
    EXPECT_NEAR(d.D, d.Dy, 1e-15);
  }
  // Both ramps on, the sum of squares below 1: D = sqrt(Dx^2 + Dy^2).
  {
    const double df = 3.4, dt = 6.9;
    const FrontsDamage d = fronts_damage(f, kH, df, dt, t);
    const double dx = ramp(0.35, 0.61, t, df), dy = ramp(0.7, 0.61, t, dt);
    ASSERT_LT(dx * dx + dy * dy, 1.0);
    EXPECT_NEAR(d.D, std::sqrt(dx * dx + dy * dy), 1e-12);
  }
  // Both ramps at 0.8: sqrt(1.28) capped at 1.
  {
    const double df = 3.5 - 0.8 * f.delta_x_m(), dt = 7.0 - 0.8 * f.delta_y_m();
    const FrontsDamage d = fronts_damage(f, kH, df, dt, t);
    EXPECT_NEAR(d.Dx, 0.8, 1e-12);
    EXPECT_NEAR(d.Dy, 0.8, 1e-12);
    EXPECT_EQ(d.D, 1.0);
  }
  // Ahead of both fronts: intact; behind both ramps: fully weathered.
  EXPECT_EQ(fronts_damage(f, kH, 10.0, 20.0, t).D, 0.0);
  EXPECT_EQ(fronts_damage(f, kH, 1.0, 2.0, t).D, 1.0);
  // t = 0: intact everywhere in the body.
  EXPECT_EQ(fronts_damage(f, kH, 0.0, 0.0, 0.0).D, 0.0);
}

// The fronts reach only the cliff: the face's front not below the toe level (d_top > H), the
// top's not in front of the original face (d_face < 0).
TEST(WeatheringFronts, EachFrontActsOnlyOnItsOwnSurface) {
  const FrontsSpec f = clay();
  const double t = 200.0;  // both fronts far in
  EXPECT_EQ(fronts_damage(f, kH, 1.0, kH + 0.01, t).Dx, 0.0);
  EXPECT_EQ(fronts_damage(f, kH, 1.0, kH, t).Dx, 1.0);
  EXPECT_EQ(fronts_damage(f, kH, -0.01, 1.0, t).Dy, 0.0);
  EXPECT_EQ(fronts_damage(f, kH, 0.0, 1.0, t).Dy, 1.0);
}

TEST(WeatheringFronts, AZeroSpeedMakesItsRampZeroEverywhere) {
  FrontsSpec f = clay();
  f.vx_m_per_yr = 0.0;
  for (double df : {-1.0, 0.0, 0.5, 10.0}) {
    EXPECT_EQ(fronts_damage(f, kH, df, 30.0, 100.0).Dx, 0.0);
  }
  f.vy_m_per_yr = 0.0;
  EXPECT_EQ(fronts_damage(f, kH, 0.0, 0.0, 1e6).D, 0.0);
  EXPECT_EQ(fronts_fully_weathered_yr(f, kH, 120.0), std::numeric_limits<double>::infinity());
}

// D = 1 over the whole body once the faster-finishing front's ramp has passed its far side.
TEST(WeatheringFronts, FullyWeatheredTimeIsWhenARampPassesTheBody) {
  const FrontsSpec f = clay();
  const double behind = 120.0;
  const double t = fronts_fully_weathered_yr(f, kH, behind);
  EXPECT_NEAR(t, std::min(behind / 0.35, kH / 0.7) + 1.0 / 0.61, 1e-9);
  EXPECT_EQ(fronts_damage(f, kH, behind, kH, t).D, 1.0);
  EXPECT_LT(fronts_damage(f, kH, behind, kH, 0.99 * t).D, 1.0);
}

TEST(WeatheringFronts, ValidateNamesTheKey) {
  auto message = [](FrontsSpec f) {
    try {
      validate_fronts(f);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  FrontsSpec f = clay();
  EXPECT_EQ(message(f), "");
  f.vD_per_yr = 0.0;
  EXPECT_NE(message(f).find("'fronts.vD_per_yr'"), std::string::npos) << message(f);
  f = clay();
  f.vx_m_per_yr = -1.0;
  EXPECT_NE(message(f).find("'fronts.vx_m_per_yr'"), std::string::npos);
  f = clay();
  f.time_scale_C = 0.0;
  EXPECT_NE(message(f).find("'fronts.time_scale_C'"), std::string::npos);
  f = clay();
  f.c_ini_Pa = -5.0;
  EXPECT_NE(message(f).find("'fronts.c_ini_kPa'"), std::string::npos);
}

// The shipped scenes: the paper's sets (a) and (b) as the cliff file's [fronts] keys.
TEST(WeatheringFronts, ShippedScenesHoldThePapersFronts) {
  const std::filesystem::path dir = std::filesystem::path(DEMLA_SOURCE_DIR) / "data/scenes";
  struct Case {
    const char* file;
    double c_ini_kPa, vx, vy, vD;
  };
  for (const Case& c : {Case{"cliff-nonuniform-small.toml", 500, 0.35, 0.7, 0.61},
                        Case{"cliff-nonuniform-a-vx01.toml", 500, 0.07, 0.7, 0.61},
                        Case{"cliff-nonuniform-a-vx05.toml", 500, 0.35, 0.7, 0.61},
                        Case{"cliff-nonuniform-b-dy20.toml", 150, 0.0035, 0.007, 0.007 / 20.0},
                        Case{"cliff-nonuniform-b-dy80.toml", 150, 0.0035, 0.007, 0.007 / 80.0}}) {
    SCOPED_TRACE(c.file);
    const CliffSpec s = load_cliff_spec(dir / c.file);
    EXPECT_EQ(s.policy, WeatheringPolicy::fronts);
    EXPECT_EQ(s.weathering.erosion, Erosion::none);  // the paper keeps the debris
    EXPECT_DOUBLE_EQ(s.fronts.c_ini_Pa, c.c_ini_kPa * 1e3);
    EXPECT_DOUBLE_EQ(s.fronts.vx_m_per_yr, c.vx);
    EXPECT_DOUBLE_EQ(s.fronts.vy_m_per_yr, c.vy);
    EXPECT_DOUBLE_EQ(s.fronts.vD_per_yr, c.vD);
  }
}

namespace {

// A cliff file: the small fronts scene's text with `extra` appended to its [fronts] table.
std::filesystem::path cliff_file_with(const std::string& name, const std::string& extra, bool drop_vD = false,
                                      bool drop_policy = false) {
  std::ifstream in(std::filesystem::path(DEMLA_SOURCE_DIR) / "data/scenes/cliff-nonuniform-small.toml");
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  auto drop = [&](const std::string& key) {
    const auto a = text.find("\n" + key);
    ASSERT_NE(a, std::string::npos) << key;
    text.erase(a + 1, text.find('\n', a + 1) - a);
  };
  if (drop_vD) drop("vD_per_yr");
  if (drop_policy) drop("policy");
  text += extra;
  const std::filesystem::path p = demla::test::scratch_dir("weathering_fronts", name) / "cliff.toml";
  std::ofstream(p) << text;
  return p;
}

std::string load_error(const std::filesystem::path& p) {
  try {
    load_cliff_spec(p);
  } catch (const SceneFileError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(WeatheringFronts, CliffFileTakesARampWidthInsteadOfTheDamageRate) {
  const CliffSpec s = load_cliff_spec(cliff_file_with("dy.toml", "delta_y_m = 20.0\n", true));
  EXPECT_DOUBLE_EQ(s.fronts.vD_per_yr, 0.7 / 20.0);
  EXPECT_DOUBLE_EQ(s.fronts.delta_y_m(), 20.0);
  const CliffSpec x = load_cliff_spec(cliff_file_with("dx.toml", "delta_x_m = 2.0\n", true));
  EXPECT_DOUBLE_EQ(x.fronts.vD_per_yr, 0.35 / 2.0);
}

TEST(WeatheringFronts, CliffFileRefusalsNameTheKey) {
  const std::string both = load_error(cliff_file_with("both.toml", "delta_y_m = 20.0\n"));
  EXPECT_NE(both.find("key 'fronts.delta_y_m'"), std::string::npos) << both;
  const std::string bad = load_error(cliff_file_with("bad.toml", "wedge_min_area_over_H2 = 2.0\n"));
  EXPECT_NE(bad.find("key 'fronts.wedge_min_area_over_H2'"), std::string::npos) << bad;
  const std::string unknown = load_error(cliff_file_with("unknown.toml", "vz_m_per_yr = 1.0\n"));
  EXPECT_NE(unknown.find("key 'fronts.vz_m_per_yr'"), std::string::npos) << unknown;
  const std::string no_policy = load_error(cliff_file_with("nopolicy.toml", "", false, true));
  EXPECT_NE(no_policy.find("weathering.policy"), std::string::npos) << no_policy;
}
