// Micro-macro calibration mathematics: least-squares lines with their standard errors, the
// failure envelope, the two laws, c_lim, the micro <-> macro map and the text form.
// See calibration.hpp for the formulas and the rules (the units of K3 and the fixed-network
// derivation: docs/design.md, "The calibration's mathematics").
#include "demla/experiments/calibration.hpp"
#include "demla/text/number.hpp"

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace demla::dem::calibration {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDegPerRad = 180.0 / std::numbers::pi;

bool all_finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// estimate +- q se (q may be +infinity: the whole line).
Interval symmetric_interval(double estimate, double se, double q) {
  if (!std::isfinite(q) || !std::isfinite(se)) return {-kInf, kInf};
  return {estimate - q * se, estimate + q * se};
}

// The shortest text that parses back to the same double (0.6, not 0.59999999999999998).
}  // namespace

const char* to_string(FitStatus status) {
  switch (status) {
    case FitStatus::ok: return "ok";
    case FitStatus::too_few_points: return "too_few_points";
    case FitStatus::invalid_point: return "invalid_point";
    case FitStatus::degenerate: return "degenerate";
    case FitStatus::slope_out_of_range: return "slope_out_of_range";
  }
  return "unknown";
}

const char* to_string(CLimStatus status) {
  switch (status) {
    case CLimStatus::ok: return "ok";
    case CLimStatus::all_parallel: return "all_parallel";
    case CLimStatus::none_parallel: return "none_parallel";
    case CLimStatus::bad_reference: return "bad_reference";
  }
  return "unknown";
}

const char* to_string(MapStatus status) {
  switch (status) {
    case MapStatus::ok: return "ok";
    case MapStatus::invalid_input: return "invalid_input";
    case MapStatus::friction_below_K1: return "friction_below_K1";
    case MapStatus::friction_above_range: return "friction_above_range";
    case MapStatus::cohesion_above_c_lim: return "cohesion_above_c_lim";
    case MapStatus::cohesion_at_zero_friction: return "cohesion_at_zero_friction";
  }
  return "unknown";
}

double student_t_quantile(double level, int dof) {
  if (!(level > 0.0 && level < 1.0)) throw std::invalid_argument("student_t_quantile: level must lie in (0, 1)");
  if (dof <= 0) return kInf;
  const boost::math::students_t dist(static_cast<double>(dof));
  return boost::math::quantile(boost::math::complement(dist, 0.5 * (1.0 - level)));
}

// ---------------------------------------------------------------------------------------
// OLS with centred sums (two passes).
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y, double level) {
  LineFit f;
  f.level = level;
  f.n = x.size();
  if (x.size() != y.size()) {
    f.status = FitStatus::invalid_point;
    f.message = "x and y differ in length";
    return f;
  }
  if (f.n < 2) {
    f.status = FitStatus::too_few_points;
    f.message = "a line needs at least 2 points, got " + std::to_string(f.n);
    return f;
  }
  if (!all_finite(x) || !all_finite(y)) {
    f.status = FitStatus::invalid_point;
    f.message = "a point is not finite";
    return f;
  }
  const double n = static_cast<double>(f.n);
  double xbar = 0.0, ybar = 0.0;
  for (std::size_t i = 0; i < f.n; ++i) {
    xbar += x[i];
    ybar += y[i];
  }
  xbar /= n;
  ybar /= n;
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < f.n; ++i) {
    const double dx = x[i] - xbar, dy = y[i] - ybar;
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
  }
  if (!(sxx > 0.0)) {
    f.status = FitStatus::degenerate;
    f.message = "all abscissae are equal: the slope is not determined";
    return f;
  }
  f.slope = sxy / sxx;
  f.intercept = ybar - f.slope * xbar;
  std::vector<double> residuals;
  residuals.reserve(f.n);
  double ssr = 0.0;
  for (std::size_t i = 0; i < f.n; ++i) {
    const double r = y[i] - (f.intercept + f.slope * x[i]);
    residuals.push_back(r);
    ssr += r * r;
  }
  f.residuals = std::move(residuals);
  f.r2 = syy > 0.0 ? 1.0 - ssr / syy : 1.0;
  f.dof = static_cast<int>(f.n) - 2;
  if (f.dof > 0) {
    const double sigma2 = ssr / f.dof;
    f.residual_sd = std::sqrt(sigma2);
    f.slope_se = std::sqrt(sigma2 / sxx);
    f.intercept_se = std::sqrt(sigma2 * (1.0 / n + xbar * xbar / sxx));
    f.cov_slope_intercept = -xbar * sigma2 / sxx;
  } else {
    // Two points: the line is exact, its spread unknown.
    f.residual_sd = 0.0;
    f.slope_se = kInf;
    f.intercept_se = kInf;
    f.cov_slope_intercept = 0.0;
  }
  const double q = student_t_quantile(level, f.dof);
  f.slope_ci = symmetric_interval(f.slope, f.slope_se, q);
  f.intercept_ci = symmetric_interval(f.intercept, f.intercept_se, q);
  f.status = FitStatus::ok;
  return f;
}

