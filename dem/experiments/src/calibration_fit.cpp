#include "demla/experiments/calibration_fit.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "demla/dem/scene_io.hpp"
#include "demla/experiments/tension_record.hpp"
#include "record_json.hpp"
#include "demla/text/format.hpp"
#include "demla/text/number.hpp"

namespace demla::dem::calibration {

namespace fs = std::filesystem;
using text::format;

// ---- The tests -----------------------------------------------------------------------------

// Rate 0.2 /s for every sweep (converged on the paper's specimen: the rate study).
//  - full: the cohesions start at 100 N/m (25 N/m at tan 0.04) and double up to 800-1600 N/m,
//    so that every friction set reaches c above the paper's c_lim = 220 kPa (our c per unit
//    c_mu is 5-7 times the paper's smaller); tan 0.4 keeps phi = 42-45 deg (Table III) inside
//    the fitted range;
//  - quick: three friction sets, the unbonded set and two cohesions, three pressures;
//  - fine: the laws near the cliff's friction (phi = 34 deg: tan(phi_mu) = 0.302 on the full
//    sweep's law): five friction sets over tan(phi_mu) 0.25-0.35, five cohesions up to c below
//    the full sweep's c_lim there, two specimens each, so that the bands at phi = 34 deg come
//    from the scatter of specimens instead of the power law's spread over 0.04-0.4.
// The measurements behind them: docs/measurements/calibration.md.
std::span<const char* const> sweep_names() {
  static constexpr const char* kNames[] = {"full", "quick", "fine"};
  return kNames;
}

Sweep calibration_sweep(std::string_view name, double side_m, double rate_per_s) {
  Sweep s;
  s.side_m = 0.2;
  s.rate_per_s = 0.2;
  s.name = std::string(name);
  if (name == "quick") {
    for (double tan : {0.1, 0.2, 0.3})
      for (double c : {0.0, 100.0, 400.0}) s.sets.push_back({tan, c});
    s.p_kPa = {50.0, 150.0, 300.0};
  } else if (name == "full") {
    const std::vector<std::pair<double, std::vector<double>>> plan = {
        {0.04, {0.0, 25.0, 50.0, 100.0, 200.0, 400.0}},
        {0.1, {0.0, 100.0, 200.0, 400.0, 800.0}},
        {0.15, {0.0}},
        {0.2, {0.0, 100.0, 200.0, 400.0, 800.0, 1600.0}},
        {0.3, {0.0, 100.0, 200.0, 400.0, 800.0}},
        {0.4, {0.0, 200.0, 800.0}},
    };
    for (const auto& [tan, cs] : plan)
      for (double c : cs) s.sets.push_back({tan, c});
    s.p_kPa = {50.0, 100.0, 200.0, 300.0, 500.0};
  } else if (name == "fine") {
    for (double tan : {0.25, 0.275, 0.3, 0.325, 0.35})
      for (double c : {0.0, 100.0, 200.0, 400.0, 800.0}) s.sets.push_back({tan, c});
    s.p_kPa = {50.0, 100.0, 200.0, 300.0, 500.0};
    s.seeds = {1, 2};
    for (double tan : {0.25, 0.275, 0.3, 0.325, 0.35}) s.tension_sets.push_back({tan, 400.0});
    // 14 more specimens on the two friction sets around the cliff's (0.302), unbonded and at
    // c_mu 400, three pressures: 168 tests, so that the specimens' spread at phi = 34 deg
    // comes from 16 specimens (docs/measurements/calibration.md).
    for (double tan : {0.275, 0.325})
      for (double c : {0.0, 400.0}) s.spread_sets.push_back({tan, c});
    s.spread_p_kPa = {50.0, 200.0, 500.0};
    for (std::uint64_t seed = 3; seed <= 16; ++seed) s.spread_seeds.push_back(seed);
  } else {
    throw std::invalid_argument("no calibration sweep named \"" + std::string(name) + "\" (full, quick, fine)");
  }
  if (side_m > 0) s.side_m = side_m;
  if (rate_per_s > 0) s.rate_per_s = rate_per_s;
  return s;
}

std::vector<BiaxialTestRequest> sweep_tests(const Sweep& s) {
  auto num = [](double v) { return text::significant(v); };
  std::vector<BiaxialTestRequest> tests;
  // The main design, then the spread's specimens.
  struct Part {
    const std::vector<MicroSet>& sets;
    const std::vector<std::uint64_t>& seeds;
    const std::vector<double>& p_kPa;
  };
  for (const Part& part : {Part{s.sets, s.seeds, s.p_kPa}, Part{s.spread_sets, s.spread_seeds, s.spread_p_kPa}})
  for (const MicroSet& m : part.sets)
    for (std::uint64_t seed : part.seeds)
      for (double p : part.p_kPa) {
        std::vector<std::string> args = {"biaxial", "--tan-phi-mu", num(m.tan_phi_mu)};
        if (m.c_mu_N_per_m > 0) args.insert(args.end(), {"--c-mu-N-per-m", num(m.c_mu_N_per_m), "--bond-model", "DF"});  // else unbonded
        args.insert(args.end(), {"--p-kPa", num(p), "--side-m", num(s.side_m), "--rate-per-s", num(s.rate_per_s),
                                 "--threads", "1"});
        // Seed 1 is biaxial's default and is not named, so that a seed-1 test is the same job
        // (the same cached result) in every sweep.
        if (seed != 1) args.insert(args.end(), {"--seed", std::to_string(seed)});
        tests.push_back({args, false, false});
      }
  return tests;
}

std::string sweep_settings(const Sweep& s) {
  std::string seeds = s.seeds.size() == 1 ? "seed " : "seeds ";
  for (std::size_t k = 0; k < s.seeds.size(); ++k) seeds += (k ? ", " : "") + std::to_string(s.seeds[k]);
  const std::string specimens = s.seeds.size() == 1 ? "" : " x " + std::to_string(s.seeds.size()) + " specimens";
  const std::string tension = s.tension_tests() == 0 ? "" : ", " + std::to_string(s.tension_tests()) + " tension tests";
  std::string spread;
  if (!s.spread_seeds.empty())
    spread = " + " + std::to_string(s.spread_sets.size()) + " micro sets x " + std::to_string(s.spread_p_kPa.size()) +
             " pressures x " + std::to_string(s.spread_seeds.size()) + " more specimens (seeds " +
             std::to_string(s.spread_seeds.front()) + "-" + std::to_string(s.spread_seeds.back()) + ")";
  return "sweep " + s.name + " (" + std::to_string(s.sets.size()) + " micro sets x " + std::to_string(s.p_kPa.size()) +
         " pressures" + specimens + spread + " = " + std::to_string(s.tests()) + " tests), side " + format("%g", s.side_m) +
         " m, rate " + format("%g", s.rate_per_s) + " /s, DF bonds, " + seeds + tension;
}

std::vector<BiaxialTestRequest> sweep_tension_tests(const Sweep& s) {
  auto num = [](double v) { return text::significant(v); };
  std::vector<BiaxialTestRequest> tests;
  // The tension protocol's own defaults for the rest (p = 10 kPa before bonding, 0.05 /s):
  // written out, so that the arguments name the whole test.
  for (const MicroSet& m : s.tension_sets)
    for (std::uint64_t seed : s.seeds)
      tests.push_back({{"tension", "--tan-phi-mu", num(m.tan_phi_mu), "--c-mu-N-per-m", num(m.c_mu_N_per_m), "--p-kPa", "10",
                        "--side-m", num(s.side_m), "--rate-per-s", "0.05", "--seed", std::to_string(seed), "--calibration",
                        "paper"},
                       false,
                       false});
  return tests;
}

namespace {
const std::string kTensionKind = "demla tension record";
TensionResult tension_result(const TensionTestRecord& r, const fs::path& f) {
  return {r.tan_phi_mu, r.c_mu_N_per_m, r.specimen.seed, r.peaked, r.sigma_t_kPa, f.string()};
}
}  // namespace

std::vector<TensionResult> load_tension_results(const std::vector<fs::path>& files) {
  std::vector<TensionResult> out;
  for (const fs::path& f : files)
    out.push_back(tension_result(read_tension_record(record_json::read_file(f, kTensionKind), f.string()), f));
  return out;
}

std::vector<SweepTest> load_sweep_tests(const std::vector<fs::path>& files) {
  std::vector<SweepTest> tests;
  for (const fs::path& f : files) tests.push_back({load_biaxial_record(f), f.string()});
  return tests;
}

SweepResults load_sweep_results(const std::vector<fs::path>& files) {
  SweepResults out;
  for (const fs::path& f : files) {
    const std::string text = record_json::read_file(f, "demla result");
    if (is_tension_record_text(text)) out.tension.push_back(tension_result(read_tension_record(text, f.string()), f));
    else out.tests.push_back({read_biaxial_record(text, f.string()), f.string()});
  }
  return out;
}

// ---- The fit -------------------------------------------------------------------------------

namespace {

// The paper's Table III (paper_values.md): phi_mu (deg) per phi, c_mu (kN) per (c, phi).
constexpr double kTablePhi[] = {15, 22, 33, 42};
constexpr double kTablePhiMu[] = {2.3, 5.7, 11, 17};
constexpr double kTableC[] = {20, 50, 100, 200};
constexpr double kTableCmu_kN[4][4] = {{3.5e-3, 6.6e-3, 9.7e-3, 12e-3},
                                       {8.7e-3, 17e-3, 24e-3, 30e-3},
                                       {17e-3, 33e-3, 49e-3, 60e-3},
                                       {35e-3, 66e-3, 97e-3, 0.12}};

// The friction law through the unbonded sets with an envelope, and the cohesion law through
// the friction sets' slopes: the two rules laws_of_record reapplies to a record.
struct UnbondedEnvelope {
  double tan_phi_mu = 0, c_mu_N_per_m = 0;
  bool ok = false;
  double phi_deg = 0;
};
FrictionLaw friction_law_of(const std::vector<UnbondedEnvelope>& sets) {
  std::vector<double> tans, phis;
  for (const UnbondedEnvelope& s : sets)
    if (s.c_mu_N_per_m == 0.0 && s.ok) {
      tans.push_back(s.tan_phi_mu);
      phis.push_back(s.phi_deg);
    }
  return fit_friction_law(tans, phis);
}
CohesionPoint slope_point(double tan_phi_mu, double slope_Pa_per_N_per_m) { return {tan_phi_mu, 1.0, slope_Pa_per_N_per_m}; }

}  // namespace

CalibrationFit fit_calibration(const std::vector<SweepTest>& tests, const std::string& commit,
                               const std::string& settings, const std::vector<double>& extra_band_phi_deg,
                               const std::vector<TensionResult>& tension) {
  CalibrationFit f;
  // Envelopes per micro set.
  std::map<std::pair<double, double>, std::vector<SweepTest>> by_set;
  for (const SweepTest& p : tests) by_set[{p.record.micro.tan_phi_mu, p.record.micro.c_mu_N_per_m}].push_back(p);
  for (auto& [key, v] : by_set) {
    CalibrationFit::Set s;
    s.tan_phi_mu = key.first;
    s.c_mu_N_per_m = key.second;
    std::sort(v.begin(), v.end(),
              [](const SweepTest& a, const SweepTest& b) { return a.record.micro.p_kPa < b.record.micro.p_kPa; });
    s.tests = v;
    std::vector<FailurePoint> all, qs;
    for (const SweepTest& p : v) {
      const BiaxialRecord::Failure& pk = p.record.failure;
      const bool quasi_static = p.record.quasi_static.passed;
      all.push_back({pk.s_kPa * 1e3, pk.t_kPa * 1e3});
      if (quasi_static) qs.push_back({pk.s_kPa * 1e3, pk.t_kPa * 1e3});
      s.not_quasi_static += quasi_static ? 0 : 1;
      s.peak_at_end += pk.peak_at_end ? 1 : 0;
    }
    s.envelope = fit_envelope(all);
    s.envelope_qs = fit_envelope(qs);
    f.sets.push_back(s);
  }
  std::vector<UnbondedEnvelope> envelopes;
  for (const CalibrationFit::Set& s : f.sets)
    envelopes.push_back({s.tan_phi_mu, s.c_mu_N_per_m, s.envelope.status == FitStatus::ok, s.envelope.phi_deg});
  f.friction = friction_law_of(envelopes);
  // c_lim per friction set (its envelopes in increasing c_mu, the unbonded one first).
  std::map<double, std::vector<EnvelopeAtCohesion>> by_tan;
  for (const CalibrationFit::Set& s : f.sets) by_tan[s.tan_phi_mu].push_back({s.c_mu_N_per_m, s.envelope});
  double bracketed = std::numeric_limits<double>::infinity(), lower = std::numeric_limits<double>::infinity();
  std::vector<FrictionSetCLim> c_lim_sets;  // in increasing tan_phi_mu (std::map order)
  for (auto& [tan, v] : by_tan) {
    CalibrationFit::FrictionSet fs_;
    fs_.tan_phi_mu = tan;
    fs_.c_lim = find_c_lim(v);
    const CLim& cl = fs_.c_lim;
    const bool has_cohesive = v.size() > 1 && cl.status != CLimStatus::bad_reference;
    if (has_cohesive && (cl.status == CLimStatus::ok || cl.status == CLimStatus::none_parallel) &&
        cl.c_lim_Pa < bracketed) {
      bracketed = cl.c_lim_Pa;
      f.c_lim_bracket_Pa = {cl.c_lim_Pa, cl.c_first_nonparallel_Pa};
      f.c_lim_tan_phi_mu = tan;
    }
    if (has_cohesive && cl.status == CLimStatus::all_parallel) lower = std::min(lower, cl.c_lim_Pa);
    // The calibration keeps each set's own c_lim (the maps use the one at the cliff's friction).
    if (has_cohesive) c_lim_sets.push_back({tan, cl.c_lim_Pa, cl.status == CLimStatus::all_parallel});
    f.friction_sets.push_back(fs_);
  }
  f.c_lim_is_lower_bound = !std::isfinite(bracketed);
  f.c_lim_Pa = f.c_lim_is_lower_bound ? (std::isfinite(lower) ? lower : 0.0) : bracketed;
  if (f.c_lim_is_lower_bound) f.c_lim_bracket_Pa = {f.c_lim_Pa, f.c_lim_Pa};
  // Per friction set: the c - c_mu line over the unbonded set and the cohesive sets within its
  // own c_lim; then the power law through the slopes.
  std::vector<CohesionPoint> slopes, pointwise;
  for (CalibrationFit::FrictionSet& fr : f.friction_sets) {
    const bool all_parallel = fr.c_lim.status == CLimStatus::all_parallel;
    std::vector<double> x, y;
    for (CalibrationFit::Set& s : f.sets) {
      if (s.tan_phi_mu != fr.tan_phi_mu || s.envelope.status != FitStatus::ok) continue;
      if (s.c_mu_N_per_m > 0 && !all_parallel && s.envelope.cohesion_Pa > fr.c_lim.c_lim_Pa) continue;
      s.in_cohesion_law = true;
      x.push_back(s.c_mu_N_per_m);
      y.push_back(s.envelope.cohesion_Pa);
      if (s.c_mu_N_per_m > 0 && s.tan_phi_mu > 0 && s.envelope.cohesion_Pa > 0)
        pointwise.push_back({s.tan_phi_mu, s.c_mu_N_per_m, s.envelope.cohesion_Pa});
    }
    const bool has_cohesive = std::any_of(x.begin(), x.end(), [](double c) { return c > 0; });
    if (has_cohesive && x.size() >= 2) {
      fr.c_of_c_mu = fit_line(x, y);
      fr.slope_ok = fr.c_of_c_mu.status == FitStatus::ok && fr.c_of_c_mu.slope > 0 && fr.tan_phi_mu > 0;
      if (fr.slope_ok) slopes.push_back(slope_point(fr.tan_phi_mu, fr.c_of_c_mu.slope));
    }
  }
  f.cohesion = fit_cohesion_law(slopes);
  f.cohesion_pointwise = fit_cohesion_law(pointwise);
  f.cohesion_fitted = f.cohesion.status == FitStatus::ok;
  double tan_max = 0;
  for (const CalibrationFit::Set& s : f.sets) tan_max = std::max(tan_max, s.tan_phi_mu);
  f.calibration = make_calibration(f.friction, f.cohesion, f.c_lim_Pa, f.c_lim_bracket_Pa, tan_max, commit, settings);
  f.calibration.c_lim_by_friction = c_lim_sets;
  // Table III: our (phi_mu, c_mu) for the paper's targets beside the paper's.
  const Calibration paper = paper_calibration();
  for (int ic = 0; ic < 4; ++ic)
    for (int ip = 0; ip < 4; ++ip) {
      CalibrationFit::TableRow r;
      r.phi_deg = kTablePhi[ip];
      r.c_kPa = kTableC[ic];
      r.ours = micro_from_macro(f.calibration, r.phi_deg, r.c_kPa * 1e3);
      const double phi_mu = (r.phi_deg - f.calibration.K1_deg) / f.calibration.K2;
      if (f.cohesion_fitted && phi_mu > 0 && phi_mu < 90)
        r.ours_extrapolated_c_mu_N_per_m = r.c_kPa * 1e3 * std::pow(std::tan(phi_mu * std::numbers::pi / 180.0),
                                                               f.calibration.K4) / f.calibration.K3_per_m;
      r.paper_law = micro_from_macro(paper, r.phi_deg, r.c_kPa * 1e3);
      r.paper_phi_mu_deg = kTablePhiMu[ip];
      r.paper_c_mu_N_per_m = kTableCmu_kN[ic][ip] * 1e3;
      f.table_iii.push_back(r);
    }
  f.band_phi_deg.assign(std::begin(kTablePhi), std::end(kTablePhi));
  f.band_phi_deg.insert(f.band_phi_deg.end(), extra_band_phi_deg.begin(), extra_band_phi_deg.end());
  // The laws of each specimen alone, when there are two or more, each on the tests (micro
  // set and pressure) that every specimen has: one design for all, so that their spread is the
  // packing's, not a mix of designs.
  std::map<std::uint64_t, std::vector<SweepTest>> by_seed;
  for (const SweepTest& t : tests) by_seed[t.record.specimen.seed].push_back(t);
  if (by_seed.size() >= 2) {
    using Key = std::tuple<double, double, double>;  // tan_phi_mu, c_mu, p
    auto key = [](const SweepTest& t) {
      return Key{t.record.micro.tan_phi_mu, t.record.micro.c_mu_N_per_m, t.record.micro.p_kPa};
    };
    std::map<Key, std::size_t> specimens_with;
    for (const auto& [seed, own] : by_seed) {
      std::set<Key> keys;
      for (const SweepTest& t : own) keys.insert(key(t));
      for (const Key& k : keys) ++specimens_with[k];
    }
    for (const auto& [seed, own] : by_seed) {
      std::vector<SweepTest> shared;
      for (const SweepTest& t : own)
        if (specimens_with[key(t)] == by_seed.size()) shared.push_back(t);
      const CalibrationFit one = fit_calibration(shared, commit, settings);
      f.specimens.push_back({seed, one.friction, one.cohesion});
    }
  }
  // T / c of each tension test over this fit's own laws, and its law.
  std::vector<TensionPoint> tension_points;
  for (const TensionResult& t : tension) {
    CalibrationFit::TensionTest e{t, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
    const MacroParameters m = macro_from_micro(f.calibration, t.tan_phi_mu, t.c_mu_N_per_m);
    if (f.cohesion_fitted && m.status == MapStatus::ok && m.cohesion_Pa > 0.0) {
      e.c_Pa = m.cohesion_Pa;
      e.tension_over_cohesion = t.sigma_t_kPa * 1e3 / m.cohesion_Pa;
      if (t.peaked) tension_points.push_back({t.tan_phi_mu, t.c_mu_N_per_m, e.tension_over_cohesion});
    }
    f.tension_tests.push_back(e);
  }
  if (!tension.empty()) {
    f.tension = fit_tension_law(tension_points);
    if (f.tension.status == FitStatus::ok) {
      f.calibration.tension_A = f.tension.A;
      f.calibration.tension_B = f.tension.B;
    }
  }
  return f;
}

LawBand specimen_band(const std::vector<double>& v, double level) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::size_t n = v.size();
  if (n < 2) return {nan, nan, nan};
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(n);
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  const double half = student_t_quantile(level, static_cast<int>(n) - 1) * std::sqrt(ss / static_cast<double>(n - 1)) /
                      std::sqrt(static_cast<double>(n));
  return {mean, mean - half, mean + half};
}

// Each specimen's laws in the record's form: a law not fitted has null constants and its message.
std::vector<CalibrationRecord::SpecimenLaw> specimen_law_records(const CalibrationFit& f) {
  std::vector<CalibrationRecord::SpecimenLaw> out;
  for (const CalibrationFit::SpecimenLaws& sp : f.specimens) {
    CalibrationRecord::SpecimenLaw l;
    l.seed = static_cast<std::int64_t>(sp.seed);
    if (sp.friction.status == FitStatus::ok) {
      l.K1_deg = sp.friction.K1_deg;
      l.K2 = sp.friction.K2;
    } else {
      l.friction_message = sp.friction.message.empty() ? to_string(sp.friction.status) : sp.friction.message;
    }
    if (sp.cohesion.status == FitStatus::ok) {
      l.K3_per_m = sp.cohesion.K3_per_m;
      l.K4 = sp.cohesion.K4;
    } else {
      l.cohesion_message = sp.cohesion.message.empty() ? to_string(sp.cohesion.status) : sp.cohesion.message;
    }
    out.push_back(l);
  }
  return out;
}

SpecimenSpread specimen_spread(const std::vector<CalibrationRecord::SpecimenLaw>& laws, double tan_phi_mu, double level) {
  std::vector<double> phis, cs;
  for (const CalibrationRecord::SpecimenLaw& l : laws) {
    if (l.K1_deg && l.K2) phis.push_back(*l.K1_deg + *l.K2 * std::atan(tan_phi_mu) * 180.0 / std::numbers::pi);
    if (l.K3_per_m && l.K4) cs.push_back(*l.K3_per_m / std::pow(tan_phi_mu, *l.K4));
  }
  return {specimen_band(phis, level), specimen_band(cs, level), phis.size(), cs.size()};
}

std::vector<LawBandRow> law_band_rows(const CalibrationFit& f) {
  std::vector<LawBandRow> rows;
  if (f.friction.status != FitStatus::ok) return rows;
  // Each specimen's laws as the record keeps them (null where a law was not fitted).
  const std::vector<CalibrationRecord::SpecimenLaw> specimen_laws = specimen_law_records(f);
  for (double phi : f.band_phi_deg) {
    LawBandRow r;
    r.phi_deg = phi;
    r.tan_phi_mu = std::tan((phi - f.friction.K1_deg) / f.friction.K2 * std::numbers::pi / 180.0);
    r.phi = friction_law_band(f.friction, r.tan_phi_mu);
    r.c_per_c_mu = cohesion_law_band(f.cohesion, r.tan_phi_mu);
    r.tension_over_cohesion = tension_law_band(f.tension, r.tan_phi_mu);
    const SpecimenSpread sp = specimen_spread(specimen_laws, r.tan_phi_mu, f.friction.line.level);
    r.phi_specimens = sp.phi_deg;
    r.c_per_c_mu_specimens = sp.c_per_c_mu;
    r.phi_specimens_n = sp.phi_n;
    r.c_per_c_mu_specimens_n = sp.c_per_c_mu_n;
    rows.push_back(r);
  }
  return rows;
}

CalibrationRecord calibration_record(const CalibrationFit& f, const Sweep* sweep, const JobsSummary* jobs) {
  using R = CalibrationRecord;
  R r;
  for (const CalibrationFit::Set& s : f.sets) {
    R::Set o;
    o.tan_phi_mu = s.tan_phi_mu;
    o.c_mu_N_per_m = s.c_mu_N_per_m;
    o.envelope_status = to_string(s.envelope.status);
    o.phi_deg = s.envelope.phi_deg;
    o.phi_ci_deg = s.envelope.phi_ci_deg;
    o.c_kPa = s.envelope.cohesion_Pa / 1e3;
    o.c_ci_kPa = {s.envelope.cohesion_ci_Pa.lo / 1e3, s.envelope.cohesion_ci_Pa.hi / 1e3};
    o.not_quasi_static = s.not_quasi_static;
    o.peak_at_end = s.peak_at_end;
    if (s.envelope_qs.status == FitStatus::ok) {
      o.phi_qs_deg = s.envelope_qs.phi_deg;
      o.c_qs_kPa = s.envelope_qs.cohesion_Pa / 1e3;
    }
    o.in_cohesion_law = s.in_cohesion_law;
    for (const SweepTest& t : s.tests) {
      const BiaxialRecord& b = t.record;
      o.failure_points.push_back({b.micro.p_kPa, b.failure.s_kPa, b.failure.t_kPa, b.failure.phi_deg,
                                  b.failure.peak_at_end, b.quasi_static.passed, b.quasi_static.inertial_number_max,
                                  b.specimen.discs, b.wall_time_s});
    }
    r.tests += s.tests.size();
    r.tests_not_quasi_static += s.not_quasi_static;
    r.tests_peak_at_end += s.peak_at_end;
    r.sets.push_back(std::move(o));
  }
  for (const CalibrationFit::FrictionSet& fr : f.friction_sets) {
    R::FrictionSet o{fr.tan_phi_mu, to_string(fr.c_lim.status), fr.c_lim.c_lim_Pa / 1e3,
                     fr.c_lim.c_first_nonparallel_Pa / 1e3, fr.c_lim.z, std::nullopt};
    if (fr.slope_ok)
      o.slope = R::Slope{fr.c_of_c_mu.slope, fr.c_of_c_mu.slope_ci, fr.c_of_c_mu.intercept / 1e3, fr.c_of_c_mu.n};
    r.friction_sets.push_back(o);
  }
  for (const CalibrationFit::TableRow& t : f.table_iii) {
    R::TableRow o{t.phi_deg, t.c_kPa, to_string(t.ours.status), t.ours.phi_mu_deg, t.ours.tan_phi_mu,
                  std::nullopt, std::nullopt, t.paper_phi_mu_deg, t.paper_c_mu_N_per_m, t.paper_law.phi_mu_deg,
                  t.paper_law.c_mu_N_per_m};
    if (t.ours.status == MapStatus::ok) o.c_mu_N_per_m = t.ours.c_mu_N_per_m;
    if (f.cohesion_fitted) o.c_mu_extrapolated_N_per_m = t.ours_extrapolated_c_mu_N_per_m;
    r.table_iii.push_back(o);
  }
  for (const LawBandRow& b : law_band_rows(f)) {
    const double v = b.c_per_c_mu.value;
    r.law_bands.push_back({b.phi_deg, b.tan_phi_mu, {b.phi.lo, b.phi.hi}, v, {b.c_per_c_mu.lo, b.c_per_c_mu.hi},
                           {b.c_per_c_mu.lo / v - 1.0, b.c_per_c_mu.hi / v - 1.0}});
  }
  const Calibration& c = f.calibration;
  r.K1_deg = c.K1_deg;
  r.K1_ci_deg = c.K1_ci_deg;
  r.K2 = c.K2;
  r.K2_ci = c.K2_ci;
  if (f.cohesion_fitted) {
    r.K3_per_m2 = c.K3_per_m;
    r.K3_ci_per_m2 = c.K3_ci_per_m;
    r.K4 = c.K4;
    r.K4_ci = c.K4_ci;
  }
  r.c_lim_kPa = c.c_lim_Pa / 1e3;
  r.c_lim_bracket_kPa = {c.c_lim_bracket_Pa.lo / 1e3, c.c_lim_bracket_Pa.hi / 1e3};
  if (!f.c_lim_is_lower_bound) r.c_lim_tan_phi_mu = f.c_lim_tan_phi_mu;
  r.c_lim_is_lower_bound = f.c_lim_is_lower_bound;
  r.tan_phi_mu_max = c.tan_phi_mu_max;
  r.friction_law_status = to_string(f.friction.status);
  r.cohesion_law_status = to_string(f.cohesion.status);
  r.cohesion_law_message = f.cohesion.message;
  const CohesionLaw& pw = f.cohesion_pointwise;
  r.cohesion_law_pointwise.status = to_string(pw.status);
  if (pw.status == FitStatus::ok) {
    r.cohesion_law_pointwise.K3_per_m2 = pw.K3_per_m;
    r.cohesion_law_pointwise.K3_ci_per_m2 = pw.K3_ci_per_m;
    r.cohesion_law_pointwise.K4 = pw.K4;
    r.cohesion_law_pointwise.K4_ci = pw.K4_ci;
    r.cohesion_law_pointwise.points = pw.line.n;
  } else {
    r.cohesion_law_pointwise.message = pw.message;
  }
  for (const CalibrationFit::TensionTest& t : f.tension_tests) {
    R::TensionTest o{t.result.tan_phi_mu, t.result.c_mu_N_per_m, t.result.seed, t.result.peaked, t.result.sigma_t_kPa,
                     std::nullopt, std::nullopt};
    if (std::isfinite(t.c_Pa)) {
      o.c_kPa = t.c_Pa / 1e3;
      o.tension_over_cohesion = t.tension_over_cohesion;
    }
    r.tension_tests.push_back(o);
  }
  r.specimen_laws = specimen_law_records(f);
  if (!f.tension_tests.empty()) {
    R::TensionLaw law{to_string(f.tension.status), f.tension.message, std::nullopt, std::nullopt};
    if (f.tension.status == FitStatus::ok) {
      law.A = f.tension.A;
      law.B = f.tension.B;
      for (const LawBandRow& b : law_band_rows(f))
        r.tension_bands.push_back({b.phi_deg, b.tan_phi_mu, b.tension_over_cohesion.value,
                                   {b.tension_over_cohesion.lo, b.tension_over_cohesion.hi}});
    }
    r.tension_law = law;
  }
  r.commit = c.commit;
  r.settings = c.settings;
  if (sweep) r.sweep = *sweep;
  if (jobs) r.jobs = *jobs;
  return r;
}

RecordLaws laws_of_record(const CalibrationRecord& record) {
  std::vector<UnbondedEnvelope> envelopes;
  for (const CalibrationRecord::Set& s : record.sets)
    envelopes.push_back({s.tan_phi_mu, s.c_mu_N_per_m, s.envelope_status == to_string(FitStatus::ok), s.phi_deg});
  std::vector<CohesionPoint> slopes;
  for (const CalibrationRecord::FrictionSet& fr : record.friction_sets)
    if (fr.slope) slopes.push_back(slope_point(fr.tan_phi_mu, fr.slope->c_slope_Pa_per_N_per_m));
  return {friction_law_of(envelopes), fit_cohesion_law(slopes)};
}

// ---- Output --------------------------------------------------------------------------------

std::string calibration_table_text(const CalibrationFit& f) {
  std::string o;
  o += "demla calibrate: failure envelopes t = s sin(phi) + c cos(phi) per micro set\n"
       "(flags: q = tests not quasi-static, e = peak at the end (t at ed_max); both kept, see phi_qs)\n\n";
  o += format("  %10s  %8s  %6s  %9s  %9s  %5s  %8s  %s\n", "tan_phi_mu", "c_mu(N/m)", "tests", "phi (deg)", "c (kPa)",
           "flags", "phi_qs", "status");
  for (const CalibrationFit::Set& s : f.sets) {
    const std::string flags = format("%zuq%zue", s.not_quasi_static, s.peak_at_end);
    const std::string qs = s.envelope_qs.status == FitStatus::ok ? format("%.2f", s.envelope_qs.phi_deg) : "-";
    o += format("  %10g  %8g  %6zu  %9.3f  %9.3f  %5s  %8s  %s%s\n", s.tan_phi_mu, s.c_mu_N_per_m, s.tests.size(),
             s.envelope.phi_deg, s.envelope.cohesion_Pa / 1e3, flags.c_str(), qs.c_str(), to_string(s.envelope.status),
             s.c_mu_N_per_m > 0 && !s.in_cohesion_law ? " (above its c_lim)" : "");
  }
  o += "\n  per friction set: c_lim (envelopes parallel to the unbonded one, z <= 2), c = c0 + slope c_mu\n";
  for (const CalibrationFit::FrictionSet& fr : f.friction_sets) {
    o += format("  tan %5g: c_lim %-13s %8.2f kPa", fr.tan_phi_mu, to_string(fr.c_lim.status), fr.c_lim.c_lim_Pa / 1e3);
    if (fr.c_lim.status == CLimStatus::ok || fr.c_lim.status == CLimStatus::none_parallel)
      o += format(" (first non-parallel %.2f)", fr.c_lim.c_first_nonparallel_Pa / 1e3);
    if (fr.slope_ok)
      o += format("; slope %.4g Pa per N/m [%.4g, %.4g], c0 %.2f kPa, %zu sets", fr.c_of_c_mu.slope,
               fr.c_of_c_mu.slope_ci.lo, fr.c_of_c_mu.slope_ci.hi, fr.c_of_c_mu.intercept / 1e3, fr.c_of_c_mu.n);
    o += "\n";
  }
  const Calibration& c = f.calibration;
  o += format("\n  phi = K1 + K2 phi_mu: K1 = %.3f deg [%.3f, %.3f], K2 = %.4f [%.4f, %.4f] (%s; paper: 11.2, 1.90)\n",
           c.K1_deg, c.K1_ci_deg.lo, c.K1_ci_deg.hi, c.K2, c.K2_ci.lo, c.K2_ci.hi, to_string(f.friction.status));
  if (f.cohesion_fitted)
    o += format("  c = K3 c_mu / tan(phi_mu)^K4: K3 = %.4g [%.4g, %.4g], K4 = %.4f [%.4f, %.4f] (paper: 775, 0.6)\n",
             c.K3_per_m, c.K3_ci_per_m.lo, c.K3_ci_per_m.hi, c.K4, c.K4_ci.lo, c.K4_ci.hi);
  else
    o += format("  c = K3 c_mu / tan(phi_mu)^K4: not fitted (%s)\n", f.cohesion.message.c_str());
  if (f.cohesion_pointwise.status == FitStatus::ok)
    o += format("  (pointwise fit over the cohesive sets: K3 = %.4g, K4 = %.4f)\n", f.cohesion_pointwise.K3_per_m,
             f.cohesion_pointwise.K4);
  if (f.c_lim_is_lower_bound)
    o += format("  c_lim >= %.3f kPa (paper: 220): no friction set brackets it\n", c.c_lim_Pa / 1e3);
  else
    o += format("  c_lim = %.3f kPa, bracket [%.3f, %.3f], from tan_phi_mu %g (paper: 220)\n", c.c_lim_Pa / 1e3,
             c.c_lim_bracket_Pa.lo / 1e3, c.c_lim_bracket_Pa.hi / 1e3, f.c_lim_tan_phi_mu);
  o += "\n  Table III: (phi_mu deg, c_mu N/m) for target (phi, c); ours | paper's table | paper's laws\n";
  o += format("  %5s %6s  %-26s  %-18s  %s\n", "phi", "c kPa", "ours", "paper (table)", "paper (laws)");
  for (const CalibrationFit::TableRow& r : f.table_iii) {
    const std::string ours =
        r.ours.status == MapStatus::ok
            ? format("%6.2f %8.1f", r.ours.phi_mu_deg, r.ours.c_mu_N_per_m)
            : format("%6.2f (%6.1f) %s", r.ours.phi_mu_deg, r.ours_extrapolated_c_mu_N_per_m,
                  r.ours.status == MapStatus::cohesion_above_c_lim   ? "c>c_lim"
                  : r.ours.status == MapStatus::friction_above_range ? "tan>max"
                                                                     : to_string(r.ours.status));
    o += format("  %5g %6g  %-26s  %6.2f %8.1f     %6.2f %8.1f\n", r.phi_deg, r.c_kPa, ours.c_str(), r.paper_phi_mu_deg,
             r.paper_c_mu_N_per_m, r.paper_law.phi_mu_deg, r.paper_law.c_mu_N_per_m);
  }
  o += "  (values in parentheses: the laws extrapolated past their range, flagged)\n";
  o += format("\n  the laws' %g %% bands at a macro phi (the friction law's tan_phi_mu for it): phi, and c per c_mu\n",
           100.0 * f.friction.line.level);
  o += format("  %6s  %10s  %-18s  %-32s\n", "phi", "tan_phi_mu", "phi band (deg)", "c / c_mu (Pa per N/m) band");
  // A phi below the friction law's K1 needs tan(phi_mu) < 0: said, not printed as NaN.
  const auto outside = [&](const LawBandRow& r) {
    if (r.tan_phi_mu > 0.0) return false;
    o += format("  %6g  below the friction law (phi < K1 = %.2f deg: no micro friction gives it)\n", r.phi_deg, f.friction.K1_deg);
    return true;
  };
  const std::vector<LawBandRow> rows = law_band_rows(f);  // the three tables below read them
  for (const LawBandRow& r : rows) {
    if (outside(r)) continue;
    const double v = r.c_per_c_mu.value;
    o += format("  %6g  %10.4f  [%6.2f, %6.2f]  %7.1f [%7.1f, %7.1f] (%+.1f %%, %+.1f %%)\n", r.phi_deg, r.tan_phi_mu,
             r.phi.lo, r.phi.hi, v, r.c_per_c_mu.lo, r.c_per_c_mu.hi, 100.0 * (r.c_per_c_mu.lo / v - 1.0),
             100.0 * (r.c_per_c_mu.hi / v - 1.0));
  }
  if (!f.specimens.empty()) {
    o += format("\n  each specimen's laws alone (%zu specimens) and their spread at the same tan_phi_mu (mean +- t sd / sqrt n):\n",
                f.specimens.size());
    // A law that was not fitted is named with its fit's message, and left out of its spread.
    for (const CalibrationFit::SpecimenLaws& sp : f.specimens) {
      const std::string fr = sp.friction.status == FitStatus::ok
                                 ? format("phi = %.3f + %.4f phi_mu", sp.friction.K1_deg, sp.friction.K2)
                                 : "no friction law (" + sp.friction.message + ")";
      const std::string co = sp.cohesion.status == FitStatus::ok
                                 ? format("c = %.1f c_mu / tan^%.4f", sp.cohesion.K3_per_m, sp.cohesion.K4)
                                 : "no cohesion law (" + sp.cohesion.message + ")";
      o += format("  seed %llu: %s, %s\n", static_cast<unsigned long long>(sp.seed), fr.c_str(), co.c_str());
    }
    if (!rows.empty())
      o += format("  phi over %zu specimens, c / c_mu over %zu:\n", rows.front().phi_specimens_n,
                  rows.front().c_per_c_mu_specimens_n);
    for (const LawBandRow& r : rows) {
      if (outside(r)) continue;
      const double v = r.c_per_c_mu_specimens.value;
      o += format("  %6g  %10.4f  phi [%6.2f, %6.2f]  c / c_mu %7.1f [%7.1f, %7.1f] (%+.1f %%, %+.1f %%)\n", r.phi_deg,
                  r.tan_phi_mu, r.phi_specimens.lo, r.phi_specimens.hi, v, r.c_per_c_mu_specimens.lo,
                  r.c_per_c_mu_specimens.hi, 100.0 * (r.c_per_c_mu_specimens.lo / v - 1.0),
                  100.0 * (r.c_per_c_mu_specimens.hi / v - 1.0));
    }
  }
  if (!f.tension_tests.empty()) {
    o += "\n  direct tension tests: T / c = sigma_t over the laws' c of the same micro set\n";
    o += format("  %10s  %9s  %4s  %6s  %12s  %8s  %7s\n", "tan_phi_mu", "c_mu(N/m)", "seed", "peaked", "sigma_t(kPa)",
                "c (kPa)", "T / c");
    for (const CalibrationFit::TensionTest& t : f.tension_tests)
      o += format("  %10g  %9g  %4lld  %6s  %12.2f  %8.2f  %7.4f\n", t.result.tan_phi_mu, t.result.c_mu_N_per_m,
                  static_cast<long long>(t.result.seed), t.result.peaked ? "yes" : "no", t.result.sigma_t_kPa, t.c_Pa / 1e3,
                  t.tension_over_cohesion);
    if (f.tension.status == FitStatus::ok) {
      o += format("  T / c = %.4f tan(phi_mu)^%.4f (%zu tests); at a macro phi, with its %g %% band:\n", f.tension.A,
                  f.tension.B, f.tension.line.n, 100.0 * f.tension.line.level);
      for (const LawBandRow& r : rows)
        if (!outside(r))
          o += format("  %6g  %10.4f  T / c = %.4f [%.4f, %.4f]\n", r.phi_deg, r.tan_phi_mu, r.tension_over_cohesion.value,
                    r.tension_over_cohesion.lo, r.tension_over_cohesion.hi);
    } else {
      o += "  no T / c law: " + f.tension.message + "\n";
    }
  }
  return o;
}

namespace {

constexpr const char* kOutFiles[] = {
    "calibration.json", "calibration.txt", "points.csv", "table_iii.csv", "envelopes.dat", "phi_law.dat",
    "phi_band.dat", "c_law.dat", "c_slope.dat",
    "calibration_envelopes.gp", "calibration_envelopes_render.gp", "calibration_envelopes.png", "calibration_envelopes.svg",
    "calibration_phi.gp", "calibration_phi_render.gp", "calibration_phi.png", "calibration_phi.svg",
    "calibration_c.gp", "calibration_c_render.gp", "calibration_c.png", "calibration_c.svg",
    "calibration_slope.gp", "calibration_slope_render.gp", "calibration_slope.png", "calibration_slope.svg",
    // names of earlier versions
    "calibration.gp", "calibration_render.gp", "calibration.png", "calibration.svg", "gnuplot.log"};

std::string calibration_file_text(const Calibration& c, const std::string& how,
                                  const std::string& what = "the laws the cliff uses to map (phi, c) to (phi_mu, c_mu)") {
  return "# demla calibration (" + how + "): " + what + "\n" + to_text(c);
}

// dir/NAME.gp (the plot commands: `body`, which may use multiplot) and dir/NAME_render.gp
// (renders it to NAME.png and NAME.svg of width x height pixels).
std::string write_figure_scripts(const fs::path& dir, const std::string& name, const std::string& body, int width,
                                 int height) {
  std::ofstream gp(dir / (name + ".gp"));
  gp << "# demla: figure " << name << ". Run here: gnuplot " << name << "_render.gp\n" << body;
  std::ofstream render(dir / (name + "_render.gp"));
  render << "set terminal pngcairo size " << width << ',' << height << " font 'sans,10' noenhanced\n"
         << "set output '" << name << ".png'\nload '" << name << ".gp'\n"
         << "set terminal svg size " << width << ',' << height << " noenhanced\nset output '" << name
         << ".svg'\nload '" << name << ".gp'\nset output\n";
  return name;
}

std::vector<std::string> write_figures(const fs::path& dir, const CalibrationFit& f) {
  std::vector<std::string> figures;
  const double deg = 180.0 / std::numbers::pi;
  const Calibration& c = f.calibration;
  // (1) Envelopes in the s-t plane, one panel per friction set (paper figure 15): points per
  // c_mu (filled), flagged tests ringed, fitted lines.
  {
    std::ofstream dat(dir / "envelopes.dat");
    dat << "# per micro set (one index each, in the order of the sets): s_kPa t_kPa quasi_static peak_at_end\n";
    for (const CalibrationFit::Set& s : f.sets) {
      dat << "# tan_phi_mu " << s.tan_phi_mu << " c_mu " << s.c_mu_N_per_m << "\n";
      for (const SweepTest& t : s.tests)
        dat << t.record.failure.s_kPa << ' ' << t.record.failure.t_kPa << ' ' << (t.record.quasi_static.passed ? 1 : 0)
            << ' ' << (t.record.failure.peak_at_end ? 1 : 0) << '\n';
      dat << "\n\n";
    }
    std::ostringstream gp;
    const std::size_t nf = f.friction_sets.size();
    const std::size_t cols = nf <= 2 ? nf : (nf <= 4 ? 2 : 3), rows = (nf + cols - 1) / std::max<std::size_t>(cols, 1);
    gp << "set multiplot layout " << rows << "," << cols
       << " title 'failure envelopes t = s sin(phi) + c cos(phi); ringed: not quasi-static, boxed: peak at end'\n"
       << "set xlabel 's (kPa)'\nset ylabel 't (kPa)'\nset key top left font ',8'\nset xrange [0:*]\nset yrange [0:*]\n";
    for (const CalibrationFit::FrictionSet& fr : f.friction_sets) {
      gp << "set title 'tan(phi_mu) = " << fr.tan_phi_mu << "'\nplot ";
      bool first = true;
      int colour = 0;
      for (std::size_t i = 0; i < f.sets.size(); ++i) {
        const CalibrationFit::Set& s = f.sets[i];
        if (s.tan_phi_mu != fr.tan_phi_mu) continue;
        ++colour;
        if (!first) gp << ", ";
        first = false;
        gp << "'envelopes.dat' index " << i << " using 1:2 with points pt 7 lc " << colour << " title 'c_mu "
           << s.c_mu_N_per_m << " N/m'";
        gp << ", '' index " << i << " using 1:($3 == 0 ? $2 : 1/0) with points pt 6 ps 2 lc 'black' notitle";
        gp << ", '' index " << i << " using 1:($4 == 1 ? $2 : 1/0) with points pt 4 ps 2 lc 'black' notitle";
        if (s.envelope.status == FitStatus::ok)
          gp << ", " << s.envelope.line.slope << " * x + " << s.envelope.line.intercept / 1e3 << " with lines lc "
             << colour << " notitle";
      }
      gp << "\n";
    }
    gp << "unset multiplot\n";
    figures.push_back(write_figure_scripts(dir, "calibration_envelopes", gp.str(), 1200, static_cast<int>(420 * rows)));
  }
  // (2) phi against phi_mu: the unbonded envelopes' phi with their intervals, our law with its
  // 95 % confidence band (of the line), the paper's law dashed (paper figure 8b).
  {
    std::ofstream laws(dir / "phi_law.dat");
    laws << "# phi_mu_deg phi_deg phi_ci_lo phi_ci_hi (unbonded envelopes)\n";
    double xmax = 0;
    for (const CalibrationFit::Set& s : f.sets)
      if (s.c_mu_N_per_m == 0.0 && s.envelope.status == FitStatus::ok) {
        const double x = std::atan(s.tan_phi_mu) * deg;
        xmax = std::max(xmax, x);
        laws << x << ' ' << s.envelope.phi_deg << ' ' << s.envelope.phi_ci_deg.lo << ' ' << s.envelope.phi_ci_deg.hi << '\n';
      }
    std::ofstream band(dir / "phi_band.dat");
    band << "# phi_mu_deg band_lo band_hi: 95 % confidence band of K1 + K2 phi_mu\n";
    if (f.friction.status == FitStatus::ok)
      for (int k = 0; k <= 50; ++k) {
        const double x = (xmax + 2.0) * k / 50.0;
        const LawBand b = friction_law_band(f.friction, std::tan(x / deg));
        // (no degree of freedom: the band is the whole plane; drawn as the line)
        band << x << ' ' << (std::isfinite(b.lo) ? b.lo : b.value) << ' ' << (std::isfinite(b.hi) ? b.hi : b.value) << '\n';
      }
    std::ostringstream gp;
    gp << "set xlabel 'phi_mu (deg)'\nset ylabel 'phi (deg)'\nset key top left\nset xrange [0:" << xmax + 2.0
       << "]\nset title sprintf('friction law: phi = %.2f + %.3f phi_mu (ours), 11.2 + 1.90 phi_mu (paper)', "
       << c.K1_deg << ", " << c.K2 << ")\n"
       << "plot 'phi_band.dat' using 1:2:3 with filledcurves fs transparent solid 0.25 lc 2 title '95 % band of the fit', "
       << "'phi_law.dat' using 1:2:3:4 with yerrorbars pt 7 lc 1 title 'DEM (unbonded envelopes, 95 % intervals)', "
       << c.K1_deg << " + " << c.K2 << " * x with lines lc 2 title 'fit', "
       << "11.2 + 1.90 * x with lines dt 2 lc 'black' title 'paper'\n";
    figures.push_back(write_figure_scripts(dir, "calibration_phi", gp.str(), 800, 600));
  }
  // (3) c against c_mu per friction set with the per-set lines and c_lim (paper figure 16a);
  // (4) the slopes against tan(phi_mu) with the power laws (paper figure 16b).
  {
    std::ofstream dat(dir / "c_law.dat");
    dat << "# per friction set (one index each): c_mu_N_per_m c_kPa c_ci_lo c_ci_hi in_law\n";
    double cmax = 0;
    for (const CalibrationFit::FrictionSet& fr : f.friction_sets) {
      dat << "# tan_phi_mu " << fr.tan_phi_mu << "\n";
      for (const CalibrationFit::Set& s : f.sets)
        if (s.tan_phi_mu == fr.tan_phi_mu && s.envelope.status == FitStatus::ok) {
          dat << s.c_mu_N_per_m << ' ' << s.envelope.cohesion_Pa / 1e3 << ' ' << s.envelope.cohesion_ci_Pa.lo / 1e3 << ' '
              << s.envelope.cohesion_ci_Pa.hi / 1e3 << ' ' << (s.in_cohesion_law ? 1 : 0) << '\n';
          cmax = std::max(cmax, s.c_mu_N_per_m);
        }
      dat << "\n\n";
    }
    std::ostringstream gp;
    gp << "set xlabel 'c_mu (N per m)'\nset ylabel 'c (kPa)'\nset key top left\nset xrange [0:" << cmax * 1.05
       << "]\nset title sprintf('cohesion against contact cohesion (open: above that set''s c_lim); "
          "dashed: c_lim = %.1f kPa', "
       << c.c_lim_Pa / 1e3 << ")\nplot ";
    for (std::size_t i = 0; i < f.friction_sets.size(); ++i) {
      const CalibrationFit::FrictionSet& fr = f.friction_sets[i];
      if (i) gp << ", ";
      gp << "'c_law.dat' index " << i << " using 1:($5 == 1 ? $2 : 1/0):3:4 with yerrorbars pt 7 lc " << i + 1
         << " title 'tan(phi_mu) = " << fr.tan_phi_mu << "', '' index " << i
         << " using 1:($5 == 0 ? $2 : 1/0) with points pt 6 ps 1.5 lc " << i + 1 << " notitle";
      if (fr.slope_ok) {
        // The line over the c_mu range it was fitted on.
        double xmax = 0;
        for (const CalibrationFit::Set& s : f.sets)
          if (s.tan_phi_mu == fr.tan_phi_mu && s.in_cohesion_law) xmax = std::max(xmax, s.c_mu_N_per_m);
        gp << ", (x <= " << xmax << " ? " << fr.c_of_c_mu.intercept / 1e3 << " + " << fr.c_of_c_mu.slope / 1e3
           << " * x : 1/0) with lines lc " << i + 1 << " notitle";
      }
    }
    gp << ", " << c.c_lim_Pa / 1e3 << " with lines dt 2 lc 'black' title 'c_lim'\n";
    figures.push_back(write_figure_scripts(dir, "calibration_c", gp.str(), 900, 600));

    std::ofstream sl(dir / "c_slope.dat");
    sl << "# tan_phi_mu slope_Pa_per_N_per_m ci_lo ci_hi (of c - c_mu per friction set)\n";
    for (const CalibrationFit::FrictionSet& fr : f.friction_sets)
      if (fr.slope_ok)
        sl << fr.tan_phi_mu << ' ' << fr.c_of_c_mu.slope << ' '
           << (std::isfinite(fr.c_of_c_mu.slope_ci.lo) ? fr.c_of_c_mu.slope_ci.lo : fr.c_of_c_mu.slope) << ' '
           << (std::isfinite(fr.c_of_c_mu.slope_ci.hi) ? fr.c_of_c_mu.slope_ci.hi : fr.c_of_c_mu.slope) << '\n';
    std::ostringstream g2;
    g2 << "set xlabel 'tan(phi_mu)'\nset ylabel 'slope of c - c_mu (Pa per N/m = the paper''s kPa/kN)'\n"
       << "set key top right\nset logscale xy\nset xrange [0.03:" << std::max(0.5, c.tan_phi_mu_max + 0.1)
       << "]\nset samples 200\n"
       << "set title 'slope of the c - c_mu lines against tan(phi_mu) (log-log): power laws K3 / tan^K4'\nplot "
       << "'c_slope.dat' using 1:2:3:4 with yerrorbars pt 7 lc 1 title 'DEM (95 % intervals)'";
    if (f.cohesion_fitted)
      g2 << ", " << c.K3_per_m << " / x**" << c.K4 << " with lines lc 2 title sprintf('ours: %.0f / tan^%.2f', "
         << c.K3_per_m << ", " << c.K4 << ")";
    g2 << ", 775 / x**0.6 with lines dt 2 lc 'black' title 'paper: 775 / tan^0.6'\n";
    figures.push_back(write_figure_scripts(dir, "calibration_slope", g2.str(), 800, 600));
  }
  return figures;
}

}  // namespace

std::span<const char* const> calibration_output_files() { return kOutFiles; }

std::vector<std::string> write_calibration_outputs(const fs::path& dir, const CalibrationFit& f,
                                                   const std::string& record_text) {
  fs::create_directories(dir);
  std::ofstream(dir / "calibration.json") << record_text;
  std::ofstream(dir / "calibration.txt") << calibration_file_text(f.calibration, "demla calibrate");
  {
    std::ofstream out(dir / "points.csv");
    out << "tan_phi_mu,c_mu_N_per_m,p_kPa,s_kPa,t_kPa,phi_deg,peak_at_end,quasi_static\n";
    for (const CalibrationFit::Set& s : f.sets)
      for (const SweepTest& t : s.tests) {
        const BiaxialRecord& p = t.record;
        out << p.micro.tan_phi_mu << ',' << p.micro.c_mu_N_per_m << ',' << p.micro.p_kPa << ',' << p.failure.s_kPa << ','
            << p.failure.t_kPa << ',' << p.failure.phi_deg << ',' << p.failure.peak_at_end << ','
            << p.quasi_static.passed << '\n';
      }
  }
  {
    std::ofstream out(dir / "table_iii.csv");
    out << "phi_deg,c_kPa,status,phi_mu_deg,tan_phi_mu,c_mu_N_per_m,c_mu_extrapolated_N_per_m,paper_phi_mu_deg,"
           "paper_c_mu_N_per_m,paper_law_phi_mu_deg,paper_law_c_mu_N_per_m\n";
    for (const CalibrationFit::TableRow& r : f.table_iii)
      out << r.phi_deg << ',' << r.c_kPa << ',' << to_string(r.ours.status) << ',' << r.ours.phi_mu_deg << ','
          << r.ours.tan_phi_mu << ',' << (r.ours.status == MapStatus::ok ? format("%g", r.ours.c_mu_N_per_m) : "") << ','
          << r.ours_extrapolated_c_mu_N_per_m << ',' << r.paper_phi_mu_deg << ',' << r.paper_c_mu_N_per_m << ','
          << r.paper_law.phi_mu_deg << ',' << r.paper_law.c_mu_N_per_m << '\n';
  }
  return write_figures(dir, f);
}

void write_calibration_data(const fs::path& dir, const CalibrationFit& f, const std::string& record_text,
                            const std::string& stem) {
  fs::create_directories(dir);
  const bool fine = stem != "demla";
  const std::string how = "written by `demla calibrate " + std::string(fine ? "--sweep fine " : "") + "--write-data " +
                          dir.string() + "` from the " + (fine ? "fine" : "full") +
                          " sweep; regenerate with that command (README, Calibration sweep)";
  write_text_atomically(dir / (stem + ".txt"),
                        fine ? calibration_file_text(f.calibration, how,
                                                     "the laws near the cliff's friction (tan(phi_mu) 0.25-0.35) that "
                                                     "demla compare --calibration judges the runs with")
                             : calibration_file_text(f.calibration, how));
  write_text_atomically(dir / (stem + ".json"), record_text);
}

}  // namespace demla::dem::calibration
