// Figures of `demla compare` (figures.hpp): gnuplot scripts + data, rendered without a shell.
#include "demla/compare/figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <system_error>
#include <tuple>
#include <utility>

#include "demla/compare/fronts_compare.hpp"
#include "demla/compare/ladder.hpp"
#include "demla/compare/process.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/text/number.hpp"

namespace demla::compare {

namespace fs = std::filesystem;

namespace {

// A gnuplot single-quoted string: a quote inside is doubled; line breaks become spaces.
std::string gp_quote(const std::string& text) {
  std::string out = "'";
  for (const char ch : text) {
    if (ch == '\'')
      out += "''";
    else if (ch == '\n' || ch == '\r')
      out += ' ';
    else
      out += ch;
  }
  return out + "'";
}

void remove_quietly(const fs::path& p) {
  std::error_code ec;
  fs::remove(p, ec);
}

bool non_empty_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && fs::file_size(p, ec) > 0;
}

// The folder of a report's gnuplot scripts, data and logs: beside index.html only the figures.
fs::path gnuplot_dir(const fs::path& dir) { return dir / "gnuplot"; }

// NAME.gp (the plot) and NAME_render.gp (PNG then SVG) in dir/gnuplot, then gnuplot there,
// writing dir/NAME.png and .svg. The old PNG and SVG go first, and again on any failure: a
// figure on disk is always this run's.
bool render(const fs::path& dir, const std::string& name, const std::string& body, int width, int height,
            std::string* note) {
  const fs::path png = dir / (name + ".png"), svg = dir / (name + ".svg"), gp = gnuplot_dir(dir);
  remove_quietly(png);
  remove_quietly(svg);
  const auto fail = [&](const std::string& why) {
    remove_quietly(png);
    remove_quietly(svg);
    if (note) *note = why;
    return false;
  };
  fs::create_directories(gp);
  dem::write_text_atomically(gp / (name + ".gp"),
                             "# demla compare: figure " + name + ". Run here: gnuplot " + name + "_render.gp\n" + body);
  const std::string size = std::to_string(width) + ',' + std::to_string(height);
  dem::write_text_atomically(gp / (name + "_render.gp"),
                             "set terminal pngcairo size " + size + " font 'sans,10' noenhanced\nset output '../" + name +
                                 ".png'\nload '" + name + ".gp'\nset terminal svg size " + size +
                                 " noenhanced\nset output '../" + name + ".svg'\nload '" + name + ".gp'\nset output\n");
  const std::string log = "gnuplot/" + name + "_gnuplot.log";
  if (!find_program("gnuplot")) return fail("gnuplot not found: figure " + name + " not made");
  ProcessOptions po;
  po.working_dir = gp;
  po.output_log = dir / log;
  const ProcessResult pr = run_program({"gnuplot", name + "_render.gp"}, po);
  if (!pr.ok())
    return fail("gnuplot failed" + (pr.error.empty() ? std::string() : " (" + pr.error + ")") + ": figure " + name +
                " not made; see " + log);
  if (!non_empty_file(png) || !non_empty_file(svg)) return fail("gnuplot wrote no " + name + ".png or .svg; see " + log);
  return true;
}

double number_or_nan(const nlohmann::json& j, const char* key) {
  if (!j.is_object()) return std::nan("");
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : std::nan("");
}

// An interval [lo, hi] of a failure's entry, or NaNs.
std::pair<double, double> interval_of(const nlohmann::json& f, const char* key) {
  const double nan = std::nan("");
  if (!f.is_object() || !f.contains(key)) return {nan, nan};
  const nlohmann::json& b = f[key];
  if (!(b.is_array() && b.size() == 2 && b[0].is_number() && b[1].is_number())) return {nan, nan};
  return {b[0].get<double>(), b[1].get<double>()};
}

// The (L/H, c/(gamma H)) points of one failures array, each with its index ("index", else its
// 1-based position), its bracket and its band (the entry's bracket_key and band_key
// intervals, when given); entries with found == false or a missing number are skipped.
// Which DEM events a series takes: every entry, the failures (no kind, or "failure"), or the
// slips and remnants.
enum class Events { all, failures, others };
bool is_failure(const nlohmann::json& f) {
  return !f.is_object() || !f.contains("kind") || !f["kind"].is_string() || f["kind"] == "failure" || f["kind"] == "";
}

SequenceSeries series_of(const nlohmann::json& failures, std::string label, const char* bracket_key = nullptr,
                         const char* band_key = nullptr, Events events = Events::all) {
  SequenceSeries s;
  s.label = std::move(label);
  if (!failures.is_array()) return s;
  int position = 0;
  for (const nlohmann::json& f : failures) {
    ++position;
    if (events == Events::failures && !is_failure(f)) continue;
    if (events == Events::others && is_failure(f)) continue;
    if (f.is_object() && f.contains("found") && f["found"].is_boolean() && !f["found"].get<bool>()) continue;
    const double L = number_or_nan(f, "L_over_H"), c = number_or_nan(f, "c_over_gammaH");
    if (!std::isfinite(L) || !std::isfinite(c)) continue;
    SequencePointLH p;
    p.L_over_H = L;
    p.c_over_gammaH = c;
    p.index = f.is_object() && f.contains("index") && f["index"].is_number_integer() ? f["index"].get<int>() : position;
    if (events == Events::failures && f.is_object() && f.contains("failure") && f["failure"].is_number_integer())
      p.index = f["failure"].get<int>();
    if (bracket_key) std::tie(p.bracket_lo, p.bracket_hi) = interval_of(f, bracket_key);
    if (band_key) std::tie(p.band_lo, p.band_hi) = interval_of(f, band_key);
    s.points.push_back(p);
  }
  return s;
}

const nlohmann::json& section(const nlohmann::json& j, const char* key) {
  static const nlohmann::json none;
  if (!j.is_object()) return none;
  const auto it = j.find(key);
  return it != j.end() ? *it : none;
}

}  // namespace

