// `demla biaxial [SCENE.toml] [--tan-phi-mu X] [--cohesion-N C] [--bond-model DF|FF|DD|none]
//                [--p-kPa P] [--rate-per-s R] [--ed-max E] [--side-m L] [--seed N] [--threads T]
//                [--json] [--out DIR] [--result FILE] [--k-kN-per-m K] [--free-rotation]
//                [--damping A] [--dt-s DT] [--series FILE] [--snapshot-at-peak FILE]`:
// one numerical biaxial test of the paper (Utili & Nova 2008, 2.2) as a staged scene
// (dem/biaxial.hpp, "The test as a staged scene"). ONE code path: SCENE.toml is loaded, or,
// without it, the options fill a BiaxialSpec (defaults: the paper's specimen, 0.2 m box, radii
// 1.5-4.5 mm, n = 0.16, k = 5e4 kN/m, 5 % damping, p = 100 kPa; the axial strain rate 0.1 /s,
// quasi-static on that specimen, see BiaxialOptions) that biaxial_scene() turns into the same
// kind of scene (the "preset"; data/scenes/biaxial.toml is the default one written out); then
// run_biaxial_scene() runs it (generation, stages isotropic and loading) and reads it out, so
// the numbers are those of run_biaxial_test(spec). With SCENE.toml the preset's options are
// refused (the file gives them); --threads overrides the file's threads.
//
// Output: a table on stdout, or with --json one JSON object; --result FILE writes the same
// object atomically (FILE.tmp, then rename: a job pool may take an existing FILE as done);
// --out DIR writes biaxial.json, series.csv (one row per record) and the figures t-ed and
// ev-ed (PNG, SVG) via gnuplot started without a shell; without gnuplot one stderr line says
// so. --series FILE writes series.csv alone to FILE, --snapshot-at-peak FILE the discs and
// bonds at the peak of t (both before --result, so an existing result has them beside it).
// On a terminal, one status line per phase on stderr (not with --quiet).
// The study options (demla calibrate --study; preset only): --k-kN-per-m (k = kn = ks),
// --free-rotation, --damping (local damping alpha) fill the BiaxialSpec fields of those
// names; --dt-s sets the scene's time step (time_step.dt_s, the isotropic and loading stages;
// the expansion has its own) and is refused (exit 2) when above the critical one. Free
// rotation's critical step is smaller than locked rotation's, so only with one --dt-s can a
// locked and a free test be compared bit for bit (frictionless: no torque, the same test).
// Exit codes: 0 done (a failed quasi-static check is a stderr warning and passed: false);
// 1 the run failed (isotropic phase did not reach equilibrium, a guard tripped: the results
// obtained are still printed, --result is not written); 2 bad input (naming the option).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "demla/compare/process.hpp"
#include "demla/experiments/biaxial.hpp"
#include "demla/dem/scene_io.hpp"

namespace demla::app {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct BiaxialOptions {
  std::string scene;  // SCENE.toml; empty = the preset from the options
  double tan_phi_mu = dem::BiaxialSpec{}.tan_phi_mu;
  std::optional<double> cohesion_N;
  std::string bond_model;  // "" = DF when --cohesion-N is given, else none
  double p_kPa = dem::BiaxialSpec{}.confining_pressure_Pa / 1e3;
  // 0.1 /s, not the library's 0.5 /s: on the paper's 0.2 m specimen with tan(phi_mu) = 0.5,
  // 0.5 /s and 0.2 /s fail the quasi-static check (I max 2.8e-3, 1.4e-3), 0.1 /s passes it
  // (I max 7.2e-4, walls 0.4 %), measured with this command.
  double rate_per_s = 0.1;
  double ed_max = dem::BiaxialSpec{}.ed_max;
  double side_m = dem::BiaxialSpec{}.box_side_m;
  std::int64_t seed = static_cast<std::int64_t>(dem::BiaxialSpec{}.seed);
  int threads = 1;
  bool json = false;
  std::string out;
  std::string result;
  // Study options (demla calibrate --study), mapped onto BiaxialSpec fields and the scene.
  double k_kN_per_m = dem::BiaxialSpec{}.k_N_per_m / 1e3;
  bool free_rotation = dem::BiaxialSpec{}.free_rotation;
  double damping_alpha = dem::BiaxialSpec{}.damping_alpha;
  std::optional<double> dt_s;  // scene time_step.dt_s
  std::string series;    // series.csv to this file
  std::string snapshot;  // discs and bonds at the peak of t to this file
};

// Every file `--out DIR` writes; removed first so nothing of an earlier run stays.
constexpr const char* kOutFiles[] = {"biaxial.json",     "series.csv",       "biaxial.gp",
                                     "biaxial_render.gp", "biaxial_t_ed.png", "biaxial_t_ed.svg",
                                     "biaxial_ev_ed.png", "biaxial_ev_ed.svg", "biaxial_gnuplot.log"};

// --result FILE (and --series, --snapshot-at-peak): its folder must exist and take a file
// (checked before the run).
void check_result_path(const fs::path& file, const std::string& option = "--result") {
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) throw CLI::ValidationError(option, "folder " + dir.string() + " does not exist");
  if (fs::is_directory(file)) throw CLI::ValidationError(option, file.string() + " is a folder");
  const fs::path probe = fs::path(file.string() + ".tmp");
  {
    std::ofstream p(probe);
    if (!(p << "probe\n")) throw CLI::ValidationError(option, "cannot write " + probe.string());
  }
  std::error_code ec;
  fs::remove(probe, ec);
}

