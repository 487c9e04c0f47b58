// The cliff of figure 20 as a staged scene, and its read-outs (cliff.hpp). Public API only.
#include "demla/experiments/cliff.hpp"
#include "demla/experiments/cliff_events.hpp"
#include "demla/text/number.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <variant>

#include "demla/dem/generate.hpp"
#include "demla/dem/monitors.hpp"
#include "demla/dem/protocols.hpp"
#include "demla/dem/step.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/dem/stages.hpp"

namespace demla::dem {

namespace {

[[noreturn]] void fail(const std::string& field, const std::string& what) {
  throw std::invalid_argument("cliff field '" + field + "': " + what);
}

void in_open(const std::string& f, double v, double lo, double hi) {
  if (!(v > lo && v < hi)) fail(f, "value " + text::significant(v, 9) + " must be in (" + text::significant(lo, 9) + ", " + text::significant(hi, 9) + ")");
}
void positive(const std::string& f, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) fail(f, "value " + text::significant(v, 9) + " must be > 0 and finite");
}
void damping_range(const std::string& f, double v) {
  if (!(v >= 0.0 && v < 1.0)) fail(f, "value " + text::significant(v, 9) + " must be in [0, 1)");
}

}  // namespace

void validate(const CliffSpec& s) {
  positive("cliff.height_m", s.height_m);
  positive("cliff.unit_weight_kN_m3", s.unit_weight_N_per_m3);
  in_open("cliff.phi_deg", s.phi_deg, 0.0, 90.0);
  in_open("cliff.porosity", s.porosity, 0.0, 1.0);
  if (s.porosity < kExpansionPorosityMin) {
    fail("cliff.porosity", "value " + text::significant(s.porosity, 9) + " is below what the expansion reaches without crushing the "
                           "discs (they jam near 0.15-0.17 and pack denser only by overlap): allowed [" +
                           text::significant(kExpansionPorosityMin, 9) + ", 1)");
  }
  positive("cliff.lambda", s.lambda);
  positive("cliff.r_min_mm", s.r_min_m);
  positive("cliff.r_max_mm", s.r_max_m);
  if (s.r_max_m < s.r_min_m) fail("cliff.r_max_mm", "must be >= r_min");
  positive("cliff.stiffness_kN_per_m", s.k_N_per_m);
  positive("cliff.gravity_m_per_s2", s.gravity_m_per_s2);
  positive("cliff.front_over_H", s.front_over_H);
  positive("cliff.behind_over_H", s.behind_over_H);
  positive("cliff.foundation_over_H", s.foundation_over_H);
  positive("cliff.first_failure_c_over_gammaH", s.first_failure_c_over_gammaH);
  if (!(s.bond_cohesion_factor >= 0.0) || !std::isfinite(s.bond_cohesion_factor)) {
    fail("cliff.bond_cohesion_factor", "value " + text::significant(s.bond_cohesion_factor, 9) + " must be >= 0");
  }
  if (s.threads < 1 || s.threads > 1024) fail("threads", "value " + std::to_string(s.threads) + " must be in [1, 1024]");
  in_open("preparation.expansion_factor", s.expansion_factor, 0.0, 1.0);
  damping_range("preparation.expansion_damping", s.expansion_damping);
  in_open("preparation.expansion_stage_ratio", s.expansion_stage_ratio, 0.0, 1.0);
  in_open("preparation.expansion_final_ratio", s.expansion_final_ratio, 0.0, 1.0);
  if (s.expansion_max_steps_per_stage == 0) fail("preparation.expansion_max_steps_per_stage", "must be >= 1");
  damping_range("preparation.damping", s.damping);
  in_open("preparation.settle_ratio", s.settle_ratio, 0.0, 1.0);
  if (s.settle_max_steps == 0) fail("preparation.settle_max_steps", "must be >= 1");
  positive("preparation.withdraw_distance_over_r_max", s.withdraw_distance_over_r_max);
  if (!(s.withdraw_crossings >= 1.0) || !std::isfinite(s.withdraw_crossings)) {
    fail("preparation.withdraw_crossings", "value " + text::significant(s.withdraw_crossings, 9) + " must be >= 1");
  }
  in_open("preparation.rest_ratio", s.rest_ratio, 0.0, 1.0);
  if (s.rest_max_steps == 0) fail("preparation.rest_max_steps", "must be >= 1");
  in_open("preparation.time_step_safety", s.time_step_safety, 0.0, 1.0);
  if (s.max_particles < 1) fail("cliff.max_particles", "must be >= 1");
  // The resolution lambda: the cliff must be several discs high (a cliff of a few discs is no
  // continuum), and the disc count (1 - n) A / (mean disc area) within max_particles (a small
  // lambda would otherwise allocate ~lambda^-2 discs: 3e8 at lambda = 1).
  const LambdaRange range = accepted_lambda_range(s);
  if (s.lambda > range.max) {
    fail("cliff.lambda", "value " + text::significant(s.lambda, 9) + " makes the largest disc radius " + text::significant(s.lambda * s.r_max_m, 9) +
                             " m: the cliff must be at least 10 r_max high (lambda <= " + text::significant(range.max, 9) + ")");
  }
  if (s.lambda < range.min) {
    fail("cliff.lambda", "value " + text::significant(s.lambda, 9) + " gives about " + text::significant(std::round(cliff_disc_count_estimate(s)), 9) +
                             " discs, above cliff.max_particles = " + std::to_string(s.max_particles) + " (lambda >= " +
                             text::significant(range.min, 9) + ")");
  }
  validate(s.weathering);
  if (s.policy == WeatheringPolicy::fronts) validate_fronts(s.fronts);
}

double cliff_disc_count_estimate(const CliffSpec& s) {
  const double a = s.lambda * s.r_min_m, b = s.lambda * s.r_max_m, H = s.height_m;
  const double area = (s.front_over_H + s.behind_over_H) * H * s.foundation_over_H * H + s.behind_over_H * H * H;
  return (1.0 - s.porosity) * area / (std::numbers::pi * (a * a + a * b + b * b) / 3.0);
}

LambdaRange accepted_lambda_range(const CliffSpec& s) {
  // The count goes as lambda^-2: the smallest lambda holds max_particles discs.
  const double count = cliff_disc_count_estimate(s);
  return {s.lambda * std::sqrt(count / static_cast<double>(s.max_particles)), s.height_m / (10.0 * s.r_max_m)};
}

void validate(const SuccessiveSpec& w) {
  const WeatheringSpec& ws = w.weathering;
  if (!(ws.step_fraction > 0.0 && ws.step_fraction < 1.0)) fail("weathering.step_fraction", "must be in (0, 1)");
  if (!(ws.settle_crossings > 0.0) || !std::isfinite(ws.settle_crossings)) {
    fail("weathering.settle_crossings", "must be > 0 and finite");
  }
  if (!(ws.onset_ke_ratio > 0.0) || !std::isfinite(ws.onset_ke_ratio)) {
    fail("weathering.onset_ke_ratio", "must be > 0 and finite");
  }
  if (!(ws.tolerance_rel > 0.0 && ws.tolerance_rel < 1.0)) fail("weathering.tolerance_rel", "must be in (0, 1)");
  if (ws.max_steps < 1) fail("weathering.max_steps", "must be >= 1");
  if (w.failures < 1) fail("weathering.failures", "must be >= 1");
  if (!(w.erosion_distance_over_r_max > 0.0) || !std::isfinite(w.erosion_distance_over_r_max)) {
    fail("weathering.erosion_distance_over_r_max", "must be > 0 and finite");
  }
  if (!(w.erosion_min_distance_over_H >= 0.0) || !std::isfinite(w.erosion_min_distance_over_H)) {
    fail("weathering.erosion_min_distance_over_H", "must be >= 0 and finite");
  }
  if (!(w.rest_ke_fraction > 0.0 && w.rest_ke_fraction <= 1.0)) fail("weathering.rest_ke_fraction", "must be in (0, 1]");
  if (!(w.rest_window_crossings > 0.0) || !std::isfinite(w.rest_window_crossings)) {
    fail("weathering.rest_window_crossings", "must be > 0 and finite");
  }
  if (!(w.rest_move_over_r_max > 0.0) || !std::isfinite(w.rest_move_over_r_max)) {
    fail("weathering.rest_move_over_r_max", "must be > 0 and finite");
  }
  if (!(w.rest_damping >= 0.0 && w.rest_damping < 1.0)) fail("weathering.rest_damping", "must be in [0, 1)");
  if (!(w.max_quiet_crossings > 0.0) || !std::isfinite(w.max_quiet_crossings)) {
    fail("weathering.max_quiet_crossings", "must be > 0 and finite");
  }
  if (!(w.min_c_over_gammaH >= 0.0) || !std::isfinite(w.min_c_over_gammaH)) {
    fail("weathering.min_c_over_gammaH", "must be >= 0 and finite");
  }
  if (!(w.crest_move_over_r_max > 0.0) || !std::isfinite(w.crest_move_over_r_max)) {
    fail("weathering.crest_move_over_r_max", "must be > 0 and finite");
  }
  if (!(w.min_failure_area_over_H2 >= 0.0 && w.min_failure_area_over_H2 < 1.0)) {
    fail("weathering.min_failure_area_over_H2", "must be in [0, 1)");
  }
  if (!(w.max_remnant_fraction >= 0.0 && w.max_remnant_fraction <= 1.0)) {
    fail("weathering.max_remnant_fraction", "must be in [0, 1]");
  }
  if (!(w.min_follow_crossings >= 0.0 && w.max_follow_crossings > w.min_follow_crossings) ||
      !std::isfinite(w.max_follow_crossings)) {
    fail("weathering.max_follow_crossings", "must be > min_follow_crossings >= 0 and finite");
  }
}

