// `demla tension --tan-phi-mu X --c-mu-N-per-m C [--p-kPa P] [--side-m L] [--seed N]
//                [--rate-per-s R] [--calibration FILE|paper] [--json] [--result FILE]`: one direct tension
// test on the calibration specimen (experiments/tension.hpp): its macro tensile strength
// sigma_t, and with the calibration's cohesion law (the project's by default) the macro
// cohesion of the same c_mu and the ratio T/c the limit analysis's tension cut-off takes
// (`demla bound --tension-cutoff-kPa`, a cliff's cliff.tension_over_cohesion).
// Output: a table, or with --json one object ("schema": "demla.tension/1"). Exit 0 done, 1
// the test did not peak or stopped on trouble (what it got is printed), 2 bad input.
#include <cstdio>
#include <limits>
#include <string>

#include "commands.hpp"
#include "demla/dem/data_dir.hpp"
#include "demla/dem/text_files.hpp"
#include "demla/experiments/calibration.hpp"
#include "demla/experiments/tension.hpp"
#include "demla/experiments/tension_record.hpp"

namespace demla::app {

namespace {

struct TensionOptions {
  double tan_phi_mu = 0.0;
  double c_mu_N_per_m = 0.0;
  double p_kPa = 10.0;
  double side_m = dem::BiaxialSpec{}.box_side_m;
  std::int64_t seed = 1;
  double rate_per_s = 0.05;
  double max_strain = 0.1;
  std::string calibration = "auto";
  bool json = false;
  std::string result;  // --result FILE: the JSON record also written there
};

void run_tension(const TensionOptions& o) {
  dem::TensionSpec s;
  s.specimen.box_side_m = o.side_m;
  s.specimen.seed = static_cast<std::uint64_t>(o.seed);
  s.specimen.confining_pressure_Pa = o.p_kPa * 1e3;
  s.specimen.tan_phi_mu = o.tan_phi_mu;
  dem::Bonds b;
  b.c_mu_N_per_m = o.c_mu_N_per_m;
  s.specimen.bonds = b;
  s.pull.strain_rate_per_s = o.rate_per_s;
  s.pull.max_strain = o.max_strain;
  // The calibration whose cohesion law maps c_mu to c (the specimen's lambda = 1).
  std::optional<dem::calibration::Calibration> cal;
  std::string cal_name = o.calibration;
  if (o.calibration == "paper") {
    cal = dem::calibration::paper_calibration();
  } else {
    const std::filesystem::path f = o.calibration == "auto" ? dem::project_calibration_file() : std::filesystem::path(o.calibration);
    if (f.empty()) throw InputError("--calibration auto: the project's calibration (calibration/demla.txt) was not found; "
                                    "set DEMLA_DATA_DIR or name a calibration file");
    try {
      cal = dem::calibration::load_calibration_file(f.string());
      cal_name = f.string();
    } catch (const std::exception& e) {
      throw InputError("--calibration: " + std::string(e.what()));
    }
  }
  const dem::TensionTest t = dem::run_tension_test(s);
  const dem::TensionTestRecord rec = dem::tension_record(s, t, *cal, cal_name);
  const std::string record_text = dem::tension_record_text(rec);
  // The record for a job pool (`demla calibrate`'s tension tests): written whole, and only for
  // a test that peaked (as demla biaxial's --result: a failed job leaves no result).
  const bool ok = t.pull.peaked && !is_trouble(t.pull.status);
  if (!o.result.empty() && ok) dem::write_text_atomically(o.result, record_text);
  if (o.json) {
    std::printf("%s", record_text.c_str());
  } else {
    std::printf("demla tension: tan(phi_mu) = %g, c_mu = %g N/m (t_mu = %g N/m), specimen %g m, seed %lld, p = %g kPa\n",
                o.tan_phi_mu, o.c_mu_N_per_m, t.bond_tensile_strength_N_per_m, o.side_m, static_cast<long long>(o.seed),
                o.p_kPa);
    std::printf("  %u bonds; sigma_t = %.2f kPa at strain %.3g (%s)\n", t.bonds_formed, t.pull.peak_stress_Pa / 1e3,
                t.pull.strain_at_peak, t.pull.message.c_str());
    if (rec.cohesion_kPa && rec.tension_over_cohesion)
      std::printf("  the calibration's cohesion of this c_mu: c = %.2f kPa (%s); T / c = %.4f\n", *rec.cohesion_kPa,
                  cal_name.c_str(), *rec.tension_over_cohesion);
    else
      std::printf("  the calibration does not map this c_mu to a cohesion: %s\n",
                  dem::calibration::macro_from_micro(*cal, o.tan_phi_mu, o.c_mu_N_per_m).message.c_str());
  }
  if (!ok) throw CommandError("the tension test did not peak: " + t.pull.message);
}

}  // namespace

void add_tension_command(CLI::App& app) {
  auto o = std::make_shared<TensionOptions>();
  const double inf = std::numeric_limits<double>::infinity();
  CLI::App* sub = app.add_subcommand(
      "tension", "One direct tension test on the calibration specimen: the macro tensile strength and T/c");
  sub->add_option("--tan-phi-mu", o->tan_phi_mu, "Contact friction tan(phi_mu) (t_mu = c_mu / tan(phi_mu))")
      ->required()
      ->check(finite_in(0, true, inf, true));
  sub->add_option("--c-mu-N-per-m", o->c_mu_N_per_m, "Contact bond strength c_mu (N per m), DF bonds")
      ->required()
      ->check(finite_in(0, true, inf, true));
  sub->add_option("--p-kPa", o->p_kPa, "Isotropic pressure before bonding (kPa); released before the pull")
      ->capture_default_str()
      ->check(finite_in(0, true, 1e9, false));
  sub->add_option("--side-m", o->side_m, "Side of the square specimen (m)")
      ->capture_default_str()
      ->check(finite_in(0, true, 10, false));
  sub->add_option("--seed", o->seed, "Seed of the specimen's generation")
      ->capture_default_str()
      ->check(integer_in(0, std::numeric_limits<std::int64_t>::max()));
  sub->add_option("--rate-per-s", o->rate_per_s, "Strain rate of the top grip (1/s)")
      ->capture_default_str()
      ->check(finite_in(0, true, 1e3, false));
  sub->add_option("--max-strain", o->max_strain, "Strain at which the pull stops if it has not peaked")
      ->capture_default_str()
      ->check(finite_in(0, true, 1, false));
  sub->add_option("--calibration", o->calibration,
                  "Calibration file for c of this c_mu, \"paper\", or \"auto\" (the project's; default)")
      ->capture_default_str()
      ->type_name("FILE|paper|auto");
  sub->add_flag("--json", o->json, "Print one JSON object instead of the table");
  sub->add_option("--result", o->result, "Also write the JSON record to FILE atomically (FILE.tmp, then rename), "
                                         "when the test peaked")
      ->type_name("FILE");
  sub->callback([o]() { run_tension(*o); });
}

}  // namespace demla::app
