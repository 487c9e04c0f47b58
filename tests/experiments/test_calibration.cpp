// Calibration mathematics (dem/experiments/src/calibration.cpp): least squares against Eigen's QR,
// Student-t quantiles against tables, recovery of the paper's laws from synthetic failure
// points (exact without noise, within the intervals with noise), Monte-Carlo coverage of the
// 95 % intervals, c_lim, the micro <-> macro map (inverse of each other, Table III), the
// text form and the calibration file (load_calibration_file).
#include "demla/experiments/calibration.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "demla_test/scratch.hpp"
#include "demla_test/tolerance.hpp"

using namespace demla::dem::calibration;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The paper's laws as the synthetic truth (calibration.hpp, UNITS: K3 = 775 1/m with c in Pa
// and c_mu in N per metre of thickness).
constexpr double kK1 = 11.2, kK2 = 1.90, kK3 = 775.0, kK4 = 0.6;

double phi_of(double tan_phi_mu) { return kK1 + kK2 * std::atan(tan_phi_mu) / kDeg; }
double c_of(double tan_phi_mu, double c_mu) { return kK3 * c_mu / std::pow(tan_phi_mu, kK4); }

// Failure points on t = s sin(phi) + c cos(phi) at confining pressures p (sx = p, sy = peak),
// plus noise on t.
std::vector<FailurePoint> envelope_points(double phi_deg, double c_Pa, const std::vector<double>& p_Pa,
                                          std::mt19937_64* rng = nullptr, double noise_Pa = 0.0) {
  std::vector<FailurePoint> pts;
  std::normal_distribution<double> noise(0.0, noise_Pa > 0.0 ? noise_Pa : 1.0);
  const double sn = std::sin(phi_deg * kDeg), cs = std::cos(phi_deg * kDeg);
  for (double p : p_Pa) {
    // sigma_x = p, t = s sin + c cos with s = p + t  ->  t = (p sin + c cos) / (1 - sin).
    double t = (p * sn + c_Pa * cs) / (1.0 - sn);
    const double s = p + t;
    if (rng) t += noise(*rng);
    pts.push_back({s, t});
  }
  return pts;
}

const std::vector<double> kPressures = {0.0, 50e3, 100e3, 200e3, 300e3, 400e3, 500e3};

}  // namespace

// ---------------------------------------------------------------------------------------
TEST(Calibration, StudentQuantileMatchesClosedFormsAndTables) {
  // Closed-form CDFs: dof 1 (Cauchy) q = tan(pi level / 2); dof 2: q / sqrt(2 + q^2) = level;
  // dof 5: F(q) = 1/2 + (th + sin th cos th (1 + 2/3 cos^2 th)) / pi, th = atan(q / sqrt 5),
  // inverted by bisection.
  for (double level : {0.9, 0.95, 0.99}) {
    EXPECT_REL_NEAR(student_t_quantile(level, 1), std::tan(std::numbers::pi * level / 2.0), 1e-12);
    EXPECT_REL_NEAR(student_t_quantile(level, 2), level * std::sqrt(2.0 / (1.0 - level * level)), 1e-12);
    auto F5 = [](double q) {
      const double th = std::atan(q / std::sqrt(5.0)), c = std::cos(th);
      return 0.5 + (th + std::sin(th) * c * (1.0 + 2.0 / 3.0 * c * c)) / std::numbers::pi;
    };
    double lo = 0.0, hi = 20.0;
    for (int k = 0; k < 200; ++k) ((F5(0.5 * (lo + hi)) < 0.5 + 0.5 * level) ? lo : hi) = 0.5 * (lo + hi);
    EXPECT_REL_NEAR(student_t_quantile(level, 5), lo, 1e-12);
  }
  // Standard tables.
  EXPECT_NEAR(student_t_quantile(0.95, 10), 2.2281388519649385, 1e-10);
  EXPECT_NEAR(student_t_quantile(0.99, 10), 3.1692726726169518, 1e-10);
  EXPECT_NEAR(student_t_quantile(0.95, 1000000), 1.959963984540054, 1e-5);
  EXPECT_TRUE(std::isinf(student_t_quantile(0.95, 0)));
  EXPECT_THROW((void)student_t_quantile(1.0, 3), std::invalid_argument);
}

// The closed-form centred OLS against an independent route: Eigen's Householder QR of the
// design matrix, covariance sigma^2 (R^T R)^-1.
TEST(Calibration, LineFitMatchesEigenQr) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> ux(1e5, 6e5);
  std::normal_distribution<double> e(0.0, 7e3);
  const int n = 9;
  std::vector<double> x(n), y(n);
  for (int i = 0; i < n; ++i) {
    x[i] = ux(rng);
    y[i] = 2e4 + 0.55 * x[i] + e(rng);
  }
  const LineFit f = fit_line(x, y, 0.95);
  ASSERT_EQ(f.status, FitStatus::ok) << f.message;

  Eigen::MatrixXd A(n, 2);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    A(i, 0) = 1.0;
    A(i, 1) = x[i];
    b(i) = y[i];
  }
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  const Eigen::Vector2d beta = qr.solve(b);
  const Eigen::VectorXd r = b - A * beta;
  const double sigma2 = r.squaredNorm() / (n - 2);
  const Eigen::Matrix2d R = qr.matrixQR().topLeftCorner(2, 2).triangularView<Eigen::Upper>();
  const Eigen::Matrix2d Rinv = R.inverse();
  const Eigen::Matrix2d cov = sigma2 * Rinv * Rinv.transpose();

  EXPECT_REL_NEAR(f.intercept, beta(0), 1e-10);
  EXPECT_REL_NEAR(f.slope, beta(1), 1e-10);
  EXPECT_REL_NEAR(f.intercept_se, std::sqrt(cov(0, 0)), 1e-9);
  EXPECT_REL_NEAR(f.slope_se, std::sqrt(cov(1, 1)), 1e-9);
  EXPECT_REL_NEAR(f.cov_slope_intercept, cov(0, 1), 1e-9);
  EXPECT_REL_NEAR(f.residual_sd, std::sqrt(sigma2), 1e-9);
  ASSERT_EQ(f.residuals.size(), static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) EXPECT_NEAR(f.residuals[i], r(i), 1e-8);
  const double syy = (b.array() - b.mean()).square().sum();
  EXPECT_REL_NEAR(f.r2, 1.0 - r.squaredNorm() / syy, 1e-12);
  const double q = student_t_quantile(0.95, n - 2);
  EXPECT_REL_NEAR(f.slope_ci.hi - f.slope_ci.lo, 2.0 * q * f.slope_se, 1e-12);
}

