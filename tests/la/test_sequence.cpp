// Successive failures under uniform weathering with strong erosion: the paper's cliff (first
// failure against the CSV, c non-increasing with cascades at equal c, L increasing, every
// spiral inside the soil it cuts), invariance under H and gamma, the long-run trend towards
// the angle phi, the extreme corners, clean stops with reasons, and scene validation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <tuple>

#include "demla/la/sequence.hpp"
#include "demla_test/tolerance.hpp"
#include "la_reference.hpp"

namespace demla::la {
namespace {

constexpr double deg = std::numbers::pi / 180.0;

double chord_angle_deg(const Profile& p) {
  const Vec2 d = p.crest_m() - p.toe_m();
  return std::atan2(d.y(), d.x()) / deg;
}

// Every invariant a sequence must keep, whatever its inputs.
void check_sequence(const SequenceResult& r) {
  const double h = r.scene.height_m;
  ASSERT_EQ(r.profiles.size(), r.failures.size() + 1);
  EXPECT_FALSE(r.stop_message.empty());
  double c_prev = 1e300;
  double l_prev = 0.0;
  for (std::size_t k = 0; k < r.failures.size(); ++k) {
    const FailureRecord& f = r.failures[k];
    SCOPED_TRACE("failure " + std::to_string(f.index));
    EXPECT_EQ(f.index, static_cast<int>(k) + 1);
    ASSERT_TRUE(std::isfinite(f.c_over_gammaH) && std::isfinite(f.L_over_H) && std::isfinite(f.cohesion_Pa));
    EXPECT_GT(f.c_over_gammaH, 0.0);
    EXPECT_LE(f.c_over_gammaH, c_prev);
    if (f.cascade) {
      EXPECT_EQ(f.c_over_gammaH, c_prev);
      EXPECT_GE(f.critical_c_over_gammaH, c_prev);
    } else {
      EXPECT_EQ(f.c_over_gammaH, f.critical_c_over_gammaH);
      EXPECT_LT(f.c_over_gammaH, c_prev);
    }
    EXPECT_GT(f.L_over_H, l_prev);
    EXPECT_DOUBLE_EQ(f.gammaH_over_c, 1.0 / f.c_over_gammaH);
    EXPECT_REL_NEAR(f.cohesion_Pa, f.c_over_gammaH * r.scene.unit_weight_N_per_m3 * h, 1e-14);
    EXPECT_REL_NEAR(f.critical_c_over_gammaH, f.mechanism.c_over_gamma_m / h, 1e-14);
    EXPECT_NEAR(f.L_over_H, (r.profiles[k + 1].crest_m().x() - r.profiles[0].crest_m().x()) / h, 1e-12);
    EXPECT_GT(f.block_area_over_H2, 0.0);
    // The spiral lies in the soil of the profile it cuts (independent dense check).
    EXPECT_EQ(test::worst_excursion_outside(r.profiles[k], f.mechanism, 3000, 1e-7 * h), 0.0);
    c_prev = f.c_over_gammaH;
    l_prev = f.L_over_H;
  }
}

TEST(Sequence, PaperCliffTenFailures) {
  SequenceScene s;  // H = 40 m, gamma = 20 kN/m3, phi = 34 deg, vertical, 10 failures
  const SequenceResult r = run_failure_sequence(s);
  ASSERT_EQ(r.failures.size(), 10u) << r.stop_message;
  EXPECT_EQ(r.stop, StopReason::completed);
  check_sequence(r);
  const FailureRecord& f1 = r.failures.front();
  EXPECT_REL_NEAR(f1.gammaH_over_c, 7.264, 1e-3);
  EXPECT_REL_NEAR(f1.L_over_H, 0.4622, 1e-3);
  EXPECT_REL_NEAR(f1.cohesion_Pa, 0.13766 * 20e3 * 40.0, 1e-3);  // 110.1 kPa
  // The paper's figure 24: LA values fall well below 0.05 within ten failures, L/H past 1.
  EXPECT_LT(r.failures.back().c_over_gammaH, 0.01);
  EXPECT_GT(r.failures.back().L_over_H, 1.0);
  EXPECT_LT(r.failures.back().L_over_H, 2.0);
  EXPECT_GT(r.evaluations, 0);
  EXPECT_GT(r.wall_time_s, 0.0);
}

// The search is posed in the units of H, so only rounding (and through it the optimiser's
// path) differs between scales. Each optimum is located to about sqrt(machine epsilon) ~ 1e-8
// in its coordinates (c is flat to rounding there), and the profile a failure leaves depends
// on those coordinates to first order: later failures agree to ~1e-8, not to rounding.
void check_invariance(const SearchOptions& search, double c_tol, double l_tol) {
  SequenceScene a;
  a.failures = 4;
  a.search = search;
  SequenceScene b = a;
  b.height_m = 1.0;
  b.unit_weight_N_per_m3 = 1.0;
  SequenceScene c = a;
  c.height_m = 123.4;
  c.unit_weight_N_per_m3 = 17.5e3;
  const SequenceResult ra = run_failure_sequence(a);
  const SequenceResult rb = run_failure_sequence(b);
  const SequenceResult rc = run_failure_sequence(c);
  ASSERT_EQ(ra.failures.size(), 4u);
  ASSERT_EQ(rb.failures.size(), 4u);
  ASSERT_EQ(rc.failures.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_REL_NEAR(rb.failures[k].c_over_gammaH, ra.failures[k].c_over_gammaH, c_tol);
    EXPECT_REL_NEAR(rc.failures[k].c_over_gammaH, ra.failures[k].c_over_gammaH, c_tol);
    EXPECT_REL_NEAR(rb.failures[k].L_over_H, ra.failures[k].L_over_H, l_tol);
    EXPECT_REL_NEAR(rc.failures[k].L_over_H, ra.failures[k].L_over_H, l_tol);
    // Cohesion itself scales with gamma H.
    EXPECT_REL_NEAR(rc.failures[k].cohesion_Pa / ra.failures[k].cohesion_Pa, (123.4 * 17.5e3) / (40.0 * 20e3), c_tol);
  }
}

// The stop line counts its failures in words: "1 failure", "10 failures".
TEST(Sequence, TheStopLineSaysOneFailureInTheSingular) {
  SequenceScene s;
  s.failures = 1;
  const SequenceResult r = run_failure_sequence(s);
  ASSERT_EQ(r.failures.size(), 1u) << r.stop_message;
  EXPECT_EQ(r.stop_message, "1 failure computed as requested");
  s.failures = 2;
  EXPECT_EQ(run_failure_sequence(s).stop_message, "2 failures computed as requested");
}

TEST(Sequence, DimensionlessResultsDoNotDependOnHeightOrUnitWeight) {
  check_invariance(SearchOptions{}, 1e-6, 1e-5);  // default tolerances
  SearchOptions tight;
  tight.optimizer.local_xtol_rel = 1e-12;
  tight.optimizer.local_ftol_rel = 0.0;
  tight.optimizer.local_max_evaluations = 3000;
  check_invariance(tight, 1e-7, 1e-7);
}

TEST(Sequence, ProfileTendsTowardsThePhiAngleAsCohesionFalls) {
  // Run until the blocks become negligible; the slope from toe to crest flattens from 90 deg
  // towards phi = 34 deg and ends within a few degrees of it, while c/(gamma H) -> 0.
  SequenceScene s;
  s.height_m = 1.0;
  s.failures = 200;
  s.min_block_area_over_H2 = 1e-5;
  const SequenceResult r = run_failure_sequence(s);
  EXPECT_EQ(r.stop, StopReason::block_too_small) << r.stop_message;
  check_sequence(r);
  ASSERT_GT(r.failures.size(), 15u);
  double prev = 90.0;
  for (const Profile& p : r.profiles) {
    const double a = chord_angle_deg(p);
    EXPECT_LE(a, prev + 1e-9);
    prev = a;
  }
  EXPECT_LT(r.failures.back().c_over_gammaH, 0.002);
  EXPECT_NEAR(chord_angle_deg(r.profiles.back()), 34.0, 4.0);
  // When cohesion has dropped to ~2 % of gamma H the chord is already within 2 degrees of phi.
  for (std::size_t k = 0; k < r.failures.size(); ++k) {
    if (r.failures[k].c_over_gammaH < 0.005) {
      EXPECT_NEAR(chord_angle_deg(r.profiles[k + 1]), 34.0, 4.0);
      break;
    }
  }
}

TEST(Sequence, ZeroFrictionSequencesEndOnACircleOfUnboundedDepth) {
  // phi = 0: the toe circle of the face fails first (Chen's 3.83 for a vertical face, 5.25 at
  // 60 deg); on the profile it leaves, circles passing under the toe need more cohesion the
  // deeper they go, up to Taylor's 5.52 for soil to any depth: the next failure takes the
  // ground as a whole, no finite block. The run must end there, saying so (before: failures
  // pinned to the search box's edge, L/H growing by 12 a failure, 991 cascades in 1000).
  for (auto [beta, first] : {std::pair{90.0, 3.831}, std::pair{60.0, 5.247}}) {
    SCOPED_TRACE("beta " + std::to_string(beta));
    SequenceScene s;
    s.phi_deg = 0.0;
    s.beta_deg = beta;
    s.failures = 1000;
    const SequenceResult r = run_failure_sequence(s);
    ASSERT_EQ(r.failures.size(), 1u) << r.stop_message;
    check_sequence(r);
    EXPECT_REL_NEAR(r.failures[0].gammaH_over_c, first, 1e-3);
    EXPECT_FALSE(r.failures[0].at_search_bound);
    EXPECT_EQ(r.stop, StopReason::infinite_mechanism) << r.stop_message;
    EXPECT_NE(r.stop_message.find("unbounded depth"), std::string::npos) << r.stop_message;
    EXPECT_FALSE(r.computed_nothing());
    ASSERT_TRUE(r.unbounded_failure.has_value());
    const UnboundedFailure& u = *r.unbounded_failure;
    EXPECT_EQ(u.index, 2);
    EXPECT_FALSE(u.cascade);  // 1/5.52 is below the first failure's cohesion
    EXPECT_EQ(u.c_over_gammaH, deep_circle_c_over_gammaH(1.0));
    EXPECT_EQ(u.critical_c_over_gammaH, u.c_over_gammaH);
    EXPECT_DOUBLE_EQ(u.gammaH_over_c, 1.0 / u.c_over_gammaH);
    EXPECT_REL_NEAR(u.cohesion_Pa, u.c_over_gammaH * s.unit_weight_N_per_m3 * s.height_m, 1e-14);
    EXPECT_EQ(r.profiles.size(), 2u);
  }
  // A gentle face: the first failure is the deep circle itself.
  SequenceScene g;
  g.phi_deg = 0.0;
  g.beta_deg = 20.5;
  g.failures = 3;
  const SequenceResult rg = run_failure_sequence(g);
  EXPECT_TRUE(rg.failures.empty());
  ASSERT_TRUE(rg.unbounded_failure.has_value());
  EXPECT_EQ(rg.unbounded_failure->index, 1);
  EXPECT_NEAR(rg.unbounded_failure->gammaH_over_c, 5.5202, 1e-4);
  EXPECT_FALSE(rg.computed_nothing());
}

TEST(Sequence, SeismicCoefficientAboveTanPhiStopsBeforeAnyFailure) {
  // kh > tan(phi): no cohesion holds the level ground; nothing is computed, and the run says why.
  SequenceScene s;
  s.phi_deg = 5.0;
  s.beta_deg = 60.0;
  s.search.kh = 0.1;
  const SequenceResult r = run_failure_sequence(s);
  EXPECT_TRUE(r.computed_nothing());
  EXPECT_EQ(r.stop, StopReason::unbounded_cohesion);
  EXPECT_NE(r.stop_message.find("tan(phi)"), std::string::npos) << r.stop_message;
  EXPECT_EQ(to_string(StopReason::unbounded_cohesion), "unbounded_cohesion");
  EXPECT_EQ(to_string(StopReason::infinite_mechanism), "infinite_mechanism");
}

TEST(Sequence, SeismicLoadLetsAFaceFlatterThanPhiFail) {
  // beta <= phi stands without cohesion statically, but not under kh once beta + atan(kh) > phi.
  SequenceScene s;
  s.phi_deg = 35.0;
  s.beta_deg = 35.0;
  s.failures = 2;
  s.search.kh = 0.2;  // atan(0.2) = 11.3 deg
  const SequenceResult r = run_failure_sequence(s);
  ASSERT_GE(r.failures.size(), 1u) << r.stop_message;
  check_sequence(r);
  // Against the brute force over toe mechanisms with the same load.
  const test::BruteToe b = test::brute_force_toe(test::unit_slope(35.0), std::tan(35.0 * deg), 0.2);
  ASSERT_GT(b.c, 0.0);
  EXPECT_GE(r.failures[0].c_over_gammaH, b.c * (1.0 - 1e-6));
  EXPECT_REL_NEAR(r.failures[0].c_over_gammaH, b.c, 1e-4);
  s.beta_deg = 23.0;  // 23 + 11.3 < 35: stands
  EXPECT_THROW(s.validate(), std::invalid_argument);
}

TEST(Sequence, FrictionNearTheFaceAngleCorner) {
  for (auto [phi, beta] : {std::pair{89.0, 90.0}, std::pair{33.9, 34.0}}) {
    SequenceScene s;
    s.phi_deg = phi;
    s.beta_deg = beta;
    s.failures = 4;
    const SequenceResult r = run_failure_sequence(s);
    SCOPED_TRACE("phi " + std::to_string(phi) + " beta " + std::to_string(beta) + ": " + r.stop_message);
    ASSERT_GE(r.failures.size(), 1u);
    check_sequence(r);
    // A thin sliver along the face needs very little cohesion.
    EXPECT_LT(r.failures[0].c_over_gammaH, 0.01);
    if (r.failures.size() < 4u) {
      EXPECT_NE(r.stop, StopReason::completed);
    }
  }
}

TEST(Sequence, VerticalCliffWithPhi45) {
  SequenceScene s;
  s.phi_deg = 45.0;
  s.failures = 10;
  const SequenceResult r = run_failure_sequence(s);
  ASSERT_EQ(r.failures.size(), 10u) << r.stop_message;
  check_sequence(r);
  EXPECT_LT(r.failures[0].c_over_gammaH, 0.12066);  // below the phi = 40 value of the CSV
}

TEST(Sequence, TinyBlocksLateInTheSequenceStopCleanly) {
  SequenceScene s;
  s.failures = 1000;
  s.min_block_area_over_H2 = 1e-4;
  const SequenceResult r = run_failure_sequence(s);
  EXPECT_EQ(r.stop, StopReason::block_too_small);
  EXPECT_NE(r.stop_message.find("block area"), std::string::npos) << r.stop_message;
  check_sequence(r);
  for (const FailureRecord& f : r.failures) EXPECT_GE(f.block_area_over_H2, 1e-4);

  s.min_block_area_over_H2 = 0.0;
  s.min_c_over_gammaH = 0.01;
  const SequenceResult rc = run_failure_sequence(s);
  EXPECT_EQ(rc.stop, StopReason::cohesion_too_small) << rc.stop_message;
  check_sequence(rc);
  for (const FailureRecord& f : rc.failures) EXPECT_GE(f.critical_c_over_gammaH, 0.01);
}

TEST(Sequence, LowerExitsNeverBelowTheToe) {
  // docs/design.md: each later mechanism leaves from the current profile "the toe or higher". At
  // low phi a failure spiral dips below the toe level and leaves a pit: no later lower exit
  // may lie in it (seen before: y/H = -0.08 ... -1.75 at phi = 0, -0.11 at phi = 5; phi = 0
  // sequences now end after the first failure, on a circle of unbounded depth).
  for (auto [phi, beta, n] : {std::tuple{1.0, 90.0, 6}, std::tuple{5.0, 60.0, 4}, std::tuple{0.5, 60.0, 4}}) {
    SequenceScene s;
    s.phi_deg = phi;
    s.beta_deg = beta;
    s.height_m = 1.0;
    s.failures = n;
    const SequenceResult r = run_failure_sequence(s);
    SCOPED_TRACE("phi " + std::to_string(phi) + " beta " + std::to_string(beta) + ": " + r.stop_message);
    ASSERT_EQ(r.failures.size(), static_cast<std::size_t>(n));
    check_sequence(r);
    for (const FailureRecord& f : r.failures) {
      EXPECT_GE(f.mechanism.lower_exit.point_m.y(), -1e-9) << "failure " << f.index;
    }
  }
}

TEST(Sequence, BelowToeMechanismsAreSearchedAfterTheFirstFailure) {
  // phi = 0, beta = 60: the toe circle governs failure 1; on the profile it leaves, a
  // mechanism passing under the toe needs at least c/(gamma H) = 0.1805 (the review's brute
  // force within 5 H of the toe), more than any mechanism from the face (0.1704): the circle of
  // unbounded depth, 0.181153.
  SequenceScene s;
  s.phi_deg = 0.0;
  s.beta_deg = 60.0;
  s.height_m = 1.0;
  s.failures = 2;
  const SequenceResult r = run_failure_sequence(s);
  ASSERT_EQ(r.failures.size(), 1u) << r.stop_message;
  check_sequence(r);
  ASSERT_TRUE(r.unbounded_failure.has_value());
  EXPECT_GE(r.unbounded_failure->critical_c_over_gammaH, 0.1805);
  // phi = 0.5: friction bounds the circles; the second failure passes under the toe.
  s.phi_deg = 0.5;
  const SequenceResult f = run_failure_sequence(s);
  ASSERT_EQ(f.failures.size(), 2u) << f.stop_message;
  check_sequence(f);
  EXPECT_EQ(f.failures[1].search.pass, "below_toe");
  EXPECT_LT(f.failures[1].mechanism.lower_exit.point_m.x(), -1e-3);
  const test::PolarBlock pb = test::polar_block(f.profiles[1], f.failures[1].mechanism);
  EXPECT_REL_NEAR(f.failures[1].mechanism.first_moment_m3, pb.first_moment_m3, 1e-8);
}

TEST(Sequence, FrictionAtTheFaceAngleGivesCulmannsWedge) {
  // phi = beta - 0.1 and - 0.01 deg: the first failure is at least Culmann's plane wedge,
  // never "no admissible mechanism".
  for (auto [phi, beta] : {std::pair{89.9, 90.0}, std::pair{44.99, 45.0}, std::pair{59.99, 60.0}}) {
    SequenceScene s;
    s.phi_deg = phi;
    s.beta_deg = beta;
    s.failures = 2;
    s.min_c_over_gammaH = 0.0;  // c/(gamma H) ~ 1e-8 here
    s.min_block_area_over_H2 = 0.0;
    const SequenceResult r = run_failure_sequence(s);
    SCOPED_TRACE("phi " + std::to_string(phi) + " beta " + std::to_string(beta) + ": " + r.stop_message);
    ASSERT_GE(r.failures.size(), 1u);
    check_sequence(r);
    const double culmann = test::culmann_gammaH_over_c(phi * deg, beta * deg);
    EXPECT_LE(r.failures[0].gammaH_over_c, culmann * (1.0 + 1e-6));
  }
}

TEST(Sequence, TheFirstFailureIsReportedHoweverSmallItsCohesion) {
  // The scene's minimum c and block area end a sequence; they never hide the first failure
  // (phi = 44.99, beta = 45: c/(gamma H) = 4.7e-7, below the default 1e-6).
  SequenceScene s;
  s.phi_deg = 44.99;
  s.beta_deg = 45.0;
  s.failures = 3;
  const SequenceResult r = run_failure_sequence(s);
  ASSERT_GE(r.failures.size(), 1u) << r.stop_message;
  EXPECT_FALSE(r.computed_nothing());
  EXPECT_LT(r.failures[0].c_over_gammaH, s.min_c_over_gammaH);
  EXPECT_LE(r.failures[0].gammaH_over_c, test::culmann_gammaH_over_c(44.99 * deg, 45.0 * deg) * (1.0 + 1e-6));
  if (r.failures.size() < 3u) {
    EXPECT_EQ(r.stop, StopReason::cohesion_too_small) << r.stop_message;
  }
  check_sequence(r);
}

TEST(Sequence, LongSequencesDoNotStopFalsely) {
  // phi = 10, beta = 50: the blocks shrink towards the crest; a stop at failure 110 with "no
  // admissible mechanism" was false (a wider search goes on: failure 113 at 4.4e-4).
  SequenceScene s;
  s.phi_deg = 10.0;
  s.beta_deg = 50.0;
  s.height_m = 1.0;
  s.failures = 113;
  const SequenceResult r = run_failure_sequence(s);
  EXPECT_EQ(r.failures.size(), 113u) << r.stop_message;
  EXPECT_EQ(r.stop, StopReason::completed) << r.stop_message;
  EXPECT_FALSE(r.computed_nothing());
  check_sequence(r);
}

TEST(Sequence, ExtremeHeightsGiveTheSameDimensionlessSequence) {
  // Lengths enter only through H: the sequence is computed in units of H, so H = 1e160 (the
  // moments would overflow as H^3 in metres) and 1e-160 give the H = 1 results.
  SequenceScene a;
  a.height_m = 1.0;
  a.unit_weight_N_per_m3 = 1.0;
  a.failures = 3;
  const SequenceResult ra = run_failure_sequence(a);
  ASSERT_EQ(ra.failures.size(), 3u);
  for (double h : {1e160, 1e-160}) {
    SequenceScene b = a;
    b.height_m = h;
    const SequenceResult rb = run_failure_sequence(b);
    SCOPED_TRACE(std::to_string(h) + ": " + rb.stop_message);
    ASSERT_EQ(rb.failures.size(), 3u);
    EXPECT_EQ(rb.stop, StopReason::completed);
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_REL_NEAR(rb.failures[k].c_over_gammaH, ra.failures[k].c_over_gammaH, 1e-12);
      EXPECT_REL_NEAR(rb.failures[k].L_over_H, ra.failures[k].L_over_H, 1e-12);
      EXPECT_REL_NEAR(rb.failures[k].block_area_over_H2, ra.failures[k].block_area_over_H2, 1e-12);
      EXPECT_REL_NEAR(rb.failures[k].cohesion_Pa, ra.failures[k].c_over_gammaH * h, 1e-12);
      EXPECT_REL_NEAR(rb.failures[k].mechanism.spiral.r0_m / h, ra.failures[k].mechanism.spiral.r0_m, 1e-12);
    }
  }
}

TEST(Sequence, StopReasonsSayWhetherTheSearchGaveUp) {
  // A stop never claims that no mechanism exists: the search can only give up. The result
  // says whether anything was computed.
  EXPECT_EQ(to_string(StopReason::search_gave_up), "search_gave_up");
  SequenceScene s;
  s.failures = 1;
  const SequenceResult r = run_failure_sequence(s);
  EXPECT_FALSE(r.computed_nothing());
  EXPECT_FALSE(r.gave_up());
  // One evaluation per pass (the box centre and Culmann's seed), no local polish, no
  // widening, and upper exits 5 H to 10 H behind the crest of a vertical cliff at phi = 80: the
  // few spirals tried do no work, so the search gives up at failure 1.
  s.search.optimizer.global_algorithm = "none";
  s.search.optimizer.local_algorithm = "none";
  s.search.max_widenings = 0;
  s.search.min_exit_offset_over_depth = 5.0;
  s.search.max_exit_offset_over_depth = 10.0;
  s.search.below_toe = BelowToe::never;
  s.phi_deg = 80.0;
  const SequenceResult g = run_failure_sequence(s);
  EXPECT_TRUE(g.computed_nothing()) << g.stop_message;
  EXPECT_TRUE(g.gave_up());
  EXPECT_EQ(g.stop, StopReason::search_gave_up);
  EXPECT_NE(g.stop_message.find("gave up"), std::string::npos) << g.stop_message;
}

TEST(Sequence, SceneValidationNamesTheFieldAndRange) {
  auto expect_bad = [](SequenceScene s, const std::string& field) {
    try {
      s.validate();
      ADD_FAILURE() << "accepted bad " << field;
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind(field + " = ", 0), 0u) << msg;
      EXPECT_NE(msg.find("must be"), std::string::npos) << msg;
    }
  };
  SequenceScene s;
  s.phi_deg = 90.0;
  expect_bad(s, "phi_deg");
  s = {};
  s.phi_deg = -1.0;
  expect_bad(s, "phi_deg");
  s = {};
  s.phi_deg = std::nan("");
  expect_bad(s, "phi_deg");
  s = {};
  s.beta_deg = 34.0;  // not steeper than phi = 34
  expect_bad(s, "beta_deg");
  s = {};
  s.beta_deg = 91.0;
  expect_bad(s, "beta_deg");
  s = {};
  s.height_m = 0.0;
  expect_bad(s, "height_m");
  s = {};
  s.height_m = std::numeric_limits<double>::infinity();
  expect_bad(s, "height_m");
  s = {};
  s.unit_weight_N_per_m3 = -20.0;
  expect_bad(s, "unit_weight_N_per_m3");
  s = {};
  s.height_m = 1e300;  // gamma H = 1e303 N/m3 x 1e300 m overflows
  s.unit_weight_N_per_m3 = 1e303;
  expect_bad(s, "unit_weight_N_per_m3 * height_m");
  s = {};
  s.height_m = 1e-300;
  s.unit_weight_N_per_m3 = 1e-20;
  expect_bad(s, "unit_weight_N_per_m3 * height_m");
  s = {};
  s.failures = 0;
  expect_bad(s, "failures");
  s = {};
  s.search.max_span_rad = 3.5;
  expect_bad(s, "search.max_span_rad");
  EXPECT_THROW(run_failure_sequence(s), std::invalid_argument);
  EXPECT_EQ(to_string(StopReason::block_too_small), "block_too_small");
}

