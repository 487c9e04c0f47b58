// Accuracy gates (gates.hpp): loading gate files, evaluating them on report.json, JUnit XML
// and the refresh of a regression tier. The file format is in data/gates/README.md.
#include "demla/compare/gates.hpp"
#include "demla/compare/comparison.hpp"
#include "demla/text/markup.hpp"
#include "demla/text/number.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>
#include <variant>

#include "demla/dem/scene_io.hpp"

namespace demla::compare {

namespace fs = std::filesystem;
using dem::SceneFileError;
using dem::TomlEntry;
using nlohmann::json;

std::string_view to_string(GateTier tier) { return tier == GateTier::regression ? "regression" : "physics"; }

std::string_view to_string(GateQuantity quantity) {
  switch (quantity) {
    case GateQuantity::c_over_gammaH: return "c_over_gammaH";
    case GateQuantity::L_over_H: return "L_over_H";
    case GateQuantity::spiral_r0_over_H: return "spiral_r0_over_H";
    case GateQuantity::spiral_theta0_deg: return "spiral_theta0_deg";
    case GateQuantity::spiral_thetah_deg: return "spiral_thetah_deg";
  }
  return "?";
}

std::string_view to_string(GateReference reference) {
  return reference == GateReference::la ? "la" : "la_on_dem_profile";
}

namespace {

// ---- small text helpers ---------------------------------------------------------------

[[gnu::format(printf, 1, 2)]] std::string fmt(const char* format, ...) {
  char buf[64];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  return buf;
}

// The quantities as messages name them, and their unit suffix ("" or " deg").
std::string_view label(GateQuantity q) {
  switch (q) {
    case GateQuantity::c_over_gammaH: return "c/(gamma H)";
    case GateQuantity::L_over_H: return "L/H";
    case GateQuantity::spiral_r0_over_H: return "spiral r0/H";
    case GateQuantity::spiral_theta0_deg: return "spiral theta0";
    case GateQuantity::spiral_thetah_deg: return "spiral thetah";
  }
  return "?";
}
bool is_angle(GateQuantity q) { return q == GateQuantity::spiral_theta0_deg || q == GateQuantity::spiral_thetah_deg; }
std::string_view label(GateReference r) { return r == GateReference::la ? "LA" : "LA on the DEM profile"; }

// ---- loading ------------------------------------------------------------------------

// "gates[12].tolerance_rel" -> (12, "tolerance_rel"); "gates[0].failures[1]" -> (0, "failures[1]").
bool split_gate_key(const std::string& key, std::size_t& index, std::string& rest) {
  static constexpr std::string_view prefix = "gates[";
  if (key.compare(0, prefix.size(), prefix) != 0) return false;
  const std::size_t close = key.find(']', prefix.size());
  if (close == std::string::npos || close == prefix.size()) return false;
  index = 0;
  for (std::size_t i = prefix.size(); i < close; ++i) {
    if (key[i] < '0' || key[i] > '9') return false;
    index = index * 10 + static_cast<std::size_t>(key[i] - '0');
  }
  if (close + 1 >= key.size() || key[close + 1] != '.') {
    rest.clear();
    return true;
  }
  rest = key.substr(close + 2);
  return true;
}

struct Loader {
  std::string file;
  SceneFileError error(const TomlEntry& e, const std::string& reason) const {
    return SceneFileError(file, e.key, e.line, e.column, reason);
  }
  const std::string& text(const TomlEntry& e) const {
    if (const std::string* s = std::get_if<std::string>(&e.value)) return *s;
    throw error(e, "must be a string");
  }
  double number(const TomlEntry& e) const {
    if (const double* d = std::get_if<double>(&e.value)) return *d;
    if (const std::int64_t* i = std::get_if<std::int64_t>(&e.value)) return static_cast<double>(*i);
    throw error(e, "must be a number");
  }
  double tolerance(const TomlEntry& e) const {
    const double t = number(e);
    if (!(t >= 0.0) || !std::isfinite(t)) throw error(e, "must be a finite number >= 0");
    return t;
  }
  bool boolean(const TomlEntry& e) const {
    if (const bool* b = std::get_if<bool>(&e.value)) return *b;
    throw error(e, "must be true or false");
  }
  int failure_index(const TomlEntry& e) const {
    const std::int64_t* i = std::get_if<std::int64_t>(&e.value);
    if (!i) throw error(e, "must be an integer (a 1-based failure index)");
    if (*i < 1) throw error(e, "must be >= 1 (failures are counted from 1)");
    if (*i > 1000000) throw error(e, "must be <= 1000000");
    return static_cast<int>(*i);
  }
};

// The entries of one [[gates]] table, by key within the table.
struct GateEntries {
  std::map<std::string, const TomlEntry*> keys;  // "name", "tolerance_rel", ...
  std::vector<const TomlEntry*> failures;        // failures[0], failures[1], ...
  const TomlEntry* failures_scalar = nullptr;    // `failures = 3` (a wrong type)
  const TomlEntry* first = nullptr;
};

Gate read_regression_gate(const Loader& ld, const std::string& table, const GateEntries& g) {
  Gate gate;
  gate.table_key = table;
  gate.line = g.first->line;
  auto missing = [&](const std::string& key, const std::string& what) {
    return SceneFileError(ld.file, table + "." + key, g.first->line, 0, "missing: " + what);
  };
  if (!g.failures.empty() || g.failures_scalar) {
    const TomlEntry& e = g.failures.empty() ? *g.failures_scalar : *g.failures.front();
    throw ld.error(e, "unknown key in a regression tier gate (allowed: name, pointer, value, tolerance_rel, "
                      "tolerance_abs, required)");
  }
  for (const auto& [key, e] : g.keys) {
    if (key == "name") {
      gate.name = ld.text(*e);
      if (gate.name.empty()) throw ld.error(*e, "must not be empty");
      gate.name_given = true;
    } else if (key == "pointer") {
      gate.pointer = ld.text(*e);
      try {
        (void)json::json_pointer(gate.pointer);
      } catch (const json::exception& ex) {
        throw ld.error(*e, "not an RFC 6901 JSON pointer (\"/dem/failures/0/c_over_gammaH\"): " + std::string(ex.what()));
      }
    } else if (key == "value") {
      gate.value = ld.number(*e);
      gate.value_line = e->line;
      gate.value_column = e->column;
    } else if (key == "tolerance_rel") {
      gate.tolerance_rel = ld.tolerance(*e);
    } else if (key == "tolerance_abs") {
      gate.tolerance_abs = ld.tolerance(*e);
    } else if (key == "required") {
      gate.required = ld.boolean(*e);
    } else {
      throw ld.error(*e, "unknown key in a regression tier gate (allowed: name, pointer, value, tolerance_rel, "
                         "tolerance_abs, required)");
    }
  }
  if (!g.keys.count("name")) throw missing("name", "each regression gate has a name");
  if (!g.keys.count("pointer")) throw missing("pointer", "the JSON pointer into report.json");
  if (!g.keys.count("value")) throw missing("value", "the stored value (0 until refreshed by --refresh-gates)");
  if (!gate.tolerance_rel && !gate.tolerance_abs) throw missing("tolerance_rel", "give tolerance_rel and/or tolerance_abs");
  return gate;
}

std::vector<Gate> read_physics_gates(const Loader& ld, const std::string& table, const GateEntries& g) {
  Gate gate;
  gate.table_key = table;
  gate.line = g.first->line;
  auto missing = [&](const std::string& key, const std::string& what) {
    return SceneFileError(ld.file, table + "." + key, g.first->line, 0, "missing: " + what);
  };
  static const std::map<std::string, GateQuantity> quantities = {
      {"c_over_gammaH", GateQuantity::c_over_gammaH},
      {"L_over_H", GateQuantity::L_over_H},
      {"spiral_r0_over_H", GateQuantity::spiral_r0_over_H},
      {"spiral_theta0_deg", GateQuantity::spiral_theta0_deg},
      {"spiral_thetah_deg", GateQuantity::spiral_thetah_deg}};
  std::vector<int> failures;
  for (const auto& [key, e] : g.keys) {
    if (key == "name") {
      gate.name = ld.text(*e);
      if (gate.name.empty()) throw ld.error(*e, "must not be empty");
      gate.name_given = true;
    } else if (key == "failure") {
      failures.push_back(ld.failure_index(*e));
    } else if (key == "quantity") {
      const std::string& q = ld.text(*e);
      auto it = quantities.find(q);
      if (it == quantities.end()) {
        throw ld.error(*e, "unknown quantity '" + q + "' (allowed: c_over_gammaH, L_over_H, spiral_r0_over_H, "
                           "spiral_theta0_deg, spiral_thetah_deg)");
      }
      gate.quantity = it->second;
    } else if (key == "reference") {
      const std::string& r = ld.text(*e);
      if (r == "la") {
        gate.reference = GateReference::la;
      } else if (r == "la_on_dem_profile") {
        gate.reference = GateReference::la_on_dem_profile;
      } else {
        throw ld.error(*e, "unknown reference '" + r + "' (allowed: la, la_on_dem_profile)");
      }
    } else if (key == "tolerance_rel") {
      gate.tolerance_rel = ld.tolerance(*e);
    } else if (key == "tolerance_abs") {
      gate.tolerance_abs = ld.tolerance(*e);
    } else if (key == "expected_error_rel") {
      const double x = ld.number(*e);
      if (!std::isfinite(x) || !(x > -1.0)) throw ld.error(*e, "must be a finite number > -1 (a signed relative error)");
      gate.expected_error_rel = x;
    } else if (key == "required") {
      gate.required = ld.boolean(*e);
    } else {
      throw ld.error(*e, "unknown key in a physics tier gate (allowed: name, failure, failures, quantity, reference, "
                         "tolerance_rel, tolerance_abs, expected_error_rel, required)");
    }
  }
  if (gate.expected_error_rel && !gate.tolerance_rel)
    throw ld.error(*g.keys.at("expected_error_rel"), "goes with tolerance_rel (the half-width around it)");
  if (g.failures_scalar) throw ld.error(*g.failures_scalar, "must be an array of failure indices, e.g. [1, 2, 3]");
  if (!g.failures.empty() && !failures.empty()) {
    throw ld.error(*g.failures.front(), "give either failure or failures, not both");
  }
  for (const TomlEntry* e : g.failures) {
    const int k = ld.failure_index(*e);
    if (std::find(failures.begin(), failures.end(), k) != failures.end()) throw ld.error(*e, "failure listed twice");
    failures.push_back(k);
  }
  if (failures.empty()) throw missing("failure", "give failure = K or failures = [K, ...] (1-based)");
  if (!g.keys.count("quantity")) throw missing("quantity", "what to compare (c_over_gammaH, L_over_H, spiral_...)");
  if (!g.keys.count("reference")) throw missing("reference", "\"la\" or \"la_on_dem_profile\"");
  if (!gate.tolerance_rel && !gate.tolerance_abs) throw missing("tolerance_rel", "give tolerance_rel and/or tolerance_abs");
  std::vector<Gate> out;
  for (const int k : failures) {
    Gate one = gate;
    one.failure = k;
    const std::string what = "failure " + std::to_string(k) + " " + std::string(label(gate.quantity)) + " vs " +
                             std::string(label(gate.reference));
    if (!gate.name_given) {
      one.name = what;
    } else if (failures.size() > 1) {
      one.name = gate.name + " [failure " + std::to_string(k) + "]";
    }
    out.push_back(std::move(one));
  }
  return out;
}

}  // namespace

GateFile load_gate_file(const fs::path& path) {
  const std::vector<TomlEntry> entries = dem::read_toml_entries(path);
  GateFile out;
  out.path = path;
  {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream buf;
    buf << in.rdbuf();
    out.text = buf.str();
  }
  const Loader ld{path.string()};
  const TomlEntry* tier = nullptr;
  std::map<std::size_t, GateEntries> tables;
  std::set<std::string> seen;
  for (const TomlEntry& e : entries) {
    if (!seen.insert(e.key).second) throw ld.error(e, "given twice");
    std::size_t index = 0;
    std::string rest;
    if (e.key == "tier") {
      tier = &e;
    } else if (e.key == "description") {
      out.description = ld.text(e);
    } else if (e.key == "scene") {
      const std::string& s = ld.text(e);
      if (s.empty()) throw ld.error(e, "must not be empty (leave the key out for a file that fits any scene)");
      const fs::path p(s);
      out.scene = (p.is_absolute() ? p : fs::absolute(path).parent_path() / p).lexically_normal();
      out.scene_line = e.line;
    } else if (e.key == "lambda") {
      const double l = ld.number(e);
      if (!(l > 0.0) || !std::isfinite(l)) throw ld.error(e, "must be a number > 0 (the cliff.lambda the gates were measured at)");
      out.lambda = l;
      out.lambda_line = e.line;
    } else if (split_gate_key(e.key, index, rest)) {
      if (rest.empty()) throw ld.error(e, "gates must be an array of tables: [[gates]] with keys below it");
      GateEntries& g = tables[index];
      if (!g.first) g.first = &e;
      if (rest.rfind("failures[", 0) == 0) {
        if (rest.find('.') != std::string::npos || rest.find('[', 9) != std::string::npos) {
          throw ld.error(e, "failures must be an array of integers, e.g. [1, 2, 3]");
        }
        g.failures.push_back(&e);
      } else if (rest == "failures") {
        g.failures_scalar = &e;
      } else if (rest.find('[') != std::string::npos && rest.find('[') < rest.find('.')) {
        static const std::set<std::string> scalars = {"name", "pointer", "value", "failure", "quantity", "reference",
                                                      "tolerance_rel", "tolerance_abs", "expected_error_rel", "required"};
        if (scalars.count(rest.substr(0, rest.find('[')))) throw ld.error(e, "must be a single value, not an array");
        throw ld.error(e, "unknown key (a gate's keys are plain values: name, pointer, value, failure, failures, "
                          "quantity, reference, tolerance_rel, tolerance_abs, expected_error_rel, required)");
      } else if (rest.find('.') != std::string::npos) {
        throw ld.error(e, "unknown key (a gate's keys are plain values: name, pointer, value, failure, failures, "
                          "quantity, reference, tolerance_rel, tolerance_abs, expected_error_rel, required)");
      } else {
        g.keys[rest] = &e;
      }
    } else {
      throw ld.error(e, "unknown key (allowed at the top: tier, description, scene; gates as [[gates]] tables)");
    }
  }
  if (!tier) throw SceneFileError(ld.file, "tier", 0, 0, "missing: tier = \"regression\" or \"physics\"");
  const std::string& t = ld.text(*tier);
  if (t == "regression") {
    out.tier = GateTier::regression;
  } else if (t == "physics") {
    out.tier = GateTier::physics;
  } else {
    throw ld.error(*tier, "unknown tier '" + t + "' (allowed: regression, physics)");
  }
  // The tables: contiguous from gates[0] (an empty table has no entries of its own).
  std::size_t expected = 0;
  std::map<std::string, std::string> names;  // name -> table key
  for (const auto& [index, g] : tables) {
    const std::string table = "gates[" + std::to_string(index) + "]";
    if (index != expected) {
      throw SceneFileError(ld.file, "gates[" + std::to_string(expected) + "]", g.first->line, 0,
                           "an empty [[gates]] table (before this line)");
    }
    ++expected;
    std::vector<Gate> gates;
    if (out.tier == GateTier::regression) {
      gates.push_back(read_regression_gate(ld, table, g));
    } else {
      gates = read_physics_gates(ld, table, g);
    }
    for (Gate& gate : gates) {
      auto [it, fresh] = names.emplace(gate.name, table);
      if (!fresh) {
        const auto name_it = g.keys.find("name");
        const TomlEntry& at = name_it != g.keys.end() ? *name_it->second : *g.first;
        throw SceneFileError(ld.file, name_it != g.keys.end() ? at.key : table, at.line, at.column,
                             "two gates named '" + gate.name + "' (" + it->second + " and " + table + ")");
      }
      out.gates.push_back(std::move(gate));
    }
  }
  return out;
}

// ---- the scene check ---------------------------------------------------------------------

bool gate_file_applies_to(const GateFile& file, const fs::path& scene_file) {
  if (file.scene.empty()) return true;
  std::error_code ec;
  if (fs::exists(file.scene, ec) && fs::exists(scene_file, ec)) return fs::equivalent(file.scene, scene_file, ec);
  return fs::absolute(scene_file).lexically_normal() == file.scene;
}

void check_gate_scene(const GateFile& file, const fs::path& scene_file) {
  if (gate_file_applies_to(file, scene_file)) return;
  throw SceneFileError(file.path.string(), "scene", file.scene_line, 0,
                       "this gate file is for scene " + file.scene.string() + ", not " + scene_file.string());
}

void check_gate_lambda(const GateFile& file, double lambda) {
  if (!file.lambda || std::abs(lambda - *file.lambda) <= 1e-9 * *file.lambda) return;
  throw SceneFileError(file.path.string(), "lambda", file.lambda_line, 0,
                       "this gate file is for lambda " + text::significant(*file.lambda) + ", not " + text::significant(lambda) +
                           " (give --lambda " + text::significant(*file.lambda) + ")");
}

// ---- evaluation --------------------------------------------------------------------------

namespace {

std::optional<double> number_at(const json& obj, const char* key) {
  if (!obj.is_object()) return std::nullopt;
  auto it = obj.find(key);
  if (it == obj.end() || !it->is_number()) return std::nullopt;
  return it->get<double>();
}

// The entry of report[side]["failures"] for failure k: the one whose "index" is k, else (no
// entry has an index) the k-th.
const json* find_failure(const json& report, const char* side, int k) {
  if (!report.is_object()) return nullptr;
  auto s = report.find(side);
  if (s == report.end() || !s->is_object()) return nullptr;
  auto f = s->find("failures");
  if (f == s->end() || !f->is_array()) return nullptr;
  bool indexed = false;
  for (const json& e : *f) {
    auto i = e.is_object() ? e.find("index") : e.end();
    if (e.is_object() && i != e.end() && i->is_number_integer()) {
      indexed = true;
      if (i->get<std::int64_t>() == k) return &e;
    }
  }
  if (!indexed && k >= 1 && static_cast<std::size_t>(k) <= f->size()) return &(*f)[static_cast<std::size_t>(k - 1)];
  return nullptr;
}

// DEM failure k: the entry of report["dem"]["failures"] numbered k among the failures
// ("failure", comparison.hpp pair_failures: slips and remnants have none); a report from
// before events were told apart (no entry has "failure"): the one whose index is k.
const json* find_dem_failure(const json& report, int k) {
  if (const json* e = report_dem_failure(report, k)) return e;
  const json* f = report.is_object() && report.contains("dem") && report["dem"].is_object() && report["dem"].contains("failures")
                      ? &report["dem"]["failures"]
                      : nullptr;
  if (!f || !f->is_array()) return nullptr;
  for (const json& e : *f) {
    if (e.is_object() && e.contains("failure")) return nullptr;  // numbered: there is no failure k
  }
  return find_failure(report, "dem", k);
}

std::string message_of(const json& obj) {
  if (!obj.is_object()) return "";
  auto it = obj.find("message");
  return it != obj.end() && it->is_string() && !it->get<std::string>().empty() ? ": " + it->get<std::string>() : "";
}

// A figure of one side, or why there is none.
struct Figure {
  std::optional<double> value;
  std::string why_absent;
};

Figure mechanism_figure(const json& mechanism, GateQuantity q, const std::string& whose) {
  const char* key = q == GateQuantity::spiral_r0_over_H    ? "r0_over_H"
                    : q == GateQuantity::spiral_theta0_deg ? "theta0_rad"
                                                           : "thetah_rad";
  const std::optional<double> v = number_at(mechanism, key);
  if (!v) return {std::nullopt, whose + " has no " + key};
  return {is_angle(q) ? *v * 180.0 / std::numbers::pi : *v, ""};
}

Figure dem_figure(const json& report, const Gate& g) {
  const json* f = find_dem_failure(report, g.failure);
  const std::string k = std::to_string(g.failure);
  if (!f) return {std::nullopt, "no DEM failure " + k + " in the report (a failure that did not happen counts as failed)"};
  if (g.quantity == GateQuantity::c_over_gammaH || g.quantity == GateQuantity::L_over_H) {
    const char* key = g.quantity == GateQuantity::c_over_gammaH ? "c_over_gammaH" : "L_over_H";
    const std::optional<double> v = number_at(*f, key);
    if (!v) return {std::nullopt, "DEM failure " + k + " has no " + key};
    return {v, ""};
  }
  auto fit = f->find("spiral_fit");
  if (fit == f->end() || !fit->is_object()) return {std::nullopt, "DEM failure " + k + " has no spiral fit"};
  auto ok = fit->find("ok");
  if (ok != fit->end() && ok->is_boolean() && !ok->get<bool>()) {
    return {std::nullopt, "the spiral fit of DEM failure " + k + " failed" + message_of(*fit)};
  }
  return mechanism_figure(*fit, g.quantity, "the spiral fit of DEM failure " + k);
}

Figure reference_figure(const json& report, const Gate& g) {
  const bool pure = g.reference == GateReference::la;
  // The reference of DEM failure k: the LA failure paired with it by mechanism ("la_index"),
  // or the LA on the DEM's profile before the same event ("index"); a report from before the
  // pairing by mechanism: the reference's failure k.
  const json* d = find_dem_failure(report, g.failure);
  const std::string k = std::to_string(g.failure);
  const json* f = nullptr;
  if (d && d->contains("failure")) {
    const json& key = pure ? (*d)["la_index"] : (*d)["index"];
    if (pure && !key.is_number_integer()) return {std::nullopt, "no LA failure is paired with DEM failure " + k + " by mechanism"};
    if (key.is_number_integer()) f = find_failure(report, pure ? "la" : "la_on_dem_profile", key.get<int>());
  } else {
    f = find_failure(report, pure ? "la" : "la_on_dem_profile", g.failure);
  }
  if (!f) {
    return {std::nullopt, pure ? "no LA failure " + k + " in the report"
                               : "no LA on the DEM profile before DEM failure " + k + " in the report"};
  }
  if (!pure) {
    auto found = f->find("found");
    if (found != f->end() && found->is_boolean() && !found->get<bool>()) {
      return {std::nullopt, "LA on the DEM profile found no mechanism before DEM failure " + k + message_of(*f)};
    }
  }
  const std::string whose = std::string(label(g.reference)) + " failure " + k;
  if (g.quantity == GateQuantity::c_over_gammaH || g.quantity == GateQuantity::L_over_H) {
    const char* key = g.quantity == GateQuantity::c_over_gammaH ? "c_over_gammaH" : "L_over_H";
    const std::optional<double> v = number_at(*f, key);
    if (!v) return {std::nullopt, whose + " has no " + key};
    return {v, ""};
  }
  auto m = f->find("mechanism");
  if (m == f->end() || !m->is_object()) return {std::nullopt, whose + " has no mechanism"};
  return mechanism_figure(*m, g.quantity, "the mechanism of " + whose);
}

// Compare value with reference under the gate's tolerances; fills the outcome's figures and
// passed, and returns the "by how much" part of the message. `pct`: relative errors in %.
std::string judge(const Gate& g, double value, double reference, bool pct, const std::string& unit, GateOutcome& o) {
  o.value = value;
  o.reference = reference;
  const double d = value - reference;
  const double rel = d == 0.0 ? 0.0 : d / reference;  // +-inf against a reference of 0
  bool passed = false;
  std::string by, tol;
  auto rel_text = [&](double r) { return pct ? fmt("%+.1f %%", r * 100.0) : "relative error " + fmt("%+.3g", r); };
  auto rel_tol = [&](double t) { return pct ? fmt("%g %%", t * 100.0) : fmt("%g", t) + " relative"; };
  if (g.tolerance_rel) {
    // Around the error measured over packings (expected_error_rel), else around none.
    const double centre = g.expected_error_rel.value_or(0.0);
    passed = std::abs(rel - centre) <= *g.tolerance_rel;
    o.error = rel;
    o.tolerance = *g.tolerance_rel;
    o.error_kind = "relative";
    by = std::isfinite(rel) ? rel_text(rel) : "relative error undefined against a reference of 0";
    tol = rel_tol(*g.tolerance_rel);
    if (g.expected_error_rel) tol += " around the measured " + rel_text(centre);
  }
  if (g.tolerance_abs) {
    const bool abs_ok = std::abs(d) <= *g.tolerance_abs;
    passed = passed || abs_ok;
    const std::string abs_by = fmt("%+.4g", d) + unit;
    const std::string abs_tol = fmt("%g", *g.tolerance_abs) + unit;
    if (g.tolerance_rel) {
      o.tolerance_abs = *g.tolerance_abs;
      by += ", " + abs_by;
      tol += " or " + abs_tol;
    } else {
      o.error = d;
      o.tolerance = *g.tolerance_abs;
      o.error_kind = "absolute";
      by = abs_by;
      tol = abs_tol;
    }
  }
  if (std::isnan(d)) passed = false;
  o.passed = passed;
  return by + " (tolerance " + tol + ")";
}

GateOutcome evaluate_physics(const GateFile& file, const Gate& g, const json& report) {
  GateOutcome o;
  o.file = file.path.string();
  o.tier = GateTier::physics;
  o.name = g.name;
  o.failure = g.failure;
  o.quantity = std::string(to_string(g.quantity));
  o.against = std::string(to_string(g.reference));
  const std::string head = (g.name_given ? g.name + ": " : std::string()) + "failure " + std::to_string(g.failure) +
                           " " + std::string(label(g.quantity)) + ": ";
  const Figure dem = dem_figure(report, g);
  const Figure ref = reference_figure(report, g);
  if (dem.value) o.value = dem.value;
  if (ref.value) o.reference = ref.value;
  if (!dem.value || !ref.value) {
    std::string why = !dem.value ? dem.why_absent : ref.why_absent;
    if (!dem.value && !ref.value) why += "; " + ref.why_absent;
    o.passed = !g.required;
    o.skipped = !g.required;
    o.message = head + why + (g.required ? "" : " (not required: skipped)");
    return o;
  }
  const bool angle = is_angle(g.quantity);
  const std::string unit = angle ? " deg" : "";
  auto vf = [angle](double v) { return angle ? fmt("%.2f", v) : fmt("%.4g", v); };
  const std::string by = judge(g, *dem.value, *ref.value, true, unit, o);
  o.message = head + "DEM " + vf(*dem.value) + unit + " against " + std::string(label(g.reference)) + " " +
              vf(*ref.value) + unit + ": " + by;
  return o;
}

// The number at an RFC 6901 pointer of the report, or why there is none.
std::optional<double> number_at_pointer(const json& report, const std::string& pointer, std::string& why) {
  try {
    const json::json_pointer ptr(pointer);
    if (!report.contains(ptr)) {
      why = "not in the report";
      return std::nullopt;
    }
    const json& v = report.at(ptr);
    if (!v.is_number()) {
      why = std::string("not a number (") + v.type_name() + ")";
      return std::nullopt;
    }
    return v.get<double>();
  } catch (const json::exception&) {
    why = "not in the report";
    return std::nullopt;
  }
}

GateOutcome evaluate_regression(const GateFile& file, const Gate& g, const json& report) {
  GateOutcome o;
  o.file = file.path.string();
  o.tier = GateTier::regression;
  o.name = g.name;
  o.pointer = g.pointer;
  o.reference = g.value;
  const std::string head = g.name + " (" + g.pointer + "): ";
  std::string why;
  const std::optional<double> found = number_at_pointer(report, g.pointer, why);
  if (!found) {
    o.passed = !g.required;
    o.skipped = !g.required;
    o.message = head + why + (g.required ? "" : " (not required: skipped)");
    return o;
  }
  const double v = *found;
  const std::string by = judge(g, v, g.value, false, "", o);
  o.message = head + dem::format_double(v) + " against stored " + dem::format_double(g.value) + ": " + by;
  return o;
}

}  // namespace

std::vector<GateOutcome> evaluate_gates(const GateFile& file, const json& report) {
  std::vector<GateOutcome> out;
  out.reserve(file.gates.size());
  for (const Gate& g : file.gates) {
    out.push_back(file.tier == GateTier::regression ? evaluate_regression(file, g, report)
                                                    : evaluate_physics(file, g, report));
  }
  return out;
}

bool all_passed(const std::vector<GateOutcome>& outcomes) {
  return std::all_of(outcomes.begin(), outcomes.end(), [](const GateOutcome& o) { return o.passed; });
}

std::string gates_summary(const std::vector<GateOutcome>& outcomes) {
  if (outcomes.empty()) return "no gates";
  std::size_t passed = 0, failed = 0, skipped = 0;
  for (const GateOutcome& o : outcomes) {
    if (o.skipped) {
      ++skipped;
    } else if (o.passed) {
      ++passed;
    } else {
      ++failed;
    }
  }
  std::string s = std::to_string(outcomes.size()) + (outcomes.size() == 1 ? " gate: " : " gates: ") +
                  std::to_string(passed) + " passed, " + std::to_string(failed) + " failed";
  if (skipped > 0) s += ", " + std::to_string(skipped) + " skipped";
  return s;
}

json to_json(const GateOutcome& o) {
  json j = {{"file", o.file}, {"tier", std::string(to_string(o.tier))}, {"name", o.name},
            {"passed", o.passed}, {"skipped", o.skipped}};
  // A non-finite figure (a relative error against 0) is left out: JSON has no inf / nan.
  auto put = [&](const char* key, const std::optional<double>& v) {
    if (v && std::isfinite(*v)) j[key] = *v;
  };
  put("value", o.value);
  put("reference", o.reference);
  put("error", o.error);
  put("tolerance", o.tolerance);
  if (!o.error_kind.empty()) j["error_kind"] = o.error_kind;
  put("tolerance_abs", o.tolerance_abs);
  if (o.tier == GateTier::physics) {
    j["failure"] = o.failure;
    j["quantity"] = o.quantity;
    j["against"] = o.against;
  } else {
    j["pointer"] = o.pointer;
  }
  j["message"] = o.message;
  return j;
}

json gates_to_json(const std::vector<GateOutcome>& outcomes) {
  json a = json::array();
  for (const GateOutcome& o : outcomes) a.push_back(to_json(o));
  return a;
}

// ---- JUnit XML ---------------------------------------------------------------------------

namespace {

// XML 1.0 text / attribute escaping (tabs and newlines as references, controls as '?').
std::string xml_escape(std::string_view s) { return text::escape(s, text::Markup::xml_strict); }

std::string class_name(const GateOutcome& o) {
  std::string stem = fs::path(o.file).stem().string();
  const std::string tier = "." + std::string(to_string(o.tier));
  if (stem.size() >= tier.size() && stem.compare(stem.size() - tier.size(), tier.size(), tier) == 0) return stem;
  return stem + tier;
}

}  // namespace

std::string junit_xml(const std::vector<GateOutcome>& outcomes, const std::string& suite_name, double time_s) {
  // One <testsuite> per (file, tier), in order of first appearance.
  std::vector<std::pair<std::string, std::vector<const GateOutcome*>>> suites;
  for (const GateOutcome& o : outcomes) {
    const std::string key = o.file + "\n" + std::string(to_string(o.tier));
    auto it = std::find_if(suites.begin(), suites.end(), [&](const auto& s) { return s.first == key; });
    if (it == suites.end()) {
      suites.push_back({key, {}});
      it = suites.end() - 1;
    }
    it->second.push_back(&o);
  }
  auto count = [](const std::vector<const GateOutcome*>& v, bool skipped) {
    return std::count_if(v.begin(), v.end(), [&](const GateOutcome* o) { return skipped ? o->skipped : !o->passed; });
  };
  std::vector<const GateOutcome*> all;
  for (const GateOutcome& o : outcomes) all.push_back(&o);
  const std::string time = fmt("%.3f", std::isfinite(time_s) && time_s >= 0.0 ? time_s : 0.0);
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x << "<testsuites name=\"" << xml_escape(suite_name) << "\" tests=\"" << all.size() << "\" failures=\""
    << count(all, false) << "\" errors=\"0\" skipped=\"" << count(all, true) << "\" time=\"" << time << "\">\n";
  for (const auto& [key, v] : suites) {
    x << "  <testsuite name=\"" << xml_escape(class_name(*v.front())) << "\" tests=\"" << v.size()
      << "\" failures=\"" << count(v, false) << "\" errors=\"0\" skipped=\"" << count(v, true)
      << "\" file=\"" << xml_escape(v.front()->file) << "\">\n";
    for (const GateOutcome* o : v) {
      x << "    <testcase name=\"" << xml_escape(o->name) << "\" classname=\"" << xml_escape(class_name(*o))
        << "\" time=\"0\"";
      if (o->passed && !o->skipped) {
        x << "/>\n";
        continue;
      }
      x << ">\n";
      if (o->skipped) {
        x << "      <skipped message=\"" << xml_escape(o->message) << "\"/>\n";
      } else {
        x << "      <failure message=\"" << xml_escape(o->message) << "\" type=\"gate\">" << xml_escape(o->message)
          << "</failure>\n";
      }
      x << "    </testcase>\n";
    }
    x << "  </testsuite>\n";
  }
  x << "</testsuites>\n";
  return x.str();
}

void write_junit(const fs::path& path, const std::vector<GateOutcome>& outcomes, const std::string& suite_name,
                 double time_s) {
  dem::write_text_atomically(path, junit_xml(outcomes, suite_name, time_s));
}

// ---- refresh of a regression tier ---------------------------------------------------------

namespace {

// Byte offset of the start of 1-based `line` in text, or npos.
std::size_t line_start(const std::string& text, std::uint32_t line) {
  std::size_t pos = 0;
  for (std::uint32_t l = 1; l < line; ++l) {
    pos = text.find('\n', pos);
    if (pos == std::string::npos) return pos;
    ++pos;
  }
  return pos;
}

}  // namespace

GateRefresh refresh_regression(const GateFile& file, const json& report) {
  if (file.tier != GateTier::regression) {
    throw std::invalid_argument(file.path.string() + ": only a regression tier gate file is refreshed (this one is " +
                                std::string(to_string(file.tier)) + ")");
  }
  struct Edit {
    std::size_t begin, end;
    std::string text;
  };
  std::vector<Edit> edits;
  GateRefresh out;
  for (const Gate& g : file.gates) {
    std::string why;
    const std::optional<double> found = number_at_pointer(report, g.pointer, why);
    if (!found) {
      out.missing.push_back(g.name + " (" + g.pointer + "): " + why + "; value kept");
      continue;
    }
    const double v = *found;
    // The number's token: from its column (toml++ counts code points from 1) to the next
    // space, comma, brace, bracket or comment.
    std::size_t pos = line_start(file.text, g.value_line);
    if (pos == std::string::npos) throw std::logic_error("refresh_regression: line out of the file's text");
    for (std::uint32_t col = 1; col < g.value_column && pos < file.text.size(); ++pos) {
      if ((static_cast<unsigned char>(file.text[pos + 1]) & 0xC0) != 0x80) ++col;
    }
    std::size_t end = pos;
    while (end < file.text.size() && std::string_view(" \t\r\n,}]#").find(file.text[end]) == std::string_view::npos) ++end;
    const std::string old_text = file.text.substr(pos, end - pos);
    const bool same = v == g.value || (std::isnan(v) && std::isnan(g.value));
    if (same && std::signbit(v) == std::signbit(g.value)) continue;
    std::string new_text = dem::format_double(v);
    edits.push_back({pos, end, new_text});
    out.changes.push_back(g.name + ": " + old_text + " -> " + new_text);
  }
  out.text = file.text;
  std::sort(edits.begin(), edits.end(), [](const Edit& a, const Edit& b) { return a.begin > b.begin; });
  for (const Edit& e : edits) out.text.replace(e.begin, e.end - e.begin, e.text);
  return out;
}

}  // namespace demla::compare
