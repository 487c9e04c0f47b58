// The DEM-against-limit-analysis comparison (comparison.hpp).
#include "demla/compare/comparison.hpp"
#include "demla/text/number.hpp"

#include <unistd.h>

#include <algorithm>
#include <map>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "demla/compare/dem_profile.hpp"
#include "demla/compare/fronts_compare.hpp"
#include "demla/compare/process.hpp"
#include "demla/la/window.hpp"
#include "demla/experiments/calibration.hpp"
#include "demla/experiments/calibration_fit.hpp"
#include "demla/dem/output.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/dem/stages.hpp"
#include "demla/dem/step.hpp"

namespace demla::compare {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The weathering files of a run named `name` in run_dir: <name>.weathering.h5 and, after a
// resume or a kill, its restart files (dem::run_file_family).
class WeatheringFiles {
 public:
  WeatheringFiles(const fs::path& run_dir, const std::string& name)
      : dir_(run_dir), files_(dem::run_file_family(run_dir / (name + ".weathering.h5"))) {}
  // The state of the checkpoint at `step` from the first file (by name) that holds it; the
  // files that hold a step hold the same bits (a restart's first checkpoint is the one it
  // continued from). Throws std::runtime_error naming the step and the folder when none does.
  dem::State load(std::uint64_t step, dem::Scene& scene) const {
    for (const dem::RunFileCheckpoints& f : files_) {
      if (std::binary_search(f.steps.begin(), f.steps.end(), step)) return dem::load_checkpoint(f.path, scene, step);
    }
    throw std::runtime_error("no weathering file in " + dir_.string() + " holds a checkpoint at step " +
                             std::to_string(step) + " (" + std::to_string(files_.size()) + " file(s) read)");
  }

 private:
  fs::path dir_;
  std::vector<dem::RunFileCheckpoints> files_;
};

}  // namespace

// ---- Runs ----------------------------------------------------------------------------------

dem::CliffSpec load_run_spec(const RunSpec& run) { return dem::load_cliff_spec(run.scene, run.set); }

namespace {
// Every input that changes the numbers, one per line, with these overrides; the revision of
// what the weathering does first (/2: the follow to rest has its quiet phase, so rests, and
// the failures after them, differ from /1's: a run cached by /1 is not reused; /3: each event
// is measured on its rest profile and told apart, which a /2 record lacks).
std::string key_of(const RunSpec& run, const std::vector<std::string>& set) {
  std::string text = "demla.cliff-run/3\n" + read_file(run.scene) + "\n";
  const dem::CliffSpec spec = load_run_spec(run);
  if (spec.calibration_source != "paper") text += "calibration:" + read_file(spec.calibration_source) + "\n";
  for (const std::string& s : set) text += "set:" + s + "\n";
  text += "failures:" + (run.failures ? std::to_string(*run.failures) : std::string("file")) + "\n";
  return content_hash(text);
}
std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}
}  // namespace

std::vector<std::string> normalized_overrides(const std::vector<std::string>& set) {
  std::map<std::string, std::string> by_key;  // ordered by key
  std::vector<std::string> other;
  for (const std::string& s : set) {
    const auto eq = s.find('=');
    if (eq == std::string::npos) {
      other.push_back(s);
      continue;
    }
    by_key[trimmed(s.substr(0, eq))] = s;  // the last given wins, as load_cliff_spec applies them
  }
  std::vector<std::string> out;
  for (const auto& [key, text] : by_key) out.push_back(text);
  out.insert(out.end(), other.begin(), other.end());
  return out;
}

std::string run_key(const RunSpec& run) { return key_of(run, normalized_overrides(run.set)); }

std::string legacy_run_key(const RunSpec& run) { return key_of(run, run.set); }

Job cliff_job(const std::string& exe, const RunSpec& run, const fs::path& run_dir, const std::string& id) {
  Job j;
  j.id = id;
  // Not --quiet: the job's log gets the run's status lines (progress of a long run); --resume:
  // a run killed half-way continues from its last checkpoint (a fresh folder starts afresh).
  j.argv = {exe, "cliff", fs::absolute(run.scene).lexically_normal().string(), "--out", fs::absolute(run_dir).lexically_normal().string(), "--json", "--no-figures", "--resume",
            "--threads", std::to_string(run.threads)};
  if (run.failures) {
    j.argv.push_back("--failures");
    j.argv.push_back(std::to_string(*run.failures));
  }
  for (const std::string& s : run.set) {
    j.argv.push_back("--set");
    j.argv.push_back(s);
  }
  j.result_file = run_dir / "cliff.json";
  return j;
}