// The paper's statements on figure 24 (Utili & Nova 2008, section 5.3.2 and 5.3.3), the only
// figures its text gives for it.
constexpr double kPaperCohesionWithin = 0.20;     // DEM lambda = 66.7 vs LA, c/(gamma H)
constexpr double kPaperRetreatWithin = 0.14;      // same, L/H
constexpr double kPaperSecondFailureC = 0.049;    // strong erosion, failure 2, c/(gamma H)

std::string paper_figure24_caption() {
  return "The paper's text prints no point of its figure 24 (only the axes and the legend: L.A., lambda = 66.7, "
         "lambda = 200). It states that the DEM with lambda = 66.7 lies within 20 % of the limit analysis in "
         "c/(gamma H) and within 14 % in L/H (drawn as a box around each of our LA points), that lambda = 66.7 is "
         "closer to the limit analysis than lambda = 200, and that under strong erosion the second failure occurs "
         "at c/(gamma H) = 0.049 (section 5.3.3, lambda not stated; drawn as a dotted line).";
}

SequenceFigureInput sequence_figure_input(const nlohmann::json& report) {
  SequenceFigureInput in;
  const nlohmann::json& scene = section(report, "scene");
  std::string scene_name = scene.is_object() && scene.contains("name") && scene["name"].is_string()
                               ? scene["name"].get<std::string>()
                               : std::string();
  in.title = "Failure sequence: c/(gamma H) against L/H" + (scene_name.empty() ? "" : " (" + scene_name + ")");
  in.la = series_of(section(section(report, "la"), "failures"), "limit analysis (sequence)", nullptr,
                    "c_over_gammaH_phi_ci");
  // The LA on the DEM's profile before each DEM failure (not before a slip).
  {
    nlohmann::json before = nlohmann::json::array();
    const nlohmann::json& prof = section(section(report, "la_on_dem_profile"), "failures");
    const nlohmann::json& ev = section(section(report, "dem"), "failures");
    if (prof.is_array()) {
      for (std::size_t k = 0; k < prof.size(); ++k) {
        if (ev.is_array() && k < ev.size() && !is_failure(ev[k])) continue;
        nlohmann::json e = prof[k];
        if (ev.is_array() && k < ev.size() && ev[k].contains("failure") && ev[k]["failure"].is_number_integer())
          e["index"] = ev[k]["failure"];
        before.push_back(e);
      }
    }
    in.la_on_dem_profile = series_of(before, "limit analysis on the DEM profile");
  }
  const double lambda = number_or_nan(scene, "lambda");
  std::string dem_label = "DEM";
  if (std::isfinite(lambda)) {
    char buf[48];
    std::snprintf(buf, sizeof buf, " lambda = %g", lambda);
    dem_label += buf;
  }
  const nlohmann::json& dem = section(report, "dem");
  if (dem.is_object() && dem.contains("erosion") && dem["erosion"].is_string())
    dem_label += ", " + dem["erosion"].get<std::string>() + " erosion";
  SequenceSeries d =
      series_of(section(dem, "failures"), dem_label, "c_bracket", "c_over_gammaH_calibration_ci", Events::failures);
  if (!d.points.empty()) in.dem.push_back(std::move(d));
  in.dem_slips = series_of(section(dem, "failures"), "DEM slips and remnants (not paired)", nullptr, nullptr, Events::others);
  // The packings' means, per failure: the c and L rows against the pure LA.
  const nlohmann::json& v = section(report, "verdicts");
  const nlohmann::json& pk = section(report, "packings");
  const int n = pk.is_object() && pk.contains("packings") && pk["packings"].is_number_integer() ? pk["packings"].get<int>() : 1;
  if (v.is_array() && n > 1) {
    in.dem_mean.label = "DEM mean over " + std::to_string(n) + " packings, 95 % intervals";
    for (const nlohmann::json& c : v) {
      if (c.value("reference", "") != "la" || c.value("quantity", "") != "c_over_gammaH") continue;
      for (const nlohmann::json& l : v) {
        if (l.value("reference", "") != "la" || l.value("quantity", "") != "L_over_H" || l["failure"] != c["failure"]) continue;
        SequencePointLH p;
        p.index = c["failure"].get<int>();
        p.c_over_gammaH = number_or_nan(c, "dem_mean");
        p.L_over_H = number_or_nan(l, "dem_mean");
        p.bracket_lo = number_or_nan(c, "ci_lo");
        p.bracket_hi = number_or_nan(c, "ci_hi");
        p.L_lo = number_or_nan(l, "ci_lo");
        p.L_hi = number_or_nan(l, "ci_hi");
        in.dem_mean.points.push_back(p);
      }
    }
  }
  return in;
}

