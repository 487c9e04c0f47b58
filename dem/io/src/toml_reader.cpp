// Scene files read (scene_io.hpp, data/scenes/README.md), and the flat entries of other
// commands' TOML files (read_toml_entries). The only translation unit of demla that includes
// toml++: one parse for both, with one form for a file that cannot be read or parsed.
//
// Scenes: every table is read through a Reader that records which keys it asked for; a key
// or table left over is "unknown" and refused, naming the nearest keys allowed there (or, near
// none, all of them); a required table missing while a near name is left over is that name
// refused as unknown. Every value is checked for its type (and floats for NaN / infinity) where
// it is read; physical ranges are checked here for the cases a user meets most (radii, radius
// ratio, counts) and otherwise by validate(scene), whose message is mapped back to the TOML key
// and line it came from.
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <span>
#include <system_error>

#include "demla/dem/generate.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/text/number.hpp"
#include "particle_files.hpp"
#include "scene_keys.hpp"

namespace demla::dem {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------
// Errors and shared helpers

namespace {

std::string error_text(const std::string& file, const std::string& key, std::uint32_t line,
                       std::uint32_t column, const std::string& reason) {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line) + ":" + std::to_string(column);
  s += ": ";
  if (!key.empty()) s += "key '" + key + "': ";
  s += reason;
  return s;
}

}  // namespace

SceneFileError::SceneFileError(std::string file_, std::string key_, std::uint32_t line_,
                               std::uint32_t column_, const std::string& reason_)
    : std::runtime_error(error_text(file_, key_, line_, column_, reason_)),
      file(std::move(file_)),
      key(std::move(key_)),
      line(line_),
      column(column_),
      reason(reason_) {}

namespace {

using namespace scene_keys;

// ---------------------------------------------------------------------------------------
// Units: a physical key is <base>_<suffix>; value_SI = value * mul / div (exact integers, so
// a value in SI units passes through untouched and mm divide by exactly 1000).

struct Unit {
  const char* suffix;
  double mul;
  double div;
};
using Units = std::span<const Unit>;

// A unit as people write it: "N_per_m" -> "N/m".
std::string unit_text(const Unit& u) {
  const std::string_view s = u.suffix;
  const std::size_t p = s.find("_per_");
  return p == std::string_view::npos ? std::string(s) : std::string(s.substr(0, p)) + "/" + std::string(s.substr(p + 5));
}

constexpr Unit kLength[] = {{"m", 1, 1}, {"mm", 1, 1000}};
constexpr Unit kStiffness[] = {{"N_per_m", 1, 1}, {"kN_per_m", 1000, 1}, {"MN_per_m", 1e6, 1}};
constexpr Unit kForce[] = {{"N", 1, 1}, {"kN", 1000, 1}};
constexpr Unit kForcePerLength[] = {{"N_per_m", 1, 1}, {"kN_per_m", 1000, 1}};  // 2D forces (per m of thickness)
constexpr Unit kStress[] = {{"Pa", 1, 1}, {"kPa", 1000, 1}, {"MPa", 1e6, 1}};
constexpr Unit kDensity[] = {{"kg_per_m3", 1, 1}};
constexpr Unit kVelocity[] = {{"m_per_s", 1, 1}, {"mm_per_s", 1, 1000}};
constexpr Unit kAcceleration[] = {{"m_per_s2", 1, 1}};
constexpr Unit kTime[] = {{"s", 1, 1}, {"ms", 1, 1000}};

double to_si(double v, const Unit& u) {
  if (u.mul != 1) v *= u.mul;
  if (u.div != 1) v /= u.div;
  return v;
}

// Known top-level tables ("components") and keys.
constexpr const char* kComponents[] = {"material", "particles", "walls", "gravity", "bonds", "damping",
                                       "rotation", "time_step", "neighbour", "output", "stop", "guards",
                                       "stages"};

// ---------------------------------------------------------------------------------------
// Reading

struct Where {
  std::string key;
  std::uint32_t line = 0;
  std::uint32_t column = 0;
};

struct Context {
  std::string file;
  fs::path base_dir;
  std::map<std::string, Where> fields;  // Scene field path (as validate() names it) -> TOML key
  std::vector<std::string> notes;       // "FILE:LINE:COL: ..." for keys read under an old name

  [[noreturn]] void fail(const std::string& key, const toml::source_region& src, const std::string& reason) const {
    throw SceneFileError(file, key, static_cast<std::uint32_t>(src.begin.line),
                         static_cast<std::uint32_t>(src.begin.column), reason);
  }
  [[noreturn]] void fail(const Where& w, const std::string& reason) const {
    throw SceneFileError(file, w.key, w.line, w.column, reason);
  }
};

std::string type_of_node(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date:
    case toml::node_type::time:
    case toml::node_type::date_time: return "a date/time";
    default: return "nothing";
  }
}

// One TOML table being read: typed getters that record the keys they accept.
class Reader {
 public:
  Reader(const toml::table& t, std::string path, Context& ctx, const toml::source_region& src)
      : t_(t), path_(std::move(path)), ctx_(ctx), src_(src) {}

  const std::string& path() const { return path_; }
  Context& ctx() const { return ctx_; }
  const toml::source_region& source() const { return src_; }
  std::string key(std::string_view k) const { return path_.empty() ? std::string(k) : path_ + "." + std::string(k); }

  // Look a key up and mark it as known.
  const toml::node* find(std::string_view k) {
    allowed_.emplace_back(k);
    used_.insert(std::string(k));
    return t_.get(k);
  }
  bool has(std::string_view k) const { return t_.contains(k); }

  [[noreturn]] void fail(std::string_view k, const toml::node& n, const std::string& reason) const {
    ctx_.fail(key(k), n.source(), reason);
  }
  [[noreturn]] void fail_missing(std::string_view k, const std::string& reason = "") const {
    ctx_.fail(key(k), src_, "missing key" + (reason.empty() ? std::string() : " (" + reason + ")"));
  }
  // A required sub-table `k` is missing: a table of this one nobody asked for whose name is
  // near k is refused as the unknown table it is (a misspelt [stages.until]), else missing.
  [[noreturn]] void fail_missing_table(std::string_view k, const std::string& reason) const {
    for (auto&& [name, v] : t_) {
      if (!v.is_table() || used_.count(std::string(name.str())) > 0) continue;
      const auto near = nearest_names(name.str(), {std::string(k)});
      if (!near.empty()) ctx_.fail(key(name.str()), name.source(), "unknown table; " + did_you_mean(near));
    }
    fail_missing(k, reason);
  }

  void record(const std::string& field, std::string_view k, const toml::node& n) {
    ctx_.fields[field] = Where{key(k), static_cast<std::uint32_t>(n.source().begin.line),
                               static_cast<std::uint32_t>(n.source().begin.column)};
  }

