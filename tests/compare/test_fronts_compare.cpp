// The fronts' comparison (fronts_compare.hpp): the wedges' pairing by retreat span, the scratch
// retreat rate by least squares, the LA scene of a fronts cliff, the report's blocks; and the
// DEM's damage (dem weathering_fronts.hpp) against the LA's field (la fronts.hpp), two copies
// of the paper's eqs. 4-7 that must agree (compare is the one target that sees both).
#include "demla/compare/fronts_compare.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <tuple>

#include "demla/experiments/weathering_fronts.hpp"
#include "demla/la/fronts.hpp"

using namespace demla;

namespace {
dem::CliffFrontsEventEntry event(int index, double t_yr, const char* kind, double L_surface) {
  dem::CliffFrontsEventEntry e;
  e.index = index;
  e.time_yr = t_yr;
  e.kind = kind;
  e.L_surface_over_H = L_surface;
  e.L_over_H = L_surface;
  return e;
}
la::TimedFailure la_failure(int index, double t_yr, double L) {
  la::TimedFailure f;
  f.index = index;
  f.time_yr = t_yr;
  f.L_over_H = L;
  return f;
}
}  // namespace

// The LA's wedges at 0.434 and 0.669 H (4 464 and 8 880 yr). The DEM: a scratch (never paired),
// then wedges whose crest spans are 0.02-0.57 (overlaps: 0.414 with LA 1, 0.136 with LA 2),
// 0.57-0.58 (0.01 with LA 2) and 0.58-0.95 (0.089 with LA 2). One to one, the largest overlap
// first: DEM 2 with LA 1, then DEM 4 with LA 2; DEM 3 is left unpaired.
TEST(FrontsCompare, WedgesPairOneToOneByTheOverlapOfTheirRetreatSpans) {
  const std::vector<dem::CliffFrontsEventEntry> dem = {event(1, 5.3, "scratch", 0.02), event(2, 6511.0, "wedge", 0.57),
                                                       event(3, 9000.0, "wedge", 0.58), event(4, 12000.0, "wedge", 0.95)};
  la::TimedSequenceResult la;
  la.failures = {la_failure(1, 4464.0, 0.434), la_failure(2, 8880.0, 0.669)};
  const std::vector<compare::FrontsPair> p = compare::pair_fronts_wedges(dem, la);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].dem_index, 2);
  EXPECT_EQ(p[0].la_index, 1);
  EXPECT_NEAR(p[0].overlap_over_H, 0.434 - 0.02, 1e-12);
  EXPECT_NEAR(p[0].time_error_rel, 6511.0 / 4464.0 - 1.0, 1e-12);
  EXPECT_NEAR(p[0].L_error_rel, 0.57 / 0.434 - 1.0, 1e-12);
  EXPECT_EQ(p[1].dem_index, 4);
  EXPECT_EQ(p[1].la_index, 2);
  EXPECT_NEAR(p[1].overlap_over_H, 0.669 - 0.58, 1e-12);
  EXPECT_NEAR(p[1].time_error_rel, 12000.0 / 8880.0 - 1.0, 1e-12);
  // A small first wedge inside LA 1's span (0-0.017) gives it up to the one that moved the
  // crest as far (the small scene under set (b): six discs at 5.3 yr, then the block at 6 511).
  const std::vector<dem::CliffFrontsEventEntry> b = {event(1, 5.3, "wedge", 0.017), event(2, 6511.0, "wedge", 0.568)};
  const std::vector<compare::FrontsPair> q = compare::pair_fronts_wedges(b, la);
  ASSERT_EQ(q.size(), 1u);
  EXPECT_EQ(q[0].dem_index, 2);
  EXPECT_EQ(q[0].la_index, 1);
  // No LA failure: nothing paired.
  EXPECT_TRUE(compare::pair_fronts_wedges(dem, la::TimedSequenceResult{}).empty());
}

