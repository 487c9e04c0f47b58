// `demla bound --phi-deg PHI [--beta-deg 90] [--height-m H] [--unit-weight-kN-m3 G]
//              [--cohesion-kPa C] [--solve cohesion|factor|height] [--failures N]
//              [--chart] [--threads T] [--json] [--out DIR]`:
// the standalone log-spiral upper-bound calculator. It computes the first failure of a
// straight slope and, with --failures N, the successive failures under uniform weathering
// with strong erosion (demla::la::run_failure_sequence). For practice (la/practice.hpp):
// --cohesion-kPa C gives the factor of safety F (strength reduction: c/F and tan(phi)/F just
// critical) and the cohesion drop the first failure needs; --solve height the critical
// height H_cr for C and gamma; --chart with --phi-deg A:B:STEP and --beta-deg A:B:STEP the
// stability chart gamma H / c over the grid (CSV, JSON, figure like Chen's).
//
// Output: a table on stdout, or with --json one JSON object (key "failures": one object per
// failure in order). --out DIR writes DIR/bound.json (the same object), DIR/bound.csv, and a
// figure of the successive profiles and spirals like the paper's figure 19 (bound.png,
// bound.svg, from bound.gp and its .dat files, via gnuplot; without gnuplot one line says so
// and the JSON/CSV stay; bound_columns.txt says what each CSV column holds). Bad input: one line
// naming the option (or the --scene file's line and key) and its range, exit 2.
// Where the supremum lies: at phi = 0 a gentle face (and, after the first failure, any face)
// fails by a circle of unbounded depth (Taylor's gamma H / c = 5.52), reported as such
// ("unbounded_failure"), ending a sequence; kh > tan(phi) fails the level ground itself and is
// refused (a chart marks those points "unbounded"), except for a factor of safety, which it
// caps at tan(phi) / kh. A factor-of-safety run prints the weathering table only with --failures.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <variant>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "demla/compare/process.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/la/practice.hpp"
#include "demla/la/sequence.hpp"

