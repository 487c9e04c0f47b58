// The cliff under the weathering fronts (dem/experiments/src/cliff_fronts.cpp) on the small
// scene (data/scenes/cliff-nonuniform-small.toml, lambda = 400, about 1 900 discs): a bond's
// cohesion against the damage formula at its contact point, zero speeds leave the cliff
// standing, the sharp transition's first years (scratch events, retreat), the same run on two
// threads and resumed from a rest state, bit for bit. The preparation runs once (~15 s).
#include "demla/experiments/cliff_fronts.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <optional>

#include "demla/dem/protocols.hpp"
#include "demla/dem/stages.hpp"
#include "demla/experiments/cliff_events.hpp"

using namespace demla::dem;

namespace {

const std::filesystem::path kSmall = std::filesystem::path(DEMLA_SOURCE_DIR) / "data/scenes/cliff-nonuniform-small.toml";

// The small fronts cliff as shipped, with the project's calibration: the paper's laws map
// c_ini = 500 kPa to a c_mu 7 x smaller than the shipped calibration (fitted to this DEM's
// biaxial tests), under which the small cliff does not stand.
CliffSpec small_spec() { return load_cliff_spec(kSmall); }

struct Prepared {
  CliffSpec spec;
  Scene scene;
  State state;
};

const Prepared& prepared() {
  static const Prepared p = [] {
    Prepared q;
    q.spec = small_spec();
    q.scene = cliff_scene(q.spec);
    q.state = make_state(q.scene);
    run_stages(q.scene, q.state);
    return q;
  }();
  return p;
}

// The events without their wall times.
std::vector<FrontsEvent> timeless(std::vector<FrontsEvent> e) {
  for (FrontsEvent& x : e) x.seconds = 0.0;
  return e;
}

void expect_same_state(const State& a, const State& b) {
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.time_s, b.time_s);
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (std::uint32_t p = 0; p < a.particles.size(); ++p) {
    ASSERT_EQ(a.particles.x_m[p], b.particles.x_m[p]) << p;
    ASSERT_EQ(a.particles.y_m[p], b.particles.y_m[p]) << p;
    ASSERT_EQ(a.particles.vx_m_per_s[p], b.particles.vx_m_per_s[p]) << p;
  }
  EXPECT_EQ(a.contacts.c_mu_N_per_m, b.contacts.c_mu_N_per_m);
}

// The small scene's first years: the run the tests below repeat.
CliffSpec first_years_spec() {
  CliffSpec s = prepared().spec;
  s.fronts.max_years = 10.0;
  return s;
}

struct FirstYears {
  FrontsResult result;
  std::optional<FrontsStart> at_first_rest;
  std::optional<State> first_rest_state;
};

const FirstYears& first_years() {
  static const FirstYears f = [] {
    FirstYears y;
    FrontsHooks h;
    h.on_rest = [&](const FrontsStart& at, const State& s) {
      if (!y.at_first_rest) {
        y.at_first_rest = at;
        y.first_rest_state = s;
      }
    };
    y.result = weather_fronts(first_years_spec(), prepared().scene, prepared().state, h);
    return y;
  }();
  return f;
}

}  // namespace

// Two discs bonded at a gap, their contact point r_i + gap / 2 from disc i on the line of
// centres, inside both ramps: c_mu = (c_mu / c of the first failure) x c_ini (1 - D), D by hand.
TEST(CliffFronts, BondCohesionIsTheDamageAtItsContactPoint) {
  const CliffSpec spec = small_spec();
  const CliffDerived d = derive(spec);
  State s;
  ParticleStore& P = s.particles;
  // Disc i (r = 1.2 m) and disc j (r = 0.6 m) 1.9 m apart along a 30 deg line (gap 0.1 m).
  const double xi = d.x_face_m + 0.44, yi = d.y_top_m - 3.55, ang = std::numbers::pi / 6.0, dist = 1.9;
  P.x_m = {xi, xi + dist * std::cos(ang)};
  P.y_m = {yi, yi + dist * std::sin(ang)};
  P.radius_m = {1.2, 0.6};
  P.id = {0, 1};
  s.contacts.i = {0};
  s.contacts.j = {1};
  s.contacts.bond = {static_cast<std::uint8_t>(BondState::intact)};
  s.contacts.c_mu_N_per_m = {1.0};
  const double t = 5.0;  // vx t = 1.75 m, vy t = 3.5 m
  const double along = 1.2 + 0.05;
  const double xc = xi + along * std::cos(ang), yc = yi + along * std::sin(ang);
  const double dface = xc - d.x_face_m, dtop = d.y_top_m - yc;
  const double Dx = std::clamp((0.35 * t - dface) / (0.35 / 0.61), 0.0, 1.0);
  const double Dy = std::clamp((0.7 * t - dtop) / (0.7 / 0.61), 0.0, 1.0);
  ASSERT_GT(Dx, 0.0);
  ASSERT_LT(Dx, 1.0);
  ASSERT_GT(Dy, 0.0);
  ASSERT_LT(std::hypot(Dx, Dy), 1.0);
  // The calibration's c_cont / c: lambda tan(phi_mu)^K4 / K3.
  const double c_mu_per_Pa = 400.0 * std::pow(d.tan_phi_mu, spec.calibration.K4) / spec.calibration.K3_per_m;
  EXPECT_NEAR(fronts_bond_c_mu_N_per_m(spec, d, s, 0, t), c_mu_per_Pa * 500e3 * (1.0 - std::hypot(Dx, Dy)), 1e-9);
  EXPECT_NEAR(d.first_failure_c_mu_N_per_m / d.first_failure_cohesion_Pa, c_mu_per_Pa, 1e-12);
}

