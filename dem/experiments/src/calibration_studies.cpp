#include "demla/experiments/calibration_studies.hpp"
#include "demla/text/number.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "demla/text/format.hpp"

namespace demla::dem::calibration {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using text::format;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- The tests of a study ------------------------------------------------------------------

const std::vector<std::string> kStudies = {"stiffness", "kp", "bond-models", "rotation", "rate", "size",
                                           "friction-stiffness"};

}  // namespace

// The studies. Rates: the inertial number I = ed_rate d sqrt(rho / p) does not depend on k,
// so a stiffer contact needs no slower loading, only more steps (dt ~ 1/sqrt(k)); at p = 500
// kPa 0.2 /s keeps the test quasi-static on the paper's specimen, at p = 50-100 kPa I is
// sqrt(5-10) times larger for the same rate, hence 0.1 /s there (the rate study,
// docs/measurements/calibration.md).

Study make_study(const StudySettings& o) {
  Study s;
  s.name = o.name;
  const double side = o.side_m > 0 ? o.side_m : 0.2;
  auto base = [&](double rate, double ed_max) {
    StudyTest t;
    t.side_m = side;
    t.rate_per_s = o.rate_per_s > 0 ? o.rate_per_s : rate;
    t.ed_max = o.ed_max > 0 ? o.ed_max : ed_max;
    return t;
  };
  if (o.name == "stiffness") {
    s.title = "contact stiffness (Table I, figure 5): p = 500 kPa, tan(phi_mu) = 0.2, unbonded";
    for (double k : {5e3, 5e4, 5e5, 5e6}) {
      StudyTest t = base(0.2, 0.1);
      t.k_kN_per_m = k;
      t.label = "k=" + format("%g", k);
      s.tests.push_back(t);
    }
    s.note = "rate " + format("%g", s.tests[0].rate_per_s) +
             " /s for every k: I does not depend on k; dt ~ 1/sqrt(k), so each decade of k costs sqrt(10) = 3.2x the "
             "steps";
  } else if (o.name == "kp") {
    s.title = "K/p similarity (figure 6): tan(phi_mu) = 0.2, unbonded; pairs of equal k/p";
    for (auto [k, p] : {std::pair{5e5, 500.0}, {5e4, 50.0}, {5e4, 500.0}, {5e3, 50.0}}) {
      StudyTest t = base(0.1, 0.1);
      t.k_kN_per_m = k;
      t.p_kPa = p;
      t.label = format("k=%g,p=%g", k, p);
      s.tests.push_back(t);
    }
    s.note = "rate " + format("%g", s.tests[0].rate_per_s) + " /s for all (p = 50 kPa needs it)";
  } else if (o.name == "bond-models") {
    s.title = "bond models (figures 11, 12): c_mu = 100 N, p = 500 kPa, tan(phi_mu) = 0.2";
    for (const char* m : {"DD", "DF", "FF", "none"}) {
      StudyTest t = base(0.2, 0.08);
      t.bond_model = m;
      t.c_mu_N_per_m = std::string(m) == "none" ? 0.0 : 100.0;
      // DF's specimen draws figure 11; DD's bond fabric gives the fixed-network estimate.
      t.snapshot = std::string(m) == "DF" || std::string(m) == "DD";
      t.label = std::string(m) == "none" ? "UN" : m;
      s.tests.push_back(t);
    }
    s.note = "rate " + format("%g", s.tests[0].rate_per_s) + " /s; the DF test also writes the specimen at its peak";
  } else if (o.name == "rotation") {
    s.title = "free against locked rotation: unbonded, tan(phi_mu) 0-0.8, p = 100 and 500 kPa";
    for (double p : {100.0, 500.0})
      for (double tan : {0.0, 0.1, 0.2, 0.4, 0.8})
        for (bool free : {false, true}) {
          StudyTest t = base(0.1, 0.1);
          t.tan_phi_mu = tan;
          // Frictionless: no tangential force, no torque, so free rotation is locked rotation
          // but for the time step, whose critical value is smaller with free rotation (step
          // .hpp); one dt for both (below both critical ones) makes them comparable bit for bit.
          if (tan == 0.0) t.dt_s = 1e-6;
          t.p_kPa = p;
          t.free_rotation = free;
          t.label = format("tan=%g,p=%g,%s", tan, p, free ? "free" : "locked");
          s.tests.push_back(t);
        }
    // The frictionless assembly rearranges in bursts: at 0.1 /s its mean unbalanced-force ratio
    // is above the 1e-2 limit. Two variants of the locked frictionless test at p = 100 kPa say
    // what passes: 4x slower loading, and 6x the local damping.
    StudyTest slow = s.tests[0], damped = s.tests[0];
    slow.rate_per_s /= 4.0;
    slow.ed_max /= 2.0;  // the frictionless plateau is reached by then; halves the cost
    slow.dt_s = 0.0;
    slow.extra = true;
    slow.label = format("tan=0,p=100,locked,rate=%g,ed_max=%g", slow.rate_per_s, slow.ed_max);
    damped.damping = 0.3;
    damped.dt_s = 0.0;
    damped.extra = true;
    damped.label = "tan=0,p=100,locked,damping=0.3";
    s.tests.push_back(slow);
    s.tests.push_back(damped);
    s.note = "rate " + format("%g", s.tests[0].rate_per_s) + " /s; the frictionless pairs with dt = 1e-6 s for both";
  } else if (o.name == "rate") {
    s.title = "loading rate: r, r/2, r/4 on three micro sets";
    struct Set { double tan, c, p; };
    for (const Set& m : {Set{0.2, 0.0, 500.0}, Set{0.5, 0.0, 100.0}, Set{0.2, 50.0, 500.0}}) {
      const double r = base(0.2, 0.1).rate_per_s;
      for (double f : {1.0, 0.5, 0.25}) {
        StudyTest t = base(0.2, 0.1);
        t.tan_phi_mu = m.tan;
        t.c_mu_N_per_m = m.c;
        t.bond_model = m.c > 0 ? "DF" : "none";
        t.p_kPa = m.p;
        t.rate_per_s = r * f;
        t.label = format("tan=%g,c=%g,p=%g,rate=%g", m.tan, m.c, m.p, t.rate_per_s);
        s.tests.push_back(t);
      }
    }
    s.note = "r = " + format("%g", s.tests[0].rate_per_s) + " /s";
  } else if (o.name == "size") {
    s.title = "specimen size: side L and 2L (4x the discs), seeds 1-4; tan(phi_mu) = 0.2, p = 500 kPa, unbonded";
    for (double f : {1.0, 2.0})
      for (int seed = 1; seed <= 4; ++seed) {
        StudyTest t = base(0.2, 0.1);
        t.side_m = side * f;
        t.seed = seed;
        t.label = format("side=%g,seed=%d", t.side_m, seed);
        s.tests.push_back(t);
      }
    s.note = "rate " + format("%g", s.tests[0].rate_per_s) + " /s (a strain rate: the same I for both sizes)";
  } else if (o.name == "friction-stiffness") {
    // The calibration sweep's unbonded friction sets (tan 0.04-0.4) on three of its pressures,
    // at its rate (0.2 /s, converged), at three contact stiffnesses: Table I's 5e4 (ours and
    // the paper's choice), 5e5 (where our max overlap at p = 500 kPa, 1/45, is nearest the
    // paper's 1/35 at 5e4) and 5e6. Order: k outer, then tan, then p (the envelope's points).
    s.title = "the friction law at three contact stiffnesses: unbonded, tan(phi_mu) 0.04-0.4, p = 100-500 kPa";
    for (double k : {5e4, 5e5, 5e6})
      for (double tan : {0.04, 0.1, 0.2, 0.3, 0.4})
        for (double p : {100.0, 300.0, 500.0}) {
          StudyTest t = base(0.2, 0.1);
          t.k_kN_per_m = k;
          t.tan_phi_mu = tan;
          t.p_kPa = p;
          t.label = format("k=%g,tan=%g,p=%g", k, tan, p);
          s.tests.push_back(t);
        }
    s.note = "rate " + format("%g", s.tests[0].rate_per_s) +
             " /s for every k (I does not depend on k); the envelope t = s sin(phi) + c cos(phi) per set over its "
             "three pressures, as the sweep fits it";
  } else {
    std::string names;
    for (const std::string& n : kStudies) names += (names.empty() ? "" : ", ") + n;
    throw std::invalid_argument("--study: unknown study '" + o.name + "' (one of " + names + ")");
  }
  return s;
}