// ---- The cliff file ------------------------------------------------------------------------

// An override "KEY=VALUE" as the entry the file would have held (line 0: not from the file):
// an integer, a number, true / false, or else a string (quotes optional).
TomlEntry override_entry(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw SceneFileError("--set", text, 0, 0, "must be KEY=VALUE (e.g. weathering.tolerance_rel=0.005)");
  }
  TomlEntry e;
  e.key = text.substr(0, eq);
  std::string v = text.substr(eq + 1);
  char* end = nullptr;
  const long long i = std::strtoll(v.c_str(), &end, 10);
  if (!v.empty() && end && *end == '\0') {
    e.value = static_cast<std::int64_t>(i);
    return e;
  }
  const double d = std::strtod(v.c_str(), &end);
  if (!v.empty() && end && *end == '\0') {
    e.value = d;
  } else if (v == "true" || v == "false") {
    e.value = v == "true";
  } else {
    if (v.size() >= 2 && v.front() == '"' && v.back() == '"') v = v.substr(1, v.size() - 2);
    e.value = v;
  }
  return e;
}

// Why `key` is not a key of a cliff file, with the names it may have meant: a key of a table
// that is not one is in an unknown table ([weatherin]); else the nearest keys; else, near
// none, the keys of its own table (or the top-level keys and the tables).
namespace {
template <class Keys>
std::string unknown_key_reason(const std::string& key, const Keys& keys) {
  std::vector<std::string> names, tables, top;
  for (const auto& [k, v] : keys) {
    names.push_back(k);
    const auto dot = k.find('.');
    if (dot == std::string::npos) top.push_back(k);
    else if (std::find(tables.begin(), tables.end(), k.substr(0, dot)) == tables.end()) tables.push_back(k.substr(0, dot));
  }
  std::string table_list;
  for (const std::string& t : tables) table_list += (table_list.empty() ? "" : ", ") + t;
  const auto dot = key.find('.');
  const std::string table = dot == std::string::npos ? std::string() : key.substr(0, dot);
  if (!table.empty() && std::find(tables.begin(), tables.end(), table) == tables.end()) {
    const auto near = nearest_names(table, tables);
    return "unknown table [" + table + "]" + (near.empty() ? " (tables: " + table_list + ")" : "; " + did_you_mean(near, "[", "]"));
  }
  if (const auto near = nearest_names(key, names); !near.empty()) return "unknown key; " + did_you_mean(near);
  if (table.empty()) {
    std::string list;
    for (const std::string& k : top) list += (list.empty() ? "" : ", ") + k;
    return "unknown key (top-level keys: " + list + "; tables: " + table_list + ")";
  }
  std::string list;
  for (const std::string& k : names)
    if (k.rfind(table + ".", 0) == 0) list += (list.empty() ? "" : ", ") + k.substr(table.size() + 1);
  return "unknown key (keys of [" + table + "]: " + list + ")";
}
}  // namespace

