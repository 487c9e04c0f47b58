#include "demla/compare/bound_report.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <utility>

#include <nlohmann/json.hpp>

#include "demla/text/format.hpp"
#include "demla/text/number.hpp"
#include "demla/text/ranges.hpp"

namespace demla::compare {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double deg = std::numbers::pi / 180.0;

// The text into dir/name; std::runtime_error naming the file when it cannot be written.
void write_file(const fs::path& file, const std::string& text) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error("cannot write " + file.string());
  out << text;
  if (!out) throw std::runtime_error("error writing " + file.string());
}

json xy(const la::Vec2& p, double scale) { return json::array({p.x() / scale, p.y() / scale}); }

json pass_json(const la::OptimizerPass& p) {
  return {{"algorithm", p.algorithm}, {"status", p.status}, {"status_code", p.status_code},
          {"evaluations", p.evaluations}};
}

// A mechanism in units of H (the practice results are computed with H = 1).
json mechanism_over_H_json(const la::Mechanism& m, double h) {
  return {{"centre_over_H", xy(m.spiral.centre_m, h)},
          {"r0_over_H", m.spiral.r0_m / h},
          {"theta0_deg", m.theta0_rad / deg},
          {"thetah_deg", m.thetah_rad / deg},
          {"upper_exit_over_H", xy(m.upper_exit.point_m, h)},
          {"lower_exit_over_H", xy(m.lower_exit.point_m, h)}};
}

// Where the lower exit sits: at the toe, up the face, or in front of the toe.
std::string lower_exit_kind(const la::Profile& before, const la::Mechanism& m) {
  if (m.lower_exit.piece < before.toe_piece()) return "in_front_of_toe";
  if ((m.lower_exit.point_m - before.toe_m()).norm() <= 1e-9 * before.height_m()) return "toe";
  return "face";
}

bool dimensional(const BoundInputs& in) { return in.height_m && in.unit_weight_kN_m3; }

// The sequence's part of the record.
json window_json(const la::LWindow& w) {
  return {{"fraction", w.fraction},
          {"found", w.found},
          {"L_over_H_critical", w.L_over_H_critical},
          {"c_over_gammaH_target", w.c_over_gammaH_target},
          {"c_over_gammaH_at_ends", json::array({w.c_over_gammaH_lo, w.c_over_gammaH_hi})},
          {"ends", json::array({std::string(la::to_string(w.lo_end)), std::string(la::to_string(w.hi_end))})},
          {"L_over_H_range_searched", json::array({w.L_over_H_range_lo, w.L_over_H_range_hi})},
          {"scan_points", w.scan_points},
          {"second_region", w.second_region},
          {"second_region_L_over_H", w.second_region ? json(w.second_region_L_over_H) : json(nullptr)},
          {"profile_evaluations", w.profile_evaluations},
          {"evaluations", w.evaluations},
          {"message", w.message}};
}

json sequence_json(const BoundInputs& o, const la::SequenceScene& scene, const la::SequenceResult& r,
                   const std::vector<la::LWindow>& windows) {
  const double h = scene.height_m;
  json inputs = {{"phi_deg", o.phi_deg}, {"beta_deg", o.beta_deg}, {"kh", o.kh}, {"failures_requested", o.failures}};
  inputs["L_window"] = o.L_window ? json(*o.L_window) : json(nullptr);
  const la::CrackSearch& cs = scene.search.crack;
  inputs["crack"] = {{"mode", std::string(la::to_string(cs.mode))},
                     {"depth_over_H", o.crack_depth_over_H ? json(*o.crack_depth_over_H) : json(nullptr)},
                     {"tension_cutoff_kPa", o.tension_cutoff_kPa ? json(*o.tension_cutoff_kPa) : json(nullptr)},
                     {"tension_over_c", cs.tension_over_c},
                     {"tension_over_gammaH", cs.tension_over_gammaH}};
  inputs["height_m"] = o.height_m ? json(*o.height_m) : json(nullptr);
  inputs["unit_weight_kN_m3"] = o.unit_weight_kN_m3 ? json(*o.unit_weight_kN_m3) : json(nullptr);
  const auto& so = scene.search;
  json optimizer = {{"global_algorithm", so.optimizer.global_algorithm},
                    {"global_max_evaluations", so.optimizer.global_max_evaluations},
                    {"toe_global_evaluations", so.toe_global_evaluations},
                    {"max_box_growths", so.max_box_growths},
                    {"local_algorithm", so.optimizer.local_algorithm},
                    {"local_max_evaluations", so.optimizer.local_max_evaluations},
                    {"local_xtol_rel", so.optimizer.local_xtol_rel},
                    {"local_ftol_rel", so.optimizer.local_ftol_rel}};
  json failures = json::array();
  json notes = json::array();
  for (const la::FailureRecord& f : r.failures) {
    const la::Mechanism& m = f.mechanism;
    const la::Profile& before = r.profiles[static_cast<std::size_t>(f.index - 1)];
    json mech = {{"centre_over_H", xy(m.spiral.centre_m, h)},
                 {"r0_over_H", m.spiral.r0_m / h},
                 {"theta0_deg", m.theta0_rad / deg},
                 {"thetah_deg", m.thetah_rad / deg},
                 {"tan_phi", m.spiral.tan_phi},
                 {"upper_exit_over_H", xy(m.upper_exit.point_m, h)},
                 {"lower_exit_over_H", xy(m.lower_exit.point_m, h)},
                 {"lower_exit_at", lower_exit_kind(before, m)}};
    if (o.height_m) {
      mech["centre_m"] = xy(m.spiral.centre_m, 1.0);
      mech["r0_m"] = m.spiral.r0_m;
      mech["upper_exit_m"] = xy(m.upper_exit.point_m, 1.0);
      mech["lower_exit_m"] = xy(m.lower_exit.point_m, 1.0);
    }
    json fj = {{"index", f.index},
               {"c_over_gammaH", f.c_over_gammaH},
               {"gammaH_over_c", f.gammaH_over_c},
               {"critical_c_over_gammaH", f.critical_c_over_gammaH},
               {"cascade", f.cascade},
               {"L_over_H", f.L_over_H},
               {"block_area_over_H2", f.block_area_over_H2},
               {"at_search_bound", f.at_search_bound},
               {"mechanism", mech},
               {"search",
                {{"pass", f.search.pass},
                 {"global", pass_json(f.search.global.global)},
                 {"local", pass_json(f.search.local.local)},
                 {"box_growth", f.search.box_growth},
                 {"evaluations_all_passes", f.evaluations}}}};
    if (dimensional(o)) fj["cohesion_kPa"] = f.cohesion_Pa / 1e3;
    if (o.height_m) fj["L_m"] = f.L_over_H * h;
    if (cs.mode != la::CrackMode::none) {
      fj["crack"] = m.cracked() ? json{{"depth_over_H", f.crack_depth_over_H},
                                       {"depth_at_search_bound", f.crack_depth_at_bound},
                                       {"mouth_over_H", xy(m.crack_mouth_m, h)},
                                       {"tip_over_H", xy(m.crack_tip_m, h)},
                                       {"theta_tip_deg", m.theta_tip_rad / deg},
                                       {"opening_over_H2", m.crack_opening_m2 / (h * h)},
                                       {"spiral_dissipation_over_H2", m.dissipation_m2 / (h * h)},
                                       {"cutoff_dissipation_over_cH2", m.crack_dissipation_m2 / (h * h)},
                                       {"cutoff_dissipation_over_gammaH3", m.crack_cutoff_work_m3 / (h * h * h)}}
                                : json(nullptr);
      if (f.crack_depth_at_bound)
        notes.push_back("failure " + std::to_string(f.index) +
                        ": the most critical crack is as deep as searched (-> H): the supremum of a block of vanishing "
                        "width at the face (a thin column), approached, not reached");
    }
    if (const std::size_t k = static_cast<std::size_t>(f.index - 1); k < windows.size()) {
      const la::LWindow& w = windows[k];
      fj["L_over_H_window"] = w.found ? json::array({w.L_over_H_lo, w.L_over_H_hi}) : json(nullptr);
      fj["L_over_H_window_details"] = window_json(w);
      if (w.found && w.second_region)
        notes.push_back("failure " + std::to_string(f.index) + ": " + w.message);
    }
    failures.push_back(fj);
    if (f.at_search_bound)
      notes.push_back("failure " + std::to_string(f.index) +
                      ": the optimum lies on an outer bound of the largest search box; a mechanism outside it may be "
                      "more critical");
  }
  json unbounded = nullptr;
  if (r.unbounded_failure) {
    const la::UnboundedFailure& u = *r.unbounded_failure;
    unbounded = {{"index", u.index},
                 {"c_over_gammaH", u.c_over_gammaH},
                 {"gammaH_over_c", u.gammaH_over_c},
                 {"critical_c_over_gammaH", u.critical_c_over_gammaH},
                 {"cascade", u.cascade},
                 {"mechanism", "a circle of unbounded depth: no finite block, no retreat"}};
    if (dimensional(o)) unbounded["cohesion_kPa"] = u.cohesion_Pa / 1e3;
    notes.push_back("failure " + std::to_string(u.index) +
                    ": a circle of unbounded depth (soil to any depth, phi = 0: Taylor's gamma H/c = 5.52) needs more "
                    "cohesion than any finite mechanism; its c/(gamma H) is the supremum the circles approach as they "
                    "deepen, and the sequence ends there");
  }
  optimizer["status_help"] =
      "global status MAXEVAL_REACHED: the global pass spent its evaluation budget (normal for the DIRECT "
      "algorithms, which have no other stop); local XTOL_REACHED / FTOL_REACHED: the polish converged; "
      "ROUNDOFF_LIMITED: it stopped at rounding, the point is still usable; any negative status code is an error";
  return {{"command", "bound"},
          {"inputs", inputs},
          {"optimizer", optimizer},
          {"failures", failures},
          {"unbounded_failure", unbounded},
          {"stop_reason", std::string(la::to_string(r.stop))},
          {"stop_message", r.stop_message},
          {"evaluations", r.evaluations},
          {"wall_time_s", r.wall_time_s},
          {"notes", notes}};
}