std::vector<std::string> biaxial_args(const StudyTest& t) {
  std::vector<std::string> a = {"biaxial",       "--tan-phi-mu", text::number(t.tan_phi_mu), "--bond-model", t.bond_model,
                                "--p-kPa",       text::number(t.p_kPa),   "--k-kN-per-m",    text::number(t.k_kN_per_m),
                                "--damping",     text::number(t.damping), "--rate-per-s",    text::number(t.rate_per_s),
                                "--ed-max",      text::number(t.ed_max),  "--side-m",        text::number(t.side_m),
                                "--seed",        std::to_string(t.seed), "--threads", "1"};
  if (t.c_mu_N_per_m > 0) a.insert(a.begin() + 3, {"--c-mu-N-per-m", text::number(t.c_mu_N_per_m)});
  if (t.free_rotation) a.push_back("--free-rotation");
  if (t.dt_s > 0) a.insert(a.end(), {"--dt-s", text::number(t.dt_s)});
  return a;
}

std::vector<BiaxialTestRequest> study_tests(const Study& s) {
  std::vector<BiaxialTestRequest> tests;
  for (const StudyTest& t : s.tests) tests.push_back({biaxial_args(t), true, t.snapshot});
  return tests;
}

namespace {

// ---- Reading the results -------------------------------------------------------------------

// asin(mean t / mean s) over the records with ed >= ed_from: the friction angle of the
// plateau, steadier than the peak when the response is jagged (stiff contacts: stick-slip).
double plateau_phi_deg(const BiaxialSeries& s, double ed_from) {
  double t = 0.0, sm = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < s.ed.size(); ++k)
    if (s.ed[k] >= ed_from) {
      t += s.t_kPa[k];
      sm += s.s_kPa[k];
      ++n;
    }
  return n == 0 || !(sm > 0) ? kNaN : std::asin(t / sm) * 180.0 / std::numbers::pi;
}

struct Run {
  StudyTest spec;
  BiaxialTestFiles files;
  BiaxialRecord record;
  BiaxialSeries series;
  double phi_deg() const { return record.failure.phi_deg; }
  double t_peak_kPa() const { return record.failure.t_kPa; }
  double ed_peak() const { return record.failure.ed; }
  bool peak_at_end() const { return record.failure.peak_at_end; }
  bool quasi_static() const { return record.quasi_static.passed; }
  double i_max() const { return record.quasi_static.inertial_number_max; }
  double unbalanced_mean() const { return record.quasi_static.unbalanced_force_ratio_mean; }
  unsigned discs() const { return record.specimen.discs; }
  std::uint64_t bonds_formed() const { return record.loading.bonds_formed; }
};

// The runs of a study from its tests' files (in the study's order); a missing record is an
// error naming it (not a study of fewer tests), a bad one a RecordError.
std::vector<Run> read_runs(const Study& s, const std::vector<BiaxialTestFiles>& files, const fs::path& results) {
  if (files.size() != s.tests.size())
    throw std::invalid_argument("study " + s.name + ": " + std::to_string(files.size()) + " test files for " +
                                std::to_string(s.tests.size()) + " tests");
  std::vector<Run> runs;
  std::vector<std::string> missing;
  for (std::size_t k = 0; k < s.tests.size(); ++k) {
    Run r;
    r.spec = s.tests[k];
    r.files = files[k];
    if (!fs::exists(r.files.record)) {
      missing.push_back(r.files.record.filename().string() + " (" + r.spec.label + ")");
      continue;
    }
    r.record = load_biaxial_record(r.files.record);
    r.series = load_biaxial_series(r.files.series);
    runs.push_back(std::move(r));
  }
  if (!missing.empty()) {
    std::string m;
    for (const std::string& x : missing) m += "\n  " + x;
    throw std::runtime_error(std::to_string(missing.size()) + " of " + std::to_string(s.tests.size()) +
                             " results missing in " + results.string() + ":" + m);
  }
  return runs;
}

// y(x) by linear interpolation over the records (x increasing; NaN outside).
double interp(const std::vector<double>& x, const std::vector<double>& y, double xq) {
  if (x.empty() || xq < x.front() || xq > x.back()) return kNaN;
  const auto it = std::lower_bound(x.begin(), x.end(), xq);
  const std::size_t k = static_cast<std::size_t>(it - x.begin());
  if (k == 0) return y[0];
  const double w = (xq - x[k - 1]) / (x[k] - x[k - 1]);
  return y[k - 1] + w * (y[k] - y[k - 1]);
}

// Monotone copies of (ed, y): ed can step back by a hair when the servo wall moves out; the
// records whose ed is not above the last kept one are left out of interpolation.
std::pair<std::vector<double>, std::vector<double>> monotone(const std::vector<double>& ed,
                                                             const std::vector<double>& y) {
  std::pair<std::vector<double>, std::vector<double>> m;
  for (std::size_t k = 0; k < ed.size(); ++k)
    if (m.first.empty() || ed[k] > m.first.back()) {
      m.first.push_back(ed[k]);
      m.second.push_back(y[k]);
    }
  return m;
}

// ---- Output: table, JSON, figures ----------------------------------------------------------

struct Report {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> summary;  // lines under the table
  json summary_json = json::object();
  // Figures: base name -> gnuplot commands drawing it (run in the study folder).
  std::vector<std::pair<std::string, std::string>> figures;
};

std::string table_text(const Study& s, const Report& r) {
  std::vector<std::size_t> w(r.header.size(), 0);
  for (std::size_t c = 0; c < r.header.size(); ++c) w[c] = r.header[c].size();
  for (const auto& row : r.rows)
    for (std::size_t c = 0; c < row.size() && c < w.size(); ++c) w[c] = std::max(w[c], row[c].size());
  std::ostringstream o;
  o << "demla calibrate --study " << s.name << ": " << s.title << "\n\n";
  auto line = [&](const std::vector<std::string>& cells) {
    o << ' ';
    for (std::size_t c = 0; c < cells.size(); ++c) o << ' ' << std::string(w[c] - cells[c].size(), ' ') << cells[c];
    o << '\n';
  };
  line(r.header);
  for (const auto& row : r.rows) line(row);
  o << '\n';
  for (const std::string& l : r.summary) o << "  " << l << '\n';
  if (!s.note.empty()) o << "  (" << s.note << ")\n";
  return o.str();
}

