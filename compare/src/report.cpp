// The report of `demla compare` (report.hpp): report.json -> a list of blocks -> report.md,
// index.html and the CSVs. Both documents render the same blocks, so their content matches.
#include "demla/compare/report.hpp"
#include "demla/text/markup.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "demla/compare/figures.hpp"
#include "demla/compare/progress.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/text/number.hpp"

namespace demla::compare {

namespace fs = std::filesystem;
using nlohmann::json;

// ---- Text helpers -----------------------------------------------------------------------

std::string html_escape(std::string_view s) { return text::escape(s, text::Markup::html); }

std::string markdown_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    switch (ch) {
      case '\\': case '`': case '*': case '_': case '[': case ']': case '<': case '>': case '|': case '&': case '#':
        out += '\\';
        out += ch;
        break;
      case '\n': case '\r': out += ' '; break;
      default: out += ch;
    }
  }
  return out;
}

std::string csv_field(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string out = "\"";
  for (const char ch : text) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
}

std::string base64_encode(std::string_view bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

namespace {

// ---- The document: blocks both renderers share -------------------------------------------

struct Cell {
  std::string text;              // as shown in report.md and index.html
  std::vector<std::string> csv;  // its CSV fields: one value each (a full precision number, a
                                 // 1/0 flag or a text; empty when absent); an interval is two
};
struct Table {
  std::string csv_name;  // "failures.csv", or empty: no CSV for this table
  std::string caption;
  std::vector<std::string> header;
  std::vector<std::string> csv_header;  // identifiers, one per CSV field of a row
  std::vector<std::vector<Cell>> rows;
};
struct Figure {
  std::string title, caption, file, svg;
  std::string embedded;      // the file embedded (file, else svg)
  std::string data_uri;      // the embedded image; empty when missing
  std::string missing_text;  // what the report says instead of the image
};
struct Block {
  enum class Kind { heading, paragraph, table, figure } kind = Kind::paragraph;
  int level = 2;
  std::string text;
  Table table;
  Figure figure;
};

Block heading(int level, std::string text) {
  Block b;
  b.kind = Block::Kind::heading;
  b.level = level;
  b.text = std::move(text);
  return b;
}
Block paragraph(std::string text) {
  Block b;
  b.kind = Block::Kind::paragraph;
  b.text = std::move(text);
  return b;
}

// ---- json access --------------------------------------------------------------------------

const json& at(const json& j, const char* key) {
  static const json none;
  if (!j.is_object()) return none;
  const auto it = j.find(key);
  return it != j.end() ? *it : none;
}
bool has(const json& j, const char* key) { return !at(j, key).is_null(); }
const json& nothing() {
  static const json none;
  return none;
}

std::string text_of(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number_unsigned()) return std::to_string(v.get<unsigned long long>());
  if (v.is_number_float()) return text::number(v.get<double>());
  return v.dump();
}

// Number cells: the shown text at fixed decimals, the CSV at full precision.
constexpr const char* kAbsent = "-";
// Fmt: decimals after the point (fixed), or significant digits (general, %g).
struct Fmt {
  int digits = 4;
  bool general = false;
};
constexpr Fmt fixed(int d) { return {d, false}; }
constexpr Fmt general(int d) { return {d, true}; }
Cell absent() { return {kAbsent, {""}}; }
Cell number_cell(const json& v, Fmt f) {
  if (!v.is_number()) return v.is_null() ? absent() : Cell{text_of(v), {text_of(v)}};
  char buf[64];
  if (f.general)
    std::snprintf(buf, sizeof buf, "%.*g", f.digits, v.get<double>());
  else
    std::snprintf(buf, sizeof buf, "%.*f", f.digits, v.get<double>());
  return {buf, {text_of(v)}};
}
// A relative error (signed fraction) shown in percent; the CSV keeps the fraction.
Cell percent_cell(const json& v) {
  if (!v.is_number()) return v.is_null() ? absent() : Cell{text_of(v), {text_of(v)}};
  char buf[64];
  std::snprintf(buf, sizeof buf, "%+.1f %%", 100.0 * v.get<double>());
  return {buf, {text_of(v)}};
}
Cell text_cell(const json& v) {
  if (v.is_null()) return absent();
  const std::string t = text_of(v);
  return {t, {t}};
}
Cell plain(const std::string& t) { return {t, {t}}; }
// "3 runs", "1 run" for a count in the json (its text and the plural otherwise).
std::string count_of(const json& v, const char* noun) {
  if (v.is_number_integer() && v.get<long long>() >= 0) return counted(v.get<std::size_t>(), noun);
  return text_of(v) + " " + noun + "s";
}
// A flag: shown as `yes`/`no` (or `true`/`false`), 1/0 in the CSV.
Cell flag_cell(const json& v, const char* yes = "yes", const char* no = "no") {
  if (!v.is_boolean()) return v.is_null() ? absent() : text_cell(v);
  return {v.get<bool>() ? yes : no, {v.get<bool>() ? "1" : "0"}};
}
// An interval [lo, hi] of c/(gamma H): "[0.0889, 0.0896]", two CSV fields; or absent.
Cell range_cell(const json& b) {
  if (!(b.is_array() && b.size() == 2 && b[0].is_number() && b[1].is_number())) return {kAbsent, {"", ""}};
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.4f, %.4f]", b[0].get<double>(), b[1].get<double>());
  return {buf, {text_of(b[0]), text_of(b[1])}};
}

// The failures of a section by index (the "index" key, else 1-based position).
std::map<long long, const json*> by_index(const json& failures) {
  std::map<long long, const json*> out;
  if (!failures.is_array()) return out;
  long long pos = 0;
  for (const json& f : failures) {
    ++pos;
    const json& idx = at(f, "index");
    out[idx.is_number_integer() ? idx.get<long long>() : pos] = &f;
  }
  return out;
}
const json& entry(const std::map<long long, const json*>& m, long long k) {
  static const json none;
  const auto it = m.find(k);
  return it == m.end() ? none : *it->second;
}

// ---- Sections -------------------------------------------------------------------------------

