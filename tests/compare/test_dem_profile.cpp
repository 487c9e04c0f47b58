// Tests of compare/src/dem_profile.cpp: the DEM surface as an LA profile, the LA bound on it,
// and the log-spiral fit of an onset velocity field. The states are built by hand (discs on a
// square lattice filling a known soil region), so every expected value is independent of the
// DEM: the limit analysis on the exact profile (la::run_failure_sequence) and the geometry of
// the lattice.
#include "demla/compare/dem_profile.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>

#include "demla/la/sequence.hpp"
#include "demla_test/cliff_lattice.hpp"
#include "demla_test/tolerance.hpp"

namespace {

using namespace demla;
using namespace demla::test;
using la::Vec2;

constexpr double deg = std::numbers::pi / 180.0;

// Is p (LA frame, H units) inside the soil below profile (H units)? Ray casting on the closed
// polygon: the sampled chain, then down and back under it.
bool inside_profile(const la::Profile& profile, const Vec2& p) {
  std::vector<Vec2> poly = profile.sample(1e-3);
  poly.emplace_back(poly.back().x(), -10.0);
  poly.emplace_back(poly.front().x(), -10.0);
  bool in = false;
  for (std::size_t a = 0, b = poly.size() - 1; a < poly.size(); b = a++) {
    if ((poly[a].y() > p.y()) != (poly[b].y() > p.y()) &&
        p.x() < poly[b].x() + (poly[a].x() - poly[b].x()) * (p.y() - poly[b].y()) / (poly[a].y() - poly[b].y()))
      in = !in;
  }
  return in;
}

// (a) Discs filling the intact cliff: the profile is the vertical cliff, the bound LA's first
// failure. Disc radius H / 24 (within [r_min, r_max] = [0.6, 1.8] m at lambda = 400) so the
// lattice's rows end exactly at the top: the top level is H, the face x_face.
TEST(DemProfile, IntactLatticeCliffGivesLaFirstFailure) {
  const dem::CliffSpec spec = spec_at(400.0);
  const dem::CliffDerived d = dem::derive(spec);
  const double H = spec.height_m, r = H / 24.0;
  const dem::State s = discs_state(lattice(spec, r, intact_cliff), r);
  const compare::DemSurface surf = compare::dem_surface(spec, s);
  ASSERT_TRUE(surf.ok) << surf.message;
  EXPECT_NEAR(surf.top_level_over_H, 1.0, 1e-12);
  // The face within r_max of x = 0 at every vertex, the toe at y = 0, the crest at the top.
  for (std::size_t i = surf.toe_index; i <= surf.crest_index; ++i)
    EXPECT_LE(std::abs(surf.polyline_over_H[i].x()), d.r_max_m / H) << "vertex " << i;
  EXPECT_EQ(surf.toe_over_H().y(), 0.0);
  EXPECT_EQ(surf.crest_over_H().y(), surf.top_level_over_H);
  const la::SequenceResult seq = la_sequence(spec, 1);
  ASSERT_EQ(seq.failures.size(), 1u);
  const double c_la = seq.failures[0].c_over_gammaH;  // 0.1377
  EXPECT_NEAR(c_la, 0.1377, 5e-4);
  const compare::DemBound b = compare::bound_on_dem_profile(spec, s);
  ASSERT_TRUE(b.found) << b.message;
  // Discretisation: the face is vertical to one envelope sample (r_min = 0.015 H) and the
  // crest is rounded by one disc (r = 0.042 H, losing ~ (1 - pi/4) r^2 of the corner): 1 %.
  EXPECT_REL_NEAR(b.c_over_gammaH, c_la, 0.01);
  EXPECT_NEAR(b.L_over_H, seq.failures[0].L_over_H, 2.0 * d.r_max_m / H);
  EXPECT_GE(b.profile_points, 4u);
  EXPECT_LE(b.profile_points, 8u);  // Douglas-Peucker leaves the straight face nearly bare
  std::printf("intact lattice: c/(gamma H) %.5f (LA %.5f, %+.2f %%), L/H %.4f (LA %.4f), %zu profile points, %.3f s\n",
              b.c_over_gammaH, c_la, 100.0 * (b.c_over_gammaH - c_la) / c_la, b.L_over_H, seq.failures[0].L_over_H,
              b.profile_points, b.seconds);
}

// (a'') Discs against the back wall that sit lower (a wall layer; here the top two discs of
// the last column missing) do not hide the crest: the scan for it starts 2 r_max plus the
// closing width before the back end. Before, this standing cliff had "no crest" (as the
// lambda = 66.7 cliff of demla compare did).
TEST(DemProfile, LowerDiscsAtTheBackWallDoNotHideTheCrest) {
  const dem::CliffSpec spec = spec_at(400.0);
  const double H = spec.height_m, r = H / 24.0;
  const auto notched = [&](const Vec2& p) {
    return intact_cliff(p) && !(p.x() > 3.0 - 2.0 * r / H && p.y() > 1.0 - 4.0 * r / H);
  };
  const dem::State s = discs_state(lattice(spec, r, notched), r);
  const compare::DemSurface surf = compare::dem_surface(spec, s);
  ASSERT_TRUE(surf.ok) << surf.message;
  EXPECT_NEAR(surf.crest_over_H().x(), 0.0, 2.0 * r / H);
  const compare::DemBound b = compare::bound_on_dem_profile(spec, s);
  ASSERT_TRUE(b.found) << b.message;
  EXPECT_REL_NEAR(b.c_over_gammaH, la_sequence(spec, 1).failures[0].c_over_gammaH, 0.01);
}

// (a') The material rule: a heap of unbonded debris at the toe is not soil under the default
// rule (bonded), and is under SurfaceMaterial::all.
TEST(DemProfile, UnbondedDebrisIsNotSoilByDefault) {
  const dem::CliffSpec spec = spec_at(400.0);
  const double H = spec.height_m, r = H / 24.0;
  std::vector<Vec2> c = lattice(spec, r, intact_cliff);
  const std::size_t n_soil = c.size();
  // Debris: a heap 0.25 H high, 0.25 H in front of the face.
  for (const Vec2& p : lattice(spec, r, [](const Vec2& q) { return q.y() > 0.0 && q.y() < 0.25 && q.x() > -0.25 && q.x() < 0.0; }))
    c.push_back(p);
  dem::State s = discs_state(c, r);
  // Bonds: every soil disc to its vertical neighbour (intact); the debris discs' bonds broken.
  dem::ContactStore& C = s.contacts;
  auto add = [&](std::uint32_t i, std::uint32_t j, dem::BondState b) {
    C.i.push_back(i);
    C.j.push_back(j);
    C.fs_N.push_back(0.0);
    C.bond.push_back(static_cast<std::uint8_t>(b));
    C.c_mu_N_per_m.push_back(0.0);
  };
  for (std::uint32_t i = 0; i + 1 < n_soil; ++i) {
    if (std::abs(c[i + 1].x() - c[i].x()) < 1e-9 && std::abs(c[i + 1].y() - c[i].y() - 2.0 * r) < 1e-9)
      add(i, i + 1, dem::BondState::intact);
  }
  for (std::uint32_t i = static_cast<std::uint32_t>(n_soil); i + 1 < c.size(); ++i) add(i, i + 1, dem::BondState::broken_tension);
  const compare::DemSurface bonded = compare::dem_surface(spec, s);
  ASSERT_TRUE(bonded.ok) << bonded.message;
  EXPECT_GE(bonded.toe_over_H().x(), -2.0 * r / H);
  compare::SurfaceOptions all;
  all.material = compare::SurfaceMaterial::all;
  const compare::DemSurface with_debris = compare::dem_surface(spec, s, all);
  ASSERT_TRUE(with_debris.ok) << with_debris.message;
  EXPECT_LE(with_debris.toe_over_H().x(), -0.25 + 2.0 * r / H);
  EXPECT_GT(with_debris.discs_used, bonded.discs_used);
}

// (b) Discs filling the LA profile after failure 1 (a disc where its centre is in the soil):
// the bound on it is LA's failure 2 (the profile's own critical value).
TEST(DemProfile, LatticeOfLaProfileAfterFailure1GivesLaFailure2) {
  const dem::CliffSpec spec = spec_at(100.0);  // r_min = 0.15 m, r_max = 0.45 m
  const dem::CliffDerived d = dem::derive(spec);
  const double H = spec.height_m, r = H / 96.0;  // 0.417 m, in [r_min, r_max]
  const la::SequenceResult seq = la_sequence(spec, 2);
  ASSERT_EQ(seq.failures.size(), 2u);
  const la::Profile after1 = seq.profiles[1].scaled(1.0 / H);
  const dem::State s = discs_state(lattice(spec, r, [&](const Vec2& p) { return inside_profile(after1, p); }), r);
  const compare::DemBound b = compare::bound_on_dem_profile(spec, s);
  ASSERT_TRUE(b.found) << b.message;
  const la::FailureRecord& f2 = seq.failures[1];
  // The crest where failure 1 left it (within a disc and a sample).
  EXPECT_NEAR(b.surface.crest_over_H().x(), seq.failures[0].L_over_H, 2.0 * d.r_max_m / H);
  // Discretisation: the envelope lies within r of the exact surface (centres inside the soil)
  // and Douglas-Peucker moves it by r_max at most: the profile is within 2 r_max = 0.0225 H of
  // LA's; c/(gamma H) scales with the height of the face it fails, so to ~ 2 r_max / H.
  const double tol = 2.0 * d.r_max_m / H;
  EXPECT_REL_NEAR(b.c_over_gammaH, f2.critical_c_over_gammaH, tol);
  EXPECT_NEAR(b.L_over_H, f2.L_over_H, 2.0 * tol);
  std::printf("after failure 1: c/(gamma H) %.5f (LA failure 2 %.5f, %+.2f %%), L/H %.4f (LA %.4f), %zu profile "
              "points, %d evaluations, %.3f s\n",
              b.c_over_gammaH, f2.critical_c_over_gammaH,
              100.0 * (b.c_over_gammaH - f2.critical_c_over_gammaH) / f2.critical_c_over_gammaH, b.L_over_H, f2.L_over_H,
              b.profile_points, b.evaluations, b.seconds);
}

// (c) A rigid rotation of the discs inside LA's first-failure block about its centre: the fit
// recovers the centre, r0, theta0 and thetah.
TEST(DemProfile, FitRecoversSyntheticRotationOfLaBlock) {
  const dem::CliffSpec spec = spec_at(100.0);
  const dem::CliffDerived d = dem::derive(spec);
  const double H = spec.height_m, r = H / 96.0;
  const la::SequenceResult seq = la_sequence(spec, 1);
  ASSERT_EQ(seq.failures.size(), 1u);
  const la::Mechanism& m = seq.failures[0].mechanism;  // metres, LA frame
  const compare::SpiralFields la_f = compare::spiral_fields(m, H);
  const la::LogSpiral sp{la_f.centre_over_H, la_f.r0_over_H, la_f.theta0_rad, la_f.tan_phi};
  const double omega = -0.05;  // rad/s, clockwise: out of the face
  const Vec2 centre_m = la_f.centre_over_H * H + Vec2(d.x_face_m, d.y_ground_m);
  auto in_block = [&](const Vec2& p_m) {
    return in_spiral_block(sp, la_f.theta0_rad, la_f.thetah_rad, (p_m - Vec2(d.x_face_m, d.y_ground_m)) / H);
  };
  const dem::State s = discs_state(lattice(spec, r, intact_cliff), r, [&](const Vec2& p) {
    if (!in_block(p)) return Vec2(0.0, 0.0);
    const Vec2 q = p - centre_m;
    return Vec2(-omega * q.y(), omega * q.x());
  });
  const double tan_phi = std::tan(spec.phi_deg * deg);
  const compare::SpiralFit fit = compare::fit_log_spiral(spec, s, tan_phi);
  ASSERT_TRUE(fit.ok) << fit.message;
  // Exact rigid velocities: the centre and omega to round-off.
  EXPECT_NEAR(fit.centre_over_H.x(), la_f.centre_over_H.x(), 1e-9);
  EXPECT_NEAR(fit.centre_over_H.y(), la_f.centre_over_H.y(), 1e-9);
  EXPECT_NEAR(fit.omega_rad_per_s, omega, 1e-12);
  EXPECT_LT(fit.rotation_rms_rel, 1e-9);
  EXPECT_EQ(fit.centre_from, "rotation");
  // The boundary: midway between the last moving and the first still lattice disc, so each
  // point lies within one spacing s = 2r = 0.021 H of the spiral: r0 within s, and the exits
  // (where the spiral meets the top and the face) within s / r0 of angle, with a factor 2 for
  // the shallow incidence at the exits.
  const double spacing = 2.0 * r / H;
  EXPECT_NEAR(fit.r0_over_H, la_f.r0_over_H, spacing);
  EXPECT_NEAR(fit.theta0_rad, la_f.theta0_rad, 2.0 * spacing / la_f.r0_over_H);
  EXPECT_NEAR(fit.thetah_rad, la_f.thetah_rad, 2.0 * spacing / la_f.r0_over_H);
  EXPECT_LT(fit.rms_over_H, spacing);
  EXPECT_GE(fit.points, 20u);
  EXPECT_NEAR(fit.upper_exit_over_H.y(), 1.0, spacing);
  std::printf("fit: centre (%.4f, %.4f) r0 %.4f theta0 %.4f thetah %.4f rms %.4f, %u points; LA: centre (%.4f, %.4f) "
              "r0 %.4f theta0 %.4f thetah %.4f\n",
              fit.centre_over_H.x(), fit.centre_over_H.y(), fit.r0_over_H, fit.theta0_rad, fit.thetah_rad, fit.rms_over_H,
              fit.points, la_f.centre_over_H.x(), la_f.centre_over_H.y(), la_f.r0_over_H, la_f.theta0_rad,
              la_f.thetah_rad);
}

// (c'') As (c), with discs shaken far behind the block (the elastic waves of an onset: here
// every 7th disc beyond 1.5 H behind the face at 40 % of the block's largest speed, in turning
// directions): they form no connected group with the block, and the fit stays exact.
TEST(DemProfile, FitIgnoresDiscsShakenFarFromTheBlock) {
  const dem::CliffSpec spec = spec_at(100.0);
  const dem::CliffDerived d = dem::derive(spec);
  const double H = spec.height_m, r = H / 96.0;
  const la::SequenceResult seq = la_sequence(spec, 1);
  ASSERT_EQ(seq.failures.size(), 1u);
  const compare::SpiralFields la_f = compare::spiral_fields(seq.failures[0].mechanism, H);
  const la::LogSpiral sp{la_f.centre_over_H, la_f.r0_over_H, la_f.theta0_rad, la_f.tan_phi};
  const double omega = -0.05;
  const Vec2 centre_m = la_f.centre_over_H * H + Vec2(d.x_face_m, d.y_ground_m);
  const double v_block = std::abs(omega) * (sp.point_m(la_f.thetah_rad) - sp.centre_m).norm() * H;
  std::vector<Vec2> c = lattice(spec, r, intact_cliff);
  std::vector<Vec2> v(c.size(), Vec2(0.0, 0.0));
  std::size_t shaken = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const Vec2 p_la = (c[k] - Vec2(d.x_face_m, d.y_ground_m)) / H;
    if (in_spiral_block(sp, la_f.theta0_rad, la_f.thetah_rad, p_la)) {
      v[k] = omega * Vec2(-(c[k] - centre_m).y(), (c[k] - centre_m).x());
    } else if (p_la.x() > 1.5 && k % 7 == 0) {
      v[k] = 0.4 * v_block * Vec2(std::cos(0.1 * double(k)), std::sin(0.1 * double(k)));
      ++shaken;
    }
  }
  ASSERT_GT(shaken, 100u);
  dem::State s = discs_state(c, r);
  for (std::size_t i = 0; i < c.size(); ++i) s.particles.vx_m_per_s[i] = v[i].x(), s.particles.vy_m_per_s[i] = v[i].y();
  const compare::SpiralFit fit = compare::fit_log_spiral(spec, s, std::tan(spec.phi_deg * deg));
  ASSERT_TRUE(fit.ok) << fit.message;
  EXPECT_EQ(fit.centre_from, "rotation");
  EXPECT_NEAR(fit.centre_over_H.x(), la_f.centre_over_H.x(), 1e-9);
  EXPECT_NEAR(fit.centre_over_H.y(), la_f.centre_over_H.y(), 1e-9);
  EXPECT_NEAR(fit.omega_rad_per_s, omega, 1e-12);
  EXPECT_NEAR(fit.r0_over_H, la_f.r0_over_H, 2.0 * r / H);
}