// A wedge is measured where the unmoved cliff begins, its bonded crest, as a uniform failure
// is: the full scene b-dy80's first wedge (bonded crest 0.394 H, its block still lying on the
// top to 0.237 H, the surface's crest) against the LA's 0.434 H. Its spans and error are the
// bonded crest's; the surface's stays beside it. Without a bonded crest (a weathered top
// layer, NaN) the surface's crest is the wedge's.
TEST(FrontsCompare, AWedgeIsMeasuredOnItsBondedCrest) {
  dem::CliffFrontsEventEntry w = event(1, 4205.3, "wedge", 0.237);
  w.L_over_H = 0.394;
  la::TimedSequenceResult la;
  la.failures = {la_failure(1, 4479.1, 0.434)};
  const std::vector<compare::FrontsPair> p = compare::pair_fronts_wedges({w}, la);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_DOUBLE_EQ(p[0].dem_L_over_H, 0.394);
  EXPECT_NEAR(p[0].L_error_rel, 0.394 / 0.434 - 1.0, 1e-12);
  EXPECT_NEAR(p[0].overlap_over_H, 0.394, 1e-12);
  EXPECT_DOUBLE_EQ(p[0].dem_L_surface_over_H, 0.237);
  EXPECT_NEAR(p[0].L_surface_error_rel, 0.237 / 0.434 - 1.0, 1e-12);
  w.L_over_H = std::nan("");
  const std::vector<compare::FrontsPair> q = compare::pair_fronts_wedges({w}, la);
  ASSERT_EQ(q.size(), 1u);
  EXPECT_DOUBLE_EQ(q[0].dem_L_over_H, 0.237);
  EXPECT_NEAR(q[0].L_error_rel, 0.237 / 0.434 - 1.0, 1e-12);
}

// A crest moving back at 0.65 m/yr between the first and the last event (and standing before
// and after): the rate is 0.65 m/yr over the points inside that window only.
TEST(FrontsCompare, ScratchRetreatRateIsTheLeastSquaresSlopeBetweenTheEvents) {
  const double H = 40.0;
  const std::vector<dem::CliffFrontsEventEntry> ev = {event(1, 4.0, "scratch", 0.0), event(2, 28.0, "scratch", 0.39)};
  std::vector<dem::CliffRetreatPointEntry> s;
  for (double t = 0.0; t <= 40.0; t += 0.5) {
    const double x_m = t < 4.0 ? 0.0 : t > 28.0 ? 0.65 * 24.0 : 0.65 * (t - 4.0);
    s.push_back({t, x_m / H, x_m / H, 0});
  }
  const compare::FrontsRate r = compare::dem_retreat_rate(ev, s, H);
  EXPECT_EQ(r.points, 49);  // 4.0, 4.5, ..., 28.0
  EXPECT_NEAR(r.crest_m_per_yr, 0.65, 1e-12);
  EXPECT_EQ(r.from_yr, 4.0);
  EXPECT_EQ(r.to_yr, 28.0);
  EXPECT_TRUE(std::isnan(compare::dem_retreat_rate({}, s, H).crest_m_per_yr));
  EXPECT_TRUE(std::isnan(compare::dem_retreat_rate({ev[0]}, s, H).crest_m_per_yr));  // one point
}

