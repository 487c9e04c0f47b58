// The onset figure (dem_profile.hpp, onset_spiral_figure): discs by bond state, velocity
// arrows at the scene's fixed scale (velocity_arrows), the LA spiral and the fitted DEM
// spiral, in the LA frame; rendered by gnuplot.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "demla/compare/dem_profile.hpp"
#include "demla/compare/process.hpp"

namespace demla::compare {

namespace {

namespace fs = std::filesystem;

// A gnuplot single-quoted string: a quote inside is written twice.
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char ch : s) {
    out += ch;
    if (ch == '\'') out += '\'';
  }
  return out + "'";
}

std::ofstream open_out(const fs::path& p) {
  std::ofstream f(p);
  if (!f) throw std::runtime_error("onset_spiral_figure: cannot write " + p.string());
  f.precision(7);
  return f;
}

// A spiral's points from theta0 to thetah (LA convention).
void write_spiral(const fs::path& p, const SpiralFields& s) {
  std::ofstream f = open_out(p);
  f << "# x_over_H y_over_H (centre " << s.centre_over_H.x() << ' ' << s.centre_over_H.y() << ", r0 " << s.r0_over_H
    << ", theta " << s.theta0_rad << " .. " << s.thetah_rad << ", tan_phi " << s.tan_phi << ")\n";
  const int n = 200;
  for (int i = 0; i <= n; ++i) {
    const double t = s.theta0_rad + (s.thetah_rad - s.theta0_rad) * i / n;
    const double r = s.r0_over_H * std::exp((t - s.theta0_rad) * s.tan_phi);
    f << s.centre_over_H.x() + r * std::cos(t) << ' ' << s.centre_over_H.y() - r * std::sin(t) << '\n';
  }
}

}  // namespace

VelocityArrows velocity_arrows(const dem::CliffSpec& spec) {
  const dem::CliffDerived d = dem::derive(spec);
  const double window_s = spec.weathering.rest_window_crossings * spec.height_m / d.wave_speed_m_per_s;
  VelocityArrows a;
  a.reference_speed_m_per_s = spec.weathering.rest_move_over_r_max * d.r_max_m / window_s;
  a.reference_length_m = 2.0 * d.r_max_m;
  a.min_speed_m_per_s = 0.1 * a.reference_speed_m_per_s;
  return a;
}

std::string VelocityArrows::key() const {
  char buf[160];
  std::snprintf(buf, sizeof buf, "velocity: an arrow of 2 r_max is %.2g m/s, the limit of the rest test",
                reference_speed_m_per_s);
  return buf;
}