// (c') The same block sliding (every disc of it at one velocity, no rotation): the rigid fit
// finds no centre (omega = 0), the spiral's centre comes from the interface's geometry.
TEST(DemProfile, FitOfSlidingLaBlockUsesGeometry) {
  const dem::CliffSpec spec = spec_at(100.0);
  const dem::CliffDerived d = dem::derive(spec);
  const double H = spec.height_m, r = H / 96.0;
  const la::SequenceResult seq = la_sequence(spec, 1);
  ASSERT_EQ(seq.failures.size(), 1u);
  const compare::SpiralFields la_f = compare::spiral_fields(seq.failures[0].mechanism, H);
  const la::LogSpiral sp{la_f.centre_over_H, la_f.r0_over_H, la_f.theta0_rad, la_f.tan_phi};
  auto in_block = [&](const Vec2& p_m) {
    return in_spiral_block(sp, la_f.theta0_rad, la_f.thetah_rad, (p_m - Vec2(d.x_face_m, d.y_ground_m)) / H);
  };
  const dem::State s = discs_state(lattice(spec, r, intact_cliff), r,
                                   [&](const Vec2& p) { return in_block(p) ? Vec2(-0.3, -0.3) : Vec2(0.0, 0.0); });
  const compare::SpiralFit fit = compare::fit_log_spiral(spec, s, std::tan(spec.phi_deg * deg));
  ASSERT_TRUE(fit.ok) << fit.message;
  EXPECT_EQ(fit.centre_from, "geometry");
  EXPECT_EQ(fit.omega_rad_per_s, 0.0);
  // The interface is the lattice's staircase along the spiral (within one spacing s = 2r): the
  // fitted curve lies within s of it, and its exits within 2 s of the LA's (the top exit moves
  // along the top, the lower one stays at the toe). The centre and r0 are ill-conditioned by
  // a short arc (0.36 rad): not checked beyond the exits.
  const double spacing = 2.0 * r / H;
  EXPECT_LT(fit.rms_over_H, spacing);
  const Vec2 up = sp.point_m(la_f.theta0_rad), low = sp.point_m(la_f.thetah_rad);
  EXPECT_NEAR(fit.upper_exit_over_H.x(), up.x(), 2.0 * spacing);
  EXPECT_NEAR(fit.upper_exit_over_H.y(), up.y(), 2.0 * spacing);
  EXPECT_NEAR(fit.lower_exit_over_H.x(), low.x(), 2.0 * spacing);
  EXPECT_NEAR(fit.lower_exit_over_H.y(), low.y(), 2.0 * spacing);
  std::printf("sliding fit: centre (%.4f, %.4f) r0 %.4f theta0 %.4f thetah %.4f rms %.4f, %u points, exits (%.4f %.4f) "
              "(%.4f %.4f); LA: centre (%.4f, %.4f) r0 %.4f theta0 %.4f thetah %.4f exits (%.4f %.4f) (%.4f %.4f)\n",
              fit.centre_over_H.x(), fit.centre_over_H.y(), fit.r0_over_H, fit.theta0_rad, fit.thetah_rad, fit.rms_over_H,
              fit.points, fit.upper_exit_over_H.x(), fit.upper_exit_over_H.y(), fit.lower_exit_over_H.x(),
              fit.lower_exit_over_H.y(), la_f.centre_over_H.x(), la_f.centre_over_H.y(), la_f.r0_over_H, la_f.theta0_rad,
              la_f.thetah_rad, up.x(), up.y(), low.x(), low.y());
}

