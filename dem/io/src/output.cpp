// Run output: HDF5 run file (scene, series, snapshots, checkpoints) and its XDMF companion.
// The layout: docs/formats/run-files.md. HDF5 itself is reached only through h5.hpp.
#include "demla/dem/output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "demla/dem/monitors.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/text/markup.hpp"
#include "demla/text/number.hpp"
#include "disc_arrays.hpp"
#include "h5.hpp"

namespace demla::dem {

namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "demla-dem-run";
constexpr std::int64_t kFormatVersion = 1;

std::string step_name(std::uint64_t step) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%012llu", static_cast<unsigned long long>(step));
  return buf;
}

// --- the State as a list of named arrays and scalars --------------------------------------
// INVARIANT: every field of State and its stores appears here exactly once (checked in
// tests/dem/test_output.cpp by sizeof and by the bit-identical restart test).

template <class St, class F>
void for_each_array(St& s, F&& f) {
  detail::for_each_disc_array(s, f);
  auto& c = s.contacts;
  f("contacts/i", c.i);
  f("contacts/j", c.j);
  f("contacts/fs_N", c.fs_N);
  f("contacts/bond", c.bond);
  f("contacts/c_mu_N_per_m", c.c_mu_N_per_m);
  f("contacts/fn_N", c.fn_N);
  f("contacts/fx_N", c.fx_N);
  f("contacts/fy_N", c.fy_N);
  f("contacts/row_start", c.row_start);
  f("wall_contacts/particle", s.wall_contacts.particle);
  f("wall_contacts/wall", s.wall_contacts.wall);
}

constexpr std::pair<const char*, Vec2 WallState::*> kWallVec2[] = {
    {"p0_m", &WallState::p0_m},
    {"p1_m", &WallState::p1_m},
    {"normal", &WallState::normal},
    {"velocity_m_per_s", &WallState::velocity_m_per_s},
    {"ref_p0_m", &WallState::ref_p0_m},
    {"force_N", &WallState::force_N},
};
constexpr std::pair<const char*, double WallState::*> kWallDouble[] = {
    {"k_normal_N_per_m", &WallState::k_normal_N_per_m},
    {"target_stress_Pa", &WallState::target_stress_Pa},
    {"gain_alpha", &WallState::gain_alpha},
    {"max_speed_m_per_s", &WallState::max_speed_m_per_s},
    {"normal_force_N", &WallState::normal_force_N},
    {"stress_Pa", &WallState::stress_Pa},
    {"spring_energy_J", &WallState::spring_energy_J},
};

// A 64-bit hash (FNV-1a over 8-byte words) of everything a checkpoint holds, so that
// RunOutput can tell whether the state changed without a step (a protocol removed discs or
// lowered cohesions after the snapshot of this step): same step and same fingerprint =
// already written. Word-wise: measured 1.7 ms at 71 000 discs (compute_monitors: 10 ms).
std::uint64_t state_fingerprint(const State& s) {
  std::uint64_t h = 1469598103934665603ull;
  auto bytes = [&h](const void* data, std::size_t len) {
    const auto* b = static_cast<const unsigned char*>(data);
    std::size_t k = 0;
    for (; k + 8 <= len; k += 8) {
      std::uint64_t w;
      std::memcpy(&w, b + k, 8);
      h = (h ^ w) * 1099511628211ull;
    }
    for (; k < len; ++k) h = (h ^ b[k]) * 1099511628211ull;
  };
  for_each_array(s, [&](const char*, const auto& v) {
    const std::uint64_t len = v.size();
    bytes(&len, sizeof len);
    bytes(v.data(), v.size() * sizeof(v[0]));
  });
  for (const WallState& w : s.walls) {
    for (const auto& [name, member] : kWallVec2) bytes(&(w.*member), sizeof(Vec2));
    for (const auto& [name, member] : kWallDouble) bytes(&(w.*member), sizeof(double));
    bytes(&w.motion, sizeof w.motion);
  }
  bytes(&s.counters, sizeof s.counters);
  for (double v : {s.time_s, s.dt_s}) bytes(&v, sizeof v);
  return h;
}

void write_state(const h5::Group& g, const State& s) {
  for_each_array(s, [&](const char* name, const auto& v) { g.write(name, v); });
  // Walls: one array per WallState field, rows = walls.
  const h5::Group w = g.create_group("walls");
  const std::size_t nw = s.walls.size();
  for (const auto& [name, member] : kWallVec2) {
    std::vector<double> a(2 * nw);
    for (std::size_t k = 0; k < nw; ++k) {
      a[2 * k] = (s.walls[k].*member).x;
      a[2 * k + 1] = (s.walls[k].*member).y;
    }
    w.write<double>(name, std::span<const double>(a), nw, 2);
  }
  for (const auto& [name, member] : kWallDouble) {
    std::vector<double> a(nw);
    for (std::size_t k = 0; k < nw; ++k) a[k] = s.walls[k].*member;
    w.write(name, a);
  }
  std::vector<std::uint8_t> motion(nw);
  std::vector<std::uint32_t> n_contacts(nw);
  for (std::size_t k = 0; k < nw; ++k) {
    motion[k] = static_cast<std::uint8_t>(s.walls[k].motion);
    n_contacts[k] = s.walls[k].n_contacts;
  }
  w.write("motion", motion);
  w.write("n_contacts", n_contacts);
  // Scalars, as attributes (exact bits; NaN allowed).
  g.set_attr("time_s", s.time_s);
  g.set_attr("step", s.step);
  g.set_attr("dt_s", s.dt_s);
  g.set_attr("dt_critical_s", s.dt_critical_s);
  g.set_attr("domain_m", std::vector<double>{s.domain.x_min_m, s.domain.y_min_m, s.domain.x_max_m, s.domain.y_max_m});
  g.set_attr("energy_reference_J", s.energy_reference_J);
  g.set_attr("energy_scale_J", s.energy_scale_J);
  g.set_attr("neighbour.skin_m", s.neighbour.skin_m);
  g.set_attr("neighbour.rebuilds", s.neighbour.rebuilds);
  g.set_attr("neighbour.rebuilds_since_resort", std::uint64_t{s.neighbour.rebuilds_since_resort});
  g.set_attr("neighbour.rebuild_requested", s.neighbour.rebuild_requested);
  g.set_attr("counters.bonds_broken_tension", s.counters.bonds_broken_tension);
  g.set_attr("counters.bonds_broken_shear", s.counters.bonds_broken_shear);
  g.set_attr("counters.particles_removed", s.counters.particles_removed);
  g.set_attr("counters.work_by_walls_J", s.counters.work_by_walls_J);
  g.set_attr("n_particles", std::uint64_t{s.particles.size()});
  g.set_attr("n_contacts", std::uint64_t{s.contacts.size()});
}