  // A finite number (integer or float).
  double number_of(std::string_view k, const toml::node& n) const {
    double v = 0;
    if (auto i = n.as_integer()) v = static_cast<double>(i->get());
    else if (auto f = n.as_floating_point()) v = f->get();
    else fail(k, n, "must be a number, got " + type_of_node(n));
    if (!std::isfinite(v)) fail(k, n, "must be a finite number, got " + text::number(v));
    return v;
  }

  std::optional<double> number(std::string_view k, const std::string& field = {}) {
    const toml::node* n = find(k);
    if (n == nullptr) return std::nullopt;
    record(field.empty() ? key(k) : field, k, *n);
    return number_of(k, *n);
  }

  std::optional<std::int64_t> integer(std::string_view k, const std::string& field = {}) {
    const toml::node* n = find(k);
    if (n == nullptr) return std::nullopt;
    record(field.empty() ? key(k) : field, k, *n);
    auto i = n->as_integer();
    if (!i) fail(k, *n, "must be an integer, got " + type_of_node(*n));
    return i->get();
  }

  // A non-negative integer, at most `max`.
  std::optional<std::uint64_t> count(std::string_view k, std::uint64_t min = 0,
                                     std::uint64_t max = std::numeric_limits<std::int64_t>::max(),
                                     const std::string& field = {}) {
    auto v = integer(k, field);
    if (!v) return std::nullopt;
    if (*v < 0 || static_cast<std::uint64_t>(*v) < min || static_cast<std::uint64_t>(*v) > max) {
      fail(k, *t_.get(k),
           "must be an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " +
               std::to_string(*v));
    }
    return static_cast<std::uint64_t>(*v);
  }

  std::optional<bool> boolean(std::string_view k, const std::string& field = {}) {
    const toml::node* n = find(k);
    if (n == nullptr) return std::nullopt;
    record(field.empty() ? key(k) : field, k, *n);
    auto b = n->as_boolean();
    if (!b) fail(k, *n, "must be true or false, got " + type_of_node(*n));
    return b->get();
  }

  std::optional<std::string> string(std::string_view k, const std::string& field = {}) {
    const toml::node* n = find(k);
    if (n == nullptr) return std::nullopt;
    record(field.empty() ? key(k) : field, k, *n);
    auto s = n->as_string();
    if (!s) fail(k, *n, "must be a string, got " + type_of_node(*n));
    return s->get();
  }

  template <class E, std::size_t N>
  std::optional<E> enumeration(std::string_view k, const EnumName<E> (&table)[N], const std::string& field = {}) {
    auto s = string(k, field);
    if (!s) return std::nullopt;
    for (const auto& e : table) {
      if (*s == e.name) return e.value;
    }
    fail(k, *t_.get(k), "unknown value '" + *s + "' (allowed: " + enum_names(table) + ")");
  }

  // The key <base>_<suffix> present for one of `units` (node == nullptr when none is), recorded
  // for error messages under `field` (default <path>.<base>_<first suffix>). Two spellings of
  // the same quantity are refused.
  struct UnitKey {
    const toml::node* node = nullptr;
    std::string key;
    const Unit* unit = nullptr;
  };
  UnitKey unit_key(std::string_view base, Units units, const std::string& field) {
    UnitKey q;
    for (const Unit& u : units) {
      const std::string k = std::string(base) + "_" + u.suffix;
      const toml::node* n = find(k);
      if (n == nullptr) continue;
      if (q.node != nullptr) fail(k, *n, "the same quantity is also given as '" + key(q.key) + "'");
      q = UnitKey{n, k, &u};
    }
    if (q.node != nullptr) record(field.empty() ? key(std::string(base) + "_" + units[0].suffix) : field, q.key, *q.node);
    return q;
  }

  // A physical quantity given as <base>_<suffix> for one of `units`, converted to SI.
  // Two spellings of the same quantity are refused. `field` defaults to <path>.<base>_<SI>.
  std::optional<double> quantity(std::string_view base, Units units, const std::string& field = {}) {
    const UnitKey q = unit_key(base, units, field);
    if (q.node == nullptr) return std::nullopt;
    return to_si(number_of(q.key, *q.node), *q.unit);
  }

  // A quantity renamed in this version: <base>_<suffix> for one of `units`, else the old name
  // <old_base>_<suffix> for one of `old_units` (same SI value), read for one more version with
  // a note in ctx().notes. Both given are refused.
  std::optional<double> renamed_quantity(std::string_view base, Units units, std::string_view old_base,
                                         Units old_units) {
    const std::string field = key(std::string(base) + "_" + units[0].suffix);
    auto v = quantity(base, units);
    const UnitKey old = unit_key(old_base, old_units, field);
    if (old.node == nullptr) return v;
    if (v) fail(old.key, *old.node, "the same quantity is also given as '" + field + "'");
    const auto& b = old.node->source().begin;
    ctx_.notes.push_back(ctx_.file + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) + ": key '" +
                          key(old.key) + "' is now '" + field + "' (the same value in " + unit_text(units[0]) +
                          "); the old name is read until the next version");
    return to_si(number_of(old.key, *old.node), *old.unit);
  }

  // An array of `count` numbers in a unit (vectors, boxes), converted to SI.
  std::optional<std::vector<double>> quantity_array(std::string_view base, Units units, std::size_t count,
                                                    const std::string& what, const std::string& field = {}) {
    const UnitKey q = unit_key(base, units, field);
    if (q.node == nullptr) return std::nullopt;
    const toml::node* found = q.node;
    const std::string& found_key = q.key;
    const Unit* unit = q.unit;
    auto arr = found->as_array();
    if (!arr || (count > 0 && arr->size() != count)) {
      fail(found_key, *found,
           "must be an array of " + (count > 0 ? std::to_string(count) + " numbers " : std::string("numbers ")) + what +
               ", got " + (arr ? "an array of " + std::to_string(arr->size()) : type_of_node(*found)));
    }
    std::vector<double> out;
    out.reserve(arr->size());
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const toml::node& e = *arr->get(i);
      out.push_back(to_si(number_of(found_key + "[" + std::to_string(i) + "]", e), *unit));
    }
    return out;
  }

  std::optional<Vec2> vec2(std::string_view base, Units units, const std::string& field = {}) {
    auto v = quantity_array(base, units, 2, "[x, y]", field);
    if (!v) return std::nullopt;
    return Vec2{(*v)[0], (*v)[1]};
  }

  std::optional<Box> box(std::string_view base, const std::string& field = {}) {
    auto v = quantity_array(base, kLength, 4, "[x_min, y_min, x_max, y_max]", field);
    if (!v) return std::nullopt;
    return Box{(*v)[0], (*v)[1], (*v)[2], (*v)[3]};
  }

  // A sub-table (not an array of tables).
  std::optional<Reader> table(std::string_view k) {
    const toml::node* n = find(k);
    if (n == nullptr) return std::nullopt;
    auto t = n->as_table();
    if (!t) fail(k, *n, "must be a table, got " + type_of_node(*n));
    record(key(k), k, *n);
    return Reader(*t, key(k), ctx_, n->source());
  }

  // Refuse keys nobody asked for: with the nearest allowed names, or else all of them.
  void finish() const {
    for (auto&& [k, v] : t_) {
      if (used_.count(std::string(k.str())) > 0) continue;
      const std::string what = v.is_table() || v.is_array_of_tables() ? "unknown table" : "unknown key";
      const auto near = nearest_names(k.str(), allowed_);
      if (!near.empty()) ctx_.fail(key(k.str()), k.source(), what + "; " + did_you_mean(near));
      std::string allowed;
      std::set<std::string> seen;
      for (const auto& a : allowed_) {
        if (seen.insert(a).second) allowed += (allowed.empty() ? "" : ", ") + a;
      }
      ctx_.fail(key(k.str()), k.source(),
                what + (allowed.empty() ? std::string(" (this table takes no keys)")
                                        : " (allowed here: " + allowed + ")"));
    }
  }

  const toml::table& raw() const { return t_; }

 private:
  const toml::table& t_;
  std::string path_;
  Context& ctx_;
  toml::source_region src_;
  std::vector<std::string> allowed_;
  std::set<std::string> used_;
};