CliffSpec load_cliff_spec(const std::filesystem::path& path, const std::vector<std::string>& overrides) {
  std::vector<TomlEntry> entries = read_toml_entries(path);
  // Overrides replace the file's entry of the same key (or add one); they are read, checked
  // and named like the file's own keys (as "--set KEY=VALUE").
  for (const std::string& o : overrides) {
    TomlEntry e = override_entry(o);
    auto it = std::find_if(entries.begin(), entries.end(), [&](const TomlEntry& x) { return x.key == e.key; });
    if (it != entries.end()) {
      *it = e;
    } else {
      entries.push_back(e);
    }
  }
  const std::string file = path.string();
  CliffSpec s;
  double fronts_delta_x_m = 0.0, fronts_delta_y_m = 0.0;  // instead of fronts.vD_per_yr (0: not given)
  std::string calibration = "auto";
  const TomlEntry* calibration_entry = nullptr;
  auto error = [&](const TomlEntry& e, const std::string& reason) -> SceneFileError {
    if (e.line == 0) return SceneFileError("--set", e.key, 0, 0, reason);
    return SceneFileError(file, e.key, e.line, e.column, reason);
  };
  auto number = [&](const TomlEntry& e) {
    if (const double* d = std::get_if<double>(&e.value)) return *d;
    if (const std::int64_t* i = std::get_if<std::int64_t>(&e.value)) return static_cast<double>(*i);
    throw error(e, "must be a number");
  };
  auto count = [&](const TomlEntry& e) -> std::uint64_t {
    const std::int64_t* i = std::get_if<std::int64_t>(&e.value);
    if (!i || *i < 0) throw error(e, "must be an integer >= 0");
    return static_cast<std::uint64_t>(*i);
  };
  // Every key: its field and a scale to SI.
  using Setter = std::function<void(const TomlEntry&)>;
  auto dbl = [&](double& field, double scale = 1.0) -> Setter {
    return [&field, scale, &number](const TomlEntry& e) { field = number(e) * scale; };
  };
  auto u64 = [&](std::uint64_t& field) -> Setter { return [&field, &count](const TomlEntry& e) { field = count(e); }; };
  const std::map<std::string, Setter> keys = {
      {"name", [&](const TomlEntry& e) {
         const std::string* v = std::get_if<std::string>(&e.value);
         if (!v) throw error(e, "must be a string");
         s.name = *v;
       }},
      {"threads", [&](const TomlEntry& e) { s.threads = static_cast<int>(std::min<std::uint64_t>(count(e), 1u << 20)); }},
      {"cliff.height_m", dbl(s.height_m)},
      {"cliff.unit_weight_kN_m3", dbl(s.unit_weight_N_per_m3, 1e3)},
      {"cliff.phi_deg", dbl(s.phi_deg)},
      {"cliff.porosity", dbl(s.porosity)},
      {"cliff.lambda", dbl(s.lambda)},
      {"cliff.r_min_mm", dbl(s.r_min_m, 1e-3)},
      {"cliff.r_max_mm", dbl(s.r_max_m, 1e-3)},
      {"cliff.stiffness_kN_per_m", dbl(s.k_N_per_m, 1e3)},
      {"cliff.gravity_m_per_s2", dbl(s.gravity_m_per_s2)},
      {"cliff.front_over_H", dbl(s.front_over_H)},
      {"cliff.behind_over_H", dbl(s.behind_over_H)},
      {"cliff.foundation_over_H", dbl(s.foundation_over_H)},
      {"cliff.first_failure_c_over_gammaH", dbl(s.first_failure_c_over_gammaH)},
      {"cliff.bond_cohesion_factor", dbl(s.bond_cohesion_factor)},
      {"cliff.seed", u64(s.seed)},
      {"cliff.max_particles", u64(s.max_particles)},
      {"cliff.calibration", [&](const TomlEntry& e) {
         const std::string* v = std::get_if<std::string>(&e.value);
         if (!v) throw error(e, "must be a string: \"paper\", \"auto\" or a calibration file");
         calibration = *v;
         calibration_entry = &e;
       }},
      {"preparation.expansion_factor", dbl(s.expansion_factor)},
      {"preparation.expansion_damping", dbl(s.expansion_damping)},
      {"preparation.expansion_stage_ratio", dbl(s.expansion_stage_ratio)},
      {"preparation.expansion_final_ratio", dbl(s.expansion_final_ratio)},
      {"preparation.expansion_max_steps_per_stage", u64(s.expansion_max_steps_per_stage)},
      {"preparation.damping", dbl(s.damping)},
      {"preparation.settle_ratio", dbl(s.settle_ratio)},
      {"preparation.settle_max_steps", u64(s.settle_max_steps)},
      {"preparation.withdraw_distance_over_r_max", dbl(s.withdraw_distance_over_r_max)},
      {"preparation.withdraw_crossings", dbl(s.withdraw_crossings)},
      {"preparation.rest_ratio", dbl(s.rest_ratio)},
      {"preparation.rest_max_steps", u64(s.rest_max_steps)},
      {"preparation.time_step_safety", dbl(s.time_step_safety)},
      {"output.series_every_steps", u64(s.series_every_steps)},
      {"output.snapshot_every_steps", u64(s.snapshot_every_steps)},
      {"output.checkpoint_every_steps", u64(s.checkpoint_every_steps)},
      {"weathering.step_fraction", dbl(s.weathering.weathering.step_fraction)},
      {"weathering.settle_crossings", dbl(s.weathering.weathering.settle_crossings)},
      {"weathering.onset_ke_ratio", dbl(s.weathering.weathering.onset_ke_ratio)},
      {"weathering.tolerance_rel", dbl(s.weathering.weathering.tolerance_rel)},
      {"weathering.max_steps", [&](const TomlEntry& e) {
         s.weathering.weathering.max_steps = static_cast<std::uint32_t>(std::min<std::uint64_t>(count(e), 1u << 30));
       }},
      {"weathering.failures", [&](const TomlEntry& e) {
         s.weathering.failures = static_cast<std::uint32_t>(std::min<std::uint64_t>(count(e), 1u << 30));
       }},
      {"weathering.erosion", [&](const TomlEntry& e) {
         const std::string* v = std::get_if<std::string>(&e.value);
         if (!v || (*v != "strong" && *v != "none")) throw error(e, "must be \"strong\" or \"none\"");
         s.weathering.erosion = *v == "none" ? Erosion::none : Erosion::strong;
       }},
      {"weathering.erosion_distance_over_r_max", dbl(s.weathering.erosion_distance_over_r_max)},
      {"weathering.erosion_min_distance_over_H", dbl(s.weathering.erosion_min_distance_over_H)},
      {"weathering.onset_energy", [&](const TomlEntry& e) {
         const std::string* v = std::get_if<std::string>(&e.value);
         if (!v || (*v != "all" && *v != "bonded")) throw error(e, "must be \"all\" or \"bonded\"");
         s.weathering.weathering.onset_bonded_only = *v == "bonded";
       }},
      {"weathering.rest_ke_fraction", dbl(s.weathering.rest_ke_fraction)},
      {"weathering.min_follow_crossings", dbl(s.weathering.min_follow_crossings)},
      {"weathering.max_follow_crossings", dbl(s.weathering.max_follow_crossings)},
      {"weathering.rest_window_crossings", dbl(s.weathering.rest_window_crossings)},
      {"weathering.rest_move_over_r_max", dbl(s.weathering.rest_move_over_r_max)},
      {"weathering.rest_damping", dbl(s.weathering.rest_damping)},
      {"weathering.max_quiet_crossings", dbl(s.weathering.max_quiet_crossings)},
      {"weathering.min_c_over_gammaH", dbl(s.weathering.min_c_over_gammaH)},
      {"weathering.crest_move_over_r_max", dbl(s.weathering.crest_move_over_r_max)},
      {"weathering.min_failure_area_over_H2", dbl(s.weathering.min_failure_area_over_H2)},
      {"weathering.max_remnant_fraction", dbl(s.weathering.max_remnant_fraction)},
      {"weathering.policy", [&](const TomlEntry& e) {
         const std::string* v = std::get_if<std::string>(&e.value);
         if (!v || (*v != "uniform" && *v != "fronts")) throw error(e, "must be \"uniform\" or \"fronts\"");
         s.policy = *v == "fronts" ? WeatheringPolicy::fronts : WeatheringPolicy::uniform;
       }},
      // The weathering fronts (weathering_fronts.hpp): the LA's fronts_* scene keys.
      {"fronts.c_ini_kPa", dbl(s.fronts.c_ini_Pa, 1e3)},
      {"fronts.vx_m_per_yr", dbl(s.fronts.vx_m_per_yr)},
      {"fronts.vy_m_per_yr", dbl(s.fronts.vy_m_per_yr)},
      {"fronts.vD_per_yr", dbl(s.fronts.vD_per_yr)},
      {"fronts.delta_x_m", dbl(fronts_delta_x_m)},
      {"fronts.delta_y_m", dbl(fronts_delta_y_m)},
      {"fronts.time_scale_C", dbl(s.fronts.time_scale_C)},
      {"fronts.update_every_steps", u64(s.fronts.update_every_steps)},
      {"fronts.max_years", dbl(s.fronts.max_years)},
      {"fronts.max_events", [&](const TomlEntry& e) {
         s.fronts.max_events = static_cast<std::uint32_t>(std::min<std::uint64_t>(count(e), 1u << 30));
       }},
      {"fronts.series_every_years", dbl(s.fronts.series_every_years)},
      {"fronts.wedge_min_area_over_H2", dbl(s.fronts.wedge_min_area_over_H2)},
  };
  std::map<std::string, const TomlEntry*> seen;
  for (const TomlEntry& e : entries) {
    auto it = keys.find(e.key);
    if (it == keys.end()) throw error(e, unknown_key_reason(e.key, keys));
    if (seen.count(e.key)) throw error(e, "given twice");
    seen[e.key] = &e;
    it->second(e);
  }
  // The fronts' ramp width instead of the damage rate: vD = v / delta (eq. 7).
  {
    auto entry = [&](const char* k) { return seen.count(k) ? seen[k] : nullptr; };
    const TomlEntry* vD = entry("fronts.vD_per_yr");
    const TomlEntry* dx = entry("fronts.delta_x_m");
    const TomlEntry* dy = entry("fronts.delta_y_m");
    if (dx && dy) throw error(*dy, "give one of fronts.vD_per_yr, fronts.delta_x_m, fronts.delta_y_m (each sets vD)");
    if ((dx || dy) && vD) throw error(dx ? *dx : *dy, "give one of fronts.vD_per_yr, fronts.delta_x_m, fronts.delta_y_m (each sets vD)");
    if (dx || dy) {
      const double delta = dx ? fronts_delta_x_m : fronts_delta_y_m;
      const double v = dx ? s.fronts.vx_m_per_yr : s.fronts.vy_m_per_yr;
      if (!(delta > 0.0) || !std::isfinite(delta)) throw error(dx ? *dx : *dy, "must be > 0 and finite");
      if (!(v > 0.0)) throw error(dx ? *dx : *dy, std::string("needs fronts.") + (dx ? "vx" : "vy") + "_m_per_yr > 0 (vD = v / delta)");
      s.fronts.vD_per_yr = v / delta;
    }
    bool any_fronts = false;
    for (const auto& [k, e] : seen) any_fronts = any_fronts || k.rfind("fronts.", 0) == 0;
    if (any_fronts && s.policy != WeatheringPolicy::fronts) {
      const auto it = std::find_if(seen.begin(), seen.end(), [](const auto& kv) { return kv.first.rfind("fronts.", 0) == 0; });
      throw error(*it->second, "a [fronts] table needs weathering.policy = \"fronts\"");
    }
  }
  // Checks of the values, named by the file's key.
  try {
    validate(s);
  } catch (const std::invalid_argument& ex) {
    std::string msg = ex.what();
    std::string key;
    const auto a = msg.find('\''), b = msg.find('\'', a + 1);
    if (a != std::string::npos && b != std::string::npos) key = msg.substr(a + 1, b - a - 1);
    const TomlEntry* e = seen.count(key) ? seen[key] : nullptr;
    if (e && e->line == 0) throw SceneFileError("--set", key, 0, 0, msg);
    throw SceneFileError(file, key, e ? e->line : 0, e ? e->column : 0, msg);
  }
  // The calibration: the paper's laws, or a calibration file (calibration.hpp text form).
  const std::filesystem::path dir = path.parent_path();
  std::filesystem::path cal_path;
  if (calibration == "auto") {
    // The project's calibration, wherever the file lives.
    cal_path = project_calibration_file();
    if (cal_path.empty()) {
      std::string looked;
      for (const auto& d : project_data_dir_candidates()) looked += (looked.empty() ? "" : ", ") + d.string();
      throw SceneFileError(file, "cliff.calibration", calibration_entry ? calibration_entry->line : 0,
                           calibration_entry ? calibration_entry->column : 0,
                           "the project's calibration (calibration/demla.txt) is in none of " + looked +
                               "; set DEMLA_DATA_DIR to demla's data folder, or name a calibration file (or \"paper\")");
    }
  } else if (calibration != "paper") {
    cal_path = std::filesystem::path(calibration).is_absolute() ? std::filesystem::path(calibration) : dir / calibration;
    if (!std::filesystem::exists(cal_path)) {
      throw SceneFileError(file, "cliff.calibration", calibration_entry->line, calibration_entry->column,
                           "no calibration file " + cal_path.string());
    }
  }
  if (!cal_path.empty()) {
    std::ifstream in(cal_path);
    std::stringstream text;
    text << in.rdbuf();
    try {
      s.calibration = calibration::from_text(text.str());
    } catch (const std::invalid_argument& ex) {
      throw SceneFileError(file, "cliff.calibration", calibration_entry ? calibration_entry->line : 0,
                           calibration_entry ? calibration_entry->column : 0,
                           cal_path.string() + ": " + ex.what());
    }
    s.calibration_source = cal_path.lexically_normal().string();
  }
  return s;
}

// ---- What the spec implies -----------------------------------------------------------------