[[noreturn]] void bad_checkpoint(const h5::Group& g, const std::string& what) {
  throw std::runtime_error("checkpoint '" + g.path() + "' in '" + g.file_name() + "': " + what);
}

State read_state(const h5::Group& g) {
  State s;
  for_each_array(s, [&](const char* name, auto& v) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    // The contacts' cohesion was contacts/cohesion_N before this version: still read.
    const bool old_name = std::string_view(name) == "contacts/c_mu_N_per_m" && !g.contains(name) &&
                          g.contains("contacts/cohesion_N");
    v = g.read_vector<T>(old_name ? "contacts/cohesion_N" : name);
  });
  const h5::Group w = g.open_group("walls");
  const auto motion = w.read_vector<std::uint8_t>("motion");
  const auto n_contacts = w.read_vector<std::uint32_t>("n_contacts");
  const std::size_t nw = motion.size();
  if (n_contacts.size() != nw) bad_checkpoint(g, "walls/n_contacts has " + std::to_string(n_contacts.size()) + " rows, motion " + std::to_string(nw));
  s.walls.resize(nw);
  for (const auto& [name, member] : kWallVec2) {
    const auto a = w.read<double>(name);
    if (a.data.size() != 2 * nw) bad_checkpoint(g, std::string("walls/") + name + " does not have " + std::to_string(nw) + " rows of 2");
    for (std::size_t k = 0; k < nw; ++k) s.walls[k].*member = Vec2{a.data[2 * k], a.data[2 * k + 1]};
  }
  for (const auto& [name, member] : kWallDouble) {
    const auto a = w.read_vector<double>(name);
    if (a.size() != nw) bad_checkpoint(g, std::string("walls/") + name + " does not have " + std::to_string(nw) + " rows");
    for (std::size_t k = 0; k < nw; ++k) s.walls[k].*member = a[k];
  }
  for (std::size_t k = 0; k < nw; ++k) {
    if (motion[k] > 2) bad_checkpoint(g, "walls/motion has an unknown value " + std::to_string(motion[k]));
    s.walls[k].motion = static_cast<WallMotion>(motion[k]);
    s.walls[k].n_contacts = n_contacts[k];
  }
  s.time_s = g.attr_double("time_s");
  s.step = g.attr_uint("step");
  s.dt_s = g.attr_double("dt_s");
  s.dt_critical_s = g.attr_double("dt_critical_s");
  const auto d = g.attr_doubles("domain_m");
  if (d.size() != 4) bad_checkpoint(g, "attribute domain_m must hold 4 values");
  s.domain = Box{d[0], d[1], d[2], d[3]};
  s.energy_reference_J = g.attr_double("energy_reference_J");
  s.energy_scale_J = g.attr_double("energy_scale_J");
  s.neighbour.skin_m = g.attr_double("neighbour.skin_m");
  s.neighbour.rebuilds = g.attr_uint("neighbour.rebuilds");
  s.neighbour.rebuilds_since_resort = static_cast<std::uint32_t>(g.attr_uint("neighbour.rebuilds_since_resort"));
  s.neighbour.rebuild_requested = g.attr_int("neighbour.rebuild_requested") != 0;
  s.counters.bonds_broken_tension = g.attr_uint("counters.bonds_broken_tension");
  s.counters.bonds_broken_shear = g.attr_uint("counters.bonds_broken_shear");
  s.counters.particles_removed = g.attr_uint("counters.particles_removed");
  s.counters.work_by_walls_J = g.attr_double("counters.work_by_walls_J");

  // Consistency of the arrays' lengths (a truncated or foreign file is refused here).
  const std::size_t n = s.particles.x_m.size();
  const auto& p = s.particles;
  for (auto [name, size] : {std::pair{"y_m", p.y_m.size()}, {"vx_m_per_s", p.vx_m_per_s.size()},
                            {"vy_m_per_s", p.vy_m_per_s.size()}, {"fx_N", p.fx_N.size()}, {"fy_N", p.fy_N.size()},
                            {"radius_m", p.radius_m.size()}, {"inv_mass_per_kg", p.inv_mass_per_kg.size()},
                            {"id", p.id.size()}}) {
    if (size != n) bad_checkpoint(g, std::string("particles/") + name + " has " + std::to_string(size) + " entries, x_m " + std::to_string(n));
  }
  const std::size_t nc = s.contacts.i.size();
  if (s.contacts.j.size() != nc || s.contacts.fs_N.size() != nc) bad_checkpoint(g, "contacts/i, j, fs_N differ in length");
  if (s.step != g.attr_uint("step")) bad_checkpoint(g, "step attribute mismatch");
  return s;
}

// --- the scene group --------------------------------------------------------------------

void write_scene(const h5::Group& root, const Scene& scene) {
  const h5::Group g = root.create_group("scene");
  for (const SceneField& f : flatten_scene(scene)) {
    std::visit(
        [&](const auto& v) {
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, std::vector<std::string>>) {
            std::string joined;
            for (const auto& s : v) joined += (joined.empty() ? "" : ",") + s;
            g.set_attr(f.key, std::string_view(joined));
          } else if constexpr (std::is_same_v<V, std::string>) {
            g.set_attr(f.key, std::string_view(v));
          } else if constexpr (std::is_same_v<V, std::vector<double>>) {
            g.set_attr(f.key, std::span<const double>(v));
          } else {
            g.set_attr(f.key, v);
          }
        },
        f.value);
  }
  g.write_string("toml", scene_to_toml(scene));
  if (!scene.particles.generate) {
    const h5::Group p = g.create_group("particles");
    p.write("x_m", scene.particles.x_m).set_attr("units", "m");
    p.write("y_m", scene.particles.y_m).set_attr("units", "m");
    p.write("radius_m", scene.particles.radius_m).set_attr("units", "m");
    if (!scene.particles.vx_m_per_s.empty()) p.write("vx_m_per_s", scene.particles.vx_m_per_s);
    if (!scene.particles.vy_m_per_s.empty()) p.write("vy_m_per_s", scene.particles.vy_m_per_s);
    if (!scene.particles.fixed.empty()) p.write("fixed", scene.particles.fixed);
  }
}

Scene read_scene_from(const h5::File& f) {
  const std::string text = f.open_group("scene").read_string("toml");
  return parse_scene(text, f.file_name() + ":/scene/toml");
}

// --- series -------------------------------------------------------------------------------

