#pragma once
// Micro-macro calibration mathematics of the bonded DEM (Utili & Nova 2008, sections 3-4):
// no DEM runs here, only the statistics over the biaxial tests' failure points. 1. the
// envelope t = s sin(phi) + c cos(phi) of one micro set; 2. the laws phi = K1 + K2 phi_mu
// (degrees) and c = K3 c_mu / tan(phi_mu)^K4; 3. c_lim; 4. the map between micro and macro
// parameters the cliff uses; 5. the calibration file's text form; 6. the fixed-network
// estimate. Fits and maps return a result struct with a status and a message; only from_text
// throws (bad input at load, naming the line and the key).
// UNITS: SI; s, t, c in Pa; c_mu in N per metre of thickness; K3 in 1/m (K3_per_m, the same
// number as the paper's K3 in m^-2 and as the record's key K3_per_m2). Why, and the fixed-
// network derivation: docs/design.md, "The calibration's mathematics".
#include <cstddef>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace demla::dem::calibration {

// ---------------------------------------------------------------------------------------
// Status of a fit.
enum class FitStatus {
  ok = 0,
  too_few_points,      // fewer than 2 points (a line needs 2)
  invalid_point,       // a non-finite value (or, for the cohesion law, c, c_mu, tan <= 0)
  degenerate,          // all abscissae equal: the slope is not determined
  slope_out_of_range,  // envelope only: sin(phi) = slope outside (0, 1)
};
const char* to_string(FitStatus status);

// A closed interval [lo, hi].
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
  bool contains(double v) const { return lo <= v && v <= hi; }
  bool operator==(const Interval&) const = default;
};

// Two-sided Student-t quantile: the q with P(|T_dof| <= q) = level (Boost.Math).
// dof >= 1, level in (0, 1); dof <= 0 gives +infinity (nothing is known of the spread).
double student_t_quantile(double level, int dof);

// Ordinary least squares y = intercept + slope x, with the classical (homoscedastic, normal
// errors) standard errors: sigma^2 = SSR / (n - 2), var(slope) = sigma^2 / Sxx,
// var(intercept) = sigma^2 (1/n + xbar^2 / Sxx), cov = -xbar sigma^2 / Sxx, with centred sums
// (two passes, so large offsets in x do not cancel). With n = 2 (dof = 0) the line is exact and
// the standard errors are +infinity (the intervals are the whole line).
// Intervals: estimate +- student_t_quantile(level, n - 2) * se.
struct LineFit {
  FitStatus status = FitStatus::too_few_points;
  std::string message;
  std::size_t n = 0;
  int dof = 0;                  // n - 2
  double level = 0.95;          // confidence level of the intervals
  double slope = 0.0, slope_se = 0.0;
  double intercept = 0.0, intercept_se = 0.0;
  double cov_slope_intercept = 0.0;
  double residual_sd = 0.0;     // sqrt(SSR / dof) (0 for dof = 0)
  double r2 = 0.0;              // 1 - SSR / Syy (1 if Syy = 0 and the fit is exact)
  Interval slope_ci, intercept_ci;
  std::vector<double> residuals;  // y_i - (intercept + slope x_i), in the input order
};
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y, double level = 0.95);

// ---------------------------------------------------------------------------------------
// 1. Failure envelope of one micro set (one tan_phi_mu, one c_mu, several confining p).
// s = (sy + sx)/2, t = (sy - sx)/2 at the peak of t, both in Pa (compression positive).
struct FailurePoint {
  double s_Pa = 0.0;
  double t_Pa = 0.0;
};

// t = s sin(phi) + c cos(phi) by least squares in t: slope a = sin(phi), intercept
// b = c cos(phi). phi = asin(a), c = b / sqrt(1 - a^2). Standard errors of phi and c by the
// delta method from the covariance of (a, b):
//   dphi/da = 1/sqrt(1 - a^2);  dc/db = 1/sqrt(1 - a^2);  dc/da = a b / (1 - a^2)^(3/2),
// and their intervals are estimate +- t_q se (t_q = student_t_quantile(level, n - 2)).
// Refusals (status): fewer than 2 points, a non-finite value, all s equal, a slope outside
// (0, 1) (no friction angle; `line` is still filled for diagnosis). c may come out negative
// (a cohesionless set with scatter): it is reported as fitted, not clipped.
struct Envelope {
  FitStatus status = FitStatus::too_few_points;
  std::string message;
  LineFit line;                  // t = line.intercept + line.slope * s
  double phi_deg = 0.0, phi_se_deg = 0.0;
  double cohesion_Pa = 0.0, cohesion_se_Pa = 0.0;
  Interval phi_ci_deg, cohesion_ci_Pa;
};
Envelope fit_envelope(const std::vector<FailurePoint>& points, double level = 0.95);

