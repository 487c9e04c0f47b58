#include "demla/experiments/biaxial_record.hpp"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "demla/dem/scene_io.hpp"
#include "demla/dem/text_files.hpp"
#include "record_json.hpp"
#include "demla/text/format.hpp"

namespace demla::dem {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using record_json::Fields;

const char* kKind = "demla biaxial record";

const char* bond_model_name(const std::optional<Bonds>& b) {
  return b ? dem::bond_model_name(b->model) : "none";
}

}  // namespace

BiaxialRecord make_biaxial_record(const BiaxialTest& t, double wall_time_s, std::optional<double> dt_s) {
  const BiaxialSpec& spec = t.spec;
  const BiaxialResult& l = t.loading;
  const QuasiStaticCheck& q = l.quasi_static;
  const BiaxialReadout& pk = l.peak;
  BiaxialRecord r;
  r.micro = {spec.tan_phi_mu,      spec.bonds ? spec.bonds->c_mu_N_per_m : 0.0,
             bond_model_name(spec.bonds), spec.confining_pressure_Pa / 1e3,
             spec.k_N_per_m,       spec.damping_alpha,
             spec.free_rotation,   dt_s};
  r.specimen = {t.generation.discs,
                t.generation.porosity,
                spec.box_side_m,
                spec.r_min_m,
                spec.r_max_m,
                spec.seed,
                t.generation.steps,
                t.generation.final_reached(),
                t.generation.unbalanced_force_ratio,
                t.generation.mean_wall_stress_Pa / 1e3};
  r.isotropic = {t.isotropic.reached,           t.isotropic.steps,          t.isotropic.reference.time_s,
                 t.isotropic.message,           t.isotropic.reference.height_m, t.isotropic.reference.width_m};
  r.loading = {to_string(l.status),
               l.message,
               l.reached_ed_max,
               l.steps,
               l.series.empty() ? 0.0 : l.series.back().time_s - l.series.front().time_s,
               l.series.size(),
               l.bonds_formed,
               spec.axial_strain_rate_per_s,
               spec.ed_max};
  r.failure = {pk.s_Pa / 1e3, pk.t_Pa / 1e3,  pk.ed,         pk.ev,
               l.phi_deg,     l.peak_at_end,  l.peak_index,  l.drop_after_peak_rel};
  r.quasi_static = {q.max_inertial_number,    spec.max_inertial_number,   q.mean_unbalanced_ratio,
                    q.max_unbalanced_ratio,   spec.max_unbalanced_ratio,  q.mean_sx_difference_rel,
                    q.mean_sy_difference_rel, spec.max_wall_difference_rel, q.ok(),
                    q.summary};
  r.steps = t.generation.steps + t.isotropic.steps + l.steps;
  r.wall_time_s = wall_time_s;
  return r;
}