// ---------------------------------------------------------------------------------------
// 1. Envelope t = s sin(phi) + c cos(phi).
Envelope fit_envelope(const std::vector<FailurePoint>& points, double level) {
  Envelope e;
  std::vector<double> s, t;
  s.reserve(points.size());
  t.reserve(points.size());
  for (const FailurePoint& p : points) {
    s.push_back(p.s_Pa);
    t.push_back(p.t_Pa);
  }
  e.line = fit_line(s, t, level);
  if (e.line.status != FitStatus::ok) {
    e.status = e.line.status;
    e.message = "envelope: " + e.line.message;
    return e;
  }
  const double a = e.line.slope, b = e.line.intercept;
  if (!(a > 0.0 && a < 1.0)) {
    e.status = FitStatus::slope_out_of_range;
    e.message = "envelope: slope sin(phi) = " + text::number(a) + " outside (0, 1)";
    return e;
  }
  const double cos_phi = std::sqrt(1.0 - a * a);
  e.phi_deg = std::asin(a) * kDegPerRad;
  e.cohesion_Pa = b / cos_phi;
  // Delta method over (a, b) with their covariance.
  const double dphi_da = 1.0 / cos_phi;
  const double dc_db = 1.0 / cos_phi;
  const double dc_da = a * b / (cos_phi * cos_phi * cos_phi);
  if (std::isfinite(e.line.slope_se)) {
    const double va = e.line.slope_se * e.line.slope_se;
    const double vb = e.line.intercept_se * e.line.intercept_se;
    const double cab = e.line.cov_slope_intercept;
    e.phi_se_deg = dphi_da * e.line.slope_se * kDegPerRad;
    const double vc = dc_da * dc_da * va + dc_db * dc_db * vb + 2.0 * dc_da * dc_db * cab;
    e.cohesion_se_Pa = std::sqrt(std::max(vc, 0.0));
  } else {
    e.phi_se_deg = kInf;
    e.cohesion_se_Pa = kInf;
  }
  const double q = student_t_quantile(level, e.line.dof);
  e.phi_ci_deg = symmetric_interval(e.phi_deg, e.phi_se_deg, q);
  e.cohesion_ci_Pa = symmetric_interval(e.cohesion_Pa, e.cohesion_se_Pa, q);
  e.status = FitStatus::ok;
  return e;
}

// ---------------------------------------------------------------------------------------
// 2. Laws.
FrictionLaw fit_friction_law(const std::vector<double>& tan_phi_mu, const std::vector<double>& phi_deg,
                             double level) {
  FrictionLaw law;
  std::vector<double> phi_mu_deg;
  phi_mu_deg.reserve(tan_phi_mu.size());
  for (double tm : tan_phi_mu) {
    if (!(std::isfinite(tm) && tm >= 0.0)) {
      law.status = FitStatus::invalid_point;
      law.message = "friction law: tan_phi_mu = " + text::number(tm) + " is not a finite value >= 0";
      return law;
    }
    phi_mu_deg.push_back(std::atan(tm) * kDegPerRad);
  }
  law.line = fit_line(phi_mu_deg, phi_deg, level);
  if (law.line.status != FitStatus::ok) {
    law.status = law.line.status;
    law.message = "friction law: " + law.line.message;
    return law;
  }
  law.K1_deg = law.line.intercept;
  law.K1_se_deg = law.line.intercept_se;
  law.K1_ci_deg = law.line.intercept_ci;
  law.K2 = law.line.slope;
  law.K2_se = law.line.slope_se;
  law.K2_ci = law.line.slope_ci;
  law.status = FitStatus::ok;
  return law;
}