// Writes one curve of a run: ed, t_kPa, ev, t/p, s_kPa, bonds broken / formed.
std::string write_curve(const fs::path& dir, std::size_t k, const Run& r) {
  const std::string name = "curve_" + std::to_string(k) + ".dat";
  std::ofstream o(dir / name);
  o.precision(10);
  o << "# " << r.spec.label << ": ed t_kPa ev t_over_p s_kPa broken_fraction\n";
  const double formed = static_cast<double>(r.bonds_formed());
  for (std::size_t i = 0; i < r.series.ed.size(); ++i)
    o << r.series.ed[i] << ' ' << r.series.t_kPa[i] << ' ' << r.series.ev[i] << ' ' << r.series.t_kPa[i] / r.spec.p_kPa
      << ' ' << r.series.s_kPa[i] << ' '
      << (formed > 0 ? (r.series.tension[i] + r.series.shear[i]) / formed : 0.0) << '\n';
  return name;
}

std::string plot_curves(const std::vector<Run>& runs, const std::vector<std::string>& curves, const std::string& cols,
                        const std::vector<std::size_t>& which) {
  std::string p = "plot ";
  for (std::size_t n = 0; n < which.size(); ++n) {
    const std::size_t k = which[n];
    p += (n ? ", " : "") + ("'" + curves[k] + "' using " + cols + " with lines lw 2 title '" + runs[k].spec.label + "'");
  }
  return p + "\n";
}

const char* kGnuplotHead = "set grid lc rgb '#e0e0e0'\nset key top left\n";

// ---- The studies' analyses -----------------------------------------------------------------

std::string yes(bool b) { return b ? "yes" : "no"; }

Report report_stiffness(const std::vector<Run>& runs, const std::vector<std::string>& curves) {
  Report r;
  // Table I and figure 5(b) of the paper.
  const std::map<double, std::pair<double, double>> paper = {
      {5e3, {1.2, 29.0}}, {5e4, {35.0, 33.0}}, {5e5, {188.0, 34.3}}, {5e6, {3075.0, 34.4}}};
  r.header = {"k (kN/m)", "discs", "U/D end", "= 1/x", "paper 1/x", "phi (deg)", "paper", "ed peak", "peak at end",
              "phi plateau", "I max", "quasi-static"};
  json rows = json::array();
  for (const Run& run : runs) {
    const double k = run.spec.k_kN_per_m;
    const double u = run.series.overlap.back();
    const auto pv = paper.count(k) ? paper.at(k) : std::pair{kNaN, kNaN};
    r.rows.push_back({format("%g", k), format("%u", run.discs()), format("%.4g", u), format("1/%.4g", 1.0 / u),
                      format("1/%g", pv.first), format("%.2f", run.phi_deg()), format("%.1f", pv.second),
                      format("%.4f", run.ed_peak()), yes(run.peak_at_end()),
                      format("%.2f", plateau_phi_deg(run.series, run.spec.ed_max / 2)), format("%.2g", run.i_max()),
                      yes(run.quasi_static())});
    rows.push_back({{"k_kN_per_m", k}, {"phi_plateau_deg", plateau_phi_deg(run.series, run.spec.ed_max / 2)}, {"overlap_over_diameter_end", u}, {"paper_overlap_over_diameter", 1.0 / pv.first},
                    {"phi_deg", run.phi_deg()}, {"paper_phi_deg", pv.second}, {"ed_peak", run.ed_peak()},
                    {"peak_at_end", run.peak_at_end()}, {"quasi_static", run.quasi_static()}, {"discs", run.discs()}});
  }
  r.summary_json["tests"] = rows;
  // Independence above k_lim = 5e5 kN/m: the change of phi from 5e5 to 5e6 against 5e4 to 5e5.
  auto phi_at = [&](double k) {
    for (const Run& run : runs)
      if (run.spec.k_kN_per_m == k) return run.phi_deg();
    return kNaN;
  };
  const double d_hi = phi_at(5e6) - phi_at(5e5), d_lo = phi_at(5e5) - phi_at(5e4);
  r.summary.push_back(format("phi(5e6) - phi(5e5) = %+.2f deg (paper +0.1), phi(5e5) - phi(5e4) = %+.2f deg (paper +1.3)",
                          d_hi, d_lo));
  r.summary_json["phi_change_5e5_to_5e6_deg"] = d_hi;
  r.summary_json["phi_change_5e4_to_5e5_deg"] = d_lo;
  r.summary.push_back("phi plateau = asin(mean t / mean s) over ed >= ed_max / 2 (the peak of a jagged response is a "
                      "spike)");
  std::string phi_dat;
  for (const Run& run : runs)
    phi_dat += format("%g %.6f %.6f\n", run.spec.k_kN_per_m, run.phi_deg(), plateau_phi_deg(run.series, run.spec.ed_max / 2));
  std::string paper_dat;
  for (const auto& [k, v] : paper) paper_dat += format("%g %g\n", k, v.second);
  r.figures.push_back(
      {"stiffness_phi_k",
       std::string(kGnuplotHead) + "set logscale x\nset xlabel 'contact stiffness k (kN/m)'\nset ylabel 'phi (deg)'\n"
           "set title 'figure 5(b): peak phi against k (p = 500 kPa, tan(phi_mu) = 0.2)'\n"
           "$dem << EOD\n" + phi_dat + "EOD\n$paper << EOD\n" + paper_dat + "EOD\n"
           "plot $dem using 1:2 with linespoints pt 7 lw 2 title 'demla: peak', $dem using 1:3 with linespoints pt 5 "
           "lw 2 title 'demla: plateau (ed >= ed_max / 2)', $paper with linespoints pt 6 dt 2 title 'paper'\n"});
  std::vector<std::size_t> all(runs.size());
  for (std::size_t k = 0; k < all.size(); ++k) all[k] = k;
  r.figures.push_back({"stiffness_t_ed", std::string(kGnuplotHead) +
                                             "set xlabel 'e_d'\nset ylabel 't (kPa)'\n"
                                             "set title 'figure 5(a): t against e_d for each k'\n" +
                                             plot_curves(runs, curves, "1:2", all)});
  return r;
}

// The max |difference| of t/p between two runs over their common ed range up to ed_to (at
// the first's records, the second interpolated).
double max_t_over_p_difference(const Run& a, const Run& b,
                               double ed_to = std::numeric_limits<double>::infinity()) {
  const auto ma = monotone(a.series.ed, a.series.t_kPa);
  const auto mb = monotone(b.series.ed, b.series.t_kPa);
  double d = 0.0;
  for (std::size_t k = 0; k < ma.first.size() && ma.first[k] <= ed_to; ++k) {
    const double tb = interp(mb.first, mb.second, ma.first[k]);
    if (std::isnan(tb)) continue;
    d = std::max(d, std::abs(ma.second[k] / a.spec.p_kPa - tb / b.spec.p_kPa));
  }
  return d;
}