TEST(Calibration, LineFitExactWithoutNoiseAndRefusals) {
  const std::vector<double> x = {1.0, 2.0, 4.0, 7.0};
  std::vector<double> y;
  for (double v : x) y.push_back(3.0 - 0.25 * v);
  const LineFit f = fit_line(x, y);
  ASSERT_EQ(f.status, FitStatus::ok);
  EXPECT_NEAR(f.slope, -0.25, 1e-12);
  EXPECT_NEAR(f.intercept, 3.0, 1e-12);
  EXPECT_NEAR(f.r2, 1.0, 1e-12);
  EXPECT_NEAR(f.slope_se, 0.0, 1e-12);

  // Two points: exact line, unknown spread, whole-line intervals.
  const LineFit two = fit_line({0.0, 1.0}, {1.0, 3.0});
  ASSERT_EQ(two.status, FitStatus::ok);
  EXPECT_DOUBLE_EQ(two.slope, 2.0);
  EXPECT_TRUE(std::isinf(two.slope_se));
  EXPECT_TRUE(std::isinf(two.slope_ci.hi) && std::isinf(two.slope_ci.lo));

  EXPECT_EQ(fit_line({1.0}, {1.0}).status, FitStatus::too_few_points);
  EXPECT_EQ(fit_line({}, {}).status, FitStatus::too_few_points);
  EXPECT_EQ(fit_line({1.0, 2.0}, {1.0}).status, FitStatus::invalid_point);
  EXPECT_EQ(fit_line({1.0, NAN, 3.0}, {1.0, 2.0, 3.0}).status, FitStatus::invalid_point);
  EXPECT_EQ(fit_line({2.0, 2.0, 2.0}, {1.0, 2.0, 3.0}).status, FitStatus::degenerate);
}

// ---------------------------------------------------------------------------------------
TEST(Calibration, EnvelopeRecoversPhiAndCohesionExactly) {
  const double phi = 33.0, c = 50e3;
  const Envelope e = fit_envelope(envelope_points(phi, c, kPressures));
  ASSERT_EQ(e.status, FitStatus::ok) << e.message;
  EXPECT_NEAR(e.phi_deg, phi, 1e-12);
  EXPECT_NEAR(e.cohesion_Pa / c, 1.0, 1e-12);
  EXPECT_NEAR(e.line.slope, std::sin(phi * kDeg), 1e-14);
  EXPECT_NEAR(e.line.intercept / (c * std::cos(phi * kDeg)), 1.0, 1e-12);
  EXPECT_NEAR(e.line.r2, 1.0, 1e-12);
}

TEST(Calibration, EnvelopeWithNoiseHasTheTruthInItsInterval) {
  std::mt19937_64 rng(8);
  const double phi = 33.0, c = 50e3;
  const Envelope e = fit_envelope(envelope_points(phi, c, kPressures, &rng, 8e3), 0.95);
  ASSERT_EQ(e.status, FitStatus::ok) << e.message;
  EXPECT_TRUE(e.phi_ci_deg.contains(phi)) << e.phi_ci_deg.lo << " .. " << e.phi_ci_deg.hi;
  EXPECT_TRUE(e.cohesion_ci_Pa.contains(c)) << e.cohesion_ci_Pa.lo << " .. " << e.cohesion_ci_Pa.hi;
  EXPECT_LT(std::abs(e.phi_deg - phi), 4.0 * e.phi_se_deg);
  EXPECT_LT(std::abs(e.cohesion_Pa - c), 4.0 * e.cohesion_se_Pa);
  EXPECT_GT(e.phi_se_deg, 0.0);
  EXPECT_GT(e.cohesion_se_Pa, 0.0);

  // The delta method against a central-difference Jacobian of (phi, c)(a, b) and the line's
  // covariance matrix.
  const double a = e.line.slope, b = e.line.intercept;
  auto phi_ab = [](double sa, double) { return std::asin(sa) / kDeg; };
  auto c_ab = [](double sa, double sb) { return sb / std::sqrt(1.0 - sa * sa); };
  const double ha = 1e-6, hb = 1e-3;
  const double jpa = (phi_ab(a + ha, b) - phi_ab(a - ha, b)) / (2 * ha);
  const double jca = (c_ab(a + ha, b) - c_ab(a - ha, b)) / (2 * ha);
  const double jcb = (c_ab(a, b + hb) - c_ab(a, b - hb)) / (2 * hb);
  const double va = e.line.slope_se * e.line.slope_se, vb = e.line.intercept_se * e.line.intercept_se;
  const double cab = e.line.cov_slope_intercept;
  EXPECT_REL_NEAR(e.phi_se_deg, std::abs(jpa) * e.line.slope_se, 1e-7);
  EXPECT_REL_NEAR(e.cohesion_se_Pa, std::sqrt(jca * jca * va + jcb * jcb * vb + 2 * jca * jcb * cab), 1e-7);
  const double q = student_t_quantile(0.95, static_cast<int>(kPressures.size()) - 2);
  EXPECT_REL_NEAR(e.cohesion_ci_Pa.hi, e.cohesion_Pa + q * e.cohesion_se_Pa, 1e-12);
}

// The delta-method standard errors of phi and c against a Monte Carlo of many noisy
// specimens: the spread of the estimates matches the RMS of the reported errors, and the
// 95 % intervals cover the truth about 95 % of the time.
TEST(Calibration, EnvelopeIntervalsCoverTheTruthInMonteCarlo) {
  std::mt19937_64 rng(2008);
  const double phi = 33.0, c = 50e3, noise = 8e3;
  const int reps = 4000;
  int cover_phi = 0, cover_c = 0, cover_a = 0;
  double sum_phi = 0, sum_phi2 = 0, sum_c = 0, sum_c2 = 0, sum_se_phi2 = 0, sum_se_c2 = 0;
  for (int k = 0; k < reps; ++k) {
    const Envelope e = fit_envelope(envelope_points(phi, c, kPressures, &rng, noise), 0.95);
    ASSERT_EQ(e.status, FitStatus::ok) << e.message;
    cover_phi += e.phi_ci_deg.contains(phi);
    cover_c += e.cohesion_ci_Pa.contains(c);
    cover_a += e.line.slope_ci.contains(std::sin(phi * kDeg));
    sum_phi += e.phi_deg;
    sum_phi2 += e.phi_deg * e.phi_deg;
    sum_c += e.cohesion_Pa;
    sum_c2 += e.cohesion_Pa * e.cohesion_Pa;
    sum_se_phi2 += e.phi_se_deg * e.phi_se_deg;
    sum_se_c2 += e.cohesion_se_Pa * e.cohesion_se_Pa;
  }
  const double sd_phi = std::sqrt(sum_phi2 / reps - (sum_phi / reps) * (sum_phi / reps));
  const double sd_c = std::sqrt(sum_c2 / reps - (sum_c / reps) * (sum_c / reps));
  // Binomial sd of the coverage over 4000 replicates: 0.0034; allow 0.015 (~4.4 sd).
  EXPECT_NEAR(cover_a / double(reps), 0.95, 0.015);
  EXPECT_NEAR(cover_phi / double(reps), 0.95, 0.015);
  EXPECT_NEAR(cover_c / double(reps), 0.95, 0.015);
  EXPECT_REL_NEAR(std::sqrt(sum_se_phi2 / reps), sd_phi, 0.05);
  EXPECT_REL_NEAR(std::sqrt(sum_se_c2 / reps), sd_c, 0.05);
}