// The LA scene takes the cliff's H, gamma, the judging phi, beta = 90 deg, its fronts and the
// DEM's horizon; the report's blocks hold the pairs and the rates.
TEST(FrontsCompare, TheLaSceneAndTheReportBlocksOfAFrontsCliff) {
  dem::CliffSpec spec;
  spec.height_m = 40.0;
  spec.unit_weight_N_per_m3 = 20e3;
  spec.fronts.c_ini_Pa = 150e3;
  spec.fronts.vx_m_per_yr = 0.0035;
  spec.fronts.vy_m_per_yr = 0.007;
  spec.fronts.vD_per_yr = 8.75e-5;
  spec.fronts.max_years = 15000.0;
  const la::FrontsScene s = compare::la_fronts_scene(spec, 35.0);
  EXPECT_EQ(s.cliff.phi_deg, 35.0);
  EXPECT_EQ(s.cliff.beta_deg, 90.0);
  EXPECT_EQ(s.cliff.height_m, 40.0);
  EXPECT_EQ(s.fronts.c_ini_Pa, 150e3);
  EXPECT_EQ(s.fronts.vD_per_yr, 8.75e-5);
  EXPECT_EQ(s.time.max_time_yr, 15000.0);
  EXPECT_NO_THROW(s.validate());
  dem::CliffFrontsEntry d;
  d.vx_m_per_yr = 0.0035;
  d.vy_m_per_yr = 0.007;
  d.events = {event(1, 5.3, "wedge", 0.017), event(2, 6511.0, "wedge", 0.568)};
  la::TimedSequenceResult la;
  la.failures = {la_failure(1, 4464.0, 0.434)};
  la.cohesionless_layer = la::CohesionlessLayer{};
  la.cohesionless_layer->crest_retreat_rate_m_per_yr = 0.0135;
  const nlohmann::json j = compare::fronts_comparison_json(spec, d, s, la);
  ASSERT_EQ(j["fronts_pairs"].size(), 1u);  // the one LA span goes to the wedge that moved the crest
  EXPECT_EQ(j["fronts_pairs"][0]["dem_index"], 2);
  EXPECT_EQ(j["dem_fronts"]["wedges"], 2);
  EXPECT_EQ(j["la_fronts"]["failures"].size(), 1u);
  EXPECT_EQ(j["la_fronts"]["cohesionless_layer"]["crest_retreat_rate_m_per_yr"], 0.0135);
  EXPECT_TRUE(j["fronts_rates"]["dem_crest_retreat_m_per_yr"].is_null());  // no series
}

// The two copies of eqs. 4-7: the DEM's damage at (d_face, d_top) equals the LA field's at the
// point (x = d_face, y = H - d_top) of a vertical cliff, over ramps, caps and zero speeds.
TEST(FrontsCompare, TheDemsDamageIsTheLaFieldsAtEveryPoint) {
  const double H = 40.0;
  for (const auto& [vx, vy, vD] : {std::tuple{0.35, 0.7, 0.61}, std::tuple{0.07, 0.7, 0.61},
                                   std::tuple{0.0035, 0.007, 8.75e-5}, std::tuple{0.0, 0.7, 0.61}}) {
    dem::FrontsSpec f;
    f.vx_m_per_yr = vx;
    f.vy_m_per_yr = vy;
    f.vD_per_yr = vD;
    la::WeatheringFronts w;
    w.c_ini_Pa = f.c_ini_Pa;
    w.vx_m_per_yr = vx;
    w.vy_m_per_yr = vy;
    w.vD_per_yr = vD;
    const la::FrontsField field(w, H, std::numbers::pi / 2);
    for (double t : {0.0, 1.0, 2.5, 30.0, 5000.0, 12000.0})
      for (double d_face : {0.0, 0.3, 1.0, 7.5, 39.0, 119.0})
        for (double d_top : {0.0, 0.5, 2.0, 20.0, 40.0}) {
          const dem::FrontsDamage a = dem::fronts_damage(f, H, d_face, d_top, t);
          const la::Damage b = field.damage(la::Vec2(d_face, H - d_top), t);
          EXPECT_NEAR(a.Dx, b.Dx, 1e-12) << vx << " " << t << " " << d_face << " " << d_top;
          EXPECT_NEAR(a.Dy, b.Dy, 1e-12) << vx << " " << t << " " << d_face << " " << d_top;
          EXPECT_NEAR(a.D, b.D, 1e-12) << vx << " " << t << " " << d_face << " " << d_top;
        }
  }
}