CliffDerived derive(const CliffSpec& s) {
  validate(s);
  CliffDerived d;
  const double H = s.height_m;
  d.x_face_m = s.front_over_H * H;
  d.width_m = d.x_face_m + s.behind_over_H * H;
  d.y_ground_m = s.foundation_over_H * H;
  d.y_top_m = d.y_ground_m + H;
  d.domain_area_m2 = d.width_m * d.y_ground_m + s.behind_over_H * H * H;
  d.density_kg_per_m3 = s.unit_weight_N_per_m3 / (s.gravity_m_per_s2 * (1.0 - s.porosity));
  d.r_min_m = s.lambda * s.r_min_m;
  d.r_max_m = s.lambda * s.r_max_m;
  d.first_failure_cohesion_Pa = s.first_failure_c_over_gammaH * s.unit_weight_N_per_m3 * H;
  const calibration::MicroParameters m =
      calibration::micro_from_macro(s.calibration, s.phi_deg, d.first_failure_cohesion_Pa, s.lambda);
  if (m.status != calibration::MapStatus::ok) {
    fail("cliff.calibration", "the calibration (" + s.calibration_source + ") cannot map phi = " + text::significant(s.phi_deg, 9) +
                                  " deg, c = " + text::significant(d.first_failure_cohesion_Pa, 9) + " Pa: " + to_string(m.status) +
                                  ": " + m.message);
  }
  d.tan_phi_mu = m.tan_phi_mu;
  d.phi_mu_deg = m.phi_mu_deg;
  d.first_failure_c_mu_N_per_m = m.c_mu_N_per_m;
  d.bond_c_mu_N_per_m = s.bond_cohesion_factor * m.c_mu_N_per_m;
  d.wave_speed_m_per_s = 2.0 * std::sqrt(s.k_N_per_m / (std::numbers::pi * d.density_kg_per_m3));
  const double distance = s.withdraw_distance_over_r_max * d.r_max_m;
  d.withdraw_time_s = s.withdraw_crossings * H / d.wave_speed_m_per_s;
  d.withdraw_speed_m_per_s = distance / d.withdraw_time_s;
  d.clear_distance_face_m = H + 2.0 * d.r_max_m;
  d.clear_distance_front_ground_m = d.x_face_m + 2.0 * d.r_max_m;
  d.expansion_stages = std::max<std::uint32_t>(
      1, static_cast<std::uint32_t>(std::ceil(std::log(1.0 / s.expansion_factor) / std::log(1.02) - 1e-9)));
  d.expansion_growth = std::pow(1.0 / s.expansion_factor, 1.0 / d.expansion_stages);
  return d;
}

// ---- The staged scene ----------------------------------------------------------------------

namespace {

Wall wall(const char* name, Vec2 p0, Vec2 p1) {
  Wall w;
  w.name = name;
  w.p0_m = p0;
  w.p1_m = p1;
  w.particles_on_left = true;
  return w;
}

Stage equilibrium_stage(std::string name, double ratio, std::uint64_t max_steps, bool cap_hands_on) {
  Stage st;
  st.name = std::move(name);
  st.until.equilibrium = Equilibrium{EquilibriumCriterion::unbalanced_force_ratio, ratio};
  // A cap that hands on to the next stage is `steps`; one that stops the run is max_steps.
  if (cap_hands_on) {
    st.until.steps = max_steps;
  } else {
    st.until.max_steps = max_steps;
  }
  st.until.check_every_steps = 50;
  return st;
}

}  // namespace

Scene cliff_scene(const CliffSpec& spec) {
  const CliffDerived d = derive(spec);
  Scene sc;
  sc.name = spec.name;
  sc.threads = spec.threads;
  sc.material.density_kg_per_m3 = d.density_kg_per_m3;
  sc.material.k_normal_N_per_m = spec.k_N_per_m;
  sc.material.k_shear_N_per_m = spec.k_N_per_m;
  sc.material.tan_phi_mu = 0.0;  // friction 0 while growing (paper, 2.1)
  sc.bonds = Bonds{BondModel::DF, d.bond_c_mu_N_per_m, false};
  sc.damping = LocalDamping{spec.expansion_damping};
  if (spec.expansion_damping == 0.0) sc.damping.reset();
  sc.time_step.safety = spec.time_step_safety;
  const double W = d.width_m, F = d.y_ground_m, T = d.y_top_m, xf = d.x_face_m;
  sc.walls = {wall("foundation", {0.0, 0.0}, {W, 0.0}), wall("back", {W, 0.0}, {W, T}),
              wall("top", {W, T}, {xf, T}),           wall("face", {xf, T}, {xf, F}),
              wall("front_ground", {xf, F}, {0.0, F}), wall("left", {0.0, T}, {0.0, 0.0})};

  // The discs: placed without overlap at expansion_factor times their radii in the
  // foundation rectangle and the cliff rectangle, each at the target solid fraction.
  auto place = [&](Box box, std::uint64_t seed) {
    Generation g;
    g.box = box;
    g.r_min_m = d.r_min_m;
    g.r_max_m = d.r_max_m;
    g.seed = seed;
    g.porosity = spec.porosity;
    g.method = GenerationMethod::expansion;
    g.expansion_factor = spec.expansion_factor;
    return place_discs(g);
  };
  const Discs lower = place(Box{0.0, 0.0, W, F}, spec.seed);
  const Discs upper = place(Box{xf, F, W, T}, spec.seed + 0x9E3779B97F4A7C15ull);
  for (const Discs* part : {&lower, &upper}) {
    sc.particles.x_m.insert(sc.particles.x_m.end(), part->x_m.begin(), part->x_m.end());
    sc.particles.y_m.insert(sc.particles.y_m.end(), part->y_m.begin(), part->y_m.end());
    sc.particles.radius_m.insert(sc.particles.radius_m.end(), part->radius_m.begin(), part->radius_m.end());
  }

  sc.output.snapshot_fields = {"x_m",          "y_m",        "radius_m",    "id",
                               "vx_m_per_s",   "vy_m_per_s", "bonds_broken", "contact_ij",
                               "contact_bond"};
  sc.output.series_every_steps = spec.series_every_steps;
  sc.output.snapshot_every_steps = spec.snapshot_every_steps;
  sc.output.checkpoint_every_steps = spec.checkpoint_every_steps;

  // The stages (docs/design.md, "The cliff as built").
  const std::uint32_t N = d.expansion_stages;
  for (std::uint32_t k = 1; k <= N; ++k) {
    Stage st = equilibrium_stage("expand " + std::to_string(k) + "/" + std::to_string(N), spec.expansion_stage_ratio,
                                 spec.expansion_max_steps_per_stage, true);
    st.actions.scale_radii = d.expansion_growth;
    sc.stages.push_back(std::move(st));
  }
  sc.stages.push_back(equilibrium_stage("expanded", spec.expansion_final_ratio, spec.expansion_max_steps_per_stage, true));
  {
    Stage st = equilibrium_stage("gravity", spec.settle_ratio, spec.settle_max_steps, false);
    st.actions.gravity_m_per_s2 = Vec2{0.0, -spec.gravity_m_per_s2};
    st.actions.tan_phi_mu = d.tan_phi_mu;
    st.actions.damping_alpha = spec.damping;
    sc.stages.push_back(std::move(st));
  }
  {
    Stage st;
    st.name = "bond";
    st.actions.bond = d.bond_c_mu_N_per_m > 0.0;
    st.until.steps = 100;
    sc.stages.push_back(std::move(st));
  }
  {
    Stage st;
    st.name = "withdraw";
    const double v = d.withdraw_speed_m_per_s / std::numbers::sqrt2;
    for (std::size_t w : {std::size_t{kCliffFace}, std::size_t{kCliffFrontGround}}) {
      StageWallAction a;
      a.wall = static_cast<std::uint32_t>(w);
      a.motion = WallMotion::velocity;
      a.velocity_m_per_s = Vec2{-v, v};
      st.actions.walls.push_back(a);
    }
    st.until.time_s = d.withdraw_time_s;
    sc.stages.push_back(std::move(st));
  }
  {
    // Out of the way, each sliding along its own line (frictionless: it pushes nothing):
    // the face up past the cliff top, the front ground left past the left wall.
    Stage st;
    st.name = "clear";
    StageWallAction face;
    face.wall = kCliffFace;
    face.motion = WallMotion::velocity;
    face.velocity_m_per_s = Vec2{0.0, d.clear_distance_face_m / d.withdraw_time_s};
    StageWallAction ground;
    ground.wall = kCliffFrontGround;
    ground.motion = WallMotion::velocity;
    ground.velocity_m_per_s = Vec2{-d.clear_distance_front_ground_m / d.withdraw_time_s, 0.0};
    st.actions.walls = {face, ground};
    st.until.time_s = d.withdraw_time_s;
    sc.stages.push_back(std::move(st));
  }
  {
    Stage st = equilibrium_stage("rest", spec.rest_ratio, spec.rest_max_steps, false);
    for (std::size_t w : {std::size_t{kCliffFace}, std::size_t{kCliffFrontGround}}) {
      StageWallAction a;
      a.wall = static_cast<std::uint32_t>(w);
      a.motion = WallMotion::fixed;
      st.actions.walls.push_back(a);
    }
    sc.stages.push_back(std::move(st));
  }
  validate(sc);
  return sc;
}

std::size_t cliff_stage(const Scene& scene, const std::string& name) {
  for (std::size_t k = 0; k < scene.stages.size(); ++k) {
    if (scene.stages[k].name == name) return k;
  }
  throw std::out_of_range("cliff scene has no stage '" + name + "'");
}

// ---- Read-outs -----------------------------------------------------------------------------

double cliff_porosity(const CliffSpec& spec, const State& state) {
  const CliffDerived d = derive(spec);
  double a = 0.0;
  for (double r : state.particles.radius_m) a += std::numbers::pi * r * r;
  return 1.0 - a / d.domain_area_m2;
}

