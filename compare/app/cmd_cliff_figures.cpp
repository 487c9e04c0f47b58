// Figures of the DEM cliff (cliff_figures.hpp): gnuplot scripts + data, rendered without a shell.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <utility>

#include "cli_util.hpp"
#include "cliff_figures.hpp"
#include "commands.hpp"
#include "demla/compare/dem_profile.hpp"

namespace demla::app {

namespace {

namespace fs = std::filesystem;

// NAME.gp (the plot) and NAME_render.gp (PNG then SVG) in dir/gnuplot, then gnuplot there,
// writing dir/NAME.png and .svg.
bool render(const fs::path& dir, const std::string& name, const std::string& body, int width, int height) {
  const fs::path gp = dir / "gnuplot";
  {
    std::ofstream g(gp / (name + ".gp"));
    g << "# demla cliff: figure " << name << ". Run here: gnuplot " << name << "_render.gp\n" << body;
    std::ofstream r(gp / (name + "_render.gp"));
    r << "set terminal pngcairo size " << width << ',' << height << " font 'sans,10' noenhanced\n"
      << "set output '../" << name << ".png'\nload '" << name << ".gp'\n"
      << "set terminal svg size " << width << ',' << height << " noenhanced\nset output '../" << name
      << ".svg'\nload '" << name << ".gp'\nset output\n";
  }
  try {
    if (!render_gnuplot(gp, name + "_render.gp", name + "_gnuplot.log")) {
      std::fprintf(stderr, "demla cliff: gnuplot not found: no figure %s\n", name.c_str());
      return false;
    }
  } catch (const CommandError& e) {
    std::fprintf(stderr, "demla cliff: figure %s: %s\n", name.c_str(), e.what());
    return false;
  }
  return true;
}

// The largest radius and the rightmost disc edge (m): the figures' ranges.
std::pair<double, double> disc_extent(const dem::ParticleStore& P) {
  double rmax = 0.0, xmax = 0.0;
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    rmax = std::max(rmax, P.radius_m[p]);
    xmax = std::max(xmax, P.x_m[p] + P.radius_m[p]);
  }
  return {rmax, xmax};
}

}  // namespace

bool cliff_state_figure(const fs::path& dir, const std::string& name, const std::string& title, const dem::State& s,
                        double x_face_m, double y_top_m, const compare::VelocityArrows& arrows) {
  const dem::ParticleStore& P = s.particles;
  // Bond state per disc: 1 = at least one broken bond.
  std::vector<int> broken(P.size(), 0);
  const dem::ContactStore& C = s.contacts;
  if (!C.bond.empty()) {
    for (std::uint32_t c = 0; c < C.size(); ++c) {
      const auto b = static_cast<dem::BondState>(C.bond[c]);
      if (b == dem::BondState::broken_tension || b == dem::BondState::broken_shear) broken[C.i[c]] = broken[C.j[c]] = 1;
    }
  }
  if (!P.bonds_broken.empty()) {
    for (std::uint32_t p = 0; p < P.size(); ++p) {
      if (P.bonds_broken[p] > 0) broken[p] = 1;
    }
  }
  const auto [rmax, xmax] = disc_extent(P);
  // Arrows at the scene's fixed scale, for the discs not slower than its floor.
  const double scale = arrows.seconds();
  fs::create_directories(dir / "gnuplot");
  {
    std::ofstream d(dir / "gnuplot" / (name + "_discs.dat"));
    d << "# x_m y_m radius_m broken(0/1)\n";
    std::ofstream a(dir / "gnuplot" / (name + "_arrows.dat"));
    a << "# x_m y_m dx dy (velocity x " << scale << " s: " << arrows.key() << "; discs slower than "
      << arrows.min_speed_m_per_s << " m/s have none)\n";
    for (std::uint32_t p = 0; p < P.size(); ++p) {
      d << P.x_m[p] << ' ' << P.y_m[p] << ' ' << P.radius_m[p] << ' ' << broken[p] << '\n';
      const double v = std::hypot(P.vx_m_per_s[p], P.vy_m_per_s[p]);
      if (v >= arrows.min_speed_m_per_s)
        a << P.x_m[p] << ' ' << P.y_m[p] << ' ' << P.vx_m_per_s[p] * scale << ' ' << P.vy_m_per_s[p] * scale << '\n';
    }
  }
  std::string body;
  body += "set title '" + title + "'\nset size ratio -1\nset xlabel 'x (m)'\nset ylabel 'y (m)'\n";
  body += "set xrange [0:" + std::to_string(xmax) + "]\nset yrange [0:" + std::to_string(y_top_m + 4.0 * rmax) + "]\n";
  body += "set style fill solid 0.8 noborder\nset key outside top center horizontal\n";
  body += "set arrow from " + std::to_string(x_face_m) + ",graph 0 to " + std::to_string(x_face_m) +
          ",graph 1 nohead dt 2 lc rgb 'gray50'\n";
  body += "plot '" + name + "_discs.dat' using 1:2:3:($4==0?0x4a90d9:0xd0021b) with circles lc rgb variable notitle, \\\n";
  body += "     1/0 with points pt 7 lc rgb '#4a90d9' title 'bonds intact', 1/0 with points pt 7 lc rgb '#d0021b' title 'a bond broken', \\\n";
  body += "     '" + name + "_arrows.dat' using 1:2:3:4 with vectors head size screen 0.006,20 lc rgb 'black' title '" + arrows.key() + "'\n";
  return render(dir, name, body, 1400, 700);
}