struct SeriesColumn {
  const char* name;
  h5::Type type;
  const char* units;
};
constexpr SeriesColumn kSeries[] = {
    {"step", h5::Type::u64, "1"},
    {"time_s", h5::Type::f64, "s"},
    {"dt_s", h5::Type::f64, "s"},
    {"particles", h5::Type::u32, "1"},
    {"contacts_active", h5::Type::u32, "1"},
    {"kinetic_energy_J", h5::Type::f64, "J per m"},
    {"unbalanced_force_ratio", h5::Type::f64, "1"},
    {"bonds_intact", h5::Type::u64, "1"},
    {"bonds_broken_tension", h5::Type::u64, "1"},
    {"bonds_broken_shear", h5::Type::u64, "1"},
    {"max_overlap_over_diameter", h5::Type::f64, "1"},
    {"energy_kinetic_J", h5::Type::f64, "J per m"},
    {"energy_rotational_J", h5::Type::f64, "J per m"},
    {"energy_normal_spring_J", h5::Type::f64, "J per m"},
    {"energy_shear_spring_J", h5::Type::f64, "J per m"},
    {"energy_wall_spring_J", h5::Type::f64, "J per m"},
    {"energy_gravity_potential_J", h5::Type::f64, "J per m"},
    {"energy_total_J", h5::Type::f64, "J per m"},
};

template <class T>
void append1(const h5::Dataset& d, T v) {
  d.append<T>(std::span<const T>(&v, 1));
}

// --- snapshots ----------------------------------------------------------------------------

bool wants(const Scene& scene, std::string_view field) {
  const auto& f = scene.output.snapshot_fields;
  return std::find(f.begin(), f.end(), field) != f.end();
}

bool wants_contacts(const Scene& scene) {
  for (const auto& f : scene.output.snapshot_fields) {
    if (f.rfind("contact_", 0) == 0) return true;
  }
  return false;
}

std::vector<double> interleave(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> out(2 * a.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    out[2 * k] = a[k];
    out[2 * k + 1] = b[k];
  }
  return out;
}

std::uint64_t gcd_nonzero(std::uint64_t a, std::uint64_t b) {
  if (a == 0) return b;
  if (b == 0) return a;
  return std::gcd(a, b);
}

std::string xml_escape(const std::string& s) { return text::escape(s, text::Markup::xml_text); }

}  // namespace

// ---------------------------------------------------------------------------------------
// RunOutput

struct RunOutput::Impl {
  Scene scene;     // the run's scene, as /scene stores it
  Scene in_force;  // the scene the monitors of a series row use (a stage's, enter_stage)
  std::uint32_t stage = 0;  // the stage in force, the /series/stage column of a staged scene
  fs::path final_path;
  h5::File file;
  std::vector<h5::Dataset> series;  // kSeries order
  h5::Dataset wall_stress;          // rows x walls (walls > 0)
  h5::Dataset stage_column;         // stage index per row (scenes with stages)
  std::set<std::uint64_t> vertex_sets;
  std::set<std::uint64_t> wall_sets;  // wall counts whose /xdmf/wall_* index arrays exist
  // Step and state_fingerprint() of the last series row, snapshot and checkpoint: a write at
  // the same step is skipped if the state is unchanged, and replaces the old one otherwise.
  std::uint64_t last_series = UINT64_MAX, last_series_fp = 0;
  std::uint64_t last_snapshot = UINT64_MAX, last_snapshot_fp = 0;
  std::uint64_t last_checkpoint = UINT64_MAX, last_checkpoint_fp = 0;
  std::uint64_t snapshots = 0;
  std::uint64_t checkpoints = 0;
  bool finished = false;

  void check_open() const {
    if (finished) throw std::logic_error("RunOutput: write after finish()");
  }
  // The writers behind write_series / write_snapshot / write_checkpoint, given the state's
  // fingerprint, which observe() and finish() compute once for all they write of a state.
  void series_row(const State& state, std::uint64_t fp);
  void snapshot(const State& state, std::uint64_t fp);
  void checkpoint(const State& state, std::uint64_t fp);
};

void refuse_existing_run_file(const fs::path& h5_path) {
  fs::path tmp = h5_path;
  tmp += ".tmp";
  std::error_code ec;
  if (fs::exists(h5_path, ec)) {
    throw std::runtime_error("'" + h5_path.string() + "' exists (an earlier run's file) and is kept");
  }
  if (fs::exists(tmp, ec)) {
    throw std::runtime_error("'" + tmp.string() +
                             "' exists (the partial file of a killed run, holding its checkpoints so far) and is kept");
  }
}

fs::path restart_run_path(const fs::path& wanted, const fs::path& source, IfExists if_exists) {
  std::error_code ec;
  auto free = [](const fs::path& p) {
    fs::path tmp = p;
    tmp += ".tmp";
    std::error_code e;
    return !fs::exists(p, e) && !fs::exists(tmp, e);
  };
  const bool is_source = fs::exists(wanted, ec) && fs::exists(source, ec) && fs::equivalent(wanted, source, ec);
  if (!is_source && (free(wanted) || if_exists == IfExists::overwrite)) return wanted;
  const fs::path stem = wanted.parent_path() / wanted.stem();
  for (std::uint64_t k = 1;; ++k) {
    fs::path p = stem;
    p += ".restart-" + std::to_string(k) + ".h5";
    if (free(p)) return p;
  }
}

std::vector<RunFileCheckpoints> run_file_family(const fs::path& wanted) {
  std::vector<RunFileCheckpoints> out;
  const std::string stem = wanted.stem().string();
  std::error_code ec;
  const fs::path dir = wanted.parent_path().empty() ? fs::path(".") : wanted.parent_path();
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string f = e.path().filename().string();
    const bool first = f == stem + ".h5" || f == stem + ".h5.tmp";
    const bool restart = f.rfind(stem + ".restart-", 0) == 0 && (f.ends_with(".h5") || f.ends_with(".h5.tmp"));
    if (!first && !restart) continue;
    try {
      std::vector<std::uint64_t> steps = list_checkpoints(e.path());
      if (!steps.empty()) out.push_back({e.path(), std::move(steps)});
    } catch (const std::exception&) {
      // unreadable (killed before its first flush): not part of the run's history
    }
  }
  std::sort(out.begin(), out.end(), [](const RunFileCheckpoints& a, const RunFileCheckpoints& b) { return a.path < b.path; });
  return out;
}