double solid_fraction_in_box(const State& state, const Box& b, double h) {
  const ParticleStore& P = state.particles;
  const std::size_t nx = static_cast<std::size_t>(std::floor((b.x_max_m - b.x_min_m) / h));
  const std::size_t ny = static_cast<std::size_t>(std::floor((b.y_max_m - b.y_min_m) / h));
  if (nx == 0 || ny == 0) return 0.0;
  std::vector<std::uint8_t> hit(nx * ny, 0);
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    const double r = P.radius_m[p], x = P.x_m[p], y = P.y_m[p];
    // Grid points (i + 1/2) h from the window's corner within the disc's bounding box.
    const double i0 = std::ceil((x - r - b.x_min_m) / h - 0.5), i1 = std::floor((x + r - b.x_min_m) / h - 0.5);
    const double j0 = std::ceil((y - r - b.y_min_m) / h - 0.5), j1 = std::floor((y + r - b.y_min_m) / h - 0.5);
    for (double j = std::max(0.0, j0); j <= std::min(double(ny) - 1, j1); ++j) {
      const double py = b.y_min_m + (j + 0.5) * h;
      for (double i = std::max(0.0, i0); i <= std::min(double(nx) - 1, i1); ++i) {
        const double px = b.x_min_m + (i + 0.5) * h;
        if ((px - x) * (px - x) + (py - y) * (py - y) <= r * r) hit[std::size_t(j) * nx + std::size_t(i)] = 1;
      }
    }
  }
  std::size_t in = 0;
  for (std::uint8_t v : hit) in += v;
  return double(in) / double(hit.size());
}

namespace {

// Highest disc top (y + r) per strip of width `strip` over [x0, x1] (NaN: no disc centred in it).
std::vector<double> strip_tops(const State& s, double x0, double x1, double strip) {
  const std::size_t n = std::max<std::size_t>(1, static_cast<std::size_t>(std::floor((x1 - x0) / strip)));
  const double w = (x1 - x0) / double(n);
  std::vector<double> top(n, std::numeric_limits<double>::quiet_NaN());
  const ParticleStore& P = s.particles;
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    if (P.x_m[p] < x0 || P.x_m[p] >= x1) continue;
    const std::size_t k = std::min(n - 1, static_cast<std::size_t>((P.x_m[p] - x0) / w));
    const double t = P.y_m[p] + P.radius_m[p];
    if (!(top[k] >= t)) top[k] = t;
  }
  return top;
}

}  // namespace

double surface_height_m(const State& state, double x0, double x1, double strip) {
  double sum = 0.0;
  std::size_t n = 0;
  for (double t : strip_tops(state, x0, x1, strip)) {
    if (std::isnan(t)) continue;
    sum += t;
    ++n;
  }
  return n > 0 ? sum / double(n) : std::numeric_limits<double>::quiet_NaN();
}

GeostaticCheck geostatic_check(const CliffSpec& spec, const State& s, std::size_t nbands) {
  const CliffDerived d = derive(spec);
  GeostaticCheck g;
  g.x_min_m = d.x_face_m + spec.height_m;
  g.x_max_m = d.width_m - 2.0 * d.r_max_m;
  g.surface_y_m = surface_height_m(s, g.x_min_m, g.x_max_m, 2.0 * d.r_max_m);
  const double y0 = 2.0 * d.r_max_m, y1 = g.surface_y_m - 2.0 * d.r_max_m;
  if (nbands == 0 || !(y1 > y0)) return g;
  const double h = (y1 - y0) / double(nbands);
  std::vector<double> syy(nbands, 0.0), sxx(nbands, 0.0);
  std::vector<std::uint32_t> discs(nbands, 0);
  const ParticleStore& P = s.particles;
  auto band_of = [&](std::uint32_t p) -> std::ptrdiff_t {
    if (P.x_m[p] < g.x_min_m || P.x_m[p] >= g.x_max_m || P.y_m[p] < y0 || P.y_m[p] >= y1) return -1;
    return std::min<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(nbands) - 1,
                                    static_cast<std::ptrdiff_t>((P.y_m[p] - y0) / h));
  };
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    const std::ptrdiff_t b = band_of(p);
    if (b >= 0) ++discs[std::size_t(b)];
  }
  const ContactStore& C = s.contacts;
  for (std::uint32_t c = 0; c < C.size(); ++c) {
    const std::uint32_t i = C.i[c], j = C.j[c];
    const double fx = C.fx_N[c], fy = C.fy_N[c];  // force on j
    if (fx == 0.0 && fy == 0.0) continue;
    const double dx = P.x_m[j] - P.x_m[i], dy = P.y_m[j] - P.y_m[i];
    const double dist = std::hypot(dx, dy);
    if (!(dist > 0.0)) continue;
    const double nx = dx / dist, ny = dy / dist;
    const double overlap = P.radius_m[i] + P.radius_m[j] - dist;
    // Disc i's share: l_i n (x) f_j; disc j's: l_j n (x) f_j (cliff.hpp).
    for (const auto& [p, l] : {std::pair{i, P.radius_m[i] - 0.5 * overlap}, std::pair{j, P.radius_m[j] - 0.5 * overlap}}) {
      const std::ptrdiff_t b = band_of(p);
      if (b < 0) continue;
      syy[std::size_t(b)] += l * ny * fy;
      sxx[std::size_t(b)] += l * nx * fx;
    }
  }
  const double area = (g.x_max_m - g.x_min_m) * h;
  double k0 = 0.0;
  for (std::size_t b = 0; b < nbands; ++b) {
    GeostaticBand band;
    band.y_mid_m = y0 + (double(b) + 0.5) * h;
    band.depth_m = g.surface_y_m - band.y_mid_m;
    band.sigma_v_Pa = syy[b] / area;
    band.sigma_h_Pa = sxx[b] / area;
    band.gamma_z_Pa = spec.unit_weight_N_per_m3 * band.depth_m;
    band.rel_error = (band.sigma_v_Pa - band.gamma_z_Pa) / band.gamma_z_Pa;
    band.discs = discs[b];
    g.max_abs_rel_error = std::max(g.max_abs_rel_error, std::abs(band.rel_error));
    k0 += band.sigma_h_Pa / band.sigma_v_Pa / double(nbands);
    g.bands.push_back(band);
  }
  g.mean_k0 = k0;
  return g;
}

SlopeFit surface_slope(const CliffSpec& spec, const State& s) {
  const CliffDerived d = derive(spec);
  SlopeFit f;
  const double strip = 2.0 * d.r_max_m;
  f.back_surface_y_m = surface_height_m(s, d.width_m - spec.height_m, d.width_m, strip);
  const std::vector<double> top = strip_tops(s, 0.0, d.width_m, strip);
  const double w = d.width_m / double(top.size());
  const double lo = d.y_ground_m + 0.25 * (f.back_surface_y_m - d.y_ground_m);
  const double hi = d.y_ground_m + 0.75 * (f.back_surface_y_m - d.y_ground_m);
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  std::uint32_t n = 0;
  for (std::size_t k = 0; k < top.size(); ++k) {
    if (!(top[k] >= lo && top[k] <= hi)) continue;
    const double x = (double(k) + 0.5) * w;
    sx += x;
    sy += top[k];
    sxx += x * x;
    sxy += x * top[k];
    ++n;
  }
  f.points = n;
  if (n >= 2) {
    const double den = double(n) * sxx - sx * sx;
    const double slope = den != 0.0 ? (double(n) * sxy - sx * sy) / den : std::numeric_limits<double>::infinity();
    f.angle_deg = std::atan(std::abs(slope)) * 180.0 / std::numbers::pi;
  }
  return f;
}

double cliff_energy_scale_J(const CliffSpec& spec, const State& s) {
  double m = 0.0;
  for (double im : s.particles.inv_mass_per_kg) {
    if (im > 0.0) m += 1.0 / im;
  }
  return m * spec.gravity_m_per_s2 * spec.height_m;
}

// ---- Uniform weathering: what the first failure and the successive failures share ----------