const char* bond_model_name(const std::optional<dem::Bonds>& b) {
  if (!b) return "none";
  switch (b->model) {
    case dem::BondModel::DF: return "DF";
    case dem::BondModel::FF: return "FF";
    case dem::BondModel::DD: return "DD";
  }
  return "none";
}

// The spec the options describe (the rest: BiaxialSpec's defaults, the paper's).
dem::BiaxialSpec make_spec(const BiaxialOptions& o) {
  dem::BiaxialSpec spec;
  spec.tan_phi_mu = o.tan_phi_mu;
  spec.confining_pressure_Pa = o.p_kPa * 1e3;
  spec.axial_strain_rate_per_s = o.rate_per_s;
  spec.ed_max = o.ed_max;
  spec.box_side_m = o.side_m;
  spec.seed = static_cast<std::uint64_t>(o.seed);
  spec.threads = o.threads;
  spec.k_N_per_m = o.k_kN_per_m * 1e3;
  spec.free_rotation = o.free_rotation;
  spec.damping_alpha = o.damping_alpha;
  std::string model = o.bond_model;
  if (model.empty()) model = o.cohesion_N ? "DF" : "none";
  if (model == "none") {
    if (o.cohesion_N)
      throw CLI::ValidationError("--cohesion-N", "needs bonds: leave out --bond-model none (or give DF, FF, DD)");
  } else {
    dem::Bonds b;
    b.model = model == "FF" ? dem::BondModel::FF : model == "DD" ? dem::BondModel::DD : dem::BondModel::DF;
    b.cohesion_N = o.cohesion_N.value_or(0.0);
    spec.bonds = b;
  }
  return spec;
}