void run_section(const json& r, std::vector<Block>& doc) {
  const json& scene = at(r, "scene");
  Table t;
  t.caption = "The run";
  t.header = {"item", "value"};
  t.csv_header = {"item", "value"};
  const auto row = [&](const std::string& k, const json& v, std::optional<Fmt> format = std::nullopt) {
    if (v.is_null()) return;
    t.rows.push_back({plain(k), format ? number_cell(v, *format) : text_cell(v)});
  };
  row("scene", at(scene, "name"));
  row("scene file", at(scene, "file"));
  row("scene sha256", at(scene, "sha256"));
  row("commit", at(r, "commit"));
  row("demla version", at(r, "demla_version"));
  row("generated (UTC)", at(r, "generated_utc"));
  row("calibration", at(scene, "calibration"));
  if (const json& j = at(r, "judged_with"); j.is_object()) row("judged with", at(j, "calibration"));
  const json& m = at(r, "machine");
  if (m.is_object()) {
    std::string s = text_of(at(m, "host"));
    if (has(m, "cpu")) s += (s.empty() ? "" : ", ") + text_of(at(m, "cpu"));
    if (has(m, "cores")) s += (s.empty() ? "" : ", ") + text_of(at(m, "cores")) + " cores";
    t.rows.push_back({plain("machine"), plain(s)});
  } else {
    row("machine", m);
  }
  row("threads", at(r, "threads"));
  row("lambda (radius scale)", at(scene, "lambda"));
  row("particles", at(scene, "particles"));
  row("H (m)", at(scene, "height_m"));
  row("unit weight (kN/m3)", at(scene, "unit_weight_kN_m3"));
  row("phi (deg)", at(scene, "phi_deg"));
  row("beta (deg)", at(scene, "beta_deg"));
  row("tan(phi_mu)", at(scene, "tan_phi_mu"));
  const json& dem = at(r, "dem");
  row("DEM erosion", at(dem, "erosion"));
  row("DEM wall time (s)", at(dem, "wall_time_s"), fixed(1));
  row("DEM stop", at(dem, "stop"));
  row("DEM run folder", at(dem, "run_dir"));
  // The components each phase's step loop was compiled for (dem::step_components).
  const json& comp = at(scene, "components");
  if (comp.is_object()) {
    for (auto it = comp.begin(); it != comp.end(); ++it) row("DEM step loop, " + it.key(), it.value());
  }
  const json& la = at(r, "la");
  row("LA sequence wall time (s)", at(la, "wall_time_s"), fixed(2));
  row("LA sequence stop", at(la, "stop"));
  row("LA on the DEM profile wall time (s)", at(at(r, "la_on_dem_profile"), "wall_time_s"), fixed(2));
  row("report schema", at(r, "schema"));
  if (!t.rows.empty()) {
    Block b;
    b.kind = Block::Kind::table;
    b.table = std::move(t);
    doc.push_back(std::move(b));
  }
}

// Gates: the verdict text, or empty when no gate is listed.
std::string verdict(const json& gates, ReportWritten& w) {
  if (!gates.is_array() || gates.empty()) return "";
  w.gates_present = true;
  std::size_t failed = 0;
  std::string names;
  for (const json& g : gates) {
    const json& p = at(g, "passed");
    if (!(p.is_boolean() && p.get<bool>())) {
      ++failed;
      names += (names.empty() ? "" : ", ") + text_of(at(g, "name"));
    }
  }
  w.all_gates_passed = failed == 0;
  if (failed == 0) return "Verdict: PASSED: every gate holds (" + counted(gates.size(), "gate") + ").";
  return "Verdict: FAILED: " + std::to_string(failed) + " of " + counted(gates.size(), "gate") + " failed: " + names + ".";
}