// --- the tables -------------------------------------------------------------------------

void read_material(Reader r, Material& m) {
  if (auto v = r.quantity("density", kDensity)) m.density_kg_per_m3 = *v;
  auto k = r.quantity("stiffness", kStiffness, "material.stiffness");
  auto kn = r.quantity("k_normal", kStiffness);
  auto ks = r.quantity("k_shear", kStiffness);
  if (k && (kn || ks)) {
    r.ctx().fail(r.ctx().fields.at(kn ? "material.k_normal_N_per_m" : "material.k_shear_N_per_m"),
                 "give either stiffness_* (sets kn = ks) or k_normal_* / k_shear_*, not both");
  }
  if (k) {
    m.k_normal_N_per_m = *k;
    m.k_shear_N_per_m = *k;
    r.ctx().fields["material.k_normal_N_per_m"] = r.ctx().fields["material.stiffness"];
    r.ctx().fields["material.k_shear_N_per_m"] = r.ctx().fields["material.stiffness"];
  }
  if (kn) m.k_normal_N_per_m = *kn;
  if (ks) m.k_shear_N_per_m = *ks;
  auto tan_phi = r.number("tan_phi_mu");
  auto phi_deg = r.number("phi_mu_deg", "material.tan_phi_mu");
  if (tan_phi && phi_deg) r.fail("phi_mu_deg", *r.raw().get("phi_mu_deg"), "give either tan_phi_mu or phi_mu_deg, not both");
  if (tan_phi) m.tan_phi_mu = *tan_phi;
  if (phi_deg) {
    if (!(*phi_deg >= 0 && *phi_deg < 90)) {
      r.fail("phi_mu_deg", *r.raw().get("phi_mu_deg"), "must be in [0, 90), got " + text::number(*phi_deg));
    }
    m.tan_phi_mu = std::tan(*phi_deg * std::acos(-1.0) / 180.0);
  }
  if (m.tan_phi_mu < 0) r.fail("tan_phi_mu", *r.raw().get("tan_phi_mu"), "must be >= 0, got " + text::number(m.tan_phi_mu));
  r.finish();
}

void read_bonds(Reader r, Bonds& b) {
  if (auto v = r.enumeration("model", kBondModels)) b.model = *v;
  if (auto v = r.renamed_quantity("c_mu", kForcePerLength, "cohesion", kForce)) {
    if (*v < 0) r.ctx().fail(r.ctx().fields.at("bonds.c_mu_N_per_m"), "must be >= 0, got " + text::number(*v) + " N/m");
    b.c_mu_N_per_m = *v;
  }
  if (auto v = r.boolean("bond_initial_contacts")) b.bond_initial_contacts = *v;
  r.finish();
}

void read_generate(Reader r, Generation& g) {
  auto box = r.box("box", "particles.generate.box");
  if (!box) r.fail_missing("box_m", "[x_min, y_min, x_max, y_max] of the generation box");
  g.box = *box;
  auto rmin = r.quantity("r_min", kLength);
  if (!rmin) r.fail_missing("r_min_m", "smallest radius; or r_min_mm");
  auto rmax = r.quantity("r_max", kLength);
  auto ratio = r.number("radius_ratio", "particles.generate.r_max_m");
  const auto where_of = [&](const char* field) { return r.ctx().fields.at(field); };
  if (!(*rmin > 0)) r.ctx().fail(where_of("particles.generate.r_min_m"), "radius must be > 0, got " + text::number(*rmin) + " m");
  if (rmax && ratio) r.ctx().fail(where_of("particles.generate.r_max_m"), "give either r_max_* or radius_ratio, not both");
  if (!rmax && !ratio) r.fail_missing("r_max_m", "largest radius; or r_max_mm, or radius_ratio = r_max / r_min");
  if (ratio) {
    if (!(*ratio >= 1)) {
      r.ctx().fail(where_of("particles.generate.r_max_m"),
                   "radius ratio r_max / r_min must be >= 1, got " + text::number(*ratio));
    }
    g.r_max_m = *rmin * *ratio;
  } else {
    if (!(*rmax > 0)) r.ctx().fail(where_of("particles.generate.r_max_m"), "radius must be > 0, got " + text::number(*rmax) + " m");
    if (*rmax < *rmin) {
      r.ctx().fail(where_of("particles.generate.r_max_m"),
                   "radius ratio r_max / r_min = " + text::significant(*rmax / *rmin) + " is below 1 (r_max " +
                       text::number(*rmax) + " m < r_min " + text::number(*rmin) + " m)");
    }
    g.r_max_m = *rmax;
  }
  g.r_min_m = *rmin;
  if (auto v = r.count("seed")) g.seed = *v;
  auto count = r.count("count", 1, std::numeric_limits<std::uint32_t>::max() / 2);
  auto porosity = r.number("porosity");
  if (count && porosity) r.ctx().fail(where_of("particles.generate.porosity"), "give either count or porosity, not both");
  if (!count && !porosity) r.fail_missing("count", "number of discs; or porosity");
  if (count) g.count = static_cast<std::size_t>(*count);
  if (porosity) {
    if (!(*porosity > 0 && *porosity < 1)) {
      r.ctx().fail(where_of("particles.generate.porosity"), "must be in (0, 1), got " + text::number(*porosity));
    }
    g.porosity = *porosity;
  }
  if (auto v = r.enumeration("method", kMethods)) g.method = *v;
  if (auto v = r.number("expansion_factor")) g.expansion_factor = *v;
  if (auto v = r.count("max_attempts_per_disc", 1)) g.max_attempts_per_disc = static_cast<std::size_t>(*v);
  // The expansion's stages and equilibrium criteria (Generation in scene.hpp).
  if (auto v = r.count("expansion_stages", 0, 10000)) g.expansion_stages = static_cast<std::uint32_t>(*v);
  if (auto v = r.number("expansion_stage_ratio")) g.expansion_stage_ratio = *v;
  if (auto v = r.number("expansion_final_ratio")) g.expansion_final_ratio = *v;
  if (auto v = r.boolean("expansion_final_required")) g.expansion_final_required = *v;
  if (auto v = r.number("expansion_damping")) g.expansion_damping = *v;
  if (auto v = r.count("expansion_max_steps_per_stage", 1)) g.expansion_max_steps_per_stage = *v;
  r.finish();
}