// The JSON object of one test (also what the tests compare with a direct library call).
json biaxial_json(const dem::BiaxialSpec& spec, const dem::BiaxialTest& t, double wall_time_s,
                 std::optional<double> dt_s = std::nullopt) {
  const dem::BiaxialResult& l = t.loading;
  const dem::QuasiStaticCheck& q = l.quasi_static;
  const dem::BiaxialReadout& pk = l.peak;
  json micro = {{"tan_phi_mu", spec.tan_phi_mu},
                {"cohesion_N", spec.bonds ? spec.bonds->cohesion_N : 0.0},
                {"bond_model", bond_model_name(spec.bonds)},
                {"p_kPa", spec.confining_pressure_Pa / 1e3},
                {"k_N_per_m", spec.k_N_per_m},
                {"damping_alpha", spec.damping_alpha},
                {"free_rotation", spec.free_rotation},
                {"dt_s", dt_s ? json(*dt_s) : json(nullptr)}};
  json specimen = {{"discs", t.generation.discs},
                   {"porosity", t.generation.porosity},
                   {"side_m", spec.box_side_m},
                   {"r_min_m", spec.r_min_m},
                   {"r_max_m", spec.r_max_m},
                   {"seed", spec.seed},
                   {"generation_steps", t.generation.steps},
                   // The final equilibration (expansion_final_ratio; the preset goes on
                   // without it and the isotropic stage below reaches its own).
                   {"generation_final_reached", t.generation.final_reached()},
                   {"generation_unbalanced_force_ratio", t.generation.unbalanced_force_ratio},
                   {"generation_mean_wall_stress_kPa", t.generation.mean_wall_stress_Pa / 1e3}};
  json iso = {{"reached", t.isotropic.reached},
              {"steps", t.isotropic.steps},
              {"time_s", t.isotropic.reference.time_s},
              {"message", t.isotropic.message},
              {"height_m", t.isotropic.reference.height_m},
              {"width_m", t.isotropic.reference.width_m}};
  json loading = {{"status", dem::to_string(l.status)},
                  {"message", l.message},
                  {"reached_ed_max", l.reached_ed_max},
                  {"steps", l.steps},
                  {"time_s", l.series.empty() ? 0.0 : l.series.back().time_s - l.series.front().time_s},
                  {"records", l.series.size()},
                  {"bonds_formed", l.bonds_formed},
                  {"rate_per_s", spec.axial_strain_rate_per_s},
                  {"ed_max", spec.ed_max}};
  json failure = {{"s_kPa", pk.s_Pa / 1e3},
                  {"t_kPa", pk.t_Pa / 1e3},
                  {"ed", pk.ed},
                  {"ev", pk.ev},
                  {"phi_deg", l.phi_deg},
                  {"peak_at_end", l.peak_at_end},
                  {"peak_index", l.peak_index},
                  {"drop_after_peak_rel", l.drop_after_peak_rel}};
  json quasi = {{"inertial_number_max", q.max_inertial_number},
                {"limit", spec.max_inertial_number},
                {"unbalanced_force_ratio_mean", q.mean_unbalanced_ratio},
                {"unbalanced_force_ratio_max", q.max_unbalanced_ratio},
                {"unbalanced_force_ratio_limit", spec.max_unbalanced_ratio},
                {"wall_difference_x", q.mean_sx_difference_rel},
                {"wall_difference_y", q.mean_sy_difference_rel},
                {"wall_difference_limit", spec.max_wall_difference_rel},
                {"passed", q.ok()},
                {"summary", q.summary}};
  return {{"command", "biaxial"},
          {"micro", micro},
          {"specimen", specimen},
          {"isotropic", iso},
          {"loading", loading},
          {"failure", failure},
          {"quasi_static", quasi},
          {"steps", t.generation.steps + t.isotropic.steps + l.steps},
          {"wall_time_s", wall_time_s}};
}

void print_table(const dem::BiaxialSpec& spec, const dem::BiaxialTest& t, double wall_time_s) {
  const dem::BiaxialResult& l = t.loading;
  const dem::BiaxialReadout& pk = l.peak;
  const dem::QuasiStaticCheck& q = l.quasi_static;
  std::printf("demla biaxial: numerical biaxial test (Utili & Nova 2008, 2.2)\n");
  std::printf("  micro:     tan(phi_mu) = %g, bonds %s, c_mu = %g N, p = %g kPa, k = %g kN/m, damping %g, "
              "rotation %s\n",
              spec.tan_phi_mu, bond_model_name(spec.bonds), spec.bonds ? spec.bonds->cohesion_N : 0.0,
              spec.confining_pressure_Pa / 1e3, spec.k_N_per_m / 1e3, spec.damping_alpha,
              spec.free_rotation ? "free" : "locked");
  std::printf("  specimen:  %u discs, porosity %.4f, side %g m, radii %g-%g mm, seed %llu (%llu steps)\n",
              t.generation.discs, t.generation.porosity, spec.box_side_m, spec.r_min_m * 1e3, spec.r_max_m * 1e3,
              static_cast<unsigned long long>(spec.seed), static_cast<unsigned long long>(t.generation.steps));
  std::printf("  isotropic: %s, %llu steps, t = %.6g s\n", t.isotropic.reached ? "reached" : "NOT reached",
              static_cast<unsigned long long>(t.isotropic.steps), t.isotropic.reference.time_s);
  const double load_time = l.series.empty() ? 0.0 : l.series.back().time_s - l.series.front().time_s;
  std::printf("  loading:   %llu steps, %.6g s, %zu records, rate %g /s to ed = %g (%s)\n",
              static_cast<unsigned long long>(l.steps), load_time, l.series.size(), spec.axial_strain_rate_per_s,
              spec.ed_max, l.reached_ed_max ? "reached" : dem::to_string(l.status));
  std::printf("  failure:   s = %.4f kPa, t = %.4f kPa, ed = %.5f, ev = %.5f, phi = asin(t/s) = %.3f deg (if c = 0)\n",
              pk.s_Pa / 1e3, pk.t_Pa / 1e3, pk.ed, pk.ev, l.phi_deg);
  std::printf("             peak %s, drop after peak %.2f %%\n",
              l.peak_at_end ? "AT END (no clear peak by ed_max)" : "inside the series", 100.0 * l.drop_after_peak_rel);
  std::printf("  quasi-static: I max %.3g vs %g, unbalanced ratio mean %.3g (max %.3g) vs %g, walls |dx| %.3g "
              "|dy| %.3g vs %g: %s\n",
              q.max_inertial_number, spec.max_inertial_number, q.mean_unbalanced_ratio, q.max_unbalanced_ratio,
              spec.max_unbalanced_ratio, q.mean_sx_difference_rel, q.mean_sy_difference_rel,
              spec.max_wall_difference_rel, q.ok() ? "passed" : "FAILED");
  std::printf("  %llu steps in %.2f s\n",
              static_cast<unsigned long long>(t.generation.steps + t.isotropic.steps + l.steps), wall_time_s);
}