// ---------------------------------------------------------------------------------------
// 2. The laws across micro sets.

// phi = K1 + K2 phi_mu, phi_mu = atan(tan_phi_mu) in degrees, by OLS of phi_deg on phi_mu.
// The caller passes one (tan_phi_mu, phi_deg) per micro set (the paper: the cohesionless
// envelopes, figure 8b). Refusals: fewer than 2 points, non-finite or negative tan_phi_mu,
// all tan_phi_mu equal.
struct FrictionLaw {
  FitStatus status = FitStatus::too_few_points;
  std::string message;
  LineFit line;                  // x = phi_mu_deg, y = phi_deg
  double K1_deg = 0.0, K1_se_deg = 0.0;
  double K2 = 0.0, K2_se = 0.0;
  Interval K1_ci_deg, K2_ci;
};
FrictionLaw fit_friction_law(const std::vector<double>& tan_phi_mu, const std::vector<double>& phi_deg,
                             double level = 0.95);

// c = K3 c_mu / tan(phi_mu)^K4, fitted in logs: ln(c / c_mu) = ln K3 - K4 ln tan(phi_mu)
// (OLS of y = ln(c/c_mu) on x = ln tan(phi_mu): K4 = -slope, ln K3 = intercept).
// K4's interval is minus the slope's; K3 = exp(ln K3), its interval exp() of ln K3's interval
// (not symmetric), its standard error by the delta method K3 * se(ln K3). The multiplicative
// noise model (constant relative scatter) is the one the log fit assumes.
// One point per cohesive micro set below c_lim (the caller drops sets above c_lim and
// unbonded ones). Refusals: fewer than 2 points, c, c_mu or tan_phi_mu <= 0 or non-finite,
// all tan_phi_mu equal (K4 not determined).
struct CohesionPoint {
  double tan_phi_mu = 0.0;
  double c_mu_N_per_m = 0.0;
  double cohesion_Pa = 0.0;      // the macro c of that set's envelope
};
struct CohesionLaw {
  FitStatus status = FitStatus::too_few_points;
  std::string message;
  LineFit line;                  // x = ln tan(phi_mu), y = ln(c / c_mu) with c_mu in N/m
  double K3_per_m = 0.0, K3_se_per_m = 0.0;
  double ln_K3 = 0.0, ln_K3_se = 0.0;
  double K4 = 0.0, K4_se = 0.0;
  Interval K3_ci_per_m, ln_K3_ci, K4_ci;
};
CohesionLaw fit_cohesion_law(const std::vector<CohesionPoint>& points, double level = 0.95);

// A law's mean response at one friction, with its interval at the fit's level: the fitted
// line's value at x0 and value +- t se, se^2 = var(intercept) + x0^2 var(slope)
// + 2 x0 cov(intercept, slope), t = student_t_quantile(level, dof): what the calibration alone
// leaves uncertain in a macro phi or c set through it. friction_law_band: phi (deg) at
// tan_phi_mu; cohesion_law_band: c / c_mu (Pa per N/m) = K3 / tan^K4 at tan_phi_mu, the
// interval exp() of ln's (not symmetric). Both NaN when the law was not fitted, or tan_phi_mu
// < 0 (friction) or <= 0 (cohesion); the whole line (+-infinity) with no degree of freedom.
struct LawBand {
  double value = 0.0, lo = 0.0, hi = 0.0;
};
LawBand friction_law_band(const FrictionLaw& law, double tan_phi_mu);
LawBand cohesion_law_band(const CohesionLaw& law, double tan_phi_mu);