// An inline array of numbers (explicit particles), each converted to SI.
std::optional<std::vector<double>> number_list(Reader& r, std::string_view base, Units units) {
  return r.quantity_array(base, units, 0, "(one per disc)");
}

void read_particles(Reader r, ParticleInit& p) {
  auto gen = r.table("generate");
  auto file = r.string("file");
  auto group = r.string("group");
  auto x = number_list(r, "x", kLength);
  auto y = number_list(r, "y", kLength);
  auto rad = number_list(r, "radius", kLength);
  auto vx = number_list(r, "vx", kVelocity);
  auto vy = number_list(r, "vy", kVelocity);
  const toml::node* fixed = r.find("fixed");
  const bool arrays = x || y || rad || vx || vy || fixed != nullptr;
  const int sources = (gen ? 1 : 0) + (file ? 1 : 0) + (arrays ? 1 : 0);
  if (sources == 0) {
    r.fail_missing_table("generate", "the discs: a [particles.generate] table, a particle file (file = \"discs.csv\") or "
                               "arrays x_m, y_m, radius_m");
  }
  if (sources > 1) {
    r.ctx().fail(r.key(gen ? "generate" : "file"), r.source(),
                 "give exactly one of [particles.generate], file, or the arrays x_m/y_m/radius_m");
  }
  if (group && !file) r.fail("group", *r.raw().get("group"), "only used with file = \"<particles>.h5\"");
  if (gen) {
    Generation g;
    read_generate(*gen, g);
    p.generate = g;
  } else if (file) {
    fs::path f = *file;
    if (f.is_relative() && !r.ctx().base_dir.empty()) f = r.ctx().base_dir / f;
    const std::string key = r.key("file");
    std::error_code ec;
    if (!fs::is_regular_file(f, ec)) r.fail("file", *r.raw().get("file"), "no such file '" + f.string() + "'");
    const std::string ext = f.extension().string();
    if (ext == ".csv" || ext == ".txt") {
      load_particles_csv(f, p, r.ctx().file, key);
    } else if (ext == ".h5" || ext == ".hdf5") {
      load_particles_h5(f, group.value_or("/"), p, r.ctx().file, key);
    } else {
      r.fail("file", *r.raw().get("file"), "unknown particle file type '" + ext + "' (allowed: .csv, .h5)");
    }
  } else {
    if (!x) r.fail_missing("x_m", "x of each disc centre");
    if (!y) r.fail_missing("y_m", "y of each disc centre");
    if (!rad) r.fail_missing("radius_m", "radius of each disc");
    p.x_m = *x;
    p.y_m = *y;
    p.radius_m = *rad;
    if (vx) p.vx_m_per_s = *vx;
    if (vy) p.vy_m_per_s = *vy;
    if (fixed != nullptr) {
      auto arr = fixed->as_array();
      if (!arr) r.fail("fixed", *fixed, "must be an array of 0/1 (one per disc), got " + type_of_node(*fixed));
      for (std::size_t i = 0; i < arr->size(); ++i) {
        auto v = arr->get(i)->as_integer();
        if (!v || (v->get() != 0 && v->get() != 1)) {
          r.fail("fixed", *arr->get(i), "entry " + std::to_string(i) + " must be 0 or 1");
        }
        p.fixed.push_back(static_cast<std::uint8_t>(v->get()));
      }
    }
    const auto& rw = r.ctx().fields.at("particles.radius_m");
    for (std::size_t k = 0; k < p.radius_m.size(); ++k) {
      if (!(p.radius_m[k] > 0)) {
        r.ctx().fail(rw, "radius must be > 0, entry " + std::to_string(k) + " is " + text::number(p.radius_m[k]) + " m");
      }
    }
    const std::size_t n = p.x_m.size();
    for (auto [name, size] : {std::pair{"y_m", p.y_m.size()}, {"radius_m", p.radius_m.size()}}) {
      if (size != n) {
        r.ctx().fail(r.ctx().fields.at(std::string("particles.") + name),
                     "has " + std::to_string(size) + " entries, x_m has " + std::to_string(n));
      }
    }
  }
  r.finish();
}

void read_servo(Reader r, Servo& s) {
  auto target = r.quantity("target_stress", kStress);
  if (!target) r.fail_missing("target_stress_Pa", "servo target stress, compressive positive; or _kPa, _MPa");
  s.target_stress_Pa = *target;
  if (auto v = r.number("gain_alpha")) s.gain_alpha = *v;
  if (auto v = r.quantity("max_speed", kVelocity)) s.max_speed_m_per_s = *v;
  r.finish();
}