void check_run_dir(const RunSpec& run, const fs::path& run_dir) {
  const fs::path file = run_dir / "cliff.json";
  if (!fs::exists(file)) return;
  const dem::CliffSpec spec = load_run_spec(run);
  dem::CliffRecord c;
  try {
    c = dem::read_cliff_record(file);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  const std::string where = file.string() + ": a run of another cliff than " + run.scene.string() + ": ";
  const auto num = [](double v) { return text::significant(v, 10); };
  if (c.cliff != spec.name) {
    throw std::invalid_argument(where + "name is \"" + c.cliff + "\", the file's \"" + spec.name + "\"");
  }
  // The keys a run's record states, against the spec's values (in the record's units).
  const std::pair<const char*, std::pair<double, double>> keys[] = {
      {"cliff.lambda", {c.lambda, spec.lambda}},
      {"cliff.height_m", {c.height_m, spec.height_m}},
      {"cliff.unit_weight_kN_m3", {c.unit_weight_kN_m3, spec.unit_weight_N_per_m3 / 1e3}},
      {"cliff.phi_deg", {c.phi_deg, spec.phi_deg}}};
  for (const auto& [key, values] : keys) {
    const auto [v, wanted] = values;
    if (std::abs(v - wanted) > 1e-9 * std::abs(wanted)) {
      throw std::invalid_argument(where + key + " is " + num(v) + " in the run, " + num(wanted) +
                                  " in the file (with its overrides)");
    }
  }
}

std::string sha256_file(const fs::path& path) { return sha256_hex(read_file(path)); }

double rel_error(double value, double reference) {
  if (!std::isfinite(value) || !std::isfinite(reference) || reference == 0.0) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return (value - reference) / reference;
}

// ---- Provenance ----------------------------------------------------------------------------

std::string git_commit() {
  std::string commit = "unknown";
  const fs::path log = fs::temp_directory_path() / ("demla_commit_" + std::to_string(::getpid()));
  ProcessOptions po;
  po.stdout_file = log;
  po.stderr_file = log.string() + ".err";
  if (run_program({"git", "rev-parse", "--short", "HEAD"}, po).ok()) {
    std::ifstream in(log);
    std::getline(in, commit);
    if (commit.empty()) commit = "unknown";
  }
  std::error_code ec;
  fs::remove(log, ec);
  fs::remove(log.string() + ".err", ec);
  return commit;
}

Provenance current_provenance(const std::string& demla_version, int threads) {
  Provenance p;
  p.demla_version = demla_version;
  p.threads = threads;
  p.commit = git_commit();
  // UTC time, host, CPU model, cores.
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  p.generated_utc = buf;
  char host[256] = {0};
  if (::gethostname(host, sizeof host - 1) == 0) p.host = host;
  std::ifstream cpu("/proc/cpuinfo");
  for (std::string line; std::getline(cpu, line);) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) p.cpu = line.substr(colon + 2);
      break;
    }
  }
  p.cores = std::thread::hardware_concurrency();
  return p;
}

void add_provenance(json& report, const Provenance& p) {
  report["commit"] = p.commit;
  report["demla_version"] = p.demla_version;
  report["generated_utc"] = p.generated_utc;
  report["machine"] = {{"host", p.host}, {"cpu", p.cpu}, {"cores", p.cores}};
  report["threads"] = p.threads;
}

// ---- Limit analysis ------------------------------------------------------------------------

la::SequenceResult la_sequence_of(const dem::CliffSpec& spec, int failures) {
  la::SequenceScene ls;
  ls.phi_deg = spec.phi_deg;
  ls.beta_deg = 90.0;
  ls.height_m = spec.height_m;
  ls.unit_weight_N_per_m3 = spec.unit_weight_N_per_m3;
  ls.failures = std::max(1, failures);
  return la::run_failure_sequence(ls);
}

la::SequenceResult la_sequence_for(const dem::CliffSpec& spec, std::size_t dem_failures) {
  return la_sequence_of(spec, static_cast<int>(std::max<std::size_t>(dem_failures, 3)));
}

dem::CliffLaEntry cliff_la_entry(const la::SequenceResult& seq) {
  dem::CliffLaEntry e;
  for (const la::FailureRecord& r : seq.failures) e.failures.push_back({r.index, r.c_over_gammaH, r.L_over_H, r.cascade});
  e.stop = seq.stop_message;
  return e;
}

json mechanism_json(const la::Mechanism& m, double H) {
  return {{"centre_over_H", {m.spiral.centre_m.x() / H, m.spiral.centre_m.y() / H}},
          {"r0_over_H", m.spiral.r0_m / H},
          {"theta0_rad", m.theta0_rad},
          {"thetah_rad", m.thetah_rad},
          {"tan_phi", m.spiral.tan_phi}};
}

namespace {
double record_level(const dem::calibration::Calibration& c) { return c.level > 0.0 && c.level < 1.0 ? c.level : 0.95; }
}  // namespace

