// `demla biaxial [SCENE.toml] [--tan-phi-mu X] [--c-mu-N-per-m C] [--bond-model DF|FF|DD|none]
//                [--p-kPa P] [--rate-per-s R] [--ed-max E] [--side-m L] [--seed N] [--threads T]
//                [--json] [--out DIR] [--result FILE] [--k-kN-per-m K] [--free-rotation]
//                [--damping A] [--dt-s DT] [--series FILE] [--snapshot-at-peak FILE]`:
// one numerical biaxial test of the paper (Utili & Nova 2008, 2.2) as a staged scene
// (experiments/biaxial.hpp). SCENE.toml is loaded, or the options fill a BiaxialSpec (the
// paper's specimen; the axial strain rate 0.1 /s, see BiaxialOptions) that biaxial_scene()
// turns into the same kind of scene; run_biaxial_scene() runs it. With SCENE.toml the options
// that describe the test are refused; --threads overrides the file's threads.
// Output (experiments/biaxial_record.hpp): the table, or with --json the record; --result FILE
// the record atomically; --out DIR biaxial.json, series.csv and the figures t-ed, ev-ed
// (gnuplot, no shell); --series FILE, --snapshot-at-peak FILE (both before --result, so an
// existing result has them beside it). On a terminal, one status line per phase on stderr.
// --dt-s is refused (exit 2) above the critical time step.
// Exit codes: 0 done (a failed quasi-static check is a stderr warning and passed: false);
// 1 the run failed (the results obtained are still printed, --result is not written); 2 bad
// input (naming the option).
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "demla/compare/process.hpp"
#include "demla/experiments/biaxial.hpp"
#include "demla/experiments/biaxial_record.hpp"
#include "demla/dem/scene_io.hpp"

namespace demla::app {

namespace {

namespace fs = std::filesystem;

struct BiaxialOptions {
  std::string scene;  // SCENE.toml; empty = the preset from the options
  double tan_phi_mu = dem::BiaxialSpec{}.tan_phi_mu;
  std::optional<double> c_mu_N_per_m;
  std::string bond_model;  // "" = DF when --c-mu-N-per-m is given, else none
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
  if (model.empty()) model = o.c_mu_N_per_m ? "DF" : "none";
  if (model == "none") {
    if (o.c_mu_N_per_m)
      throw CLI::ValidationError("--c-mu-N-per-m", "needs bonds: leave out --bond-model none (or give " + dem::bond_model_names() + ")");
  } else {
    dem::Bonds b;
    b.model = *dem::bond_model_of(model);  // one of the names the option accepts
    b.c_mu_N_per_m = o.c_mu_N_per_m.value_or(0.0);
    spec.bonds = b;
  }
  return spec;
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
    std::vector<std::string> notes;
    scene = dem::load_scene(o.scene, &notes);
    for (const std::string& n : notes) std::fprintf(stderr, "note: %s\n", n.c_str());
  } catch (const dem::SceneFileError& e) {
    throw InputError(e.what());
  }
  if (threads->count() > 0) scene.threads = o.threads;
  try {
    dem::check_biaxial_scene(scene);
  } catch (const std::invalid_argument& e) {
    throw InputError(o.scene + ": not a biaxial scene: " + e.what());
  }
  return scene;
}

void run_biaxial(const BiaxialOptions& o, const std::vector<CLI::Option*>& preset_options, const CLI::Option* threads) {
  const dem::Scene scene = scene_to_run(o, preset_options, threads);
  const fs::path dir(o.out);
  if (!o.out.empty()) prepare_out_dir(dir, dem::biaxial_output_files());
  if (!o.result.empty()) check_out_file(o.result, "--result");
  if (!o.series.empty()) check_out_file(o.series, "--series");
  if (!o.snapshot.empty()) check_out_file(o.snapshot, "--snapshot-at-peak");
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
  const dem::BiaxialRecord record = dem::make_biaxial_record(t, seconds_since(t0), o.dt_s);
  const std::string text = dem::biaxial_record_text(record);
  if (o.json) std::printf("%s", text.c_str());
  else std::printf("%s", dem::biaxial_record_table(record).c_str());
  std::fflush(stdout);

  if (const std::string failure = dem::biaxial_test_failure(t); !failure.empty()) throw CommandError(failure);

  if (!o.out.empty()) {
    if (!render_gnuplot(dir, dem::write_biaxial_outputs(dir, text, record, t.loading), "biaxial_gnuplot.log"))
      std::fprintf(stderr, "demla biaxial: gnuplot not found; wrote biaxial.json and series.csv, no figure\n");
  }
  // The series and the snapshot before the result: a job pool takes an existing result as done.
  if (!o.series.empty()) dem::write_text_atomically(o.series, dem::biaxial_series_csv(t.loading));
  if (!o.snapshot.empty()) dem::write_text_atomically(o.snapshot, dem::biaxial_peak_snapshot_csv(scene, t));
  if (!o.result.empty()) dem::write_text_atomically(o.result, text);  // a reader never sees a partial file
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
  CLI::Option* c_mu = sub->add_option("--c-mu-N-per-m", o->c_mu_N_per_m,
                                      "Contact bond strength c_mu (N per m); bonds DF unless --bond-model")
                          ->check(finite_in(0, false, inf, true));
  // The option's old name, read until the next version (not in the help).
  sub->add_option("--cohesion-N", o->c_mu_N_per_m)
      ->group("")
      ->check(finite_in(0, false, inf, true))
      ->excludes(c_mu)
      ->each([](const std::string&) {
        std::fprintf(stderr, "note: --cohesion-N is now --c-mu-N-per-m (the same value, N per m); the old name is "
                             "read until the next version\n");
      });
  std::vector<std::string> models = {"none"};
  for (const dem::BondModel m : dem::kAllBondModels) models.emplace_back(dem::bond_model_name(m));
  sub->add_option("--bond-model", o->bond_model, "Bond model: " + dem::bond_model_names() +
                                                     " or none (default: DF with --c-mu-N-per-m, else none)")
      ->check(CLI::IsMember(models));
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