// T / c = A tan(phi_mu)^B: the macro tensile strength over the macro cohesion of the same
// micro set (a direct tension test's sigma_t over the cohesion law's c of its c_mu), fitted in
// logs as the cohesion law is: ln(T/c) = ln A + B ln tan(phi_mu). With bonds of tensile
// strength c_mu / tan(phi_mu) and c proportional to c_mu / tan^K4, T / c goes as tan^(K4 - 1)
// when the tension test breaks bonds in tension: B near K4 - 1. One point per test (seeds and
// cohesions together: T / c does not depend on c_mu below c_lim). Refusals as the cohesion
// law's (ratio or tan_phi_mu <= 0 or non-finite; fewer than 2 points; one tan_phi_mu only).
struct TensionPoint {
  double tan_phi_mu = 0.0;
  double c_mu_N_per_m = 0.0;
  double tension_over_cohesion = 0.0;
};
struct TensionLaw {
  FitStatus status = FitStatus::too_few_points;
  std::string message;
  LineFit line;                  // x = ln tan(phi_mu), y = ln(T / c)
  double A = 0.0, B = 0.0;
};
TensionLaw fit_tension_law(const std::vector<TensionPoint>& points, double level = 0.95);
// T / c at tan_phi_mu with its interval (exp() of the log line's, as cohesion_law_band).
LawBand tension_law_band(const TensionLaw& law, double tan_phi_mu);

// ---------------------------------------------------------------------------------------
// 3. c_lim at one tan_phi_mu, from the envelopes of several c_mu at it; the reference is the
// smallest c_mu's (the paper: unbonded). CRITERION: c_mu_j's envelope is parallel when
//     z_j = |a_j - a_ref| / sqrt(se(a_j)^2 + se(a_ref)^2) <= z_max        (default z_max = 2),
// a the envelope slope sin(phi), se its standard error (independent sets: variances add).
// Scanned in increasing c_mu, the first set not parallel (or whose fit was refused) ends the
// range: c_lim is the fitted cohesion of the last parallel set (Pa), the first non-parallel
// one's an upper bracket. An envelope of 2 points (infinite se) is never significantly
// different: give each set 3 or more pressures. The paper's smallest c_lim over the
// frictions: conservative_c_lim.
struct EnvelopeAtCohesion {
  double c_mu_N_per_m = 0.0;
  Envelope envelope;
};
enum class CLimStatus {
  ok = 0,                // bracketed: a parallel set followed by a non-parallel one
  all_parallel,          // every set parallel: c_lim is a lower bound (the largest tested)
  none_parallel,         // the first cohesive set already differs: c_lim = the reference's c
  bad_reference,         // fewer than 2 envelopes or the reference envelope was refused
};
const char* to_string(CLimStatus status);
struct CLim {
  CLimStatus status = CLimStatus::bad_reference;
  std::string message;
  double z_max = 2.0;
  double c_lim_Pa = 0.0;              // cohesion of the last parallel set
  double c_mu_lim_N_per_m = 0.0;      // its c_mu
  double c_first_nonparallel_Pa = 0.0;     // upper bracket (0 when all_parallel, +inf when
                                           // the first non-parallel set was refused)
  double c_mu_first_nonparallel_N_per_m = 0.0;
  std::vector<double> z;              // z_j per input set in increasing c_mu (reference: 0,
                                      // a refused envelope: +infinity)
};
CLim find_c_lim(std::vector<EnvelopeAtCohesion> sets, double z_max = 2.0);

// The smallest c_lim over several friction sets (the paper's "conservatively taken").
// Sets with status bad_reference are skipped; returns 0 when none is left.
double conservative_c_lim(const std::vector<CLim>& per_friction_set);

// ---------------------------------------------------------------------------------------
// 4. The calibration the cliff uses, and the map between micro and macro parameters.

// c_lim of one friction set of the sweep (find_c_lim): bracketed (a parallel set followed by a
// non-parallel one, or none parallel) or a lower bound (every set parallel: the largest c tested).
struct FrictionSetCLim {
  double tan_phi_mu = 0.0;
  double c_lim_Pa = 0.0;
  bool lower_bound = false;
};