namespace {

// The kinetic energy of the cliff's body: discs with an intact bond whose centre is above
// y_min_m (the front ground's surface), J.
double body_kinetic_energy_J(const State& x, double y_min_m) {
  std::vector<std::uint8_t> body = has_intact_bond(x);
  for (std::uint32_t p = 0; p < x.particles.size(); ++p) body[p] = body[p] && x.particles.y_m[p] > y_min_m;
  return kinetic_energy_J(x, body);
}

// One trial: cohesion c on every bond, settle_time_s of cycles; false (failed) as soon as the
// watched kinetic energy rises above threshold_J (checked every 50 steps): every disc's, or
// (body_y_min_m given, weathering.onset_energy = "bonded") the cliff body's only.
bool weathering_trial(const Scene& sc, State& x, double c, double settle_time_s, double threshold_J,
                      std::optional<double> body_y_min_m, std::uint64_t& dem_steps) {
  set_cohesion(x, c);
  evaluate_forces(sc, x);
  if (body_y_min_m) {
    const double t_end = x.time_s + settle_time_s;
    while (x.time_s < t_end) {
      StopCondition chunk;
      chunk.end_step = x.step + 50;
      chunk.end_time_s = t_end;
      const std::uint64_t s0 = x.step;
      const RunResult r = run(sc, x, chunk);
      dem_steps += x.step - s0;
      if (is_trouble(r.status)) throw std::runtime_error("weathering trial at c_mu = " + text::significant(c, 9) + " N/m: " + r.message);
      if (body_kinetic_energy_J(x, *body_y_min_m) > threshold_J) return false;
    }
    return true;
  }
  StopCondition stop;
  stop.end_time_s = x.time_s + settle_time_s;
  stop.check_every_steps = 50;
  stop.monitor = MonitorStop{MonitorId::kinetic_energy_J, 0, Crossing::rises_above, threshold_J, 0};
  const std::uint64_t s0 = x.step;
  const RunResult r = run(sc, x, stop);
  dem_steps += x.step - s0;
  if (is_trouble(r.status)) throw std::runtime_error("weathering trial at c_mu = " + text::significant(c, 9) + " N/m: " + r.message);
  return r.status != RunStatus::monitor_crossed;
}

// The onset's bracket: finite steps of step_fraction from c_stand (the cohesion `s` stands
// at) until one fails, each trial from the state that last stood; then bisection of
// (c_fail, c_stand] to tolerance_rel. `s` ends as the last state that stood. below_floor(c)
// ends the lowering before a trial at c (found stays false, floor_reached true).
struct OnsetBracket {
  bool found = false;
  bool floor_reached = false;
  double c_stand_N_per_m = 0.0;
  double c_fail_N_per_m = -1.0;
  State failed;        // the failing trial at detection
  State failed_start;  // the state that trial started from (what an event's moves are counted from)
  std::uint32_t lowering_steps = 0;
  std::uint32_t bisections = 0;
};
// lowering_done: lowering steps already done (a resumed bracket: `s` stood at c_stand after
// them); after each that stands, stood_lowering(c_stand, lowering_steps, s) when given.
OnsetBracket bracket_onset(State& s, double c_stand, const WeatheringSpec& w,
                           const std::function<bool(State&, double)>& trial,
                           const std::function<bool(double)>& below_floor, std::uint32_t lowering_done = 0,
                           const std::function<void(double, std::uint32_t, const State&)>& stood_lowering = {}) {
  OnsetBracket b;
  b.lowering_steps = lowering_done;
  for (std::uint32_t k = lowering_done; k < w.max_steps; ++k) {
    const double c = c_stand * (1.0 - w.step_fraction);
    if (below_floor(c)) {
      b.floor_reached = true;
      break;
    }
    State x = s;
    ++b.lowering_steps;
    if (trial(x, c)) {
      c_stand = c;
      s = std::move(x);
      if (stood_lowering) stood_lowering(c_stand, b.lowering_steps, s);
    } else {
      b.c_fail_N_per_m = c;
      b.failed = std::move(x);
      b.failed_start = s;
      break;
    }
  }
  b.c_stand_N_per_m = c_stand;
  if (b.c_fail_N_per_m < 0.0) return b;
  while (b.c_stand_N_per_m - b.c_fail_N_per_m > w.tolerance_rel * b.c_stand_N_per_m) {
    const double c = 0.5 * (b.c_stand_N_per_m + b.c_fail_N_per_m);
    State x = s;
    ++b.bisections;
    if (trial(x, c)) {
      b.c_stand_N_per_m = c;
      s = std::move(x);
    } else {
      b.c_fail_N_per_m = c;
      b.failed = std::move(x);
      b.failed_start = s;
    }
  }
  b.found = true;
  return b;
}

// What moves at an onset: the discs faster than 0.1 of the fastest, and the rearmost of them
// (largest x, m) in the top layer (centre-top within 2 r_max of the surface behind the face);
// none there (a slip low in the face): x_rear_top_m empty. Shared by the first failure and the
// successive ones, which differ only in where the crest is when no top disc moves.
struct OnsetMotion {
  std::uint32_t moving = 0;
  std::optional<double> x_rear_top_m;
};

OnsetMotion onset_motion(const State& failed, const CliffDerived& d) {
  const ParticleStore& P = failed.particles;
  double vmax = 0.0;
  for (std::uint32_t p = 0; p < P.size(); ++p) vmax = std::max(vmax, std::hypot(P.vx_m_per_s[p], P.vy_m_per_s[p]));
  const double surface = surface_height_m(failed, d.x_face_m, d.width_m, 2.0 * d.r_max_m);
  OnsetMotion m;
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    if (std::hypot(P.vx_m_per_s[p], P.vy_m_per_s[p]) <= 0.1 * vmax) continue;
    ++m.moving;
    if (P.y_m[p] + P.radius_m[p] > surface - 2.0 * d.r_max_m) m.x_rear_top_m = std::max(m.x_rear_top_m.value_or(P.x_m[p]), P.x_m[p]);
  }
  return m;
}

}  // namespace

// ---- Uniform weathering to the first failure ------------------------------------------------

FirstFailure weather_to_first_failure(const CliffSpec& spec, const Scene& prepared, const State& start,
                                      const WeatheringSpec& w) {
  const auto t0 = std::chrono::steady_clock::now();
  {
    SuccessiveSpec all;
    all.weathering = w;
    validate(all);
  }
  const CliffDerived d = derive(spec);
  FirstFailure out;
  // Undamped, walls as the last stage left them.
  const Scene sc = weathering_scene(prepared);
  State s = start;
  conform_state(sc, s);
  const double threshold_J = w.onset_ke_ratio * cliff_energy_scale_J(spec, s);
  const double settle_time_s = w.settle_crossings * spec.height_m / d.wave_speed_m_per_s;
  auto to_macro = [&](double c_mu) {
    return calibration::macro_from_micro(spec.calibration, d.tan_phi_mu, c_mu, spec.lambda).cohesion_Pa;
  };

  // 1. Finite steps until one fails, 2. bisection of (c_fail, c_stand] (bracket_onset).
  OnsetBracket b = bracket_onset(
      s, d.bond_c_mu_N_per_m, w,
      [&](State& x, double c) {
        return weathering_trial(sc, x, c, settle_time_s, threshold_J,
                                w.onset_bonded_only ? std::optional<double>(d.y_ground_m) : std::nullopt, out.dem_steps);
      },
      [](double) { return false; });
  out.lowering_steps = b.lowering_steps;
  out.bisections = b.bisections;
  const double c_stand = b.c_stand_N_per_m, c_fail = b.c_fail_N_per_m;
  if (!b.found) {
    out.message = "no failure within " + std::to_string(w.max_steps) + " steps (c_mu down to " + text::significant(c_stand, 9) + " N/m)";
    return out;
  }
  State failed = std::move(b.failed);
  out.found = true;
  out.c_stand_N_per_m = c_stand;
  out.c_fail_N_per_m = c_fail;
  out.c_stand_Pa = to_macro(c_stand);
  out.c_fail_Pa = to_macro(c_fail);
  const double gH = spec.unit_weight_N_per_m3 * spec.height_m;
  out.c_over_gammaH = out.c_stand_Pa / gH;
  out.c_fail_over_gammaH = out.c_fail_Pa / gH;

  // 3. What moves at the onset, and where the failure surface meets the top (at the face
  // when no top disc moves).
  const OnsetMotion m = onset_motion(failed, d);
  out.moving_particles = m.moving;
  out.L_onset_over_H = (std::max(d.x_face_m, m.x_rear_top_m.value_or(d.x_face_m)) - d.x_face_m) / spec.height_m;
  out.onset_state = std::move(failed);
  std::ostringstream os;
  os.precision(6);
  os << "onset between c_mu = " << c_fail << " and " << c_stand << " N/m (c/(gamma H) " << out.c_fail_over_gammaH << " - "
     << out.c_over_gammaH << ") after " << out.lowering_steps << " steps of " << w.step_fraction << " and "
     << out.bisections << " bisections";
  out.message = os.str();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

// ---- Successive failures under uniform weathering -------------------------------------------

std::string to_string(Erosion e) { return e == Erosion::strong ? "strong" : "none"; }
std::string to_string(WeatheringPolicy p) { return p == WeatheringPolicy::fronts ? "fronts" : "uniform"; }

Scene weathering_scene(const Scene& prepared) {
  Scene sc = prepared.stages.empty() ? prepared : scene_for_stage(prepared, prepared.stages.size() - 1);
  sc.stages.clear();
  sc.damping.reset();
  return sc;
}

// ---- Following a failure to rest ------------------------------------------------------------

namespace {

// The largest displacement since `pos` of the tracked discs still present, m.
double largest_move_m(const State& x, const std::vector<double>& pos) {
  const ParticleStore& P = x.particles;
  double m = 0.0;
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    const std::size_t k = 2 * static_cast<std::size_t>(P.id[p]);
    if (k + 1 >= pos.size() || std::isnan(pos[k])) continue;
    m = std::max(m, std::hypot(P.x_m[p] - pos[k], P.y_m[p] - pos[k + 1]));
  }
  return m;
}

}  // namespace