Report report_kp(const std::vector<Run>& runs, const std::vector<std::string>& curves) {
  Report r;
  r.header = {"k (kN/m)", "p (kPa)", "k/p", "peak t/p", "phi (deg)", "ed peak", "ev end",
              "quasi-static"};
  for (const Run& run : runs)
    r.rows.push_back({format("%g", run.spec.k_kN_per_m), format("%g", run.spec.p_kPa),
                      format("%g", run.spec.k_kN_per_m / run.spec.p_kPa), format("%.4f", run.t_peak_kPa() / run.spec.p_kPa),
                      format("%.2f", run.phi_deg()), format("%.4f", run.ed_peak()), format("%.5f", run.series.ev.back()),
                      yes(run.quasi_static())});
  json pairs = json::array();
  // Runs come in pairs of equal k/p: (0, 1), (2, 3).
  for (std::size_t k = 0; k + 1 < runs.size(); k += 2) {
    const Run& a = runs[k];
    const Run& b = runs[k + 1];
    const double d = max_t_over_p_difference(a, b);
    const double ed_first_peak = std::min(a.ed_peak(), b.ed_peak());
    const double d_pre = max_t_over_p_difference(a, b, ed_first_peak);
    const double peak = std::max(a.t_peak_kPa() / a.spec.p_kPa, b.t_peak_kPa() / b.spec.p_kPa);
    r.summary.push_back(format("k/p = %g: %s vs %s: max |t/p difference| = %.4f (%.1f %% of the peak t/p), %.4f up to the "
                            "first peak (ed = %.4f); peak phi %.2f vs %.2f deg",
                            a.spec.k_kN_per_m / a.spec.p_kPa, a.spec.label.c_str(), b.spec.label.c_str(), d,
                            100.0 * d / peak, d_pre, ed_first_peak, a.phi_deg(), b.phi_deg()));
    pairs.push_back({{"k_over_p", a.spec.k_kN_per_m / a.spec.p_kPa}, {"a", a.spec.label}, {"b", b.spec.label},
                     {"max_t_over_p_difference", d}, {"max_t_over_p_difference_to_first_peak", d_pre},
                     {"ed_first_peak", ed_first_peak}, {"peak_t_over_p", peak}, {"phi_a_deg", a.phi_deg()},
                     {"phi_b_deg", b.phi_deg()}});
  }
  // The runs with different k/p at the same p, for contrast: how much the ratio matters.
  if (runs.size() >= 4) {
    const double d = max_t_over_p_difference(runs[0], runs[2]);
    r.summary.push_back(format("for contrast, different k/p at p = 500 kPa (%s vs %s): max |t/p difference| = %.4f",
                            runs[0].spec.label.c_str(), runs[2].spec.label.c_str(), d));
    r.summary_json["contrast_max_t_over_p_difference"] = d;
  }
  r.summary_json["pairs"] = pairs;
  // One colour per pair, solid and dashed for its two members.
  auto pair_plot = [&](const std::string& cols) {
    const char* colour[] = {"#1f5fbf", "#d62020", "#209020", "#a0a000"};
    std::string p = "plot ";
    for (std::size_t k = 0; k < runs.size(); ++k)
      p += (k ? ", " : "") + format("'%s' using %s with lines lw 2 dt %d lc rgb '%s' title '%s (k/p = %g)'",
                                 curves[k].c_str(), cols.c_str(), k % 2 == 0 ? 1 : 2, colour[(k / 2) % 4],
                                 runs[k].spec.label.c_str(), runs[k].spec.k_kN_per_m / runs[k].spec.p_kPa);
    return p + "\n";
  };
  r.figures.push_back({"kp_t_over_p", std::string(kGnuplotHead) +
                                          "set xlabel 'e_d'\nset ylabel 't / p'\n"
                                          "set title 'figure 6(a): t/p against e_d, pairs of equal k/p'\n" +
                                          pair_plot("1:4")});
  r.figures.push_back({"kp_ev_ed", std::string(kGnuplotHead) +
                                       "set xlabel 'e_d'\nset ylabel 'e_v (compression > 0)'\n"
                                       "set title 'figure 6(b): e_v against e_d'\n" +
                                       pair_plot("1:3")});
  return r;
}

// The bonds of a snapshot file (every bond formed: intact and broken) as branch vectors, and
// the discs' box (x - r .. x + r, y - r .. y + r) as the specimen's area.
struct SnapshotBonds {
  std::vector<double> lx_m, ly_m;
  std::size_t discs = 0;
  double area_m2 = 0.0;
};
SnapshotBonds snapshot_bonds(const fs::path& snapshot) {
  SnapshotBonds b;
  double x0 = kInf, x1 = -kInf, y0 = kInf, y1 = -kInf;
  const BiaxialSnapshot snap = load_biaxial_snapshot(snapshot);
  for (const BiaxialSnapshot::Disc& d : snap.discs) {
    ++b.discs;
    x0 = std::min(x0, d.x_m - d.r_m);
    x1 = std::max(x1, d.x_m + d.r_m);
    y0 = std::min(y0, d.y_m - d.r_m);
    y1 = std::max(y1, d.y_m + d.r_m);
  }
  for (const BiaxialSnapshot::Bond& d : snap.bonds) {
    b.lx_m.push_back(d.x_j_m - d.x_m);
    b.ly_m.push_back(d.y_j_m - d.y_m);
  }
  if (b.discs > 0) b.area_m2 = (x1 - x0) * (y1 - y0);
  return b;
}

// Figure 11 from a snapshot file: discs, bonds intact / broken in tension / in shear.
std::string figure11(const fs::path& dir, const fs::path& snapshot, json& counts) {
  std::ofstream discs(dir / "fig11_discs.dat"), intact(dir / "fig11_bonds_intact.dat"),
      tension(dir / "fig11_bonds_tension.dat"), shear(dir / "fig11_bonds_shear.dat");
  for (std::ofstream* o : {&discs, &intact, &tension, &shear}) o->precision(10);
  std::uint64_t n_discs = 0, n_intact = 0, n_tension = 0, n_shear = 0;
  const BiaxialSnapshot snap = load_biaxial_snapshot(snapshot);
  for (const BiaxialSnapshot::Disc& d : snap.discs) {
    discs << d.x_m << ' ' << d.y_m << ' ' << d.r_m << '\n';
    ++n_discs;
  }
  for (const BiaxialSnapshot::Bond& d : snap.bonds) {
    const bool in = d.state == BondState::intact, te = d.state == BondState::broken_tension;
    std::ofstream& o = in ? intact : te ? tension : shear;
    (in ? n_intact : te ? n_tension : n_shear)++;
    o << d.x_m << ' ' << d.y_m << ' ' << d.x_j_m - d.x_m << ' ' << d.y_j_m - d.y_m << '\n';
  }
  // gnuplot refuses an empty data file in a plot: one point outside the view stands in.
  for (auto [o, n] : {std::pair{&intact, n_intact}, {&tension, n_tension}, {&shear, n_shear}})
    if (n == 0) *o << "NaN NaN 0 0\n";
  counts = {{"discs", n_discs}, {"bonds_intact", n_intact}, {"bonds_broken_tension", n_tension},
            {"bonds_broken_shear", n_shear}};
  return format("set size ratio -1\nunset key\nset key outside right\nset xlabel 'x (m)'\nset ylabel 'y (m)'\n"
             "set title 'figure 11: DF specimen at its peak: %llu discs, %llu bonds intact, %llu broken in tension, "
             "%llu in shear'\n"
             "plot 'fig11_discs.dat' using 1:2:3 with circles lc rgb '#b0b0b0' title 'discs', "
             "'fig11_bonds_intact.dat' using 1:2:3:4 with vectors nohead lw 1.5 lc rgb '#1f5fbf' title 'intact', "
             "'fig11_bonds_tension.dat' using 1:2:3:4 with vectors nohead lw 2.5 lc rgb '#d62020' title 'broken in "
             "tension', "
             "'fig11_bonds_shear.dat' using 1:2:3:4 with vectors nohead lw 2.5 lc rgb '#f0a000' title 'broken in shear'\n",
             static_cast<unsigned long long>(n_discs), static_cast<unsigned long long>(n_intact),
             static_cast<unsigned long long>(n_tension), static_cast<unsigned long long>(n_shear));
}