CohesionLaw fit_cohesion_law(const std::vector<CohesionPoint>& points, double level) {
  CohesionLaw law;
  std::vector<double> x, y;
  x.reserve(points.size());
  y.reserve(points.size());
  for (const CohesionPoint& p : points) {
    const bool ok = std::isfinite(p.tan_phi_mu) && std::isfinite(p.c_mu_N_per_m) && std::isfinite(p.cohesion_Pa) &&
                    p.tan_phi_mu > 0.0 && p.c_mu_N_per_m > 0.0 && p.cohesion_Pa > 0.0;
    if (!ok) {
      law.status = FitStatus::invalid_point;
      law.message = "cohesion law: a point with tan_phi_mu = " + text::number(p.tan_phi_mu) +
                    ", c_mu = " + text::number(p.c_mu_N_per_m) + " N/m, c = " + text::number(p.cohesion_Pa) +
                    " Pa: all three must be finite and > 0";
      return law;
    }
    x.push_back(std::log(p.tan_phi_mu));
    y.push_back(std::log(p.cohesion_Pa / p.c_mu_N_per_m));
  }
  law.line = fit_line(x, y, level);
  if (law.line.status != FitStatus::ok) {
    law.status = law.line.status;
    law.message = "cohesion law: " + law.line.message;
    return law;
  }
  law.K4 = -law.line.slope;
  law.K4_se = law.line.slope_se;
  law.K4_ci = {-law.line.slope_ci.hi, -law.line.slope_ci.lo};
  law.ln_K3 = law.line.intercept;
  law.ln_K3_se = law.line.intercept_se;
  law.ln_K3_ci = law.line.intercept_ci;
  law.K3_per_m = std::exp(law.ln_K3);
  law.K3_se_per_m = law.K3_per_m * law.ln_K3_se;
  law.K3_ci_per_m = {std::exp(law.ln_K3_ci.lo), std::exp(law.ln_K3_ci.hi)};
  law.status = FitStatus::ok;
  return law;
}

namespace {

// The fitted line at x0 with its interval (LawBand's doc); NaN for a refused fit.
LawBand line_band(const LineFit& f, double x0) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (f.status != FitStatus::ok || !std::isfinite(x0)) return {nan, nan, nan};
  const double y = f.intercept + f.slope * x0;
  const double inf = std::numeric_limits<double>::infinity();
  if (f.dof <= 0) return {y, -inf, inf};  // an exact line through 2 points: nothing known of its spread
  const double var = f.intercept_se * f.intercept_se + x0 * x0 * f.slope_se * f.slope_se + 2.0 * x0 * f.cov_slope_intercept;
  const double half = student_t_quantile(f.level, f.dof) * std::sqrt(std::max(0.0, var));
  return {y, y - half, y + half};
}

}  // namespace

LawBand friction_law_band(const FrictionLaw& law, double tan_phi_mu) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!(tan_phi_mu >= 0.0) || law.status != FitStatus::ok) return {nan, nan, nan};
  return line_band(law.line, std::atan(tan_phi_mu) * kDegPerRad);
}

LawBand cohesion_law_band(const CohesionLaw& law, double tan_phi_mu) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!(tan_phi_mu > 0.0) || law.status != FitStatus::ok) return {nan, nan, nan};
  const LawBand ln = line_band(law.line, std::log(tan_phi_mu));
  return {std::exp(ln.value), std::exp(ln.lo), std::exp(ln.hi)};
}

TensionLaw fit_tension_law(const std::vector<TensionPoint>& points, double level) {
  TensionLaw law;
  std::vector<double> x, y;
  for (const TensionPoint& p : points) {
    if (!(std::isfinite(p.tan_phi_mu) && std::isfinite(p.tension_over_cohesion) && p.tan_phi_mu > 0.0 &&
          p.tension_over_cohesion > 0.0)) {
      law.status = FitStatus::invalid_point;
      law.message = "tension law: a point with tan_phi_mu = " + text::number(p.tan_phi_mu) + ", T/c = " +
                    text::number(p.tension_over_cohesion) + ": both must be finite and > 0";
      return law;
    }
    x.push_back(std::log(p.tan_phi_mu));
    y.push_back(std::log(p.tension_over_cohesion));
  }
  law.line = fit_line(x, y, level);
  if (law.line.status != FitStatus::ok) {
    law.status = law.line.status;
    law.message = "tension law: " + law.line.message;
    return law;
  }
  law.A = std::exp(law.line.intercept);
  law.B = law.line.slope;
  law.status = FitStatus::ok;
  return law;
}

LawBand tension_law_band(const TensionLaw& law, double tan_phi_mu) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!(tan_phi_mu > 0.0) || law.status != FitStatus::ok) return {nan, nan, nan};
  const LawBand ln = line_band(law.line, std::log(tan_phi_mu));
  return {std::exp(ln.value), std::exp(ln.lo), std::exp(ln.hi)};
}

double tension_over_cohesion_at(const Calibration& cal, double tan_phi_mu) {
  if (!(std::isfinite(cal.tension_A) && std::isfinite(cal.tension_B)) || !(tan_phi_mu > 0.0))
    return std::numeric_limits<double>::quiet_NaN();
  return cal.tension_A * std::pow(tan_phi_mu, cal.tension_B);
}