// Successive failures with a crack of given depth (phi = 34, vertical, d = 0.3 H): each profile
// after a failure ends in the crack's face, a vertical segment of that depth from the tip up to
// the new crest (the mouth), and the retreat is the mouth's; depth 0 is the intact sequence bit
// for bit.
TEST(Sequence, CrackedFailuresLeaveTheCracksFace) {
  SequenceScene s;
  s.height_m = 1.0;
  s.failures = 3;
  const SequenceResult intact = run_failure_sequence(s);
  s.search.crack.mode = CrackMode::given_depth;
  s.search.crack.depth_over_H = 0.0;
  const SequenceResult zero = run_failure_sequence(s);
  ASSERT_EQ(zero.failures.size(), intact.failures.size());
  for (std::size_t k = 0; k < zero.failures.size(); ++k) {
    EXPECT_EQ(zero.failures[k].c_over_gammaH, intact.failures[k].c_over_gammaH) << k;
    EXPECT_EQ(zero.failures[k].L_over_H, intact.failures[k].L_over_H) << k;
  }
  s.search.crack.depth_over_H = 0.3;
  const SequenceResult r = run_failure_sequence(s);
  ASSERT_EQ(r.failures.size(), 3u) << r.stop_message;
  EXPECT_NEAR(1.0 / r.failures[0].c_over_gammaH, 5.7388, 1e-4);
  for (std::size_t k = 0; k < 3; ++k) {
    const FailureRecord& f = r.failures[k];
    EXPECT_EQ(f.crack_depth_over_H, 0.3) << k;
    const Profile& after = r.profiles[k + 1];
    const Piece& face_top = after.pieces()[after.top_piece() - 1];
    ASSERT_EQ(face_top.kind, Piece::Kind::segment) << k;
    EXPECT_NEAR(face_top.start_m.x(), face_top.end_m.x(), 1e-12) << k;
    EXPECT_NEAR(face_top.end_m.y() - face_top.start_m.y(), 0.3, 1e-12) << k;
    EXPECT_NEAR(after.crest_m().x(), f.mechanism.crack_mouth_m.x(), 1e-12) << k;
    EXPECT_NEAR(f.L_over_H, f.mechanism.crack_mouth_m.x(), 1e-12) << k;
    // The block removed is the mechanism's: the area between the two profiles.
    // int y dx along the chain (signed: overhangs subtract), each polyline step clipped to
    // x in [-3, 3]: the soil's area above y = 0 there.
    const auto area_under = [](const Profile& p) {
      double a = 0.0;
      const std::vector<Vec2> pts = p.sample(1e-4);
      for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
        const Vec2 u = pts[i], v = pts[i + 1];
        if (u.x() == v.x()) continue;
        const auto y_at = [&](double x) { return u.y() + (v.y() - u.y()) * (x - u.x()) / (v.x() - u.x()); };
        const double x0 = std::clamp(u.x(), -3.0, 3.0), x1 = std::clamp(v.x(), -3.0, 3.0);
        a += 0.5 * (y_at(x0) + y_at(x1)) * (x1 - x0);
      }
      return a;
    };
    EXPECT_NEAR(area_under(r.profiles[k]) - area_under(after), f.block_area_over_H2, 1e-6) << k;
    if (k > 0) {
      EXPECT_LT(f.c_over_gammaH, r.failures[k - 1].c_over_gammaH);
    }
  }
}

}  // namespace
}  // namespace demla::la