Report report_bond_models(const fs::path& dir, const std::vector<Run>& runs, const std::vector<std::string>& curves) {
  Report r;
  r.header = {"model", "bonds", "peak t (kPa)", "ed peak", "peak at end", "t end (kPa)", "broken at peak", "tension",
              "shear", "quasi-static"};
  const Run* df = nullptr;
  const Run* ff = nullptr;
  const Run* un = nullptr;
  json rows = json::array();
  for (const Run& run : runs) {
    const std::size_t i = run.record.failure.peak_index;
    const double formed = static_cast<double>(run.bonds_formed());
    const double bt = run.series.tension.at(i), bs = run.series.shear.at(i);
    const double frac = formed > 0 ? (bt + bs) / formed : 0.0;
    r.rows.push_back({run.spec.label, format("%llu", static_cast<unsigned long long>(run.bonds_formed())),
                      format("%.2f", run.t_peak_kPa()), format("%.4f", run.ed_peak()), yes(run.peak_at_end()),
                      format("%.2f", run.series.t_kPa.back()), format("%.1f %%", 100.0 * frac), format("%.0f", bt),
                      format("%.0f", bs), yes(run.quasi_static())});
    rows.push_back({{"model", run.spec.label}, {"bonds_formed", run.bonds_formed()}, {"t_peak_kPa", run.t_peak_kPa()},
                    {"ed_peak", run.ed_peak()}, {"peak_at_end", run.peak_at_end()}, {"t_end_kPa", run.series.t_kPa.back()},
                    {"broken_fraction_at_peak", frac}, {"quasi_static", run.quasi_static()}});
    if (run.spec.label == "DF") df = &run;
    if (run.spec.label == "FF") ff = &run;
    if (run.spec.label == "UN") un = &run;
  }
  r.summary_json["tests"] = rows;
  if (df) {
    const std::size_t i = df->record.failure.peak_index;
    const double frac = (df->series.tension.at(i) + df->series.shear.at(i)) / static_cast<double>(df->bonds_formed());
    r.summary.push_back(format("DF: peak t = %.2f kPa at ed = %.4f (paper 4.5e-2)%s; bonds broken at the peak: %.1f %% "
                            "(paper 11.5 %%)",
                            df->t_peak_kPa(), df->ed_peak(), df->peak_at_end() ? " (AT END: no clear peak)" : "",
                            100.0 * frac));
    r.summary_json["DF_broken_fraction_at_peak"] = frac;
    r.summary_json["DF_ed_peak"] = df->ed_peak();
  }
  if (df && ff) {
    // FF leaves DF: the first ed where |t_FF - t_DF| exceeds 1 % of t_DF (at DF's records,
    // FF interpolated), and FF's shear breaks by then (paper: ed = 7e-4, about 10 bonds).
    const auto mf = monotone(ff->series.ed, ff->series.t_kPa);
    const auto ms = monotone(ff->series.ed, ff->series.shear);
    double ed_fork = kNaN, shear_at_fork = kNaN;
    for (std::size_t k = 1; k < df->series.ed.size(); ++k) {
      const double e = df->series.ed[k], td = df->series.t_kPa[k];
      const double tf = interp(mf.first, mf.second, e);
      if (!std::isnan(tf) && td > 0 && std::abs(tf - td) > 0.01 * td) {
        ed_fork = e;
        shear_at_fork = interp(ms.first, ms.second, e);
        break;
      }
    }
    double ed_10 = kNaN;
    for (std::size_t k = 0; k < ff->series.ed.size(); ++k)
      if (ff->series.shear[k] >= 10) {
        ed_10 = ff->series.ed[k];
        break;
      }
    r.summary.push_back(format("FF leaves DF (|t_FF - t_DF| > 1 %% of t_DF) at ed = %.2e with %.0f bonds broken in shear "
                            "(paper 7e-4, about 10); FF's 10th shear break at ed = %.2e",
                            ed_fork, shear_at_fork, ed_10));
    r.summary_json["FF_leaves_DF_ed"] = ed_fork;
    r.summary_json["FF_shear_breaks_at_fork"] = shear_at_fork;
    r.summary_json["FF_tenth_shear_break_ed"] = ed_10;
  }
  const Run* dd = nullptr;
  for (const Run& run : runs)
    if (run.spec.label == "DD") dd = &run;
  if (dd && un && !dd->files.snapshot.empty()) {
    // What bonds can add when none breaks (calibration.hpp, section 6), from DD's own bond
    // fabric at its peak, against DD's measured peak; and the fabric the paper's cohesion law
    // would need at the same c_mu and tan(phi_mu) (its phi from its friction law).
    const SnapshotBonds sb = snapshot_bonds(dd->files.snapshot);
    const BondFabric f = bond_fabric(sb.lx_m, sb.ly_m, sb.area_m2);
    const double tan_mu = dd->spec.tan_phi_mu, c_mu = dd->spec.c_mu_N_per_m;
    const double t_mu = c_mu / tan_mu, p = dd->spec.p_kPa * 1e3;
    const double t_est = fixed_network_peak_t_Pa(un->t_peak_kPa() * 1e3, p, t_mu, f);
    const Calibration paper = paper_calibration();
    const double phi_paper = paper.K1_deg + paper.K2 * std::atan(tan_mu) * 180.0 / std::numbers::pi;
    const double c_paper = paper.K3_per_m * c_mu / std::pow(tan_mu, paper.K4);
    const double need = fabric_needed_per_m(c_paper, phi_paper, t_mu);
    const double trace = f.xx_per_m + f.yy_per_m;
    const double z = sb.discs ? 2.0 * static_cast<double>(f.bonds) / static_cast<double>(sb.discs) : kNaN;
    r.summary.push_back(format("fixed-network estimate (no bond breaks; t_unbonded + t_mu (F_xx Kp - F_yy) / 2 from DD's "
                            "bond fabric at its peak: %zu bonds on %zu discs, coordination %.2f, mean branch %.2f mm, F_xx "
                            "%.1f, F_yy %.1f 1/m): t = %.2f kPa; DD measured %.2f kPa (%+.1f %%)",
                            f.bonds, sb.discs, z, 1e3 * f.mean_branch_m, f.xx_per_m, f.yy_per_m, t_est / 1e3,
                            dd->t_peak_kPa(), 100.0 * (dd->t_peak_kPa() * 1e3 - t_est) / t_est));
    r.summary.push_back(format("the paper's law at c_mu = %g N/m, tan(phi_mu) = %g (c = %.1f kPa at phi = %.1f deg) needs a bond "
                            "fabric F_xx + F_yy = %.0f 1/m even if no bond broke: %.2f times this specimen's %.0f, a coordination "
                            "of about %.1f at this mean branch (a planar contact network has under 6: E <= 3V - 6)",
                            c_mu, tan_mu, c_paper / 1e3, phi_paper, need, need / trace, trace, z * need / trace));
    r.summary_json["fixed_network"] = {{"bonds", f.bonds},
                                       {"discs", sb.discs},
                                       {"area_m2", sb.area_m2},
                                       {"F_xx_per_m", f.xx_per_m},
                                       {"F_yy_per_m", f.yy_per_m},
                                       {"F_xy_per_m", f.xy_per_m},
                                       {"mean_branch_m", f.mean_branch_m},
                                       {"t_estimate_kPa", t_est / 1e3},
                                       {"t_DD_kPa", dd->t_peak_kPa()},
                                       {"paper_cohesion_kPa", c_paper / 1e3},
                                       {"paper_phi_deg", phi_paper},
                                       {"paper_fabric_needed_per_m", need},
                                       {"paper_fabric_over_ours", need / trace}};
  }
  if (ff && un) {
    const double d = (ff->t_peak_kPa() - un->t_peak_kPa()) / un->t_peak_kPa();
    r.summary.push_back(format("FF peak t against unbonded: %+.1f %% (paper: FF ends at the unbonded strength)", 100.0 * d));
    r.summary_json["FF_over_unbonded_peak_rel"] = d;
  }
  std::vector<std::size_t> all(runs.size());
  for (std::size_t k = 0; k < all.size(); ++k) all[k] = k;
  const std::string curvesplot = plot_curves(runs, curves, "1:2", all);
  r.figures.push_back({"bond_models_t_ed",
                       std::string(kGnuplotHead) +
                           "set multiplot layout 1,2\nset xlabel 'e_d'\nset ylabel 't (kPa)'\n"
                           "set title 'figure 12(a): small strains'\nset xrange [0:0.01]\n" +
                           curvesplot + "set title 'figure 12(b): whole test'\nset xrange [*:*]\n" + curvesplot +
                           "unset multiplot\n"});
  if (df && !df->files.snapshot.empty()) {
    json counts;
    r.figures.push_back({"bond_network_df_peak", figure11(dir, df->files.snapshot, counts)});
    r.summary_json["figure11"] = counts;
    r.summary.push_back(format("figure 11 (DF at its peak): %llu bond segments drawn (%llu intact, %llu tension, %llu shear) "
                            "of %llu bonds formed",
                            counts["bonds_intact"].get<unsigned long long>() +
                                counts["bonds_broken_tension"].get<unsigned long long>() +
                                counts["bonds_broken_shear"].get<unsigned long long>(),
                            counts["bonds_intact"].get<unsigned long long>(),
                            counts["bonds_broken_tension"].get<unsigned long long>(),
                            counts["bonds_broken_shear"].get<unsigned long long>(),
                            static_cast<unsigned long long>(df->bonds_formed())));
  }
  return r;
}