bool sequence_figure(const fs::path& dir, const std::string& name, const SequenceFigureInput& input,
                     std::string* note) {
  fs::create_directories(gnuplot_dir(dir));
  std::string plot;
  const auto add = [&](const std::string& clause) { plot += (plot.empty() ? "plot " : ", \\\n     ") + clause; };
  // Columns: 1 L/H, 2 c/(gamma H), 3 the failure's index, 4-5 its bracket, 6-7 its band, 8-9
  // an interval of L/H (NaN when absent: gnuplot skips the bar).
  const auto write_series = [&](const SequenceSeries& s, const std::string& file) {
    std::string text =
        "# " + s.label + "\n# L_over_H c_over_gammaH index c_bracket_lo c_bracket_hi c_band_lo c_band_hi L_lo L_hi\n";
    const auto field = [](double v) { return std::isfinite(v) ? text::number(v) : std::string("NaN"); };
    for (const SequencePointLH& p : s.points)
      text += text::number(p.L_over_H) + ' ' + text::number(p.c_over_gammaH) + ' ' + std::to_string(p.index) + ' ' + field(p.bracket_lo) +
              ' ' + field(p.bracket_hi) + ' ' + field(p.band_lo) + ' ' + field(p.band_hi) + ' ' + field(p.L_lo) + ' ' +
              field(p.L_hi) + '\n';
    dem::write_text_atomically(gnuplot_dir(dir) / file, text);
  };
  const auto has = [](const SequenceSeries& s, double SequencePointLH::*lo) {
    return std::any_of(s.points.begin(), s.points.end(), [&](const SequencePointLH& p) { return std::isfinite(p.*lo); });
  };
  // The bands (wide, pale) and brackets (the series' colour) as error bars, then the points
  // joined in order, then their numbers.
  const auto bars = [&](const SequenceSeries& s, const std::string& file, const std::string& colour, const std::string& pale,
                        const std::string& who, const std::string& band_title) {
    if (has(s, &SequencePointLH::band_lo))
      add("'" + file + "' using 1:2:6:7 with yerrorbars ps 0 lw 5 lc rgb '" + pale + "' title " + gp_quote(who + band_title));
    if (has(s, &SequencePointLH::bracket_lo))
      add("'" + file + "' using 1:2:4:5 with yerrorbars ps 0 lw 1.5 lc rgb '" + colour + "' title " +
          gp_quote(who + ": onset bracket of c"));
  };
  const auto numbers = [&](const std::string& file, const std::string& colour, const std::string& offset) {
    add("'" + file + "' using 1:2:(sprintf('%d', $3)) with labels offset " + offset + " tc rgb '" + colour + "' notitle");
  };
  if (!input.la.points.empty()) {
    const std::string file = name + "_la.dat";
    write_series(input.la, file);
    bars(input.la, file, "#1f4e9e", "#b9c9e8", "LA", ": over the calibration's 95 % band of phi");
    add("'" + file + "' using 1:2 with linespoints pt 6 ps 1.6 lw 1.5 lc rgb '#1f4e9e' title " + gp_quote(input.la.label));
    numbers(file, "#1f4e9e", "char -1.2, char -0.9");
    if (input.paper_reading) {
      // boxxyerror: x y xlow xhigh ylow yhigh.
      add("'" + file + "' using 1:2:($1*" + text::number(1.0 - kPaperRetreatWithin) + "):($1*" + text::number(1.0 + kPaperRetreatWithin) +
          "):($2*" + text::number(1.0 - kPaperCohesionWithin) + "):($2*" + text::number(1.0 + kPaperCohesionWithin) +
          ") with boxxyerror lc rgb '#6f8fc8' dt 2 fs empty title "
          "'paper: DEM lambda = 66.7 within 20 % (c) and 14 % (L) of LA'");
    }
  }
  if (!input.la_on_dem_profile.points.empty()) {
    const std::string file = name + "_la_profile.dat";
    write_series(input.la_on_dem_profile, file);
    add("'" + file + "' using 1:2 with points pt 12 ps 1.6 lc rgb '#2a9d3a' title " +
        gp_quote(input.la_on_dem_profile.label));
    numbers(file, "#2a9d3a", "char 1.2, char -0.9");
  }
  const int pts[] = {8, 4, 10, 14};
  const char* colours[] = {"#d0021b", "#e67e00", "#7b3fa0", "#444444"};
  const char* pales[] = {"#f4b4bb", "#f6cf99", "#d3bde0", "#bbbbbb"};
  for (std::size_t k = 0; k < input.dem.size(); ++k) {
    if (input.dem[k].points.empty()) continue;
    const std::string file = name + "_dem" + std::to_string(k) + ".dat";
    write_series(input.dem[k], file);
    const std::string who = input.dem.size() > 1 ? input.dem[k].label : std::string("DEM");
    bars(input.dem[k], file, colours[k % 4], pales[k % 4], who, ": calibration 95 % band of c");
    add("'" + file + "' using 1:2 with linespoints pt " + std::to_string(pts[k % 4]) + " ps 1.6 lw 1.5 lc rgb '" +
        colours[k % 4] + "' title " + gp_quote(input.dem[k].label));
    numbers(file, colours[k % 4], "char 1.2, char 0.9");
  }
  if (!input.dem_slips.points.empty()) {
    const std::string file = name + "_dem_slips.dat";
    write_series(input.dem_slips, file);
    add("'" + file + "' using 1:2 with points pt 2 ps 1.4 lw 1.5 lc rgb '#888888' title " + gp_quote(input.dem_slips.label));
  }
  if (!input.dem_mean.points.empty()) {
    const std::string file = name + "_dem_mean.dat";
    write_series(input.dem_mean, file);
    add("'" + file + "' using 1:2:8:9:4:5 with xyerrorbars pt 7 ps 1.2 lw 1.5 lc rgb '#111111' title " +
        gp_quote(input.dem_mean.label));
    numbers(file, "#111111", "char -1.2, char 0.9");
  }
  if (plot.empty()) {
    remove_quietly(dir / (name + ".png"));
    remove_quietly(dir / (name + ".svg"));
    if (note) *note = "no failure of either method to plot: figure " + name + " not made";
    return false;
  }
  if (input.paper_reading)
    add(text::number(kPaperSecondFailureC) +
        " with lines dt 3 lw 1.5 lc rgb 'gray40' title 'paper: 2nd failure, strong erosion, c/(gamma H) = 0.049'");
  std::string body = "set title " + gp_quote(input.title) +
                     "\nset xlabel 'L/H (crest retreat)'\nset ylabel 'c/(gamma H)'\nset key below\n"
                     "set datafile missing 'NaN'\n"
                     "set xrange [0:*]\nset yrange [0:*]\nset offsets 0, graph 0.05, graph 0.05, 0\nset grid\n";
  body += plot + "\n";
  return render(dir, name, body, 900, 700, note);
}