std::string biaxial_record_text(const BiaxialRecord& r) {
  const auto& m = r.micro;
  const auto& sp = r.specimen;
  const auto& i = r.isotropic;
  const auto& l = r.loading;
  const auto& f = r.failure;
  const auto& q = r.quasi_static;
  const json j = {
      {"schema", kBiaxialRecordSchema},
      {"command", "biaxial"},
      {"micro",
       {{"tan_phi_mu", m.tan_phi_mu},
        {"c_mu_N_per_m", m.c_mu_N_per_m},
        {"bond_model", m.bond_model},
        {"p_kPa", m.p_kPa},
        {"k_N_per_m", m.k_N_per_m},
        {"damping_alpha", m.damping_alpha},
        {"free_rotation", m.free_rotation},
        {"dt_s", m.dt_s ? json(*m.dt_s) : json(nullptr)}}},
      {"specimen",
       {{"discs", sp.discs},
        {"porosity", sp.porosity},
        {"side_m", sp.side_m},
        {"r_min_m", sp.r_min_m},
        {"r_max_m", sp.r_max_m},
        {"seed", sp.seed},
        {"generation_steps", sp.generation_steps},
        {"generation_final_reached", sp.generation_final_reached},
        {"generation_unbalanced_force_ratio", sp.generation_unbalanced_force_ratio},
        {"generation_mean_wall_stress_kPa", sp.generation_mean_wall_stress_kPa}}},
      {"isotropic",
       {{"reached", i.reached},
        {"steps", i.steps},
        {"time_s", i.time_s},
        {"message", i.message},
        {"height_m", i.height_m},
        {"width_m", i.width_m}}},
      {"loading",
       {{"status", l.status},
        {"message", l.message},
        {"reached_ed_max", l.reached_ed_max},
        {"steps", l.steps},
        {"time_s", l.time_s},
        {"records", l.records},
        {"bonds_formed", l.bonds_formed},
        {"rate_per_s", l.rate_per_s},
        {"ed_max", l.ed_max}}},
      {"failure",
       {{"s_kPa", f.s_kPa},
        {"t_kPa", f.t_kPa},
        {"ed", f.ed},
        {"ev", f.ev},
        {"phi_deg", f.phi_deg},
        {"peak_at_end", f.peak_at_end},
        {"peak_index", f.peak_index},
        {"drop_after_peak_rel", f.drop_after_peak_rel}}},
      {"quasi_static",
       {{"inertial_number_max", q.inertial_number_max},
        {"limit", q.limit},
        {"unbalanced_force_ratio_mean", q.unbalanced_force_ratio_mean},
        {"unbalanced_force_ratio_max", q.unbalanced_force_ratio_max},
        {"unbalanced_force_ratio_limit", q.unbalanced_force_ratio_limit},
        {"wall_difference_x", q.wall_difference_x},
        {"wall_difference_y", q.wall_difference_y},
        {"wall_difference_limit", q.wall_difference_limit},
        {"passed", q.passed},
        {"summary", q.summary}}},
      {"steps", r.steps},
      {"wall_time_s", r.wall_time_s}};
  return j.dump(2) + "\n";
}

BiaxialRecord read_biaxial_record(const std::string& text, const std::string& source) {
  const json j = record_json::parse_record(text, source, kKind, "biaxial", kBiaxialRecordSchema);
  const Fields top(j, source, kKind);
  BiaxialRecord r;
  const Fields m = top.object("micro");
  r.micro = {m.number("tan_phi_mu"),    m.number_renamed("c_mu_N_per_m", "cohesion_N"), m.text("bond_model"),
             m.number("p_kPa"),         m.number("k_N_per_m"),  m.number("damping_alpha"),
             m.boolean("free_rotation"), m.number_or_null("dt_s")};
  const Fields s = top.object("specimen");
  r.specimen = {static_cast<std::uint32_t>(s.count("discs")),
                s.number("porosity"),
                s.number("side_m"),
                s.number("r_min_m"),
                s.number("r_max_m"),
                s.count("seed"),
                s.count("generation_steps"),
                s.boolean("generation_final_reached"),
                s.number("generation_unbalanced_force_ratio"),
                s.number("generation_mean_wall_stress_kPa")};
  const Fields i = top.object("isotropic");
  r.isotropic = {i.boolean("reached"), i.count("steps"),       i.number("time_s"),
                 i.text("message"),    i.number("height_m"),   i.number("width_m")};
  const Fields l = top.object("loading");
  r.loading = {l.text("status"),      l.text("message"),  l.boolean("reached_ed_max"),
               l.count("steps"),      l.number("time_s"), l.count("records"),
               static_cast<std::uint32_t>(l.count("bonds_formed")), l.number("rate_per_s"), l.number("ed_max")};
  const Fields f = top.object("failure");
  r.failure = {f.number("s_kPa"),    f.number("t_kPa"),          f.number("ed"),
               f.number("ev"),       f.number("phi_deg"),        f.boolean("peak_at_end"),
               f.count("peak_index"), f.number("drop_after_peak_rel")};
  const Fields q = top.object("quasi_static");
  r.quasi_static = {q.number("inertial_number_max"),          q.number("limit"),
                    q.number("unbalanced_force_ratio_mean"),  q.number("unbalanced_force_ratio_max"),
                    q.number("unbalanced_force_ratio_limit"), q.number("wall_difference_x"),
                    q.number("wall_difference_y"),            q.number("wall_difference_limit"),
                    q.boolean("passed"),                      q.text("summary")};
  r.steps = top.count("steps");
  r.wall_time_s = top.number("wall_time_s");
  return r;
}

BiaxialRecord load_biaxial_record(const fs::path& file) {
  return read_biaxial_record(record_json::read_file(file, kKind), file.string());
}