void failures_section(const json& r, std::vector<Block>& doc) {
  const auto dem = by_index(at(at(r, "dem"), "failures"));
  const auto la = by_index(at(at(r, "la"), "failures"));
  const auto prof = by_index(at(at(r, "la_on_dem_profile"), "failures"));
  const auto pairs = by_index(at(r, "pairs"));
  // One row per DEM event (with none, per LA failure).
  std::set<long long> idx;
  std::vector<const std::map<long long, const json*>*> sources = {&dem};
  if (dem.empty()) sources = {&la, &prof, &pairs};
  for (const auto* m : sources)
    for (const auto& [k, v] : *m) idx.insert(k);
  if (idx.empty()) return;
  Table t;
  t.csv_name = "failures.csv";
  t.caption = "DEM events against the limit analysis (LA: the pure sequence's failure paired with the DEM failure "
              "by mechanism; LA on DEM profile: the LA mechanism on the DEM's own profile before that event; "
              "slips and remnants are not paired). Relative errors are (DEM - LA) / LA.";
  // Events of a record judged by an earlier kind rule were judged again (comparison.cpp).
  const json& kr = at(at(r, "dem"), "kinds_rejudged");
  const json& kr_n = at(kr, "events");
  if (kr_n.is_number_integer() && kr_n.get<int>() > 0)
    t.caption += " Kinds of " + kr_n.dump() + " events re-judged from the record's measures with the \"" +
                 text_of(at(kr, "rule")) + "\" rule (" + at(kr, "changed").dump() + " changed).";
  t.header = {"event",
              "kind",
              "LA failure",
              "DEM c/(gamma H)",
              "DEM c/(gamma H) bracket",
              "LA c/(gamma H)",
              "LA on DEM profile c/(gamma H)",
              "c error vs LA",
              "c error vs LA on DEM profile",
              "DEM c/(gamma H) calibration 95 %",
              "LA c/(gamma H) over the phi band",
              "LA in the DEM calibration band",
              "DEM L/H",
              "LA L/H",
              "LA on DEM profile L/H",
              "L error vs LA",
              "L error vs LA on DEM profile",
              "DEM moving particles",
              "DEM cohesion (kPa)",
              "DEM wall time (s)",
              "LA cascade",
              "LA on DEM profile note",
              "DEM detached area / H^2",
              "DEM crest, older measure (L/H)"};
  // Errors are fractions ((DEM - LA) / LA); intervals are two fields, _lo and _hi.
  t.csv_header = {"index",
                  "kind",
                  "la_index",
                  "dem_c_over_gammaH",
                  "dem_c_over_gammaH_bracket_lo", "dem_c_over_gammaH_bracket_hi",
                  "la_c_over_gammaH",
                  "la_on_dem_profile_c_over_gammaH",
                  "error_c_vs_la",
                  "error_c_vs_la_on_dem_profile",
                  "dem_c_over_gammaH_calibration_ci_lo", "dem_c_over_gammaH_calibration_ci_hi",
                  "la_c_over_gammaH_phi_ci_lo", "la_c_over_gammaH_phi_ci_hi",
                  "la_in_dem_calibration_band",
                  "dem_L_over_H",
                  "la_L_over_H",
                  "la_on_dem_profile_L_over_H",
                  "error_L_vs_la",
                  "error_L_vs_la_on_dem_profile",
                  "dem_moving_particles",
                  "dem_cohesion_kPa",
                  "dem_wall_time_s",
                  "la_cascade",
                  "la_on_dem_profile_note",
                  "dem_detached_area_over_H2",
                  "dem_crest_at_rest_over_H"};
  for (const long long k : idx) {
    const json& d = entry(dem, k);
    // A DEM event paired by mechanism (la_index; null: with none); a report from before: by index.
    const bool paired = d.is_object() && d.contains("la_index");
    const json& li = at(d, "la_index");
    const json& l = !paired ? entry(la, k) : li.is_number_integer() ? entry(la, li.get<long long>()) : nothing();
    const std::string kind = !d.is_object() ? std::string() : has(d, "kind") ? text_of(at(d, "kind")) : std::string("failure");
    const json& p = kind == "failure" || !paired ? entry(prof, k) : nothing();
    const json& e = at(entry(pairs, k), "errors");
    const Cell bracket = range_cell(at(d, "c_bracket"));
    std::string note = text_of(at(p, "message"));
    if (at(p, "found").is_boolean() && !at(p, "found").get<bool>())
      note = "not found" + (note.empty() ? std::string() : ": " + note);
    t.rows.push_back({plain(std::to_string(k)), kind.empty() ? absent() : plain(kind),
                      paired ? text_cell(li) : text_cell(at(l, "index")),
                      number_cell(at(d, "c_over_gammaH"), fixed(4)), bracket,
                      number_cell(at(l, "c_over_gammaH"), fixed(4)), number_cell(at(p, "c_over_gammaH"), fixed(4)),
                      percent_cell(at(e, "c_over_gammaH_vs_la")),
                      percent_cell(at(e, "c_over_gammaH_vs_la_on_dem_profile")),
                      range_cell(at(d, "c_over_gammaH_calibration_ci")), range_cell(at(l, "c_over_gammaH_phi_ci")),
                      flag_cell(at(e, "la_in_dem_calibration_band")),
                      number_cell(at(d, "L_over_H"), fixed(3)), number_cell(at(l, "L_over_H"), fixed(3)),
                      number_cell(at(p, "L_over_H"), fixed(3)), percent_cell(at(e, "L_over_H_vs_la")),
                      percent_cell(at(e, "L_over_H_vs_la_on_dem_profile")), text_cell(at(d, "moving_particles")),
                      number_cell(at(d, "cohesion_kPa"), fixed(1)), number_cell(at(d, "wall_time_s"), fixed(1)),
                      flag_cell(at(l, "cascade"), "true", "false"), note.empty() ? absent() : plain(note),
                      number_cell(at(d, "detached_area_over_H2"), fixed(4)), number_cell(at(d, "crest_at_rest_over_H"), fixed(3))});
  }
  doc.push_back(heading(2, "Failures"));
  Block bl;
  bl.kind = Block::Kind::table;
  bl.table = std::move(t);
  doc.push_back(std::move(bl));
  // What the calibration alone leaves uncertain (comparison.hpp calibration_band).
  const json& cb = at(r, "calibration_band");
  if (cb.is_object() && at(cb, "c_rel_ci").is_array() && at(cb, "phi_ci_deg").is_array()) {
    const json& c = at(cb, "c_rel_ci");
    const json& p = at(cb, "phi_ci_deg");
    char buf[640];
    std::snprintf(buf, sizeof buf,
                  "The calibration's own 95 %% bands at this cliff's tan(phi_mu) = %.4f (the laws refitted from %s): "
                  "c per c_mu %+.1f %% / %+.1f %%, so each DEM c/(gamma H) lies in the band of its column; "
                  "phi %.2f to %.2f deg, over which the LA's c/(gamma H) spans its column. A DEM-LA difference "
                  "inside these bands is not resolved by this calibration.",
                  at(cb, "tan_phi_mu").get<double>(), text_of(at(cb, "fit_file")).c_str(), 100.0 * c[0].get<double>(),
                  100.0 * c[1].get<double>(), p[0].get<double>(), p[1].get<double>());
    doc.push_back(paragraph(buf));
  }
}

void spirals_section(const json& r, std::vector<Block>& doc) {
  const auto dem = by_index(at(at(r, "dem"), "failures"));
  const auto la = by_index(at(at(r, "la"), "failures"));
  const auto prof = by_index(at(at(r, "la_on_dem_profile"), "failures"));
  const auto pairs = by_index(at(r, "pairs"));
  std::set<long long> idx;
  for (const auto& [k, v] : dem)
    if (has(*v, "spiral_fit")) idx.insert(k);
  for (const auto* m : {&la, &prof})
    for (const auto& [k, v] : *m)
      if (has(*v, "mechanism")) idx.insert(k);
  if (idx.empty()) return;
  Table t;
  t.csv_name = "spirals.csv";
  t.caption = "Log spirals: the spiral fitted to the DEM velocity field at onset against the LA mechanisms (LA frame: "
              "origin at the toe of the original cliff, lengths over H, angles in radians).";
  t.header = {"failure", "source", "centre x/H", "centre y/H", "r0/H", "theta0 (rad)", "thetah (rad)", "tan(phi)",
              "r0 error vs LA", "fit rms/H", "fit points", "note"};
  t.csv_header = {"index", "source", "centre_x_over_H", "centre_y_over_H", "r0_over_H", "theta0_rad", "thetah_rad",
                  "tan_phi", "error_r0_vs_la", "fit_rms_over_H", "fit_points", "note"};
  const auto add = [&](long long k, const std::string& source, const json& m, const json& r0_error, bool fit) {
    if (m.is_null()) return;
    const json& c = at(m, "centre_over_H");
    const json cx = c.is_array() && c.size() == 2 ? c[0] : json();
    const json cy = c.is_array() && c.size() == 2 ? c[1] : json();
    std::string note = text_of(at(m, "message"));
    if (fit && at(m, "ok").is_boolean() && !at(m, "ok").get<bool>())
      note = "fit failed" + (note.empty() ? std::string() : ": " + note);
    t.rows.push_back({plain(std::to_string(k)), plain(source), number_cell(cx, fixed(3)), number_cell(cy, fixed(3)),
                      number_cell(at(m, "r0_over_H"), fixed(3)), number_cell(at(m, "theta0_rad"), fixed(3)),
                      number_cell(at(m, "thetah_rad"), fixed(3)), number_cell(at(m, "tan_phi"), fixed(3)),
                      percent_cell(r0_error), fit ? number_cell(at(m, "rms_over_H"), fixed(4)) : absent(),
                      fit ? text_cell(at(m, "points")) : absent(), note.empty() ? absent() : plain(note)});
  };
  for (const long long k : idx) {
    add(k, "DEM fit", at(entry(dem, k), "spiral_fit"), at(at(entry(pairs, k), "errors"), "spiral_r0_vs_la"), true);
    add(k, "LA", at(entry(la, k), "mechanism"), json(), false);
    add(k, "LA on DEM profile", at(entry(prof, k), "mechanism"), json(), false);
  }
  doc.push_back(heading(2, "Spiral fit against the LA mechanism"));
  Block bl;
  bl.kind = Block::Kind::table;
  bl.table = std::move(t);
  doc.push_back(std::move(bl));
}