// ---------------------------------------------------------------------------------------
// 3. c_lim: scan in increasing c_mu, compare slopes with the reference's.
CLim find_c_lim(std::vector<EnvelopeAtCohesion> sets, double z_max) {
  CLim r;
  r.z_max = z_max;
  if (sets.size() < 2) {
    r.status = CLimStatus::bad_reference;
    r.message = "c_lim needs the reference envelope and at least one cohesive one";
    return r;
  }
  std::stable_sort(sets.begin(), sets.end(), [](const EnvelopeAtCohesion& l, const EnvelopeAtCohesion& h) {
    return l.c_mu_N_per_m < h.c_mu_N_per_m;
  });
  const Envelope& ref = sets.front().envelope;
  if (ref.status != FitStatus::ok) {
    r.status = CLimStatus::bad_reference;
    r.message = "c_lim: the reference envelope (c_mu = " + text::number(sets.front().c_mu_N_per_m) +
                " N/m) was refused: " + ref.message;
    return r;
  }
  r.z.assign(sets.size(), 0.0);
  r.c_lim_Pa = ref.cohesion_Pa;
  r.c_mu_lim_N_per_m = sets.front().c_mu_N_per_m;
  std::size_t first_bad = sets.size();
  for (std::size_t j = 1; j < sets.size(); ++j) {
    const Envelope& e = sets[j].envelope;
    double z = kInf;
    if (e.status == FitStatus::ok) {
      const double se = std::sqrt(e.line.slope_se * e.line.slope_se + ref.line.slope_se * ref.line.slope_se);
      const double d = std::abs(e.line.slope - ref.line.slope);
      z = se > 0.0 ? d / se : (d > 0.0 ? kInf : 0.0);
    }
    r.z[j] = z;
    if (first_bad == sets.size()) {
      if (z <= z_max) {
        r.c_lim_Pa = e.cohesion_Pa;
        r.c_mu_lim_N_per_m = sets[j].c_mu_N_per_m;
      } else {
        first_bad = j;
      }
    }
  }
  if (first_bad == sets.size()) {
    r.status = CLimStatus::all_parallel;
    r.message = "every envelope is parallel to the reference: c_lim is at least the largest tested";
    return r;
  }
  const Envelope& bad = sets[first_bad].envelope;
  r.c_mu_first_nonparallel_N_per_m = sets[first_bad].c_mu_N_per_m;
  r.c_first_nonparallel_Pa = bad.status == FitStatus::ok ? bad.cohesion_Pa : kInf;
  const std::string why = bad.status == FitStatus::ok
                              ? "slope differs by z = " + text::number(r.z[first_bad]) + " > " + text::number(z_max)
                              : std::string("envelope refused: ") + bad.message;
  if (first_bad == 1) {
    r.status = CLimStatus::none_parallel;
    r.message = "the first cohesive envelope (c_mu = " + text::number(sets[1].c_mu_N_per_m) + " N/m) is not parallel: " + why;
  } else {
    r.status = CLimStatus::ok;
    r.message = "first non-parallel envelope at c_mu = " + text::number(r.c_mu_first_nonparallel_N_per_m) + " N/m: " + why;
  }
  return r;
}

double conservative_c_lim(const std::vector<CLim>& per_friction_set) {
  double best = kInf;
  for (const CLim& c : per_friction_set)
    if (c.status != CLimStatus::bad_reference) best = std::min(best, c.c_lim_Pa);
  return std::isfinite(best) ? best : 0.0;
}

// ---------------------------------------------------------------------------------------
// 4. Calibration and the map.
Calibration paper_calibration() {
  Calibration c;
  c.K1_deg = 11.2;
  c.K2 = 1.90;
  c.K3_per_m = 775.0;
  c.K4 = 0.6;
  c.c_lim_Pa = 220e3;
  c.tan_phi_mu_max = 0.3;
  c.level = 0.95;
  c.K1_ci_deg = {c.K1_deg, c.K1_deg};
  c.K2_ci = {c.K2, c.K2};
  c.K3_ci_per_m = {c.K3_per_m, c.K3_per_m};
  c.K4_ci = {c.K4, c.K4};
  c.c_lim_bracket_Pa = {c.c_lim_Pa, c.c_lim_Pa};
  c.commit = "paper";
  c.settings = "Utili & Nova (2008) eq. 1-2, section 4.1: no intervals given";
  return c;
}