bool failure_sequence_figure(const fs::path& dir, const std::string& name, const std::string& title,
                             const std::vector<SequenceCurve>& curves) {
  std::string body = "set title '" + title + "'\nset xlabel 'L/H'\nset ylabel 'c/(gamma H)'\nset key top right\n";
  body += "set xrange [0:*]\nset yrange [0:*]\nset grid\n";
  const int pts[] = {6, 8, 4, 10, 12};
  std::string plot = "plot ";
  fs::create_directories(dir / "gnuplot");
  for (std::size_t k = 0; k < curves.size(); ++k) {
    const std::string file = name + "_" + std::to_string(k) + ".dat";
    std::ofstream d(dir / "gnuplot" / file);
    d << "# " << curves[k].label << "\n# L_over_H c_over_gammaH index\n";
    int index = 0;
    for (const SequencePoint& p : curves[k].points) d << p.L_over_H << ' ' << p.c_over_gammaH << ' ' << ++index << '\n';
    if (k) plot += ", \\\n     ";
    // A joined curve's points are numbered (failure k); points alone are not.
    plot += "'" + file + "' using 1:2 with " + (curves[k].joined ? "linespoints" : "points") + " pt " +
            std::to_string(pts[k % 5]) + " ps 1.5 title '" + curves[k].label + "'";
    if (curves[k].joined)
      plot += ", '" + file + "' using 1:2:(sprintf('%d', $3)) with labels offset char 1.2, char " +
              (k % 2 ? "0.9" : "-0.9") + " notitle";
  }
  body += plot + "\n";
  return render(dir, name, body, 800, 600);
}