std::vector<double> positions_by_id(const State& x, bool track_all) {
  const ParticleStore& P = x.particles;
  std::uint32_t n_ids = 0;
  for (std::uint32_t p = 0; p < P.size(); ++p) n_ids = std::max(n_ids, P.id[p] + 1);
  std::vector<double> pos(2 * static_cast<std::size_t>(n_ids), std::numeric_limits<double>::quiet_NaN());
  const std::vector<std::uint8_t> bonded = track_all ? std::vector<std::uint8_t>() : has_intact_bond(x);
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    if (!track_all && !bonded[p]) continue;
    pos[2 * P.id[p]] = P.x_m[p];
    pos[2 * P.id[p] + 1] = P.y_m[p];
  }
  return pos;
}

RestSpec rest_spec(const CliffSpec& spec, const CliffDerived& d, const SuccessiveSpec& w) {
  const double crossing_s = spec.height_m / d.wave_speed_m_per_s;
  RestSpec rs;
  rs.min_follow_s = w.min_follow_crossings * crossing_s;
  rs.max_follow_s = w.max_follow_crossings * crossing_s;
  rs.rest_ke_J_per_kg = w.rest_ke_fraction * w.weathering.onset_ke_ratio * spec.gravity_m_per_s2 * spec.height_m;
  rs.window_s = w.rest_window_crossings * crossing_s;
  rs.move_m = w.rest_move_over_r_max * d.r_max_m;
  rs.track_all = w.erosion == Erosion::none;
  rs.quiet_damping = w.rest_damping;
  rs.max_quiet_s = w.max_quiet_crossings * crossing_s;
  return rs;
}

std::uint32_t erode_moved(const Scene& sc, State& y, const std::vector<double>& ref, double erode_m,
                          std::vector<std::uint32_t>& removed_ids) {
  const ParticleStore& P = y.particles;
  std::vector<std::uint8_t> remove(P.size(), 0);
  bool any = false;
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    const std::size_t k = 2 * static_cast<std::size_t>(P.id[p]);
    if (std::hypot(P.x_m[p] - ref[k], P.y_m[p] - ref[k + 1]) > erode_m) remove[p] = 1, any = true;
  }
  if (!any) return 0;
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    if (remove[p]) removed_ids.push_back(P.id[p]);
  }
  return remove_particles(sc, y, remove);
}

double erosion_distance_m(const SuccessiveSpec& w, double r_max_m, double height_m) {
  return std::max(w.erosion_distance_over_r_max * r_max_m, w.erosion_min_distance_over_H * height_m);
}

RestOutcome follow_to_rest(const Scene& scene, State& x, const RestSpec& r, const std::function<void(State&)>& every_chunk) {
  if (!(r.min_follow_s >= 0.0 && r.max_follow_s > r.min_follow_s)) throw std::invalid_argument("follow_to_rest: need max_follow_s > min_follow_s >= 0");
  if (!(r.rest_ke_J_per_kg > 0.0 && r.window_s > 0.0 && r.move_m > 0.0)) {
    throw std::invalid_argument("follow_to_rest: rest_ke_J_per_kg, window_s and move_m must be > 0");
  }
  if (!(r.quiet_damping >= 0.0 && r.quiet_damping < 1.0) || (r.quiet_damping > 0.0 && !(r.max_quiet_s > 0.0))) {
    throw std::invalid_argument("follow_to_rest: quiet_damping in [0, 1), max_quiet_s > 0 with it");
  }
  RestOutcome o;
  constexpr std::uint64_t chunk = 50;
  // Runs `chunk` steps of scene sc, then every_chunk; the steps counted in `count`.
  auto advance = [&](const Scene& sc, std::uint64_t& count) {
    StopCondition stop;
    stop.end_step = x.step + chunk;
    const std::uint64_t s0 = x.step;
    const RunResult res = run(sc, x, stop);
    count += x.step - s0;
    if (is_trouble(res.status)) throw std::runtime_error(res.message);
    if (every_chunk) every_chunk(x);
  };
  auto ke = [&] { return kinetic_energy_J(x); };
  // The rest level for the discs present.
  auto rest_ke_J = [&] {
    double m = 0.0;
    for (double im : x.particles.inv_mass_per_kg) {
      if (im > 0.0) m += 1.0 / im;
    }
    return r.rest_ke_J_per_kg * m;
  };

  // 1. Undamped: rest by kinetic energy, or stopped over a window.
  const double t_start = x.time_s;
  std::vector<double> window_ref;
  double window_t0 = 0.0;
  bool stopped = false;
  while (x.time_s - t_start < r.max_follow_s) {
    advance(scene, o.follow_steps);
    if (x.time_s - t_start < r.min_follow_s) continue;
    if (ke() < rest_ke_J()) {
      o.rested = true;
      o.rest_by = "kinetic energy";
      return o;
    }
    if (window_ref.empty()) {
      window_ref = positions_by_id(x, r.track_all);
      window_t0 = x.time_s;
    } else if (x.time_s - window_t0 >= r.window_s) {
      o.window_move_m = largest_move_m(x, window_ref);
      if (o.window_move_m <= r.move_m && r.quiet_damping > 0.0) {
        stopped = true;
        break;
      }
      window_ref = positions_by_id(x, r.track_all);
      window_t0 = x.time_s;
    }
  }
  if (!stopped) {
    std::ostringstream os;
    os.precision(3);
    os << "kinetic energy " << ke() << " J still above the rest level " << rest_ke_J() << " J";
    if (o.window_move_m > 0.0) os << ", discs still moving by up to " << o.window_move_m << " m per window (limit " << r.move_m << " m)";
    o.reason = os.str();
    return o;
  }
  // 2. The quiet phase: local damping until the rest level; what it moves is measured.
  Scene damped = scene;
  damped.damping = LocalDamping{r.quiet_damping};
  const std::vector<double> quiet_ref = positions_by_id(x, r.track_all);
  const double t_quiet = x.time_s;
  while (x.time_s - t_quiet < r.max_quiet_s) {
    advance(damped, o.quiet_steps);
    o.quiet_move_m = std::max(o.quiet_move_m, largest_move_m(x, quiet_ref));
    if (ke() < rest_ke_J()) {
      o.rested = true;
      o.rest_by = "quiet phase";
      return o;
    }
  }
  std::ostringstream os;
  os.precision(3);
  os << "kinetic energy " << ke() << " J still above the rest level " << rest_ke_J() << " J after the quiet phase (damping "
     << r.quiet_damping << ")";
  o.reason = os.str();
  return o;
}