std::string biaxial_record_table(const BiaxialRecord& r) {
  std::string o;
  const auto& m = r.micro;
  const auto& sp = r.specimen;
  const auto& l = r.loading;
  const auto& pk = r.failure;
  const auto& q = r.quasi_static;
  o += text::format("demla biaxial: numerical biaxial test (Utili & Nova 2008, 2.2)\n");
  o += text::format("  micro:     tan(phi_mu) = %g, bonds %s, c_mu = %g N/m, p = %g kPa, k = %g kN/m, damping %g, "
              "rotation %s\n",
              m.tan_phi_mu, m.bond_model.c_str(), m.c_mu_N_per_m, m.p_kPa, m.k_N_per_m / 1e3, m.damping_alpha,
              m.free_rotation ? "free" : "locked");
  o += text::format("  specimen:  %u discs, porosity %.4f, side %g m, radii %g-%g mm, seed %llu (%llu steps)\n", sp.discs,
              sp.porosity, sp.side_m, sp.r_min_m * 1e3, sp.r_max_m * 1e3, static_cast<unsigned long long>(sp.seed),
              static_cast<unsigned long long>(sp.generation_steps));
  o += text::format("  isotropic: %s, %llu steps, t = %.6g s\n", r.isotropic.reached ? "reached" : "NOT reached",
              static_cast<unsigned long long>(r.isotropic.steps), r.isotropic.time_s);
  o += text::format("  loading:   %llu steps, %.6g s, %llu records, rate %g /s to ed = %g (%s)\n",
              static_cast<unsigned long long>(l.steps), l.time_s, static_cast<unsigned long long>(l.records),
              l.rate_per_s, l.ed_max, l.reached_ed_max ? "reached" : l.status.c_str());
  o += text::format("  failure:   s = %.4f kPa, t = %.4f kPa, ed = %.5f, ev = %.5f, phi = asin(t/s) = %.3f deg (if c = 0)\n",
              pk.s_kPa, pk.t_kPa, pk.ed, pk.ev, pk.phi_deg);
  o += text::format("             peak %s, drop after peak %.2f %%\n",
              pk.peak_at_end ? "AT END (no clear peak by ed_max)" : "inside the series", 100.0 * pk.drop_after_peak_rel);
  o += text::format("  quasi-static: I max %.3g vs %g, unbalanced ratio mean %.3g (max %.3g) vs %g, walls |dx| %.3g "
              "|dy| %.3g vs %g: %s\n",
              q.inertial_number_max, q.limit, q.unbalanced_force_ratio_mean, q.unbalanced_force_ratio_max,
              q.unbalanced_force_ratio_limit, q.wall_difference_x, q.wall_difference_y, q.wall_difference_limit,
              q.passed ? "passed" : "FAILED");
  o += text::format("  %llu steps in %.2f s\n", static_cast<unsigned long long>(r.steps), r.wall_time_s);
  return o;
}

// ---- The series ----------------------------------------------------------------------------

std::string biaxial_series_csv(const BiaxialResult& l) {
  std::ostringstream out;
  out << "step,time_s,ed,ev,s_kPa,t_kPa,sx_kPa,sy_kPa,inertial_number,unbalanced_force_ratio,bonds_intact,"
         "bonds_broken_tension,bonds_broken_shear,max_overlap_over_diameter\n";
  out.precision(17);
  for (const BiaxialReadout& r : l.series)
    out << r.step << ',' << r.time_s << ',' << r.ed << ',' << r.ev << ',' << r.s_Pa / 1e3 << ',' << r.t_Pa / 1e3 << ','
        << r.sx_Pa / 1e3 << ',' << r.sy_Pa / 1e3 << ',' << r.inertial_number << ',' << r.unbalanced_force_ratio << ','
        << r.bonds_intact << ',' << r.bonds_broken_tension << ',' << r.bonds_broken_shear << ','
        << r.max_overlap_over_diameter << '\n';
  return out.str();
}