TEST(Calibration, EnvelopeRefusals) {
  EXPECT_EQ(fit_envelope({}).status, FitStatus::too_few_points);
  EXPECT_EQ(fit_envelope({{1e5, 5e4}}).status, FitStatus::too_few_points);
  EXPECT_EQ(fit_envelope({{1e5, 5e4}, {1e5, 6e4}}).status, FitStatus::degenerate);
  // t = 1.2 s: slope above 1; t falling with s: slope below 0; flat: slope 0.
  const Envelope steep = fit_envelope({{1e5, 1.2e5}, {2e5, 2.4e5}, {3e5, 3.6e5}});
  EXPECT_EQ(steep.status, FitStatus::slope_out_of_range);
  EXPECT_NEAR(steep.line.slope, 1.2, 1e-12);  // the line is kept for diagnosis
  EXPECT_FALSE(steep.message.empty());
  EXPECT_EQ(fit_envelope({{1e5, 3e4}, {2e5, 2e4}, {3e5, 1e4}}).status, FitStatus::slope_out_of_range);
  EXPECT_EQ(fit_envelope({{1e5, 3e4}, {2e5, 3e4}, {3e5, 3e4}}).status, FitStatus::slope_out_of_range);
  EXPECT_EQ(fit_envelope({{1e5, 3e4}, {2e5, INFINITY}}).status, FitStatus::invalid_point);
}

// ---------------------------------------------------------------------------------------
// From failure points through the envelopes to the friction law: exact without noise.
TEST(Calibration, FrictionLawFromEnvelopesExact) {
  std::vector<double> tans = {0.0, 0.04, 0.1, 0.2, 0.3}, phis;
  for (double tm : tans) {
    const Envelope e = fit_envelope(envelope_points(phi_of(tm), 0.0, kPressures));
    ASSERT_EQ(e.status, FitStatus::ok) << e.message;
    phis.push_back(e.phi_deg);
  }
  const FrictionLaw law = fit_friction_law(tans, phis);
  ASSERT_EQ(law.status, FitStatus::ok) << law.message;
  EXPECT_NEAR(law.K1_deg, kK1, 1e-12);
  EXPECT_NEAR(law.K2, kK2, 1e-12);
}

TEST(Calibration, FrictionLawWithNoiseAndItsCoverage) {
  const std::vector<double> tans = {0.0, 0.04, 0.08, 0.1, 0.15, 0.2, 0.25, 0.3};
  std::mt19937_64 rng(8);
  std::normal_distribution<double> noise(0.0, 0.6);  // deg, the scatter of fitted envelopes
  auto noisy = [&] {
    std::vector<double> phis;
    for (double tm : tans) phis.push_back(phi_of(tm) + noise(rng));
    return phis;
  };
  const FrictionLaw one = fit_friction_law(tans, noisy());
  ASSERT_EQ(one.status, FitStatus::ok) << one.message;
  EXPECT_TRUE(one.K1_ci_deg.contains(kK1)) << one.K1_ci_deg.lo << " .. " << one.K1_ci_deg.hi;
  EXPECT_TRUE(one.K2_ci.contains(kK2)) << one.K2_ci.lo << " .. " << one.K2_ci.hi;
  EXPECT_LT(std::abs(one.K1_deg - kK1), 4.0 * one.K1_se_deg);
  EXPECT_LT(std::abs(one.K2 - kK2), 4.0 * one.K2_se);

  const int reps = 4000;
  int cover1 = 0, cover2 = 0;
  for (int k = 0; k < reps; ++k) {
    const FrictionLaw law = fit_friction_law(tans, noisy());
    cover1 += law.K1_ci_deg.contains(kK1);
    cover2 += law.K2_ci.contains(kK2);
  }
  EXPECT_NEAR(cover1 / double(reps), 0.95, 0.015);
  EXPECT_NEAR(cover2 / double(reps), 0.95, 0.015);

  EXPECT_EQ(fit_friction_law({0.1}, {20.0}).status, FitStatus::too_few_points);
  EXPECT_EQ(fit_friction_law({0.1, -0.1}, {20.0, 10.0}).status, FitStatus::invalid_point);
  EXPECT_EQ(fit_friction_law({0.1, 0.1}, {20.0, 21.0}).status, FitStatus::degenerate);
}

// The fixed-network estimate (section 6 of calibration.hpp) against hand-computed values:
// three bonds, l = (6, 0), (0, 4), (3, 4) mm in 1 cm^2: F_xx = (6 + 5 0.36) mm / 1e-4 m^2 = 78,
// F_yy = (4 + 5 0.64) mm / 1e-4 = 72, F_xy = 5 0.48 mm / 1e-4 = 24 (1/m), mean |l| = 5 mm.
// t_unbonded = p = 100 kPa: sin(phi) = 1/2, Kp = 3, so t = 100 kPa + 10 N/m (78 3 - 72) / 2 m.
TEST(Calibration, FixedNetworkEstimateByHand) {
  const BondFabric f = bond_fabric({6e-3, 0.0, 3e-3, 0.0}, {0.0, 4e-3, 4e-3, 0.0}, 1e-4);
  EXPECT_EQ(f.bonds, 3u);  // the zero-length branch is skipped
  EXPECT_NEAR(f.xx_per_m, 78.0, 1e-9);
  EXPECT_NEAR(f.yy_per_m, 72.0, 1e-9);
  EXPECT_NEAR(f.xy_per_m, 24.0, 1e-9);
  EXPECT_NEAR(f.mean_branch_m, 5e-3, 1e-15);
  EXPECT_NEAR(fixed_network_peak_t_Pa(100e3, 100e3, 10.0, f), 100e3 + 810.0, 1e-6);
  EXPECT_TRUE(std::isnan(fixed_network_peak_t_Pa(100e3, 0.0, 10.0, f)));
  EXPECT_THROW(bond_fabric({1e-3}, {}, 1.0), std::invalid_argument);
  EXPECT_THROW(bond_fabric({1e-3}, {0.0}, 0.0), std::invalid_argument);
}

// For an isotropic fabric the estimate is the unbonded envelope t = s sin(phi) shifted by the
// isotropic tension q = t_mu (F_xx + F_yy) / 2: t = (s + q) sin(phi), a cohesion q tan(phi).
// So the peak at sigma_x = p is t_unbonded (1 + q / p), and fabric_needed_per_m of that
// cohesion gives the fabric's trace back.
TEST(Calibration, FixedNetworkEstimateIsTheShiftedEnvelope) {
  BondFabric iso;
  iso.xx_per_m = iso.yy_per_m = 180.0;
  const double t_mu = 500.0, p = 500e3, t_un = 430e3;
  const double q = t_mu * 180.0;
  EXPECT_NEAR(fixed_network_peak_t_Pa(t_un, p, t_mu, iso), t_un * (1.0 + q / p), 1e-6);
  // The peak lies on t = (s + q) sin(phi), s = p + t.
  const double phi = std::asin(t_un / (p + t_un));
  const double t = fixed_network_peak_t_Pa(t_un, p, t_mu, iso);
  EXPECT_NEAR(t, (p + t + q) * std::sin(phi), 1e-6);
  EXPECT_NEAR(fabric_needed_per_m(q * std::tan(phi), phi * 180.0 / std::numbers::pi, t_mu), 360.0, 1e-9);
}

// Cohesive sets: failure points from c = K3 c_mu / tan^K4, envelopes, then the law in logs.
TEST(Calibration, CohesionLawFromEnvelopesExact) {
  std::vector<CohesionPoint> pts;
  for (double tm : {0.04, 0.1, 0.2, 0.3})
    for (double c_mu : {5.0, 10.0, 25.0, 50.0}) {  // N/m
      const Envelope e = fit_envelope(envelope_points(phi_of(tm), c_of(tm, c_mu), kPressures));
      ASSERT_EQ(e.status, FitStatus::ok) << e.message;
      pts.push_back({tm, c_mu, e.cohesion_Pa});
    }
  const CohesionLaw law = fit_cohesion_law(pts);
  ASSERT_EQ(law.status, FitStatus::ok) << law.message;
  EXPECT_NEAR(law.K3_per_m / kK3, 1.0, 1e-12);
  EXPECT_NEAR(law.K4, kK4, 1e-12);
}