std::string sequence_table(const BoundInputs& o, const la::SequenceResult& r, const std::vector<la::LWindow>& windows) {
  using text::format;
  const bool dim = dimensional(o);
  std::string s = "demla bound: log-spiral upper bound, uniform weathering with strong erosion\n";
  s += format("  phi = %g deg, beta = %g deg", o.phi_deg, o.beta_deg);
  if (o.height_m) s += format(", H = %g m", *o.height_m);
  if (o.unit_weight_kN_m3) s += format(", gamma = %g kN/m3", *o.unit_weight_kN_m3);
  if (o.kh != 0.0) s += format(", kh = %g (pseudo-static)", o.kh);
  const la::CrackSearch& cs = r.scene.search.crack;
  if (cs.mode == la::CrackMode::given_depth) s += format(", crack d/H = %g", cs.depth_over_H);
  if (cs.mode == la::CrackMode::free_depth) s += ", crack of the most critical depth";
  if (o.tension_cutoff_kPa) s += format(" against a tension cut-off T = %g kPa", *o.tension_cutoff_kPa);
  else if (cs.mode != la::CrackMode::none) s += " (open)";
  s += "\n\n";
  s += format("  %3s  %11s  %10s  %7s", "#", "c/(gamma H)", "gamma H/c", "L/H");
  if (dim) s += format("  %9s", "c (kPa)");
  s += format("  %7s  %-17s  %8s  %8s  %6s", "cascade", "lower exit x/H,y/H", "theta0", "thetah", "evals");
  if (o.L_window) s += format("  %-17s", text::format("L/H within %g %%", 100.0 * *o.L_window).c_str());
  const bool cracked = r.scene.search.crack.mode != la::CrackMode::none;
  if (cracked) s += format("  %9s", "crack d/H");
  s += "\n";
  for (const la::FailureRecord& f : r.failures) {
    const la::Mechanism& m = f.mechanism;
    const double h = r.scene.height_m;
    // %g: c/(gamma H) reaches 1e-8 for phi near beta, c in kPa any size with H.
    s += format("  %3d  %11.6g  %10.5g  %7.4f", f.index, f.c_over_gammaH, f.gammaH_over_c, f.L_over_H);
    if (dim) s += format("  %9.4g", f.cohesion_Pa / 1e3);
    const std::string exit_xy = format("%.4f,%.4f", m.lower_exit.point_m.x() / h, m.lower_exit.point_m.y() / h);
    const std::string widened =
        f.widenings > 0 ? "  (search box widened " + std::to_string(f.widenings) + "x)" : std::string();
    std::string window;
    if (const std::size_t k = static_cast<std::size_t>(f.index - 1); o.L_window && k < windows.size()) {
      const la::LWindow& w = windows[k];
      window = w.found ? format("  [%.4f, %.4f]%s", w.L_over_H_lo, w.L_over_H_hi,
                                w.second_region ? " (and a second region)" : "")
                       : "  none (" + w.message + ")";
    }
    std::string crack;
    if (cracked) crack = format("  %9.4f%s", f.crack_depth_over_H, f.crack_depth_at_bound ? " (-> H: a thin column)" : "");
    s += format("  %7s  %-17s  %8.3f  %8.3f  %6d%s%s%s%s\n", f.cascade ? "yes" : "no", exit_xy.c_str(), m.theta0_rad / deg,
                m.thetah_rad / deg, f.evaluations, window.c_str(), crack.c_str(),
                f.at_search_bound ? "  (at search bound)" : "", widened.c_str());
  }
  if (r.unbounded_failure) {
    const la::UnboundedFailure& u = *r.unbounded_failure;
    s += format("  %3d  %11.6g  %10.5g  %7s", u.index, u.c_over_gammaH, u.gammaH_over_c, "-");
    if (dim) s += format("  %9.4g", u.cohesion_Pa / 1e3);
    s += format("  %7s  a circle of unbounded depth: no finite block\n", u.cascade ? "yes" : "no");
  }
  s += format("\n  stop: %s (%s); %.1f ms, %d evaluations\n", std::string(la::to_string(r.stop)).c_str(),
              r.stop_message.c_str(), r.wall_time_s * 1e3, r.evaluations);
  return s;
}

