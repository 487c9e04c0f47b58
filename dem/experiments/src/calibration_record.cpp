#include "demla/experiments/calibration_record.hpp"

#include <limits>

#include <nlohmann/json.hpp>

#include "record_json.hpp"

namespace demla::dem::calibration {

namespace {

using nlohmann::json;
using record_json::Fields;

const char* kKind = "demla calibration record";

json interval(const Interval& i) { return json::array({i.lo, i.hi}); }
template <class T>
json or_null(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}
json or_null(const std::optional<Interval>& v) { return v ? interval(*v) : json(nullptr); }

json pointwise_json(const CalibrationRecord::PointwiseLaw& c) {
  if (c.status != "ok") return {{"status", c.status}, {"message", c.message}};
  return {{"status", "ok"}, {"K3_per_m2", c.K3_per_m2}, {"K3_ci_per_m2", interval(c.K3_ci_per_m2)},
          {"K4", c.K4}, {"K4_ci", interval(c.K4_ci)}, {"points", c.points}};
}

CalibrationRecord::PointwiseLaw read_pointwise(const Fields& f) {
  CalibrationRecord::PointwiseLaw c;
  c.status = f.text("status");
  if (c.status != "ok") {
    c.message = f.text("message");
    return c;
  }
  c.K3_per_m2 = f.number("K3_per_m2");
  c.K3_ci_per_m2 = f.interval("K3_ci_per_m2");
  c.K4 = f.number("K4");
  c.K4_ci = f.interval("K4_ci");
  c.points = f.count("points");
  return c;
}

}  // namespace

std::string calibration_record_text(const CalibrationRecord& r) {
  json sets = json::array();
  for (const CalibrationRecord::Set& s : r.sets) {
    json pts = json::array();
    for (const CalibrationRecord::FailurePoint& p : s.failure_points)
      pts.push_back({{"p_kPa", p.p_kPa}, {"s_kPa", p.s_kPa}, {"t_kPa", p.t_kPa}, {"phi_deg", p.phi_deg},
                     {"peak_at_end", p.peak_at_end}, {"quasi_static", p.quasi_static},
                     {"inertial_number_max", p.inertial_number_max}, {"discs", p.discs},
                     {"wall_time_s", p.wall_time_s}});
    sets.push_back({{"tan_phi_mu", s.tan_phi_mu},
                    {"c_mu_N_per_m", s.c_mu_N_per_m},
                    {"envelope_status", s.envelope_status},
                    {"phi_deg", s.phi_deg},
                    {"phi_ci_deg", interval(s.phi_ci_deg)},
                    {"c_kPa", s.c_kPa},
                    {"c_ci_kPa", interval(s.c_ci_kPa)},
                    {"not_quasi_static", s.not_quasi_static},
                    {"peak_at_end", s.peak_at_end},
                    {"phi_qs_deg", or_null(s.phi_qs_deg)},
                    {"c_qs_kPa", or_null(s.c_qs_kPa)},
                    {"in_cohesion_law", s.in_cohesion_law},
                    {"failure_points", pts}});
  }
  json friction_sets = json::array();
  for (const CalibrationRecord::FrictionSet& fr : r.friction_sets) {
    json o = {{"tan_phi_mu", fr.tan_phi_mu},
              {"c_lim_status", fr.c_lim_status},
              {"c_lim_kPa", fr.c_lim_kPa},
              {"c_first_nonparallel_kPa", fr.c_first_nonparallel_kPa},
              {"z", fr.z}};
    if (fr.slope) {
      o["c_slope_Pa_per_N_per_m"] = fr.slope->c_slope_Pa_per_N_per_m;
      o["c_slope_ci"] = interval(fr.slope->c_slope_ci);
      o["c0_kPa"] = fr.slope->c0_kPa;
      o["c_slope_points"] = fr.slope->c_slope_points;
    }
    friction_sets.push_back(o);
  }
  json table = json::array();
  for (const CalibrationRecord::TableRow& t : r.table_iii)
    table.push_back({{"phi_deg", t.phi_deg},
                     {"c_kPa", t.c_kPa},
                     {"status", t.status},
                     {"phi_mu_deg", t.phi_mu_deg},
                     {"tan_phi_mu", t.tan_phi_mu},
                     {"c_mu_N_per_m", or_null(t.c_mu_N_per_m)},
                     {"c_mu_extrapolated_N_per_m", or_null(t.c_mu_extrapolated_N_per_m)},
                     {"paper_phi_mu_deg", t.paper_phi_mu_deg},
                     {"paper_c_mu_N_per_m", t.paper_c_mu_N_per_m},
                     {"paper_law_phi_mu_deg", t.paper_law_phi_mu_deg},
                     {"paper_law_c_mu_N_per_m", t.paper_law_c_mu_N_per_m}});
  json bands = json::array();
  for (const CalibrationRecord::LawBand& b : r.law_bands)
    bands.push_back({{"phi_deg", b.phi_deg},
                     {"tan_phi_mu", b.tan_phi_mu},
                     {"phi_ci_deg", interval(b.phi_ci_deg)},
                     {"c_per_c_mu_Pa_per_N_per_m", b.c_per_c_mu_Pa_per_N_per_m},
                     {"c_per_c_mu_ci", interval(b.c_per_c_mu_ci)},
                     {"c_rel_ci", interval(b.c_rel_ci)}});
  json tension = json::array();
  for (const CalibrationRecord::TensionTest& t : r.tension_tests)
    tension.push_back({{"tan_phi_mu", t.tan_phi_mu},
                       {"c_mu_N_per_m", t.c_mu_N_per_m},
                       {"seed", t.seed},
                       {"peaked", t.peaked},
                       {"sigma_t_kPa", t.sigma_t_kPa},
                       {"c_kPa", or_null(t.c_kPa)},
                       {"tension_over_cohesion", or_null(t.tension_over_cohesion)}});
  json tension_bands = json::array();
  for (const CalibrationRecord::TensionBand& b : r.tension_bands)
    tension_bands.push_back({{"phi_deg", b.phi_deg},
                             {"tan_phi_mu", b.tan_phi_mu},
                             {"tension_over_cohesion", b.tension_over_cohesion},
                             {"ci", interval(b.ci)}});
  json j = {{"schema", kCalibrationRecordSchema},
            {"command", "calibrate"},
            {"K1_deg", r.K1_deg},
            {"K1_ci_deg", interval(r.K1_ci_deg)},
            {"K2", r.K2},
            {"K2_ci", interval(r.K2_ci)},
            {"K3_per_m2", or_null(r.K3_per_m2)},
            {"K3_ci_per_m2", or_null(r.K3_ci_per_m2)},
            {"K3_units", "c [Pa] = K3 c_mu [N per m of thickness] / tan(phi_mu)^K4: the paper's K3 in m^-2"},
            {"K4", or_null(r.K4)},
            {"K4_ci", or_null(r.K4_ci)},
            {"c_lim_kPa", r.c_lim_kPa},
            {"c_lim_bracket_kPa", interval(r.c_lim_bracket_kPa)},
            {"c_lim_tan_phi_mu", or_null(r.c_lim_tan_phi_mu)},
            {"c_lim_is_lower_bound", r.c_lim_is_lower_bound},
            {"tan_phi_mu_max", r.tan_phi_mu_max},
            {"friction_law_status", r.friction_law_status},
            {"cohesion_law_status", r.cohesion_law_status},
            {"cohesion_law_message", r.cohesion_law_message},
            {"cohesion_law_method", "per friction set: OLS slope of c on c_mu (within that set's c_lim); "
                                    "then c/c_mu = K3 / tan^K4 through the slopes (paper figure 16)"},
            {"cohesion_law_pointwise", pointwise_json(r.cohesion_law_pointwise)},
            {"flag_rule", "every test enters its envelope; not quasi-static and peak_at_end (t at ed_max) are flagged; "
                          "phi_qs_deg / c_qs_kPa: the envelope of the quasi-static tests alone"},
            {"tests", r.tests},
            {"tests_not_quasi_static", r.tests_not_quasi_static},
            {"tests_peak_at_end", r.tests_peak_at_end},
            {"friction_sets", friction_sets},
            {"table_iii", table},
            {"law_bands", bands},
            {"sets", sets},
            {"commit", r.commit},
            {"settings", r.settings}};
  if (!r.specimen_laws.empty()) {
    json sp = json::array();
    for (const CalibrationRecord::SpecimenLaw& l : r.specimen_laws)
    {
      json o = {{"seed", l.seed}, {"K1_deg", or_null(l.K1_deg)}, {"K2", or_null(l.K2)},
                {"K3_per_m", or_null(l.K3_per_m)}, {"K4", or_null(l.K4)}};
      if (!l.friction_message.empty()) o["friction_message"] = l.friction_message;
      if (!l.cohesion_message.empty()) o["cohesion_message"] = l.cohesion_message;
      sp.push_back(o);
    }
    j["specimen_laws"] = sp;
  }
  if (!r.tension_tests.empty()) j["tension_tests"] = tension;
  if (r.tension_law) {
    j["tension_law"] = {{"status", r.tension_law->status},
                        {"message", r.tension_law->message},
                        {"A", or_null(r.tension_law->A)},
                        {"B", or_null(r.tension_law->B)},
                        {"method", "T/c = A tan(phi_mu)^B by OLS in logs over the peaked tension tests; c of each "
                                   "from this fit's cohesion law at its micro set"}};
    j["tension_bands"] = tension_bands;
  }
  if (r.sweep) {
    json micro_sets = json::array();
    for (const MicroSet& m : r.sweep->sets) micro_sets.push_back({{"tan_phi_mu", m.tan_phi_mu}, {"c_mu_N_per_m", m.c_mu_N_per_m}});
    json tension_sets = json::array();
    for (const MicroSet& m : r.sweep->tension_sets) tension_sets.push_back({{"tan_phi_mu", m.tan_phi_mu}, {"c_mu_N_per_m", m.c_mu_N_per_m}});
    json spread_sets = json::array();
    for (const MicroSet& m : r.sweep->spread_sets) spread_sets.push_back({{"tan_phi_mu", m.tan_phi_mu}, {"c_mu_N_per_m", m.c_mu_N_per_m}});
    j["sweep"] = {{"name", r.sweep->name}, {"sets", micro_sets}, {"p_kPa", r.sweep->p_kPa},
                  {"seeds", r.sweep->seeds}, {"tension_sets", tension_sets}, {"spread_sets", spread_sets},
                  {"spread_p_kPa", r.sweep->spread_p_kPa}, {"spread_seeds", r.sweep->spread_seeds},
                  {"side_m", r.sweep->side_m}, {"rate_per_s", r.sweep->rate_per_s}, {"tests", r.sweep->tests()}};
  }
  if (r.jobs)
    j["jobs"] = {{"total", r.jobs->total}, {"cached", r.jobs->cached}, {"done", r.jobs->done},
                 {"failed", r.jobs->failed}, {"wall_time_s", r.jobs->wall_time_s}, {"workers", r.jobs->workers}};
  return j.dump(2) + "\n";
}

CalibrationRecord read_calibration_record(const std::string& text, const std::string& source) {
  const json j = record_json::parse_record(text, source, kKind, "calibrate", kCalibrationRecordSchema);
  const Fields top(j, source, kKind);
  CalibrationRecord r;
  r.K1_deg = top.number("K1_deg");
  r.K1_ci_deg = top.interval("K1_ci_deg");
  r.K2 = top.number("K2");
  r.K2_ci = top.interval("K2_ci");
  r.K3_per_m2 = top.number_or_null("K3_per_m2");
  r.K3_ci_per_m2 = top.interval_or_null("K3_ci_per_m2");
  r.K4 = top.number_or_null("K4");
  r.K4_ci = top.interval_or_null("K4_ci");
  r.c_lim_kPa = top.number("c_lim_kPa");
  r.c_lim_bracket_kPa = top.interval("c_lim_bracket_kPa");
  r.c_lim_tan_phi_mu = top.number_or_null("c_lim_tan_phi_mu");
  r.c_lim_is_lower_bound = top.boolean("c_lim_is_lower_bound");
  r.tan_phi_mu_max = top.number("tan_phi_mu_max");
  r.friction_law_status = top.text("friction_law_status");
  r.cohesion_law_status = top.text("cohesion_law_status");
  r.cohesion_law_message = top.text("cohesion_law_message");
  r.cohesion_law_pointwise = read_pointwise(top.object("cohesion_law_pointwise"));
  r.tests = top.count("tests");
  r.tests_not_quasi_static = top.count("tests_not_quasi_static");
  r.tests_peak_at_end = top.count("tests_peak_at_end");
  for (const Fields& f : top.objects("friction_sets")) {
    CalibrationRecord::FrictionSet fr;
    fr.tan_phi_mu = f.number("tan_phi_mu");
    fr.c_lim_status = f.text("c_lim_status");
    fr.c_lim_kPa = f.number("c_lim_kPa");
    fr.c_first_nonparallel_kPa = f.upper_bound("c_first_nonparallel_kPa");
    fr.z = f.numbers("z", std::numeric_limits<double>::infinity());
    if (f.has("c_slope_Pa_per_N_per_m"))
      fr.slope = CalibrationRecord::Slope{f.number("c_slope_Pa_per_N_per_m"), f.interval("c_slope_ci"),
                                          f.number("c0_kPa"), f.count("c_slope_points")};
    r.friction_sets.push_back(fr);
  }
  for (const Fields& f : top.objects("table_iii"))
    r.table_iii.push_back({f.number("phi_deg"), f.number("c_kPa"), f.text("status"), f.number("phi_mu_deg"),
                           f.number("tan_phi_mu"), f.number_or_null("c_mu_N_per_m"),
                           f.number_or_null("c_mu_extrapolated_N_per_m"), f.number("paper_phi_mu_deg"),
                           f.number("paper_c_mu_N_per_m"), f.number("paper_law_phi_mu_deg"),
                           f.number("paper_law_c_mu_N_per_m")});
  if (top.has("law_bands"))
    for (const Fields& f : top.objects("law_bands"))
      r.law_bands.push_back({f.number("phi_deg"), f.number("tan_phi_mu"), f.interval("phi_ci_deg"),
                             f.number("c_per_c_mu_Pa_per_N_per_m"), f.interval("c_per_c_mu_ci"),
                             f.interval("c_rel_ci")});
  for (const Fields& f : top.objects("sets")) {
    CalibrationRecord::Set s;
    s.tan_phi_mu = f.number("tan_phi_mu");
    s.c_mu_N_per_m = f.number_renamed("c_mu_N_per_m", "c_mu_N");
    s.envelope_status = f.text("envelope_status");
    s.phi_deg = f.number("phi_deg");
    s.phi_ci_deg = f.interval("phi_ci_deg");
    s.c_kPa = f.number("c_kPa");
    s.c_ci_kPa = f.interval("c_ci_kPa");
    s.not_quasi_static = f.count("not_quasi_static");
    s.peak_at_end = f.count("peak_at_end");
    s.phi_qs_deg = f.number_or_null("phi_qs_deg");
    s.c_qs_kPa = f.number_or_null("c_qs_kPa");
    s.in_cohesion_law = f.boolean("in_cohesion_law");
    for (const Fields& p : f.objects("failure_points"))
      s.failure_points.push_back({p.number("p_kPa"), p.number("s_kPa"), p.number("t_kPa"), p.number("phi_deg"),
                                  p.boolean("peak_at_end"), p.boolean("quasi_static"),
                                  p.number("inertial_number_max"), p.integer("discs"), p.number("wall_time_s")});
    r.sets.push_back(std::move(s));
  }
  if (top.has("specimen_laws"))
    for (const Fields& f : top.objects("specimen_laws"))
      r.specimen_laws.push_back({f.integer("seed"), f.number_or_null("K1_deg"), f.number_or_null("K2"),
                                 f.number_or_null("K3_per_m"), f.number_or_null("K4"),
                                 f.has("friction_message") ? f.text("friction_message") : std::string(),
                                 f.has("cohesion_message") ? f.text("cohesion_message") : std::string()});
  if (top.has("tension_tests"))
    for (const Fields& f : top.objects("tension_tests"))
      r.tension_tests.push_back({f.number("tan_phi_mu"), f.number("c_mu_N_per_m"), f.integer("seed"), f.boolean("peaked"),
                                 f.number("sigma_t_kPa"), f.number_or_null("c_kPa"),
                                 f.number_or_null("tension_over_cohesion")});
  if (top.has("tension_law")) {
    const Fields f = top.object("tension_law");
    r.tension_law = CalibrationRecord::TensionLaw{f.text("status"), f.text("message"), f.number_or_null("A"),
                                                  f.number_or_null("B")};
    for (const Fields& b : top.objects("tension_bands"))
      r.tension_bands.push_back({b.number("phi_deg"), b.number("tan_phi_mu"), b.number("tension_over_cohesion"), b.interval("ci")});
  }
  r.commit = top.text("commit");
  r.settings = top.text("settings");
  if (top.has("sweep")) {
    const Fields s = top.object("sweep");
    Sweep sw;
    for (const Fields& m : s.objects("sets")) sw.sets.push_back({m.number("tan_phi_mu"), m.number_renamed("c_mu_N_per_m", "c_mu_N")});
    sw.p_kPa = s.numbers("p_kPa", std::numeric_limits<double>::quiet_NaN());
    if (s.has("tension_sets"))
      for (const Fields& m : s.objects("tension_sets")) sw.tension_sets.push_back({m.number("tan_phi_mu"), m.number("c_mu_N_per_m")});
    if (s.has("seeds")) {  // records before it: one specimen, seed 1
      sw.seeds.clear();
      for (double v : s.numbers("seeds", std::numeric_limits<double>::quiet_NaN())) sw.seeds.push_back(static_cast<std::uint64_t>(v));
    }
    if (s.has("spread_sets")) {  // records before it: no spread specimens
      for (const Fields& m : s.objects("spread_sets")) sw.spread_sets.push_back({m.number("tan_phi_mu"), m.number("c_mu_N_per_m")});
      sw.spread_p_kPa = s.numbers("spread_p_kPa", std::numeric_limits<double>::quiet_NaN());
      for (double v : s.numbers("spread_seeds", std::numeric_limits<double>::quiet_NaN()))
        sw.spread_seeds.push_back(static_cast<std::uint64_t>(v));
    }
    sw.side_m = s.number("side_m");
    sw.rate_per_s = s.number("rate_per_s");
    sw.name = s.text("name");
    r.sweep = sw;
  }
  if (top.has("jobs")) {
    const Fields s = top.object("jobs");
    r.jobs = JobsSummary{s.count("total"), s.count("cached"), s.count("done"), s.count("failed"),
                         s.number("wall_time_s"), static_cast<int>(s.integer("workers"))};
  }
  return r;
}

CalibrationRecord load_calibration_record(const std::filesystem::path& file) {
  return read_calibration_record(record_json::read_file(file, kKind), file.string());
}

}  // namespace demla::dem::calibration