TEST(Calibration, CohesionLawWithNoiseAndItsCoverage) {
  const std::vector<double> tans = {0.04, 0.1, 0.2, 0.3};
  const std::vector<double> cmus = {5.0, 10.0, 25.0};
  std::mt19937_64 rng(8);
  std::normal_distribution<double> rel(0.0, 0.05);  // 5 % multiplicative scatter on c
  auto noisy = [&] {
    std::vector<CohesionPoint> pts;
    for (double tm : tans)
      for (double cm : cmus) pts.push_back({tm, cm, c_of(tm, cm) * std::exp(rel(rng))});
    return pts;
  };
  const CohesionLaw one = fit_cohesion_law(noisy());
  ASSERT_EQ(one.status, FitStatus::ok) << one.message;
  EXPECT_TRUE(one.K3_ci_per_m.contains(kK3)) << one.K3_ci_per_m.lo << " .. " << one.K3_ci_per_m.hi;
  EXPECT_TRUE(one.K4_ci.contains(kK4)) << one.K4_ci.lo << " .. " << one.K4_ci.hi;
  EXPECT_LT(std::abs(one.K3_per_m - kK3), 4.0 * one.K3_se_per_m);
  EXPECT_LT(std::abs(one.K4 - kK4), 4.0 * one.K4_se);
  // K3's interval is exp() of ln K3's: geometric mean of its ends = K3.
  EXPECT_REL_NEAR(std::sqrt(one.K3_ci_per_m.lo * one.K3_ci_per_m.hi), one.K3_per_m, 1e-12);
  EXPECT_LT(one.K4_ci.lo, one.K4);
  EXPECT_GT(one.K4_ci.hi, one.K4);

  const int reps = 4000;
  int cover3 = 0, cover4 = 0;
  for (int k = 0; k < reps; ++k) {
    const CohesionLaw law = fit_cohesion_law(noisy());
    cover3 += law.K3_ci_per_m.contains(kK3);
    cover4 += law.K4_ci.contains(kK4);
  }
  EXPECT_NEAR(cover3 / double(reps), 0.95, 0.015);
  EXPECT_NEAR(cover4 / double(reps), 0.95, 0.015);

  EXPECT_EQ(fit_cohesion_law({{0.1, 10.0, 1e4}}).status, FitStatus::too_few_points);
  EXPECT_EQ(fit_cohesion_law({{0.1, 10.0, 1e4}, {0.2, 0.0, 1e4}}).status, FitStatus::invalid_point);
  EXPECT_EQ(fit_cohesion_law({{0.1, 10.0, 1e4}, {0.0, 10.0, 1e4}}).status, FitStatus::invalid_point);
  EXPECT_EQ(fit_cohesion_law({{0.1, 10.0, 1e4}, {0.2, 10.0, -1.0}}).status, FitStatus::invalid_point);
  EXPECT_EQ(fit_cohesion_law({{0.1, 10.0, 1e4}, {0.1, 20.0, 2e4}}).status, FitStatus::degenerate);
}