// The factor of safety's lines of the table.
std::string factor_table(const BoundRun& run) {
  using text::format;
  const BoundInputs& o = run.inputs;
  const la::FactorOfSafetyResult& fos = *run.factor;
  const double c_pa = *o.cohesion_kPa * 1e3;
  const double f = fos.factor;
  std::string s = "demla bound: factor of safety (strength reduction: c/F and tan(phi)/F just critical)\n";
  s += format("  c = %g kPa, phi = %g deg, beta = %g deg, H = %g m, gamma = %g kN/m3", *o.cohesion_kPa, o.phi_deg,
              o.beta_deg, *o.height_m, *o.unit_weight_kN_m3);
  if (o.kh != 0.0) s += format(", kh = %g (pseudo-static)", o.kh);
  if (o.crack_depth_over_H) s += format(", crack d/H = %g", *o.crack_depth_over_H);
  else if (o.cracked()) s += ", crack of the most critical depth";
  if (o.tension_cutoff_kPa) s += format(" against T = %g kPa (T/c kept)", *o.tension_cutoff_kPa);
  else if (o.cracked()) s += " (open)";
  s += format("\n  F = %.6f", f);
  if (f > 0.0) {
    s += format(": just critical at c/F = %.4f kPa and phi_F = %.4f deg, ", fos.cohesion_factored_Pa / 1e3,
                fos.phi_factored_deg);
    if (f > 1.0) s += "its strengths reduced by F: it stands";
    else if (f < 1.0) s += "its strengths increased by 1/F: it fails at its own";
    else s += "its own strengths";
  }
  s += "\n";
  if (fos.limit == la::FactorLimit::root && fos.critical.found && fos.critical.extent == la::Extent::finite)
    s += format("  mechanism theta0 = %.3f, thetah = %.3f deg, L/H = %.4f\n", fos.critical.mechanism.theta0_rad / deg,
                fos.critical.mechanism.thetah_rad / deg, fos.critical.L_over_H);
  if (fos.limit != la::FactorLimit::root) s += format("  %s\n", fos.message.c_str());
  const la::FirstFailure& own = fos.at_own_strength;
  const double crit_pa = fos.critical_cohesion_Pa;
  const char* deep = own.extent == la::Extent::infinite_size ? " (a circle of unbounded depth)" : "";
  if (!own.found)
    s += format("  uniform weathering (phi kept): %s\n\n", run.no_sequence.c_str());
  else if (c_pa >= crit_pa)
    s += format("  uniform weathering (phi kept): first failure at c = %.3f kPa%s, a drop of %.3f kPa (%.2f %% of c)\n\n",
                crit_pa / 1e3, deep, (c_pa - crit_pa) / 1e3, 100.0 * (c_pa - crit_pa) / c_pa);
  else
    s += format("  already unstable at its own phi: the first failure needs c = %.3f kPa%s, %.3f kPa more than c\n\n",
                crit_pa / 1e3, deep, (crit_pa - c_pa) / 1e3);
  return s;
}

// Data files and the gnuplot scripts of the figure; returns the render script's name.
std::string write_figure(const fs::path& dir, const BoundInputs& o, const la::SequenceResult& r) {
  const double h = r.scene.height_m;
  const la::Profile& last = r.profiles.back();
  const double x_lo = std::min(-0.2, last.toe_m().x() / h - 0.2);
  const double x_hi = last.crest_m().x() / h + 0.4;
  double y_lo = -0.05;
  auto clip = [&](const la::Vec2& p) { return p.x() / h >= x_lo && p.x() / h <= x_hi; };
  {
    std::ostringstream out;
    out << "# x/H y/H; one block per profile (index 0 intact, k after failure k)\n";
    for (const la::Profile& p : r.profiles) {
      for (const la::Vec2& q : p.sample(0.005)) {
        if (!clip(q)) continue;
        out << q.x() / h << ' ' << q.y() / h << '\n';
        y_lo = std::min(y_lo, q.y() / h - 0.05);
      }
      out << "\n\n";
    }
    write_file(dir / "bound_profiles.dat", out.str());
  }
  {
    std::ostringstream out;
    out << "# x/H y/H; one block per failure spiral, upper exit (or crack mouth, down the crack) to lower exit\n";
    for (const la::FailureRecord& f : r.failures) {
      const la::Mechanism& m = f.mechanism;
      const int n = 200;
      const double from = m.cracked() ? m.theta_tip_rad : m.theta0_rad;
      if (m.cracked()) out << m.crack_mouth_m.x() / h << ' ' << m.crack_mouth_m.y() / h << '\n';
      for (int i = 0; i <= n; ++i) {
        const la::Vec2 q = m.spiral.point_m(from + (m.thetah_rad - from) * i / n);
        out << q.x() / h << ' ' << q.y() / h << '\n';
      }
      out << "\n\n";
    }
    write_file(dir / "bound_spirals.dat", out.str());
  }
  const std::size_t last_index = r.profiles.size() - 1;
  {
    std::ostringstream gp;
    gp << "# Successive failures by the log-spiral upper bound (cf. Utili & Nova 2008, figure 19).\n"
       << "# Run in this folder: gnuplot bound.gp\n"
       << "phi = " << o.phi_deg << "\n"
       << "set title sprintf('Log-spiral upper bound, uniform weathering, strong erosion: phi = %g deg, beta = "
       << o.beta_deg << " deg, " << r.failures.size() << " failures', phi)\n"
       << "set xlabel 'x / H'\nset ylabel 'y / H'\nset size ratio -1\nset key bottom right\n"
       << "set xrange [" << x_lo << ":" << x_hi << "]\nset yrange [" << y_lo << ":1.15]\n"
       << "set grid lc rgb '#e0e0e0'\n"
       << "plot 'bound_spirals.dat' using 1:2 with lines lc rgb '#909090' lw 1 title 'failure spirals', \\\n"
       << "     'bound_profiles.dat' index 0 using 1:2 with lines lc rgb '#606060' dt 2 lw 1 title 'intact slope', \\\n"
       << "     'bound_profiles.dat' index " << last_index
       << " using 1:2 with lines lc rgb 'black' lw 2.5 title 'final profile', \\\n"
       << "     (x >= 0 && x * tan(phi * pi / 180) <= 1 ? x * tan(phi * pi / 180) : 1/0) with lines lc rgb "
          "'#3070c0' dt 4 title 'angle phi from the toe'\n";
    write_file(dir / "bound.gp", gp.str());
  }
  write_file(dir / "bound_render.gp",
             "# Renders bound.gp to PNG and SVG.\n"
             "set terminal pngcairo size 1200,700 enhanced font 'sans,11'\nset output 'bound.png'\nload 'bound.gp'\n"
             "set terminal svg size 1200,700 enhanced font 'sans,11'\nset output 'bound.svg'\nreplot\nset output\n");
  return "bound_render.gp";
}

constexpr const char* kOutFiles[] = {"bound.json",         "bound.csv",        "bound_columns.txt", "bound.gp",
                                     "bound_render.gp",    "bound_profiles.dat", "bound_spirals.dat",
                                     "bound.png",          "bound.svg",        "bound_gnuplot.log"};

constexpr const char* kChartFiles[] = {"chart.json", "chart.csv",     "chart.gp",  "chart_render.gp", "chart.dat",
                                       "chart.png",  "chart.svg",     "chart_gnuplot.log"};

}  // namespace

// ---- Inputs --------------------------------------------------------------------------------

const char* to_string(BoundSolve s) {
  switch (s) {
    case BoundSolve::factor: return "factor";
    case BoundSolve::height: return "height";
    case BoundSolve::cohesion: break;
  }
  return "cohesion";
}