void read_wall(Reader r, Wall& w, std::size_t index) {
  const std::string field = "walls[" + std::to_string(index) + "]";
  if (auto v = r.string("name", field + ".name")) w.name = *v;
  auto p0 = r.vec2("p0", kLength, field + ".p0_m");
  auto p1 = r.vec2("p1", kLength, field + ".p1_m");
  if (!p0) r.fail_missing("p0_m", "first endpoint [x, y]");
  if (!p1) r.fail_missing("p1_m", "second endpoint [x, y]");
  w.p0_m = *p0;
  w.p1_m = *p1;
  if (auto v = r.boolean("particles_on_left", field + ".particles_on_left")) w.particles_on_left = *v;
  if (auto v = r.quantity("k_normal", kStiffness, field + ".k_normal_N_per_m")) w.k_normal_N_per_m = *v;
  if (auto v = r.enumeration("motion", kWallMotions, field + ".motion")) w.motion = *v;
  if (auto v = r.vec2("velocity", kVelocity, field + ".velocity_m_per_s")) w.velocity_m_per_s = *v;
  auto servo = r.table("servo");
  if (w.motion == WallMotion::servo && !servo) {
    r.fail_missing_table("servo", "motion = \"servo\" needs a [walls.servo] table with target_stress_*");
  }
  if (w.motion != WallMotion::servo && servo) {
    r.ctx().fail(r.key("servo"), servo->source(), "given, but the wall's motion is not \"servo\"");
  }
  for (const char* vk : {"velocity_m_per_s", "velocity_mm_per_s"}) {
    if (w.motion != WallMotion::velocity && r.has(vk)) {
      r.fail(vk, *r.raw().get(vk), "given, but the wall's motion is not \"velocity\"");
    }
  }
  if (servo) read_servo(*servo, w.servo);  // fields walls[i].servo.*, as validate() names them
  // Loaded length: "touching_discs" | "opposite_walls" | ["name", "name"] | loaded_length_*.
  const toml::node* ll = r.find("loaded_length");
  auto ll_m = r.quantity("loaded_length", kLength, field + ".loaded_length_m");
  if (ll != nullptr && ll_m) {
    r.fail("loaded_length", *ll, "give either loaded_length or loaded_length_m / _mm, not both");
  }
  if (ll_m) {
    w.loaded_length = LoadedLength::given;
    w.loaded_length_m = *ll_m;
  }
  if (ll != nullptr) {
    r.record(field + ".loaded_length", "loaded_length", *ll);
    const std::string expected =
        "must be \"touching_discs\", \"opposite_walls\" or the names of the two opposite walls "
        "[\"a\", \"b\"] (a fixed length: loaded_length_m)";
    if (auto v = ll->as_string()) {
      if (v->get() == "touching_discs") {
        w.loaded_length = LoadedLength::touching_discs;
      } else if (v->get() == "opposite_walls") {
        w.loaded_length = LoadedLength::opposite_walls;
      } else {
        r.fail("loaded_length", *ll, "unknown value '" + v->get() + "': " + expected);
      }
    } else if (auto arr = ll->as_array()) {
      if (arr->size() != 2) r.fail("loaded_length", *ll, expected + ", got an array of " + std::to_string(arr->size()));
      for (std::size_t k = 0; k < 2; ++k) {
        const toml::node& e = (*arr)[k];
        auto name = e.as_string();
        if (!name || name->get().empty()) r.fail("loaded_length", e, "entry " + std::to_string(k) + " must be a wall name");
        w.opposite_walls[k] = name->get();
      }
      w.loaded_length = LoadedLength::opposite_walls;
    } else {
      r.fail("loaded_length", *ll, expected + ", got " + type_of_node(*ll));
    }
  }
  r.finish();
}

void read_time_step(Reader r, TimeStep& t) {
  if (auto v = r.number("safety")) t.safety = *v;
  if (auto v = r.quantity("dt", kTime)) t.dt_s = *v;
  if (auto v = r.count("recompute_every_steps")) t.recompute_every_steps = *v;
  r.finish();
}

void read_neighbour(Reader r, NeighbourSearch& n) {
  if (auto v = r.quantity("skin", kLength)) n.skin_m = *v;
  if (auto v = r.count("resort_every_rebuilds", 0, std::numeric_limits<std::uint32_t>::max())) {
    n.resort_every_rebuilds = static_cast<std::uint32_t>(*v);
  }
  r.finish();
}

void read_output(Reader r, OutputRequest& o) {
  if (auto v = r.string("path")) o.path = *v;
  if (const toml::node* n = r.find("snapshot_fields")) {
    r.record("output.snapshot_fields", "snapshot_fields", *n);
    auto arr = n->as_array();
    if (!arr) r.fail("snapshot_fields", *n, "must be an array of field names, got " + type_of_node(*n));
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const toml::node& e = *arr->get(i);
      auto s = e.as_string();
      if (!s) r.fail("snapshot_fields", e, "entry " + std::to_string(i) + " must be a string, got " + type_of_node(e));
      const std::string name = s->get();
      if (std::find(kSnapshotFields.begin(), kSnapshotFields.end(), name) == kSnapshotFields.end()) {
        std::string allowed;
        for (auto f : kSnapshotFields) allowed += (allowed.empty() ? "" : ", ") + std::string(f);
        r.fail("snapshot_fields", e, "unknown field '" + name + "' (allowed: " + allowed + ")");
      }
      if (std::find(o.snapshot_fields.begin(), o.snapshot_fields.end(), name) != o.snapshot_fields.end()) {
        r.fail("snapshot_fields", e, "field '" + name + "' listed twice");
      }
      o.snapshot_fields.push_back(name);
    }
  }
  if (auto v = r.count("snapshot_every_steps")) o.snapshot_every_steps = *v;
  if (auto v = r.count("series_every_steps")) o.series_every_steps = *v;
  if (auto v = r.count("checkpoint_every_steps")) o.checkpoint_every_steps = *v;
  if (!o.snapshot_fields.empty() && o.snapshot_every_steps == 0) {
    r.fail_missing("snapshot_every_steps", "snapshot_fields are listed but no snapshot interval is given");
  }
  r.finish();
}

// A [.monitor] table (of [stop] or of a stage's [stages.until]); `field` is the scene
// field it fills ("stop.monitor", "stages[k].until.monitor").
MonitorStop read_monitor(Reader& m, const std::vector<Wall>& walls, const std::string& field) {
  MonitorStop ms;
  auto id = m.enumeration("monitor", kMonitors);
  if (!id) m.fail_missing("monitor", "one of " + enum_names(kMonitors));
  ms.monitor = *id;
  if (const toml::node* w = m.find("wall")) {
    m.record(field + ".wall", "wall", *w);
    if (auto i = w->as_integer()) {
      if (i->get() < 0 || static_cast<std::size_t>(i->get()) >= walls.size()) {
        m.fail("wall", *w, "wall index " + std::to_string(i->get()) + " must be in [0, " +
                               std::to_string(walls.size()) + ")");
      }
      ms.wall = static_cast<std::uint32_t>(i->get());
    } else if (auto name = w->as_string()) {
      auto it = std::find_if(walls.begin(), walls.end(), [&](const Wall& x) { return x.name == name->get(); });
      if (it == walls.end()) m.fail("wall", *w, "no wall named '" + name->get() + "'");
      ms.wall = static_cast<std::uint32_t>(it - walls.begin());
    } else {
      m.fail("wall", *w, "must be a wall index or a wall name, got " + type_of_node(*w));
    }
  } else if (ms.monitor == MonitorId::wall_stress_Pa) {
    m.fail_missing("wall", "the wall whose stress is watched (index or name)");
  }
  if (auto v = m.enumeration("crossing", kCrossings)) ms.crossing = *v;
  auto value = m.number("value");
  if (!value) m.fail_missing("value", "threshold in the monitor's unit");
  ms.value = *value;
  if (auto v = m.count("not_before_step")) ms.not_before_step = *v;
  m.finish();
  return ms;
}