void gates_section(const json& r, const std::string& verdict_text, std::vector<Block>& doc) {
  const json& gates = at(r, "gates");
  if (!gates.is_array() || gates.empty()) return;
  Table t;
  t.csv_name = "gates.csv";
  t.caption = "Gates (error = (value - reference) / reference unless the gate file says otherwise).";
  t.header = {"gate", "file", "tier", "result", "value", "reference", "error", "tolerance", "message"};
  t.csv_header = {"name", "file", "tier", "passed", "value", "reference", "error", "tolerance", "message"};
  for (const json& g : gates) {
    const json& p = at(g, "passed");
    const bool passed = p.is_boolean() && p.get<bool>();
    t.rows.push_back({text_cell(at(g, "name")), text_cell(at(g, "file")), text_cell(at(g, "tier")),
                      Cell{passed ? "passed" : "FAILED", {passed ? "1" : "0"}}, number_cell(at(g, "value"), general(6)),
                      number_cell(at(g, "reference"), general(6)), number_cell(at(g, "error"), general(4)),
                      number_cell(at(g, "tolerance"), general(4)), text_cell(at(g, "message"))});
  }
  doc.push_back(heading(2, "Gates"));
  doc.push_back(paragraph(verdict_text));
  Block bl;
  bl.kind = Block::Kind::table;
  bl.table = std::move(t);
  doc.push_back(std::move(bl));
}

double mean_abs(const json& a) {
  if (!a.is_array()) return std::nan("");
  double s = 0.0;
  std::size_t n = 0;
  for (const json& v : a)
    if (v.is_number() && std::isfinite(v.get<double>())) {
      s += std::fabs(v.get<double>());
      ++n;
    }
  return n ? s / static_cast<double>(n) : std::nan("");
}