json calibration_band(const std::string& calibration_source, double tan_phi_mu) {
  namespace cal = dem::calibration;
  if (calibration_source == "paper" || !(tan_phi_mu > 0.0)) return nullptr;
  fs::path fit_file = calibration_source;
  fit_file.replace_extension(".json");
  if (!fs::exists(fit_file)) return nullptr;
  cal::RecordLaws laws;  // the two laws as the sweep's fit makes them, from its record
  cal::Calibration file;
  cal::CalibrationRecord record;
  try {
    record = cal::load_calibration_record(fit_file);
    laws = cal::laws_of_record(record);
    file = cal::load_calibration_file(calibration_source);
  } catch (const std::exception&) {
    return nullptr;
  }
  const cal::FrictionLaw& friction = laws.friction;
  const cal::CohesionLaw& cohesion = laws.cohesion;
  if (friction.status != cal::FitStatus::ok || cohesion.status != cal::FitStatus::ok) return nullptr;
  const auto same = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)); };
  if (!same(friction.K1_deg, file.K1_deg) || !same(friction.K2, file.K2) || !same(cohesion.K3_per_m, file.K3_per_m) ||
      !same(cohesion.K4, file.K4)) {
    return nullptr;
  }
  const cal::LawBand phi = cal::friction_law_band(friction, tan_phi_mu);
  const cal::LawBand c = cal::cohesion_law_band(cohesion, tan_phi_mu);
  json out = {{"fit_file", fit_file.string()},
              {"tan_phi_mu", tan_phi_mu},
              {"phi_deg", phi.value},
              {"phi_ci_deg", {phi.lo, phi.hi}},
              {"c_rel_ci", {c.lo / c.value - 1.0, c.hi / c.value - 1.0}},
              {"specimens", std::max<std::size_t>(1, record.specimen_laws.size())},
              {"K1_deg", friction.K1_deg},
              {"K2", friction.K2},
              {"K3_per_m", cohesion.K3_per_m},
              {"K4", cohesion.K4}};
  // Two specimens or more: their spread at this friction (each specimen's laws, a band on the
  // mean: dem::calibration::specimen_band) joins the laws' band in quadrature, on each side:
  // the laws' band says how well the laws fit the sets, the specimens' how the material varies
  // from packing to packing. One specimen: that spread is unknown, and the band leaves it out.
  // A specimen whose law was not fitted is left out of that law's spread alone, and listed.
  if (record.specimen_laws.size() >= 2) {
    const cal::SpecimenSpread spread = cal::specimen_spread(record.specimen_laws, tan_phi_mu, record_level(file));
    json left_out = json::array();
    for (const cal::CalibrationRecord::SpecimenLaw& l : record.specimen_laws) {
      if (!l.K1_deg || !l.K2) left_out.push_back({{"seed", l.seed}, {"law", "friction"}, {"message", l.friction_message}});
      if (!l.K3_per_m || !l.K4) left_out.push_back({{"seed", l.seed}, {"law", "cohesion"}, {"message", l.cohesion_message}});
    }
    out["specimens_phi"] = spread.phi_n;
    out["specimens_c"] = spread.c_per_c_mu_n;
    out["specimens_left_out"] = left_out;
    const auto q = [](double a, double b) { return std::sqrt(a * a + b * b); };
    if (spread.phi_n >= 2) {
      const cal::LawBand& sp = spread.phi_deg;
      const double s_phi = sp.hi - sp.value;
      out["phi_ci_deg_laws"] = out["phi_ci_deg"];
      out["phi_ci_deg_specimens"] = {sp.lo, sp.hi};
      out["phi_ci_deg"] = {phi.value - q(phi.value - phi.lo, s_phi), phi.value + q(phi.hi - phi.value, s_phi)};
    }
    if (spread.c_per_c_mu_n >= 2) {
      const cal::LawBand& sc = spread.c_per_c_mu;
      const double s_c = (sc.hi - sc.value) / c.value;
      out["c_rel_ci_laws"] = out["c_rel_ci"];
      out["c_per_c_mu_specimens"] = {sc.lo, sc.value, sc.hi};
      out["c_rel_ci"] = {-q(1.0 - c.lo / c.value, s_c), q(c.hi / c.value - 1.0, s_c)};
    }
  }
  return out;
}

Judging judged_calibration(const dem::CliffSpec& spec, double tan_phi_mu, const std::string& calibration_file) {
  namespace cal = dem::calibration;
  Judging j;
  j.file = spec.calibration_source;
  j.phi_deg = spec.phi_deg;
  if (calibration_file.empty()) return j;
  cal::Calibration scene, judge;
  try {
    scene = spec.calibration_source == "paper" ? cal::paper_calibration() : cal::load_calibration_file(spec.calibration_source);
    judge = cal::load_calibration_file(calibration_file);
  } catch (const std::exception& e) {
    throw std::runtime_error("the calibration to judge with (" + calibration_file + "): " + e.what());
  }
  // The c per c_mu of both laws at the run's friction (the laws are proportional in c_mu, so
  // one c_mu gives the factor for all) and the judging law's phi there.
  const cal::MacroParameters a = cal::macro_from_micro(scene, tan_phi_mu, 1.0), b = cal::macro_from_micro(judge, tan_phi_mu, 1.0);
  if (!std::isfinite(b.phi_deg) || !(b.cohesion_Pa > 0.0) || !(a.cohesion_Pa > 0.0) ||
      (b.status != cal::MapStatus::ok && b.status != cal::MapStatus::cohesion_above_c_lim))
    throw std::runtime_error("the calibration to judge with (" + calibration_file + ") cannot map the run's tan(phi_mu) = " +
                             text::significant(tan_phi_mu, 6) + (b.message.empty() ? std::string() : ": " + b.message));
  j.file = calibration_file;
  j.phi_deg = b.phi_deg;
  j.c_factor = b.cohesion_Pa / a.cohesion_Pa;
  return j;
}