namespace demla::app {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double deg = std::numbers::pi / 180.0;

struct BoundOptions {
  std::string phi_text;           // --phi-deg: a number, or A:B:STEP with --chart
  std::string beta_text = "90";   // --beta-deg: likewise
  double phi_deg = std::numeric_limits<double>::quiet_NaN();  // parsed (single mode)
  double beta_deg = 90.0;
  std::optional<double> cohesion_kPa;
  double kh = 0.0;                // pseudo-static seismic coefficient
  std::string solve;              // "", "cohesion", "factor", "height"
  bool chart = false;
  int threads = 0;
  std::string scene;              // --scene FILE (TOML): the same inputs as keys
  std::optional<double> height_m;
  std::optional<double> unit_weight_kN_m3;
  int failures = 1;
  bool failures_given = false;    // --failures (or its scene key) was given
  bool json = false;
  std::string out;
  // The keys a --scene file set (the command line did not override), each with where it
  // stands: "FILE:LINE:COL: key 'K': ", so a refused value names its line.
  std::map<std::string, std::string> scene_at;
};

// Refuses a value (exit 2) naming where it came from: its line and key in the --scene file
// when it was taken from there, else the command-line option.
[[noreturn]] void refuse(const BoundOptions& o, const std::string& option, const std::string& key,
                         const std::string& message) {
  if (const auto it = o.scene_at.find(key); it != o.scene_at.end()) throw InputError(it->second + message);
  throw CLI::ValidationError(option, message);
}

json xy(const la::Vec2& p, double scale) { return json::array({p.x() / scale, p.y() / scale}); }

json pass_json(const la::OptimizerPass& p) {
  return {{"algorithm", p.algorithm}, {"status", p.status}, {"status_code", p.status_code},
          {"evaluations", p.evaluations}};
}

// Where the lower exit sits: at the toe, up the face, or in front of the toe.
std::string lower_exit_kind(const la::Profile& before, const la::Mechanism& m) {
  if (m.lower_exit.piece < before.toe_piece()) return "in_front_of_toe";
  if ((m.lower_exit.point_m - before.toe_m()).norm() <= 1e-9 * before.height_m()) return "toe";
  return "face";
}

json to_json(const BoundOptions& o, const la::SequenceScene& scene, const la::SequenceResult& r) {
  const bool dimensional = o.height_m && o.unit_weight_kN_m3;
  const double h = scene.height_m;
  json inputs = {{"phi_deg", o.phi_deg}, {"beta_deg", o.beta_deg}, {"kh", o.kh}, {"failures_requested", o.failures}};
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
    if (dimensional) fj["cohesion_kPa"] = f.cohesion_Pa / 1e3;
    if (o.height_m) fj["L_m"] = f.L_over_H * h;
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
    if (dimensional) unbounded["cohesion_kPa"] = u.cohesion_Pa / 1e3;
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

void print_table(const BoundOptions& o, const la::SequenceResult& r) {
  const bool dimensional = o.height_m && o.unit_weight_kN_m3;
  std::printf("demla bound: log-spiral upper bound, uniform weathering with strong erosion\n");
  std::printf("  phi = %g deg, beta = %g deg", o.phi_deg, o.beta_deg);
  if (o.height_m) std::printf(", H = %g m", *o.height_m);
  if (o.unit_weight_kN_m3) std::printf(", gamma = %g kN/m3", *o.unit_weight_kN_m3);
  if (o.kh != 0.0) std::printf(", kh = %g (pseudo-static)", o.kh);
  std::printf("\n\n");
  std::printf("  %3s  %11s  %10s  %7s", "#", "c/(gamma H)", "gamma H/c", "L/H");
  if (dimensional) std::printf("  %9s", "c (kPa)");
  std::printf("  %7s  %-17s  %8s  %8s  %6s\n", "cascade", "lower exit x/H,y/H", "theta0", "thetah", "evals");
  for (const la::FailureRecord& f : r.failures) {
    const la::Mechanism& m = f.mechanism;
    const double h = r.scene.height_m;
    // %g: c/(gamma H) reaches 1e-8 for phi near beta, c in kPa any size with H.
    std::printf("  %3d  %11.6g  %10.5g  %7.4f", f.index, f.c_over_gammaH, f.gammaH_over_c, f.L_over_H);
    if (dimensional) std::printf("  %9.4g", f.cohesion_Pa / 1e3);
    char exit_xy[40];
    std::snprintf(exit_xy, sizeof exit_xy, "%.4f,%.4f", m.lower_exit.point_m.x() / h, m.lower_exit.point_m.y() / h);
    std::printf("  %7s  %-17s  %8.3f  %8.3f  %6d%s%s\n", f.cascade ? "yes" : "no", exit_xy, m.theta0_rad / deg,
                m.thetah_rad / deg, f.evaluations, f.at_search_bound ? "  (at search bound)" : "",
                f.widenings > 0 ? ("  (search box widened " + std::to_string(f.widenings) + "x)").c_str() : "");
  }
  if (r.unbounded_failure) {
    const la::UnboundedFailure& u = *r.unbounded_failure;
    std::printf("  %3d  %11.6g  %10.5g  %7s", u.index, u.c_over_gammaH, u.gammaH_over_c, "-");
    if (dimensional) std::printf("  %9.4g", u.cohesion_Pa / 1e3);
    std::printf("  %7s  a circle of unbounded depth: no finite block\n", u.cascade ? "yes" : "no");
  }
  std::printf("\n  stop: %s (%s); %.1f ms, %d evaluations\n", std::string(la::to_string(r.stop)).c_str(),
              r.stop_message.c_str(), r.wall_time_s * 1e3, r.evaluations);
}

void write_csv(const fs::path& file, const BoundOptions& o, const la::SequenceResult& r) {
  std::ofstream out(file);
  if (!out) throw CommandError("cannot write " + file.string());
  const bool dimensional = o.height_m && o.unit_weight_kN_m3;
  const double h = r.scene.height_m;
  out << "index,c_over_gammaH,gammaH_over_c,critical_c_over_gammaH,cascade,L_over_H,cohesion_kPa,"
         "block_area_over_H2,centre_x_over_H,centre_y_over_H,r0_over_H,theta0_deg,thetah_deg,"
         "lower_exit_x_over_H,lower_exit_y_over_H,upper_exit_x_over_H,at_search_bound,evaluations,"
         "global_status,local_status,extent\n";
  out.precision(10);
  for (const la::FailureRecord& f : r.failures) {
    const la::Mechanism& m = f.mechanism;
    out << f.index << ',' << f.c_over_gammaH << ',' << f.gammaH_over_c << ',' << f.critical_c_over_gammaH << ','
        << (f.cascade ? 1 : 0) << ',' << f.L_over_H << ',';
    if (dimensional) out << f.cohesion_Pa / 1e3;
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
    if (dimensional) out << u.cohesion_Pa / 1e3;
    out << ",,,,,,,,,,0,,,,infinite_size\n";
  }
  if (!out) throw CommandError("error writing " + file.string());
}

// What each column of bound.csv holds, written beside it.
void write_csv_columns(const fs::path& file) {
  std::ofstream out(file);
  out << "bound.csv: one row per failure of `demla bound` (uniform weathering with strong erosion), in order.\n"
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
  if (!out) throw CommandError("error writing " + file.string());
}

// Data files and the gnuplot script of the figure; returns false when gnuplot is missing.
bool write_figure(const fs::path& dir, const BoundOptions& o, const la::SequenceResult& r) {
  const double h = r.scene.height_m;
  const la::Profile& last = r.profiles.back();
  const double x_lo = std::min(-0.2, last.toe_m().x() / h - 0.2);
  const double x_hi = last.crest_m().x() / h + 0.4;
  double y_lo = -0.05;
  auto clip = [&](const la::Vec2& p) { return p.x() / h >= x_lo && p.x() / h <= x_hi; };
  {
    std::ofstream out(dir / "bound_profiles.dat");
    out << "# x/H y/H; one block per profile (index 0 intact, k after failure k)\n";
    for (const la::Profile& p : r.profiles) {
      for (const la::Vec2& q : p.sample(0.005)) {
        if (!clip(q)) continue;
        out << q.x() / h << ' ' << q.y() / h << '\n';
        y_lo = std::min(y_lo, q.y() / h - 0.05);
      }
      out << "\n\n";
    }
  }
  {
    std::ofstream out(dir / "bound_spirals.dat");
    out << "# x/H y/H; one block per failure spiral, upper exit to lower exit\n";
    for (const la::FailureRecord& f : r.failures) {
      const la::Mechanism& m = f.mechanism;
      const int n = 200;
      for (int i = 0; i <= n; ++i) {
        const la::Vec2 q = m.spiral.point_m(m.theta0_rad + (m.thetah_rad - m.theta0_rad) * i / n);
        out << q.x() / h << ' ' << q.y() / h << '\n';
      }
      out << "\n\n";
    }
  }
  const std::size_t last_index = r.profiles.size() - 1;
  {
    std::ofstream gp(dir / "bound.gp");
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
  }
  {
    std::ofstream gp(dir / "bound_render.gp");
    gp << "# Renders bound.gp to PNG and SVG.\n"
       << "set terminal pngcairo size 1200,700 enhanced font 'sans,11'\nset output 'bound.png'\nload 'bound.gp'\n"
       << "set terminal svg size 1200,700 enhanced font 'sans,11'\nset output 'bound.svg'\nreplot\nset output\n";
  }
  return render_gnuplot(dir, "bound_render.gp", "bound_gnuplot.log");
}

// Every file `demla bound --out DIR` writes. A run removes them all first, so nothing of an
// earlier run (a figure when gnuplot is now missing, say) stays beside the new results.
constexpr const char* kOutFiles[] = {"bound.json",         "bound.csv",        "bound_columns.txt", "bound.gp",
                                     "bound_render.gp",    "bound_profiles.dat", "bound_spirals.dat",
                                     "bound.png",          "bound.svg",        "bound_gnuplot.log"};

// --phi-deg / --beta-deg text: one number, or A:B:STEP (with --chart) = A, A+STEP, ... <= B.
// Refusals name the option, or the --scene line and key the text came from.
std::vector<double> parse_angles(const BoundOptions& o, const std::string& option, const std::string& text,
                                 bool allow_range) {
  const std::string key = option == "--phi-deg" ? "phi_deg" : "beta_deg";
  const std::string range = option == "--phi-deg" ? "[0, 90)" : "(0, 90]";
  const auto number = [&](const std::string& t) {
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(t, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != t.size() || t.empty() || !std::isfinite(v))
      refuse(o, option, key, "value '" + text + "' is not a finite number in " + range +
                                 std::string(allow_range ? " (or A:B:STEP)" : ""));
    return v;
  };
  if (text.find(':') == std::string::npos) return {number(text)};
  if (!allow_range) refuse(o, option, key, "a range A:B:STEP ('" + text + "') needs --chart");
  const std::size_t c1 = text.find(':');
  const std::size_t c2 = text.find(':', c1 + 1);
  if (c2 == std::string::npos) refuse(o, option, key, "value '" + text + "' is not A:B:STEP");
  const double a = number(text.substr(0, c1));
  const double b = number(text.substr(c1 + 1, c2 - c1 - 1));
  const double step = number(text.substr(c2 + 1));
  if (!(step > 0.0) || !(b >= a) || (b - a) / step > 10000.0)
    refuse(o, option, key, "range '" + text + "' must have A <= B, STEP > 0 and at most 10001 values");
  std::vector<double> v;
  const auto n = static_cast<long>(std::floor((b - a) / step * (1.0 + 1e-12)));
  for (long i = 0; i <= n; ++i) v.push_back(a + static_cast<double>(i) * step);
  return v;
}

void check_angle_ranges(const BoundOptions& o, const std::vector<double>& phis, const std::vector<double>& betas) {
  for (double p : phis)
    if (!(p >= 0.0 && p < 90.0))
      refuse(o, "--phi-deg", "phi_deg", "value " + text::significant(p) + " is not a finite number in [0, 90)");
  for (double b : betas)
    if (!(b > 0.0 && b <= 90.0))
      refuse(o, "--beta-deg", "beta_deg", "value " + text::significant(b) + " is not a finite number in (0, 90]");
}

// A mechanism in units of H (the practice results are computed with H = 1).
json mechanism_json(const la::Mechanism& m, double h) {
  json mech = {{"centre_over_H", xy(m.spiral.centre_m, h)},
               {"r0_over_H", m.spiral.r0_m / h},
               {"theta0_deg", m.theta0_rad / deg},
               {"thetah_deg", m.thetah_rad / deg},
               {"upper_exit_over_H", xy(m.upper_exit.point_m, h)},
               {"lower_exit_over_H", xy(m.lower_exit.point_m, h)}};
  return mech;
}

// Why a slope has no critical cohesion under kh > tan(phi) (one sentence, no trailing stop).
std::string beyond_tan_phi(double kh, double phi_deg) {
  return "kh = " + text::significant(kh) + " exceeds tan(phi) = " + text::significant(std::tan(phi_deg * deg)) +
         ": the level ground itself fails under this horizontal load, so no cohesion holds the slope (the upper "
         "bound is unbounded)";
}

// The physical memory available to this process (bytes; 0 when unknown): MemAvailable.
double available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kb = 0.0;
  std::string unit;
  while (in >> key >> kb >> unit)
    if (key == "MemAvailable:") return kb * 1024.0;
  return 0.0;
}

// Memory a chart point takes: its result (mechanism, strings), its JSON object and text
// (5.2 KB measured with --json, from the peak memory of 20 000 and 40 000 points; rounded up).
constexpr double kChartBytesPerPoint = 6000.0;

// Progress of a long chart on stderr: in place on a terminal, a line every 10 s otherwise;
// nothing for a chart done within 2 s, nothing with --quiet.
class ChartProgress {
 public:
  explicit ChartProgress(std::size_t total)
      : total_(total), tty_(isatty(fileno(stderr)) != 0), t0_(Clock::now()), last_(t0_) {}
  void operator()(std::size_t done, std::size_t total) {
    if (global_options().quiet) return;
    const auto now = Clock::now();
    const double since = std::chrono::duration<double>(now - t0_).count();
    const bool final = done == total;
    if (!final && (since < 2.0 || std::chrono::duration<double>(now - last_).count() < (tty_ ? 0.25 : 10.0))) return;
    if (final && !shown_ && total_ < 1000) return;  // a small chart: no progress to report
    last_ = now;
    shown_ = true;
    char line[200];
    std::snprintf(line, sizeof line, "%zu of %zu points (%.0f %%), %.1f s", done, total,
                  100.0 * double(done) / double(total), since);
    if (tty_) std::fprintf(stderr, "\r\033[K%s%s", line, final ? "\n" : "");
    else std::fprintf(stderr, "demla bound --chart: %s\n", line);
    std::fflush(stderr);
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::size_t total_;
  bool tty_;
  bool shown_ = false;
  Clock::time_point t0_, last_;
};

// The chart: gamma H / c over the grid, table or JSON on stdout, CSV / JSON / figure in --out.
constexpr const char* kChartFiles[] = {"chart.json", "chart.csv",     "chart.gp",  "chart_render.gp", "chart.dat",
                                       "chart.png",  "chart.svg",     "chart_gnuplot.log"};

void run_chart(const BoundOptions& o) {
  const std::vector<double> phis = parse_angles(o, "--phi-deg", o.phi_text, true);
  const std::vector<double> betas = parse_angles(o, "--beta-deg", o.beta_text, true);
  check_angle_ranges(o, phis, betas);
  if (o.cohesion_kPa || o.height_m || o.unit_weight_kN_m3 || !o.solve.empty() || o.failures_given)
    throw CLI::ValidationError("--chart", "takes --phi-deg, --beta-deg, --kh, --threads, --json and --out only");
  // A grid that cannot fit in memory is refused before anything is allocated.
  const double points_in_all = double(phis.size()) * double(betas.size());
  const double need = points_in_all * kChartBytesPerPoint;
  const double have = available_memory_bytes();
  if (have > 0.0 && need > 0.5 * have) {
    char msg[300];
    std::snprintf(msg, sizeof msg,
                  "%.0f points (%zu phi x %zu beta) need about %.1f GB (%.1f KB each), more than half the %.1f GB "
                  "of memory available: use coarser steps or fewer values",
                  points_in_all, phis.size(), betas.size(), need / 1e9, kChartBytesPerPoint / 1e3, have / 1e9);
    throw CLI::ValidationError("--chart", msg);
  }
  const fs::path dir(o.out);
  if (!o.out.empty()) prepare_out_dir(dir, kChartFiles);
  la::ChartGrid grid;
  grid.phi_deg = phis;
  grid.beta_deg = betas;
  grid.threads = o.threads;
  grid.search.kh = o.kh;
  ChartProgress progress(phis.size() * betas.size());
  grid.progress = std::ref(progress);
  const la::ChartResult r = la::stability_chart(grid);
  std::size_t computed = 0, unbounded = 0;
  json points = json::array();
  for (const la::ChartPoint& p : r.points) {
    json pj = {{"phi_deg", p.phi_deg}, {"beta_deg", p.beta_deg}, {"applicable", p.applicable}};
    if (p.applicable) pj["extent"] = std::string(la::to_string(p.first.extent));
    if (p.first.found) {
      ++computed;
      pj["gammaH_over_c"] = p.gammaH_over_c();
      pj["c_over_gammaH"] = p.first.c_over_gammaH;
      pj["pass"] = p.first.pass;
      pj["at_search_bound"] = p.first.at_search_bound;
      if (p.first.extent == la::Extent::finite) {
        pj["L_over_H"] = p.first.L_over_H;
        pj["mechanism"] = mechanism_json(p.first.mechanism, 1.0);
      } else {
        pj["L_over_H"] = nullptr;
        pj["mechanism"] = nullptr;
        pj["reason"] = "the supremum, approached by circles deepening without bound (no finite mechanism)";
      }
    } else {
      pj["gammaH_over_c"] = nullptr;
      if (p.first.extent == la::Extent::unbounded) ++unbounded;
      pj["reason"] = !p.applicable ? std::string(o.kh > 0.0 ? "beta + atan(kh) <= phi: stands without cohesion"
                                                            : "beta <= phi: stands without cohesion")
                     : p.first.extent == la::Extent::unbounded ? beyond_tan_phi(o.kh, p.phi_deg)
                                                                : p.first.message;
    }
    points.push_back(pj);
  }
  std::size_t applicable = 0;
  for (const la::ChartPoint& p : r.points) applicable += p.applicable ? 1 : 0;
  const double rate = r.wall_time_s > 0 ? double(computed) / r.wall_time_s : 0.0;
  const json j = {{"command", "bound"},         {"mode", "chart"},
                  {"phi_deg", phis},            {"beta_deg", betas}, {"kh", o.kh},
                  {"points", points},           {"points_computed", computed},
                  {"wall_time_s", r.wall_time_s}, {"threads", r.threads_used},
                  {"first_failures_per_s", rate}, {"evaluations", r.evaluations}};
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("demla bound --chart: stability number gamma H / c of straight slopes (log-spiral upper bound)\n\n");
    std::printf("  %8s", "beta\\phi");
    for (double p : phis) std::printf("  %9g", p);
    std::printf("\n");
    bool starred = false, deep = false;
    for (std::size_t jb = 0; jb < betas.size(); ++jb) {
      std::printf("  %8g", betas[jb]);
      for (std::size_t ip = 0; ip < phis.size(); ++ip) {
        const la::ChartPoint& p = r.points[ip * betas.size() + jb];
        if (p.first.found) {
          // * on an outer bound of the largest search box (as the CSV's at_search_bound);
          // ^ the supremum of circles of unbounded depth.
          const char* mark = p.first.at_search_bound ? "*" : p.first.extent == la::Extent::infinite_size ? "^" : " ";
          starred = starred || p.first.at_search_bound;
          deep = deep || p.first.extent == la::Extent::infinite_size;
          std::printf("  %8.4f%s", p.gammaH_over_c(), mark);
        } else {
          std::printf("  %8s ", !p.applicable ? "-" : p.first.extent == la::Extent::unbounded ? "unbounded" : "none");
        }
      }
      std::printf("\n");
    }
    if (starred)
      std::printf("\n  * on an outer bound of the largest search box: a larger mechanism may need more cohesion (the "
                  "value is an upper estimate of gamma H / c)\n");
    if (deep)
      std::printf("\n  ^ approached by circles of unbounded depth (phi = 0, soil to any depth: Taylor's 5.52); no "
                  "finite mechanism reaches it\n");
    if (unbounded > 0)
      std::printf("\n  unbounded: kh = %g exceeds tan(phi): the level ground itself fails, no cohesion holds the "
                  "slope\n",
                  o.kh);
    std::printf("\n  %zu points (%zu needing cohesion) in %.3f s on %d threads: %.0f first failures per second\n",
                r.points.size(), applicable, r.wall_time_s, r.threads_used, rate);
  }
  if (computed + unbounded < applicable)
    std::fprintf(stderr, "demla bound: %zu of %zu points found no admissible mechanism (see the JSON)\n",
                 applicable - computed - unbounded, applicable);
  if (o.out.empty()) return;
  {
    std::ofstream out(dir / "chart.json");
    out << j.dump(2) << '\n';
    if (!out) throw CommandError("error writing " + (dir / "chart.json").string());
  }
  {
    std::ofstream out(dir / "chart.csv");
    out << "phi_deg,beta_deg,gammaH_over_c,c_over_gammaH,L_over_H,pass,at_search_bound,extent\n";
    out.precision(10);
    for (const la::ChartPoint& p : r.points) {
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
    if (!out) throw CommandError("error writing " + (dir / "chart.csv").string());
  }
  {
    // One block per phi: beta, gamma H / c (points without a value left out).
    std::ofstream out(dir / "chart.dat");
    out << "# beta_deg gammaH_over_c; one block per phi\n";
    for (std::size_t ip = 0; ip < phis.size(); ++ip) {
      out << "# phi = " << phis[ip] << "\n";
      for (std::size_t jb = 0; jb < betas.size(); ++jb) {
        const la::ChartPoint& p = r.points[ip * betas.size() + jb];
        if (p.first.found) out << p.beta_deg << ' ' << p.gammaH_over_c() << '\n';
      }
      out << "\n\n";
    }
  }
  {
    std::ofstream gp(dir / "chart.gp");
    gp << "# Stability chart by the log-spiral upper bound (cf. Chen 1975). Run here: gnuplot chart.gp\n"
       << "set title 'Stability number of straight slopes, log-spiral upper bound'\n"
       << "set xlabel 'slope angle beta (deg)'\nset ylabel 'gamma H / c'\nset logscale y\n"
       << "set grid lc rgb '#e0e0e0'\nset key outside right title 'phi (deg)'\nplot \\\n";
    for (std::size_t ip = 0; ip < phis.size(); ++ip)
      gp << "  'chart.dat' index " << ip << " using 1:2 with linespoints pt 7 ps 0.5 lt " << ip % 8 + 1
         << (ip >= 8 ? " dt 2" : "") << " title '" << phis[ip] << "'"
         << (ip + 1 < phis.size() ? ", \\\n" : "\n");
  }
  {
    std::ofstream gp(dir / "chart_render.gp");
    gp << "set terminal pngcairo size 1100,700 enhanced font 'sans,11'\nset output 'chart.png'\nload 'chart.gp'\n"
       << "set terminal svg size 1100,700 enhanced font 'sans,11'\nset output 'chart.svg'\nreplot\nset output\n";
  }
  const bool fig = render_gnuplot(dir, "chart_render.gp", "chart_gnuplot.log");
  if (!fig) std::fprintf(stderr, "demla bound: gnuplot not found; wrote chart.json and chart.csv, no figure\n");
  if (!o.json && !global_options().quiet)
    std::printf("  wrote %s/chart.json, chart.csv%s\n", dir.string().c_str(), fig ? ", chart.png, chart.svg" : "");
}

void run_bound(const BoundOptions& in) {
  if (in.chart) return run_chart(in);
  BoundOptions o = in;
  o.phi_deg = parse_angles(o, "--phi-deg", o.phi_text, false).front();
  o.beta_deg = parse_angles(o, "--beta-deg", o.beta_text, false).front();
  check_angle_ranges(o, {o.phi_deg}, {o.beta_deg});
  const std::string solve = !o.solve.empty() ? o.solve : o.cohesion_kPa ? "factor" : "cohesion";
  // Cross-field checks the validators cannot do alone, each naming its option (or its line in
  // the --scene file). A factor of safety is defined for any face; a critical cohesion or
  // height only for one that needs cohesion, and only when some cohesion holds it.
  if (solve != "factor" && !la::face_needs_cohesion(o.phi_deg, o.beta_deg, o.kh)) {
    if (o.kh == 0.0)
      refuse(o, "--beta-deg", "beta_deg",
             "value " + text::significant(o.beta_deg) + " must be steeper than --phi-deg " + text::significant(o.phi_deg) + ": in (" +
                 text::significant(o.phi_deg) + ", 90]");
    const std::string lo = text::significant(o.phi_deg - std::atan(o.kh) / deg);
    refuse(o, "--beta-deg", "beta_deg",
           "value " + text::significant(o.beta_deg) + " must be steeper than --phi-deg minus atan(--kh) = " + lo +
               " (else the face stands without cohesion): in (" + lo + ", 90]");
  }
  if (solve != "factor" && o.kh > std::tan(o.phi_deg * deg))
    refuse(o, "--kh", "kh", beyond_tan_phi(o.kh, o.phi_deg) + "; a factor of safety (--cohesion-kPa) is still defined");
  if (o.unit_weight_kN_m3 && !std::isfinite(*o.unit_weight_kN_m3 * 1e3))
    refuse(o, "--unit-weight-kN-m3", "unit_weight_kN_m3",
           "value " + text::significant(*o.unit_weight_kN_m3) + " overflows in N/m3: in (0, " +
               text::significant(std::numeric_limits<double>::max() / 1e3) + "]");
  if (o.cohesion_kPa && !std::isfinite(*o.cohesion_kPa * 1e3))
    refuse(o, "--cohesion-kPa", "cohesion_kPa", "value " + text::significant(*o.cohesion_kPa) + " overflows in Pa");
  // Cohesions are c/(gamma H) times gamma H: gamma H and c/(gamma H) must be normal numbers.
  if (o.height_m && o.unit_weight_kN_m3) {
    const double gamma_h = *o.unit_weight_kN_m3 * 1e3 * *o.height_m;
    if (!std::isfinite(gamma_h) || !(gamma_h >= std::numeric_limits<double>::min()))
      refuse(o, "--height-m", "height_m",
             "value " + text::significant(*o.height_m) + " with --unit-weight-kN-m3 " + text::significant(*o.unit_weight_kN_m3) +
                 ": gamma H = " + text::significant(gamma_h) + " Pa " + (std::isfinite(gamma_h) ? "underflows" : "overflows") +
                 " (their product must be a normal number of Pa)");
    if (o.cohesion_kPa && *o.cohesion_kPa > 0.0) {
      const double ratio = *o.cohesion_kPa * 1e3 / gamma_h;
      if (!std::isfinite(ratio) || !(ratio >= std::numeric_limits<double>::min()))
        refuse(o, "--cohesion-kPa", "cohesion_kPa",
               "value " + text::significant(*o.cohesion_kPa) + ": c/(gamma H) = " + text::significant(ratio) + (std::isfinite(ratio) ? " underflows" : " overflows") +
                   " with --height-m " + text::significant(*o.height_m) + " and --unit-weight-kN-m3 " +
                   text::significant(*o.unit_weight_kN_m3));
    }
  }
  if (solve == "factor" || solve == "height") {
    if (!o.cohesion_kPa) throw CLI::ValidationError("--solve", "'" + solve + "' needs --cohesion-kPa");
    if (!o.unit_weight_kN_m3) throw CLI::ValidationError("--solve", "'" + solve + "' needs --unit-weight-kN-m3");
  }
  if (solve == "factor" && !o.height_m) throw CLI::ValidationError("--solve", "'factor' needs --height-m");
  if (solve == "height" && o.height_m)
    throw CLI::ValidationError("--height-m", "is what --solve height computes: leave it out");
  if (solve == "cohesion" && o.cohesion_kPa)
    throw CLI::ValidationError("--cohesion-kPa", "is what --solve cohesion computes: leave it out");

  la::SlopeInput slope;
  slope.phi_deg = o.phi_deg;
  slope.beta_deg = o.beta_deg;
  slope.height_m = o.height_m.value_or(1.0);
  slope.unit_weight_N_per_m3 = o.unit_weight_kN_m3.value_or(1.0) * 1e3;
  slope.cohesion_Pa = o.cohesion_kPa.value_or(0.0) * 1e3;
  slope.search.kh = o.kh;

  const fs::path dir(o.out);
  if (!o.out.empty()) prepare_out_dir(dir, kOutFiles);
  if (solve == "cohesion" && o.height_m.has_value() != o.unit_weight_kN_m3.has_value() && !global_options().quiet)
    std::fprintf(stderr, "demla bound: note: the kPa column needs both --height-m and --unit-weight-kN-m3; "
                         "it is left out\n");

  // Practice answers first: they may set H (the critical height) for the sequence.
  std::optional<la::FactorOfSafetyResult> fos;
  std::optional<la::CriticalHeightResult> hcr;
  if (solve == "factor") {
    try {
      fos = la::factor_of_safety(slope);
    } catch (const std::invalid_argument& e) {
      throw CommandError(std::string("invalid input: ") + e.what());
    }
    if (!fos->found) throw CommandError("no factor of safety: " + fos->message);
  } else if (solve == "height") {
    hcr = la::critical_height(slope);
    if (!hcr->found) throw CommandError("no critical height: " + hcr->message);
    o.height_m = hcr->height_m;
  }

  la::SequenceScene scene;
  scene.phi_deg = o.phi_deg;
  scene.beta_deg = o.beta_deg;
  scene.height_m = o.height_m.value_or(1.0);  // without H the geometry is in units of H
  scene.unit_weight_N_per_m3 = o.unit_weight_kN_m3.value_or(1.0) * 1e3;
  scene.failures = o.failures;
  scene.search.kh = o.kh;
  // The weathering sequence at the slope's own phi; a factor-of-safety run needs it only when
  // the slope fails under weathering at all (and prints its table only with --failures).
  std::optional<la::SequenceResult> seq;
  std::string no_sequence;
  if (fos && !fos->at_own_strength.found)
    no_sequence = fos->at_own_strength.extent == la::Extent::unbounded
                      ? beyond_tan_phi(o.kh, o.phi_deg)
                      : "the slope stands at its own phi without cohesion (beta + atan(kh) <= phi)";
  if (no_sequence.empty()) {
    try {
      scene.validate();
    } catch (const std::invalid_argument& e) {
      throw CommandError(std::string("invalid input: ") + e.what());
    }
    seq = la::run_failure_sequence(scene);
    // A run that computed nothing is a failed run (exit 1), whatever it printed.
    if (seq->computed_nothing())
      throw CommandError("no failure computed: " + std::string(la::to_string(seq->stop)) + " (" + seq->stop_message +
                         ")");
  }
  json j;
  if (seq) {
    j = to_json(o, scene, *seq);
  } else {
    j = {{"command", "bound"},
         {"inputs", {{"phi_deg", o.phi_deg}, {"beta_deg", o.beta_deg}, {"kh", o.kh}, {"height_m", *o.height_m},
                     {"unit_weight_kN_m3", *o.unit_weight_kN_m3}, {"failures_requested", o.failures}}},
         {"failures", json::array()},
         {"unbounded_failure", nullptr},
         {"stop_reason", nullptr},
         {"stop_message", no_sequence},
         {"notes", json::array()}};
  }
  if (fos) {
    const double c_pa = slope.cohesion_Pa;
    const bool has_critical = fos->at_own_strength.found;
    const double crit_pa = fos->critical_cohesion_Pa;
    const double f = fos->factor;
    const char* strengths = f > 1.0 ? "reduced" : f < 1.0 ? "increased" : "unchanged";
    const char* limit = fos->limit == la::FactorLimit::root             ? "root"
                        : fos->limit == la::FactorLimit::infinite_slope ? "infinite_slope"
                                                                         : "level_ground";
    j["inputs"]["cohesion_kPa"] = *o.cohesion_kPa;
    j["factor_of_safety"] = f;
    j["factor_of_safety_details"] = {
        {"definition", "strength reduction: c/F and tan(phi)/F just critical"},
        {"limit", limit},
        {"phi_factored_deg", fos->phi_factored_deg},
        {"cohesion_factored_kPa", fos->cohesion_factored_Pa / 1e3},
        {"strengths", strengths},
        {"mechanism", fos->critical.found && fos->critical.extent == la::Extent::finite
                          ? mechanism_json(fos->critical.mechanism, 1.0)
                          : json(nullptr)},
        {"critical_cohesion_kPa", has_critical ? json(crit_pa / 1e3) : json(nullptr)},
        {"cohesion_drop_to_first_failure_kPa", has_critical && c_pa >= crit_pa ? json((c_pa - crit_pa) / 1e3) : json(nullptr)},
        {"cohesion_drop_fraction", has_critical && c_pa >= crit_pa && c_pa > 0 ? json((c_pa - crit_pa) / c_pa) : json(nullptr)},
        {"cohesion_shortfall_kPa", has_critical && c_pa < crit_pa ? json((crit_pa - c_pa) / 1e3) : json(nullptr)},
        {"searches", fos->iterations},
        {"evaluations", fos->evaluations},
        {"message", fos->message}};
  }
  if (hcr) {
    j["inputs"]["cohesion_kPa"] = *o.cohesion_kPa;
    j["critical_height_m"] = hcr->height_m;
    j["critical_height_details"] = {{"gammaH_over_c", hcr->gammaH_over_c}, {"message", hcr->message}};
  }
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    if (fos) {
      const double c_pa = slope.cohesion_Pa;
      const double f = fos->factor;
      std::printf("demla bound: factor of safety (strength reduction: c/F and tan(phi)/F just critical)\n");
      std::printf("  c = %g kPa, phi = %g deg, beta = %g deg, H = %g m, gamma = %g kN/m3", *o.cohesion_kPa, o.phi_deg,
                  o.beta_deg, *o.height_m, *o.unit_weight_kN_m3);
      if (o.kh != 0.0) std::printf(", kh = %g (pseudo-static)", o.kh);
      std::printf("\n  F = %.6f", f);
      if (f > 0.0) {
        std::printf(": just critical at c/F = %.4f kPa and phi_F = %.4f deg, ", fos->cohesion_factored_Pa / 1e3,
                    fos->phi_factored_deg);
        if (f > 1.0) std::printf("its strengths reduced by F: it stands");
        else if (f < 1.0) std::printf("its strengths increased by 1/F: it fails at its own");
        else std::printf("its own strengths");
      }
      std::printf("\n");
      if (fos->limit == la::FactorLimit::root && fos->critical.found && fos->critical.extent == la::Extent::finite)
        std::printf("  mechanism theta0 = %.3f, thetah = %.3f deg, L/H = %.4f\n", fos->critical.mechanism.theta0_rad / deg,
                    fos->critical.mechanism.thetah_rad / deg, fos->critical.L_over_H);
      if (fos->limit != la::FactorLimit::root) std::printf("  %s\n", fos->message.c_str());
      const la::FirstFailure& own = fos->at_own_strength;
      const double crit_pa = fos->critical_cohesion_Pa;
      const char* deep = own.extent == la::Extent::infinite_size ? " (a circle of unbounded depth)" : "";
      if (!own.found)
        std::printf("  uniform weathering (phi kept): %s\n\n", no_sequence.c_str());
      else if (c_pa >= crit_pa)
        std::printf("  uniform weathering (phi kept): first failure at c = %.3f kPa%s, a drop of %.3f kPa (%.2f %% of c)\n\n",
                    crit_pa / 1e3, deep, (c_pa - crit_pa) / 1e3, 100.0 * (c_pa - crit_pa) / c_pa);
      else
        std::printf("  already unstable at its own phi: the first failure needs c = %.3f kPa%s, %.3f kPa more than c\n\n",
                    crit_pa / 1e3, deep, (crit_pa - c_pa) / 1e3);
    }
    if (hcr) {
      std::printf("demla bound: critical height H_cr = %.6g m (gamma H/c = %.4f) for c = %g kPa, gamma = %g kN/m3\n\n",
                  hcr->height_m, hcr->gammaH_over_c, *o.cohesion_kPa, *o.unit_weight_kN_m3);
    }
    if (seq && (!fos || o.failures_given)) print_table(o, *seq);
  }
  if (!o.out.empty()) {
    {
      std::ofstream out(dir / "bound.json");
      out << j.dump(2) << '\n';
      if (!out) throw CommandError("error writing " + (dir / "bound.json").string());
    }
    la::SequenceResult none;
    none.scene = scene;
    write_csv(dir / "bound.csv", o, seq ? *seq : none);
    write_csv_columns(dir / "bound_columns.txt");
    const bool fig = seq && write_figure(dir, o, *seq);
    if (seq && !fig) std::fprintf(stderr, "demla bound: gnuplot not found; wrote bound.json and bound.csv, no figure\n");
    if (!o.json && !global_options().quiet) {
      std::printf("  wrote %s/bound.json, bound.csv (columns: bound_columns.txt)%s\n", dir.string().c_str(),
                  fig ? ", bound.png, bound.svg (bound.gp)" : "");
    }
  }
  if (!seq) return;
  const la::SequenceResult& r = *seq;
  const std::size_t got = r.failures.size() + (r.unbounded_failure ? 1 : 0);
  if (r.stop != la::StopReason::completed && got < static_cast<std::size_t>(o.failures) && !o.json &&
      (!fos || o.failures_given)) {
    std::fprintf(stderr, "demla bound: stopped after %zu of %d failures: %s\n", got, o.failures,
                 r.stop_message.c_str());
  }
  // An optimum on the search box's outer bound is an upper bound of that box only: say so.
  std::string on_bound;
  for (const la::FailureRecord& f : r.failures)
    if (f.at_search_bound) on_bound += (on_bound.empty() ? "" : ", ") + std::to_string(f.index);
  if (!on_bound.empty())
    std::fprintf(stderr,
                 "demla bound: warning: failure%s %s lie%s on an outer bound of the largest search box: a mechanism "
                 "outside it may need more cohesion\n",
                 on_bound.find(',') == std::string::npos ? "" : "s", on_bound.c_str(),
                 on_bound.find(',') == std::string::npos ? "s" : "");
}

// The inputs of `demla bound`, one row each: the option, the key of a --scene file, the
// validator both go through, and how a text value is stored. The options, the scene-file
// reader and the help text are all made from this one table.
struct BoundKey {
  const char* option;  // command-line option
  const char* key;     // TOML key in a --scene file
  const char* help;
  std::function<CLI::Option*(CLI::App&, BoundOptions&, const std::string& help)> add;  // registers the option
  std::function<void(BoundOptions&, const std::string&)> set;  // stores a (validated) text value
  std::optional<CLI::Validator> check;                        // none: any text
};

double to_double(const std::string& t) { return std::stod(t); }

const std::vector<BoundKey>& bound_keys() {
  const double inf = std::numeric_limits<double>::infinity();
  static const std::vector<BoundKey> keys = {
      {"--phi-deg", "phi_deg", "Friction angle (deg), in [0, 90); A:B:STEP with --chart",
       [](CLI::App& a, BoundOptions& o, const std::string& h) {
         return a.add_option("--phi-deg", o.phi_text, h)->type_name("NUMBER in [0, 90)");
       },
       [](BoundOptions& o, const std::string& t) { o.phi_text = t; }, {}},
      {"--beta-deg", "beta_deg",
       "Face angle (deg), in (phi - atan(kh), 90] (any, for a factor of safety); A:B:STEP with --chart",
       [](CLI::App& a, BoundOptions& o, const std::string& h) {
         return a.add_option("--beta-deg", o.beta_text, h)->capture_default_str()->type_name("NUMBER in (0, 90]");
       },
       [](BoundOptions& o, const std::string& t) { o.beta_text = t; }, {}},
      {"--height-m", "height_m", "Cliff height H (m): with the unit weight, gives c in kPa",
       [](CLI::App& a, BoundOptions& o, const std::string& h) { return a.add_option("--height-m", o.height_m, h); },
       [](BoundOptions& o, const std::string& t) { o.height_m = to_double(t); }, finite_in(0, true, inf, true)},
      {"--unit-weight-kN-m3", "unit_weight_kN_m3", "Unit weight gamma (kN/m3)",
       [](CLI::App& a, BoundOptions& o, const std::string& h) {
         return a.add_option("--unit-weight-kN-m3", o.unit_weight_kN_m3, h);
       },
       [](BoundOptions& o, const std::string& t) { o.unit_weight_kN_m3 = to_double(t); }, finite_in(0, true, inf, true)},
      {"--cohesion-kPa", "cohesion_kPa",
       "Cohesion c (kPa) of the slope: gives its factor of safety (or, with --solve height, H_cr)",
       [](CLI::App& a, BoundOptions& o, const std::string& h) { return a.add_option("--cohesion-kPa", o.cohesion_kPa, h); },
       [](BoundOptions& o, const std::string& t) { o.cohesion_kPa = to_double(t); }, finite_in(0, false, inf, true)},
      {"--kh", "kh",
       "Pseudo-static seismic coefficient: horizontal body force kh gamma towards the face, in [0, 1); above "
       "tan(phi) the level ground fails (refused, but for a factor of safety)",
       [](CLI::App& a, BoundOptions& o, const std::string& h) {
         return a.add_option("--kh", o.kh, h)->capture_default_str();
       },
       [](BoundOptions& o, const std::string& t) { o.kh = to_double(t); }, finite_in(0, false, 1, true)},
      {"--solve", "solve",
       "What to compute: cohesion (the critical c, default), factor (of safety; default with --cohesion-kPa), "
       "height (H_cr)",
       [](CLI::App& a, BoundOptions& o, const std::string& h) { return a.add_option("--solve", o.solve, h); },
       [](BoundOptions& o, const std::string& t) { o.solve = t; }, CLI::IsMember({"cohesion", "factor", "height"})},
      {"--failures", "failures", "Number of successive failures",
       [](CLI::App& a, BoundOptions& o, const std::string& h) {
         return a.add_option("--failures", o.failures, h)->capture_default_str();
       },
       [](BoundOptions& o, const std::string& t) { o.failures = std::stoi(t); }, integer_in(1, 1000)},
      {"--chart", "chart", "Stability chart gamma H / c over --phi-deg A:B:STEP x --beta-deg A:B:STEP",
       [](CLI::App& a, BoundOptions& o, const std::string& h) { return a.add_flag("--chart", o.chart, h); },
       [](BoundOptions& o, const std::string& t) { o.chart = t == "true"; }, CLI::IsMember({"true", "false"})},
      {"--threads", "threads", "Worker threads for --chart (0 = every core)",
       [](CLI::App& a, BoundOptions& o, const std::string& h) {
         return a.add_option("--threads", o.threads, h)->capture_default_str();
       },
       [](BoundOptions& o, const std::string& t) { o.threads = std::stoi(t); }, integer_in(0, 1024)},
      {"--out", "out", "Folder for the JSON, CSV and the figure (PNG, SVG)",
       [](CLI::App& a, BoundOptions& o, const std::string& h) { return a.add_option("--out", o.out, h)->type_name("DIR"); },
       [](BoundOptions& o, const std::string& t) { o.out = t; }, {}},
  };
  return keys;
}

// Reads a --scene file through the key table: every key must be known and its value pass the
// option's validator (refused with file:line:column and the key); an option given on the
// command line wins over the file.
void apply_scene_file(BoundOptions& o, const CLI::App& sub) {
  std::vector<dem::TomlEntry> entries;
  try {
    entries = dem::read_toml_entries(o.scene);
  } catch (const dem::SceneFileError& e) {
    throw InputError(e.what());
  }
  for (const dem::TomlEntry& e : entries) {
    const auto where = o.scene + ":" + std::to_string(e.line) + ":" + std::to_string(e.column) + ": key '" + e.key + "': ";
    const BoundKey* row = nullptr;
    for (const BoundKey& k : bound_keys())
      if (e.key == k.key) row = &k;
    if (!row) {
      std::vector<std::string> keys;
      std::string known;
      for (const BoundKey& k : bound_keys()) {
        keys.emplace_back(k.key);
        known += (known.empty() ? "" : ", ") + std::string(k.key);
      }
      const auto near = dem::nearest_names(e.key, keys);
      throw InputError(where + "unknown key; " + (near.empty() ? "keys: " + known : dem::did_you_mean(near)));
    }
    std::string text;
    if (const auto* d = std::get_if<double>(&e.value)) {
      text = text::number(*d);
    } else if (const auto* i = std::get_if<std::int64_t>(&e.value)) {
      text = std::to_string(*i);
    } else if (const auto* b = std::get_if<bool>(&e.value)) {
      text = *b ? "true" : "false";
    } else {
      text = std::get<std::string>(e.value);
    }
    if (row->check) {
      std::string checked = text;
      const std::string err = (*row->check)(checked);
      if (!err.empty()) throw InputError(where + err);
    }
    if (sub.count(row->option) == 0) {
      row->set(o, text);
      o.scene_at[e.key] = where;
    }
  }
}

}  // namespace

void add_bound_command(CLI::App& app) {
  auto opts = std::make_shared<BoundOptions>();
  CLI::App* sub = app.add_subcommand("bound", "Log-spiral upper bound of a slope: critical cohesion and successive "
                                              "failures, factor of safety, critical height, stability charts");
  for (const BoundKey& k : bound_keys()) {
    CLI::Option* opt = k.add(*sub, *opts, std::string(k.help) + " [scene key " + k.key + "]");
    if (k.check) opt->check(*k.check);
  }
  sub->add_option("--scene", opts->scene, "TOML file with any of the inputs above (keys in brackets); options win")
      ->check(CLI::ExistingFile);
  sub->add_flag("--json", opts->json, "Print one JSON object instead of the table");
  sub->callback([opts, sub]() {
    BoundOptions o = *opts;
    if (!o.scene.empty()) apply_scene_file(o, *sub);
    o.failures_given = sub->count("--failures") > 0 || o.scene_at.count("failures") > 0;
    if (o.phi_text.empty()) throw CLI::ValidationError("--phi-deg", "is required (or phi_deg in a --scene file)");
    run_bound(o);
  });
}

}  // namespace demla::app