std::vector<std::size_t> pareto_front(const std::vector<TimeErrorPoint>& points) {
  std::vector<std::size_t> front;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const TimeErrorPoint& p = points[i];
    if (std::isnan(p.wall_time_s) || std::isnan(p.error)) continue;
    bool dominated = false;
    for (std::size_t j = 0; j < points.size() && !dominated; ++j) {
      const TimeErrorPoint& q = points[j];
      if (j == i || std::isnan(q.wall_time_s) || std::isnan(q.error)) continue;
      dominated = q.wall_time_s <= p.wall_time_s && q.error <= p.error &&
                  (q.wall_time_s < p.wall_time_s || q.error < p.error);
    }
    if (!dominated) front.push_back(i);
  }
  return front;
}

std::vector<LadderRungPoint> ladder_points(const nlohmann::json& report) {
  std::vector<LadderRungPoint> out;
  const nlohmann::json& rungs = section(section(report, "ladder"), "rungs");
  if (!rungs.is_array()) return out;
  for (const nlohmann::json& r : rungs) {
    if (!r.is_object()) continue;
    LadderRungPoint p;
    p.name = r.contains("name") && r["name"].is_string() ? r["name"].get<std::string>() : std::string("rung");
    p.wall_time_s = number_or_nan(r, "wall_time_s");
    double sum = 0.0;
    std::size_t n = 0;
    const nlohmann::json& rel = section(r, "error_c_rel");
    if (rel.is_array()) {
      for (const nlohmann::json& e : rel) {
        if (e.is_number() && std::isfinite(e.get<double>())) {
          sum += std::fabs(e.get<double>());
          ++n;
        }
      }
    }
    double first = number_or_nan(r, "error_c_first");
    if (!std::isfinite(first) && rel.is_array() && !rel.empty() && rel[0].is_number()) first = rel[0].get<double>();
    p.abs_error_c_first = std::fabs(first);
    p.abs_error_c_mean = n ? sum / static_cast<double>(n) : std::nan("");
    if (std::isfinite(p.wall_time_s) && std::isfinite(p.abs_error_c_first)) out.push_back(p);
  }
  return out;
}