void write_series(std::ostream& out, const dem::BiaxialResult& l) {
  out << "step,time_s,ed,ev,s_kPa,t_kPa,sx_kPa,sy_kPa,inertial_number,unbalanced_force_ratio,bonds_intact,"
         "bonds_broken_tension,bonds_broken_shear,max_overlap_over_diameter\n";
  out.precision(17);
  for (const dem::BiaxialReadout& r : l.series)
    out << r.step << ',' << r.time_s << ',' << r.ed << ',' << r.ev << ',' << r.s_Pa / 1e3 << ',' << r.t_Pa / 1e3 << ','
        << r.sx_Pa / 1e3 << ',' << r.sy_Pa / 1e3 << ',' << r.inertial_number << ',' << r.unbalanced_force_ratio << ','
        << r.bonds_intact << ',' << r.bonds_broken_tension << ',' << r.bonds_broken_shear << ','
        << r.max_overlap_over_diameter << '\n';
}

void write_series(const fs::path& file, const dem::BiaxialResult& l) {
  std::ofstream out(file);
  if (!out) throw CommandError("cannot write " + file.string());
  write_series(out, l);
  if (!out) throw CommandError("error writing " + file.string());
}

// --snapshot-at-peak FILE: the discs and the bond network at the record of the peak of t
// (figure 11 of the paper). The stages keep no states, so the scene is run again with its
// loading stage stopped after as many steps as the peak is from the stage's start
// (deterministic: the same steps give the same state); the rerun must end at the peak's step
// with the peak's bond counts, or the command fails. Once bonded, a pair stays in the contact
// list at any gap (protocols.hpp), so every bond formed is a row, intact or broken.
// CSV: a '#' line, then "kind,id,x_m,y_m,r_m,id_j,x_j_m,y_j_m,state": kind "disc" (the
// disc's id, centre, radius; the rest empty) or "bond" (disc i: id, centre, radius; disc j:
// id, centre; state intact|tension|shear).
void write_peak_snapshot(const fs::path& file, const dem::Scene& scene, const dem::BiaxialTest& t) {
  const dem::BiaxialResult& l = t.loading;
  const dem::BiaxialReadout& pk = l.peak;
  const std::uint64_t steps = pk.step - l.series.front().step;
  if (steps == 0) throw CommandError("--snapshot-at-peak: the peak is the loading stage's first record (no snapshot)");
  dem::Scene to_peak = scene;
  dem::StageStop stop;
  stop.steps = steps;
  stop.check_every_steps = to_peak.stages.at(t.loading_stage).until.check_every_steps;
  to_peak.stages.at(t.loading_stage).until = stop;
  to_peak.stages.resize(t.loading_stage + 1);
  dem::Specimen sp = dem::generate_specimen_by_expansion(to_peak);
  (void)dem::run_stages(sp.scene, sp.state, {});
  const dem::State& state = sp.state;
  std::uint64_t intact = 0, tension = 0, shear = 0;
  for (const std::uint8_t b : state.contacts.bond) {
    intact += b == static_cast<std::uint8_t>(dem::BondState::intact);
    tension += b == static_cast<std::uint8_t>(dem::BondState::broken_tension);
    shear += b == static_cast<std::uint8_t>(dem::BondState::broken_shear);
  }
  if (state.step != pk.step || intact != pk.bonds_intact || tension != pk.bonds_broken_tension ||
      shear != pk.bonds_broken_shear)
    throw CommandError("--snapshot-at-peak: the rerun to the peak's step " + std::to_string(pk.step) +
                       " did not reproduce it (ended at step " + std::to_string(state.step) + ")");
  std::ostringstream out;
  out.precision(17);
  out << "# demla biaxial: discs and bonds at the peak of t: step " << pk.step << ", ed " << pk.ed << ", t_kPa "
      << pk.t_Pa / 1e3 << ", bonds intact " << pk.bonds_intact << ", broken in tension " << pk.bonds_broken_tension
      << ", in shear " << pk.bonds_broken_shear << "\n";
  out << "kind,id,x_m,y_m,r_m,id_j,x_j_m,y_j_m,state\n";
  const dem::ParticleStore& ps = state.particles;
  for (std::uint32_t p = 0; p < ps.size(); ++p)
    out << "disc," << ps.id[p] << ',' << ps.x_m[p] << ',' << ps.y_m[p] << ',' << ps.radius_m[p] << ",,,,\n";
  const dem::ContactStore& cs = state.contacts;
  for (std::uint32_t c = 0; c < cs.bond.size(); ++c) {
    const auto b = static_cast<dem::BondState>(cs.bond[c]);
    if (b == dem::BondState::never_bonded) continue;
    const std::uint32_t i = cs.i[c], j = cs.j[c];
    out << "bond," << ps.id[i] << ',' << ps.x_m[i] << ',' << ps.y_m[i] << ',' << ps.radius_m[i] << ',' << ps.id[j]
        << ',' << ps.x_m[j] << ',' << ps.y_m[j] << ','
        << (b == dem::BondState::intact ? "intact" : b == dem::BondState::broken_tension ? "tension" : "shear") << '\n';
  }
  dem::write_text_atomically(file, out.str());
}