RunOutput::RunOutput(const fs::path& h5_path, const Scene& scene, IfExists if_exists)
    : impl_(std::make_unique<Impl>()) {
  if (if_exists == IfExists::refuse) refuse_existing_run_file(h5_path);
  Impl& m = *impl_;
  m.scene = scene;
  m.in_force = scene.stages.empty() ? scene : scene_for_stage(scene, 0);
  m.final_path = h5_path;
  m.file = h5::File::create(h5_path);
  m.file.set_attr("format", kFormat);
  m.file.set_attr("format_version", kFormatVersion);
  m.file.set_attr("status", "running");
  m.file.set_attr("scene_name", std::string_view(scene.name));
  write_scene(m.file, scene);
  const h5::Group s = m.file.create_group("series");
  for (const auto& col : kSeries) {
    m.series.push_back(s.create_series(col.name, col.type, 0, 256));
    m.series.back().set_attr("units", col.units);
  }
  if (!scene.walls.empty()) {
    m.wall_stress = s.create_series("wall_stress_Pa", h5::Type::f64, scene.walls.size(), 256);
    m.wall_stress.set_attr("units", "Pa (compressive positive), one column per wall");
  }
  if (!scene.stages.empty()) {
    m.stage_column = s.create_series("stage", h5::Type::u32, 0, 256);
    m.stage_column.set_attr("units", "1 (index of the stage in force, /stages/<k>)");
  }
  m.file.create_group("snapshots");
  m.file.create_group("checkpoints");
}

RunOutput::~RunOutput() = default;  // an unfinished h5::File deletes its .tmp
RunOutput::RunOutput(RunOutput&&) noexcept = default;
RunOutput& RunOutput::operator=(RunOutput&&) noexcept = default;

const fs::path& RunOutput::path() const { return impl_->final_path; }
fs::path RunOutput::xdmf_path() const {
  fs::path x = impl_->final_path;
  x.replace_extension(".xmf");
  return x;
}
std::uint64_t RunOutput::snapshots_written() const { return impl_->snapshots; }
std::uint64_t RunOutput::checkpoints_written() const { return impl_->checkpoints; }
std::optional<std::uint64_t> RunOutput::last_checkpoint_step() const {
  if (impl_->last_checkpoint == UINT64_MAX) return std::nullopt;
  return impl_->last_checkpoint;
}

void RunOutput::write_stage(const StageRecord& r) {
  impl_->check_open();
  const h5::Group& root = impl_->file;
  const h5::Group stages = root.contains("stages") ? root.open_group("stages") : root.create_group("stages");
  char name[16];
  std::snprintf(name, sizeof name, "%03zu", r.stage);
  const h5::Group g = stages.contains(name) ? stages.open_group(name) : stages.create_group(name);
  g.set_attr("stage", std::uint64_t{r.stage});
  g.set_attr("name", std::string_view(r.name));
  g.set_attr("start_step", r.start_step);
  g.set_attr("start_time_s", r.start_time_s);
  if (r.end_step) {
    g.set_attr("end_step", *r.end_step);
    g.set_attr("end_time_s", r.end_time_s);
    g.set_attr("status", std::string_view(r.status));
    g.set_attr("reason", std::string_view(r.reason));
    g.set_attr("discs_removed", std::uint64_t{r.discs_removed});
    g.set_attr("bonds_formed", std::uint64_t{r.bonds_formed});
  }
}

StageRecord stage_record(const StageResult& r, double end_time_s) {
  StageRecord rec;
  rec.stage = r.stage;
  rec.name = r.name;
  rec.start_step = r.start_step;
  rec.start_time_s = r.start_time_s;
  rec.end_step = r.end_step;
  rec.end_time_s = end_time_s;
  rec.status = to_string(r.status);
  rec.reason = r.reason;
  rec.discs_removed = r.discs_removed;
  rec.bonds_formed = r.bonds_formed;
  return rec;
}

std::vector<StageRecord> read_stage_records(const fs::path& h5_path) {
  const h5::File f = h5::File::open(h5_path);
  std::vector<StageRecord> out;
  if (!f.contains("stages")) return out;
  const h5::Group stages = f.open_group("stages");
  for (std::size_t k = 0;; ++k) {
    char name[16];
    std::snprintf(name, sizeof name, "%03zu", k);
    if (!stages.contains(name)) {
      // A restart's file starts at the stage it resumed: skip the absent leading ones.
      if (out.empty() && k < 1000) continue;
      break;
    }
    const h5::Group g = stages.open_group(name);
    StageRecord r;
    r.stage = static_cast<std::size_t>(g.attr_uint("stage"));
    r.name = g.attr_string("name");
    r.start_step = g.attr_uint("start_step");
    r.start_time_s = g.attr_double("start_time_s");
    if (g.has_attr("end_step")) {
      r.end_step = g.attr_uint("end_step");
      r.end_time_s = g.attr_double("end_time_s");
      r.status = g.attr_string("status");
      r.reason = g.attr_string("reason");
      r.discs_removed = static_cast<std::uint32_t>(g.attr_uint("discs_removed"));
      r.bonds_formed = static_cast<std::uint32_t>(g.attr_uint("bonds_formed"));
    }
    out.push_back(std::move(r));
  }
  return out;
}

StageCursor stage_cursor_at(const std::vector<StageRecord>& records, std::uint64_t step) {
  for (const StageRecord& r : records) {
    // A stage stopped by the observer (Ctrl-C) or by trouble did not end: its end step is
    // inside it. One that reached max_steps did end (a restart goes on with the next stage).
    const bool ended = r.end_step && r.status != "stopped_by_observer" && r.status != "trouble";
    if (step == r.start_step) return StageCursor{r.stage, false, 0, 0.0};
    if (ended && step == *r.end_step) return StageCursor{r.stage + 1, false, 0, 0.0};
    if (step > r.start_step && (!ended || step < *r.end_step)) {
      return StageCursor{r.stage, true, r.start_step, r.start_time_s};
    }
  }
  throw std::runtime_error("no stage recorded in the run file covers step " + std::to_string(step));
}

void RunOutput::set_restart_source(const fs::path& source, std::uint64_t step) {
  impl_->check_open();
  impl_->file.set_attr("restart_source", std::string_view(source.string()));
  impl_->file.set_attr("restart_step", step);
}

void RunOutput::enter_stage(std::size_t stage) {
  Impl& m = *impl_;
  m.check_open();
  if (stage >= m.scene.stages.size()) {
    throw std::out_of_range("RunOutput::enter_stage: stage " + std::to_string(stage) + " of a scene with " +
                            std::to_string(m.scene.stages.size()) + " stages");
  }
  m.in_force = scene_for_stage(m.scene, stage);
  m.stage = static_cast<std::uint32_t>(stage);
}

void RunOutput::write_series(const State& state) {
  impl_->check_open();
  impl_->series_row(state, state_fingerprint(state));
}