bool error_time_figure(const fs::path& dir, const std::string& name, const std::string& title,
                       const std::vector<LadderRungPoint>& rungs, std::string* note) {
  fs::create_directories(gnuplot_dir(dir));
  // Log x: only positive times can be drawn.
  std::vector<LadderRungPoint> r;
  for (const LadderRungPoint& p : rungs)
    if (p.wall_time_s > 0.0 && std::isfinite(p.abs_error_c_first)) r.push_back(p);
  if (r.empty()) {
    remove_quietly(dir / (name + ".png"));
    remove_quietly(dir / (name + ".svg"));
    if (note) *note = "no ladder rung with a positive wall time and an error: figure " + name + " not made";
    return false;
  }
  std::vector<TimeErrorPoint> first, mean;
  for (const LadderRungPoint& p : r) {
    first.push_back({p.wall_time_s, p.abs_error_c_first});
    mean.push_back({p.wall_time_s, p.abs_error_c_mean});
  }
  // One data file of every rung, and one per front sorted by time (a staircase).
  std::string text = "# wall_time_s abs_error_c_first abs_error_c_mean name\n";
  for (const LadderRungPoint& p : r) {
    std::string label = p.name;
    std::replace(label.begin(), label.end(), '"', '\'');
    std::replace(label.begin(), label.end(), '\n', ' ');
    text += text::number(p.wall_time_s) + ' ' + text::number(p.abs_error_c_first) + ' ' +
            (std::isfinite(p.abs_error_c_mean) ? text::number(p.abs_error_c_mean) : std::string("NaN")) + " \"" + label + "\"\n";
  }
  dem::write_text_atomically(gnuplot_dir(dir) / (name + "_rungs.dat"), text);
  const auto write_front = [&](const std::vector<TimeErrorPoint>& pts, const std::string& file) {
    std::vector<std::size_t> idx = pareto_front(pts);
    std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return pts[a].wall_time_s < pts[b].wall_time_s; });
    std::string t = "# Pareto front (wall_time_s, |error|), sorted by time\n";
    for (const std::size_t i : idx) t += text::number(pts[i].wall_time_s) + ' ' + text::number(pts[i].error) + '\n';
    dem::write_text_atomically(gnuplot_dir(dir) / file, t);
    return !idx.empty();
  };
  const bool has_first = write_front(first, name + "_front_first.dat");
  const bool has_mean = write_front(mean, name + "_front_mean.dat");
  std::string body = "set title " + gp_quote(title) +
                     "\nset logscale x\nset xlabel 'wall time (s)'\nset ylabel '|relative error| of c/(gamma H)'\n"
                     "set yrange [0:*]\nset offsets graph 0.05, graph 0.15, graph 0.12, 0\nset grid\nset key below\n"
                     "set datafile missing 'NaN'\n";
  const std::string rf = "'" + name + "_rungs.dat'";
  body += "plot " + rf + " using 1:2 with points pt 7 ps 1.5 lc rgb '#d0021b' title 'first failure', \\\n";
  body += "     " + rf + " using 1:3 with points pt 5 ps 1.5 lc rgb '#1f4e9e' title 'mean over failures', \\\n";
  if (has_first)
    body += "     '" + name + "_front_first.dat' using 1:2 with steps dt 2 lc rgb '#d0021b' notitle, '" + name +
            "_front_first.dat' using 1:2 with points pt 6 ps 3 lc rgb '#d0021b' title 'Pareto front (first failure)', \\\n";
  if (has_mean)
    body += "     '" + name + "_front_mean.dat' using 1:2 with steps dt 2 lc rgb '#1f4e9e' notitle, '" + name +
            "_front_mean.dat' using 1:2 with points pt 4 ps 3 lc rgb '#1f4e9e' title 'Pareto front (mean)', \\\n";
  body += "     " + rf + " using 1:2:4 with labels offset 1,1 left notitle\n";
  return render(dir, name, body, 900, 600, note);
}