void read_stop(Reader r, StopCondition& s, const std::vector<Wall>& walls) {
  if (auto v = r.quantity("end_time", kTime)) s.end_time_s = *v;
  if (auto v = r.count("end_step")) s.end_step = *v;
  if (auto v = r.count("check_every_steps", 1)) s.check_every_steps = *v;
  if (auto m = r.table("monitor")) s.monitor = read_monitor(*m, walls, "stop.monitor");
  r.finish();
}

// A wall named by its name or its index (a stage's strain walls, strain_rate_towards).
std::uint32_t wall_of_node(Reader& r, std::string_view k, const toml::node& n, const std::vector<Wall>& walls) {
  if (auto i = n.as_integer()) {
    if (i->get() < 0 || static_cast<std::size_t>(i->get()) >= walls.size()) {
      r.fail(k, n, "wall index " + std::to_string(i->get()) + " must be in [0, " + std::to_string(walls.size()) + ")");
    }
    return static_cast<std::uint32_t>(i->get());
  }
  if (auto name = n.as_string()) {
    const std::string& nm = name->get();
    auto it = std::find_if(walls.begin(), walls.end(), [&](const Wall& x) { return x.name == nm; });
    if (it != walls.end()) return static_cast<std::uint32_t>(it - walls.begin());
    // An unnamed wall by its index as text (as [stages.walls.<index>]; the writer's form).
    if (!nm.empty() && nm.size() < 9 && nm.find_first_not_of("0123456789") == std::string::npos &&
        std::stoul(nm) < walls.size()) {
      return static_cast<std::uint32_t>(std::stoul(nm));
    }
    r.fail(k, n, "no wall named '" + nm + "' (nor a wall index below " + std::to_string(walls.size()) + ")");
  }
  r.fail(k, n, "must be a wall index or a wall name, got " + type_of_node(n));
}

// Two walls [a, b] (names or indices), recorded under `field`.
std::optional<std::array<std::uint32_t, 2>> wall_pair(Reader& r, std::string_view k, const std::vector<Wall>& walls,
                                                      const std::string& field) {
  const toml::node* n = r.find(k);
  if (n == nullptr) return std::nullopt;
  r.record(field, k, *n);
  auto arr = n->as_array();
  if (!arr || arr->size() != 2) {
    r.fail(k, *n, "must be two walls [a, b] (names or indices), got " +
                      (arr ? "an array of " + std::to_string(arr->size()) : type_of_node(*n)));
  }
  return std::array<std::uint32_t, 2>{wall_of_node(r, k, *arr->get(0), walls), wall_of_node(r, k, *arr->get(1), walls)};
}

// One [[stages]] table: its actions (keys of the table, one [stages.walls.<name>] table per
// wall) and its [stages.until] (data/scenes/README.md, "Stages").
void read_stage(Reader r, Stage& st, const std::vector<Wall>& walls) {
  if (auto v = r.string("name")) st.name = *v;
  StageActions& a = st.actions;
  if (auto v = r.number("tan_phi_mu")) a.tan_phi_mu = *v;
  if (auto v = r.vec2("gravity", kAcceleration)) a.gravity_m_per_s2 = *v;
  if (auto v = r.number("damping_alpha")) a.damping_alpha = *v;
  if (auto t = r.table("walls")) {
    for (auto&& [k, node] : t->raw()) {
      const std::string wname(k.str());
      const toml::node* n = t->find(wname);
      auto wt = n->as_table();
      if (!wt) t->fail(wname, *n, "must be a table of the wall's new motion, got " + type_of_node(*n));
      StageWallAction wa;
      auto it = std::find_if(walls.begin(), walls.end(), [&](const Wall& x) { return x.name == wname; });
      if (it != walls.end()) {
        wa.wall = static_cast<std::uint32_t>(it - walls.begin());
      } else if (!wname.empty() && wname.find_first_not_of("0123456789") == std::string::npos && wname.size() < 9 &&
                 std::stoul(wname) < walls.size()) {
        wa.wall = static_cast<std::uint32_t>(std::stoul(wname));
      } else {
        t->fail(wname, *n, "no wall named '" + wname + "' (nor a wall index below " + std::to_string(walls.size()) + ")");
      }
      Reader w(*wt, t->key(wname), r.ctx(), n->source());
      auto motion = w.enumeration("motion", kWallMotions);
      if (!motion) w.fail_missing("motion", enum_names(kWallMotions));
      wa.motion = *motion;
      if (auto v = w.vec2("velocity", kVelocity)) {
        if (wa.motion != WallMotion::velocity) w.fail_missing("motion", "velocity_* needs motion = \"velocity\"");
        wa.velocity_m_per_s = *v;
      } else if (wa.motion == WallMotion::velocity && !w.has("strain_rate_per_s")) {
        w.fail_missing("velocity_m_per_s", "motion = \"velocity\" needs velocity_m_per_s = [vx, vy]");
      }
      if (auto v = w.quantity("target_stress", kStress, r.key("walls.target_stress_Pa"))) {
        if (wa.motion != WallMotion::servo) w.fail_missing("motion", "target_stress_* needs motion = \"servo\"");
        wa.target_stress_Pa = *v;
      }
      if (auto v = w.number("strain_rate_per_s", r.key("walls.strain_rate_per_s"))) {
        if (wa.motion != WallMotion::velocity) w.fail_missing("motion", "strain_rate_per_s needs motion = \"velocity\"");
        if (w.has("velocity_m_per_s") || w.has("velocity_mm_per_s")) {
          w.fail("strain_rate_per_s", *wt->get("strain_rate_per_s"), "give either velocity_* or strain_rate_per_s, not both");
        }
        wa.strain_rate_per_s = *v;
        const toml::node* tw = w.find("strain_rate_towards");
        if (tw == nullptr) w.fail_missing("strain_rate_towards", "the parallel wall whose gap the strain rate is of");
        w.record(r.key("walls.strain_rate_towards"), "strain_rate_towards", *tw);
        wa.strain_rate_towards = wall_of_node(w, "strain_rate_towards", *tw, walls);
      } else if (w.has("strain_rate_towards")) {
        w.fail_missing("strain_rate_per_s", "strain_rate_towards needs strain_rate_per_s");
      }
      w.finish();
      a.walls.push_back(wa);
    }
    t->finish();
  }
  if (auto v = r.box("remove_in_box")) a.remove_in_box = *v;
  if (auto v = r.number("scale_radii")) a.scale_radii = *v;
  if (auto v = r.boolean("bond")) a.bond = *v;
  if (auto v = r.box("bond_in_box")) a.bond_in_box = *v;
  if (auto v = r.renamed_quantity("bond_c_mu", kForcePerLength, "bond_cohesion", kForce)) a.bond_c_mu_N_per_m = *v;
  if (auto v = r.renamed_quantity("set_c_mu", kForcePerLength, "set_cohesion", kForce)) a.set_c_mu_N_per_m = *v;
  if (auto v = r.number("scale_cohesion")) a.scale_cohesion = *v;
  auto u = r.table("until");
  if (!u) r.fail_missing_table("until", "a [stages.until] table: steps, time_s, monitor or equilibrium");
  StageStop& stop = st.until;
  if (auto v = u->count("steps")) stop.steps = *v;
  if (auto v = u->quantity("time", kTime)) stop.time_s = *v;
  if (auto v = u->count("max_steps")) stop.max_steps = *v;
  if (auto v = u->count("check_every_steps")) stop.check_every_steps = *v;
  auto crit = u->enumeration("equilibrium", kCriteria);
  auto value = u->number("equilibrium_value");
  if (crit && !value) u->fail_missing("equilibrium_value", "the criterion's threshold, e.g. 1e-3");
  if (value && !crit) u->fail_missing("equilibrium", enum_names(kCriteria));
  if (crit) stop.equilibrium = Equilibrium{*crit, *value, std::nullopt, std::nullopt};
  // The servo walls' stress tolerance, part of the equilibrium (Equilibrium in scene.hpp).
  auto tol_rel = u->number("servo_stress_tolerance_rel", u->key("servo_stress_tolerance_rel"));
  auto tol_abs = u->quantity("servo_stress_tolerance", kStress, u->key("servo_stress_tolerance_Pa"));
  if ((tol_rel || tol_abs) && !crit) {
    u->fail_missing("equilibrium", "servo_stress_tolerance_* is part of an equilibrium: " + enum_names(kCriteria));
  }
  if (crit) {
    stop.equilibrium->servo_stress_tolerance_rel = tol_rel;
    stop.equilibrium->servo_stress_tolerance_Pa = tol_abs;
  }
  if (auto m = u->table("monitor")) stop.monitor = read_monitor(*m, walls, u->key("monitor"));
  if (auto e = u->table("strain")) {
    StrainStop ss;
    auto pair = wall_pair(*e, "walls", walls, e->key("walls"));
    if (!pair) e->fail_missing("walls", "the two parallel walls whose gap the strain is of, e.g. [\"bottom\", \"top\"]");
    ss.walls = *pair;
    ss.minus_walls = wall_pair(*e, "minus_walls", walls, e->key("minus_walls"));
    if (auto c = e->enumeration("crossing", kCrossings)) ss.crossing = *c;
    auto v = e->number("value");
    if (!v) e->fail_missing("value", "the strain that ends the stage, e.g. 0.1");
    ss.value = *v;
    e->finish();
    stop.strain = ss;
  }
  u->finish();
  r.finish();
}