void RunOutput::Impl::series_row(const State& state, std::uint64_t fp) {
  Impl& m = *this;
  // Same step, changed state (a protocol acted between steps): a second row at this step
  // records the jump; the series is append-only.
  if (m.last_series == state.step && m.last_series_fp == fp) return;
  const Monitors mon = compute_monitors(m.in_force, state);
  std::size_t c = 0;
  append1<std::uint64_t>(m.series[c++], state.step);
  append1<double>(m.series[c++], state.time_s);
  append1<double>(m.series[c++], state.dt_s);
  append1<std::uint32_t>(m.series[c++], mon.particles);
  append1<std::uint32_t>(m.series[c++], mon.contacts_active);
  append1<double>(m.series[c++], mon.kinetic_energy_J);
  append1<double>(m.series[c++], mon.unbalanced_force_ratio);
  append1<std::uint64_t>(m.series[c++], mon.bonds_intact);
  append1<std::uint64_t>(m.series[c++], mon.bonds_broken_tension);
  append1<std::uint64_t>(m.series[c++], mon.bonds_broken_shear);
  append1<double>(m.series[c++], mon.max_overlap_over_diameter);
  append1<double>(m.series[c++], mon.energy.kinetic_J);
  append1<double>(m.series[c++], mon.energy.rotational_J);
  append1<double>(m.series[c++], mon.energy.normal_spring_J);
  append1<double>(m.series[c++], mon.energy.shear_spring_J);
  append1<double>(m.series[c++], mon.energy.wall_spring_J);
  append1<double>(m.series[c++], mon.energy.gravity_potential_J);
  append1<double>(m.series[c++], mon.energy.total_J);
  if (m.wall_stress.valid()) {
    std::vector<double> row = mon.wall_stress_Pa;
    row.resize(m.scene.walls.size(), 0.0);
    m.wall_stress.append<double>(row);
  }
  if (m.stage_column.valid()) append1<std::uint32_t>(m.stage_column, m.stage);
  m.last_series = state.step;
  m.last_series_fp = fp;
}

void RunOutput::write_snapshot(const State& state) {
  impl_->check_open();
  impl_->snapshot(state, state_fingerprint(state));
}

void RunOutput::Impl::snapshot(const State& state, std::uint64_t fp) {
  Impl& m = *this;
  if (m.last_snapshot == state.step && m.last_snapshot_fp == fp) return;
  const Scene& sc = m.scene;
  const ParticleStore& p = state.particles;
  const std::uint64_t n = p.size();
  const h5::Group snaps = m.file.open_group("snapshots");
  if (m.last_snapshot == state.step) {  // changed since this step's snapshot: replace it
    snaps.remove(step_name(state.step));
    --m.snapshots;
  }
  const h5::Group g = snaps.create_group(step_name(state.step));
  g.set_attr("step", state.step);
  g.set_attr("time_s", state.time_s);
  g.set_attr("n_particles", n);

  // Vertex index list for the XDMF Polyvertex topology, shared by every snapshot with n discs.
  if (m.vertex_sets.insert(n).second) {
    std::vector<std::uint32_t> idx(n);
    std::iota(idx.begin(), idx.end(), 0u);
    m.file.write("xdmf/vertices_" + std::to_string(n), idx);
  }

  g.write<double>("position_m", std::span<const double>(interleave(p.x_m, p.y_m)), n, 2).set_attr("units", "m");
  if (wants(sc, "radius_m")) g.write("radius_m", p.radius_m).set_attr("units", "m");
  if (wants(sc, "id")) g.write("id", p.id).set_attr("units", "1 (stable disc id)");
  if (wants(sc, "vx_m_per_s") || wants(sc, "vy_m_per_s")) {
    g.write<double>("velocity_m_per_s", std::span<const double>(interleave(p.vx_m_per_s, p.vy_m_per_s)), n, 2)
        .set_attr("units", "m/s");
  }
  if (wants(sc, "fx_N") || wants(sc, "fy_N")) {
    g.write<double>("force_N", std::span<const double>(interleave(p.fx_N, p.fy_N)), n, 2).set_attr("units", "N per m");
  }
  if (wants(sc, "omega_rad_per_s") && p.omega_rad_per_s.size() == n) {
    g.write("omega_rad_per_s", p.omega_rad_per_s).set_attr("units", "rad/s");
  }
  if (wants(sc, "theta_rad") && p.theta_rad.size() == n) g.write("theta_rad", p.theta_rad).set_attr("units", "rad");
  if (wants(sc, "bonds_broken") && p.bonds_broken.size() == n) {
    g.write("bonds_broken", p.bonds_broken).set_attr("units", "bonds of the disc broken so far (tension or shear)");
  }

  // Contacts: only the interacting ones (touching, or held by an intact bond); the list
  // also holds candidate pairs within the Verlet skin, which are not contacts.
  std::uint64_t n_active = 0;
  if (wants_contacts(sc)) {
    const ContactStore& c = state.contacts;
    const bool bonds = c.bond.size() == c.size();
    std::vector<std::uint32_t> ij;
    std::vector<double> fn, fs;
    std::vector<std::uint8_t> bond;
    for (std::uint32_t k = 0; k < c.size(); ++k) {
      const std::uint32_t a = c.i[k];
      const std::uint32_t b = c.j[k];
      const double dx = p.x_m[b] - p.x_m[a];
      const double dy = p.y_m[b] - p.y_m[a];
      const double reach = p.radius_m[a] + p.radius_m[b];
      const bool touching = dx * dx + dy * dy < reach * reach;
      const auto state_k = bonds ? static_cast<BondState>(c.bond[k]) : BondState::never_bonded;
      if (!touching && state_k != BondState::intact) continue;
      ij.push_back(a);
      ij.push_back(b);
      if (c.fn_N.size() == c.size()) fn.push_back(c.fn_N[k]);
      fs.push_back(c.fs_N[k]);
      if (bonds) bond.push_back(c.bond[k]);
    }
    n_active = ij.size() / 2;
    g.write<std::uint32_t>("contact_ij", std::span<const std::uint32_t>(ij), n_active, 2)
        .set_attr("units", "row indices of the discs of this snapshot");
    if (wants(sc, "contact_fn_N") && fn.size() == n_active) {
      g.write("contact_fn_N", fn).set_attr("units", "N per m, compression positive");
    }
    if (wants(sc, "contact_fs_N")) g.write("contact_fs_N", fs).set_attr("units", "N per m");
    if (wants(sc, "contact_bond") && bonds) {
      g.write("contact_bond", bond).set_attr("units", "0 never bonded, 1 intact, 2 broken in tension, 3 broken in shear");
    }
  }
  g.set_attr("n_contacts", n_active);

  // Walls: always, when there are any (servo, velocity and staged walls move; a few numbers
  // per wall). wall_position_m rows: p0 and p1 of wall 0, of wall 1, ... (the XDMF walls
  // block's geometry); per wall its motion, velocity and stress (the XDMF's cell data).
  const std::size_t nw = state.walls.size();
  if (nw > 0) {
    std::vector<double> xy(4 * nw), v(2 * nw), stress(nw);
    std::vector<std::uint8_t> motion(nw);
    for (std::size_t k = 0; k < nw; ++k) {
      const WallState& w = state.walls[k];
      xy[4 * k] = w.p0_m.x;
      xy[4 * k + 1] = w.p0_m.y;
      xy[4 * k + 2] = w.p1_m.x;
      xy[4 * k + 3] = w.p1_m.y;
      v[2 * k] = w.velocity_m_per_s.x;
      v[2 * k + 1] = w.velocity_m_per_s.y;
      stress[k] = w.stress_Pa;
      motion[k] = static_cast<std::uint8_t>(w.motion);
    }
    g.write<double>("wall_position_m", std::span<const double>(xy), 2 * nw, 2)
        .set_attr("units", "m; rows p0, p1 of wall 0, p0, p1 of wall 1, ...");
    g.write("wall_motion", motion).set_attr("units", "0 fixed, 1 velocity, 2 servo");
    g.write<double>("wall_velocity_m_per_s", std::span<const double>(v), nw, 2).set_attr("units", "m/s");
    g.write("wall_stress_Pa", stress).set_attr("units", "Pa, compressive positive (last force pass)");
    // Segment connectivity and wall index for the XDMF, shared by every snapshot.
    if (m.wall_sets.insert(nw).second) {
      std::vector<std::uint32_t> seg(2 * nw), index(nw);
      std::iota(seg.begin(), seg.end(), 0u);
      std::iota(index.begin(), index.end(), 0u);
      m.file.write<std::uint32_t>("xdmf/wall_segments_" + std::to_string(nw), std::span<const std::uint32_t>(seg), nw, 2);
      m.file.write("xdmf/wall_index_" + std::to_string(nw), index).set_attr("units", "index of the wall in the scene");
    }
  }
  m.last_snapshot = state.step;
  m.last_snapshot_fp = fp;
  ++m.snapshots;
}