Report report_rotation(const std::vector<Run>& runs) {
  Report r;
  r.header = {"tan(phi_mu)", "phi_mu (deg)", "p (kPa)", "phi locked", "phi free", "paper law", "qs locked", "qs free",
              "unbal. free"};
  json rows = json::array();
  double free_max = -1.0;
  std::string locked_dat, free_dat;
  // Runs come as (locked, free) pairs, then the extra frictionless variants.
  std::size_t pairs_end = 0;
  while (pairs_end < runs.size() && !runs[pairs_end].spec.extra) ++pairs_end;
  for (std::size_t k = 0; k + 1 < pairs_end; k += 2) {
    const Run& l = runs[k];
    const Run& f = runs[k + 1];
    const double phi_mu = std::atan(l.spec.tan_phi_mu) * 180.0 / std::numbers::pi;
    r.rows.push_back({format("%g", l.spec.tan_phi_mu), format("%.2f", phi_mu), format("%g", l.spec.p_kPa),
                      format("%.2f", l.phi_deg()), format("%.2f", f.phi_deg()), format("%.1f", 11.2 + 1.90 * phi_mu),
                      yes(l.quasi_static()), yes(f.quasi_static()), format("%.3g", f.unbalanced_mean())});
    rows.push_back({{"tan_phi_mu", l.spec.tan_phi_mu}, {"p_kPa", l.spec.p_kPa}, {"phi_locked_deg", l.phi_deg()},
                    {"phi_free_deg", f.phi_deg()}, {"quasi_static_locked", l.quasi_static()},
                    {"quasi_static_free", f.quasi_static()}, {"rate_per_s", l.spec.rate_per_s}});
    free_max = std::max(free_max, f.phi_deg());
    locked_dat += format("%.6f %.6f\n", phi_mu, l.phi_deg());
    free_dat += format("%.6f %.6f\n", phi_mu, f.phi_deg());
    if (l.spec.tan_phi_mu == 0.0) {
      const bool same = l.t_peak_kPa() == f.t_peak_kPa() && l.ed_peak() == f.ed_peak();
      r.summary.push_back(format("phi_mu = 0, p = %g kPa: locked %.3f deg, free %.3f deg: %s (frictionless 2D assemblies: "
                              "about 10 deg; the paper's intercept 11.2)",
                              l.spec.p_kPa, l.phi_deg(), f.phi_deg(),
                              same ? "bit-identical peak" : format("differ by %.3g deg", f.phi_deg() - l.phi_deg()).c_str()));
      r.summary_json["frictionless"].push_back({{"p_kPa", l.spec.p_kPa}, {"phi_locked_deg", l.phi_deg()},
                                                {"phi_free_deg", f.phi_deg()}, {"bit_identical", same},
                                                {"quasi_static_locked", l.quasi_static()},
                                                {"unbalanced_mean_locked", l.unbalanced_mean()}});
    }
  }
  for (std::size_t k = pairs_end; k < runs.size(); ++k) {
    const Run& x = runs[k];
    r.summary.push_back(format("frictionless variant %s: phi %.2f deg, I max %.3g, unbalanced ratio mean %.3g: %s",
                            x.spec.label.c_str(), x.phi_deg(), x.i_max(), x.unbalanced_mean(),
                            x.quasi_static() ? "quasi-static" : "NOT quasi-static"));
    r.summary_json["frictionless_variants"].push_back({{"label", x.spec.label}, {"phi_deg", x.phi_deg()},
                                                       {"quasi_static", x.quasi_static()},
                                                       {"unbalanced_mean", x.unbalanced_mean()},
                                                       {"inertial_number_max", x.i_max()}});
  }
  r.summary.push_back(format("free rotation: largest phi %.2f deg (paper: no larger than about 25 deg)", free_max));
  r.summary_json["phi_free_max_deg"] = free_max;
  r.summary_json["tests"] = rows;
  r.figures.push_back({"rotation_phi",
                       std::string(kGnuplotHead) +
                           "set xlabel 'phi_mu (deg)'\nset ylabel 'peak phi (deg)'\n"
                           "set title 'peak phi against phi_mu, rotations locked and free (p = 100, 500 kPa)'\n"
                           "$locked << EOD\n" + locked_dat + "EOD\n$free << EOD\n" + free_dat +
                           "EOD\nplot $locked with points pt 7 ps 1.3 title 'locked', $free with points pt 5 ps 1.3 "
                           "title 'free', 11.2 + 1.90 * x dt 2 lc rgb 'black' title 'paper: 11.2 + 1.90 phi_mu', 25 dt 3 "
                           "lc rgb 'gray40' title 'paper: free-rotation cap 25 deg'\n"});
  return r;
}

