// Tests of compare/src/dem_profile_figure.cpp: the onset figure (the paper's figure 21) of a
// hand-built state: discs of an intact lattice cliff, LA's first-failure block rotating.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "demla/compare/dem_profile.hpp"
#include "demla/compare/process.hpp"
#include "demla_test/files.hpp"
#include "demla_test/cliff_lattice.hpp"
#include "demla_test/scratch.hpp"

namespace {

using namespace demla;
using namespace demla::test;

using demla::test::slurp;

TEST(DemProfileFigure, OnsetFigureDrawsBothSpirals) {
  const dem::CliffSpec spec = spec_at(400.0);
  const dem::CliffDerived d = dem::derive(spec);
  const double H = spec.height_m, r = H / 24.0;
  const la::SequenceResult seq = la_sequence(spec, 1);
  ASSERT_EQ(seq.failures.size(), 1u);
  const compare::SpiralFields la_f = compare::spiral_fields(seq.failures[0].mechanism, H);
  const la::LogSpiral sp{la_f.centre_over_H, la_f.r0_over_H, la_f.theta0_rad, la_f.tan_phi};
  const Vec2 centre_m = la_f.centre_over_H * H + Vec2(d.x_face_m, d.y_ground_m);
  const dem::State s = discs_state(lattice(spec, r, intact_cliff), r, [&](const Vec2& p) {
    if (!in_spiral_block(sp, la_f.theta0_rad, la_f.thetah_rad, (p - Vec2(d.x_face_m, d.y_ground_m)) / H))
      return Vec2(0.0, 0.0);
    return Vec2(0.05 * (p - centre_m).y(), -0.05 * (p - centre_m).x());
  });
  const compare::SpiralFit fit = compare::fit_log_spiral(spec, s, std::tan(spec.phi_deg * std::numbers::pi / 180.0));
  ASSERT_TRUE(fit.ok) << fit.message;
  // A folder and a title with a quote and a space: nothing is run through a shell.
  const std::filesystem::path dir = scratch_dir("dem_profile_figure", "it's a dir");
  const compare::FigureResult fig =
      compare::onset_spiral_figure(dir, "onset-1", "failure 1 onset: LA's spiral and the DEM's", spec, s, la_f, fit);
  // The data are written whether or not gnuplot runs.
  // The data and scripts in the folder's gnuplot/, the PNG and SVG beside it.
  const std::string la_dat = slurp(dir / "gnuplot" / "onset-1_la.dat"), fit_dat = slurp(dir / "gnuplot" / "onset-1_fit.dat");
  EXPECT_NE(la_dat.find("r0 " ), std::string::npos);
  EXPECT_GT(std::count(la_dat.begin(), la_dat.end(), '\n'), 200);
  EXPECT_GT(std::count(fit_dat.begin(), fit_dat.end(), '\n'), 200);
  const std::string arrows = slurp(dir / "gnuplot" / "onset-1_arrows.dat");
  EXPECT_GT(std::count(arrows.begin(), arrows.end(), '\n'), 10);
  if (!compare::find_program("gnuplot")) {
    EXPECT_FALSE(fig.ok);
    EXPECT_NE(fig.message.find("gnuplot"), std::string::npos);
    GTEST_SKIP() << "gnuplot not installed: " << fig.message;
  }
  ASSERT_TRUE(fig.ok) << fig.message;
  EXPECT_EQ(fig.png, dir / "onset-1.png");
  EXPECT_TRUE(std::filesystem::exists(dir / "gnuplot" / "onset-1_gnuplot.log"));
  EXPECT_GT(std::filesystem::file_size(fig.png), 10000u);
  const std::string svg = slurp(fig.svg);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("limit analysis"), std::string::npos);
  EXPECT_NE(svg.find("DEM fit"), std::string::npos);
}

// The arrows' scale is fixed by the scene, not by the fastest disc: the rest test's limit
// speed (cliff.hpp: at rest when no disc moved more than rest_move_over_r_max r_max over
// rest_window_crossings P-wave crossings of H) is an arrow of 2 r_max, and a disc below a
// tenth of it gets none. So a cliff whose discs all creep at a twentieth of that speed (at
// rest) has no arrow, one moving at that speed arrows of 2 r_max; the key says the speed.
TEST(DemProfileFigure, VelocityArrowsAtAFixedReferenceSpeed) {
  const dem::CliffSpec spec = spec_at(400.0);
  const double H = spec.height_m, r = H / 24.0;
  // Independently of dem::derive: rho = gamma / (g (1 - n)), c_p = 2 sqrt(k / (pi rho)).
  const double rho = spec.unit_weight_N_per_m3 / (spec.gravity_m_per_s2 * (1.0 - spec.porosity));
  const double c_p = 2.0 * std::sqrt(spec.k_N_per_m / (std::numbers::pi * rho));
  const double r_max = spec.lambda * spec.r_max_m;
  const double v_rest =
      spec.weathering.rest_move_over_r_max * r_max / (spec.weathering.rest_window_crossings * H / c_p);
  const compare::VelocityArrows a = compare::velocity_arrows(spec);
  EXPECT_NEAR(a.reference_speed_m_per_s, v_rest, 1e-12 * v_rest);
  EXPECT_DOUBLE_EQ(a.reference_length_m, 2.0 * r_max);
  EXPECT_NEAR(a.min_speed_m_per_s, 0.1 * v_rest, 1e-12 * v_rest);
  char speed[32];
  std::snprintf(speed, sizeof speed, "%.2g m/s", v_rest);
  EXPECT_NE(a.key().find(speed), std::string::npos) << a.key();
  // Arrow lengths (H units) of a figure's arrow file.
  const auto lengths = [](const std::string& text) {
    std::vector<double> out;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream ls(line);
      double x, y, dx, dy;
      ls >> x >> y >> dx >> dy;
      out.push_back(std::hypot(dx, dy));
    }
    return out;
  };
  const std::filesystem::path dir = scratch_dir("dem_profile_figure", "arrows");
  const compare::SpiralFields none{};
  const compare::SpiralFit no_fit{};
  const auto moving_at = [&](double v) {
    return discs_state(lattice(spec, r, intact_cliff), r, [&](const Vec2&) { return Vec2(0.6 * v, -0.8 * v); });
  };
  compare::onset_spiral_figure(dir, "creeping", "at rest", spec, moving_at(0.05 * v_rest), none, no_fit);
  EXPECT_TRUE(lengths(slurp(dir / "gnuplot" / "creeping_arrows.dat")).empty());
  EXPECT_NE(slurp(dir / "gnuplot" / "creeping.gp").find(a.key()), std::string::npos);
  compare::onset_spiral_figure(dir, "moving", "moving", spec, moving_at(v_rest), none, no_fit);
  const std::vector<double> l = lengths(slurp(dir / "gnuplot" / "moving_arrows.dat"));
  ASSERT_FALSE(l.empty());
  for (const double x : l) EXPECT_NEAR(x, 2.0 * r_max / H, 1e-6 * r_max / H);
}

}  // namespace