// The laws' mean-response bands at one friction (friction_law_band, cohesion_law_band):
// against the centred textbook form sigma^2 (1/n + (x0 - xbar)^2 / Sxx) computed here from the
// points, and by coverage: over 4000 noisy sweeps, the 95 % band at tan_phi_mu = 0.302 (the
// cliff's, outside the middle of the data) holds the true phi and c / c_mu about 95 % of the time.
TEST(Calibration, LawBandsAgainstTheCentredFormAndTheirCoverage) {
  const std::vector<double> tans = {0.04, 0.1, 0.2, 0.3};
  const std::vector<double> cmus = {5.0, 10.0, 25.0};
  const double x0_tan = 0.302;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> rel(0.0, 0.05), deg(0.0, 0.6);
  auto noisy_c = [&] {
    std::vector<CohesionPoint> pts;
    for (double tm : tans)
      for (double cm : cmus) pts.push_back({tm, cm, c_of(tm, cm) * std::exp(rel(rng))});
    return pts;
  };
  auto noisy_phi = [&] {
    std::vector<double> phis;
    for (double tm : tans) phis.push_back(phi_of(tm) + deg(rng));
    return phis;
  };
  // The centred form from the points themselves.
  const std::vector<CohesionPoint> pts = noisy_c();
  const CohesionLaw law = fit_cohesion_law(pts);
  ASSERT_EQ(law.status, FitStatus::ok) << law.message;
  const double n = static_cast<double>(pts.size());
  double xbar = 0.0;
  for (const CohesionPoint& p : pts) xbar += std::log(p.tan_phi_mu) / n;
  double sxx = 0.0, ssr = 0.0;
  for (const CohesionPoint& p : pts) {
    const double x = std::log(p.tan_phi_mu);
    sxx += (x - xbar) * (x - xbar);
    const double r = std::log(p.cohesion_Pa / p.c_mu_N_per_m) - (law.ln_K3 - law.K4 * x);
    ssr += r * r;
  }
  const double x0 = std::log(x0_tan);
  const double se = std::sqrt(ssr / (n - 2.0) * (1.0 / n + (x0 - xbar) * (x0 - xbar) / sxx));
  const double t = student_t_quantile(0.95, static_cast<int>(n) - 2);
  const LawBand b = cohesion_law_band(law, x0_tan);
  EXPECT_REL_NEAR(b.value, law.K3_per_m / std::pow(x0_tan, law.K4), 1e-12);
  EXPECT_REL_NEAR(b.lo, b.value * std::exp(-t * se), 1e-10);
  EXPECT_REL_NEAR(b.hi, b.value * std::exp(t * se), 1e-10);

  const int reps = 4000;
  int cover_c = 0, cover_phi = 0;
  const double true_c = kK3 / std::pow(x0_tan, kK4), true_phi = phi_of(x0_tan);
  for (int k = 0; k < reps; ++k) {
    const LawBand bc = cohesion_law_band(fit_cohesion_law(noisy_c()), x0_tan);
    const LawBand bp = friction_law_band(fit_friction_law(tans, noisy_phi()), x0_tan);
    cover_c += bc.lo <= true_c && true_c <= bc.hi;
    cover_phi += bp.lo <= true_phi && true_phi <= bp.hi;
  }
  EXPECT_NEAR(cover_c / double(reps), 0.95, 0.015);
  EXPECT_NEAR(cover_phi / double(reps), 0.95, 0.015);

  // Refused laws and a friction <= 0 give NaN; two points (no degree of freedom) the whole line.
  EXPECT_TRUE(std::isnan(cohesion_law_band(CohesionLaw{}, x0_tan).value));
  EXPECT_TRUE(std::isnan(cohesion_law_band(law, 0.0).value));
  EXPECT_TRUE(std::isnan(friction_law_band(FrictionLaw{}, x0_tan).value));
  EXPECT_TRUE(std::isnan(friction_law_band(fit_friction_law(tans, noisy_phi()), -0.1).value));
  EXPECT_TRUE(std::isfinite(friction_law_band(fit_friction_law(tans, noisy_phi()), 0.0).value));  // phi_mu = 0: K1
  const LawBand two = friction_law_band(fit_friction_law({0.1, 0.2}, {20.0, 25.0}), 0.15);
  EXPECT_TRUE(std::isfinite(two.value));
  EXPECT_EQ(two.lo, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(two.hi, std::numeric_limits<double>::infinity());
}

// ---------------------------------------------------------------------------------------
// c_lim: envelopes at tan_phi_mu = 0.2 whose slope holds up to c_mu = 50 N/m and falls
// (phi - 3 deg) from 100 N/m on, with a fixed +-e residual pattern so every se is finite.
namespace {
Envelope wobbly_envelope(double phi_deg, double c_Pa) {
  std::vector<FailurePoint> pts = envelope_points(phi_deg, c_Pa, kPressures);
  for (std::size_t i = 0; i < pts.size(); ++i) pts[i].t_Pa += (i % 2 ? 1.0 : -1.0) * 2e3 * (i % 3 == 0 ? 1.5 : 1.0);
  return fit_envelope(pts);
}
}  // namespace

TEST(Calibration, CLimIsTheLastParallelEnvelope) {
  const double tm = 0.2, phi = phi_of(tm);
  std::vector<EnvelopeAtCohesion> sets;
  for (double c_mu : {100.0, 0.0, 10.0, 25.0, 50.0, 150.0}) {  // out of order on purpose
    const double phi_j = c_mu >= 100.0 ? phi - 3.0 : phi;
    sets.push_back({c_mu, wobbly_envelope(phi_j, c_of(tm, c_mu))});
  }
  const CLim r = find_c_lim(sets);
  ASSERT_EQ(r.status, CLimStatus::ok) << r.message;
  EXPECT_DOUBLE_EQ(r.c_mu_lim_N_per_m, 50.0);
  EXPECT_DOUBLE_EQ(r.c_mu_first_nonparallel_N_per_m, 100.0);
  // Same residual pattern on every set: the parallel ones have the reference's slope (z ~ 0).
  ASSERT_EQ(r.z.size(), 6u);
  EXPECT_EQ(r.z[0], 0.0);
  for (int j = 1; j <= 3; ++j) EXPECT_LT(r.z[j], 1e-6);
  EXPECT_GT(r.z[4], 2.0);
  // c_lim is the fitted cohesion of the c_mu = 50 set (Pa), near K3 * 50 / 0.2^0.6 (the
  // residual pattern moves the intercept a little).
  EXPECT_DOUBLE_EQ(r.c_lim_Pa, wobbly_envelope(phi, c_of(tm, 50.0)).cohesion_Pa);
  EXPECT_REL_NEAR(r.c_lim_Pa, c_of(tm, 50.0), 0.02);
  EXPECT_GT(r.c_first_nonparallel_Pa, r.c_lim_Pa);
  // The z of the first non-parallel set by hand from the two envelopes.
  const Envelope ref = wobbly_envelope(phi, 0.0), bad = wobbly_envelope(phi - 3.0, c_of(tm, 100.0));
  const double z = std::abs(bad.line.slope - ref.line.slope) /
                   std::hypot(bad.line.slope_se, ref.line.slope_se);
  EXPECT_REL_NEAR(r.z[4], z, 1e-12);

  // The smallest over friction sets.
  CLim other = r;
  other.c_lim_Pa = 0.5 * r.c_lim_Pa;
  CLim broken;
  broken.c_lim_Pa = 1.0;  // status bad_reference: skipped
  EXPECT_DOUBLE_EQ(conservative_c_lim({r, other, broken}), 0.5 * r.c_lim_Pa);
  EXPECT_DOUBLE_EQ(conservative_c_lim({broken}), 0.0);
}

TEST(Calibration, CLimStatuses) {
  const double tm = 0.2, phi = phi_of(tm);
  std::vector<EnvelopeAtCohesion> parallel = {{0.0, wobbly_envelope(phi, 0.0)},
                                              {20.0, wobbly_envelope(phi, c_of(tm, 20.0))},
                                              {40.0, wobbly_envelope(phi, c_of(tm, 40.0))}};
  const CLim all = find_c_lim(parallel);
  EXPECT_EQ(all.status, CLimStatus::all_parallel) << all.message;
  EXPECT_DOUBLE_EQ(all.c_mu_lim_N_per_m, 40.0);

  std::vector<EnvelopeAtCohesion> none = {{0.0, wobbly_envelope(phi, 0.0)},
                                          {20.0, wobbly_envelope(phi + 4.0, c_of(tm, 20.0))}};
  const CLim n = find_c_lim(none);
  EXPECT_EQ(n.status, CLimStatus::none_parallel) << n.message;
  EXPECT_DOUBLE_EQ(n.c_mu_lim_N_per_m, 0.0);

  // A refused envelope ends the parallel range.
  std::vector<EnvelopeAtCohesion> refused = parallel;
  refused.push_back({30.0, fit_envelope({{1e5, 1e4}})});
  const CLim rf = find_c_lim(refused);
  EXPECT_EQ(rf.status, CLimStatus::ok) << rf.message;
  EXPECT_DOUBLE_EQ(rf.c_mu_lim_N_per_m, 20.0);
  EXPECT_TRUE(std::isinf(rf.z[2]));

  EXPECT_EQ(find_c_lim({parallel[0]}).status, CLimStatus::bad_reference);
  std::vector<EnvelopeAtCohesion> bad_ref = {{0.0, fit_envelope({})}, parallel[1]};
  EXPECT_EQ(find_c_lim(bad_ref).status, CLimStatus::bad_reference);
}

// ---------------------------------------------------------------------------------------
TEST(Calibration, InverseMapInvertsTheForwardLaws) {
  const Calibration cal = paper_calibration();
  for (double lambda : {1.0, 66.7})
    for (double tm : {0.01, 0.04, 0.1, 0.2, 0.25, 0.3})
      for (double c_mu : {0.0, 1.0, 10.0, 40.0}) {
        const MacroParameters macro = macro_from_micro(cal, tm, lambda * c_mu, lambda);
        if (macro.status == MapStatus::cohesion_above_c_lim) continue;
        ASSERT_EQ(macro.status, MapStatus::ok) << macro.message;
        EXPECT_NEAR(macro.phi_deg, phi_of(tm), 1e-12);
        EXPECT_NEAR(macro.cohesion_Pa, c_of(tm, c_mu), 1e-9 * (1.0 + macro.cohesion_Pa));
        const MicroParameters micro = micro_from_macro(cal, macro.phi_deg, macro.cohesion_Pa, lambda);
        ASSERT_EQ(micro.status, MapStatus::ok) << micro.message;
        EXPECT_NEAR(micro.tan_phi_mu, tm, 1e-12);
        EXPECT_NEAR(micro.c_mu_N_per_m, lambda * c_mu, 1e-12 * (1.0 + lambda * c_mu));
      }
  // And the other way round.
  for (double phi : {11.2, 15.0, 22.0, 33.0, 42.0})
    for (double c : {0.0, 20e3, 100e3, 220e3}) {
      if (phi == 11.2 && c > 0.0) continue;
      const MicroParameters micro = micro_from_macro(cal, phi, c);
      ASSERT_EQ(micro.status, MapStatus::ok) << micro.message;
      const MacroParameters back = macro_from_micro(cal, micro.tan_phi_mu, micro.c_mu_N_per_m);
      ASSERT_EQ(back.status, MapStatus::ok) << back.message;
      EXPECT_NEAR(back.phi_deg, phi, 1e-12);
      EXPECT_NEAR(back.cohesion_Pa, c, 1e-12 * (1.0 + c));
    }
}

// Table III of the paper (c_mu in kN for a 1 m thick disc = 1e3 N/m) from the paper's
// constants. The table prints 2 significant figures, phi_mu rounded differently (2.3 deg for
// phi = 15 where the law gives 2.0) and one cell off by one unit (17e-3 for 16.2e-3): the
// largest deviation of the law from the table is 4.9 % (c = 50 kPa, phi = 22 deg).
TEST(Calibration, PaperCalibrationReproducesTableThree) {
  const Calibration cal = paper_calibration();
  const double phis[4] = {15.0, 22.0, 33.0, 42.0};
  const double cs_kPa[4] = {20.0, 50.0, 100.0, 200.0};
  const double table_kN[4][4] = {{3.5e-3, 6.6e-3, 9.7e-3, 12e-3},
                                 {8.7e-3, 17e-3, 24e-3, 30e-3},
                                 {17e-3, 33e-3, 49e-3, 60e-3},
                                 {35e-3, 66e-3, 97e-3, 0.12}};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const MicroParameters m = micro_from_macro(cal, phis[j], cs_kPa[i] * 1e3);
      ASSERT_EQ(m.status, MapStatus::ok) << m.message;
      EXPECT_REL_NEAR(m.c_mu_N_per_m, table_kN[i][j] * 1e3, 0.05) << "c = " << cs_kPa[i] << " kPa, phi = " << phis[j];
    }
  // phi = 33 deg -> phi_mu = (33 - 11.2) / 1.9 = 11.47 deg.
  EXPECT_NEAR(micro_from_macro(cal, 33.0, 0.0).phi_mu_deg, 21.8 / 1.9, 1e-12);
}