Report report_rate(const std::vector<Run>& runs) {
  Report r;
  r.header = {"tan(phi_mu)", "c_mu (N)", "p (kPa)", "rate (1/s)", "phi (deg)", "change (deg)", "ed peak", "I max",
              "unbal. mean", "quasi-static"};
  json sets = json::array();
  std::string dat;
  double worst = 0.0;
  // Runs come in threes per micro set: r, r/2, r/4.
  for (std::size_t k = 0; k + 2 < runs.size(); k += 3) {
    json set = {{"tan_phi_mu", runs[k].spec.tan_phi_mu}, {"c_mu_N_per_m", runs[k].spec.c_mu_N_per_m},
                {"p_kPa", runs[k].spec.p_kPa}, {"rates", json::array()}};
    for (std::size_t m = k; m < k + 3; ++m) {
      const Run& run = runs[m];
      const double change = m > k ? run.phi_deg() - runs[m - 1].phi_deg() : kNaN;
      if (m > k) worst = std::max(worst, std::abs(change));
      r.rows.push_back({format("%g", run.spec.tan_phi_mu), format("%g", run.spec.c_mu_N_per_m), format("%g", run.spec.p_kPa),
                        format("%g", run.spec.rate_per_s), format("%.3f", run.phi_deg()),
                        m > k ? format("%+.3f", change) : std::string("-"), format("%.4f", run.ed_peak()),
                        format("%.2g", run.i_max()), format("%.3g", run.unbalanced_mean()), yes(run.quasi_static())});
      set["rates"].push_back({{"rate_per_s", run.spec.rate_per_s}, {"phi_deg", run.phi_deg()},
                              {"quasi_static", run.quasi_static()}, {"inertial_number_max", run.i_max()}});
      dat += format("%g %.6f\n", run.spec.rate_per_s, run.phi_deg());
    }
    dat += "\n\n";
    sets.push_back(set);
  }
  r.summary.push_back(format("largest change of the peak phi when the rate halves: %.3f deg (criterion < 0.5 deg: %s)",
                          worst, worst < 0.5 ? "met" : "NOT met"));
  r.summary_json["sets"] = sets;
  r.summary_json["max_phi_change_per_halving_deg"] = worst;
  r.summary_json["converged"] = worst < 0.5;
  std::string plot = "plot ";
  for (std::size_t k = 0; k * 3 < runs.size(); ++k)
    plot += (k ? ", " : "") + format("$d index %zu with linespoints pt 7 lw 2 title '%s'", k,
                                  runs[3 * k].spec.label.substr(0, runs[3 * k].spec.label.rfind(",rate")).c_str());
  r.figures.push_back({"rate_phi", std::string(kGnuplotHead) +
                                       "set logscale x\nset xlabel 'axial strain rate (1/s)'\nset ylabel 'peak phi (deg)'\n"
                                       "set title 'peak phi against the loading rate'\n$d << EOD\n" +
                                       dat + "EOD\n" + plot + "\n"});
  return r;
}

struct MeanSd {
  double mean = kNaN, sd = kNaN;
  std::size_t n = 0;
};
MeanSd mean_sd(const std::vector<double>& v) {
  MeanSd m;
  m.n = v.size();
  if (v.empty()) return m;
  double s = 0;
  for (double x : v) s += x;
  m.mean = s / static_cast<double>(v.size());
  if (v.size() > 1) {
    double q = 0;
    for (double x : v) q += (x - m.mean) * (x - m.mean);
    m.sd = std::sqrt(q / static_cast<double>(v.size() - 1));
  }
  return m;
}

Report report_size(const std::vector<Run>& runs) {
  Report r;
  r.header = {"side (m)", "seed", "discs", "phi (deg)", "peak t (kPa)", "ed peak", "peak at end", "quasi-static"};
  std::map<double, std::vector<double>> by_side;
  std::string dat;
  for (const Run& run : runs) {
    r.rows.push_back({format("%g", run.spec.side_m), format("%d", run.spec.seed), format("%u", run.discs()),
                      format("%.3f", run.phi_deg()), format("%.2f", run.t_peak_kPa()), format("%.4f", run.ed_peak()),
                      yes(run.peak_at_end()), yes(run.quasi_static())});
    by_side[run.spec.side_m].push_back(run.phi_deg());
    dat += format("%g %.6f\n", run.spec.side_m, run.phi_deg());
  }
  json sides = json::array();
  for (const auto& [side, v] : by_side) {
    const MeanSd m = mean_sd(v);
    r.summary.push_back(format("side %g m: phi = %.3f +- %.3f deg (mean +- sd over %zu seeds)", side, m.mean, m.sd, m.n));
    sides.push_back({{"side_m", side}, {"phi_mean_deg", m.mean}, {"phi_sd_deg", m.sd}, {"seeds", m.n}});
  }
  if (by_side.size() == 2) {
    const MeanSd small = mean_sd(by_side.begin()->second), large = mean_sd(by_side.rbegin()->second);
    const double d = large.mean - small.mean;
    // The sweep runs one seed per test on the smaller specimen: its scatter is that of one
    // test, the sd over the seeds; agreement = the means within 2 such sd.
    const bool agree = std::abs(d) <= 2.0 * small.sd;
    r.summary.push_back(format("larger - smaller: %+.3f deg against the scatter of one test (sd %.3f deg): %s (criterion "
                            "|difference| <= 2 sd)",
                            d, small.sd, agree ? "agree" : "DO NOT agree"));
    r.summary_json["difference_deg"] = d;
    r.summary_json["scatter_sd_deg"] = small.sd;
    r.summary_json["agree"] = agree;
  }
  r.summary_json["sides"] = sides;
  r.figures.push_back({"size_phi", std::string(kGnuplotHead) +
                                       "set xlabel 'specimen side (m)'\nset ylabel 'peak phi (deg)'\nset offsets 0.02, 0.02, 0, 0\n"
                                       "set title 'peak phi per seed, two specimen sizes'\n$d << EOD\n" +
                                       dat + "EOD\nplot $d with points pt 7 ps 1.5 title 'one seed'\n"});
  return r;
}