std::vector<double> parse_bound_angles(const std::string& text, const std::string& key, bool allow_range) {
  const bool phi = key == "phi_deg";
  const std::string range = phi ? "[0, 90)" : "(0, 90]";
  const auto number = [&](const std::string& t) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(t, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != t.size() || t.empty() || !std::isfinite(v))
      throw BoundInputError(key, "value '" + text + "' is not a finite number in " + range +
                                     std::string(allow_range ? " (or A:B:STEP)" : ""));
    return v;
  };
  std::vector<double> v;
  if (text.find(':') == std::string::npos) {
    v = {number(text)};
  } else {
    if (!allow_range) throw BoundInputError(key, "a range A:B:STEP ('" + text + "') needs --chart");
    const std::size_t c1 = text.find(':');
    const std::size_t c2 = text.find(':', c1 + 1);
    if (c2 == std::string::npos) throw BoundInputError(key, "value '" + text + "' is not A:B:STEP");
    const double a = number(text.substr(0, c1));
    const double b = number(text.substr(c1 + 1, c2 - c1 - 1));
    const double step = number(text.substr(c2 + 1));
    if (!(step > 0.0) || !(b >= a) || (b - a) / step > 10000.0)
      throw BoundInputError(key, "range '" + text + "' must have A <= B, STEP > 0 and at most 10001 values");
    const auto n = static_cast<long>(std::floor((b - a) / step * (1.0 + 1e-12)));
    for (long i = 0; i <= n; ++i) v.push_back(a + static_cast<double>(i) * step);
  }
  return v;
}

void check_bound_angles(const std::vector<double>& values, const std::string& key) {
  const bool phi = key == "phi_deg";
  for (double x : values)
    if (phi ? !(x >= 0.0 && x < 90.0) : !(x > 0.0 && x <= 90.0))
      throw BoundInputError(key, "value " + text::significant(x) + " is not a finite number in " +
                                     (phi ? "[0, 90)" : "(0, 90]"));
}

std::string beyond_tan_phi(double kh, double phi_deg) {
  return "kh = " + text::significant(kh) + " exceeds tan(phi) = " + text::significant(std::tan(phi_deg * deg)) +
         ": the level ground itself fails under this horizontal load, so no cohesion holds the slope (the upper "
         "bound is unbounded)";
}

void check_bound_inputs(const BoundInputs& o) {
  using text::significant;
  // A factor of safety is defined for any face; a critical cohesion or height only for one
  // that needs cohesion, and only when some cohesion holds it.
  if (o.solve != BoundSolve::factor && !la::face_needs_cohesion(o.phi_deg, o.beta_deg, o.kh)) {
    if (o.kh == 0.0)
      throw BoundInputError("beta_deg", "value " + significant(o.beta_deg) + " must be steeper than --phi-deg " +
                                            significant(o.phi_deg) + ": in (" + significant(o.phi_deg) + ", 90]");
    const std::string lo = significant(o.phi_deg - std::atan(o.kh) / deg);
    throw BoundInputError("beta_deg", "value " + significant(o.beta_deg) +
                                          " must be steeper than --phi-deg minus atan(--kh) = " + lo +
                                          " (else the face stands without cohesion): in (" + lo + ", 90]");
  }
  if (o.solve != BoundSolve::factor && o.kh > std::tan(o.phi_deg * deg))
    throw BoundInputError("kh", beyond_tan_phi(o.kh, o.phi_deg) + "; a factor of safety (--cohesion-kPa) is still defined");
  if (o.unit_weight_kN_m3 && !std::isfinite(*o.unit_weight_kN_m3 * 1e3))
    throw BoundInputError("unit_weight_kN_m3", "value " + significant(*o.unit_weight_kN_m3) + " overflows in N/m3: in (0, " +
                                                   significant(std::numeric_limits<double>::max() / 1e3) + "]");
  if (o.cohesion_kPa && !std::isfinite(*o.cohesion_kPa * 1e3))
    throw BoundInputError("cohesion_kPa", "value " + significant(*o.cohesion_kPa) + " overflows in Pa");
  // Cohesions are c/(gamma H) times gamma H: gamma H and c/(gamma H) must be normal numbers.
  if (o.height_m && o.unit_weight_kN_m3) {
    const double gamma_h = *o.unit_weight_kN_m3 * 1e3 * *o.height_m;
    if (!std::isfinite(gamma_h) || !(gamma_h >= std::numeric_limits<double>::min()))
      throw BoundInputError("height_m", "value " + significant(*o.height_m) + " with --unit-weight-kN-m3 " +
                                            significant(*o.unit_weight_kN_m3) + ": gamma H = " + significant(gamma_h) +
                                            " Pa " + (std::isfinite(gamma_h) ? "underflows" : "overflows") +
                                            " (their product must be a normal number of Pa)");
    if (o.cohesion_kPa && *o.cohesion_kPa > 0.0) {
      const double ratio = *o.cohesion_kPa * 1e3 / gamma_h;
      if (!std::isfinite(ratio) || !(ratio >= std::numeric_limits<double>::min()))
        throw BoundInputError("cohesion_kPa", "value " + significant(*o.cohesion_kPa) + ": c/(gamma H) = " +
                                                  significant(ratio) +
                                                  (std::isfinite(ratio) ? " underflows" : " overflows") +
                                                  " with --height-m " + significant(*o.height_m) +
                                                  " and --unit-weight-kN-m3 " + significant(*o.unit_weight_kN_m3));
    }
  }
  if (o.L_window && !text::in_finite_range(*o.L_window, 0.0, true, 1.0, true))
    throw BoundInputError("L_window", "value " + significant(*o.L_window) + " is not a finite number " +
                                          text::finite_range(0.0, true, 1.0, true));
  if (o.crack_depth_over_H && !text::in_finite_range(*o.crack_depth_over_H, 0.0, false, 1.0, true))
    throw BoundInputError("crack_depth_over_H", "value " + significant(*o.crack_depth_over_H) +
                                                    " is not a finite number " + text::finite_range(0.0, false, 1.0, true));
  if (o.crack_depth_over_H && o.crack_open)
    throw BoundInputError("crack", "'open' searches the crack's depth: leave out --crack-depth-over-H");
  if (o.tension_cutoff_kPa && !text::in_finite_range(*o.tension_cutoff_kPa, 0.0, false, std::numeric_limits<double>::infinity(), true))
    throw BoundInputError("tension_cutoff_kPa", "value " + significant(*o.tension_cutoff_kPa) + " is not a finite number " +
                                                    text::finite_range(0.0, false, std::numeric_limits<double>::infinity(), true));
  if (o.tension_cutoff_kPa && o.solve == BoundSolve::cohesion && !(o.height_m && o.unit_weight_kN_m3))
    throw BoundInputError("tension_cutoff_kPa", "a critical cohesion against a cut-off in kPa needs --height-m and "
                                                "--unit-weight-kN-m3 (T / (gamma H))");
  if (o.tension_cutoff_kPa && o.solve != BoundSolve::cohesion && o.cohesion_kPa && !(*o.cohesion_kPa > 0.0))
    throw BoundInputError("tension_cutoff_kPa", "a factor of safety or critical height against a cut-off needs "
                                                "--cohesion-kPa > 0 (T / c)");
  // Which inputs go with what is solved for.
  const std::string solve = to_string(o.solve);
  if (o.solve != BoundSolve::cohesion) {
    if (!o.cohesion_kPa) throw BoundInputError("solve", "'" + solve + "' needs --cohesion-kPa");
    if (!o.unit_weight_kN_m3) throw BoundInputError("solve", "'" + solve + "' needs --unit-weight-kN-m3");
  }
  if (o.solve == BoundSolve::factor && !o.height_m) throw BoundInputError("solve", "'factor' needs --height-m");
  if (o.solve == BoundSolve::height && o.height_m)
    throw BoundInputError("height_m", "is what --solve height computes: leave it out");
  if (o.solve == BoundSolve::cohesion && o.cohesion_kPa)
    throw BoundInputError("cohesion_kPa", "is what --solve cohesion computes: leave it out");
}

// ---- One slope -----------------------------------------------------------------------------