double tension_over_cohesion_of(const Judging& judging, double tan_phi_mu) {
  namespace cal = dem::calibration;
  double v = std::numeric_limits<double>::quiet_NaN();
  if (judging.file != "paper") {
    try {
      v = cal::tension_over_cohesion_at(cal::load_calibration_file(judging.file), tan_phi_mu);
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("T/c from the calibration: ") + e.what());
    }
  }
  if (!(v > 0.0))
    throw std::runtime_error("the calibration " + judging.file +
                             " has no T/c law (tension_over_cohesion): measure it with demla calibrate --sweep fine, or "
                             "give --tension-over-cohesion a number");
  return v;
}

// ---- The report ----------------------------------------------------------------------------

namespace {

double num_or_nan(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return std::numeric_limits<double>::quiet_NaN();
  return j[key].get<double>();
}

json error_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json spiral_fit_json(const SpiralFit& f) {
  json j = {{"ok", f.ok}, {"message", f.message}, {"points", f.points}, {"moving_particles", f.moving_particles}};
  if (f.ok) {
    j["centre_over_H"] = {f.centre_over_H.x(), f.centre_over_H.y()};
    j["r0_over_H"] = f.r0_over_H;
    j["theta0_rad"] = f.theta0_rad;
    j["thetah_rad"] = f.thetah_rad;
    j["tan_phi"] = f.tan_phi;
    j["rms_over_H"] = f.rms_over_H;
    j["omega_rad_per_s"] = f.omega_rad_per_s;
    j["rotation_rms_rel"] = f.rotation_rms_rel;
  }
  return j;
}

}  // namespace

namespace {

// The crest-retreat span (lo, hi] of L/H that an event's or an LA failure's block takes from
// the top: from the crest before it to the crest after.
double overlap(double a0, double a1, double b0, double b1) { return std::max(0.0, std::min(a1, b1) - std::max(a0, b0)); }

// By mechanism: of the LA failures after position `last` (pairs keep order), the one whose span
// of crest retreat overlaps the DEM failure's span (before, L] most (the first of equals); none
// when none does. Moves `last` to it.
const json* paired_by_mechanism(const json* failures, double before, double L, int& last) {
  if (!failures || !std::isfinite(L)) return nullptr;
  const json* best_f = nullptr;
  double best = 0.0, la_before = 0.0;
  for (std::size_t j = 0; j < failures->size(); ++j) {
    const double Lj = num_or_nan((*failures)[j], "L_over_H");
    if (static_cast<int>(j) > last && std::isfinite(Lj)) {
      const double o = overlap(before, L, la_before, Lj);
      if (o > best) best = o, best_f = &(*failures)[j];
    }
    if (std::isfinite(Lj)) la_before = Lj;
  }
  if (best_f) last = static_cast<int>(best_f - &(*failures)[0]);
  return best_f;
}

}  // namespace