bool error_lambda_figure(const fs::path& dir, const std::string& name, const nlohmann::json& ladder, std::string* note) {
  fs::create_directories(gnuplot_dir(dir));
  const auto get = [](const nlohmann::json& j, const char* key) {
    return j.is_object() && j.contains(key) ? j[key] : nlohmann::json();
  };
  // The lambdas with two packings or more: their means and intervals; every packing of them.
  std::string means = "# lambda mean_error_c_first ci95_low ci95_high runs\n", runs = "# lambda error_c_first name\n";
  std::vector<double> lambdas;
  for (const nlohmann::json& g : get(ladder, "by_lambda")) {
    if (g.value("runs", 0) < 2 || !get(g, "ci95_low_error_c_first").is_number()) continue;
    lambdas.push_back(g["lambda"].get<double>());
    means += text::number(g["lambda"].get<double>()) + ' ' + text::number(g["mean_error_c_first"].get<double>()) + ' ' +
             text::number(g["ci95_low_error_c_first"].get<double>()) + ' ' + text::number(g["ci95_high_error_c_first"].get<double>()) + ' ' +
             std::to_string(g["runs"].get<int>()) + '\n';
  }
  if (lambdas.empty()) {
    remove_quietly(dir / (name + ".png"));
    remove_quietly(dir / (name + ".svg"));
    if (note) *note = "no lambda of the ladder has two packings (--ladder-seeds): figure " + name + " not made";
    return false;
  }
  for (const nlohmann::json& r : get(ladder, "rungs")) {
    const double lambda = r.value("lambda", 0.0);
    if (!is_resolution_row(r) || std::find(lambdas.begin(), lambdas.end(), lambda) == lambdas.end()) continue;
    runs += text::number(lambda) + ' ' + text::number(r["error_c_first"].get<double>()) + " \"" + r.value("name", std::string()) + "\"\n";
  }
  dem::write_text_atomically(gnuplot_dir(dir) / (name + "_means.dat"), means);
  dem::write_text_atomically(gnuplot_dir(dir) / (name + "_runs.dat"), runs);
  const nlohmann::json tr = get(ladder, "trend");
  std::string title = "First-failure error of c/(gamma H) against lambda, over the packings";
  if (tr.is_object() && tr.contains("verdict")) title += " (error falling as lambda falls: " + tr["verdict"].get<std::string>() + ")";
  // x: log lambda from coarse (left) to fine (right), a tic at each lambda plotted.
  const auto [lmin, lmax] = std::minmax_element(lambdas.begin(), lambdas.end());
  std::string tics;
  for (double l : lambdas) tics += (tics.empty() ? "" : ", ") + text::number(l);
  const std::string body =
      "set title " + gp_quote(title) + "\nset logscale x\nset xrange [" + text::number(*lmax * 1.25) + ":" + text::number(*lmin / 1.25) +
      "]\nset xtics (" + tics + ")\nset xlabel 'lambda (radii scale; finer to the right)'\n"
      "set ylabel 'relative error of c/(gamma H), first failure'\nset format y '%+.0f %%'\nset grid\nset key below\n"
      "set offsets 0, 0, graph 0.1, graph 0.1\nset xzeroaxis lt -1\n"
      "plot '" + name + "_runs.dat' using 1:($2*100) with points pt 6 ps 1.2 lc rgb '#888888' title 'one packing', \\\n"
      "     '" + name + "_means.dat' using 1:($2*100):($3*100):($4*100) with yerrorbars pt 7 ps 1.6 lc rgb '#d0021b' "
      "title 'mean and its 95 % interval'\n";
  return render(dir, name, body, 900, 600, note);
}

FrontsFigureInput fronts_figure_input(const nlohmann::json& report) {
  FrontsFigureInput in;
  const nlohmann::json& d = report.contains("dem_fronts") ? report["dem_fronts"] : nlohmann::json();
  const nlohmann::json& la = report.contains("la_fronts") ? report["la_fronts"] : nlohmann::json();
  const nlohmann::json& sc = report.contains("scene") ? report["scene"] : nlohmann::json();
  const double nan = std::nan("");
  const auto num = [&](const nlohmann::json& v) { return v.is_number() ? v.get<double>() : nan; };
  in.title = (sc.is_object() && sc.contains("name") ? sc["name"].get<std::string>() + ": " : std::string()) +
             "crest retreat against time, DEM and limit analysis";
  if (d.is_object()) {
    if (d.contains("series"))
      for (const nlohmann::json& p : d["series"])
        if (p.is_array() && p.size() == 3) in.dem_series.push_back({num(p[0]), num(p[1]), num(p[2])});
    if (d.contains("events"))
      for (const nlohmann::json& e : d["events"]) {
        const std::string kind = e.value("kind", "");
        // A wedge where it is paired: its bonded crest, else the surface's (fronts_compare.hpp).
        const double bonded = number_or_nan(e, "L_over_H"), surface = number_or_nan(e, "L_surface_over_H");
        in.dem_events.push_back({number_or_nan(e, "time_yr"), kind == "wedge" ? wedge_crest_over_H(bonded, surface) : surface,
                                 e.value("index", 0), kind});
      }
    in.max_time_yr = number_or_nan(d, "time_yr");
  }
  if (la.is_object()) {
    if (la.contains("failures"))
      for (const nlohmann::json& f : la["failures"])
        in.la_failures.push_back({number_or_nan(f, "time_yr"), number_or_nan(f, "L_over_H"), f.value("index", 0),
                                  f.value("cascade", false) ? "cascade" : "wedge"});
    const nlohmann::json& c = la.contains("cohesionless_layer") ? la["cohesionless_layer"] : nlohmann::json();
    const double H = number_or_nan(sc, "height_m");
    if (c.is_object() && H > 0.0) {
      in.layer_onset_yr = number_or_nan(c, "onset_time_yr");
      in.layer_L_over_H = number_or_nan(c, "L_over_H");
      in.layer_crest_rate_over_H_per_yr = number_or_nan(c, "crest_retreat_rate_m_per_yr") / H;
    }
    if (!(in.max_time_yr > 0.0)) in.max_time_yr = number_or_nan(la, "max_time_yr");
  }
  return in;
}