SuccessiveResult weather_successive(const CliffSpec& spec, const Scene& prepared, const State& start,
                                    const SuccessiveSpec& w, const SuccessiveEvent& on_event,
                                    const SuccessiveStart* resume, const SuccessiveTrial& on_trial,
                                    const SuccessiveLowering& on_lowering) {
  const auto t0 = std::chrono::steady_clock::now();
  const WeatheringSpec& ws = w.weathering;
  validate(w);
  const CliffDerived d = derive(spec);
  const Scene sc = weathering_scene(prepared);
  SuccessiveResult out;
  State s = start;
  conform_state(sc, s);
  const double crossing_s = spec.height_m / d.wave_speed_m_per_s;
  const double gH = spec.unit_weight_N_per_m3 * spec.height_m;
  auto to_macro = [&](double c_mu) {
    return calibration::macro_from_micro(spec.calibration, d.tan_phi_mu, c_mu, spec.lambda).cohesion_Pa;
  };
  auto threshold_of = [&](const State& x) { return ws.onset_ke_ratio * cliff_energy_scale_J(spec, x); };

  // One trial from the state x (weathering_trial), its threshold from the discs x holds.
  int current = 0;  // the failure being bracketed
  auto trial = [&](State& x, double c) {
    const bool stood =
        weathering_trial(sc, x, c, ws.settle_crossings * crossing_s, threshold_of(x),
                         ws.onset_bonded_only ? std::optional<double>(d.y_ground_m) : std::nullopt, out.dem_steps);
    if (on_trial) on_trial(current, to_macro(c) / gH, stood, x);
    return stood;
  };

  // 2. Follow failure f to rest from x (its onset state, or a resumed state that was not yet at
  //    rest) at c_fail, undamped but for the quiet phase; strong erosion deletes what has
  //    moved more than the erosion distance from where it was in x. Fills f's rest fields and
  //    returns why the sequence stops after f ("" to go on).
  // The event measures' geometry (cliff_events.hpp) and, per disc id, what moved in an earlier
  // event and was left in place (from the records of the events done: a resume rebuilds it).
  EventGeometry eg;
  eg.x_face_m = d.x_face_m;
  eg.width_m = d.width_m;
  eg.height_m = spec.height_m;
  eg.porosity = spec.porosity;
  eg.strip_m = 2.0 * d.r_max_m;
  eg.band_m = 2.0 * d.r_max_m;
  eg.move_m = w.crest_move_over_r_max * d.r_max_m;
  const EventKindRule kind_rule{w.min_failure_area_over_H2, w.max_remnant_fraction};
  std::vector<std::uint8_t> moved_before;
  auto mark_left_in_place = [&](const SuccessiveFailure& f) {
    for (std::uint32_t id : f.left_in_place_ids) {
      if (id >= moved_before.size()) moved_before.resize(id + 1, 0);
      moved_before[id] = 1;
    }
  };
  auto follow = [&](SuccessiveFailure& f, State& x, const State& trial_start) -> std::string {
    const auto tf = std::chrono::steady_clock::now();
    // Positions at the onset by disc id (the engine may reorder the arrays; ids stay).
    const std::vector<double> ref = positions_by_id(x, true);
    const double erode_m = erosion_distance_m(w, d.r_max_m, spec.height_m);
    std::vector<std::uint32_t> removed_ids;
    const RestSpec rs = rest_spec(spec, d, w);
    auto erode = [&](State& y) {
      if (w.erosion != Erosion::strong) return;
      f.removed_particles += erode_moved(sc, y, ref, erode_m, removed_ids);
    };
    RestOutcome ro;
    try {
      ro = follow_to_rest(sc, x, rs, erode);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error("following failure " + std::to_string(f.index) + " at c_mu = " + text::significant(f.c_fail_N_per_m, 9) + " N/m: " + e.what());
    }
    out.dem_steps += ro.follow_steps + ro.quiet_steps;
    f.follow_steps += ro.follow_steps;
    f.quiet_steps += ro.quiet_steps;
    f.quiet_move_over_r_max = ro.quiet_move_m / d.r_max_m;
    f.rest_by = ro.rest_by;
    const bool rested = ro.rested;
    f.rest_step = x.step;
    f.particles_at_rest = x.particles.size();
    // The crest of intact material at rest.
    {
      const ParticleStore& P = x.particles;
      const std::vector<std::uint8_t> bonded = has_intact_bond(x);
      const double top = surface_height_m(x, d.width_m - spec.height_m, d.width_m, 2.0 * d.r_max_m);
      double x_crest = d.width_m;
      for (std::uint32_t p = 0; p < P.size(); ++p) {
        if (bonded[p] && P.y_m[p] + P.radius_m[p] > top - 2.0 * d.r_max_m) x_crest = std::min(x_crest, P.x_m[p]);
      }
      f.crest_at_rest_over_H = (x_crest - d.x_face_m) / spec.height_m;
    }
    // What the event did, on the rest profile (cliff_events.hpp).
    {
      const EventMeasure em = measure_event(trial_start, x, removed_ids, moved_before, eg);
      f.L_over_H = (em.crest_x_m - d.x_face_m) / spec.height_m;
      f.mechanism_rear_over_H = em.mechanism_rear_x_m ? (*em.mechanism_rear_x_m - d.x_face_m) / spec.height_m
                                                      : std::numeric_limits<double>::quiet_NaN();
      f.detached_area_over_H2 = em.detached_area_m2 / (spec.height_m * spec.height_m);
      f.remnant_fraction = em.detached_area_m2 > 0.0 ? em.remnant_area_m2 / em.detached_area_m2 : 0.0;
      f.moved_particles = em.moved;
      f.left_in_place_ids = em.left_in_place_ids;
      // The crest before: on the trial's start state, without what earlier events moved.
      const double crest_before_m = crest_x_m(trial_start, moved_before, eg);
      f.crest_before_over_H = (crest_before_m - d.x_face_m) / spec.height_m;
      f.kind = event_kind(em, crest_before_m, eg, kind_rule);
      f.kind_rule = kEventKindRule;
      mark_left_in_place(f);
      const SlopeFit sl = surface_slope(spec, x);
      f.debris_slope_deg = sl.angle_deg;
      f.debris_slope_points = sl.points;
    }
    f.seconds_follow += std::chrono::duration<double>(std::chrono::steady_clock::now() - tf).count();
    if (on_event) on_event("rest", f, x);
    if (!rested) {
      return "failure " + std::to_string(f.index) + " not at rest after " + text::significant(w.max_follow_crossings, 9) +
             " crossing times: " + ro.reason;
    }
    if (f.crest_at_rest_over_H * spec.height_m > d.width_m - d.x_face_m - spec.height_m) {
      return "the cliff is gone: the crest is less than H from the back wall after failure " + std::to_string(f.index);
    }
    return "";
  };

  double c_stand = d.bond_c_mu_N_per_m;  // the cohesion the current state stands at
  std::uint32_t k_first = 1;
  // A resumed sequence: the failures done, the last one's rest state in `start` (finished
  // first when it was not yet at rest).
  std::uint32_t lowering_done = 0;  // a resumed bracket's lowering steps (first failure below)
  if (resume && resume->lowering) {
    // Inside failure index's lowering: `start` stood at its c_stand_N_per_m.
    const BracketStart& bs = *resume->lowering;
    if (bs.index != static_cast<int>(resume->done.size()) + 1 ||
        (!resume->done.empty() && resume->done.back().rest_by.empty()) || !(bs.c_stand_N_per_m > 0.0)) {
      throw std::invalid_argument("weather_successive: a resumed lowering of failure " + std::to_string(bs.index) +
                                  " needs the " + std::to_string(bs.index - 1) +
                                  " failures before it done and at rest, and a cohesion > 0");
    }
    out.failures = resume->done;
    for (const SuccessiveFailure& f : out.failures) mark_left_in_place(f);
    c_stand = bs.c_stand_N_per_m;
    k_first = static_cast<std::uint32_t>(bs.index);
    lowering_done = bs.lowering_steps;
  } else if (resume && !resume->done.empty()) {
    out.failures = resume->done;
    c_stand = resume->c_stand_N_per_m;
    k_first = static_cast<std::uint32_t>(resume->done.size()) + 1;
    // (Its moves are then counted from the resumed state: the trial's start is not kept.)
    for (std::size_t k = 0; k + 1 < out.failures.size(); ++k) mark_left_in_place(out.failures[k]);
    if (out.failures.back().rest_by.empty()) {
      const State resumed = s;
      out.stop_message = follow(out.failures.back(), s, resumed);
    } else {
      mark_left_in_place(out.failures.back());
    }
    if (!out.stop_message.empty()) k_first = w.failures + 1;
  }
  for (std::uint32_t k = k_first; k <= w.failures; ++k) {
    SuccessiveFailure f;
    f.index = static_cast<int>(k);
    current = f.index;
    const auto tb = std::chrono::steady_clock::now();
    // 1. Finite steps until one fails, then bisection (bracket_onset, as the first failure),
    //    no lower than min_c_over_gammaH.
    std::function<void(double, std::uint32_t, const State&)> stood_lowering;
    if (on_lowering) {
      stood_lowering = [&](double c, std::uint32_t n, const State& x) { on_lowering(BracketStart{f.index, c, n}, x); };
    }
    OnsetBracket b = bracket_onset(s, c_stand, ws, trial,
                                   [&](double c) { return to_macro(c) < w.min_c_over_gammaH * gH; },
                                   k == k_first ? lowering_done : 0, stood_lowering);
    f.lowering_steps = b.lowering_steps;
    f.bisections = b.bisections;
    c_stand = b.c_stand_N_per_m;
    const double c_fail = b.c_fail_N_per_m;
    if (!b.found && b.floor_reached) {
      out.stop_message = "failure " + std::to_string(k) + ": none down to c/(gamma H) = " + text::significant(w.min_c_over_gammaH, 9) +
                         " (c_mu " + text::significant(c_stand, 9) + " N/m): the slope left stands";
      break;
    }
    if (!b.found) {
      out.stop_message = "failure " + std::to_string(k) + ": none within " + std::to_string(ws.max_steps) +
                         " lowering steps (c_mu down to " + text::significant(c_stand, 9) + " N/m)";
      break;
    }
    State failed = std::move(b.failed);
    f.c_stand_N_per_m = c_stand;
    f.c_fail_N_per_m = c_fail;
    f.c_stand_Pa = to_macro(c_stand);
    f.c_fail_Pa = to_macro(c_fail);
    f.c_over_gammaH = f.c_stand_Pa / gH;
    f.c_fail_over_gammaH = f.c_fail_Pa / gH;
    f.onset_step = failed.step;
    // What moves at the onset, and where the failure surface meets the top; no moving disc in
    // the top layer (a slip low in the face): the crest has not moved from where the previous
    // failure left it.
    {
      const OnsetMotion m = onset_motion(failed, d);
      f.moving_particles = m.moving;
      const double x_rear = m.x_rear_top_m.value_or(
          d.x_face_m + (out.failures.empty() ? 0.0 : out.failures.back().crest_at_rest_over_H * spec.height_m));
      f.L_onset_over_H = std::max(0.0, (x_rear - d.x_face_m) / spec.height_m);
    }
    f.seconds_bracket = std::chrono::duration<double>(std::chrono::steady_clock::now() - tb).count();
    if (on_event) on_event("onset", f, failed);

    // 2. The follow to rest.
    State x = std::move(failed);
    const std::string stop = follow(f, x, b.failed_start);
    out.failures.push_back(f);
    // The next failure starts from the rest state, which stood at c_fail.
    s = std::move(x);
    c_stand = c_fail;
    if (!stop.empty()) {
      out.stop_message = stop;
      break;
    }
  }
  if (out.stop_message.empty()) out.stop_message = "completed: " + std::to_string(out.failures.size()) + " failures";
  out.final_state = std::move(s);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace demla::dem
