// The tension test's record (tension_record.hpp): its one writer and one reader.
#include "demla/experiments/tension_record.hpp"

#include "record_json.hpp"

namespace demla::dem {

namespace {
using record_json::json;
using record_json::Fields;
const std::string kKind = "demla tension record";
json or_null(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
}  // namespace

TensionTestRecord tension_record(const TensionSpec& spec, const TensionTest& t, const calibration::Calibration& cal,
                             const std::string& calibration_name) {
  TensionTestRecord r;
  r.specimen = {spec.specimen.box_side_m, static_cast<std::int64_t>(spec.specimen.seed),
                spec.specimen.confining_pressure_Pa / 1e3};
  r.tan_phi_mu = spec.specimen.tan_phi_mu;
  r.c_mu_N_per_m = spec.specimen.bonds ? spec.specimen.bonds->c_mu_N_per_m : 0.0;
  r.t_mu_N_per_m = t.bond_tensile_strength_N_per_m;
  r.mean_diameter_m = t.mean_diameter_m;
  r.bonds_formed = t.bonds_formed;
  r.isotropic_reached = t.isotropic.reached;
  r.sigma_t_kPa = t.pull.peak_stress_Pa / 1e3;
  r.strain_at_peak = t.pull.strain_at_peak;
  r.peaked = t.pull.peaked;
  r.message = t.pull.message;
  r.steps = t.pull.steps;
  r.wall_time_s = t.isotropic.seconds + t.pull.seconds;
  r.calibration = calibration_name;
  const calibration::MacroParameters m = calibration::macro_from_micro(cal, r.tan_phi_mu, r.c_mu_N_per_m);
  if (m.status == calibration::MapStatus::ok && m.cohesion_Pa > 0.0) {
    r.cohesion_kPa = m.cohesion_Pa / 1e3;
    r.tension_over_cohesion = t.pull.peak_stress_Pa / m.cohesion_Pa;
  }
  return r;
}

std::string tension_record_text(const TensionTestRecord& r) {
  const json j = {{"schema", kTensionRecordSchema},
                  {"command", "tension"},
                  {"specimen", {{"side_m", r.specimen.side_m}, {"seed", r.specimen.seed}, {"p_kPa", r.specimen.p_kPa}}},
                  {"tan_phi_mu", r.tan_phi_mu},
                  {"c_mu_N_per_m", r.c_mu_N_per_m},
                  {"t_mu_N_per_m", r.t_mu_N_per_m},
                  {"mean_diameter_m", r.mean_diameter_m},
                  {"bonds_formed", r.bonds_formed},
                  {"isotropic_reached", r.isotropic_reached},
                  {"sigma_t_kPa", r.sigma_t_kPa},
                  {"strain_at_peak", r.strain_at_peak},
                  {"peaked", r.peaked},
                  {"message", r.message},
                  {"steps", r.steps},
                  {"wall_time_s", r.wall_time_s},
                  {"calibration", r.calibration},
                  {"cohesion_kPa", or_null(r.cohesion_kPa)},
                  {"tension_over_cohesion", or_null(r.tension_over_cohesion)}};
  return j.dump(2) + "\n";
}

TensionTestRecord read_tension_record(const std::string& text, const std::string& source) {
  const json j = record_json::parse_record(text, source, kKind, "tension", kTensionRecordSchema);
  const Fields top(j, source, kKind);
  TensionTestRecord r;
  const Fields s = top.object("specimen");
  r.specimen = {s.number("side_m"), s.integer("seed"), s.number("p_kPa")};
  r.tan_phi_mu = top.number("tan_phi_mu");
  r.c_mu_N_per_m = top.number("c_mu_N_per_m");
  r.t_mu_N_per_m = top.number("t_mu_N_per_m");
  r.mean_diameter_m = top.number("mean_diameter_m");
  r.bonds_formed = top.count("bonds_formed");
  r.isotropic_reached = top.boolean("isotropic_reached");
  r.sigma_t_kPa = top.number("sigma_t_kPa");
  r.strain_at_peak = top.number("strain_at_peak");
  r.peaked = top.boolean("peaked");
  r.message = top.text("message");
  r.steps = top.count("steps");
  r.wall_time_s = top.number("wall_time_s");
  r.calibration = top.text("calibration");
  r.cohesion_kPa = top.number_or_null("cohesion_kPa");
  r.tension_over_cohesion = top.number_or_null("tension_over_cohesion");
  return r;
}

bool is_tension_record_text(const std::string& text) {
  const json j = json::parse(text, nullptr, false);
  return j.is_object() && j.contains("command") && j["command"].is_string() && j["command"].get<std::string>() == "tension";
}

}  // namespace demla::dem