struct Calibration {
  double K1_deg = 0.0;
  double K2 = 0.0;
  double K3_per_m = 0.0;         // 1/m, see UNITS above (== the paper's K3 in m^-2)
  double K4 = 0.0;
  double c_lim_Pa = 0.0;         // largest macro cohesion the laws are valid for
  double tan_phi_mu_max = 0.0;   // largest tan_phi_mu the laws were fitted over
  double level = 0.95;           // confidence level of the intervals
  Interval K1_ci_deg, K2_ci, K3_ci_per_m, K4_ci;
  Interval c_lim_bracket_Pa;     // [last parallel, first non-parallel] (hi = lo if unbracketed)
  // c_lim per friction set, in increasing tan_phi_mu (optional; empty = c_lim_Pa everywhere).
  // c_lim_Pa is then their minimum (the paper's conservative value) and c_lim_at() the one the
  // maps use at a given friction.
  std::vector<FrictionSetCLim> c_lim_by_friction;
  // T / c = tension_A tan(phi_mu)^tension_B (TensionLaw; optional: NaN when the sweep had no
  // tension test): the DEM's tensile strength that the LA's tension cut-off takes.
  double tension_A = std::numeric_limits<double>::quiet_NaN();
  double tension_B = std::numeric_limits<double>::quiet_NaN();
  std::string commit;            // provenance: the commit that produced it
  std::string settings;          // provenance: the sweep's settings (one line)
};

// The paper's constants (K1 = 11.2 deg, K2 = 1.90, K3 = 775, K4 = 0.6, c_lim = 220 kPa,
// tan_phi_mu_max = 0.3 the largest tan_phi_mu of its figures 8 and 16), intervals of zero
// width (the paper gives none), commit "paper", settings naming the source.
Calibration paper_calibration();

// Builds a Calibration from fitted laws (intervals copied; c_lim from find_c_lim /
// conservative_c_lim). Provenance strings as given.
Calibration make_calibration(const FrictionLaw& friction, const CohesionLaw& cohesion, double c_lim_Pa,
                             Interval c_lim_bracket_Pa, double tan_phi_mu_max, std::string commit,
                             std::string settings);

// The c_lim the maps use at tan_phi_mu: without per-set values, c_lim_Pa; else the smaller c_lim
// of the two tested friction sets around tan_phi_mu (the set itself when it was tested; the
// nearest set outside their range), so a cohesion is not refused at a friction whose
// envelopes stay parallel further than the low-friction sets' (docs/measurements/calibration.md).
double c_lim_at(const Calibration& cal, double tan_phi_mu);

// T / c of the calibration at tan_phi_mu (tension_A tan^tension_B); NaN when it has none.
double tension_over_cohesion_at(const Calibration& cal, double tan_phi_mu);

enum class MapStatus {
  ok = 0,
  invalid_input,          // non-finite value, negative c or c_mu, radius_scale <= 0
  friction_below_K1,      // phi < K1: needs phi_mu < 0
  friction_above_range,   // needs tan_phi_mu > tan_phi_mu_max
  cohesion_above_c_lim,   // c > c_lim_at(tan_phi_mu): the laws no longer hold
  cohesion_at_zero_friction,  // c > 0 with phi_mu = 0: the law's asymptote (any c_mu > 0 gives
                              // infinite strength, paper section 4.1)
};
const char* to_string(MapStatus status);

// radius_scale lambda: discs lambda times the calibration specimen's (the paper's cliff).
// Geometrically similar assemblies keep c / (c_mu / d) fixed, so c_mu scales with lambda:
// c_mu = lambda c tan(phi_mu)^K4 / K3 (the paper's c_cont).
struct MicroParameters {
  MapStatus status = MapStatus::invalid_input;
  std::string message;
  double phi_mu_deg = 0.0;
  double tan_phi_mu = 0.0;
  double c_mu_N_per_m = 0.0;
};
// phi_mu = (phi - K1) / K2, tan_phi_mu = tan(phi_mu), c_mu = lambda c tan^K4 / K3.
MicroParameters micro_from_macro(const Calibration& cal, double phi_deg, double cohesion_Pa,
                                 double radius_scale = 1.0);