Calibration make_calibration(const FrictionLaw& friction, const CohesionLaw& cohesion, double c_lim_Pa,
                             Interval c_lim_bracket_Pa, double tan_phi_mu_max, std::string commit,
                             std::string settings) {
  Calibration c;
  c.K1_deg = friction.K1_deg;
  c.K2 = friction.K2;
  c.K3_per_m = cohesion.K3_per_m;
  c.K4 = cohesion.K4;
  c.c_lim_Pa = c_lim_Pa;
  c.tan_phi_mu_max = tan_phi_mu_max;
  c.level = friction.line.level;
  c.K1_ci_deg = friction.K1_ci_deg;
  c.K2_ci = friction.K2_ci;
  c.K3_ci_per_m = cohesion.K3_ci_per_m;
  c.K4_ci = cohesion.K4_ci;
  c.c_lim_bracket_Pa = c_lim_bracket_Pa;
  c.commit = std::move(commit);
  c.settings = std::move(settings);
  return c;
}

double c_lim_at(const Calibration& cal, double tan_phi_mu) {
  const std::vector<FrictionSetCLim>& sets = cal.c_lim_by_friction;
  if (sets.empty()) return cal.c_lim_Pa;
  // The nearest tested set at or below tan_phi_mu and the nearest at or above (sets are in
  // increasing tan_phi_mu); outside the range only one of them exists.
  const FrictionSetCLim* below = nullptr;
  const FrictionSetCLim* above = nullptr;
  for (const FrictionSetCLim& f : sets) {
    if (f.tan_phi_mu <= tan_phi_mu) below = &f;
    if (f.tan_phi_mu >= tan_phi_mu && !above) above = &f;
  }
  if (!below) return above->c_lim_Pa;
  if (!above) return below->c_lim_Pa;
  return std::min(below->c_lim_Pa, above->c_lim_Pa);
}

MicroParameters micro_from_macro(const Calibration& cal, double phi_deg, double cohesion_Pa, double radius_scale) {
  MicroParameters m;
  if (!(std::isfinite(phi_deg) && std::isfinite(cohesion_Pa) && cohesion_Pa >= 0.0 && std::isfinite(radius_scale) &&
        radius_scale > 0.0)) {
    m.status = MapStatus::invalid_input;
    m.message = "phi and c must be finite, c >= 0 and the radius scale > 0";
    return m;
  }
  if (phi_deg < cal.K1_deg) {
    m.status = MapStatus::friction_below_K1;
    m.message = "phi = " + text::number(phi_deg) + " deg is below K1 = " + text::number(cal.K1_deg) +
                " deg (would need phi_mu < 0)";
    return m;
  }
  m.phi_mu_deg = (phi_deg - cal.K1_deg) / cal.K2;
  m.tan_phi_mu = std::tan(m.phi_mu_deg / kDegPerRad);
  if (!(m.phi_mu_deg < 90.0) || m.tan_phi_mu > cal.tan_phi_mu_max) {
    m.status = MapStatus::friction_above_range;
    m.message = "phi = " + text::number(phi_deg) + " deg needs tan_phi_mu = " + text::number(m.tan_phi_mu) +
                " above the calibrated " + text::number(cal.tan_phi_mu_max);
    return m;
  }
  if (const double c_lim = c_lim_at(cal, m.tan_phi_mu); cohesion_Pa > c_lim) {
    m.status = MapStatus::cohesion_above_c_lim;
    m.message = "c = " + text::number(cohesion_Pa) + " Pa is above c_lim = " + text::number(c_lim) + " Pa at tan_phi_mu = " +
                text::number(m.tan_phi_mu);
    return m;
  }
  if (cohesion_Pa > 0.0 && m.tan_phi_mu == 0.0) {
    m.status = MapStatus::cohesion_at_zero_friction;
    m.message = "c > 0 at phi_mu = 0: the cohesion law has its asymptote there";
    return m;
  }
  m.c_mu_N_per_m = radius_scale * cohesion_Pa * std::pow(m.tan_phi_mu, cal.K4) / cal.K3_per_m;
  m.status = MapStatus::ok;
  return m;
}