bool fronts_retreat_figure(const fs::path& dir, const std::string& name, const FrontsFigureInput& in, std::string* note) {
  fs::create_directories(gnuplot_dir(dir));
  if (in.dem_series.empty() && in.la_failures.empty()) {
    remove_quietly(dir / (name + ".png"));
    remove_quietly(dir / (name + ".svg"));
    if (note) *note = "no DEM series and no LA failure: figure " + name + " not made";
    return false;
  }
  const auto n = [](double v) { return std::isfinite(v) ? text::number(v) : std::string("NaN"); };
  // The y range: the surface's crest, the events and the LA's failures (a bonded crest that
  // jumped to the back wall, and the ravelling line, are clipped to it).
  double top = 0.0;
  std::string series = "# time_yr L_surface_over_H L_over_H (bonded crest; NaN: none)\n";
  for (const auto& p : in.dem_series) {
    series += n(p[0]) + ' ' + n(p[1]) + ' ' + n(p[2]) + '\n';
    if (std::isfinite(p[1])) top = std::max(top, p[1]);
  }
  dem::write_text_atomically(gnuplot_dir(dir) / (name + "_dem.dat"), series);
  std::string events = "# time_yr L_over_H index kind (0 scratch, 1 wedge, 2 none)\n";
  for (const FrontsEventPoint& e : in.dem_events) {
    events += n(e.time_yr) + ' ' + n(e.L_over_H) + ' ' + std::to_string(e.index) + ' ' +
              (e.kind == "scratch" ? "0" : e.kind == "wedge" ? "1" : "2") + '\n';
    if (std::isfinite(e.L_over_H)) top = std::max(top, e.L_over_H);
  }
  dem::write_text_atomically(gnuplot_dir(dir) / (name + "_dem_events.dat"), events);
  // The LA's staircase: 0 until its first failure, then each failure's crest.
  std::string la = "# time_yr L_over_H index (a staircase from the original crest)\n0 0 0\n";
  for (const FrontsEventPoint& f : in.la_failures) {
    la += n(f.time_yr) + ' ' + n(f.L_over_H) + ' ' + std::to_string(f.index) + '\n';
    if (std::isfinite(f.L_over_H)) top = std::max(top, f.L_over_H);
  }
  const bool layer = std::isfinite(in.layer_onset_yr) && std::isfinite(in.layer_crest_rate_over_H_per_yr);
  const double horizon = in.max_time_yr > 0.0 ? in.max_time_yr : 0.0;
  // The last crest holds to the layer's onset (the ravelling goes on from there), else the horizon.
  const double hold_to = layer ? in.layer_onset_yr : horizon;
  if (!in.la_failures.empty() && hold_to > in.la_failures.back().time_yr)
    la += n(hold_to) + ' ' + n(in.la_failures.back().L_over_H) + " 0\n";
  dem::write_text_atomically(gnuplot_dir(dir) / (name + "_la.dat"), la);
  top = std::max(top, 0.1) * 1.25;
  std::string ravel = "# time_yr L_over_H (the LA's ravelling of its cohesionless layer at the crest's rate)\n";
  if (layer) {
    const double L0 = std::isfinite(in.layer_L_over_H) ? in.layer_L_over_H : 0.0;
    const double t_end = std::max(in.layer_onset_yr, horizon);
    ravel += n(in.layer_onset_yr) + ' ' + n(L0) + '\n' + n(t_end) + ' ' +
             n(L0 + in.layer_crest_rate_over_H_per_yr * (t_end - in.layer_onset_yr)) + '\n';
  }
  dem::write_text_atomically(gnuplot_dir(dir) / (name + "_la_ravelling.dat"), ravel);
  std::string body = "set title " + gp_quote(in.title) +
                     "\nset xlabel 'time (years)'\nset ylabel 'crest retreat L/H'\nset key top left\nset grid\n"
                     "set datafile missing 'NaN'\nset xrange [0:" + (horizon > 0.0 ? n(horizon) : std::string("*")) +
                     "]\nset yrange [0:" + n(top) + "]\n";
  const std::string df = "'" + name + "_dem.dat'", ef = "'" + name + "_dem_events.dat'";
  body += "plot " + df + " using 1:2 with steps lw 2 lc rgb '#1565c0' title 'DEM surface crest', \\\n";
  body += "     " + df + " using 1:3 with steps dt 2 lc rgb 'gray40' title 'DEM bonded crest', \\\n";
  body += "     " + ef + " using 1:($4==0?$2:1/0) with points pt 6 ps 1.3 lc rgb '#e65100' title 'DEM scratch event', \\\n";
  body += "     " + ef + " using 1:($4==1?$2:1/0) with points pt 5 ps 1.5 lc rgb '#b71c1c' title 'DEM wedge (bonded crest)', \\\n";
  body += "     '" + name + "_la.dat' using 1:2 with steps lw 2 lc rgb '#2e7d32' title 'LA failures (strong erosion)', \\\n";
  body += "     '" + name + "_la.dat' using 1:($3>0?$2:1/0) with points pt 9 ps 1.6 lc rgb '#2e7d32' notitle";
  if (layer)
    body += ", \\\n     '" + name + "_la_ravelling.dat' using 1:2 with lines dt 3 lw 2 lc rgb '#2e7d32' title "
            "'LA: ravelling of its cohesionless layer (vx + vy cot phi)'";
  body += "\n";
  return render(dir, name, body, 900, 600, note);
}