bool fronts_damage_figure(const fs::path& dir, const std::string& name, const std::string& title, const dem::State& state,
                          const dem::CliffSpec& spec, double t_yr, const compare::VelocityArrows& arrows) {
  const dem::ParticleStore& P = state.particles;
  const dem::CliffDerived d = dem::derive(spec);
  const auto [rmax, xmax] = disc_extent(P);
  const double scale = arrows.seconds();
  fs::create_directories(dir / "gnuplot");
  {
    std::ofstream f(dir / "gnuplot" / (name + "_discs.dat"));
    f << "# x_m y_m radius_m band (0: D = 0, 1: D < 0.25, 2: < 0.5, 3: < 0.75, 4: < 1, 5: D = 1; D at the centre, t = " << t_yr
      << " yr)\n";
    std::ofstream a(dir / "gnuplot" / (name + "_arrows.dat"));
    a << "# x_m y_m dx dy (velocity x " << scale << " s: " << arrows.key() << ")\n";
    for (std::uint32_t p = 0; p < P.size(); ++p) {
      const double D = dem::fronts_damage(spec.fronts, spec.height_m, P.x_m[p] - d.x_face_m, d.y_top_m - P.y_m[p], t_yr).D;
      const int band = D <= 0.0 ? 0 : D >= 1.0 ? 5 : 1 + static_cast<int>(std::floor(D / 0.25));
      f << P.x_m[p] << ' ' << P.y_m[p] << ' ' << P.radius_m[p] << ' ' << band << '\n';
      const double v = std::hypot(P.vx_m_per_s[p], P.vy_m_per_s[p]);
      if (v >= arrows.min_speed_m_per_s)
        a << P.x_m[p] << ' ' << P.y_m[p] << ' ' << P.vx_m_per_s[p] * scale << ' ' << P.vy_m_per_s[p] * scale << '\n';
    }
  }
  std::string body;
  body += "set title '" + title + "'\nset size ratio -1\nset xlabel 'x (m)'\nset ylabel 'y (m)'\n";
  body += "set xrange [0:" + std::to_string(xmax) + "]\nset yrange [0:" + std::to_string(d.y_top_m + 4.0 * rmax) + "]\n";
  body += "set style fill solid 0.85 noborder\nset key outside top center horizontal\n";
  body += "set palette defined (0 '#2e7d32', 1 '#9ccc65', 2 '#fff176', 3 '#ffb74d', 4 '#e57373', 5 '#7b1fa2')\n";
  body += "set cbrange [0:5]\nunset colorbox\n";
  body += "set arrow from " + std::to_string(d.x_face_m) + ",graph 0 to " + std::to_string(d.x_face_m) +
          ",graph 1 nohead dt 2 lc rgb 'gray50'\n";
  body += "plot '" + name + "_discs.dat' using 1:2:3:4 with circles lc palette notitle, \\\n";
  const char* labels[] = {"D = 0", "0 < D < 0.25", "0.25 <= D < 0.5", "0.5 <= D < 0.75", "0.75 <= D < 1", "D = 1"};
  for (int b = 0; b < 6; ++b)
    body += "     1/0 with points pt 7 lc palette cb " + std::to_string(b) + " title '" + labels[b] + "', \\\n";
  body += "     '" + name + "_arrows.dat' using 1:2:3:4 with vectors head size screen 0.006,20 lc rgb 'black' title '" +
          arrows.key() + "'\n";
  return render(dir, name, body, 1400, 700);
}

bool fronts_retreat_figure(const fs::path& dir, const std::string& name, const std::string& title,
                           const dem::CliffFrontsEntry& f) {
  fs::create_directories(dir / "gnuplot");
  {
    std::ofstream s(dir / "gnuplot" / (name + "_series.dat"));
    s << "# time_yr L_surface_over_H L_over_H (bonded crest)\n";
    for (const dem::CliffRetreatPointEntry& p : f.series) s << p.time_yr << ' ' << p.L_surface_over_H << ' ' << p.L_over_H << '\n';
    std::ofstream e(dir / "gnuplot" / (name + "_events.dat"));
    e << "# time_yr L_surface_over_H kind (0 scratch, 1 wedge, 2 none)\n";
    for (const dem::CliffFrontsEventEntry& x : f.events)
      e << x.time_yr << ' ' << x.L_surface_over_H << ' ' << (x.kind == "scratch" ? 0 : x.kind == "wedge" ? 1 : 2) << '\n';
  }
  std::string body = "set title '" + title + "'\nset xlabel 'time (years)'\nset ylabel 'crest retreat L/H'\nset key top left\n";
  body += "set xrange [0:*]\nset yrange [0:*]\nset grid\n";
  body += "plot '" + name + "_series.dat' using 1:2 with steps lw 2 lc rgb '#1565c0' title 'surface crest', \\\n";
  body += "     '" + name + "_series.dat' using 1:3 with steps dt 2 lc rgb 'gray40' title 'bonded crest', \\\n";
  body += "     '" + name + "_events.dat' using 1:($3==0?$2:1/0) with points pt 6 ps 1.3 lc rgb '#e65100' title 'scratch event', \\\n";
  body += "     '" + name + "_events.dat' using 1:($3==1?$2:1/0) with points pt 5 ps 1.5 lc rgb '#b71c1c' title 'wedge event'\n";
  return render(dir, name, body, 900, 600);
}

CliffFigures::CliffFigures(fs::path dir, const dem::CliffSpec& spec, bool draw)
    : dir_(std::move(dir)), spec_(spec), draw_(draw) {}