MacroParameters macro_from_micro(const Calibration& cal, double tan_phi_mu, double c_mu_N_per_m, double radius_scale) {
  MacroParameters m;
  if (!(std::isfinite(tan_phi_mu) && tan_phi_mu >= 0.0 && std::isfinite(c_mu_N_per_m) && c_mu_N_per_m >= 0.0 &&
        std::isfinite(radius_scale) && radius_scale > 0.0)) {
    m.status = MapStatus::invalid_input;
    m.message = "tan_phi_mu and c_mu must be finite and >= 0, the radius scale > 0";
    return m;
  }
  m.phi_deg = cal.K1_deg + cal.K2 * std::atan(tan_phi_mu) * kDegPerRad;
  if (tan_phi_mu == 0.0 && c_mu_N_per_m > 0.0) {
    m.status = MapStatus::cohesion_at_zero_friction;
    m.message = "c_mu > 0 at tan_phi_mu = 0: infinite strength (the cohesion law's asymptote)";
    m.cohesion_Pa = kInf;
    return m;
  }
  m.cohesion_Pa = tan_phi_mu == 0.0 ? 0.0 : cal.K3_per_m * (c_mu_N_per_m / radius_scale) / std::pow(tan_phi_mu, cal.K4);
  if (tan_phi_mu > cal.tan_phi_mu_max) {
    m.status = MapStatus::friction_above_range;
    m.message = "tan_phi_mu = " + text::number(tan_phi_mu) + " above the calibrated " + text::number(cal.tan_phi_mu_max);
    return m;
  }
  if (const double c_lim = c_lim_at(cal, tan_phi_mu); m.cohesion_Pa > c_lim) {
    m.status = MapStatus::cohesion_above_c_lim;
    m.message = "c = " + text::number(m.cohesion_Pa) + " Pa is above c_lim = " + text::number(c_lim) +
                " Pa at tan_phi_mu = " + text::number(tan_phi_mu);
    return m;
  }
  m.status = MapStatus::ok;
  return m;
}