BoundRun run_bound(const BoundInputs& in) {
  BoundRun run;
  run.inputs = in;
  BoundInputs& o = run.inputs;
  la::SlopeInput slope;
  slope.phi_deg = o.phi_deg;
  slope.beta_deg = o.beta_deg;
  slope.height_m = o.height_m.value_or(1.0);
  slope.unit_weight_N_per_m3 = o.unit_weight_kN_m3.value_or(1.0) * 1e3;
  slope.cohesion_Pa = o.cohesion_kPa.value_or(0.0) * 1e3;
  slope.search.kh = o.kh;
  if (o.cracked()) {
    la::CrackSearch& cs = slope.search.crack;
    cs.mode = o.crack_depth_over_H ? la::CrackMode::given_depth : la::CrackMode::free_depth;
    cs.depth_over_H = o.crack_depth_over_H.value_or(0.0);
    // T / c for a factor of safety or a critical height (reduced with c), T / (gamma H) for a
    // critical cohesion.
    if (o.tension_cutoff_kPa && o.solve != BoundSolve::cohesion) cs.tension_over_c = *o.tension_cutoff_kPa / *o.cohesion_kPa;
    if (o.tension_cutoff_kPa && o.solve == BoundSolve::cohesion)
      cs.tension_over_gammaH = *o.tension_cutoff_kPa / (*o.unit_weight_kN_m3 * *o.height_m);
  }

  // Practice answers first: they may set H (the critical height) for the sequence.
  if (o.solve == BoundSolve::factor) {
    try {
      run.factor = la::factor_of_safety(slope);
    } catch (const std::invalid_argument& e) {
      run.failure = std::string("invalid input: ") + e.what();
      return run;
    }
    if (!run.factor->found) {
      run.failure = "no factor of safety: " + run.factor->message;
      return run;
    }
  } else if (o.solve == BoundSolve::height) {
    run.height = la::critical_height(slope);
    if (!run.height->found) {
      run.failure = "no critical height: " + run.height->message;
      return run;
    }
    o.height_m = run.height->height_m;
  }

  la::SequenceScene& scene = run.scene;
  scene.phi_deg = o.phi_deg;
  scene.beta_deg = o.beta_deg;
  scene.height_m = o.height_m.value_or(1.0);  // without H the geometry is in units of H
  scene.unit_weight_N_per_m3 = o.unit_weight_kN_m3.value_or(1.0) * 1e3;
  scene.failures = o.failures;
  scene.search.kh = o.kh;
  scene.search.crack = slope.search.crack;
  // A cut-off in kPa is T / (gamma H) of the sequence's H (the critical height's, when solved).
  if (o.tension_cutoff_kPa && o.solve != BoundSolve::cohesion) {
    scene.search.crack.tension_over_c = 0.0;
    scene.search.crack.tension_over_gammaH = *o.tension_cutoff_kPa / (*o.unit_weight_kN_m3 * scene.height_m);
  }
  // The weathering sequence at the slope's own phi; a factor-of-safety run needs it only when
  // the slope fails under weathering at all.
  if (run.factor && !run.factor->at_own_strength.found)
    run.no_sequence = run.factor->at_own_strength.extent == la::Extent::unbounded
                          ? beyond_tan_phi(o.kh, o.phi_deg)
                          : "the slope stands at its own phi without cohesion (beta + atan(kh) <= phi)";
  if (!run.no_sequence.empty()) return run;
  try {
    scene.validate();
  } catch (const std::invalid_argument& e) {
    run.failure = std::string("invalid input: ") + e.what();
    return run;
  }
  run.sequence = la::run_failure_sequence(scene);
  if (o.L_window) {
    la::WindowOptions wo;
    wo.fraction = *o.L_window;
    const la::SequenceResult& r = *run.sequence;
    const double crest0_x = r.profiles.front().crest_m().x();
    const double tan_phi = std::tan(scene.phi_deg * deg);
    for (const la::FailureRecord& f : r.failures) {
      // A crack of free depth: the window at the failure's own depth (L: its mouth).
      la::SearchOptions at = scene.search;
      if (at.crack.mode == la::CrackMode::free_depth) {
        at.crack.mode = la::CrackMode::given_depth;
        at.crack.depth_over_H = std::min(f.crack_depth_over_H, 1.0 - 1e-12);
      }
      run.windows.push_back(la::l_over_h_window(r.profiles[static_cast<std::size_t>(f.index - 1)], tan_phi,
                                                scene.height_m, at, f.mechanism, wo, crest0_x));
    }
  }
  // A run that computed nothing is a failed run, whatever it printed.
  if (run.sequence->computed_nothing())
    run.failure = "no failure computed: " + std::string(la::to_string(run.sequence->stop)) + " (" +
                  run.sequence->stop_message + ")";
  return run;
}

std::string bound_record_text(const BoundRun& run) {
  const BoundInputs& o = run.inputs;
  json j;
  if (run.sequence) {
    j = sequence_json(o, run.scene, *run.sequence, run.windows);
  } else {
    j = {{"command", "bound"},
         {"inputs", {{"phi_deg", o.phi_deg}, {"beta_deg", o.beta_deg}, {"kh", o.kh}, {"height_m", *o.height_m},
                     {"unit_weight_kN_m3", *o.unit_weight_kN_m3}, {"failures_requested", o.failures}}},
         {"failures", json::array()},
         {"unbounded_failure", nullptr},
         {"stop_reason", nullptr},
         {"stop_message", run.no_sequence},
         {"notes", json::array()}};
  }
  if (run.factor) {
    const la::FactorOfSafetyResult& fos = *run.factor;
    const double c_pa = *o.cohesion_kPa * 1e3;
    const bool has_critical = fos.at_own_strength.found;
    const double crit_pa = fos.critical_cohesion_Pa;
    const double f = fos.factor;
    const char* strengths = f > 1.0 ? "reduced" : f < 1.0 ? "increased" : "unchanged";
    const char* limit = fos.limit == la::FactorLimit::root             ? "root"
                        : fos.limit == la::FactorLimit::infinite_slope ? "infinite_slope"
                                                                        : "level_ground";
    j["inputs"]["cohesion_kPa"] = *o.cohesion_kPa;
    j["factor_of_safety"] = f;
    j["factor_of_safety_details"] = {
        {"definition", "strength reduction: c/F and tan(phi)/F just critical"},
        {"limit", limit},
        {"phi_factored_deg", fos.phi_factored_deg},
        {"cohesion_factored_kPa", fos.cohesion_factored_Pa / 1e3},
        {"strengths", strengths},
        {"mechanism", fos.critical.found && fos.critical.extent == la::Extent::finite
                          ? mechanism_over_H_json(fos.critical.mechanism, 1.0)
                          : json(nullptr)},
        {"crack_depth_over_H", fos.critical.found && fos.critical.extent == la::Extent::finite && o.cracked()
                                   ? json(fos.critical.mechanism.crack_depth_m)
                                   : json(nullptr)},
        {"critical_cohesion_kPa", has_critical ? json(crit_pa / 1e3) : json(nullptr)},
        {"cohesion_drop_to_first_failure_kPa", has_critical && c_pa >= crit_pa ? json((c_pa - crit_pa) / 1e3) : json(nullptr)},
        {"cohesion_drop_fraction", has_critical && c_pa >= crit_pa && c_pa > 0 ? json((c_pa - crit_pa) / c_pa) : json(nullptr)},
        {"cohesion_shortfall_kPa", has_critical && c_pa < crit_pa ? json((crit_pa - c_pa) / 1e3) : json(nullptr)},
        {"searches", fos.iterations},
        {"evaluations", fos.evaluations},
        {"message", fos.message}};
  }
  if (run.height) {
    j["inputs"]["cohesion_kPa"] = *o.cohesion_kPa;
    j["critical_height_m"] = run.height->height_m;
    j["critical_height_details"] = {{"gammaH_over_c", run.height->gammaH_over_c}, {"message", run.height->message}};
  }
  return j.dump(2) + "\n";
}