struct MacroParameters {
  MapStatus status = MapStatus::invalid_input;
  std::string message;
  double phi_deg = 0.0;
  double cohesion_Pa = 0.0;
};
// phi = K1 + K2 atan(tan_phi_mu), c = K3 (c_mu / lambda) / tan^K4. Refusals as above
// (tan_phi_mu < 0 is invalid_input, above tan_phi_mu_max friction_above_range, c above c_lim
// cohesion_above_c_lim, c_mu > 0 at tan_phi_mu = 0 cohesion_at_zero_friction); the values are
// still filled where they are finite.
MacroParameters macro_from_micro(const Calibration& cal, double tan_phi_mu, double c_mu_N_per_m,
                                 double radius_scale = 1.0);

// ---------------------------------------------------------------------------------------
// 6. What bonds can add: the fixed-network estimate (the cohesion law's order of magnitude
// from the bond model and the specimen's bond fabric alone). A network that keeps its bonds
// carries the unbonded assembly's stress minus t_mu F, F = (1/A) sum over the bonds of
// |l| n n^T (1/m; l the branch vector, n = l / |l|) its bond fabric, t_mu = c_mu / tan(phi_mu);
// so a biaxial test at sigma_x = p peaks near t_unbonded + t_mu (F_xx Kp - F_yy) / 2 when no
// bond breaks (DD). The derivation and its limits: docs/design.md, "The calibration's
// mathematics".
struct BondFabric {
  std::size_t bonds = 0;
  double xx_per_m = 0.0, yy_per_m = 0.0, xy_per_m = 0.0;  // F's components, 1/m
  double mean_branch_m = 0.0;                             // mean |l| over the bonds
};
// F over the branch vectors (lx_m[i], ly_m[i]) of the bonds of a specimen of area area_m2 (> 0;
// zero-length branches are skipped). Throws std::invalid_argument for an area <= 0 or arrays of
// different sizes.
BondFabric bond_fabric(const std::vector<double>& lx_m, const std::vector<double>& ly_m, double area_m2);
// t_unbonded + t_mu (F_xx Kp - F_yy) / 2, Kp from sin(phi) = t_unbonded / (p + t_unbonded);
// Pa. NaN unless p > 0 and t_unbonded >= 0.
double fixed_network_peak_t_Pa(double t_unbonded_Pa, double p_Pa, double t_mu_N_per_m, const BondFabric& fabric);
// 2 c / (t_mu tan phi): the trace F_xx + F_yy (1/m) a macro cohesion c needs at macro phi.
double fabric_needed_per_m(double cohesion_Pa, double phi_deg, double t_mu_N_per_m);

// ---------------------------------------------------------------------------------------
// 5. Text form (the keys: docs/formats/records.md, "the calibration file"). key_values lists
// (key, value) in a fixed order, numbers in the shortest form that reads back to the same
// double (std::to_chars; inf as "inf"). to_text writes `format = demla-calibration-1`, then
// one `key = value` a line (K1_deg ... level, commit, settings), then one
// `c_lim_at_tan_phi_mu = <tan> <c_lim_Pa> <bracketed | lower_bound>` per c_lim_by_friction
// entry; it throws std::invalid_argument when commit or settings holds a line break.
// from_text ignores # comments and blank lines (spaces around '=' optional; a value runs to
// the end of the line, trailing spaces removed), requires the format line and every other key
// once, and throws std::invalid_argument naming the line and the key for an unknown,
// duplicate or missing key, a malformed line or a bad number.
std::vector<std::pair<std::string, std::string>> key_values(const Calibration& cal);
std::string to_text(const Calibration& cal);
Calibration from_text(const std::string& text);

// The calibration file the cliff reads (data/calibration/demla.txt, written by
// `demla calibrate --write-data DIR`): from_text of the file's contents, then the values the
// maps need: K1_deg, K4 finite, K2 > 0, K3_per_m > 0, c_lim_Pa >= 0, tan_phi_mu_max > 0.
// Throws std::invalid_argument naming the file, and for a bad line or value its line number
// and key ("data/calibration/demla.txt, line 7: key 'K2' ..."); a missing or unreadable file
// names the file.
Calibration load_calibration_file(const std::string& path);

}  // namespace demla::dem::calibration