// ---------------------------------------------------------------------------------------
// 5. Text form.
namespace {

constexpr const char* kFormat = "demla-calibration-1";
constexpr const char* kCLimSetKey = "c_lim_at_tan_phi_mu";  // optional, repeated (header, 5.)
constexpr const char* kTensionKey = "tension_over_cohesion";  // optional: "<A> <B>", T / c = A tan^B

// The numeric fields, in file order, with their member pointers.
struct NumberKey {
  const char* key;
  double Calibration::* scalar;
  Interval Calibration::* interval;  // when set: keys <key>_lo and <key>_hi
};
const NumberKey kNumberKeys[] = {
    {"K1_deg", &Calibration::K1_deg, nullptr},
    {"K1_deg_ci", nullptr, &Calibration::K1_ci_deg},
    {"K2", &Calibration::K2, nullptr},
    {"K2_ci", nullptr, &Calibration::K2_ci},
    {"K3_per_m", &Calibration::K3_per_m, nullptr},
    {"K3_per_m_ci", nullptr, &Calibration::K3_ci_per_m},
    {"K4", &Calibration::K4, nullptr},
    {"K4_ci", nullptr, &Calibration::K4_ci},
    {"c_lim_Pa", &Calibration::c_lim_Pa, nullptr},
    {"c_lim_Pa_bracket", nullptr, &Calibration::c_lim_bracket_Pa},
    {"tan_phi_mu_max", &Calibration::tan_phi_mu_max, nullptr},
    {"level", &Calibration::level, nullptr},
};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

double parse_number(const std::string& text, const std::string& key, int line) {
  double v = 0.0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  // to_chars writes an infinite interval end (a 2-point fit) as "inf" / "-inf", which
  // from_chars reads back.
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || ptr != last || text.empty())
    throw std::invalid_argument("calibration text, line " + std::to_string(line) + ": key '" + key +
                                "' has the value '" + text + "', not a number");
  return v;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> key_values(const Calibration& cal) {
  std::vector<std::pair<std::string, std::string>> kv;
  kv.emplace_back("format", kFormat);
  for (const NumberKey& k : kNumberKeys) {
    if (k.scalar) {
      kv.emplace_back(k.key, text::number(cal.*(k.scalar)));
    } else {
      const Interval& i = cal.*(k.interval);
      kv.emplace_back(std::string(k.key) + "_lo", text::number(i.lo));
      kv.emplace_back(std::string(k.key) + "_hi", text::number(i.hi));
    }
  }
  kv.emplace_back("commit", cal.commit);
  kv.emplace_back("settings", cal.settings);
  return kv;
}

std::string to_text(const Calibration& cal) {
  for (const std::string* s : {&cal.commit, &cal.settings})
    if (s->find_first_of("\r\n") != std::string::npos)
      throw std::invalid_argument("calibration text: commit and settings must be one line each");
  std::ostringstream out;
  out << "# demla micro-macro calibration: phi = K1 + K2 phi_mu (deg), c = K3 c_mu / tan(phi_mu)^K4\n"
         "# (c in Pa, c_mu in N per metre of thickness, K3 in 1/m), valid for c <= c_lim and\n"
         "# tan_phi_mu <= tan_phi_mu_max; intervals at the confidence `level`.\n";
  for (const auto& [key, value] : key_values(cal)) out << key << " = " << value << '\n';
  for (const FrictionSetCLim& f : cal.c_lim_by_friction)
    out << kCLimSetKey << " = " << text::number(f.tan_phi_mu) << ' ' << text::number(f.c_lim_Pa) << ' '
        << (f.lower_bound ? "lower_bound" : "bracketed") << '\n';
  if (std::isfinite(cal.tension_A) && std::isfinite(cal.tension_B))
    out << "# T / c = A tan(phi_mu)^B (direct tension tests): " << kTensionKey << " = A B\n"
        << kTensionKey << " = " << text::number(cal.tension_A) << ' ' << text::number(cal.tension_B) << '\n';
  return out.str();
}

Calibration from_text(const std::string& text) {
  // Collect key = value lines, refusing malformed, unknown and duplicate keys.
  const auto expected = key_values(Calibration{});
  std::map<std::string, std::pair<std::string, int>> found;
  std::vector<FrictionSetCLim> sets;
  double tension_A = std::numeric_limits<double>::quiet_NaN(), tension_B = tension_A;
  std::istringstream in(text);
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    const std::string s = trim(raw);
    if (s.empty() || s.front() == '#') continue;
    const auto eq = s.find('=');
    if (eq == std::string::npos)
      throw std::invalid_argument("calibration text, line " + std::to_string(line) + ": expected key = value, got '" + s + "'");
    const std::string key = trim(s.substr(0, eq));
    const std::string value = trim(s.substr(eq + 1));
    if (key == kCLimSetKey) {  // optional, repeated: <tan_phi_mu> <c_lim_Pa> <bracketed | lower_bound>
      std::istringstream words(value);
      std::string tan_text, c_text, kind, extra;
      words >> tan_text >> c_text >> kind;
      const bool three = !kind.empty() && !(words >> extra);
      if (!three || (kind != "bracketed" && kind != "lower_bound"))
        throw std::invalid_argument("calibration text, line " + std::to_string(line) + ": key '" + key +
                                    "' needs '<tan_phi_mu> <c_lim_Pa> <bracketed | lower_bound>', got '" + value + "'");
      FrictionSetCLim f;
      f.tan_phi_mu = parse_number(tan_text, key, line);
      f.c_lim_Pa = parse_number(c_text, key, line);
      f.lower_bound = kind == "lower_bound";
      if (!(f.tan_phi_mu >= 0.0 && f.c_lim_Pa >= 0.0) ||
          (!sets.empty() && !(f.tan_phi_mu > sets.back().tan_phi_mu)))
        throw std::invalid_argument("calibration text, line " + std::to_string(line) + ": key '" + key +
                                    "': tan_phi_mu and c_lim_Pa must be >= 0, tan_phi_mu increasing from line to line");
      sets.push_back(f);
      continue;
    }
    if (key == kTensionKey) {  // optional: <A> <B>
      std::istringstream words(value);
      std::string a_text, b_text, extra;
      words >> a_text >> b_text;
      if (b_text.empty() || (words >> extra))
        throw std::invalid_argument("calibration text, line " + std::to_string(line) + ": key '" + key +
                                    "' needs '<A> <B>' (T / c = A tan(phi_mu)^B), got '" + value + "'");
      if (std::isfinite(tension_A))
        throw std::invalid_argument("calibration text, line " + std::to_string(line) + ": key '" + key + "' given twice");
      tension_A = parse_number(a_text, key, line);
      tension_B = parse_number(b_text, key, line);
      if (!(tension_A > 0.0 && std::isfinite(tension_A) && std::isfinite(tension_B)))
        throw std::invalid_argument("calibration text, line " + std::to_string(line) + ": key '" + key +
                                    "': A must be finite and > 0, B finite");
      continue;
    }
    const bool known = std::any_of(expected.begin(), expected.end(), [&](const auto& kv) { return kv.first == key; });
    if (!known) throw std::invalid_argument("calibration text, line " + std::to_string(line) + ": unknown key '" + key + "'");
    if (!found.emplace(key, std::make_pair(value, line)).second)
      throw std::invalid_argument("calibration text, line " + std::to_string(line) + ": key '" + key + "' given twice");
  }
  for (const auto& kv : expected)
    if (!found.count(kv.first)) throw std::invalid_argument("calibration text: missing key '" + kv.first + "'");
  if (found["format"].first != kFormat)
    throw std::invalid_argument("calibration text, line " + std::to_string(found["format"].second) + ": key 'format' is '" +
                                found["format"].first + "', expected '" + kFormat + "'");
  // Fill the struct.
  Calibration cal;
  auto number = [&](const std::string& key) {
    const auto& [value, at] = found.at(key);
    return parse_number(value, key, at);
  };
  for (const NumberKey& k : kNumberKeys) {
    if (k.scalar) {
      cal.*(k.scalar) = number(k.key);
    } else {
      cal.*(k.interval) = {number(std::string(k.key) + "_lo"), number(std::string(k.key) + "_hi")};
    }
  }
  cal.commit = found.at("commit").first;
  cal.settings = found.at("settings").first;
  cal.c_lim_by_friction = std::move(sets);
  cal.tension_A = tension_A;
  cal.tension_B = tension_B;
  return cal;
}