void ladder_section(const json& r, std::vector<Block>& doc) {
  const json& rungs = at(at(r, "ladder"), "rungs");
  if (!rungs.is_array() || rungs.empty()) return;
  // Pareto membership when the rung does not say: on (wall time, |first-failure c error|).
  std::vector<TimeErrorPoint> pts;
  for (const json& g : rungs) {
    double e = at(g, "error_c_first").is_number() ? at(g, "error_c_first").get<double>() : std::nan("");
    const json& rel = at(g, "error_c_rel");
    if (std::isnan(e) && rel.is_array() && !rel.empty() && rel[0].is_number()) e = rel[0].get<double>();
    const double time = at(g, "wall_time_s").is_number() ? at(g, "wall_time_s").get<double>() : std::nan("");
    pts.push_back({time, std::fabs(e)});
  }
  const std::vector<std::size_t> front = pareto_front(pts);
  const std::set<std::size_t> on_front(front.begin(), front.end());
  Table t;
  t.csv_name = "ladder.csv";
  t.caption = "Error against run time: one rung per resolution or setting. Errors are the DEM's relative errors "
              "against the pure LA sequence; Pareto: no other rung is both faster and more accurate (first failure).";
  t.header = {"rung", "lambda", "particles", "wall time (s)", "c error, first failure", "mean |c error|",
              "mean |L error|", "c errors per failure", "Pareto front", "settings"};
  // The errors per failure: one CSV field each, error_c_rel_1 .. _N over the longest list.
  std::size_t per_failure = 1;
  for (const json& g : rungs)
    if (at(g, "error_c_rel").is_array()) per_failure = std::max(per_failure, at(g, "error_c_rel").size());
  t.csv_header = {"name", "lambda", "particles", "wall_time_s", "error_c_first", "mean_abs_error_c", "mean_abs_error_L"};
  for (std::size_t k = 1; k <= per_failure; ++k) t.csv_header.push_back("error_c_rel_" + std::to_string(k));
  t.csv_header.insert(t.csv_header.end(), {"pareto", "settings"});
  for (std::size_t i = 0; i < rungs.size(); ++i) {
    const json& g = rungs[i];
    Cell per{"", {}};
    const json& rel = at(g, "error_c_rel");
    if (rel.is_array()) {
      for (const json& v : rel) {
        const Cell c = percent_cell(v);
        per.text += (per.text.empty() ? "" : "; ") + c.text;
        per.csv.push_back(c.csv.front());
      }
    }
    if (per.text.empty()) per.text = kAbsent;
    per.csv.resize(per_failure);
    const double mc = mean_abs(rel), ml = mean_abs(at(g, "error_L_rel"));
    const json& p = at(g, "pareto");
    const bool pareto = p.is_boolean() ? p.get<bool>() : on_front.count(i) > 0;
    json first = at(g, "error_c_first");
    if (first.is_null() && rel.is_array() && !rel.empty()) first = rel[0];
    t.rows.push_back({text_cell(at(g, "name")), text_cell(at(g, "lambda")), text_cell(at(g, "particles")),
                      number_cell(at(g, "wall_time_s"), fixed(1)), percent_cell(first),
                      std::isnan(mc) ? absent() : percent_cell(json(mc)), std::isnan(ml) ? absent() : percent_cell(json(ml)),
                      per, flag_cell(json(pareto)), has(g, "settings") ? plain(at(g, "settings").dump()) : absent()});
  }
  doc.push_back(heading(2, "Error against run time (ladder)"));
  Block bl;
  bl.kind = Block::Kind::table;
  bl.table = std::move(t);
  doc.push_back(std::move(bl));
  // The scatter over packings per lambda (ladder_by_lambda), when the ladder has it.
  const json& by = at(at(r, "ladder"), "by_lambda");
  if (!by.is_array() || by.empty()) return;
  Table s;
  s.csv_name = "ladder_by_lambda.csv";
  s.caption = "The first failure's c/(gamma H) error against the pure LA sequence per lambda, over the packings "
              "(--ladder-seeds): mean with its 95 % Student-t interval, sample standard deviation, range, root mean "
              "square (what one run is off by); and the mean L/H error and DEM wall time.";
  s.header = {"lambda", "runs", "mean c error", "95 % low", "95 % high", "sd", "min", "max", "rms",
              "mean L error", "mean wall time (s)"};
  s.csv_header = {"lambda", "runs", "mean_error_c_first", "ci95_low_error_c_first", "ci95_high_error_c_first",
                  "sd_error_c_first", "min_error_c_first", "max_error_c_first", "rms_error_c_first",
                  "mean_error_L_first", "mean_wall_time_s"};
  for (const json& g : by) {
    s.rows.push_back({text_cell(at(g, "lambda")), text_cell(at(g, "runs")), percent_cell(at(g, "mean_error_c_first")),
                      percent_cell(at(g, "ci95_low_error_c_first")), percent_cell(at(g, "ci95_high_error_c_first")),
                      percent_cell(at(g, "sd_error_c_first")),
                      percent_cell(at(g, "min_error_c_first")), percent_cell(at(g, "max_error_c_first")),
                      percent_cell(at(g, "rms_error_c_first")),
                      at(g, "mean_error_L_first").is_number() ? percent_cell(at(g, "mean_error_L_first")) : absent(),
                      number_cell(at(g, "mean_wall_time_s"), fixed(1))});
  }
  Block sb;
  sb.kind = Block::Kind::table;
  sb.table = std::move(s);
  doc.push_back(std::move(sb));
  // The trend (ladder_trend) in one sentence under the table.
  const json& tr = at(at(r, "ladder"), "trend");
  if (!tr.is_object() || !at(tr, "verdict").is_string()) return;
  std::string text = "Does the error fall as lambda falls? " + at(tr, "verdict").get<std::string>() + ": the least-squares slope of each "
                     "packing's |first-failure c/(gamma H) error| on log10(lambda), over " +
                     count_of(at(tr, "points"), "run") + " at " + count_of(at(tr, "lambdas"), "lambda");
  if (at(tr, "slope_per_decade").is_number()) {
    text += ", is " + percent_cell(at(tr, "slope_per_decade")).text + " per decade of lambda (95 % interval " +
            percent_cell(at(tr, "slope_ci95_low")).text + " to " + percent_cell(at(tr, "slope_ci95_high")).text +
            "; positive: the error is larger at coarser lambda)";
  }
  doc.push_back(paragraph(text + "."));
}

void stability_section(const json& r, std::vector<Block>& doc) {
  const json& cases = at(at(r, "stability"), "cases");
  if (!cases.is_array() || cases.empty()) return;
  Table t;
  t.csv_name = "stability.csv";
  t.caption = "Stability on stiff and extreme cases: each case runs clean or stops with a named reason.";
  t.header = {"side", "case", "status", "reason", "wall time (s)", "detail"};
  t.csv_header = {"side", "name", "status", "reason", "wall_time_s", "detail"};
  std::size_t clean = 0;
  for (const json& c : cases) {
    if (text_of(at(c, "status")) == "clean") ++clean;
    t.rows.push_back({text_cell(at(c, "side")), text_cell(at(c, "name")), text_cell(at(c, "status")),
                      text_cell(at(c, "reason")), number_cell(at(c, "wall_time_s"), fixed(2)),
                      text_cell(at(c, "detail"))});
  }
  doc.push_back(heading(2, "Stability"));
  doc.push_back(paragraph(std::to_string(clean) + " of " + counted(cases.size(), "case ran", "cases ran") +
                          " clean; the others stopped with the reason given."));
  Block bl;
  bl.kind = Block::Kind::table;
  bl.table = std::move(t);
  doc.push_back(std::move(bl));
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string mime_of(const fs::path& p) {
  std::string ext = p.extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (ext == ".png") return "image/png";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  return "application/octet-stream";
}

bool usable_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && fs::file_size(p, ec) > 0;
}

// The calibration the report judges with when it is not the scene's (comparison.hpp
// judged_calibration), in a sentence; empty otherwise.
std::string judged_text(const json& r) {
  const json& j = at(r, "judged_with");
  if (!j.is_object()) return {};
  char buf[640];
  std::snprintf(buf, sizeof buf,
                "Judged with the calibration %s, not the scene's (%s, which made the runs' micro parameters): the "
                "runs' tan(phi_mu) is phi = %.2f deg in it (the scene's %.2f deg), where every LA reference is "
                "computed, and each DEM c/(gamma H) is the run's times %.4f, its c per c_mu over the scene "
                "calibration's; the calibration bands are its own.",
                text_of(at(j, "calibration")).c_str(), text_of(at(j, "scene_calibration")).c_str(),
                at(j, "phi_deg").get<double>(), at(j, "scene_phi_deg").get<double>(), at(j, "c_factor").get<double>());
  return buf;
}