TEST(Calibration, MapRefusals) {
  const Calibration cal = paper_calibration();
  EXPECT_EQ(micro_from_macro(cal, 10.0, 1e4).status, MapStatus::friction_below_K1);
  EXPECT_EQ(micro_from_macro(cal, 45.0, 1e4).status, MapStatus::friction_above_range);  // tan 0.321 > 0.3
  EXPECT_EQ(micro_from_macro(cal, 33.0, 230e3).status, MapStatus::cohesion_above_c_lim);
  EXPECT_EQ(micro_from_macro(cal, 33.0, -1.0).status, MapStatus::invalid_input);
  EXPECT_EQ(micro_from_macro(cal, NAN, 1e4).status, MapStatus::invalid_input);
  EXPECT_EQ(micro_from_macro(cal, 33.0, 1e4, 0.0).status, MapStatus::invalid_input);
  EXPECT_EQ(micro_from_macro(cal, 11.2, 1e4).status, MapStatus::cohesion_at_zero_friction);
  const MicroParameters frictionless = micro_from_macro(cal, 11.2, 0.0);
  EXPECT_EQ(frictionless.status, MapStatus::ok);
  EXPECT_EQ(frictionless.tan_phi_mu, 0.0);
  EXPECT_FALSE(micro_from_macro(cal, 10.0, 1e4).message.empty());

  EXPECT_EQ(macro_from_micro(cal, -0.1, 10.0).status, MapStatus::invalid_input);
  EXPECT_EQ(macro_from_micro(cal, 0.35, 10.0).status, MapStatus::friction_above_range);
  EXPECT_EQ(macro_from_micro(cal, 0.0, 10.0).status, MapStatus::cohesion_at_zero_friction);
  EXPECT_EQ(macro_from_micro(cal, 0.2, 1000.0).status, MapStatus::cohesion_above_c_lim);
  EXPECT_EQ(macro_from_micro(cal, 0.0, 0.0).status, MapStatus::ok);
}

// A calibration built from fitted laws maps back to the synthetic truth.
TEST(Calibration, MakeCalibrationFromFits) {
  std::vector<double> tans = {0.04, 0.1, 0.2, 0.3}, phis;
  std::vector<CohesionPoint> pts;
  for (double tm : tans) {
    phis.push_back(phi_of(tm));
    for (double cm : {5.0, 20.0}) pts.push_back({tm, cm, c_of(tm, cm)});
  }
  const Calibration cal = make_calibration(fit_friction_law(tans, phis), fit_cohesion_law(pts), 200e3,
                                           {200e3, 260e3}, 0.3, "abc123", "quick sweep");
  EXPECT_NEAR(cal.K1_deg, kK1, 1e-12);
  EXPECT_NEAR(cal.K4, kK4, 1e-12);
  EXPECT_EQ(cal.commit, "abc123");
  const MicroParameters m = micro_from_macro(cal, phi_of(0.2), c_of(0.2, 12.0));
  ASSERT_EQ(m.status, MapStatus::ok) << m.message;
  EXPECT_NEAR(m.tan_phi_mu, 0.2, 1e-12);
  EXPECT_NEAR(m.c_mu_N_per_m, 12.0, 1e-10);
}

// ---------------------------------------------------------------------------------------
TEST(Calibration, TextRoundTripIsExact) {
  Calibration cal = paper_calibration();
  cal.K1_deg = 10.123456789012345;
  cal.K3_ci_per_m = {701.25, 1.0 / 3.0 * 2500.0};
  cal.K4_ci = {0.1 + 0.2, 0.7};
  cal.K2_ci = {-INFINITY, INFINITY};  // a law fitted through 2 points
  cal.commit = "f835790";
  cal.settings = "quick: tan 0.04,0.1,0.2,0.3; p 0-500 kPa; seed 8";
  const std::string text = to_text(cal);
  const Calibration back = from_text(text);
  EXPECT_EQ(back.K1_deg, cal.K1_deg);
  EXPECT_EQ(back.K2, cal.K2);
  EXPECT_EQ(back.K3_per_m, cal.K3_per_m);
  EXPECT_EQ(back.K4, cal.K4);
  EXPECT_EQ(back.c_lim_Pa, cal.c_lim_Pa);
  EXPECT_EQ(back.tan_phi_mu_max, cal.tan_phi_mu_max);
  EXPECT_EQ(back.level, cal.level);
  EXPECT_EQ(back.K3_ci_per_m.hi, cal.K3_ci_per_m.hi);
  EXPECT_EQ(back.K4_ci.lo, cal.K4_ci.lo);
  EXPECT_EQ(back.K2_ci.lo, -INFINITY);
  EXPECT_EQ(back.K2_ci.hi, INFINITY);
  EXPECT_EQ(back.c_lim_bracket_Pa.hi, cal.c_lim_bracket_Pa.hi);
  EXPECT_EQ(back.commit, cal.commit);
  EXPECT_EQ(back.settings, cal.settings);
  EXPECT_EQ(to_text(back), text);
  // key_values names every key once, first the format.
  const auto kv = key_values(cal);
  ASSERT_FALSE(kv.empty());
  EXPECT_EQ(kv.front().first, "format");
  EXPECT_NE(text.find("K3_per_m = 775\n"), std::string::npos) << text;
}