// The two figures (t-ed, ev-ed) from series.csv; false when gnuplot is missing.
bool write_figures(const fs::path& dir, const dem::BiaxialSpec& spec, const dem::BiaxialResult& l) {
  {
    std::ofstream gp(dir / "biaxial.gp");
    gp << "# Biaxial test: t against ed (FIG = 't') or ev against ed (FIG = 'ev'), from series.csv.\n"
       << "# Run in this folder: gnuplot -e \"FIG='t'\" biaxial.gp\n"
       << "if (!exists('FIG')) FIG = 't'\n"
       << "set datafile separator ','\nset key autotitle columnhead\nset grid lc rgb '#e0e0e0'\n"
       << "set xlabel 'e_d = e_y - e_x'\nset key top left\n"
       << "set title sprintf('Biaxial test: tan(phi_mu) = %g, bonds " << bond_model_name(spec.bonds)
       << ", c_mu = %g N, p = %g kPa; peak t = %.2f kPa, phi = %.2f deg', " << spec.tan_phi_mu << ", "
       << (spec.bonds ? spec.bonds->cohesion_N : 0.0) << ", " << spec.confining_pressure_Pa / 1e3 << ", "
       << l.peak.t_Pa / 1e3 << ", " << l.phi_deg << ") noenhanced\n"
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
  return render_gnuplot(dir, "biaxial_render.gp", "biaxial_gnuplot.log");
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The scene the command runs: SCENE.toml, or the preset the options describe. Bad input
// (exit 2) is found here, before any file is touched.
dem::Scene scene_to_run(const BiaxialOptions& o, const std::vector<CLI::Option*>& preset_options,
                        const CLI::Option* threads) {
  if (o.scene.empty()) {
    try {
      dem::Scene s = dem::biaxial_scene(make_spec(o));
      if (o.dt_s) s.time_step.dt_s = *o.dt_s;
      return s;
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("invalid biaxial specimen (check --side-m): ") + e.what());
    }
  }
  for (const CLI::Option* opt : preset_options) {
    if (opt->count() > 0) {
      throw InputError(opt->get_name() + ": not with a scene file (" + o.scene +
                       " gives it; edit the file, or leave out SCENE.toml)");
    }
  }
  dem::Scene scene;
  try {
    scene = dem::load_scene(o.scene);
  } catch (const dem::SceneFileError& e) {
    throw InputError(e.what());
  }
  if (threads->count() > 0) scene.threads = o.threads;
  try {
    (void)dem::find_biaxial_walls(scene);
    (void)dem::biaxial_loading_stage(scene);
    dem::validate(scene);
  } catch (const std::invalid_argument& e) {
    throw InputError(o.scene + ": not a biaxial scene: " + e.what());
  }
  return scene;
}

void run_biaxial(const BiaxialOptions& o, const std::vector<CLI::Option*>& preset_options, const CLI::Option* threads) {
  const dem::Scene scene = scene_to_run(o, preset_options, threads);
  const fs::path dir(o.out);
  if (!o.out.empty()) prepare_out_dir(dir, kOutFiles);
  if (!o.result.empty()) check_result_path(o.result);
  if (!o.series.empty()) check_result_path(o.series, "--series");
  if (!o.snapshot.empty()) check_result_path(o.snapshot, "--snapshot-at-peak");
  const bool progress = !global_options().quiet && ::isatty(STDERR_FILENO) != 0;

  // Generation, stages and read-outs, with a status line after each phase on a terminal.
  const auto t0 = std::chrono::steady_clock::now();
  std::function<void(const std::string&)> status;
  if (progress) status = [](const std::string& line) { std::fprintf(stderr, "demla biaxial: %s\n", line.c_str()); };
  dem::BiaxialTest t;
  try {
    t = dem::run_biaxial_scene(scene, dem::BiaxialSpec{}, status);
  } catch (const std::invalid_argument& e) {
    // Above the critical time step: the option's, or the scene file's key (file:line:column).
    if (o.dt_s) throw InputError(std::string("--dt-s: ") + e.what());
    if (o.scene.empty() || std::string(e.what()).rfind("scene field 'time_step.dt_s'", 0) != 0) throw;
    throw InputError(dem::scene_field_error(o.scene, e.what()).what());
  }
  const dem::BiaxialSpec& spec = t.spec;  // what the scene describes (the options' spec for the preset)
  const double wall_time_s = seconds_since(t0);

  const json j = biaxial_json(spec, t, wall_time_s, o.dt_s);
  if (o.json) std::printf("%s\n", j.dump(2).c_str());
  else print_table(spec, t, wall_time_s);
  std::fflush(stdout);

  if (!t.isotropic.reached)
    throw CommandError("isotropic compression did not reach equilibrium: " + t.isotropic.message);
  if (dem::is_trouble(t.loading.status) || !t.loading.reached_ed_max)
    throw CommandError("biaxial loading stopped before ed_max: " + std::string(dem::to_string(t.loading.status)) +
                       (t.loading.message.empty() ? "" : " (" + t.loading.message + ")"));

  if (!o.out.empty()) {
    {
      std::ofstream out(dir / "biaxial.json");
      out << j.dump(2) << '\n';
      if (!out) throw CommandError("error writing " + (dir / "biaxial.json").string());
    }
    write_series(dir / "series.csv", t.loading);
    const bool fig = write_figures(dir, spec, t.loading);
    if (!fig) std::fprintf(stderr, "demla biaxial: gnuplot not found; wrote biaxial.json and series.csv, no figure\n");
  }
  if (!o.series.empty()) {
    std::ostringstream csv;
    write_series(csv, t.loading);
    dem::write_text_atomically(o.series, csv.str());
  }
  if (!o.snapshot.empty()) write_peak_snapshot(o.snapshot, scene, t);
  if (!o.result.empty()) dem::write_text_atomically(o.result, j.dump(2) + "\n");  // a reader never sees a partial file
  if (!t.loading.quasi_static.ok())
    std::fprintf(stderr, "demla biaxial: warning: quasi-static check failed: %s\n",
                 t.loading.quasi_static.summary.c_str());
}

}  // namespace