// The verdict over the packings (verdict.hpp): per failure, quantity and reference, the DEM
// mean with its interval, the reference, the error with its interval and the word.
void verdicts_section(const json& r, std::vector<Block>& doc) {
  const json& v = at(r, "verdicts");
  if (!v.is_array() || v.empty()) return;
  const json& pk = at(r, "packings");
  doc.push_back(heading(2, "Verdict: DEM against limit analysis"));
  std::string intro = "Over " + count_of(at(pk, "packings"), "packing") + "; targets: c/(gamma H) " +
                      text_of(at(at(pk, "targets"), "c_over_gammaH")) + ", L/H " +
                      text_of(at(at(pk, "targets"), "L_over_H")) + " (relative). " + text_of(at(pk, "method")) + ".";
  doc.push_back(paragraph(intro));
  if (const std::string j = judged_text(r); !j.empty()) doc.push_back(paragraph(j));
  Table t;
  t.caption = "Verdict per DEM failure (slips and remnants not paired)";
  t.csv_name = "verdicts.csv";
  t.header = {"failure", "quantity", "reference", "packings", "DEM mean", "DEM 95 % interval", "reference", "error",
              "error 95 % interval", "verdict", "LA's own L window (1 %) as error"};
  t.csv_header = {"failure", "quantity", "reference", "packings", "dem_mean", "ci_lo", "ci_hi", "reference_mean",
                  "error", "error_ci_lo", "error_ci_hi", "verdict", "la_window_error_lo", "la_window_error_hi"};
  // An interval of errors, in %: "[-21.6, +19.9] %", two CSV fields (fractions).
  auto error_range = [](const json& ec) -> Cell {
    if (!(ec.is_array() && ec.size() == 2 && ec[0].is_number() && ec[1].is_number())) return {kAbsent, {"", ""}};
    char buf[96];
    std::snprintf(buf, sizeof buf, "[%+.1f, %+.1f] %%", 100 * ec[0].get<double>(), 100 * ec[1].get<double>());
    return {buf, {text_of(ec[0]), text_of(ec[1])}};
  };
  for (const json& e : v) {
    const Cell eci = error_range(at(e, "error_ci"));
    t.rows.push_back({text_cell(at(e, "failure")), text_cell(at(e, "quantity")), text_cell(at(e, "reference")),
                      text_cell(at(e, "packings")), number_cell(at(e, "dem_mean"), fixed(4)),
                      range_cell(json::array({at(e, "ci_lo"), at(e, "ci_hi")})), number_cell(at(e, "reference_mean"), fixed(4)),
                      percent_cell(at(e, "error")), eci, text_cell(at(e, "verdict")), error_range(at(e, "la_window_error"))});
  }
  Block b;
  b.kind = Block::Kind::table;
  b.table = std::move(t);
  doc.push_back(std::move(b));
}

// Under the weathering fronts (fronts_compare.hpp): the DEM's events beside the LA's failures in
// time, the wedges paired by mechanism, the scratch retreat as a rate against the fronts' speeds.
void fronts_section(const json& r, std::vector<Block>& doc) {
  const json& d = at(r, "dem_fronts");
  if (!d.is_object()) return;
  const json& f = at(r, "fronts");
  const json& la = at(r, "la_fronts");
  const auto g = [](const json& v, int digits = 4) { return number_cell(v, general(digits)).text; };
  doc.push_back(heading(2, "Weathering fronts: DEM against limit analysis in time"));
  doc.push_back(paragraph(
      "Fronts: c_ini " + g(at(f, "c_ini_kPa")) + " kPa, vx " + g(at(f, "vx_m_per_yr")) + " m/yr, vy " +
      g(at(f, "vy_m_per_yr")) + " m/yr, vD " + g(at(f, "vD_per_yr")) + " /yr (ramps delta_x " +
      g(at(f, "delta_x_m")) + " m, delta_y " + g(at(f, "delta_y_m")) + " m), time scale C " +
      g(at(f, "time_scale_C")) + ". DEM: " + count_of(at(d, "wedges"), "wedge") + ", " +
      count_of(at(d, "scratches"), "scratch event") + " to " + g(at(d, "time_yr")) + " yr (" +
      text_of(at(d, "stop_message")) + "). LA (phi " + g(at(la, "phi_deg")) + " deg): " + text_of(at(la, "stop")) +
      ". Wedges are paired by the overlap of their crest retreat spans (a DEM wedge's bonded crest, where the unmoved cliff "
      "begins, or the surface's crest when no bonded top disc is left; the surface's crest beside it); errors are (DEM - LA) / LA."));
  Table p;
  p.caption = "Wedges: DEM events against LA failures";
  p.csv_name = "fronts_pairs.csv";
  p.header = {"DEM event", "LA failure", "DEM t (yr)", "LA t (yr)", "time error", "DEM L/H", "LA L/H", "L/H error",
              "DEM L/H (surface)", "L/H error (surface)"};
  p.csv_header = {"dem_index", "la_index", "dem_time_yr", "la_time_yr", "time_error_rel", "dem_L_over_H", "la_L_over_H",
                  "L_error_rel", "dem_L_surface_over_H", "L_surface_error_rel"};
  for (const json& e : at(r, "fronts_pairs"))
    p.rows.push_back({text_cell(at(e, "dem_index")), text_cell(at(e, "la_index")), number_cell(at(e, "dem_time_yr"), general(5)),
                      number_cell(at(e, "la_time_yr"), general(5)), percent_cell(at(e, "time_error_rel")),
                      number_cell(at(e, "dem_L_over_H"), fixed(3)), number_cell(at(e, "la_L_over_H"), fixed(3)),
                      percent_cell(at(e, "L_error_rel")), number_cell(at(e, "dem_L_surface_over_H"), fixed(3)),
                      percent_cell(at(e, "L_surface_error_rel"))});
  if (p.rows.empty()) doc.push_back(paragraph("No DEM wedge event overlaps an LA failure's retreat span."));
  else {
    Block b;
    b.kind = Block::Kind::table;
    b.table = std::move(p);
    doc.push_back(std::move(b));
  }
  const json& rt = at(r, "fronts_rates");
  if (rt.is_object())
    doc.push_back(paragraph("Retreat rate: the DEM's surface crest " + g(at(rt, "dem_crest_retreat_m_per_yr"), 3) +
                            " m/yr (least squares over " + text_of(at(rt, "points")) + " series points, " +
                            g(at(rt, "from_yr"), 3) + " to " + g(at(rt, "to_yr"), 3) + " yr), " +
                            g(at(rt, "dem_over_vx"), 3) + " x vx, " + g(at(rt, "dem_over_vy"), 3) +
                            " x vy; the LA's ravelling crest rate (vx + vy cot phi, after a cohesionless layer) " +
                            g(at(rt, "la_crest_retreat_m_per_yr"), 3) + " m/yr (DEM / LA " +
                            g(at(rt, "dem_over_la"), 3) + ")."));
  Table t;
  t.caption = "DEM events and LA failures in time";
  t.csv_name = "fronts_events.csv";
  t.header = {"source", "index", "t (yr)", "kind", "L/H (surface crest for the DEM)", "DEM bonded crest L/H", "detached or block (H^2)"};
  t.csv_header = {"source", "index", "time_yr", "kind", "L_over_H", "bonded_L_over_H", "area_over_H2"};
  for (const json& e : at(d, "events"))
    t.rows.push_back({plain("DEM"), text_cell(at(e, "index")), number_cell(at(e, "time_yr"), general(5)),
                      text_cell(at(e, "kind")), number_cell(at(e, "L_surface_over_H"), fixed(3)),
                      number_cell(at(e, "L_over_H"), fixed(3)), number_cell(at(e, "detached_area_over_H2"), fixed(4))});
  for (const json& e : at(la, "failures"))
    t.rows.push_back({plain("LA"), text_cell(at(e, "index")), number_cell(at(e, "time_yr"), general(5)),
                      plain(at(e, "cascade").is_boolean() && at(e, "cascade").get<bool>() ? "cascade" : "wedge"),
                      number_cell(at(e, "L_over_H"), fixed(3)), absent(), number_cell(at(e, "block_area_over_H2"), fixed(4))});
  if (const json& c = at(la, "cohesionless_layer"); c.is_object())
    t.rows.push_back({plain("LA"), plain("-"), number_cell(at(c, "onset_time_yr"), general(5)), plain("cohesionless layer"),
                      number_cell(at(c, "L_over_H"), fixed(3)), absent(), absent()});
  Block b;
  b.kind = Block::Kind::table;
  b.table = std::move(t);
  doc.push_back(std::move(b));
}