json pair_failures(json& report) {
  json pairs = json::array();
  if (!report.contains("dem")) return pairs;
  json& dem_f = report["dem"]["failures"];
  const json* la_f = report.contains("la") && report["la"].contains("failures") ? &report["la"]["failures"] : nullptr;
  const json* lp_f = report.contains("la_on_dem_profile") && report["la_on_dem_profile"].contains("failures")
                         ? &report["la_on_dem_profile"]["failures"]
                         : nullptr;
  const json* tc_f = report.contains("la_tension_cutoff") && report["la_tension_cutoff"].contains("failures")
                         ? &report["la_tension_cutoff"]["failures"]
                         : nullptr;
  double dem_before = 0.0;  // the crest before the event, L/H
  int last_la = -1;         // the LA failure the last DEM failure was paired with (pairs keep order)
  int last_tc = -1;         // the same in the LA with a tension cut-off
  int ordinal = 0;          // DEM failures so far (slips and remnants not counted)
  for (std::size_t k = 0; k < dem_f.size(); ++k) {
    json& d = dem_f[k];
    std::string kind = d.value("kind", std::string("failure"));
    if (kind.empty()) kind = "failure";  // a record from before events were told apart
    d["kind"] = kind;
    const double L = num_or_nan(d, "L_over_H");
    json e = json::object();
    json p = {{"index", d.value("index", static_cast<int>(k) + 1)}, {"kind", kind}};
    if (kind != "failure") {
      d["failure"] = nullptr;
      d["la_index"] = nullptr;
      p["failure"] = nullptr;
      p["la_index"] = nullptr;
      p["errors"] = e;
      pairs.push_back(p);
      if (std::isfinite(L)) dem_before = std::max(dem_before, L);
      continue;
    }
    d["failure"] = ++ordinal;
    p["failure"] = ordinal;
    // By mechanism, with the pure sequence and (when the report has it) the LA with a tension
    // cut-off, each on its own.
    const json* la = paired_by_mechanism(la_f, dem_before, L, last_la);
    d["la_index"] = la ? json(la->value("index", last_la + 1)) : json(nullptr);
    p["la_index"] = d["la_index"];
    if (tc_f) {
      const json* t = paired_by_mechanism(tc_f, dem_before, L, last_tc);
      if (t) {
        e["c_over_gammaH_vs_la_tension_cutoff"] =
            error_or_null(rel_error(num_or_nan(d, "c_over_gammaH"), num_or_nan(*t, "c_over_gammaH")));
        e["L_over_H_vs_la_tension_cutoff"] = error_or_null(rel_error(L, num_or_nan(*t, "L_over_H")));
      }
      d["la_tension_cutoff_index"] = t ? json(t->value("index", last_tc + 1)) : json(nullptr);
      p["la_tension_cutoff_index"] = d["la_tension_cutoff_index"];
    }
    if (la) {
      e["c_over_gammaH_vs_la"] = error_or_null(rel_error(num_or_nan(d, "c_over_gammaH"), num_or_nan(*la, "c_over_gammaH")));
      e["L_over_H_vs_la"] = error_or_null(rel_error(L, num_or_nan(*la, "L_over_H")));
      if (d.contains("c_over_gammaH_calibration_ci") && la->contains("c_over_gammaH")) {
        const double c = (*la)["c_over_gammaH"].get<double>();
        const json& b = d["c_over_gammaH_calibration_ci"];
        e["la_in_dem_calibration_band"] = b[0].get<double>() <= c && c <= b[1].get<double>();
      }
      if (d.contains("spiral_fit") && d["spiral_fit"].value("ok", false) && la->contains("mechanism")) {
        e["spiral_r0_vs_la"] =
            error_or_null(rel_error(num_or_nan(d["spiral_fit"], "r0_over_H"), num_or_nan((*la)["mechanism"], "r0_over_H")));
      }
    }
    // The LA on the DEM's profile before this event: the same profile, so the same index.
    if (lp_f && k < lp_f->size() && (*lp_f)[k].value("found", false)) {
      const json& lp = (*lp_f)[k];
      e["c_over_gammaH_vs_la_on_dem_profile"] = error_or_null(rel_error(num_or_nan(d, "c_over_gammaH"), num_or_nan(lp, "c_over_gammaH")));
      e["L_over_H_vs_la_on_dem_profile"] = error_or_null(rel_error(L, num_or_nan(lp, "L_over_H")));
    }
    p["errors"] = e;
    pairs.push_back(p);
    if (std::isfinite(L)) dem_before = std::max(dem_before, L);
  }
  return pairs;
}

namespace {

// report[section]["failures"] when it is an array, else none.
const json* failures_of(const json& report, const char* section) {
  if (!report.is_object()) return nullptr;
  const auto s = report.find(section);
  if (s == report.end() || !s->is_object()) return nullptr;
  const auto f = s->find("failures");
  return f != s->end() && f->is_array() ? &*f : nullptr;
}

}  // namespace

const json* report_failure(const json& report, const char* section, const json& index) {
  const json* f = failures_of(report, section);
  if (!f || !index.is_number_integer()) return nullptr;
  for (const json& e : *f) {
    if (e.is_object() && e.contains("index") && e["index"] == index) return &e;
  }
  return nullptr;
}

const json* report_dem_failure(const json& report, int k) {
  const json* f = failures_of(report, "dem");
  if (!f) return nullptr;
  for (const json& e : *f) {
    if (e.is_object() && e.contains("failure") && e["failure"].is_number_integer() && e["failure"].get<int>() == k) return &e;
  }
  return nullptr;
}