BiaxialSeries load_biaxial_series(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw RecordError("missing series " + file.string());
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  {
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) head.push_back(c);
  }
  auto col = [&](const std::string& name) {
    const auto it = std::find(head.begin(), head.end(), name);
    if (it == head.end()) throw RecordError(file.string() + ": no column " + name);
    return static_cast<std::size_t>(it - head.begin());
  };
  const std::size_t ced = col("ed"), cev = col("ev"), cs = col("s_kPa"), ct = col("t_kPa"),
                    co = col("max_overlap_over_diameter"), ci = col("bonds_intact"), cbt = col("bonds_broken_tension"),
                    cbs = col("bonds_broken_shear");
  BiaxialSeries s;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> v;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) v.push_back(std::strtod(c.c_str(), nullptr));
    if (v.size() < head.size()) throw RecordError(file.string() + ": short row");
    s.ed.push_back(v[ced]);
    s.ev.push_back(v[cev]);
    s.s_kPa.push_back(v[cs]);
    s.t_kPa.push_back(v[ct]);
    s.overlap.push_back(v[co]);
    s.intact.push_back(v[ci]);
    s.tension.push_back(v[cbt]);
    s.shear.push_back(v[cbs]);
  }
  if (s.ed.empty()) throw RecordError(file.string() + ": no records");
  return s;
}

// ---- The snapshot --------------------------------------------------------------------------

std::string biaxial_peak_snapshot_csv(const Scene& scene, const BiaxialTest& t) {
  const BiaxialResult& l = t.loading;
  const BiaxialReadout& pk = l.peak;
  const std::uint64_t steps = pk.step - l.series.front().step;
  if (steps == 0) throw std::runtime_error("--snapshot-at-peak: the peak is the loading stage's first record (no snapshot)");
  Scene to_peak = scene;
  StageStop stop;
  stop.steps = steps;
  stop.check_every_steps = to_peak.stages.at(t.loading_stage).until.check_every_steps;
  to_peak.stages.at(t.loading_stage).until = stop;
  to_peak.stages.resize(t.loading_stage + 1);
  Specimen sp = generate_specimen_by_expansion(to_peak);
  (void)run_stages(sp.scene, sp.state, {});
  const State& state = sp.state;
  std::uint64_t intact = 0, tension = 0, shear = 0;
  for (const std::uint8_t b : state.contacts.bond) {
    intact += b == static_cast<std::uint8_t>(BondState::intact);
    tension += b == static_cast<std::uint8_t>(BondState::broken_tension);
    shear += b == static_cast<std::uint8_t>(BondState::broken_shear);
  }
  if (state.step != pk.step || intact != pk.bonds_intact || tension != pk.bonds_broken_tension ||
      shear != pk.bonds_broken_shear)
    throw std::runtime_error("--snapshot-at-peak: the rerun to the peak's step " + std::to_string(pk.step) +
                             " did not reproduce it (ended at step " + std::to_string(state.step) + ")");
  std::ostringstream out;
  out.precision(17);
  out << "# demla biaxial: discs and bonds at the peak of t: step " << pk.step << ", ed " << pk.ed << ", t_kPa "
      << pk.t_Pa / 1e3 << ", bonds intact " << pk.bonds_intact << ", broken in tension " << pk.bonds_broken_tension
      << ", in shear " << pk.bonds_broken_shear << "\n";
  out << "kind,id,x_m,y_m,r_m,id_j,x_j_m,y_j_m,state\n";
  const ParticleStore& ps = state.particles;
  for (std::uint32_t p = 0; p < ps.size(); ++p)
    out << "disc," << ps.id[p] << ',' << ps.x_m[p] << ',' << ps.y_m[p] << ',' << ps.radius_m[p] << ",,,,\n";
  const ContactStore& cs = state.contacts;
  for (std::uint32_t c = 0; c < cs.bond.size(); ++c) {
    const auto b = static_cast<BondState>(cs.bond[c]);
    if (b == BondState::never_bonded) continue;
    const std::uint32_t i = cs.i[c], j = cs.j[c];
    out << "bond," << ps.id[i] << ',' << ps.x_m[i] << ',' << ps.y_m[i] << ',' << ps.radius_m[i] << ',' << ps.id[j]
        << ',' << ps.x_m[j] << ',' << ps.y_m[j] << ','
        << (b == BondState::intact ? "intact" : b == BondState::broken_tension ? "tension" : "shear") << '\n';
  }
  return out.str();
}