// first_only: the sequence figure (the paper's figure 24) alone, shown under the verdict;
// else every other figure.
void figures_section(const fs::path& dir, const json& r, std::vector<Block>& doc, ReportWritten& w, bool first_only = false) {
  const json& figs = at(r, "figures");
  if (!figs.is_array() || figs.empty()) return;
  auto is_sequence = [](const json& f) { return text_of(at(f, "file")).rfind("sequence.", 0) == 0; };
  if (!first_only) doc.push_back(heading(2, "Figures"));
  for (const json& f : figs) {
    if (is_sequence(f) != first_only) continue;
    Figure fig;
    fig.file = text_of(at(f, "file"));
    fig.svg = text_of(at(f, "svg"));
    fig.title = text_of(at(f, "title"));
    if (fig.title.empty()) fig.title = fig.file.empty() ? fig.svg : fig.file;
    fig.caption = text_of(at(f, "caption"));
    const auto path_of = [&](const std::string& name) {
      const fs::path p(name);
      return p.is_absolute() ? p : dir / p;
    };
    // The PNG (or whatever "file" names) first, else the SVG: the one embedded.
    for (const std::string& name : {fig.file, fig.svg}) {
      if (name.empty() || !usable_file(path_of(name))) continue;
      fig.data_uri = "data:" + mime_of(name) + ";base64," + base64_encode(read_bytes(path_of(name)));
      fig.embedded = name;
      break;
    }
    if (fig.data_uri.empty()) {
      const std::string listed = fig.file.empty() ? fig.svg : fig.file;
      w.missing_figures.push_back(listed);
      fig.missing_text = "Figure missing: the file " + (listed.empty() ? std::string("(none named)") : listed) +
                         " is not in the report folder";
      const std::string note = text_of(at(f, "note"));
      fig.missing_text += note.empty() ? std::string(".") : " (" + note + ").";
    }
    Block b;
    b.kind = Block::Kind::figure;
    b.figure = std::move(fig);
    doc.push_back(std::move(b));
  }
}

// ---- Renderers -------------------------------------------------------------------------------

// A relative file name as a URL path: bytes outside [A-Za-z0-9._~/-] percent-encoded.
std::string url_path(const std::string& name) {
  std::string out;
  for (const char ch : name) {
    const unsigned char u = static_cast<unsigned char>(ch);
    if (std::isalnum(u) || ch == '.' || ch == '_' || ch == '~' || ch == '/' || ch == '-') {
      out += ch;
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", u);
      out += buf;
    }
  }
  return out;
}

std::string render_markdown(const std::vector<Block>& doc) {
  std::string md;
  for (const Block& b : doc) {
    switch (b.kind) {
      case Block::Kind::heading: md += std::string(static_cast<std::size_t>(b.level), '#') + ' ' + markdown_escape(b.text) + "\n\n"; break;
      case Block::Kind::paragraph: md += markdown_escape(b.text) + "\n\n"; break;
      case Block::Kind::table: {
        const Table& t = b.table;
        md += "**" + markdown_escape(t.caption) + "**";
        if (!t.csv_name.empty()) md += " (CSV: [" + markdown_escape(t.csv_name) + "](" + url_path(t.csv_name) + "))";
        md += "\n\n|";
        for (const std::string& h : t.header) md += ' ' + markdown_escape(h) + " |";
        md += "\n|";
        for (std::size_t i = 0; i < t.header.size(); ++i) md += "---|";
        md += '\n';
        for (const auto& row : t.rows) {
          md += '|';
          for (const Cell& c : row) md += ' ' + markdown_escape(c.text) + " |";
          md += '\n';
        }
        md += '\n';
        break;
      }
      case Block::Kind::figure: {
        const Figure& f = b.figure;
        md += "### " + markdown_escape(f.title) + "\n\n";
        if (f.missing_text.empty()) {
          md += "![" + markdown_escape(f.title) + "](" + url_path(f.embedded) + ")\n\n";
        } else {
          md += markdown_escape(f.missing_text) + "\n\n";
        }
        if (!f.caption.empty()) md += markdown_escape(f.caption) + "\n\n";
        if (!f.svg.empty() && f.missing_text.empty())
          md += "SVG: [" + markdown_escape(f.svg) + "](" + url_path(f.svg) + ")\n\n";
        break;
      }
    }
  }
  return md;
}