void add_biaxial_command(CLI::App& app) {
  auto o = std::make_shared<BiaxialOptions>();
  const double inf = std::numeric_limits<double>::infinity();
  CLI::App* sub = app.add_subcommand(
      "biaxial", "One numerical biaxial test: peak s, t, phi and the quasi-static check, on the paper's specimen "
                 "by default or on a staged SCENE.toml");
  sub->add_option("SCENE", o->scene,
                  "Staged biaxial scene (TOML, e.g. data/scenes/biaxial.toml); without it the options below build "
                  "the paper's test")
      ->check(CLI::ExistingFile);
  sub->add_option("--tan-phi-mu", o->tan_phi_mu, "Contact friction tan(phi_mu)")
      ->capture_default_str()
      ->check(finite_in(0, false, inf, true));
  sub->add_option("--cohesion-N", o->cohesion_N, "Contact bond strength c_mu (N per m); bonds DF unless --bond-model")
      ->check(finite_in(0, false, inf, true));
  sub->add_option("--bond-model", o->bond_model, "Bond model: DF, FF, DD or none (default: DF with --cohesion-N, "
                                                 "else none)")
      ->check(CLI::IsMember({"DF", "FF", "DD", "none"}));
  sub->add_option("--p-kPa", o->p_kPa, "Confining pressure p (kPa)")
      ->capture_default_str()
      ->check(finite_in(0, true, 1e9, false));
  sub->add_option("--rate-per-s", o->rate_per_s, "Axial strain rate of the top wall (1/s)")
      ->capture_default_str()
      ->check(finite_in(0, true, 1e3, false));
  sub->add_option("--ed-max", o->ed_max, "Deviatoric strain ed = ey - ex at which loading stops")
      ->capture_default_str()
      ->check(finite_in(0, true, 0.5, false));
  sub->add_option("--side-m", o->side_m, "Side of the square specimen (m)")
      ->capture_default_str()
      ->check(finite_in(0, true, 10, false));
  sub->add_option("--seed", o->seed, "Seed of the specimen's generation")
      ->capture_default_str()
      ->check(integer_in(0, std::numeric_limits<std::int64_t>::max()));
  sub->add_option("--threads", o->threads, "Threads of the step loop (results identical for any count)")
      ->capture_default_str()
      ->check(integer_in(1, 1024));
  sub->add_flag("--json", o->json, "Print one JSON object instead of the table");
  sub->add_option("--out", o->out, "Folder for biaxial.json, series.csv and the figures (PNG, SVG)")->type_name("DIR");
  sub->add_option("--result", o->result, "Also write the JSON object to FILE atomically (FILE.tmp, then rename)")
      ->type_name("FILE");
  // Study options (demla calibrate --study), at the end: each fills one BiaxialSpec field (or
  // the scene's time step), or names an output.
  sub->add_option("--k-kN-per-m", o->k_kN_per_m, "Contact stiffness k = kn = ks (kN/m per m)")
      ->capture_default_str()
      ->check(finite_in(0, true, 1e12, false));
  sub->add_flag("--free-rotation", o->free_rotation, "Let the discs rotate (default: rotations locked, as the paper)");
  sub->add_option("--damping", o->damping_alpha, "Local damping alpha")
      ->capture_default_str()
      ->check(finite_in(0, false, 1, true));
  sub->add_option("--dt-s", o->dt_s, "Time step of the isotropic and loading stages (s; default: safety x critical)")
      ->check(finite_in(0, true, 1, false));
  sub->add_option("--series", o->series, "Write the series (series.csv's columns) to FILE atomically")->type_name("FILE");
  sub->add_option("--snapshot-at-peak", o->snapshot,
                  "Write the discs and bonds (intact, broken in tension, in shear) at the peak of t to FILE as CSV")
      ->type_name("FILE");
  sub->callback([o, sub]() {
    // With SCENE.toml every option that describes the test is refused (the file gives it):
    // all but the output options and --threads (and any option added later, by this rule).
    std::vector<CLI::Option*> preset;
    for (CLI::Option* opt : sub->get_options()) {
      const std::string n = opt->get_name();
      if (opt->get_positional() || n == "--help" || n == "--json" || n == "--out" || n == "--result" ||
          n == "--series" || n == "--snapshot-at-peak" ||
          n == "--threads" || n.rfind("-h", 0) == 0)
        continue;
      preset.push_back(opt);
    }
    run_biaxial(*o, preset, sub->get_option("--threads"));
  });
}

}  // namespace demla::app
