// Scene files written (scene_io.hpp): one visitor walks the Scene's fields in file order; the
// TOML emitter and the flattener (the run file's scene attributes) both use it, so names cannot
// drift apart. Writes TOML text by hand: toml++ is for reading (toml_reader.cpp).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>

#include "demla/dem/scene_io.hpp"
#include "demla/text/number.hpp"
#include "scene_keys.hpp"

namespace demla::dem {

namespace fs = std::filesystem;

std::string format_double(double v) {
  std::string s = text::number(v);
  if (std::isfinite(v) && s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

namespace {

using namespace scene_keys;

struct Visitor {
  virtual ~Visitor() = default;
  // Start a table: "material", "walls" (array element: [[walls]]), "walls.servo", ...
  virtual void table(const std::string& path, bool array_element) = 0;
  virtual void put(std::string_view key, double v) = 0;
  virtual void put(std::string_view key, std::int64_t v) = 0;
  virtual void put(std::string_view key, bool v) = 0;
  virtual void put(std::string_view key, const std::string& v) = 0;
  virtual void put(std::string_view key, const std::vector<double>& v) = 0;
  virtual void put(std::string_view key, const std::vector<std::string>& v) = 0;
  // Per-disc arrays of explicit particles (only the TOML writer writes them).
  virtual void particle_arrays(const ParticleInit& p) = 0;
};

std::int64_t as_int(std::uint64_t v, const char* field) {
  if (v > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
    throw std::invalid_argument(std::string("scene field '") + field + "': value " + std::to_string(v) +
                                " does not fit a TOML integer (< 2^63)");
  }
  return static_cast<std::int64_t>(v);
}

void visit(const Scene& s, Visitor& v) {
  v.put("name", s.name);
  v.put("threads", std::int64_t{s.threads});

  v.table("material", false);
  v.put("density_kg_per_m3", s.material.density_kg_per_m3);
  v.put("k_normal_N_per_m", s.material.k_normal_N_per_m);
  v.put("k_shear_N_per_m", s.material.k_shear_N_per_m);
  v.put("tan_phi_mu", s.material.tan_phi_mu);

  if (s.bonds) {
    v.table("bonds", false);
    v.put("model", std::string(enum_name(kBondModels, s.bonds->model)));
    v.put("c_mu_N_per_m", s.bonds->c_mu_N_per_m);
    v.put("bond_initial_contacts", s.bonds->bond_initial_contacts);
  }
  if (s.gravity_m_per_s2) {
    v.table("gravity", false);
    v.put("acceleration_m_per_s2", std::vector<double>{s.gravity_m_per_s2->x, s.gravity_m_per_s2->y});
  }
  if (s.damping) {
    v.table("damping", false);
    v.put("alpha", s.damping->alpha);
  }
  if (s.free_rotation) {
    v.table("rotation", false);
    v.put("free", true);
  }

  if (s.particles.generate) {
    const Generation& g = *s.particles.generate;
    v.table("particles.generate", false);
    v.put("box_m", std::vector<double>{g.box.x_min_m, g.box.y_min_m, g.box.x_max_m, g.box.y_max_m});
    v.put("r_min_m", g.r_min_m);
    v.put("r_max_m", g.r_max_m);
    v.put("seed", as_int(g.seed, "particles.generate.seed"));
    if (g.count) v.put("count", as_int(*g.count, "particles.generate.count"));
    if (g.porosity) v.put("porosity", *g.porosity);
    v.put("method", std::string(enum_name(kMethods, g.method)));
    v.put("expansion_factor", g.expansion_factor);
    v.put("max_attempts_per_disc", as_int(g.max_attempts_per_disc, "particles.generate.max_attempts_per_disc"));
    v.put("expansion_stages", static_cast<std::int64_t>(g.expansion_stages));
    v.put("expansion_stage_ratio", g.expansion_stage_ratio);
    v.put("expansion_final_ratio", g.expansion_final_ratio);
    // Only when off: scenes written before the key existed stay byte-identical (run keys).
    if (!g.expansion_final_required) v.put("expansion_final_required", false);
    v.put("expansion_damping", g.expansion_damping);
    v.put("expansion_max_steps_per_stage",
          as_int(g.expansion_max_steps_per_stage, "particles.generate.expansion_max_steps_per_stage"));
  } else {
    v.table("particles", false);
    v.particle_arrays(s.particles);
  }

  v.table("time_step", false);
  v.put("safety", s.time_step.safety);
  if (s.time_step.dt_s) v.put("dt_s", *s.time_step.dt_s);
  v.put("recompute_every_steps", as_int(s.time_step.recompute_every_steps, "time_step.recompute_every_steps"));

  v.table("neighbour", false);
  if (s.neighbour.skin_m) v.put("skin_m", *s.neighbour.skin_m);
  v.put("resort_every_rebuilds", std::int64_t{s.neighbour.resort_every_rebuilds});

  v.table("output", false);
  v.put("path", s.output.path);
  v.put("snapshot_fields", s.output.snapshot_fields);
  v.put("snapshot_every_steps", as_int(s.output.snapshot_every_steps, "output.snapshot_every_steps"));
  v.put("series_every_steps", as_int(s.output.series_every_steps, "output.series_every_steps"));
  v.put("checkpoint_every_steps", as_int(s.output.checkpoint_every_steps, "output.checkpoint_every_steps"));

  v.table("stop", false);
  if (s.stop.end_time_s) v.put("end_time_s", *s.stop.end_time_s);
  if (s.stop.end_step) v.put("end_step", as_int(*s.stop.end_step, "stop.end_step"));
  v.put("check_every_steps", as_int(s.stop.check_every_steps, "stop.check_every_steps"));
  if (s.stop.monitor) {
    const MonitorStop& m = *s.stop.monitor;
    v.table("stop.monitor", false);
    v.put("monitor", std::string(enum_name(kMonitors, m.monitor)));
    if (m.monitor == MonitorId::wall_stress_Pa || m.wall != 0) v.put("wall", std::int64_t{m.wall});
    v.put("crossing", std::string(enum_name(kCrossings, m.crossing)));
    v.put("value", m.value);
    v.put("not_before_step", as_int(m.not_before_step, "stop.monitor.not_before_step"));
  }

  v.table("guards", false);
  if (s.guards.domain) {
    const Box& b = *s.guards.domain;
    v.put("domain_m", std::vector<double>{b.x_min_m, b.y_min_m, b.x_max_m, b.y_max_m});
  }
  v.put("max_overlap_over_diameter", s.guards.max_overlap_over_diameter);
  if (s.guards.max_energy_growth_rel) v.put("max_energy_growth_rel", *s.guards.max_energy_growth_rel);
  v.put("check_every_steps", as_int(s.guards.check_every_steps, "guards.check_every_steps"));

  // Walls last: [[walls]] with their [walls.servo] sub-tables.
  for (const Wall& w : s.walls) {
    v.table("walls", true);
    v.put("name", w.name);
    v.put("p0_m", std::vector<double>{w.p0_m.x, w.p0_m.y});
    v.put("p1_m", std::vector<double>{w.p1_m.x, w.p1_m.y});
    v.put("particles_on_left", w.particles_on_left);
    if (w.k_normal_N_per_m) v.put("k_normal_N_per_m", *w.k_normal_N_per_m);
    v.put("motion", std::string(enum_name(kWallMotions, w.motion)));
    if (w.motion == WallMotion::velocity) {
      v.put("velocity_m_per_s", std::vector<double>{w.velocity_m_per_s.x, w.velocity_m_per_s.y});
    }
    // Loaded length (before the [walls.servo] sub-table, which ends the wall's own table).
    switch (w.loaded_length) {
      case LoadedLength::touching_discs: v.put("loaded_length", std::string("touching_discs")); break;
      case LoadedLength::opposite_walls:
        if (w.opposite_walls[0].empty() && w.opposite_walls[1].empty()) {
          v.put("loaded_length", std::string("opposite_walls"));
        } else {
          v.put("loaded_length", std::vector<std::string>{w.opposite_walls[0], w.opposite_walls[1]});
        }
        break;
      case LoadedLength::given: v.put("loaded_length_m", w.loaded_length_m); break;
    }
    if (w.motion == WallMotion::servo) {
      v.table("walls.servo", false);
      v.put("target_stress_Pa", w.servo.target_stress_Pa);
      v.put("gain_alpha", w.servo.gain_alpha);
      if (w.servo.max_speed_m_per_s) v.put("max_speed_m_per_s", *w.servo.max_speed_m_per_s);
    }
  }

  // Stages after the walls: [[stages]] with [stages.walls.<name>], [stages.until] and
  // [stages.until.monitor] sub-tables.
  // A wall as a stage names it: its name when unique and not all digits, else its index.
  auto wall_ref = [&s](std::uint32_t w) {
    const std::string& name = w < s.walls.size() ? s.walls[w].name : std::string();
    bool unique = !name.empty() && name.find_first_not_of("0123456789") != std::string::npos;
    for (std::size_t o = 0; o < s.walls.size(); ++o) unique = unique && (o == w || s.walls[o].name != name);
    return unique ? name : std::to_string(w);
  };
  for (std::size_t k = 0; k < s.stages.size(); ++k) {
    const Stage& st = s.stages[k];
    const StageActions& a = st.actions;
    v.table("stages", true);
    v.put("name", st.name);
    if (a.tan_phi_mu) v.put("tan_phi_mu", *a.tan_phi_mu);
    if (a.gravity_m_per_s2) v.put("gravity_m_per_s2", std::vector<double>{a.gravity_m_per_s2->x, a.gravity_m_per_s2->y});
    if (a.damping_alpha) v.put("damping_alpha", *a.damping_alpha);
    if (a.remove_in_box) {
      const Box& b = *a.remove_in_box;
      v.put("remove_in_box_m", std::vector<double>{b.x_min_m, b.y_min_m, b.x_max_m, b.y_max_m});
    }
    if (a.scale_radii) v.put("scale_radii", *a.scale_radii);
    if (a.bond) v.put("bond", true);
    if (a.bond_in_box) {
      const Box& b = *a.bond_in_box;
      v.put("bond_in_box_m", std::vector<double>{b.x_min_m, b.y_min_m, b.x_max_m, b.y_max_m});
    }
    if (a.bond_c_mu_N_per_m) v.put("bond_c_mu_N_per_m", *a.bond_c_mu_N_per_m);
    if (a.set_c_mu_N_per_m) v.put("set_c_mu_N_per_m", *a.set_c_mu_N_per_m);
    if (a.scale_cohesion) v.put("scale_cohesion", *a.scale_cohesion);
    for (const StageWallAction& wa : a.walls) {
      const std::string& name = wa.wall < s.walls.size() ? s.walls[wa.wall].name : std::string();
      bool unique = !name.empty();
      for (std::size_t o = 0; o < s.walls.size(); ++o) unique = unique && (o == wa.wall || s.walls[o].name != name);
      // The wall's name as a TOML key when it is unique and a bare key, else its index.
      const bool bare = unique && name.find_first_not_of(
                                      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-") == std::string::npos &&
                        name.find_first_not_of("0123456789") != std::string::npos;
      v.table("stages.walls." + (bare ? name : std::to_string(wa.wall)), false);
      v.put("motion", std::string(enum_name(kWallMotions, wa.motion)));
      if (wa.motion == WallMotion::velocity && !wa.strain_rate_per_s) {
        v.put("velocity_m_per_s", std::vector<double>{wa.velocity_m_per_s.x, wa.velocity_m_per_s.y});
      }
      if (wa.target_stress_Pa) v.put("target_stress_Pa", *wa.target_stress_Pa);
      if (wa.strain_rate_per_s) {
        v.put("strain_rate_per_s", *wa.strain_rate_per_s);
        v.put("strain_rate_towards", wall_ref(wa.strain_rate_towards));
      }
    }
    const StageStop& u = st.until;
    v.table("stages.until", false);
    if (u.steps) v.put("steps", as_int(*u.steps, "stages.until.steps"));
    if (u.time_s) v.put("time_s", *u.time_s);
    if (u.max_steps) v.put("max_steps", as_int(*u.max_steps, "stages.until.max_steps"));
    v.put("check_every_steps", as_int(u.check_every_steps, "stages.until.check_every_steps"));
    if (u.equilibrium) {
      v.put("equilibrium", std::string(enum_name(kCriteria, u.equilibrium->criterion)));
      v.put("equilibrium_value", u.equilibrium->value);
      if (u.equilibrium->servo_stress_tolerance_rel) {
        v.put("servo_stress_tolerance_rel", *u.equilibrium->servo_stress_tolerance_rel);
      }
      if (u.equilibrium->servo_stress_tolerance_Pa) {
        v.put("servo_stress_tolerance_Pa", *u.equilibrium->servo_stress_tolerance_Pa);
      }
    }
    if (u.monitor) {
      const MonitorStop& m = *u.monitor;
      v.table("stages.until.monitor", false);
      v.put("monitor", std::string(enum_name(kMonitors, m.monitor)));
      if (m.monitor == MonitorId::wall_stress_Pa || m.wall != 0) v.put("wall", std::int64_t{m.wall});
      v.put("crossing", std::string(enum_name(kCrossings, m.crossing)));
      v.put("value", m.value);
      v.put("not_before_step", as_int(m.not_before_step, "stages.until.monitor.not_before_step"));
    }
    if (u.strain) {
      const StrainStop& e = *u.strain;
      v.table("stages.until.strain", false);
      v.put("walls", std::vector<std::string>{wall_ref(e.walls[0]), wall_ref(e.walls[1])});
      if (e.minus_walls) {
        v.put("minus_walls", std::vector<std::string>{wall_ref((*e.minus_walls)[0]), wall_ref((*e.minus_walls)[1])});
      }
      v.put("crossing", std::string(enum_name(kCrossings, e.crossing)));
      v.put("value", e.value);
    }
  }
}

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

class TomlWriter final : public Visitor {
 public:
  std::string text =
      "# demla DEM scene, written by demla (SI units; see data/scenes/README.md)\n";

  void table(const std::string& path, bool array_element) override {
    text += array_element ? "\n[[" + path + "]]\n" : "\n[" + path + "]\n";
  }
  void put(std::string_view key, double v) override { line(key, format_double(v)); }
  void put(std::string_view key, std::int64_t v) override { line(key, std::to_string(v)); }
  void put(std::string_view key, bool v) override { line(key, v ? "true" : "false"); }
  void put(std::string_view key, const std::string& v) override { line(key, quote(v)); }
  void put(std::string_view key, const std::vector<double>& v) override {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i > 0) s += (i % 8 == 0) ? ",\n  " : ", ";
      s += format_double(v[i]);
    }
    line(key, s + "]");
  }
  void put(std::string_view key, const std::vector<std::string>& v) override {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + quote(v[i]);
    line(key, s + "]");
  }
  void particle_arrays(const ParticleInit& p) override {
    put("x_m", p.x_m);
    put("y_m", p.y_m);
    put("radius_m", p.radius_m);
    if (!p.vx_m_per_s.empty()) put("vx_m_per_s", p.vx_m_per_s);
    if (!p.vy_m_per_s.empty()) put("vy_m_per_s", p.vy_m_per_s);
    if (!p.fixed.empty()) {
      std::string s = "[";
      for (std::size_t i = 0; i < p.fixed.size(); ++i) {
        if (i > 0) s += (i % 32 == 0) ? ",\n  " : ", ";
        s += p.fixed[i] ? "1" : "0";
      }
      line("fixed", s + "]");
    }
  }

 private:
  void line(std::string_view key, const std::string& value) {
    text.append(key).append(" = ").append(value).append("\n");
  }
};

class Flattener final : public Visitor {
 public:
  std::vector<SceneField> fields;

  void table(const std::string& path, bool array_element) override {
    if (array_element) {
      prefix_ = path + "[" + std::to_string(counts_[path]++) + "]";
      array_prefix_ = prefix_;
      array_name_ = path;
    } else if (!array_name_.empty() && path.rfind(array_name_ + ".", 0) == 0) {
      prefix_ = array_prefix_ + path.substr(array_name_.size());
    } else {
      prefix_ = path;
      array_name_.clear();
    }
  }
  void put(std::string_view key, double v) override { add(key, v); }
  void put(std::string_view key, std::int64_t v) override { add(key, v); }
  void put(std::string_view key, bool v) override { add(key, v); }
  void put(std::string_view key, const std::string& v) override { add(key, v); }
  void put(std::string_view key, const std::vector<double>& v) override { add(key, v); }
  void put(std::string_view key, const std::vector<std::string>& v) override { add(key, v); }
  void particle_arrays(const ParticleInit& p) override {
    add("count", static_cast<std::int64_t>(p.x_m.size()));
  }

 private:
  void add(std::string_view key, SceneValue v) {
    fields.push_back({prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key), std::move(v)});
  }
  std::string prefix_;
  std::string array_prefix_;
  std::string array_name_;
  std::map<std::string, int> counts_;
};

}  // namespace

std::string scene_to_toml(const Scene& scene) {
  TomlWriter w;
  visit(scene, w);
  return w.text;
}

void save_scene(const fs::path& path, const Scene& scene) { write_text_atomically(path, scene_to_toml(scene)); }

std::vector<SceneField> flatten_scene(const Scene& scene) {
  Flattener f;
  visit(scene, f);
  return f.fields;
}

}  // namespace demla::dem