constexpr const char* kStyle =
    "body{font-family:sans-serif;margin:1.5em;max-width:110em;color:#222}"
    "table{border-collapse:collapse;margin:0.5em 0 1.5em 0;font-size:0.9em}"
    "caption{text-align:left;font-weight:bold;padding:0.3em 0}"
    "th,td{border:1px solid #bbb;padding:0.25em 0.5em;text-align:left;vertical-align:top}"
    "th{background:#eef}tr:nth-child(even) td{background:#f8f8f8}"
    "figure{margin:1em 0 2em 0}figure img{max-width:100%;border:1px solid #ddd}"
    ".missing{color:#a00;font-weight:bold}figcaption{max-width:60em}";

// Marks each image once the page has loaded (see report.hpp); a broken one is also a console
// error, so a browser's log shows it.
constexpr const char* kScript =
    "window.addEventListener('load',function(){var im=document.images,ok=0;"
    "for(var i=0;i<im.length;++i){var g=im[i].complete&&im[i].naturalWidth>0;"
    "im[i].setAttribute('data-ok',g?'1':'0');if(g)++ok;"
    "else console.error('demla report: figure not rendered: '+im[i].alt);}"
    "document.body.setAttribute('data-images-ok',ok+'/'+im.length);});";

std::string render_html(const std::vector<Block>& doc, const std::string& title) {
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
                  html_escape(title) + "</title>\n<style>" + kStyle + "</style>\n<script>" + kScript +
                  "</script>\n</head>\n<body>\n";
  for (const Block& b : doc) {
    switch (b.kind) {
      case Block::Kind::heading: {
        const std::string tag = "h" + std::to_string(b.level);
        h += "<" + tag + ">" + html_escape(b.text) + "</" + tag + ">\n";
        break;
      }
      case Block::Kind::paragraph: h += "<p>" + html_escape(b.text) + "</p>\n"; break;
      case Block::Kind::table: {
        const Table& t = b.table;
        h += "<table";
        if (!t.csv_name.empty()) h += " id=\"" + html_escape(fs::path(t.csv_name).stem().string()) + "\"";
        h += ">\n<caption>" + html_escape(t.caption);
        if (!t.csv_name.empty())
          h += " (CSV: <a href=\"" + html_escape(url_path(t.csv_name)) + "\">" + html_escape(t.csv_name) + "</a>)";
        h += "</caption>\n<thead><tr>";
        for (const std::string& c : t.header) h += "<th>" + html_escape(c) + "</th>";
        h += "</tr></thead>\n<tbody>\n";
        for (const auto& row : t.rows) {
          h += "<tr>";
          for (const Cell& c : row) h += "<td>" + html_escape(c.text) + "</td>";
          h += "</tr>\n";
        }
        h += "</tbody>\n</table>\n";
        break;
      }
      case Block::Kind::figure: {
        const Figure& f = b.figure;
        h += "<h3>" + html_escape(f.title) + "</h3>\n<figure>\n";
        if (f.missing_text.empty())
          h += "<img src=\"" + f.data_uri + "\" alt=\"" + html_escape(f.title) + "\">\n";
        else
          h += "<p class=\"missing\">" + html_escape(f.missing_text) + "</p>\n";
        if (!f.caption.empty()) h += "<figcaption>" + html_escape(f.caption) + "</figcaption>\n";
        h += "</figure>\n";
        if (!f.svg.empty() && f.missing_text.empty())
          h += "<p>SVG: <a href=\"" + html_escape(url_path(f.svg)) + "\">" + html_escape(f.svg) + "</a></p>\n";
        break;
      }
    }
  }
  return h + "</body>\n</html>\n";
}

// The header's identifiers, then each row's fields (a cell gives as many as its column's
// identifiers); a row that does not fill the header is a bug of its section.
std::string render_csv(const Table& t) {
  std::string out;
  for (std::size_t i = 0; i < t.csv_header.size(); ++i) {
    if (i) out += ',';
    out += csv_field(t.csv_header[i]);
  }
  out += '\n';
  for (const auto& row : t.rows) {
    std::size_t n = 0;
    for (const Cell& c : row) {
      for (const std::string& f : c.csv) {
        if (n++) out += ',';
        out += csv_field(f);
      }
    }
    if (n != t.csv_header.size())
      throw std::logic_error(t.csv_name + ": a row of " + std::to_string(n) + " fields under " +
                             std::to_string(t.csv_header.size()) + " identifiers");
    out += '\n';
  }
  return out;
}

}  // namespace

ReportWritten write_report(const fs::path& dir, const json& report) {
  fs::create_directories(dir);
  ReportWritten w;
  std::vector<Block> doc;
  const std::string name = text_of(at(at(report, "scene"), "name"));
  const std::string title = "demla compare" + (name.empty() ? std::string() : ": " + name);
  doc.push_back(heading(1, title));
  const std::string verdict_text = verdict(at(report, "gates"), w);
  if (!verdict_text.empty()) doc.push_back(paragraph(verdict_text));
  // The answer first: the verdict and the paper's figure 24; the provenance last.
  verdicts_section(report, doc);
  fronts_section(report, doc);
  figures_section(dir, report, doc, w, true);
  failures_section(report, doc);
  spirals_section(report, doc);
  gates_section(report, verdict_text, doc);
  ladder_section(report, doc);
  stability_section(report, doc);
  figures_section(dir, report, doc, w);
  doc.push_back(heading(2, "Provenance"));
  run_section(report, doc);

  const auto put = [&](const std::string& file, const std::string& text) {
    dem::write_text_atomically(dir / file, text);
    w.files.push_back(dir / file);
  };
  put("report.json", report.dump(2) + "\n");
  put("report.md", render_markdown(doc));
  put("index.html", render_html(doc, title));
  std::set<std::string> written_csv;
  for (const Block& b : doc) {
    if (b.kind != Block::Kind::table || b.table.csv_name.empty()) continue;
    put(b.table.csv_name, render_csv(b.table));
    written_csv.insert(b.table.csv_name);
  }
  // No CSV of an earlier run stays beside a report without that table.
  for (const char* csv : {"failures.csv", "spirals.csv", "gates.csv", "ladder.csv", "ladder_by_lambda.csv", "stability.csv",
                          "verdicts.csv", "fronts_pairs.csv", "fronts_events.csv"}) {
    if (written_csv.count(csv)) continue;
    std::error_code ec;
    fs::remove(dir / csv, ec);
  }
  return w;
}

}  // namespace demla::compare