TEST(Calibration, TextRefusesBadInputNamingTheKey) {
  const std::string good = to_text(paper_calibration());
  auto expect_error = [](const std::string& text, const std::string& needle) {
    try {
      (void)from_text(text);
      ADD_FAILURE() << "no error for text containing " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  auto replace = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    t.replace(at, from.size(), to);
    return t;
  };
  expect_error(replace("K4 = 0.6", "K4 = zero.six"), "'K4'");
  expect_error(replace("K4 = 0.6", "K4 = 0.6x"), "'K4'");
  expect_error(replace("K4 = 0.6\n", ""), "missing key 'K4'");
  expect_error(good + "K4 = 0.6\n", "'K4' given twice");
  expect_error(good + "K5 = 1\n", "unknown key 'K5'");
  expect_error(good + "just words\n", "expected key = value");
  expect_error(replace("demla-calibration-1", "demla-calibration-0"), "'format'");
  // Comments and blank lines are ignored.
  EXPECT_NO_THROW((void)from_text("\n# note\n" + good + "\n   \n# end\n"));

  Calibration cal = paper_calibration();
  cal.settings = "two\nlines";
  EXPECT_THROW((void)to_text(cal), std::invalid_argument);
}

// load_calibration_file: a file in to_text form reads back; bad input names the file, and for
// a bad value its line and key; a missing file names the file.
TEST(Calibration, LoadCalibrationFileNamesTheFileAndTheLine) {
  const std::filesystem::path dir = demla::test::scratch_dir("calibration", "load");
  const std::string good = to_text(paper_calibration());
  auto write = [&](const std::string& name, const std::string& text) {
    const std::filesystem::path p = dir / name;
    std::ofstream(p) << text;
    return p.string();
  };
  auto line_of = [&](const std::string& text, const std::string& key) {
    int n = 1;
    for (std::size_t i = 0; i < text.find(key + " = "); ++i) n += text[i] == '\n';
    return n;
  };
  const Calibration back = load_calibration_file(write("good.txt", good));
  EXPECT_EQ(back.K3_per_m, 775.0);
  EXPECT_EQ(back.K4, 0.6);
  EXPECT_EQ(to_text(back), good);
  auto expect_error = [](const std::string& path, const std::vector<std::string>& needles) {
    try {
      (void)load_calibration_file(path);
      ADD_FAILURE() << "no error for " << path;
    } catch (const std::invalid_argument& e) {
      for (const std::string& n : needles) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what();
    }
  };
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  // A bad number (from_text's refusal, with the file's name in place of "calibration text").
  const std::string bad_number = replaced("K4 = 0.6", "K4 = zero.six");
  const std::string p1 = write("bad_number.txt", bad_number);
  expect_error(p1, {p1 + ", line " + std::to_string(line_of(bad_number, "K4")), "'K4'"});
  // A value the maps cannot use: K2 = 0 (phi_mu = (phi - K1) / K2) and K3 < 0.
  const std::string zero_k2 = replaced("K2 = 1.9\n", "K2 = 0\n");
  const std::string p2 = write("zero_k2.txt", zero_k2);
  expect_error(p2, {p2 + ", line " + std::to_string(line_of(zero_k2, "K2")), "'K2'", "> 0"});
  const std::string p3 = write("neg_k3.txt", replaced("K3_per_m = 775\n", "K3_per_m = -775\n"));
  expect_error(p3, {p3, "'K3_per_m'"});
  // A missing key, and a missing file.
  const std::string p4 = write("missing.txt", replaced("K4 = 0.6\n", ""));
  expect_error(p4, {p4, "missing key 'K4'"});
  const std::string p5 = (dir / "nothing_here.txt").string();
  expect_error(p5, {p5, "cannot open"});
}

// The committed calibration file (data/calibration/demla.txt, `demla calibrate --write-data`)
// parses, says where it came from (the full sweep, a commit), and maps the paper's cliff
// (phi = 34 deg, section 5) inside its range: tan(phi_mu) = tan((34 - K1) / K2) evaluated
// here independently, and the micro set maps back to phi = 34 deg. The paper's laws give
// tan(phi_mu) = 0.214 (section 5) for the same phi; ours is larger (our phi(phi_mu) is lower).
TEST(Calibration, CommittedCalibrationFileMapsThePapersCliff) {
  const std::string path = std::string(DEMLA_SOURCE_DIR) + "/data/calibration/demla.txt";
  const Calibration cal = load_calibration_file(path);
  EXPECT_NE(cal.settings.find("sweep full"), std::string::npos) << cal.settings;
  EXPECT_NE(cal.settings.find("130 tests"), std::string::npos) << cal.settings;
  EXPECT_FALSE(cal.commit.empty());
  EXPECT_NE(cal.commit, "unknown");
  EXPECT_LE(cal.K1_ci_deg.lo, cal.K1_deg);
  EXPECT_GE(cal.K1_ci_deg.hi, cal.K1_deg);
  EXPECT_LE(cal.c_lim_bracket_Pa.lo, cal.c_lim_bracket_Pa.hi);

  const MicroParameters cliff = micro_from_macro(cal, 34.0, 0.0);
  ASSERT_EQ(cliff.status, MapStatus::ok) << cliff.message;
  const double tan_expected = std::tan((34.0 - cal.K1_deg) / cal.K2 * kDeg);
  EXPECT_NEAR(cliff.tan_phi_mu, tan_expected, 1e-12);
  EXPECT_GT(cliff.tan_phi_mu, 0.214);  // the paper's, from its steeper law
  EXPECT_LE(cliff.tan_phi_mu, cal.tan_phi_mu_max);
  const MacroParameters back = macro_from_micro(cal, cliff.tan_phi_mu, 0.0);
  EXPECT_NEAR(back.phi_deg, 34.0, 1e-9);
  // With cohesion (Table III-style): c = 50 kPa at phi = 34 deg -> c_mu = c tan^K4 / K3.
  const MicroParameters bonded = micro_from_macro(cal, 34.0, 50e3);
  ASSERT_EQ(bonded.status, MapStatus::ok) << bonded.message;
  EXPECT_NEAR(bonded.c_mu_N_per_m, 50e3 * std::pow(tan_expected, cal.K4) / cal.K3_per_m, 1e-9 * bonded.c_mu_N_per_m);
  EXPECT_NEAR(macro_from_micro(cal, bonded.tan_phi_mu, bonded.c_mu_N_per_m).cohesion_Pa, 50e3, 1e-6);
}

// c_lim per friction set. The sweep's friction sets do not share one c_lim: the envelopes of a
// low friction stop being parallel at a small cohesion, those of a higher friction stay parallel
// much further. The map uses the c_lim at the asked friction: the smaller c_lim of the two tested
// friction sets around it (the nearest one outside their range); without per-set values, the
// single conservative c_lim_Pa.
TEST(Calibration, CLimAtFrictionIsTheSmallerOfTheTwoSetsAroundIt) {
  Calibration cal = paper_calibration();
  cal.c_lim_Pa = 80e3;  // the conservative minimum over the sets below
  EXPECT_EQ(c_lim_at(cal, 0.3), 80e3);  // no per-set values: the single c_lim
  cal.c_lim_by_friction = {{0.04, 80e3, false}, {0.1, 350e3, true}, {0.3, 250e3, true}};
  EXPECT_EQ(c_lim_at(cal, 0.02), 80e3);   // below the range: the nearest set
  EXPECT_EQ(c_lim_at(cal, 0.04), 80e3);   // a tested set: its own (both neighbours are it)
  EXPECT_EQ(c_lim_at(cal, 0.07), 80e3);   // between 0.04 and 0.1: the smaller
  EXPECT_EQ(c_lim_at(cal, 0.1), 350e3);
  EXPECT_EQ(c_lim_at(cal, 0.2), 250e3);   // between 0.1 and 0.3
  EXPECT_EQ(c_lim_at(cal, 0.35), 250e3);  // above the range: the nearest set
  // The maps use it: 110 kPa at the friction of the 0.3 set maps, at that of the 0.04 set not.
  const double phi_03 = cal.K1_deg + cal.K2 * std::atan(0.3) / kDeg;
  const MicroParameters hi = micro_from_macro(cal, phi_03, 110e3);
  EXPECT_EQ(hi.status, MapStatus::ok) << hi.message;
  const double phi_004 = cal.K1_deg + cal.K2 * std::atan(0.04) / kDeg;
  const MicroParameters lo = micro_from_macro(cal, phi_004, 110e3);
  EXPECT_EQ(lo.status, MapStatus::cohesion_above_c_lim);
  EXPECT_NE(lo.message.find("80000"), std::string::npos) << lo.message;
  const MacroParameters back = macro_from_micro(cal, hi.tan_phi_mu, hi.c_mu_N_per_m);
  EXPECT_EQ(back.status, MapStatus::ok) << back.message;
  EXPECT_NEAR(back.cohesion_Pa, 110e3, 1e-6);
}

// The per-set values are optional, repeated `c_lim_at_tan_phi_mu = <tan> <c_lim_Pa>
// <bracketed|lower_bound>` lines: they round-trip exactly, an old file without them still reads,
// and a malformed one is refused naming the line.
TEST(Calibration, CLimPerFrictionSetRoundTripsAndIsOptional) {
  Calibration cal = paper_calibration();
  cal.c_lim_by_friction = {{0.04, 80775.06563127533, false}, {0.3, 247853.04760079802, true}};
  const Calibration back = from_text(to_text(cal));
  ASSERT_EQ(back.c_lim_by_friction.size(), 2u);
  EXPECT_EQ(back.c_lim_by_friction[0].tan_phi_mu, 0.04);
  EXPECT_EQ(back.c_lim_by_friction[0].c_lim_Pa, 80775.06563127533);
  EXPECT_FALSE(back.c_lim_by_friction[0].lower_bound);
  EXPECT_EQ(back.c_lim_by_friction[1].c_lim_Pa, 247853.04760079802);
  EXPECT_TRUE(back.c_lim_by_friction[1].lower_bound);
  EXPECT_TRUE(from_text(to_text(paper_calibration())).c_lim_by_friction.empty());
  std::string bad = to_text(cal);
  bad += "c_lim_at_tan_phi_mu = 0.5 nonsense bracketed\n";
  try {
    (void)from_text(bad);
    FAIL() << "accepted a malformed c_lim_at_tan_phi_mu line";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("c_lim_at_tan_phi_mu"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("line"), std::string::npos) << e.what();
  }
}

// T / c = A tan^B: exact points give A and B back and a band of zero width; with scatter
// the band holds the truth and the law's value at a friction between the points.
TEST(Calibration, TensionLawRecoversAPowerLawAndItsBand) {
  std::vector<TensionPoint> pts;
  for (double tan : {0.25, 0.3, 0.35}) pts.push_back({tan, 400.0, 0.45 * std::pow(tan, -0.5)});
  const TensionLaw exact = fit_tension_law(pts);
  ASSERT_EQ(exact.status, FitStatus::ok) << exact.message;
  EXPECT_NEAR(exact.A, 0.45, 1e-12);
  EXPECT_NEAR(exact.B, -0.5, 1e-12);
  const LawBand b = tension_law_band(exact, 0.3021);
  EXPECT_NEAR(b.value, 0.45 / std::sqrt(0.3021), 1e-12);
  EXPECT_NEAR(b.hi - b.lo, 0.0, 1e-9);
  std::vector<TensionPoint> noisy;
  const double wobble[] = {1.04, 0.97, 1.01, 0.95, 1.03, 0.99};
  for (int k = 0; k < 6; ++k) {
    const double tan = 0.25 + 0.02 * k;
    noisy.push_back({tan, 400.0, 0.45 * std::pow(tan, -0.5) * wobble[k]});
  }
  const TensionLaw n = fit_tension_law(noisy);
  ASSERT_EQ(n.status, FitStatus::ok);
  const LawBand nb = tension_law_band(n, 0.3);
  EXPECT_LT(nb.lo, 0.45 / std::sqrt(0.3));
  EXPECT_GT(nb.hi, 0.45 / std::sqrt(0.3));
  EXPECT_LT(nb.hi - nb.lo, 0.15 * nb.value);
  EXPECT_EQ(fit_tension_law({{0.3, 400.0, 0.8}}).status, FitStatus::too_few_points);
  EXPECT_EQ(fit_tension_law({{0.3, 400.0, 0.8}, {0.35, 400.0, -0.1}}).status, FitStatus::invalid_point);
  EXPECT_TRUE(std::isnan(tension_law_band(TensionLaw{}, 0.3).value));
}

// The calibration file's T / c line: written when the law is there, read back exactly,
// absent from a calibration without tension tests (NaN: tension_over_cohesion_at says none);
// a malformed one is refused naming the key and the line.
TEST(Calibration, TensionLawRoundTripsInTheTextAndIsOptional) {
  Calibration cal = paper_calibration();
  EXPECT_TRUE(std::isnan(tension_over_cohesion_at(cal, 0.3)));
  EXPECT_EQ(to_text(cal).find("tension_over_cohesion"), std::string::npos);
  cal.tension_A = 0.4529;
  cal.tension_B = -0.5125;
  const Calibration back = from_text(to_text(cal));
  EXPECT_EQ(back.tension_A, 0.4529);
  EXPECT_EQ(back.tension_B, -0.5125);
  EXPECT_DOUBLE_EQ(tension_over_cohesion_at(back, 0.3), 0.4529 * std::pow(0.3, -0.5125));
  EXPECT_TRUE(std::isnan(from_text(to_text(paper_calibration())).tension_A));
  for (const char* line : {"tension_over_cohesion = 0.5\n", "tension_over_cohesion = -1 0.5\n"}) {
    try {
      (void)from_text(to_text(paper_calibration()) + line);
      FAIL() << "accepted " << line;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("tension_over_cohesion"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("line"), std::string::npos) << e.what();
    }
  }
}

// The committed calibration maps the cliff's first failure (c / (gamma H) = 0.1377 with
// H = 40 m, gamma = 20 kN/m^3: 110 kPa) at the cliff's friction: the sweep's friction sets
// around tan(phi_mu) = 0.30 stay parallel beyond it.
TEST(Calibration, CommittedCalibrationMapsTheCliffsFirstFailure) {
  const Calibration cal = load_calibration_file(std::string(DEMLA_SOURCE_DIR) + "/data/calibration/demla.txt");
  ASSERT_FALSE(cal.c_lim_by_friction.empty());
  const MicroParameters m = micro_from_macro(cal, 34.0, 0.137659 * 20e3 * 40.0);
  EXPECT_EQ(m.status, MapStatus::ok) << m.message;
  EXPECT_GE(c_lim_at(cal, m.tan_phi_mu), cal.c_lim_Pa);
}