BiaxialSnapshot load_biaxial_snapshot(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw RecordError("missing snapshot " + file.string());
  BiaxialSnapshot snap;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#' || line.rfind("kind,", 0) == 0) continue;
    std::vector<std::string> c;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, ',')) c.push_back(x);
    auto bad = [&](const std::string& what) {
      return RecordError(file.string() + ", line " + std::to_string(line_no) + ": " + what);
    };
    auto d = [&](std::size_t k) {
      if (k >= c.size()) throw bad("short row");
      return std::strtod(c[k].c_str(), nullptr);
    };
    if (c.at(0) == "disc") {
      snap.discs.push_back({d(2), d(3), d(4)});
    } else if (c.at(0) == "bond") {
      if (c.size() < 9) throw bad("short row");
      const std::string& st = c[8];
      if (st != "intact" && st != "tension" && st != "shear") throw bad("bond state '" + st + "' is not intact, tension or shear");
      snap.bonds.push_back({d(2), d(3), d(6), d(7),
                            st == "intact" ? BondState::intact : st == "tension" ? BondState::broken_tension
                                                                                  : BondState::broken_shear});
    } else {
      throw bad("kind '" + c.at(0) + "' is not disc or bond");
    }
  }
  return snap;
}

// ---- The figures ---------------------------------------------------------------------------

std::string write_biaxial_figure_scripts(const fs::path& dir, const BiaxialRecord& r) {
  {
    std::ofstream gp(dir / "biaxial.gp");
    gp << "# Biaxial test: t against ed (FIG = 't') or ev against ed (FIG = 'ev'), from series.csv.\n"
       << "# Run in this folder: gnuplot -e \"FIG='t'\" biaxial.gp\n"
       << "if (!exists('FIG')) FIG = 't'\n"
       << "set datafile separator ','\nset key autotitle columnhead\nset grid lc rgb '#e0e0e0'\n"
       << "set xlabel 'e_d = e_y - e_x'\nset key top left\n"
       << "set title sprintf('Biaxial test: tan(phi_mu) = %g, bonds " << r.micro.bond_model
       << ", c_mu = %g N/m, p = %g kPa; peak t = %.2f kPa, phi = %.2f deg', " << r.micro.tan_phi_mu << ", "
       << r.micro.c_mu_N_per_m << ", " << r.micro.p_kPa << ", " << r.failure.t_kPa << ", " << r.failure.phi_deg
       << ") noenhanced\n"
       << "if (FIG eq 't') {\n  set ylabel 't = (s_y - s_x)/2 (kPa)'\n"
       << "  plot 'series.csv' using 3:6 with lines lw 2 lc rgb 'black' title 't'\n"
       << "} else {\n  set ylabel 'e_v = e_x + e_y (compression > 0)'\n"
       << "  plot 'series.csv' using 3:4 with lines lw 2 lc rgb 'black' title 'e_v'\n}\n";
  }
  {
    std::ofstream gp(dir / "biaxial_render.gp");
    gp << "# Renders biaxial.gp to PNG and SVG.\n";
    for (const char* fig : {"t", "ev"}) {
      const std::string base = std::string("biaxial_") + fig + "_ed";
      gp << "FIG = '" << fig << "'\n"
         << "set terminal pngcairo size 1000,700 enhanced font 'sans,11'\nset output '" << base << ".png'\n"
         << "load 'biaxial.gp'\n"
         << "set terminal svg size 1000,700 enhanced font 'sans,11'\nset output '" << base << ".svg'\n"
         << "replot\nset output\nreset\n";
    }
  }
  return "biaxial_render.gp";
}

namespace {
constexpr const char* kOutFiles[] = {"biaxial.json",     "series.csv",       "biaxial.gp",
                                     "biaxial_render.gp", "biaxial_t_ed.png", "biaxial_t_ed.svg",
                                     "biaxial_ev_ed.png", "biaxial_ev_ed.svg", "biaxial_gnuplot.log"};
}  // namespace

std::span<const char* const> biaxial_output_files() { return kOutFiles; }

std::string write_biaxial_outputs(const fs::path& dir, const std::string& record_text, const BiaxialRecord& record,
                                  const BiaxialResult& loading) {
  write_text_atomically(dir / "biaxial.json", record_text);
  write_text_atomically(dir / "series.csv", biaxial_series_csv(loading));
  return write_biaxial_figure_scripts(dir, record);
}

}  // namespace demla::dem