std::string bound_csv(const BoundRun& run) {
  const BoundInputs& o = run.inputs;
  const bool dim = dimensional(o);
  const double h = run.scene.height_m;
  std::ostringstream out;
  out << "index,c_over_gammaH,gammaH_over_c,critical_c_over_gammaH,cascade,L_over_H,cohesion_kPa,"
         "block_area_over_H2,centre_x_over_H,centre_y_over_H,r0_over_H,theta0_deg,thetah_deg,"
         "lower_exit_x_over_H,lower_exit_y_over_H,upper_exit_x_over_H,at_search_bound,evaluations,"
         "global_status,local_status,extent\n";
  if (!run.sequence) return out.str();
  const la::SequenceResult& r = *run.sequence;
  out.precision(10);
  for (const la::FailureRecord& f : r.failures) {
    const la::Mechanism& m = f.mechanism;
    out << f.index << ',' << f.c_over_gammaH << ',' << f.gammaH_over_c << ',' << f.critical_c_over_gammaH << ','
        << (f.cascade ? 1 : 0) << ',' << f.L_over_H << ',';
    if (dim) out << f.cohesion_Pa / 1e3;
    out << ',' << f.block_area_over_H2 << ',' << m.spiral.centre_m.x() / h << ',' << m.spiral.centre_m.y() / h << ','
        << m.spiral.r0_m / h << ',' << m.theta0_rad / deg << ',' << m.thetah_rad / deg << ','
        << m.lower_exit.point_m.x() / h << ',' << m.lower_exit.point_m.y() / h << ','
        << m.upper_exit.point_m.x() / h << ',' << (f.at_search_bound ? 1 : 0) << ',' << f.evaluations << ','
        << f.search.global.global.status << ',' << f.search.local.local.status << ",finite\n";
  }
  if (r.unbounded_failure) {  // no mechanism: its geometry columns are empty
    const la::UnboundedFailure& u = *r.unbounded_failure;
    out << u.index << ',' << u.c_over_gammaH << ',' << u.gammaH_over_c << ',' << u.critical_c_over_gammaH << ','
        << (u.cascade ? 1 : 0) << ",,";
    if (dim) out << u.cohesion_Pa / 1e3;
    out << ",,,,,,,,,,0,,,,infinite_size\n";
  }
  return out.str();
}

std::string bound_csv_columns() {
  return "bound.csv: one row per failure of `demla bound` (uniform weathering with strong erosion), in order.\n"
         "Lengths in units of the original height H; angles in degrees, measured clockwise from +x about the\n"
         "spiral's centre (x into the soil, y up, the original toe at the origin).\n\n"
         "index                   failure 1, 2, ...\n"
         "c_over_gammaH           cohesion at which it happens, over gamma H\n"
         "gammaH_over_c           its inverse, the stability number\n"
         "critical_c_over_gammaH  the profile's own critical value (above c_over_gammaH in a cascade)\n"
         "cascade                 1: it fails at once, at the previous failure's cohesion\n"
         "L_over_H                crest retreat from the original crest (empty: no finite block)\n"
         "cohesion_kPa            c_over_gammaH x gamma H (empty without --height-m and --unit-weight-kN-m3)\n"
         "block_area_over_H2      area of the block that falls\n"
         "centre_x_over_H, centre_y_over_H, r0_over_H   the log spiral's centre and its radius at the upper exit\n"
         "theta0_deg, thetah_deg  spiral angles of the upper exit (on the top) and the lower exit\n"
         "lower_exit_x_over_H, lower_exit_y_over_H, upper_exit_x_over_H   the exits\n"
         "at_search_bound         1: the optimum sits on an outer bound of the largest search box; a larger\n"
         "                        mechanism may need more cohesion (the value is a lower estimate)\n"
         "evaluations             objective evaluations of its search, over all passes\n"
         "global_status           the global pass's NLopt status: MAXEVAL_REACHED means it spent its\n"
         "                        evaluation budget, which is how the DIRECT algorithms end (normal)\n"
         "local_status            the local polish's NLopt status: XTOL_REACHED or FTOL_REACHED (converged),\n"
         "                        MAXEVAL_REACHED (budget spent before converging), ROUNDOFF_LIMITED (stopped\n"
         "                        at rounding; the point is usable); negative NLopt codes are errors and\n"
         "                        stop the run\n"
         "extent                  finite; infinite_size: a circle of unbounded depth (phi = 0) needs more\n"
         "                        cohesion than any finite mechanism: no block, the sequence ends\n";
}

std::string bound_table(const BoundRun& run) {
  std::string s;
  if (run.factor) s += factor_table(run);
  if (run.height)
    s += text::format("demla bound: critical height H_cr = %.6g m (gamma H/c = %.4f) for c = %g kPa, gamma = %g kN/m3\n\n",
                      run.height->height_m, run.height->gammaH_over_c, *run.inputs.cohesion_kPa,
                      *run.inputs.unit_weight_kN_m3);
  if (run.shows_sequence()) s += sequence_table(run.inputs, *run.sequence, run.windows);
  return s;
}

std::span<const char* const> bound_output_files() { return kOutFiles; }

std::string write_bound_outputs(const fs::path& dir, const BoundRun& run, const std::string& record_text) {
  write_file(dir / "bound.json", record_text);
  write_file(dir / "bound.csv", bound_csv(run));
  write_file(dir / "bound_columns.txt", bound_csv_columns());
  return run.sequence ? write_figure(dir, run.inputs, *run.sequence) : std::string();
}

std::string bound_stop_note(const BoundRun& run) {
  if (!run.sequence || !run.shows_sequence()) return "";
  const la::SequenceResult& r = *run.sequence;
  const std::size_t got = r.failures.size() + (r.unbounded_failure ? 1 : 0);
  if (r.stop == la::StopReason::completed || got >= static_cast<std::size_t>(run.inputs.failures)) return "";
  return "stopped after " + std::to_string(got) + " of " + std::to_string(run.inputs.failures) +
         " failures: " + r.stop_message;
}

std::string bound_search_bound_warning(const BoundRun& run) {
  if (!run.sequence) return "";
  // An optimum on the search box's outer bound is an upper bound of that box only: say so.
  std::string on_bound;
  for (const la::FailureRecord& f : run.sequence->failures)
    if (f.at_search_bound) on_bound += (on_bound.empty() ? "" : ", ") + std::to_string(f.index);
  if (on_bound.empty()) return "";
  const bool one = on_bound.find(',') == std::string::npos;
  return std::string("warning: failure") + (one ? "" : "s") + " " + on_bound + " lie" + (one ? "s" : "") +
         " on an outer bound of the largest search box: a mechanism outside it may need more cohesion";
}

// ---- A stability chart ---------------------------------------------------------------------

double available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kb = 0.0;
  std::string unit;
  while (in >> key >> kb >> unit)
    if (key == "MemAvailable:") return kb * 1024.0;
  return 0.0;
}

std::string chart_size_refusal(std::size_t phis, std::size_t betas, double have) {
  const double points_in_all = double(phis) * double(betas);
  const double need = points_in_all * kChartBytesPerPoint;
  if (!(have > 0.0 && need > 0.5 * have)) return "";
  return text::format("%.0f points (%zu phi x %zu beta) need about %.1f GB (%.1f KB each), more than half the %.1f GB "
                      "of memory available: use coarser steps or fewer values",
                      points_in_all, phis, betas, need / 1e9, kChartBytesPerPoint / 1e3, have / 1e9);
}