void RunOutput::write_checkpoint(const State& state) {
  impl_->check_open();
  impl_->checkpoint(state, state_fingerprint(state));
}

void RunOutput::Impl::checkpoint(const State& state, std::uint64_t fp) {
  Impl& m = *this;
  if (m.last_checkpoint == state.step && m.last_checkpoint_fp == fp) return;
  const h5::Group cps = m.file.open_group("checkpoints");
  if (m.last_checkpoint == state.step) {  // changed since this step's checkpoint: replace it
    cps.remove(step_name(state.step));
    --m.checkpoints;
  }
  write_state(cps.create_group(step_name(state.step)), state);
  m.file.flush();  // a killed run's .tmp then holds every checkpoint so far
  m.last_checkpoint = state.step;
  m.last_checkpoint_fp = fp;
  ++m.checkpoints;
}

void RunOutput::observe(const State& state) {
  Impl& m = *impl_;
  const OutputRequest& o = m.scene.output;
  auto due = [&state](std::uint64_t every) { return every > 0 && state.step % every == 0; };
  // The first state observed is checkpointed whatever the interval (0 = none included), so
  // a run file always holds a good checkpoint to name and restart from, even when the run
  // stops on numerical trouble before the first due checkpoint.
  const bool series = due(o.series_every_steps), snapshot = due(o.snapshot_every_steps),
             checkpoint = due(o.checkpoint_every_steps) || m.last_checkpoint == UINT64_MAX;
  if (!series && !snapshot && !checkpoint) return;
  m.check_open();
  const std::uint64_t fp = state_fingerprint(state);  // once for all that is due
  if (series) m.series_row(state, fp);
  if (snapshot) m.snapshot(state, fp);
  if (checkpoint) m.checkpoint(state, fp);
}

Observer RunOutput::observer(std::function<bool(const State&)> also, std::uint64_t also_every_steps) {
  const OutputRequest& o = impl_->scene.output;
  std::uint64_t every = gcd_nonzero(gcd_nonzero(o.series_every_steps, o.snapshot_every_steps), o.checkpoint_every_steps);
  if (also) every = gcd_nonzero(every, also_every_steps);
  Observer obs;
  obs.every_steps = every;
  obs.on_state = [this, also = std::move(also), also_every_steps](const State& s) {
    observe(s);
    if (also && (also_every_steps == 0 || s.step % also_every_steps == 0)) return also(s);
    return true;
  };
  return obs;
}

const char* to_string(RunOutcome o) {
  switch (o) {
    case RunOutcome::finished: return "finished";
    case RunOutcome::interrupted: return "interrupted";
    case RunOutcome::stopped: return "stopped";
    case RunOutcome::failed: return "failed";
  }
  return "unknown";
}

RunOutcome outcome_of(const RunResult& r) {
  if (is_trouble(r.status)) return RunOutcome::failed;
  return r.status == RunStatus::stopped_by_observer ? RunOutcome::stopped : RunOutcome::finished;
}

void RunOutput::finish(const State& final_state, const RunResult& result, std::optional<RunOutcome> outcome) {
  Impl& m = *impl_;
  if (m.finished) throw std::logic_error("RunOutput: finish() called twice");
  const OutputRequest& o = m.scene.output;
  if (!is_trouble(result.status)) {
    const std::uint64_t fp = state_fingerprint(final_state);
    m.series_row(final_state, fp);
    if (!o.snapshot_fields.empty() || o.snapshot_every_steps > 0) m.snapshot(final_state, fp);
    m.checkpoint(final_state, fp);
  } else {
    // The state that tripped a guard: its discs, to see what went wrong; not a checkpoint.
    const h5::Group g = m.file.create_group("failure");
    g.set_attr("step", final_state.step);
    g.set_attr("time_s", final_state.time_s);
    const auto& p = final_state.particles;
    g.write<double>("position_m", std::span<const double>(interleave(p.x_m, p.y_m)), p.size(), 2);
    g.write<double>("velocity_m_per_s", std::span<const double>(interleave(p.vx_m_per_s, p.vy_m_per_s)), p.size(), 2);
    g.write("radius_m", p.radius_m);
  }
  m.file.set_attr("outcome", to_string(outcome.value_or(outcome_of(result))));
  m.file.set_attr("status", to_string(result.status));
  m.file.set_attr("message", std::string_view(result.message));
  m.file.set_attr("steps_run", result.steps_run);
  m.file.set_attr("last_good_step", result.last_good_step);
  m.file.set_attr("final_step", final_state.step);
  if (m.last_checkpoint != UINT64_MAX) m.file.set_attr("last_checkpoint_step", m.last_checkpoint);
  m.series.clear();
  m.wall_stress = h5::Dataset();
  m.file.commit();
  m.finished = true;
  write_xdmf(m.final_path, xdmf_path());
}