void CliffFigures::start(int failures_kept) {
  std::error_code ec;
  for (const fs::path& folder : {dir_, dir_ / "gnuplot"}) {
    for (auto it = fs::directory_iterator(folder, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
      const std::string f = it->path().filename().string();
      std::error_code rm;
      if (f.rfind("sequence", 0) == 0 || f.rfind("fronts-", 0) == 0 || f.rfind("retreat", 0) == 0) fs::remove(it->path(), rm);
      if (f.rfind("failure-", 0) == 0 && std::atoi(f.c_str() + 8) > failures_kept) fs::remove(it->path(), rm);
    }
    ec.clear();
  }
  for (int k = 1; k <= failures_kept; ++k) {
    for (const char* what : {"onset", "rest"}) {
      const std::string fig = "failure-" + std::to_string(k) + "-" + what + ".png";
      if (fs::exists(dir_ / fig)) files_.push_back(fig);
    }
  }
}

void CliffFigures::state(const char* what, const dem::SuccessiveFailure& f, const dem::State& s) {
  if (!draw_) return;
  const bool rest = std::string(what) == "rest";
  char title[200];
  std::snprintf(title, sizeof title, "%s: failure %d %s, c/(gamma H) = %.4f%s", spec_.name.c_str(), f.index, what,
                f.c_over_gammaH, rest ? (", L/H = " + std::to_string(f.L_over_H).substr(0, 5)).c_str() : "");
  const std::string fig = "failure-" + std::to_string(f.index) + "-" + what;
  const dem::CliffDerived d = dem::derive(spec_);
  if (cliff_state_figure(dir_, fig, title, s, d.x_face_m, d.y_top_m, compare::velocity_arrows(spec_)) &&
      std::find(files_.begin(), files_.end(), fig + ".png") == files_.end()) {
    files_.push_back(fig + ".png");
  }
}

void CliffFigures::sequence(const dem::CliffRecord& r) {
  if (!draw_ || !r.limit_analysis || !r.weathering) return;
  SequenceCurve la{"limit analysis (strong erosion)", {}};
  for (const dem::CliffLaFailureEntry& f : r.limit_analysis->failures) la.points.push_back({f.L_over_H, f.c_over_gammaH});
  char label[160];
  std::snprintf(label, sizeof label, "DEM lambda = %g, %s erosion", r.lambda,
                r.weathering->erosion == "strong" ? "strong" : "no");
  // The DEM's failures joined; its slips and remnants (events that are no failure of the
  // cliff: cliff_events.hpp) as a curve of their own.
  SequenceCurve dem{label, {}};
  SequenceCurve others{"DEM slips and remnants", {}, false};
  for (const dem::CliffFailureEntry& f : r.failures)
    (f.kind.empty() || f.kind == "failure" ? dem : others).points.push_back({f.L_over_H, f.c_over_gammaH});
  std::vector<SequenceCurve> curves = {la, dem};
  if (!others.points.empty()) curves.push_back(others);
  if (failure_sequence_figure(dir_, "sequence", spec_.name + ": c/(gamma H) against crest retreat L/H", curves)) {
    files_.push_back("sequence.png");
  }
}

void CliffFigures::fronts_state(const char* what, const dem::FrontsEvent& e, const dem::State& s) {
  if (!draw_ || e.index > 2) return;
  char title[200];
  std::snprintf(title, sizeof title, "%s: event %d %s at %.4g yr (%s)", spec_.name.c_str(), e.index, what, e.time_yr,
                std::string(what) == "rest" ? e.kind.c_str() : "damage bands, velocities");
  const std::string fig = "fronts-event-" + std::to_string(e.index) + "-" + what;
  if (fronts_damage_figure(dir_, fig, title, s, spec_, e.time_yr, compare::velocity_arrows(spec_))) files_.push_back(fig + ".png");
}

void CliffFigures::fronts_end(const dem::FrontsResult& r) {
  if (!draw_) return;
  char title[200];
  std::snprintf(title, sizeof title, "%s: the end, %.4g yr (%s)", spec_.name.c_str(), r.time_yr, r.stop.c_str());
  if (fronts_damage_figure(dir_, "fronts-end", title, r.final_state, spec_, r.time_yr, compare::velocity_arrows(spec_)))
    files_.push_back("fronts-end.png");
}

void CliffFigures::fronts_retreat(const dem::CliffRecord& r) {
  if (!draw_ || !r.fronts) return;
  if (fronts_retreat_figure(dir_, "retreat", spec_.name + ": crest retreat against time", *r.fronts)) files_.push_back("retreat.png");
}

}  // namespace demla::app