FigureResult onset_spiral_figure(const fs::path& dir, const std::string& stem, const std::string& title,
                                 const dem::CliffSpec& spec, const dem::State& state, const SpiralFields& la,
                                 const SpiralFit& fit) {
  const dem::CliffDerived d = dem::derive(spec);
  const double H = spec.height_m;
  const dem::ParticleStore& P = state.particles;
  fs::create_directories(dir);
  // The window: the cliff near the face, and whatever of the spirals' exits lies beyond.
  double x_hi = 1.5, y_hi = 1.15;
  for (const la::Vec2& q : {fit.upper_exit_over_H, fit.lower_exit_over_H}) {
    if (fit.ok) x_hi = std::max(x_hi, q.x() + 0.3);
  }
  const double x_lo = -0.5, y_lo = -0.25;
  // A disc is "broken" when one of its bonds broke (the counter per disc, or the contacts').
  std::vector<std::uint8_t> broken(P.size(), 0);
  const dem::ContactStore& C = state.contacts;
  for (std::uint32_t c = 0; c < C.size() && !C.bond.empty(); ++c) {
    const auto b = static_cast<dem::BondState>(C.bond[c]);
    if (b == dem::BondState::broken_tension || b == dem::BondState::broken_shear) broken[C.i[c]] = broken[C.j[c]] = 1;
  }
  for (std::uint32_t p = 0; p < P.bonds_broken.size(); ++p) broken[p] |= P.bonds_broken[p] > 0;
  // Arrows at the scene's fixed scale (velocity_arrows), for the discs not slower than its floor.
  const VelocityArrows va = velocity_arrows(spec);
  const double scale = va.seconds() / H;  // H per (m/s)
  const fs::path gp = dir / "gnuplot";
  fs::create_directories(gp);
  {
    std::ofstream f = open_out(gp / (stem + "_discs.dat"));
    std::ofstream a = open_out(gp / (stem + "_arrows.dat"));
    f << "# x_over_H y_over_H r_over_H broken(0/1)\n";
    a << "# x_over_H y_over_H dx dy (velocity x " << scale << " H s/m: " << va.key() << "; discs slower than "
      << va.min_speed_m_per_s << " m/s have none)\n";
    for (std::uint32_t p = 0; p < P.size(); ++p) {
      const double x = (P.x_m[p] - d.x_face_m) / H, y = (P.y_m[p] - d.y_ground_m) / H;
      if (x < x_lo - 0.1 || x > x_hi + 0.1 || y < y_lo - 0.1 || y > y_hi + 0.1) continue;
      f << x << ' ' << y << ' ' << P.radius_m[p] / H << ' ' << int(broken[p]) << '\n';
      const double v = std::hypot(P.vx_m_per_s[p], P.vy_m_per_s[p]);
      if (v >= va.min_speed_m_per_s) a << x << ' ' << y << ' ' << P.vx_m_per_s[p] * scale << ' ' << P.vy_m_per_s[p] * scale << '\n';
    }
  }
  const bool draw_la = la.r0_over_H > 0.0 && std::isfinite(la.r0_over_H);
  if (draw_la) write_spiral(gp / (stem + "_la.dat"), la);
  if (fit.ok) {
    write_spiral(gp / (stem + "_fit.dat"), fit.fields());
    std::ofstream f = open_out(gp / (stem + "_interface.dat"));
    f << "# x_over_H y_over_H: contact points of moving and still discs\n";
    for (const la::Vec2& q : fit.boundary_over_H) f << q.x() << ' ' << q.y() << '\n';
  }
  {
    std::ofstream g = open_out(gp / (stem + ".gp"));
    g << "# demla compare: onset figure " << stem << " (LA frame, units of H). Run here: gnuplot " << stem << "_render.gp\n";
    g << "set title " << quoted(title) << "\nset size ratio -1\nset xlabel 'x / H (from the original toe)'\n"
      << "set ylabel 'y / H'\nset xrange [" << x_lo << ':' << x_hi << "]\nset yrange [" << y_lo << ':' << y_hi << "]\n"
      << "set style fill solid 0.8 noborder\nset key outside top center horizontal\n";
    g << "plot " << quoted(stem + "_discs.dat")
      << " using 1:2:3:($4==0?0x4a90d9:0xd0021b) with circles lc rgb variable notitle, \\\n"
      << "  1/0 with points pt 7 lc rgb '#4a90d9' title 'bonds intact', \\\n"
      << "  1/0 with points pt 7 lc rgb '#d0021b' title 'a bond broken', \\\n"
      << "  " << quoted(stem + "_arrows.dat")
      << " using 1:2:3:4 with vectors head size screen 0.006,20 lc rgb 'black' title " << quoted(va.key());
    if (draw_la) g << ", \\\n  " << quoted(stem + "_la.dat") << " using 1:2 with lines lw 2.5 lc rgb '#1a9850' title 'limit analysis'";
    if (fit.ok) {
      g << ", \\\n  " << quoted(stem + "_fit.dat") << " using 1:2 with lines lw 2.5 dt 2 lc rgb '#e66101' title 'DEM fit (" << fit.centre_from
        << " centre)', \\\n  " << quoted(stem + "_interface.dat")
        << " using 1:2 with points pt 1 ps 0.6 lc rgb '#5e3c99' title 'moving / still contacts'";
    }
    g << '\n';
    std::ofstream r = open_out(gp / (stem + "_render.gp"));
    r << "set terminal pngcairo size 1200,900 font 'sans,10' noenhanced\nset output " << quoted("../" + stem + ".png") << "\nload "
      << quoted(stem + ".gp") << "\nset terminal svg size 1200,900 noenhanced\nset output " << quoted("../" + stem + ".svg")
      << "\nload " << quoted(stem + ".gp") << "\nset output\n";
  }
  FigureResult out;
  out.png = dir / (stem + ".png");
  out.svg = dir / (stem + ".svg");
  if (!find_program("gnuplot")) {
    out.message = "gnuplot not found: no figure " + stem + " (data and scripts written in " + gp.string() + ")";
    return out;
  }
  ProcessOptions po;
  po.working_dir = gp;
  po.output_log = gp / (stem + "_gnuplot.log");
  const ProcessResult pr = run_program({"gnuplot", stem + "_render.gp"}, po);
  if (!pr.ok()) {
    out.message = "gnuplot failed" + (pr.error.empty() ? std::string() : " (" + pr.error + ")") + "; see " +
                  po.output_log.string();
    return out;
  }
  out.ok = fs::exists(out.png) && fs::exists(out.svg);
  if (!out.ok) out.message = "gnuplot wrote no " + out.png.string() + " / " + out.svg.string();
  return out;
}

}  // namespace demla::compare