Calibration load_calibration_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot open the calibration file");
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw std::invalid_argument(path + ": cannot read the calibration file");
  const std::string text = buf.str();
  Calibration cal;
  try {
    cal = from_text(text);
  } catch (const std::invalid_argument& e) {
    // from_text names the line and key as "calibration text, line N: ..."; name the file instead.
    std::string msg = e.what();
    const std::string prefix = "calibration text";
    if (msg.compare(0, prefix.size(), prefix) == 0) msg = msg.substr(prefix.size());
    throw std::invalid_argument(path + msg);
  }
  // The values the maps divide by or compare with, refused at load with the key's line.
  auto line_of = [&](const std::string& key) {
    std::istringstream lines(text);
    std::string raw;
    int n = 0;
    while (std::getline(lines, raw)) {
      ++n;
      const std::string s = trim(raw);
      const auto eq = s.find('=');
      if (eq != std::string::npos && trim(s.substr(0, eq)) == key) return n;
    }
    return 0;
  };
  auto refuse = [&](const std::string& key, double v, const char* rule) {
    throw std::invalid_argument(path + ", line " + std::to_string(line_of(key)) + ": key '" + key + "' = " +
                                text::number(v) + " must be " + rule);
  };
  if (!std::isfinite(cal.K1_deg)) refuse("K1_deg", cal.K1_deg, "finite");
  if (!(std::isfinite(cal.K2) && cal.K2 > 0.0)) refuse("K2", cal.K2, "finite and > 0");
  if (!(std::isfinite(cal.K3_per_m) && cal.K3_per_m > 0.0)) refuse("K3_per_m", cal.K3_per_m, "finite and > 0");
  if (!std::isfinite(cal.K4)) refuse("K4", cal.K4, "finite");
  if (!(cal.c_lim_Pa >= 0.0)) refuse("c_lim_Pa", cal.c_lim_Pa, ">= 0");
  if (!(std::isfinite(cal.tan_phi_mu_max) && cal.tan_phi_mu_max > 0.0))
    refuse("tan_phi_mu_max", cal.tan_phi_mu_max, "finite and > 0");
  return cal;
}

// ---------------------------------------------------------------------------------------
// 6. The fixed-network estimate (header, section 6).

BondFabric bond_fabric(const std::vector<double>& lx_m, const std::vector<double>& ly_m, double area_m2) {
  if (lx_m.size() != ly_m.size()) throw std::invalid_argument("bond_fabric: lx and ly differ in size");
  if (!(area_m2 > 0.0)) throw std::invalid_argument("bond_fabric: the area must be > 0");
  BondFabric f;
  double sum_l = 0.0;
  for (std::size_t i = 0; i < lx_m.size(); ++i) {
    const double l = std::hypot(lx_m[i], ly_m[i]);
    if (!(l > 0.0)) continue;
    ++f.bonds;
    sum_l += l;
    // |l| n n^T = l l^T / |l|
    f.xx_per_m += lx_m[i] * lx_m[i] / l;
    f.yy_per_m += ly_m[i] * ly_m[i] / l;
    f.xy_per_m += lx_m[i] * ly_m[i] / l;
  }
  f.xx_per_m /= area_m2;
  f.yy_per_m /= area_m2;
  f.xy_per_m /= area_m2;
  f.mean_branch_m = f.bonds ? sum_l / static_cast<double>(f.bonds) : 0.0;
  return f;
}

double fixed_network_peak_t_Pa(double t_unbonded_Pa, double p_Pa, double t_mu_N_per_m, const BondFabric& fabric) {
  if (!(p_Pa > 0.0) || !(t_unbonded_Pa >= 0.0)) return std::numeric_limits<double>::quiet_NaN();
  const double sin_phi = t_unbonded_Pa / (p_Pa + t_unbonded_Pa);
  const double kp = (1.0 + sin_phi) / (1.0 - sin_phi);
  return t_unbonded_Pa + t_mu_N_per_m * (fabric.xx_per_m * kp - fabric.yy_per_m) / 2.0;
}

double fabric_needed_per_m(double cohesion_Pa, double phi_deg, double t_mu_N_per_m) {
  return 2.0 * cohesion_Pa / (t_mu_N_per_m * std::tan(phi_deg * std::numbers::pi / 180.0));
}

}  // namespace demla::dem::calibration