nlohmann::json make_report_figures(const fs::path& dir, const nlohmann::json& report) {
  nlohmann::json figures = nlohmann::json::array();
  const SequenceFigureInput seq = sequence_figure_input(report);
  if (!seq.la.points.empty() || !seq.dem.empty() || !seq.la_on_dem_profile.points.empty()) {
    std::string note;
    const bool made = sequence_figure(dir, "sequence", seq, &note);
    nlohmann::json e = {{"file", "sequence.png"},
                        {"svg", "sequence.svg"},
                        {"title", seq.title + " (the paper's figure 24)"},
                        {"caption", paper_figure24_caption()}};
    if (!made) e["note"] = note;
    figures.push_back(e);
  }
  const std::vector<LadderRungPoint> rungs = ladder_points(report);
  if (!rungs.empty()) {
    std::string note;
    const bool made = error_time_figure(dir, "error_time", "Error against run time (ladder)", rungs, &note);
    nlohmann::json e = {{"file", "error_time.png"},
                        {"svg", "error_time.svg"},
                        {"title", "Error against run time (ladder)"},
                        {"caption",
                         "Each rung's |relative error| of the DEM's c/(gamma H) against the limit analysis (first "
                         "failure, and mean over failures) against its wall time (log scale). Large open markers: "
                         "the Pareto front (no other rung is both faster and more accurate), joined as a staircase."}};
    if (!made) e["note"] = note;
    figures.push_back(e);
  }
  // The scatter over packings per lambda, when the ladder has packings.
  const nlohmann::json& ladder = report.contains("ladder") ? report["ladder"] : nlohmann::json();
  bool packings = false;
  if (ladder.is_object() && ladder.contains("by_lambda"))
    for (const nlohmann::json& g : ladder["by_lambda"]) packings = packings || g.value("runs", 0) >= 2;
  if (packings) {
    std::string note;
    const bool made = error_lambda_figure(dir, "error_lambda", ladder, &note);
    nlohmann::json e = {{"file", "error_lambda.png"},
                        {"svg", "error_lambda.svg"},
                        {"title", "First-failure error against lambda (packings)"},
                        {"caption",
                         "Each packing's signed relative error of the DEM's first-failure c/(gamma H) against the "
                         "limit analysis, per lambda (log scale, finer to the right), and each lambda's mean with its "
                         "95 % Student-t interval; the title gives the trend's verdict (|error| on log10 lambda)."}};
    if (!made) e["note"] = note;
    figures.push_back(e);
  }
  if (report.contains("dem_fronts")) {
    std::string note;
    const FrontsFigureInput in = fronts_figure_input(report);
    const bool made = fronts_retreat_figure(dir, "fronts_retreat", in, &note);
    nlohmann::json e = {{"file", "fronts_retreat.png"},
                        {"svg", "fronts_retreat.svg"},
                        {"title", in.title + " (the paper's figure 31)"},
                        {"caption",
                         "The DEM's crest retreat L/H against time under the weathering fronts: the surface's crest "
                         "(where the top surface ends) and the bonded crest (the front of the unmoved bonded top "
                         "discs; none once the top layer is fully weathered), its events by kind (a wedge at its "
                         "bonded crest, where it is paired). The limit analysis of the same fronts: its failures in "
                         "time (strong erosion) and, when it ends on a cohesionless layer, that layer's ravelling "
                         "from its onset at the crest's rate vx + vy cot(phi)."}};
    if (!made) e["note"] = note;
    figures.push_back(e);
  }
  return figures;
}

}  // namespace demla::compare