json build_report(const RunSpec& run, const fs::path& run_dir, const CompareSettings& settings) {
  const dem::CliffSpec spec = load_run_spec(run);
  dem::CliffRecord cliff = dem::read_cliff_record(run_dir / "cliff.json");
  // Events judged by an earlier kind rule are judged again from their measures with today's
  // (dem::rejudge_event_kinds), with the rule's thresholds the run kept (the scene's when the
  // record is older than them); the report says how many.
  dem::KindRejudging rejudged;
  {
    dem::EventKindRule rule{spec.weathering.min_failure_area_over_H2, spec.weathering.max_remnant_fraction};
    if (cliff.weathering && cliff.weathering->min_failure_area_over_H2 > 0.0)
      rule = {cliff.weathering->min_failure_area_over_H2, cliff.weathering->max_remnant_fraction};
    rejudged = dem::rejudge_event_kinds(cliff.failures, 2.0 * cliff.radii_m[1] / spec.height_m, rule);
  }
  const double H = spec.height_m;
  // The calibration that judges the run: the LA references at its macro phi of the run's
  // tan(phi_mu), the DEM's cohesions scaled to its c per c_mu (judged_calibration).
  const Judging judging = judged_calibration(spec, cliff.tan_phi_mu, settings.calibration);
  dem::CliffSpec la_spec = spec;  // the LA's cliff: the scene's but for phi
  la_spec.phi_deg = judging.phi_deg;
  json report;
  report["schema"] = "demla.compare/1";
  report["scene"] = {{"file", run.scene.string()},
                     {"name", spec.name},
                     {"sha256", sha256_file(run.scene)},
                     {"overrides", run.set},
                     {"lambda", spec.lambda},
                     {"particles", cliff.particles},
                     {"height_m", H},
                     {"r_max_m", dem::derive(spec).r_max_m},
                     // The prepared cliff's height (its surface behind the face over the front
                     // ground): it settles below H; the LA on the DEM's profile uses it.
                     {"prepared_height_m", cliff.geostatic ? json(cliff.geostatic->surface_y_m - dem::derive(spec).y_ground_m)
                                                           : json(nullptr)},
                     {"unit_weight_kN_m3", spec.unit_weight_N_per_m3 / 1e3},
                     {"phi_deg", spec.phi_deg},
                     {"beta_deg", 90.0},
                     {"calibration", spec.calibration_source},
                     {"tan_phi_mu", cliff.tan_phi_mu},
                     {"run_key", run_key(run)}};
  // Under the weathering fronts: the events in time against the LA of the same fronts
  // (fronts_compare.hpp), instead of the uniform weathering's failures.
  if (spec.policy == dem::WeatheringPolicy::fronts) {
    if (!cliff.fronts) throw std::runtime_error(run_dir.string() + "/cliff.json: no fronts record for a fronts scene");
    report["scene"]["policy"] = "fronts";
    const la::FrontsScene ls = la_fronts_scene(spec, la_spec.phi_deg);
    const la::TimedSequenceResult lr = la::run_fronts_sequence(ls);
    const json blocks = fronts_comparison_json(spec, *cliff.fronts, ls, lr);
    for (auto it = blocks.begin(); it != blocks.end(); ++it) report[it.key()] = it.value();
    report["dem"] = {{"wall_time_s", cliff.wall_time_s},
                     {"stop", cliff.fronts->stop_message},
                     {"erosion", cliff.fronts->erosion},
                     {"run_dir", run_dir.string()},
                     {"failures", json::array()}};
    report["la"] = {{"wall_time_s", lr.wall_time_s}, {"stop", lr.stop_message}, {"failures", json::array()}};
    report["pairs"] = json::array();
    return report;
  }
  if (!settings.calibration.empty())
    report["judged_with"] = {{"calibration", judging.file},
                             {"phi_deg", judging.phi_deg},
                             {"c_factor", judging.c_factor},
                             {"scene_calibration", spec.calibration_source},
                             {"scene_phi_deg", spec.phi_deg}};

  // The DEM side, from the run's record.
  json dem_failures = json::array();
  for (const dem::CliffFailureEntry& f : cliff.failures) {
    const double k = judging.c_factor;
    json d = {{"index", f.index},
              {"c_over_gammaH", k * f.c_over_gammaH},
              {"c_bracket", {k * f.c_fail_over_gammaH, k * f.c_over_gammaH}},
              {"L_over_H", f.L_over_H},
              {"L_onset_over_H", f.L_onset_over_H},
              {"crest_at_rest_over_H", f.crest_at_rest_over_H},
              {"kind", f.kind.empty() ? std::string("failure") : f.kind},
              {"kind_rule", f.kind_rule},
              {"fresh_area_over_H2", f.detached_area_over_H2 * (1.0 - f.remnant_fraction)},
              {"mechanism_rear_over_H", error_or_null(f.mechanism_rear_over_H)},
              {"detached_area_over_H2", f.detached_area_over_H2},
              {"remnant_fraction", f.remnant_fraction},
              {"moved_particles", f.moved_particles},
              {"moving_particles", f.moving_particles},
              {"removed_particles", f.removed_particles},
              {"cohesion_kPa", k * f.cohesion_kPa},
              {"onset_step", f.onset_step},
              {"rest_step", f.rest_step},
              {"wall_time_s", f.wall_time_bracket_s + f.wall_time_follow_s}};
    dem_failures.push_back(d);
  }
  const dem::CliffWeatheringEntry w = cliff.weathering.value_or(dem::CliffWeatheringEntry{});
  report["dem"] = {{"wall_time_s", cliff.wall_time_s},
                   {"weathering_wall_time_s", w.wall_time_s},
                   {"dem_steps", w.dem_steps},
                   {"stop", cliff.weathering ? w.stop : std::string("no weathering")},
                   {"erosion", cliff.weathering ? w.erosion : std::string("strong")},
                   {"run_dir", run_dir.string()},
                   {"kinds_rejudged", {{"events", rejudged.rejudged}, {"changed", rejudged.changed},
                                       {"rule", dem::kEventKindRule}}},
                   {"failures", dem_failures}};

  // The pure LA sequence of the same cliff.
  const int n_dem = static_cast<int>(dem_failures.size());
  const la::SequenceResult seq = la_sequence_for(la_spec, cliff.failures.size());
  json la_f = json::array();
  const double tan_phi = std::tan(la_spec.phi_deg * std::numbers::pi / 180.0);
  for (const la::FailureRecord& r : seq.failures) {
    json e = {{"index", r.index},
              {"c_over_gammaH", r.c_over_gammaH},
              {"L_over_H", r.L_over_H},
              {"cascade", r.cascade},
              {"mechanism", mechanism_json(r.mechanism, H)}};
    // What the LA itself can tell apart in L: the retreats of the mechanisms within 1 % of
    // the critical c (la::l_over_h_window).
    la::WindowOptions wo;
    wo.fraction = kLWindowFraction;
    const la::LWindow lw = la::l_over_h_window(seq.profiles[static_cast<std::size_t>(r.index - 1)], tan_phi, H,
                                              seq.scene.search, r.mechanism, wo, seq.profiles.front().crest_m().x());
    if (lw.found) e["L_over_H_window"] = {lw.L_over_H_lo, lw.L_over_H_hi};
    la_f.push_back(e);
  }
  report["la"] = {{"wall_time_s", seq.wall_time_s}, {"stop", seq.stop_message}, {"failures", la_f}};

  // The LA with a tension cut-off T = (T / c) c, the DEM's own ratio (settings.tension_over_cohesion,
  // from `demla tension`): a crack of the most critical depth forms against it at each failure.
  // NaN: the judging calibration's T / c law at the run's friction (tension_over_cohesion_of).
  const double t_over_c = std::isnan(settings.tension_over_cohesion)
                              ? tension_over_cohesion_of(judging, cliff.tan_phi_mu)
                              : settings.tension_over_cohesion;
  if (t_over_c > 0.0) {
    la::SequenceScene ls = seq.scene;
    ls.search.crack.mode = la::CrackMode::free_depth;
    ls.search.crack.tension_over_c = t_over_c;
    const la::SequenceResult tc = la::run_failure_sequence(ls);
    json tf = json::array();
    for (const la::FailureRecord& r : tc.failures) {
      tf.push_back({{"index", r.index},
                    {"c_over_gammaH", r.c_over_gammaH},
                    {"L_over_H", r.L_over_H},
                    {"cascade", r.cascade},
                    {"crack_depth_over_H", r.crack_depth_over_H},
                    {"mechanism", mechanism_json(r.mechanism, H)}});
    }
    report["la_tension_cutoff"] = {{"tension_over_cohesion", t_over_c},
                                   {"tension_over_cohesion_from",
                                    std::isnan(settings.tension_over_cohesion) ? judging.file : std::string("option")},
                                   {"wall_time_s", tc.wall_time_s},
                                   {"stop", tc.stop_message},
                                   {"failures", tf}};
  }

  // The calibration's own band at the cliff's friction: on each DEM c/(gamma H) (mapped from
  // its contact cohesion through the cohesion law) and, through phi's band, on each LA one.
  const json band = calibration_band(judging.file, report["scene"]["tan_phi_mu"].get<double>());
  if (!band.is_null()) {
    report["calibration_band"] = band;
    for (json& d : report["dem"]["failures"]) {
      const double c = d["c_over_gammaH"].get<double>();
      d["c_over_gammaH_calibration_ci"] = {c * (1.0 + band["c_rel_ci"][0].get<double>()),
                                            c * (1.0 + band["c_rel_ci"][1].get<double>())};
    }
    dem::CliffSpec lo = la_spec, hi = la_spec;
    lo.phi_deg = band["phi_ci_deg"][0].get<double>();
    hi.phi_deg = band["phi_ci_deg"][1].get<double>();
    const la::SequenceResult seq_lo = la_sequence_for(lo, cliff.failures.size()), seq_hi = la_sequence_for(hi, cliff.failures.size());
    for (std::size_t k = 0; k < report["la"]["failures"].size(); ++k) {
      if (k >= seq_lo.failures.size() || k >= seq_hi.failures.size()) break;
      const double a = seq_lo.failures[k].c_over_gammaH, b = seq_hi.failures[k].c_over_gammaH;
      report["la"]["failures"][k]["c_over_gammaH_phi_ci"] = {std::min(a, b), std::max(a, b)};
      const double la = seq_lo.failures[k].L_over_H, lb = seq_hi.failures[k].L_over_H;
      report["la"]["failures"][k]["L_over_H_phi_ci"] = {std::min(la, lb), std::max(la, lb)};
    }
  }

  // The LA on the DEM's own profile before each DEM failure, and the spiral fitted to each
  // DEM onset: states from the run file (the prepared cliff) and the weathering file (a
  // checkpoint at each onset and rest).
  if ((settings.la_on_dem_profile || settings.spiral_fit) && n_dem > 0) {
    const fs::path run_file = cliff.run_file;
    const WeatheringFiles wfiles(run_dir, spec.name);
    // By file name in run_dir (a run folder may have been moved or copied since).
    const fs::path prepared_file = run_dir / run_file.filename();
    const auto t0 = std::chrono::steady_clock::now();
    json lap = json::array();
    dem::Scene scene;
    dem::State before = dem::load_checkpoint(prepared_file, scene);
    // The components the step loop was compiled for, per phase: the preparation's stages
    // (consecutive stages with the same components in one line) and the weathering.
    {
      json comp = json::object();
      std::string last;
      std::size_t first = 0;
      for (std::size_t k = 0; k <= scene.stages.size(); ++k) {
        const std::string c = k < scene.stages.size() ? dem::describe(dem::step_components(dem::scene_for_stage(scene, k))) : "";
        if (k > 0 && (k == scene.stages.size() || c != last)) {
          const std::string names = scene.stages[first].name + (k - 1 > first ? " .. " + scene.stages[k - 1].name : "");
          comp["preparation: " + names] = last;
          first = k;
        }
        last = c;
      }
      comp["weathering"] = dem::describe(dem::step_components(dem::weathering_scene(scene)));
      report["scene"]["components"] = comp;
    }
    for (int k = 0; k < n_dem; ++k) {
      json& d = report["dem"]["failures"][static_cast<std::size_t>(k)];
      if (k > 0) before = wfiles.load(dem_failures[static_cast<std::size_t>(k - 1)]["rest_step"].get<std::uint64_t>(), scene);
      if (settings.la_on_dem_profile) {
        const DemBound b = bound_on_dem_profile(la_spec, before, settings.search);
        json r = {{"index", k + 1},
                  {"found", b.found},
                  {"message", b.message},
                  {"profile_points", b.profile_points},
                  {"evaluations", b.evaluations},
                  {"wall_time_s", b.seconds}};
        if (b.found) {
          r["c_over_gammaH"] = b.c_over_gammaH;
          r["L_over_H"] = b.L_over_H;
          r["mechanism"] = mechanism_json(b.mechanism, 1.0);  // already in units of H
          // The same LA at the ends of the calibration's phi band, as the pure LA's.
          if (!band.is_null()) {
            dem::CliffSpec lo = la_spec, hi = la_spec;
            lo.phi_deg = band["phi_ci_deg"][0].get<double>();
            hi.phi_deg = band["phi_ci_deg"][1].get<double>();
            const DemBound bl = bound_on_dem_profile(lo, before, settings.search);
            const DemBound bh = bound_on_dem_profile(hi, before, settings.search);
            if (bl.found && bh.found) {
              r["c_over_gammaH_phi_ci"] = {std::min(bl.c_over_gammaH, bh.c_over_gammaH),
                                           std::max(bl.c_over_gammaH, bh.c_over_gammaH)};
              r["L_over_H_phi_ci"] = {std::min(bl.L_over_H, bh.L_over_H), std::max(bl.L_over_H, bh.L_over_H)};
            }
          }
        }
        lap.push_back(r);
      }
      if (settings.spiral_fit) {
        const dem::State onset = wfiles.load(d["onset_step"].get<std::uint64_t>(), scene);
        const SpiralFit f = fit_log_spiral(spec, onset, std::tan(la_spec.phi_deg * std::numbers::pi / 180.0));
        d["spiral_fit"] = spiral_fit_json(f);
      }
    }
    if (settings.la_on_dem_profile) {
      report["la_on_dem_profile"] = {
          {"wall_time_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()},
          {"failures", lap}};
    }
  }
  report["pairs"] = pair_failures(report);
  return report;
}

json onset_figures(const RunSpec& run, const fs::path& run_dir, const fs::path& out, const json& report) {
  json figures = json::array();
  if (!report.contains("dem") || report["dem"]["failures"].empty()) return figures;
  const dem::CliffSpec spec = load_run_spec(run);
  const WeatheringFiles wfiles(run_dir, spec.name);
  const double tan_phi = std::tan(spec.phi_deg * std::numbers::pi / 180.0);
  dem::Scene scene;
  const json& d = report["dem"]["failures"];
  for (std::size_t k = 0; k < d.size(); ++k) {
    const dem::State onset = wfiles.load(d[k]["onset_step"].get<std::uint64_t>(), scene);
    // The LA spiral of this failure: on the DEM's own profile when that search found one.
    SpiralFields la{};
    std::string which = "no LA spiral";
    const json* lp = report.contains("la_on_dem_profile") && k < report["la_on_dem_profile"]["failures"].size()
                         ? &report["la_on_dem_profile"]["failures"][k]
                         : nullptr;
    const json* ls = k < report["la"]["failures"].size() ? &report["la"]["failures"][k] : nullptr;
    const json* m = lp && lp->value("found", false) ? &(*lp)["mechanism"] : ls ? &(*ls)["mechanism"] : nullptr;
    if (m) {
      la.centre_over_H = la::Vec2((*m)["centre_over_H"][0].get<double>(), (*m)["centre_over_H"][1].get<double>());
      la.r0_over_H = (*m)["r0_over_H"].get<double>();
      la.theta0_rad = (*m)["theta0_rad"].get<double>();
      la.thetah_rad = (*m)["thetah_rad"].get<double>();
      la.tan_phi = (*m)["tan_phi"].get<double>();
      which = lp && lp->value("found", false) ? "LA on the DEM profile" : "LA sequence";
    }
    const SpiralFit fit = fit_log_spiral(spec, onset, tan_phi);
    const std::string stem = "failure-" + std::to_string(k + 1) + "-spiral";
    const std::string title = "failure " + std::to_string(k + 1) + " onset: DEM velocities and bonds, " + which +
                              " spiral and the spiral fitted to the velocities";
    const FigureResult r = onset_spiral_figure(out, stem, title, spec, onset, la, fit);
    json e = {{"file", stem + ".png"}, {"svg", stem + ".svg"}, {"title", title}};
    if (!r.ok) e["note"] = r.message;
    figures.push_back(e);
  }
  return figures;
}

}  // namespace demla::compare