void read_guards(Reader r, Guards& g) {
  if (auto v = r.box("domain", "guards.domain")) g.domain = *v;
  if (auto v = r.number("max_overlap_over_diameter")) g.max_overlap_over_diameter = *v;
  if (auto v = r.number("max_energy_growth_rel")) g.max_energy_growth_rel = *v;
  if (auto v = r.count("check_every_steps", 1)) g.check_every_steps = *v;
  r.finish();
}

// Translate validate()'s "scene field 'F': reason" to the TOML key and line F came from.
SceneFileError located_error(const std::string& msg, const Context& ctx) {
  const std::string prefix = "scene field '";
  std::string field;
  std::string reason = msg;
  if (msg.rfind(prefix, 0) == 0) {
    const auto end = msg.find("': ", prefix.size());
    if (end != std::string::npos) {
      field = msg.substr(prefix.size(), end - prefix.size());
      reason = msg.substr(end + 3);
    }
  }
  // Normalise "walls[2] ('top').p1_m" to "walls[2].p1_m", then look up the longest known
  // prefix ("particles.radius_m[7]" -> "particles.radius_m").
  std::string norm = field;
  for (auto pos = norm.find(" ('"); pos != std::string::npos; pos = norm.find(" ('")) {
    const auto close = norm.find("')", pos);
    if (close == std::string::npos) break;
    norm.erase(pos, close + 2 - pos);
  }
  std::string probe = norm;
  while (!probe.empty()) {
    auto it = ctx.fields.find(probe);
    if (it != ctx.fields.end()) {
      std::string detail = reason;
      if (norm != probe) detail = "(" + field + ") " + reason;
      // The key may carry a non-SI unit (stiffness_kN_per_m) while validate() speaks SI.
      const std::string& key = it->second.key;
      const std::string key_leaf = key.substr(key.find_last_of('.') + 1);
      const std::string field_leaf = probe.substr(probe.find_last_of('.') + 1);
      if (key_leaf != field_leaf) detail += " (checked in SI units, as scene field '" + probe + "')";
      return SceneFileError(ctx.file, it->second.key, it->second.line, it->second.column, detail);
    }
    const auto cut = probe.find_last_of(".[");
    if (cut == std::string::npos) break;
    probe.resize(cut);
  }
  return SceneFileError(ctx.file, field, 0, 0, reason);
}

[[noreturn]] void rethrow_validation(const std::invalid_argument& e, const Context& ctx) {
  throw located_error(e.what(), ctx);
}

