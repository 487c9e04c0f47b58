// Failures in time under a cohesion field: a field uniform in space and linear in time gives
// the uniform sequence's failures at the closed-form times t_k = (1 - c_k gamma H / c_ini) / k
// (cascades at the same time, the same L/H); a field that never falls stands to the horizon, or
// fails at once; sharp fronts end on a cohesionless layer at its closed-form onset with the
// fronts' retreat rates; bad scenes are refused naming the field.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "demla/la/fronts_sequence.hpp"
#include "demla_test/tolerance.hpp"

namespace demla::la {
namespace {

constexpr double deg = std::numbers::pi / 180.0;

TEST(FrontsSequence, LinearDecayGivesTheUniformSequenceAtClosedFormTimes) {
  SequenceScene cliff;  // the paper's: phi 34, H 40 m, gamma 20 kN/m3, vertical
  cliff.failures = 6;
  const SequenceResult uniform = run_failure_sequence(cliff);
  ASSERT_EQ(uniform.failures.size(), 6u);
  const double c_ini = 300e3, k = 0.01;  // c_ini / (gamma H) = 0.375
  const double gamma_h = cliff.unit_weight_N_per_m3 * cliff.height_m;
  const TimedSequenceResult timed = run_field_sequence(cliff, UniformDecayField(c_ini, k), TimeSearch{});
  ASSERT_EQ(timed.failures.size(), 6u) << timed.stop_message;
  EXPECT_EQ(timed.stop, StopReason::completed);
  for (std::size_t i = 0; i < 6; ++i) {
    const FailureRecord& u = uniform.failures[i];
    const TimedFailure& f = timed.failures[i];
    SCOPED_TRACE("failure " + std::to_string(i + 1));
    const double t_k = (1.0 - u.c_over_gammaH * gamma_h / c_ini) / k;
    EXPECT_REL_NEAR(f.time_yr, t_k, 1e-8);
    EXPECT_EQ(f.cascade, u.cascade);
    if (f.cascade) {
      EXPECT_EQ(f.time_yr, timed.failures[i - 1].time_yr);
    }
    EXPECT_REL_NEAR(f.L_over_H, u.L_over_H, 1e-6);
    EXPECT_REL_NEAR(f.block_area_over_H2, u.block_area_over_H2, 1e-6);
    // At that time the field's cohesion is the uniform c_k: c(t) = c_ini (1 - k t).
    EXPECT_REL_NEAR(f.mean_relative_cohesion, 1.0 - k * f.time_yr, 1e-10);
    // (Profiles after a failure carry the earlier optima's points, which a flat maximum fixes
    // to ~1e-8 only: hence 1e-7 on the later critical values.)
    EXPECT_REL_NEAR(f.c_ref_over_gammaH_needed * (1.0 - k * f.time_yr), u.critical_c_over_gammaH, 1e-7);
    EXPECT_GT(f.searches, 0);
  }
  ASSERT_EQ(timed.profiles.size(), 7u);
}

TEST(FrontsSequence, AFieldThatNeverFallsStandsOrFailsAtOnce) {
  SequenceScene cliff;
  cliff.failures = 2;
  FrontsScene s;
  s.cliff = cliff;
  s.fronts.vx_m_per_yr = 0.0;
  s.fronts.vy_m_per_yr = 0.0;
  s.time.max_time_yr = 1000.0;
  const TimedSequenceResult stands = run_fronts_sequence(s);  // c_ini / (gamma H) = 0.625 > 0.1377
  EXPECT_TRUE(stands.failures.empty());
  EXPECT_EQ(stands.stop, StopReason::no_failure_by_horizon);
  EXPECT_NE(stands.stop_message.find("horizon"), std::string::npos);
  // Below the uniform sequence's first two critical values (0.1377, ...): both fail at t = 0,
  // the second as a cascade; the profile's own critical value is above the field's.
  cliff.failures = 3;
  s.cliff = cliff;
  const SequenceResult uniform = run_failure_sequence(cliff);
  ASSERT_EQ(uniform.failures.size(), 3u);
  const double c_over_gammaH = 0.5 * (uniform.failures[1].c_over_gammaH + uniform.failures[2].c_over_gammaH);
  s.fronts.c_ini_Pa = c_over_gammaH * cliff.unit_weight_N_per_m3 * cliff.height_m;
  const TimedSequenceResult falls = run_fronts_sequence(s);
  ASSERT_EQ(falls.failures.size(), 2u) << falls.stop_message;
  EXPECT_EQ(falls.stop, StopReason::no_failure_by_horizon);
  for (int i = 0; i < 2; ++i) {
    SCOPED_TRACE(i + 1);
    EXPECT_EQ(falls.failures[i].time_yr, 0.0);
    EXPECT_EQ(falls.failures[i].cascade, i == 1);
    EXPECT_GE(falls.failures[i].c_ref_over_gammaH_needed, c_over_gammaH);
    EXPECT_REL_NEAR(falls.failures[i].L_over_H, uniform.failures[i].L_over_H, 1e-6);
  }
}

TEST(FrontsSequence, SharpFrontsEndOnACohesionlessLayerAtTheCrest) {
  // The paper's clay (set (a)): delta_y = 1.15 m, c_ini / (gamma H) = 0.625: the ramps are far
  // too thin for a wedge; the crest corner is cohesionless at sqrt(2) vD t = 1.
  FrontsScene s;
  s.cliff.failures = 3;
  const TimedSequenceResult r = run_fronts_sequence(s);
  EXPECT_TRUE(r.failures.empty());
  EXPECT_EQ(r.stop, StopReason::cohesionless_layer);
  ASSERT_TRUE(r.cohesionless_layer.has_value());
  const CohesionlessLayer& c = *r.cohesionless_layer;
  EXPECT_REL_NEAR(c.onset_time_yr, 1.0 / (std::sqrt(2.0) * s.fronts.vD_per_yr), 1e-12);
  EXPECT_NEAR(c.point_m.x(), 0.0, 1e-9);
  EXPECT_NEAR(c.point_m.y(), s.cliff.height_m, 1e-9);
  EXPECT_EQ(c.L_over_H, 0.0);
  EXPECT_DOUBLE_EQ(c.face_retreat_rate_m_per_yr, s.fronts.vx_m_per_yr);
  EXPECT_DOUBLE_EQ(c.crest_retreat_rate_m_per_yr, s.fronts.vx_m_per_yr + s.fronts.vy_m_per_yr / std::tan(34.0 * deg));
  EXPECT_NE(r.stop_message.find("cohesionless"), std::string::npos);
  // Without the vertical front: the top's ramp alone reaches the crest at vD t = 1.
  s.fronts.vx_m_per_yr = 0.0;
  const TimedSequenceResult top_only = run_fronts_sequence(s);
  ASSERT_TRUE(top_only.cohesionless_layer.has_value());
  EXPECT_REL_NEAR(top_only.cohesionless_layer->onset_time_yr, 1.0 / s.fronts.vD_per_yr, 1e-12);
  EXPECT_DOUBLE_EQ(top_only.cohesionless_layer->crest_retreat_rate_m_per_yr, s.fronts.vy_m_per_yr / std::tan(34.0 * deg));
}

TEST(FrontsSequence, SmoothFrontsFailAsAWedgeBeforeAnyLayer) {
  // Set (b), delta_y = 80 m: c_ini / (gamma H) = 0.1875; a block fails while bonded.
  FrontsScene s;
  s.cliff.failures = 1;
  s.fronts.c_ini_Pa = 150e3;
  s.fronts.vy_m_per_yr = 0.007;
  s.fronts.vx_m_per_yr = 0.0035;
  s.fronts.vD_per_yr = 8.8e-5;
  const TimedSequenceResult r = run_fronts_sequence(s);
  ASSERT_EQ(r.failures.size(), 1u) << r.stop_message;
  const TimedFailure& f = r.failures[0];
  EXPECT_GT(f.time_yr, 0.0);
  EXPECT_LT(f.time_yr, 1.0 / (std::sqrt(2.0) * s.fronts.vD_per_yr));  // before the crest is cohesionless
  // At the failure time the profile needs exactly the field's c_ini (to the time tolerance).
  EXPECT_REL_NEAR(f.c_ref_over_gammaH_needed, s.fronts.c_ini_Pa / (20e3 * 40.0), 1e-9);
  // Its mean cohesion along the spiral is the uniform critical value's share of c_ini (the first
  // failure needs 0.1377 gamma H on average, weighted by r^2, if the mechanism were the same; it
  // is not quite: the weakest soil is near the face, so a little less).
  EXPECT_GT(f.mean_relative_cohesion, 0.0);
  EXPECT_LT(f.mean_relative_cohesion, 1.0);
  EXPECT_GT(f.L_over_H, 0.0);
}

TEST(FrontsSequence, ScenesAreRefusedNamingTheField) {
  FrontsScene s;
  s.cliff.phi_deg = 0.0;
  EXPECT_THROW((void)run_fronts_sequence(s), std::invalid_argument);
  s = FrontsScene{};
  s.cliff.search.crack.mode = CrackMode::free_depth;
  EXPECT_THROW((void)run_fronts_sequence(s), std::invalid_argument);
  s = FrontsScene{};
  s.time.max_time_yr = 0.0;
  try {
    (void)run_fronts_sequence(s);
    ADD_FAILURE() << "max_time_yr = 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("time.max_time_yr"), std::string::npos) << e.what();
  }
  s = FrontsScene{};
  s.fronts.c_ini_Pa = -1.0;
  EXPECT_THROW((void)run_fronts_sequence(s), std::invalid_argument);
}

}  // namespace
}  // namespace demla::la