// ---------------------------------------------------------------------------------------
// Checkpoints

std::vector<std::uint64_t> list_checkpoints(const fs::path& h5_path) {
  const h5::File f = h5::File::open(h5_path);
  std::vector<std::uint64_t> steps;
  if (!f.is_group("checkpoints")) return steps;
  const h5::Group g = f.open_group("checkpoints");
  for (const auto& name : g.members()) steps.push_back(g.open_group(name).attr_uint("step"));
  std::sort(steps.begin(), steps.end());
  return steps;
}

State load_checkpoint(const fs::path& h5_path, Scene& scene, std::optional<std::uint64_t> step) {
  const h5::File f = h5::File::open(h5_path);
  if (!f.has_attr("format") || f.attr_string("format") != kFormat) {
    throw std::runtime_error("'" + h5_path.string() + "' is not a demla DEM run or checkpoint file");
  }
  const auto steps = list_checkpoints(h5_path);
  if (steps.empty()) throw std::runtime_error("'" + h5_path.string() + "' holds no checkpoint");
  const std::uint64_t chosen = step.value_or(steps.back());
  if (std::find(steps.begin(), steps.end(), chosen) == steps.end()) {
    std::string list;
    for (auto s : steps) list += (list.empty() ? "" : ", ") + std::to_string(s);
    throw std::runtime_error("'" + h5_path.string() + "' has no checkpoint at step " + std::to_string(chosen) +
                             " (it has: " + list + ")");
  }
  scene = read_scene_from(f);
  State state = read_state(f.open_group("checkpoints/" + step_name(chosen)));
  check_restart_compatible(scene, state);
  return state;
}

void check_restart_compatible(const Scene& scene, const State& state) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("cannot restart: " + what); };
  if (state.walls.size() != scene.walls.size()) {
    fail("the checkpoint has " + std::to_string(state.walls.size()) + " walls, the scene " +
         std::to_string(scene.walls.size()));
  }
  const std::size_t n = state.particles.size();
  if (scene.free_rotation && state.particles.omega_rad_per_s.size() != n) {
    fail("the scene has free rotation, the checkpoint was made with rotations locked");
  }
  if (!scene.free_rotation && !state.particles.omega_rad_per_s.empty()) {
    fail("the checkpoint was made with free rotation, the scene locks rotations");
  }
  if (scene.bonds && state.contacts.bond.size() != state.contacts.size()) {
    fail("the scene has bonds, the checkpoint has no bond arrays");
  }
  if (!scene.bonds && !state.contacts.bond.empty()) fail("the checkpoint has bonds, the scene has none");
}

void write_checkpoint_file(const fs::path& h5_path, const Scene& scene, const State& state) {
  h5::File f = h5::File::create(h5_path);
  f.set_attr("format", kFormat);
  f.set_attr("format_version", kFormatVersion);
  f.set_attr("status", "checkpoint");
  f.set_attr("scene_name", std::string_view(scene.name));
  write_scene(f, scene);
  write_state(f.create_group("checkpoints/" + step_name(state.step)), state);
  f.commit();
}

// ---------------------------------------------------------------------------------------
// XDMF

namespace {

std::string number_type(h5::Type t, int& precision) {
  switch (t) {
    case h5::Type::f64: precision = 8; return "Float";
    case h5::Type::f32: precision = 4; return "Float";
    case h5::Type::i8: precision = 1; return "Char";
    case h5::Type::u8: precision = 1; return "UChar";
    case h5::Type::i16: precision = 2; return "Int";
    case h5::Type::u16: precision = 2; return "UInt";
    case h5::Type::i32: precision = 4; return "Int";
    case h5::Type::u32: precision = 4; return "UInt";
    case h5::Type::i64: precision = 8; return "Int";
    case h5::Type::u64: precision = 8; return "UInt";
  }
  precision = 8;
  return "Float";
}

struct XmlOut {
  std::ostringstream os;
  std::string h5_ref;  // file name as seen from the .xmf

  void data_item(const h5::Dataset& d, const std::string& indent) {
    const h5::Dims dims = d.dims();
    std::string dim_text;
    for (std::size_t k = 0; k < dims.size(); ++k) {
      if (k > 0) dim_text.push_back(' ');
      dim_text.append(std::to_string(dims[k]));
    }
    int precision = 8;
    const std::string type = number_type(d.type(), precision);
    os << indent << "<DataItem Dimensions=\"" << dim_text << "\" NumberType=\"" << type << "\" Precision=\""
       << precision << "\" Format=\"HDF\">" << xml_escape(h5_ref) << ":" << xml_escape(d.path()) << "</DataItem>\n";
  }
};

}  // namespace