ChartProgress::ChartProgress(std::size_t total, bool quiet)
    : total_(total), quiet_(quiet), tty_(isatty(fileno(stderr)) != 0), t0_(Clock::now()), last_(t0_) {}

void ChartProgress::operator()(std::size_t done, std::size_t total) {
  if (quiet_) return;
  const auto now = Clock::now();
  const double since = std::chrono::duration<double>(now - t0_).count();
  const bool final = done == total;
  if (!final && (since < 2.0 || std::chrono::duration<double>(now - last_).count() < (tty_ ? 0.25 : 10.0))) return;
  if (final && !shown_ && total_ < 1000) return;  // a small chart: no progress to report
  last_ = now;
  shown_ = true;
  const std::string line = text::format("%zu of %zu points (%.0f %%), %.1f s", done, total,
                                        100.0 * double(done) / double(total), since);
  if (tty_) std::fprintf(stderr, "\r\033[K%s%s", line.c_str(), final ? "\n" : "");
  else std::fprintf(stderr, "demla bound --chart: %s\n", line.c_str());
  std::fflush(stderr);
}

BoundChart run_bound_chart(const la::ChartGrid& grid) {
  BoundChart c;
  c.grid = grid;
  c.result = la::stability_chart(grid);
  for (const la::ChartPoint& p : c.result.points) {
    c.applicable += p.applicable ? 1 : 0;
    c.computed += p.first.found ? 1 : 0;
    c.unbounded += !p.first.found && p.first.extent == la::Extent::unbounded ? 1 : 0;
  }
  return c;
}

namespace {
double chart_rate(const BoundChart& c) {
  return c.result.wall_time_s > 0 ? double(c.computed) / c.result.wall_time_s : 0.0;
}
}  // namespace

std::string bound_chart_record_text(const BoundChart& c) {
  const double kh = c.grid.search.kh;
  json points = json::array();
  for (const la::ChartPoint& p : c.result.points) {
    json pj = {{"phi_deg", p.phi_deg}, {"beta_deg", p.beta_deg}, {"applicable", p.applicable}};
    if (p.applicable) pj["extent"] = std::string(la::to_string(p.first.extent));
    if (p.first.found) {
      pj["gammaH_over_c"] = p.gammaH_over_c();
      pj["c_over_gammaH"] = p.first.c_over_gammaH;
      pj["pass"] = p.first.pass;
      pj["at_search_bound"] = p.first.at_search_bound;
      if (p.first.extent == la::Extent::finite) {
        pj["L_over_H"] = p.first.L_over_H;
        pj["mechanism"] = mechanism_over_H_json(p.first.mechanism, 1.0);
        if (c.grid.search.crack.mode != la::CrackMode::none) pj["crack_depth_over_H"] = p.first.mechanism.crack_depth_m;
      } else {
        pj["L_over_H"] = nullptr;
        pj["mechanism"] = nullptr;
        pj["reason"] = "the supremum, approached by circles deepening without bound (no finite mechanism)";
      }
    } else {
      pj["gammaH_over_c"] = nullptr;
      pj["reason"] = !p.applicable ? std::string(kh > 0.0 ? "beta + atan(kh) <= phi: stands without cohesion"
                                                          : "beta <= phi: stands without cohesion")
                     : p.first.extent == la::Extent::unbounded ? beyond_tan_phi(kh, p.phi_deg)
                                                                : p.first.message;
    }
    points.push_back(pj);
  }
  const json j = {{"command", "bound"},         {"mode", "chart"},
                  {"phi_deg", c.grid.phi_deg},  {"beta_deg", c.grid.beta_deg}, {"kh", kh},
                  {"crack", {{"mode", std::string(la::to_string(c.grid.search.crack.mode))},
                             {"depth_over_H", c.grid.search.crack.depth_over_H}}},
                  {"points", points},           {"points_computed", c.computed},
                  {"wall_time_s", c.result.wall_time_s}, {"threads", c.result.threads_used},
                  {"first_failures_per_s", chart_rate(c)}, {"evaluations", c.result.evaluations}};
  return j.dump(2) + "\n";
}

std::string bound_chart_csv(const BoundChart& c) {
  std::ostringstream out;
  out << "phi_deg,beta_deg,gammaH_over_c,c_over_gammaH,L_over_H,pass,at_search_bound,extent\n";
  out.precision(10);
  for (const la::ChartPoint& p : c.result.points) {
    out << p.phi_deg << ',' << p.beta_deg << ',';
    if (p.first.found) {
      out << p.gammaH_over_c() << ',' << p.first.c_over_gammaH << ',';
      if (p.first.extent == la::Extent::finite) out << p.first.L_over_H;
      out << ',' << p.first.pass << ',' << (p.first.at_search_bound ? 1 : 0);
    } else {
      out << ",,,,";
    }
    out << ',' << (p.applicable ? la::to_string(p.first.extent) : "") << '\n';
  }
  return out.str();
}

std::string bound_chart_table(const BoundChart& c) {
  using text::format;
  const std::vector<double>& phis = c.grid.phi_deg;
  const std::vector<double>& betas = c.grid.beta_deg;
  std::string s = "demla bound --chart: stability number gamma H / c of straight slopes (log-spiral upper bound)";
  const la::CrackSearch& cs = c.grid.search.crack;
  if (cs.mode == la::CrackMode::given_depth) s += format(", an open crack of depth %g H", cs.depth_over_H);
  if (cs.mode == la::CrackMode::free_depth) s += ", an open crack of the most critical depth";
  s += "\n\n";
  s += format("  %8s", "beta\\phi");
  for (double p : phis) s += format("  %9g", p);
  s += "\n";
  bool starred = false, deep = false;
  for (std::size_t jb = 0; jb < betas.size(); ++jb) {
    s += format("  %8g", betas[jb]);
    for (std::size_t ip = 0; ip < phis.size(); ++ip) {
      const la::ChartPoint& p = c.result.points[ip * betas.size() + jb];
      if (p.first.found) {
        // * on an outer bound of the largest search box (as the CSV's at_search_bound);
        // ^ the supremum of circles of unbounded depth.
        const char* mark = p.first.at_search_bound ? "*" : p.first.extent == la::Extent::infinite_size ? "^" : " ";
        starred = starred || p.first.at_search_bound;
        deep = deep || p.first.extent == la::Extent::infinite_size;
        s += format("  %8.4f%s", p.gammaH_over_c(), mark);
      } else {
        s += format("  %8s ", !p.applicable ? "-" : p.first.extent == la::Extent::unbounded ? "unbounded" : "none");
      }
    }
    s += "\n";
  }
  if (starred)
    s += "\n  * on an outer bound of the largest search box: a larger mechanism may need more cohesion (the "
         "value is an upper estimate of gamma H / c)\n";
  if (deep)
    s += "\n  ^ approached by circles of unbounded depth (phi = 0, soil to any depth: Taylor's 5.52); no "
         "finite mechanism reaches it\n";
  if (c.unbounded > 0)
    s += format("\n  unbounded: kh = %g exceeds tan(phi): the level ground itself fails, no cohesion holds the "
                "slope\n",
                c.grid.search.kh);
  s += format("\n  %zu points (%zu needing cohesion) in %.3f s on %d threads: %.0f first failures per second\n",
              c.result.points.size(), c.applicable, c.result.wall_time_s, c.result.threads_used, chart_rate(c));
  return s;
}

std::span<const char* const> bound_chart_output_files() { return kChartFiles; }

