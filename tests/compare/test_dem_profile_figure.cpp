// Tests of compare/src/dem_profile_figure.cpp: the onset figure (the paper's figure 21) of a
// hand-built state: discs of an intact lattice cliff, LA's first-failure block rotating.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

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
  const std::string la_dat = slurp(dir / "onset-1_la.dat"), fit_dat = slurp(dir / "onset-1_fit.dat");
  EXPECT_NE(la_dat.find("r0 " ), std::string::npos);
  EXPECT_GT(std::count(la_dat.begin(), la_dat.end(), '\n'), 200);
  EXPECT_GT(std::count(fit_dat.begin(), fit_dat.end(), '\n'), 200);
  const std::string arrows = slurp(dir / "onset-1_arrows.dat");
  EXPECT_GT(std::count(arrows.begin(), arrows.end(), '\n'), 10);
  if (!compare::find_program("gnuplot")) {
    EXPECT_FALSE(fig.ok);
    EXPECT_NE(fig.message.find("gnuplot"), std::string::npos);
    GTEST_SKIP() << "gnuplot not installed: " << fig.message;
  }
  ASSERT_TRUE(fig.ok) << fig.message;
  EXPECT_GT(std::filesystem::file_size(fig.png), 10000u);
  const std::string svg = slurp(fig.svg);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("limit analysis"), std::string::npos);
  EXPECT_NE(svg.find("DEM fit"), std::string::npos);
}

}  // namespace