// The friction law per contact stiffness: one envelope per (k, tan) over its pressures, the
// law phi = K1 + K2 phi_mu per k (dem/calibration.hpp, the sweep's fits), and its distance to
// the paper's 11.2 + 1.90 phi_mu over the paper's range phi = 15-45 deg (phi_mu = 2.0-17.8
// deg; both lines, so the largest distance is at an end).
Report report_friction_stiffness(const std::vector<Run>& runs) {
  namespace cal = calibration;
  constexpr double kDeg = 180.0 / std::numbers::pi;
  auto paper = [](double phi_mu_deg) { return 11.2 + 1.90 * phi_mu_deg; };
  const double mu_lo = (15.0 - 11.2) / 1.90, mu_hi = (45.0 - 11.2) / 1.90;
  Report r;
  r.header = {"k (kN/m)", "tan(phi_mu)", "phi_mu (deg)", "phi (deg)", "c (kPa)", "paper law", "phi - paper",
              "U/D at 500 kPa", "quasi-static"};
  // Group: k -> tan -> runs (in the study's order).
  std::map<double, std::map<double, std::vector<const Run*>>> by;
  for (const Run& run : runs) by[run.spec.k_kN_per_m][run.spec.tan_phi_mu].push_back(&run);
  json laws = json::array();
  std::string dat, plot = "plot ";
  std::size_t index = 0;
  for (const auto& [k, sets] : by) {
    std::vector<double> tans, phis;
    json set_rows = json::array();
    for (const auto& [tan, rs] : sets) {
      std::vector<cal::FailurePoint> pts;
      double overlap = kNaN, p_max = -1.0;
      bool qs = true;
      for (const Run* run : rs) {
        pts.push_back({run->record.failure.s_kPa * 1e3, run->t_peak_kPa() * 1e3});
        qs = qs && run->quasi_static();
        if (run->spec.p_kPa > p_max) {
          p_max = run->spec.p_kPa;
          overlap = run->series.overlap.back();
        }
      }
      const cal::Envelope e = cal::fit_envelope(pts);
      const double mu = std::atan(tan) * kDeg;
      const bool ok = e.status == cal::FitStatus::ok;
      const double phi = ok ? e.phi_deg : kNaN;
      if (ok) {
        tans.push_back(tan);
        phis.push_back(phi);
      }
      r.rows.push_back({format("%g", k), format("%g", tan), format("%.2f", mu), ok ? format("%.2f", phi) : std::string(cal::to_string(e.status)),
                        ok ? format("%.1f", e.cohesion_Pa / 1e3) : std::string("-"), format("%.1f", paper(mu)),
                        ok ? format("%+.2f", phi - paper(mu)) : std::string("-"), format("1/%.3g", 1.0 / overlap), yes(qs)});
      set_rows.push_back({{"tan_phi_mu", tan}, {"phi_mu_deg", mu}, {"envelope_status", cal::to_string(e.status)},
                          {"phi_deg", ok ? json(phi) : json(nullptr)}, {"cohesion_kPa", ok ? json(e.cohesion_Pa / 1e3) : json(nullptr)},
                          {"paper_phi_deg", paper(mu)}, {"overlap_over_diameter_at_p_max", overlap},
                          {"quasi_static", qs}});
      if (ok) dat += format("%.6f %.6f\n", mu, phi);
    }
    dat += "\n\n";
    plot += (index ? ", " : "") + format("$d index %zu with points pt %zu ps 1.4 lc %zu title 'demla, k = %g kN/m'", index,
                                      5 + 2 * index, index + 1, k);
    ++index;
    const cal::FrictionLaw law = cal::fit_friction_law(tans, phis);
    json lj = {{"k_kN_per_m", k}, {"law_status", cal::to_string(law.status)}, {"sets", set_rows}};
    if (law.status == cal::FitStatus::ok) {
      const double d_lo = law.K1_deg + law.K2 * mu_lo - paper(mu_lo), d_hi = law.K1_deg + law.K2 * mu_hi - paper(mu_hi);
      const double worst = std::max(std::abs(d_lo), std::abs(d_hi));
      r.summary.push_back(format("k = %g kN/m: phi = %.2f + %.3f phi_mu (paper 11.2 + 1.90 phi_mu); at phi_mu = %.1f and "
                              "%.1f deg (the paper's phi = 15 and 45) it is %+.2f and %+.2f deg from the paper's law: "
                              "within 2 deg %s",
                              k, law.K1_deg, law.K2, mu_lo, mu_hi, d_lo, d_hi, worst <= 2.0 ? "yes" : "NO"));
      lj.update({{"K1_deg", law.K1_deg}, {"K1_se_deg", law.K1_se_deg}, {"K2", law.K2}, {"K2_se", law.K2_se},
                 {"difference_at_phi15_deg", d_lo}, {"difference_at_phi45_deg", d_hi},
                 {"max_difference_deg", worst}, {"within_2_deg", worst <= 2.0}});
      plot += format(", %.6f + %.6f * x lw 1.5 dt 1 lc %zu notitle", law.K1_deg, law.K2, index);
    } else {
      r.summary.push_back(format("k = %g kN/m: no friction law (%s)", k, law.message.c_str()));
    }
    laws.push_back(lj);
  }
  r.summary_json["laws"] = laws;
  r.summary_json["paper_phi_mu_range_deg"] = {mu_lo, mu_hi};
  r.summary.push_back("phi, c: the envelope t = s sin(phi) + c cos(phi) of the set's peaks (as the sweep fits it); "
                      "U/D: the max overlap over the smaller diameter at the end of the p = 500 kPa test (Table I)");
  r.figures.push_back({"friction_stiffness_phi",
                       std::string(kGnuplotHead) +
                           "set xlabel 'phi_mu (deg)'\nset ylabel 'envelope phi (deg)'\n"
                           "set title 'the friction law at three contact stiffnesses (unbonded, p = 100-500 kPa)'\n"
                           "$d << EOD\n" + dat + "EOD\n" + plot +
                           ", 11.2 + 1.90 * x dt 2 lw 2 lc rgb 'black' title 'paper: 11.2 + 1.90 phi_mu'\n"});
  return r;
}

// gnuplot: each figure's script, and one render script drawing them all to PNG and SVG (its
// name returned; empty when the study draws none).
std::string write_figures(const fs::path& dir, const Report& r) {
  if (r.figures.empty()) return {};
  std::ofstream render(dir / "study_render.gp");
  render << "# Renders the study's figures to PNG and SVG. Run here: gnuplot study_render.gp\n";
  for (const auto& [base, body] : r.figures) {
    {
      std::ofstream gp(dir / (base + ".gp"));
      gp << "# demla calibrate --study: " << base << " (run here: gnuplot -p " << base << ".gp)\n" << body;
    }
    render << "set terminal pngcairo size 1100,750 font 'sans,10' noenhanced\nset output '" << base << ".png'\n"
           << "load '" << base << ".gp'\nset output\nreset\n"
           << "set terminal svg size 1100,750 font 'sans,10' noenhanced\nset output '" << base << ".svg'\n"
           << "load '" << base << ".gp'\nset output\nreset\n";
  }
  return "study_render.gp";
}

json tests_json(const std::vector<Run>& runs) {
  json a = json::array();
  for (const Run& r : runs)
    a.push_back({{"label", r.spec.label},
                 {"args", biaxial_args(r.spec)},
                 {"result_file", r.files.record.filename().string()},
                 {"phi_deg", r.phi_deg()},
                 {"t_peak_kPa", r.t_peak_kPa()},
                 {"ed_peak", r.ed_peak()},
                 {"peak_at_end", r.peak_at_end()},
                 {"quasi_static", r.quasi_static()},
                 {"quasi_static_summary", r.record.quasi_static.summary},
                 {"discs", r.discs()},
                 {"wall_time_s", r.record.wall_time_s}});
  return a;
}

}  // namespace

const std::vector<std::string>& study_names() { return kStudies; }

StudyOutput write_study(const Study& study, const std::vector<BiaxialTestFiles>& files, const fs::path& dir,
                        const fs::path& results_dir, const JobsSummary* jobs) {
  const std::vector<Run> runs = read_runs(study, files, results_dir);
  std::vector<std::string> curves;
  for (std::size_t k = 0; k < runs.size(); ++k) curves.push_back(write_curve(dir, k, runs[k]));
  // The analyses write their figure data beside the curves (relative names): run them in dir.
  Report rpt;
  if (study.name == "stiffness") rpt = report_stiffness(runs, curves);
  else if (study.name == "kp") rpt = report_kp(runs, curves);
  else if (study.name == "bond-models") rpt = report_bond_models(dir, runs, curves);
  else if (study.name == "rotation") rpt = report_rotation(runs);
  else if (study.name == "rate") rpt = report_rate(runs);
  else if (study.name == "size") rpt = report_size(runs);
  else rpt = report_friction_stiffness(runs);

  json j = {{"command", "calibrate"},
            {"study", study.name},
            {"title", study.title},
            {"note", study.note},
            {"summary", rpt.summary_json},
            {"tests", tests_json(runs)}};
  if (jobs)
    j["jobs"] = {{"total", jobs->total}, {"cached", jobs->cached}, {"done", jobs->done}, {"failed", jobs->failed},
                 {"wall_time_s", jobs->wall_time_s}, {"workers", jobs->workers}};
  StudyOutput out;
  out.text = table_text(study, rpt);
  if (jobs)
    out.text += format("  %zu tests (%zu cached) in %.1f s on %d workers; results in %s\n", jobs->total, jobs->cached,
                    jobs->wall_time_s, jobs->workers, results_dir.string().c_str());
  out.json_text = j.dump(2) + "\n";
  {
    std::ofstream o(dir / "study.json");
    o << out.json_text;
    std::ofstream txt(dir / "study.txt");
    txt << out.text;
  }
  out.render_script = write_figures(dir, rpt);
  return out;
}

}  // namespace demla::dem::calibration