std::string write_bound_chart_outputs(const fs::path& dir, const BoundChart& c, const std::string& record_text) {
  const std::vector<double>& phis = c.grid.phi_deg;
  const std::vector<double>& betas = c.grid.beta_deg;
  write_file(dir / "chart.json", record_text);
  write_file(dir / "chart.csv", bound_chart_csv(c));
  {
    // One block per phi: beta, gamma H / c (points without a value left out).
    std::ostringstream out;
    out << "# beta_deg gammaH_over_c; one block per phi\n";
    for (std::size_t ip = 0; ip < phis.size(); ++ip) {
      out << "# phi = " << phis[ip] << "\n";
      for (std::size_t jb = 0; jb < betas.size(); ++jb) {
        const la::ChartPoint& p = c.result.points[ip * betas.size() + jb];
        if (p.first.found) out << p.beta_deg << ' ' << p.gammaH_over_c() << '\n';
      }
      out << "\n\n";
    }
    write_file(dir / "chart.dat", out.str());
  }
  {
    std::ostringstream gp;
    gp << "# Stability chart by the log-spiral upper bound (cf. Chen 1975). Run here: gnuplot chart.gp\n"
       << "set title 'Stability number of straight slopes, log-spiral upper bound'\n"
       << "set xlabel 'slope angle beta (deg)'\nset ylabel 'gamma H / c'\nset logscale y\n"
       << "set grid lc rgb '#e0e0e0'\nset key outside right title 'phi (deg)'\nplot \\\n";
    for (std::size_t ip = 0; ip < phis.size(); ++ip)
      gp << "  'chart.dat' index " << ip << " using 1:2 with linespoints pt 7 ps 0.5 lt " << ip % 8 + 1
         << (ip >= 8 ? " dt 2" : "") << " title '" << phis[ip] << "'"
         << (ip + 1 < phis.size() ? ", \\\n" : "\n");
    write_file(dir / "chart.gp", gp.str());
  }
  write_file(dir / "chart_render.gp",
             "set terminal pngcairo size 1100,700 enhanced font 'sans,11'\nset output 'chart.png'\nload 'chart.gp'\n"
             "set terminal svg size 1100,700 enhanced font 'sans,11'\nset output 'chart.svg'\nreplot\nset output\n");
  return "chart_render.gp";
}

// ---- The weathering fronts (bound_fronts_*) ----------------------------------------------

std::string bound_fronts_table(const la::FrontsScene& scene, const la::TimedSequenceResult& r) {
  using text::significant;
  const la::WeatheringFronts& f = scene.fronts;
  std::string t = "weathering fronts: c_ini = " + significant(f.c_ini_Pa / 1e3) + " kPa, vx = " +
                  significant(f.vx_m_per_yr) + " m/yr, vy = " + significant(f.vy_m_per_yr) + " m/yr, vD = " +
                  significant(f.vD_per_yr) + " /yr (delta_x = " + significant(f.delta_x_m()) + " m, delta_y = " +
                  significant(f.delta_y_m()) + " m); c_ini/(gamma H) = " +
                  significant(f.c_ini_Pa / (scene.cliff.unit_weight_N_per_m3 * scene.cliff.height_m)) + "\n";
  char line[256];
  std::snprintf(line, sizeof line, "%7s  %14s  %8s  %13s  %12s  %s\n", "failure", "time_yr", "L/H", "block_area/H2",
                "mean_c/c_ini", "cascade");
  t += line;
  for (const la::TimedFailure& x : r.failures) {
    std::snprintf(line, sizeof line, "%7d  %14.6g  %8.4f  %13.5g  %12.4f  %s\n", x.index, x.time_yr, x.L_over_H,
                  x.block_area_over_H2, x.mean_relative_cohesion, x.cascade ? "yes" : "no");
    t += line;
  }
  if (r.cohesionless_layer) {
    const la::CohesionlessLayer& c = *r.cohesionless_layer;
    t += "cohesionless layer at t = " + significant(c.onset_time_yr) + " yr at (" + significant(c.point_m.x()) + ", " +
         significant(c.point_m.y()) + ") m, L/H = " + significant(c.L_over_H) +
         ": ravelling (scratch), not a wedge; the face retreats at " + significant(c.face_retreat_rate_m_per_yr) +
         " m/yr, the crest at " + significant(c.crest_retreat_rate_m_per_yr) + " m/yr\n";
  }
  t += "stop: " + std::string(la::to_string(r.stop)) + ": " + r.stop_message + "\n";
  t += "wall time " + significant(r.wall_time_s) + " s, " + std::to_string(r.searches) + " searches, " +
       std::to_string(r.evaluations) + " evaluations\n";
  return t;
}

std::string bound_fronts_record_text(const la::FrontsScene& scene, const la::TimedSequenceResult& r) {
  nlohmann::ordered_json j;
  const la::WeatheringFronts& f = scene.fronts;
  j["fronts"] = {{"c_ini_kPa", f.c_ini_Pa / 1e3}, {"vx_m_per_yr", f.vx_m_per_yr}, {"vy_m_per_yr", f.vy_m_per_yr},
                 {"vD_per_yr", f.vD_per_yr}, {"delta_x_m", f.delta_x_m()}, {"delta_y_m", f.delta_y_m()}};
  j["phi_deg"] = scene.cliff.phi_deg;
  j["beta_deg"] = scene.cliff.beta_deg;
  j["height_m"] = scene.cliff.height_m;
  j["unit_weight_kN_m3"] = scene.cliff.unit_weight_N_per_m3 / 1e3;
  j["failures"] = nlohmann::ordered_json::array();
  for (const la::TimedFailure& x : r.failures) {
    const la::Mechanism& m = x.mechanism;
    j["failures"].push_back({{"index", x.index},
                             {"time_yr", x.time_yr},
                             {"L_over_H", x.L_over_H},
                             {"block_area_over_H2", x.block_area_over_H2},
                             {"cascade", x.cascade},
                             {"mean_relative_cohesion", x.mean_relative_cohesion},
                             {"c_ini_over_gammaH_needed", x.c_ref_over_gammaH_needed},
                             {"at_search_bound", x.at_search_bound},
                             {"pass", x.search.pass},
                             {"searches", x.searches},
                             {"mechanism",
                              {{"centre_m", {m.spiral.centre_m.x(), m.spiral.centre_m.y()}},
                               {"r0_m", m.spiral.r0_m},
                               {"theta0_rad", m.theta0_rad},
                               {"thetah_rad", m.thetah_rad},
                               {"lower_exit_m", {m.lower_exit.point_m.x(), m.lower_exit.point_m.y()}},
                               {"upper_exit_m", {m.upper_exit.point_m.x(), m.upper_exit.point_m.y()}}}}});
  }
  if (r.cohesionless_layer) {
    const la::CohesionlessLayer& c = *r.cohesionless_layer;
    j["cohesionless_layer"] = {{"onset_time_yr", c.onset_time_yr},
                               {"point_m", {c.point_m.x(), c.point_m.y()}},
                               {"L_over_H", c.L_over_H},
                               {"face_retreat_rate_m_per_yr", c.face_retreat_rate_m_per_yr},
                               {"crest_retreat_rate_m_per_yr", c.crest_retreat_rate_m_per_yr}};
  } else {
    j["cohesionless_layer"] = nullptr;
  }
  j["stop"] = std::string(la::to_string(r.stop));
  j["stop_message"] = r.stop_message;
  j["wall_time_s"] = r.wall_time_s;
  j["searches"] = r.searches;
  j["evaluations"] = r.evaluations;
  return j.dump(2) + "\n";
}

}  // namespace demla::compare