void expect_clean(const compare::SpiralFit& f) {
  EXPECT_FALSE(f.ok);
  EXPECT_FALSE(f.message.empty());
  for (double v : {f.centre_over_H.x(), f.centre_over_H.y(), f.r0_over_H, f.theta0_rad, f.thetah_rad, f.rms_over_H,
                   f.omega_rad_per_s})
    EXPECT_TRUE(std::isfinite(v));
}

// (d) Bad input: an empty state, a state at rest, a translating block: ok = false with a
// message, no throw, no NaN.
TEST(DemProfile, BadInputGivesMessageNotThrowOrNan) {
  const dem::CliffSpec spec = spec_at(400.0);
  const double H = spec.height_m, r = H / 24.0;
  const double tan_phi = std::tan(spec.phi_deg * deg);
  const dem::State empty;
  const compare::DemSurface surf = compare::dem_surface(spec, empty);
  EXPECT_FALSE(surf.ok);
  EXPECT_FALSE(surf.message.empty());
  EXPECT_THROW(compare::dem_profile(surf), std::invalid_argument);
  compare::DemBound b;
  EXPECT_NO_THROW(b = compare::bound_on_dem_profile(spec, empty));
  EXPECT_FALSE(b.found);
  EXPECT_FALSE(b.message.empty());
  EXPECT_TRUE(std::isfinite(b.c_over_gammaH));
  compare::SpiralFit f;
  EXPECT_NO_THROW(f = compare::fit_log_spiral(spec, empty, tan_phi));
  expect_clean(f);
  const std::vector<Vec2> c = lattice(spec, r, intact_cliff);
  EXPECT_NO_THROW(f = compare::fit_log_spiral(spec, discs_state(c, r), tan_phi));
  expect_clean(f);
  EXPECT_NE(f.message.find("no disc moves"), std::string::npos) << f.message;
  // A single moving disc: too few (said in the singular).
  EXPECT_NO_THROW(f = compare::fit_log_spiral(spec, discs_state(c, r, [&](const Vec2& p) {
                                                return (p - c[100]).norm() < 1e-9 ? Vec2(1.0, 0.0) : Vec2(0.0, 0.0);
                                              }),
                                              tan_phi));
  expect_clean(f);
  EXPECT_NE(f.message.find("1 moving disc ("), std::string::npos) << f.message;
  // A negative tan_phi.
  EXPECT_NO_THROW(f = compare::fit_log_spiral(spec, discs_state(c, r), -0.1));
  expect_clean(f);
}

}  // namespace