// vx = vy = 0: no damage anywhere, every bond keeps c_mu(c_ini), nothing fails in 20 years.
TEST(CliffFronts, ZeroFrontSpeedsLeaveTheCliffStanding) {
  CliffSpec spec = prepared().spec;
  spec.fronts.vx_m_per_yr = 0.0;
  spec.fronts.vy_m_per_yr = 0.0;
  spec.fronts.max_years = 20.0;
  const FrontsResult r = weather_fronts(spec, prepared().scene, prepared().state);
  EXPECT_EQ(r.stop, "max_years") << r.stop_message;
  EXPECT_TRUE(r.events.empty());
  EXPECT_GE(r.time_yr, 20.0);
  EXPECT_TRUE(std::isinf(r.fully_weathered_yr));
  const ContactStore& C = r.final_state.contacts;
  std::uint32_t intact = 0;
  for (std::uint32_t c = 0; c < C.size(); ++c) {
    if (C.bond[c] != static_cast<std::uint8_t>(BondState::intact)) continue;
    ++intact;
    ASSERT_EQ(C.c_mu_N_per_m[c], r.c_ini_mu_N_per_m) << c;
  }
  EXPECT_GT(intact, 1000u);
  ASSERT_FALSE(r.series.empty());
  // The crest stays where it was but for the undamped cliff's elastic ringing (well below the
  // 0.25 r_max an event's move counts from).
  const double r_max = 400.0 * 4.5e-3;
  for (const RetreatPoint& p : r.series) EXPECT_NEAR(p.L_over_H, r.series.front().L_over_H, 0.25 * r_max / 40.0);
  EXPECT_LT(r.series.front().L_over_H, 0.05);  // the crest at the face (its front disc's centre)
}

// The sharp transition (delta_y = 1.15 m, smaller than a disc): the corner is cohesionless
// after sqrt(2) vD t = 1 (1.16 yr), a disc's bonds (its centre up to r_max = 1.8 m in) some
// years later; discs fall off from then on, each a scratch event, and in 10 years the crest
// moves back (shipped run: 0.2 H).
TEST(CliffFronts, SharpTransitionScratchesTheCliffFromTheCorner) {
  const FrontsResult& r = first_years().result;
  EXPECT_EQ(r.stop, "max_years") << r.stop_message;
  ASSERT_FALSE(r.events.empty());
  EXPECT_GT(r.events.front().time_yr, 1.0 / (std::sqrt(2.0) * 0.61) - 0.05);
  int scratches = 0;
  for (const FrontsEvent& e : r.events) {
    EXPECT_FALSE(e.rest_by.empty());
    EXPECT_NE(e.kind, "wedge") << "event " << e.index << ": largest cluster " << e.largest_cluster_area_over_H2 << " H^2";
    scratches += e.kind == "scratch";
  }
  EXPECT_GT(scratches, 0);
  for (std::size_t k = 1; k < r.events.size(); ++k) EXPECT_GE(r.events[k].time_yr, r.events[k - 1].time_yr);
  EXPECT_GT(r.series.back().L_over_H, r.series.front().L_over_H + 0.1);
  EXPECT_GT(r.series.back().L_surface_over_H, r.series.front().L_surface_over_H + 0.05);
}

TEST(CliffFronts, SameResultsOnTwoThreads) {
  CliffSpec spec = first_years_spec();
  Scene scene = prepared().scene;
  State state = prepared().state;
  spec.threads = 2;
  scene.threads = 2;
  const FrontsResult two = weather_fronts(spec, scene, state);
  const FrontsResult& one = first_years().result;
  EXPECT_EQ(timeless(two.events), timeless(one.events));
  EXPECT_EQ(two.series, one.series);
  expect_same_state(two.final_state, one.final_state);
}

// From the first event's rest state, with the events and series so far: the same run.
TEST(CliffFronts, ResumedFromARestStateGivesTheSameRun) {
  const FirstYears& y = first_years();
  ASSERT_TRUE(y.at_first_rest);
  const FrontsResult resumed = weather_fronts(first_years_spec(), prepared().scene, *y.first_rest_state, {}, &*y.at_first_rest);
  EXPECT_EQ(timeless(resumed.events), timeless(y.result.events));
  EXPECT_EQ(resumed.series, y.result.series);
  EXPECT_EQ(resumed.time_yr, y.result.time_yr);
  expect_same_state(resumed.final_state, y.result.final_state);
}

// The bonded crest once no bonded top disc is left (crest_x_m NaN, the record's null) reads
// "none" in the progress and summary lines, not "nan"; a crest reads to three decimals.
TEST(CliffFronts, ABondedCrestThatIsNoneReadsNone) {
  EXPECT_EQ(bonded_crest_text(std::nan("")), "none");
  EXPECT_EQ(bonded_crest_text(0.12345), "0.123");
  EXPECT_EQ(bonded_crest_text(2.978), "2.978");
}