void write_xdmf(const fs::path& h5_path, const fs::path& xmf_path) {
  const h5::File f = h5::File::open(h5_path);
  XmlOut x;
  {
    const fs::path from = fs::absolute(xmf_path).parent_path();
    x.h5_ref = fs::absolute(h5_path).lexically_normal().lexically_relative(from.lexically_normal()).generic_string();
    if (x.h5_ref.empty()) x.h5_ref = h5_path.filename().string();
  }
  std::vector<std::string> steps;
  if (f.is_group("snapshots")) steps = f.open_group("snapshots").members();
  const h5::Group snaps = steps.empty() ? h5::Group() : f.open_group("snapshots");

  x.os << "<?xml version=\"1.0\" ?>\n"
       << "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
       // (no double hyphen inside an XML comment: ParaView's reader refuses the whole file)
       << "<!-- demla DEM run: blocks particles (discs as points), contacts (2-node lines) and walls\n"
       << "     (segments). One-command view: pvpython scripts/paraview_view.py THIS.xmf (see its help).\n"
       << "     By hand: extract the particles block, then Glyph it (2D circle, Scale Array radius_m,\n"
       << "     Scale Factor 2); a Glyph on the whole file also glyphs the contacts and walls. -->\n"
       << "<Xdmf Version=\"3.0\">\n"
       << "  <Domain>\n";
  // Discs: one Polyvertex grid per snapshot; every per-disc dataset is a point attribute.
  x.os << "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  bool any_contacts = false;
  for (const auto& name : steps) {
    const h5::Group g = snaps.open_group(name);
    const std::uint64_t n = g.attr_uint("n_particles");
    if (g.attr_uint("n_contacts") > 0 && g.contains("contact_ij")) any_contacts = true;
    const std::string vertices = "/xdmf/vertices_" + std::to_string(n);
    if (!f.contains(vertices.substr(1))) {
      throw std::runtime_error("'" + h5_path.string() + "' lacks " + vertices + " (not written by demla?)");
    }
    x.os << "      <Grid Name=\"particles_" << name << "\" GridType=\"Uniform\">\n"
         << "        <Time Value=\"" << text::number(g.attr_double("time_s")) << "\"/>\n"
         << "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\">\n";
    x.data_item(f.open_dataset(vertices.substr(1)), "          ");
    x.os << "        </Topology>\n"
         << "        <Geometry GeometryType=\"XY\">\n";
    x.data_item(g.open_dataset("position_m"), "          ");
    x.os << "        </Geometry>\n";
    for (const auto& ds_name : g.members()) {
      if (ds_name == "position_m" || ds_name.rfind("contact_", 0) == 0 || ds_name.rfind("wall_", 0) == 0) continue;
      const h5::Dataset d = g.open_dataset(ds_name);
      const h5::Dims dims = d.dims();
      if (dims.empty() || dims[0] != n) continue;
      const bool vector = dims.size() == 2;
      x.os << "        <Attribute Name=\"" << xml_escape(ds_name) << "\" AttributeType=\"" << (vector ? "Vector" : "Scalar")
           << "\" Center=\"Node\">\n";
      x.data_item(d, "          ");
      x.os << "        </Attribute>\n";
    }
    x.os << "      </Grid>\n";
  }
  x.os << "    </Grid>\n";
  // Contact network: 2-node Polyline cells over the same positions; per-contact cell data.
  if (any_contacts) {
    x.os << "    <Grid Name=\"contacts\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const auto& name : steps) {
      const h5::Group g = snaps.open_group(name);
      const std::uint64_t nc = g.attr_uint("n_contacts");
      if (nc == 0 || !g.contains("contact_ij")) continue;
      x.os << "      <Grid Name=\"contacts_" << name << "\" GridType=\"Uniform\">\n"
           << "        <Time Value=\"" << text::number(g.attr_double("time_s")) << "\"/>\n"
           << "        <Topology TopologyType=\"Polyline\" NumberOfElements=\"" << nc << "\" NodesPerElement=\"2\">\n";
      x.data_item(g.open_dataset("contact_ij"), "          ");
      x.os << "        </Topology>\n"
           << "        <Geometry GeometryType=\"XY\">\n";
      x.data_item(g.open_dataset("position_m"), "          ");
      x.os << "        </Geometry>\n";
      for (const auto& ds_name : g.members()) {
        if (ds_name.rfind("contact_", 0) != 0 || ds_name == "contact_ij") continue;
        const h5::Dataset d = g.open_dataset(ds_name);
        const h5::Dims dims = d.dims();
        if (dims.size() != 1 || dims[0] != nc) continue;
        x.os << "        <Attribute Name=\"" << xml_escape(ds_name) << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n";
        x.data_item(d, "          ");
        x.os << "        </Attribute>\n";
      }
      x.os << "      </Grid>\n";
    }
    x.os << "    </Grid>\n";
  }
  // Walls: 2-node Polyline cells over each snapshot's wall endpoints; per-wall cell data (its
  // index in the scene, motion, velocity, stress). Run files written before the snapshots
  // held the walls have none: no walls block.
  std::vector<std::string> wall_steps;
  for (const auto& name : steps) {
    if (snaps.open_group(name).contains("wall_position_m")) wall_steps.push_back(name);
  }
  if (!wall_steps.empty()) {
    x.os << "    <Grid Name=\"walls\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    const h5::Group scene = f.is_group("scene") ? f.open_group("scene") : h5::Group();
    for (std::size_t k = 0; scene.valid(); ++k) {  // the names of the walls, by wall_index
      const std::string key = "walls[" + std::to_string(k) + "].name";
      if (!scene.has_attr(key)) break;
      x.os << "      <Information Name=\"wall_" << k << "\" Value=\"" << xml_escape(scene.attr_string(key)) << "\"/>\n";
    }
    for (const auto& name : wall_steps) {
      const h5::Group g = snaps.open_group(name);
      const h5::Dataset pos = g.open_dataset("wall_position_m");
      const std::uint64_t nw = pos.dims().empty() ? 0 : pos.dims()[0] / 2;
      const std::string segments = "xdmf/wall_segments_" + std::to_string(nw);
      const std::string index = "xdmf/wall_index_" + std::to_string(nw);
      if (!f.contains(segments) || !f.contains(index)) {
        throw std::runtime_error("'" + h5_path.string() + "' lacks /" + segments + " (not written by demla?)");
      }
      x.os << "      <Grid Name=\"walls_" << name << "\" GridType=\"Uniform\">\n"
           << "        <Time Value=\"" << text::number(g.attr_double("time_s")) << "\"/>\n"
           << "        <Topology TopologyType=\"Polyline\" NumberOfElements=\"" << nw << "\" NodesPerElement=\"2\">\n";
      x.data_item(f.open_dataset(segments), "          ");
      x.os << "        </Topology>\n"
           << "        <Geometry GeometryType=\"XY\">\n";
      x.data_item(pos, "          ");
      x.os << "        </Geometry>\n";
      auto cell = [&](const std::string& label, const h5::Dataset& d) {
        const h5::Dims dims = d.dims();
        if (dims.empty() || dims[0] != nw) return;
        x.os << "        <Attribute Name=\"" << label << "\" AttributeType=\"" << (dims.size() == 2 ? "Vector" : "Scalar")
             << "\" Center=\"Cell\">\n";
        x.data_item(d, "          ");
        x.os << "        </Attribute>\n";
      };
      cell("wall_index", f.open_dataset(index));
      for (const auto& ds_name : g.members()) {
        if (ds_name.rfind("wall_", 0) == 0 && ds_name != "wall_position_m") cell(xml_escape(ds_name), g.open_dataset(ds_name));
      }
      x.os << "      </Grid>\n";
    }
    x.os << "    </Grid>\n";
  }
  x.os << "  </Domain>\n"
       << "</Xdmf>\n";
  write_text_atomically(xmf_path, x.os.str());
}

}  // namespace demla::dem