Scene read_scene(const toml::table& root, Context& ctx) {
  Scene s;
  Reader r(root, "", ctx, root.source());
  // Components: tables at the top level, each optional except particles.
  for (auto&& [k, v] : root) {
    const std::string name(k.str());
    const bool known_component = std::find_if(std::begin(kComponents), std::end(kComponents),
                                              [&](const char* c) { return name == c; }) != std::end(kComponents);
    if ((v.is_table() || v.is_array_of_tables()) && !known_component) {
      const auto near = nearest_names(name, std::vector<std::string>(std::begin(kComponents), std::end(kComponents)));
      if (!near.empty()) ctx.fail(name, k.source(), "unknown component; " + did_you_mean(near));
      std::string list;
      for (const char* c : kComponents) list += (list.empty() ? "" : ", ") + std::string(c);
      ctx.fail(name, k.source(), "unknown component (known components: " + list + ")");
    }
  }
  if (auto v = r.string("name")) s.name = *v;
  if (auto v = r.integer("threads")) {
    if (*v < 1 || *v > 1024) r.fail("threads", *root.get("threads"), "must be in [1, 1024], got " + std::to_string(*v));
    s.threads = static_cast<int>(*v);
  }
  if (auto t = r.table("material")) read_material(*t, s.material);
  if (auto t = r.table("bonds")) {
    Bonds b;
    read_bonds(*t, b);
    s.bonds = b;
  }
  if (auto t = r.table("gravity")) {
    auto g = t->vec2("acceleration", kAcceleration, "gravity_m_per_s2");
    if (!g) t->fail_missing("acceleration_m_per_s2", "[gx, gy], e.g. [0.0, -9.81]");
    s.gravity_m_per_s2 = *g;
    t->finish();
  }
  if (auto t = r.table("damping")) {
    LocalDamping d;
    auto a = t->number("alpha");
    if (!a) t->fail_missing("alpha", "local damping coefficient in [0, 1), e.g. 0.05");
    d.alpha = *a;
    t->finish();
    s.damping = d;
  }
  if (auto t = r.table("rotation")) {
    s.free_rotation = t->boolean("free", "free_rotation").value_or(true);
    t->finish();
  }
  if (const toml::node* w = r.find("walls")) {
    auto arr = w->as_array();
    if (!arr || !arr->is_array_of_tables()) r.fail("walls", *w, "must be an array of tables ([[walls]]), got " + type_of_node(*w));
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const toml::table& t = *arr->get(i)->as_table();
      const std::string wall_key = "walls[" + std::to_string(i) + "]";
      ctx.fields[wall_key] = Where{wall_key, static_cast<std::uint32_t>(t.source().begin.line),
                                   static_cast<std::uint32_t>(t.source().begin.column)};
      Wall wall;
      read_wall(Reader(t, "walls[" + std::to_string(i) + "]", ctx, t.source()), wall, i);
      s.walls.push_back(std::move(wall));
    }
  }
  auto particles = r.table("particles");
  if (!particles) r.fail_missing_table("particles", "a [particles] table: [particles.generate], a file, or arrays");
  read_particles(*particles, s.particles);
  if (auto t = r.table("time_step")) read_time_step(*t, s.time_step);
  if (auto t = r.table("neighbour")) read_neighbour(*t, s.neighbour);
  if (auto t = r.table("output")) read_output(*t, s.output);
  if (auto t = r.table("stop")) read_stop(*t, s.stop, s.walls);
  if (auto t = r.table("guards")) read_guards(*t, s.guards);
  if (const toml::node* st = r.find("stages")) {
    auto arr = st->as_array();
    if (!arr || !arr->is_array_of_tables()) {
      r.fail("stages", *st, "must be an array of tables ([[stages]]), got " + type_of_node(*st));
    }
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const toml::table& t = *arr->get(i)->as_table();
      const std::string key = "stages[" + std::to_string(i) + "]";
      ctx.fields[key] = Where{key, static_cast<std::uint32_t>(t.source().begin.line),
                              static_cast<std::uint32_t>(t.source().begin.column)};
      Stage stage;
      read_stage(Reader(t, key, ctx, t.source()), stage, s.walls);
      s.stages.push_back(std::move(stage));
    }
  }
  r.finish();

  try {
    validate(s);
    // Given discs a run cannot start from (overlap beyond the guard, coincident centres, a
    // disc on or behind a wall) are refused here, before anything is written (generate.hpp).
    if (!s.particles.generate) {
      const char* field = ctx.fields.count("particles.file") > 0 ? "particles.file" : "particles.x_m";
      check_initial_discs(s, s.particles.x_m, s.particles.y_m, s.particles.radius_m, field);
    }
  } catch (const std::invalid_argument& e) {
    rethrow_validation(e, ctx);
  }
  return s;
}

// ---------------------------------------------------------------------------------------
// One parse for every TOML file demla reads (scenes, cliffs, gates, `demla bound --scene`).

// The file's text; `what` names the file when it cannot be opened.
std::string file_text(const fs::path& path, const char* what) {
  std::optional<std::string> text = read_text_file(path);
  if (!text) throw SceneFileError(path.string(), "", 0, 0, std::string("cannot open ") + what);
  return std::move(*text);
}

// The TOML document; a syntax error as SceneFileError at its line and column.
toml::table parse_toml(std::string_view text, const std::string& source_name) {
  try {
    return toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw SceneFileError(source_name, "", static_cast<std::uint32_t>(e.source().begin.line),
                         static_cast<std::uint32_t>(e.source().begin.column),
                         "TOML syntax error: " + std::string(e.description()));
  }
}

// The document's leaves as flat entries, in the document's order of keys (read_toml_entries).
void flatten_node(const toml::node& n, const std::string& key, const std::string& file, std::vector<TomlEntry>& out) {
  const auto line = static_cast<std::uint32_t>(n.source().begin.line);
  const auto column = static_cast<std::uint32_t>(n.source().begin.column);
  if (const toml::table* t = n.as_table()) {
    for (const auto& [k, v] : *t) flatten_node(v, key.empty() ? std::string(k.str()) : key + "." + std::string(k.str()), file, out);
  } else if (const toml::array* a = n.as_array()) {
    for (std::size_t i = 0; i < a->size(); ++i) flatten_node(*a->get(i), key + "[" + std::to_string(i) + "]", file, out);
  } else if (const auto* f = n.as_floating_point()) {
    out.push_back({key, f->get(), line, column});
  } else if (const auto* i = n.as_integer()) {
    out.push_back({key, i->get(), line, column});
  } else if (const auto* b = n.as_boolean()) {
    out.push_back({key, b->get(), line, column});
  } else if (const auto* s = n.as_string()) {
    out.push_back({key, s->get(), line, column});
  } else {
    throw SceneFileError(file, key, line, column, "a date/time value is not accepted here");
  }
}

}  // namespace

Scene parse_scene(std::string_view toml_text, const std::string& source_name, const fs::path& base_dir,
                  std::vector<std::string>* notes) {
  Context ctx{source_name, base_dir, {}, {}};
  Scene scene = read_scene(parse_toml(toml_text, source_name), ctx);
  if (notes) notes->insert(notes->end(), ctx.notes.begin(), ctx.notes.end());
  return scene;
}

Scene load_scene(const fs::path& path, std::vector<std::string>* notes) {
  return parse_scene(file_text(path, "the scene file"), path.string(), path.parent_path(), notes);
}

SceneFileError scene_field_error(const fs::path& path, const std::string& message) {
  // The keys' positions, as a load records them (a load that fails part way keeps those read).
  Context ctx{path.string(), path.parent_path(), {}, {}};
  try {
    (void)read_scene(parse_toml(file_text(path, "the scene file"), path.string()), ctx);
  } catch (const std::exception&) {
  }
  return located_error(message, ctx);
}

std::vector<TomlEntry> read_toml_entries(const fs::path& path) {
  const toml::table root = parse_toml(file_text(path, "the file"), path.string());
  std::vector<TomlEntry> out;
  flatten_node(root, "", path.string(), out);
  std::sort(out.begin(), out.end(), [](const TomlEntry& a, const TomlEntry& b) {
    return a.line != b.line ? a.line < b.line : a.column < b.column;
  });
  return out;
}

}  // namespace demla::dem
