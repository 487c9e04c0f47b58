// The record of a `demla cliff` run (cliff_record.hpp): one table of keys per entry drives
// both the writer and the reader.
#include "demla/experiments/cliff_record.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include <nlohmann/json.hpp>

#include "demla/dem/monitors.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/dem/stages.hpp"

namespace demla::dem {

namespace {

using nlohmann::json;

// The keys of each entry, in one place: `v(key, field)` for a field, `v.pair(key, a, b)` for
// a two-number array, `v.object(key, fn)` for a nested object whose keys fn visits.
template <class R, class V> void visit(R& r, V& v) requires std::is_same_v<std::remove_const_t<R>, CliffStageEntry> {
  v("name", r.name);
  v("start_step", r.start_step);
  v("steps", r.steps);
  v("status", r.status);
}
template <class R, class V> void visit(R& r, V& v) requires std::is_same_v<std::remove_const_t<R>, CliffGeostaticBandEntry> {
  v("depth_m", r.depth_m);
  v("sigma_v_kPa", r.sigma_v_kPa);
  v("gamma_z_kPa", r.gamma_z_kPa);
  v("rel_error", r.rel_error);
  v("sigma_h_kPa", r.sigma_h_kPa);
}
template <class R, class V> void visit(R& r, V& v) requires std::is_same_v<std::remove_const_t<R>, CliffGeostaticEntry> {
  v("x_range_m", r.x_range_m);
  v("surface_y_m", r.surface_y_m);
  v("max_abs_rel_error", r.max_abs_rel_error);
  v("mean_K0", r.mean_K0);
  v("bands", r.bands);
}
template <class R, class V> void visit(R& r, V& v) requires std::is_same_v<std::remove_const_t<R>, CliffFailureEntry> {
  v("index", r.index);
  v("c_over_gammaH", r.c_over_gammaH);
  v("L_over_H", r.L_over_H);
  v("cohesion_kPa", r.cohesion_kPa);
  v("moving_particles", r.moving_particles);
  v.object("onset_bracket", [&](auto& b) {
    b.pair("c_over_gammaH", r.c_fail_over_gammaH, r.c_over_gammaH);  // [failed, stood]
    b.renamed_pair("c_mu_N_per_m", "c_cont_N", r.c_fail_N_per_m, r.c_stand_N_per_m);
    b("tolerance_rel", r.tolerance_rel);
  });
  v("crest_at_rest_over_H", r.crest_at_rest_over_H);
  v("L_onset_over_H", r.L_onset_over_H);
  v("removed_particles", r.removed_particles);
  v("particles_at_rest", r.particles_at_rest);
  v("surface_slope_at_rest_deg", r.surface_slope_at_rest_deg);
  v("surface_slope_points", r.surface_slope_points);
  v("onset_step", r.onset_step);
  v("rest_step", r.rest_step);
  v("follow_steps", r.follow_steps);
  v("quiet_steps", r.quiet_steps);
  v("quiet_move_over_r_max", r.quiet_move_over_r_max);
  v("rest_by", r.rest_by);
  v("lowering_steps", r.lowering_steps);
  v("step_fraction", r.step_fraction);
  v("bisections", r.bisections);
  v("wall_time_bracket_s", r.wall_time_bracket_s);
  v("wall_time_follow_s", r.wall_time_follow_s);
  // (Records from before the events were measured on the rest profile have none of these.)
  v.may_lack("kind", r.kind);
  v.may_lack("kind_rule", r.kind_rule);
  v.may_lack("crest_before_over_H", r.crest_before_over_H);
  v.may_lack("mechanism_rear_over_H", r.mechanism_rear_over_H);
  v.may_lack("detached_area_over_H2", r.detached_area_over_H2);
  v.may_lack("remnant_fraction", r.remnant_fraction);
  v.may_lack("moved_particles", r.moved_particles);
}
template <class R, class V> void visit(R& r, V& v) requires std::is_same_v<std::remove_const_t<R>, CliffWeatheringEntry> {
  v("erosion", r.erosion);
  v("failures_requested", r.failures_requested);
  v("stop", r.stop);
  v("dem_steps", r.dem_steps);
  v("wall_time_s", r.wall_time_s);
  v("snapshots", r.snapshots);
  v("resumed_after_failure", r.resumed_after_failure);
  v("erosion_distance_over_r_max", r.erosion_distance_over_r_max);
  v("erosion_min_distance_over_H", r.erosion_min_distance_over_H);
  v("erosion_distance_m", r.erosion_distance_m);
  v("onset_ke_ratio", r.onset_ke_ratio);
  v("onset_energy", r.onset_energy);
  v("step_fraction", r.step_fraction);
  v("settle_crossings", r.settle_crossings);
  v("tolerance_rel", r.tolerance_rel);
  v("min_follow_crossings", r.min_follow_crossings);
  v("max_follow_crossings", r.max_follow_crossings);
  v("rest_ke_fraction", r.rest_ke_fraction);
  v("rest_window_crossings", r.rest_window_crossings);
  v("rest_move_over_r_max", r.rest_move_over_r_max);
  v("rest_damping", r.rest_damping);
  v("max_quiet_crossings", r.max_quiet_crossings);
  v("figures", r.figures);
  v("debris_slope_deg", r.debris_slope_deg);
  v.may_lack("crest_move_over_r_max", r.crest_move_over_r_max);
  v.may_lack("min_failure_area_over_H2", r.min_failure_area_over_H2);
  v.may_lack("max_remnant_fraction", r.max_remnant_fraction);
}
template <class R, class V> void visit(R& r, V& v) requires std::is_same_v<std::remove_const_t<R>, CliffLaFailureEntry> {
  v("index", r.index);
  v("c_over_gammaH", r.c_over_gammaH);
  v("L_over_H", r.L_over_H);
  v("cascade", r.cascade);
}
template <class R, class V> void visit(R& r, V& v) requires std::is_same_v<std::remove_const_t<R>, CliffLaEntry> {
  v("failures", r.failures);
  v("stop", r.stop);
}
template <class R, class V> void visit(R& r, V& v) requires std::is_same_v<std::remove_const_t<R>, CliffFrontsEventEntry> {
  v("index", r.index);
  v("time_yr", r.time_yr);
  v("L_over_H", r.L_over_H);
  v("L_surface_over_H", r.L_surface_over_H);
  v("kind", r.kind);
  v("detached_area_over_H2", r.detached_area_over_H2);
  v("detached_mass_kg_per_m", r.detached_mass_kg_per_m);
  v("moved_particles", r.moved_particles);
  v("bonded_fraction", r.bonded_fraction);
  v("largest_cluster_area_over_H2", r.largest_cluster_area_over_H2);
  v("largest_cluster_discs", r.largest_cluster_discs);
  v("removed_particles", r.removed_particles);
  v("particles_at_rest", r.particles_at_rest);
  v("bonds_holding_at_rest", r.bonds_holding_at_rest);
  v("onset_step", r.onset_step);
  v("rest_step", r.rest_step);
  v("onset_time_s", r.onset_time_s);
  v("rest_time_s", r.rest_time_s);
  v("follow_steps", r.follow_steps);
  v("quiet_steps", r.quiet_steps);
  v("rest_by", r.rest_by);
  v("wall_time_follow_s", r.wall_time_follow_s);
}
template <class R, class V> void visit(R& r, V& v) requires std::is_same_v<std::remove_const_t<R>, CliffRetreatPointEntry> {
  v("time_yr", r.time_yr);
  v("L_over_H", r.L_over_H);
  v("L_surface_over_H", r.L_surface_over_H);
  v("step", r.step);
}
template <class R, class V> void visit(R& r, V& v) requires std::is_same_v<std::remove_const_t<R>, CliffFrontsEntry> {
  v("c_ini_kPa", r.c_ini_kPa);
  v("vx_m_per_yr", r.vx_m_per_yr);
  v("vy_m_per_yr", r.vy_m_per_yr);
  v("vD_per_yr", r.vD_per_yr);
  v("delta_x_m", r.delta_x_m);
  v("delta_y_m", r.delta_y_m);
  v("time_scale_C", r.time_scale_C);
  v("update_every_steps", r.update_every_steps);
  v("max_years", r.max_years);
  v("max_events", r.max_events);
  v("series_every_years", r.series_every_years);
  v("wedge_min_area_over_H2", r.wedge_min_area_over_H2);
  v("c_ini_mu_N_per_m", r.c_ini_mu_N_per_m);
  v("erosion", r.erosion);
  v("onset_energy", r.onset_energy);
  v("onset_ke_ratio", r.onset_ke_ratio);
  v("fully_weathered_yr", r.fully_weathered_yr);
  v("time_yr", r.time_yr);
  v("stop", r.stop);
  v("stop_message", r.stop_message);
  v("dem_steps", r.dem_steps);
  v("weathering_steps", r.weathering_steps);
  v("follow_steps", r.follow_steps);
  v("cohesion_updates", r.cohesion_updates);
  v("wall_time_s", r.wall_time_s);
  v("snapshots", r.snapshots);
  v("figures", r.figures);
  v("events", r.events);
  v("series", r.series);
}
template <class R, class V> void visit(R& r, V& v) requires std::is_same_v<std::remove_const_t<R>, CliffRecord> {
  v("cliff", r.cliff);
  v("complete", r.complete);
  v("particles", r.particles);
  v("wall_time_s", r.wall_time_s);
  v("lambda", r.lambda);
  v("failures", r.failures);
  v("run_file", r.run_file);
  v("step", r.step);
  v("time_s", r.time_s);
  v("calibration", r.calibration);
  v("height_m", r.height_m);
  v("unit_weight_kN_m3", r.unit_weight_kN_m3);
  v("phi_deg", r.phi_deg);
  v("tan_phi_mu", r.tan_phi_mu);
  v("density_kg_per_m3", r.density_kg_per_m3);
  v("radii_m", r.radii_m);
  v("first_failure_cohesion_kPa", r.first_failure_cohesion_kPa);
  v.renamed("first_failure_c_mu_N_per_m", "first_failure_c_cont_N", r.first_failure_c_mu_N_per_m);
  v.renamed("bond_c_mu_N_per_m", "bond_cohesion_N", r.bond_c_mu_N_per_m);
  v("withdraw_speed_m_per_s", r.withdraw_speed_m_per_s);
  v("withdraw_speed_over_wave_speed", r.withdraw_speed_over_wave_speed);
  v("porosity", r.porosity);
  v("stages", r.stages);
  v("bonds_intact", r.bonds_intact);
  v("bonds_broken_tension", r.bonds_broken_tension);
  v("kinetic_energy_over_MgH", r.kinetic_energy_over_MgH);
  v("geostatic", r.geostatic);
  v("slope_angle_deg", r.slope_angle_deg);
  // (A record from before the run's time was counted over invocations has neither: its
  // wall_time_s is its last invocation's, counted as one.)
  v.may_lack("wall_time_this_invocation_s", r.wall_time_this_invocation_s);
  v.may_lack("invocations", r.invocations);
  v("weathering", r.weathering);
  v("limit_analysis", r.limit_analysis);
  v("fronts", r.fronts);
}

template <class R, class V> void visit(R& f, V& v) requires std::is_same_v<std::remove_const_t<R>, SuccessiveFailure> {
  v("index", f.index);
  v.renamed("c_stand_N_per_m", "c_stand_N", f.c_stand_N_per_m);
  v.renamed("c_fail_N_per_m", "c_fail_N", f.c_fail_N_per_m);
  v("c_stand_Pa", f.c_stand_Pa);
  v("c_fail_Pa", f.c_fail_Pa);
  v("c_over_gammaH", f.c_over_gammaH);
  v("c_fail_over_gammaH", f.c_fail_over_gammaH);
  v("L_over_H", f.L_over_H);
  v("crest_at_rest_over_H", f.crest_at_rest_over_H);
  v("L_onset_over_H", f.L_onset_over_H);
  v("moving_particles", f.moving_particles);
  v("lowering_steps", f.lowering_steps);
  v("bisections", f.bisections);
  v("removed_particles", f.removed_particles);
  v("particles_at_rest", f.particles_at_rest);
  v("debris_slope_deg", f.debris_slope_deg);
  v("debris_slope_points", f.debris_slope_points);
  v("onset_step", f.onset_step);
  v("rest_step", f.rest_step);
  v("follow_steps", f.follow_steps);
  v("quiet_steps", f.quiet_steps);
  v("quiet_move_over_r_max", f.quiet_move_over_r_max);
  v("rest_by", f.rest_by);
  v("seconds_bracket", f.seconds_bracket);
  v("seconds_follow", f.seconds_follow);
  v.may_lack("kind", f.kind);
  v.may_lack("kind_rule", f.kind_rule);
  v.may_lack("crest_before_over_H", f.crest_before_over_H);
  v.may_lack("mechanism_rear_over_H", f.mechanism_rear_over_H);
  v.may_lack("detached_area_over_H2", f.detached_area_over_H2);
  v.may_lack("remnant_fraction", f.remnant_fraction);
  v.may_lack("moved_particles", f.moved_particles);
  v.may_lack("left_in_place_ids", f.left_in_place_ids);
}
template <class R, class V> void visit(R& r, V& v) requires std::is_same_v<std::remove_const_t<R>, WeatheringLowering> {
  v("index", r.index);
  v("lowering_steps", r.lowering_steps);
}
template <class R, class V> void visit(R& r, V& v) requires std::is_same_v<std::remove_const_t<R>, WeatheringProgress> {
  v("key", r.key);
  v("failures", r.failures);
  v.renamed("c_stand_N_per_m", "c_stand_N", r.c_stand_N_per_m);
  v("lowering", r.lowering);
  v("checkpoint_step", r.checkpoint_step);
  v("checkpoint_file", r.checkpoint_file);
  v.may_lack("wall_time_total_s", r.wall_time_total_s);
  v.may_lack("invocations", r.invocations);
}

template <class R, class V> void visit(R& e, V& v) requires std::is_same_v<std::remove_const_t<R>, FrontsEvent> {
  v("index", e.index);
  v("time_yr", e.time_yr);
  v("onset_time_s", e.onset_time_s);
  v("rest_time_s", e.rest_time_s);
  v("onset_step", e.onset_step);
  v("rest_step", e.rest_step);
  v("L_over_H", e.L_over_H);
  v("L_surface_over_H", e.L_surface_over_H);
  v("kind", e.kind);
  v("detached_area_over_H2", e.detached_area_over_H2);
  v("detached_mass_kg_per_m", e.detached_mass_kg_per_m);
  v("moved_particles", e.moved_particles);
  v("bonded_fraction", e.bonded_fraction);
  v("largest_cluster_area_over_H2", e.largest_cluster_area_over_H2);
  v("largest_cluster_discs", e.largest_cluster_discs);
  v("removed_particles", e.removed_particles);
  v("particles_at_rest", e.particles_at_rest);
  v("bonds_holding_at_rest", e.bonds_holding_at_rest);
  v("left_in_place_ids", e.left_in_place_ids);
  v("rest_by", e.rest_by);
  v("follow_steps", e.follow_steps);
  v("quiet_steps", e.quiet_steps);
  v("seconds", e.seconds);
}
template <class R, class V> void visit(R& p, V& v) requires std::is_same_v<std::remove_const_t<R>, RetreatPoint> {
  v("time_yr", p.time_yr);
  v("L_over_H", p.L_over_H);
  v("L_surface_over_H", p.L_surface_over_H);
  v("step", p.step);
}
template <class R, class V> void visit(R& a, V& v) requires std::is_same_v<std::remove_const_t<R>, FrontsStart> {
  v("events", a.events);
  v("series", a.series);
  v("time_yr", a.time_yr);
  v("next_series_yr", a.next_series_yr);
  v("cohesion_updates", a.cohesion_updates);
}
template <class R, class V> void visit(R& r, V& v) requires std::is_same_v<std::remove_const_t<R>, FrontsProgress> {
  v("key", r.key);
  v("at", r.at);
  v("checkpoint_step", r.checkpoint_step);
  v("checkpoint_file", r.checkpoint_file);
  v("wall_time_total_s", r.wall_time_total_s);
  v("invocations", r.invocations);
}

template <class T> struct is_optional : std::false_type {};
template <class T> struct is_optional<std::optional<T>> : std::true_type {};
template <class T> struct is_vector : std::false_type {};
template <class T> struct is_vector<std::vector<T>> : std::true_type {};
template <class T> struct is_entry_list : std::false_type {};  // a list of entries (objects)
template <class T>
struct is_entry_list<std::vector<T>> : std::bool_constant<std::is_class_v<T> && !std::is_same_v<T, std::string>> {};

class Writer {
 public:
  explicit Writer(json& j) : j_(j) {}
  template <class T> void operator()(const char* key, const T& x) {
    if constexpr (is_optional<T>::value) {
      if (x) (*this)(key, *x);
    } else {
      j_[key] = value(x);
    }
  }
  template <class T> void may_lack(const char* key, const T& x) { (*this)(key, x); }
  // A key renamed in this version: written under its new name.
  template <class T> void renamed(const char* key, const char*, const T& x) { (*this)(key, x); }
  void pair(const char* key, double a, double b) { j_[key] = {a, b}; }
  void renamed_pair(const char* key, const char*, double a, double b) { pair(key, a, b); }
  template <class Fn> void object(const char* key, Fn&& fn) {
    json sub = json::object();
    Writer w(sub);
    fn(w);
    j_[key] = std::move(sub);
  }

 private:
  template <class T> static json value(const T& x) {
    if constexpr (std::is_class_v<T> && !std::is_same_v<T, std::string> && !is_vector<T>::value &&
                  !std::is_same_v<T, std::array<double, 2>>) {
      json sub = json::object();
      Writer w(sub);
      visit(x, w);
      return sub;
    } else if constexpr (is_entry_list<T>::value) {
      json a = json::array();
      for (const auto& e : x) a.push_back(value(e));
      return a;
    } else {
      return json(x);
    }
  }
  json& j_;
};

class Reader {
 public:
  Reader(const json& j, std::string path) : j_(j), path_(std::move(path)) {}
  template <class T> void operator()(const char* key, T& x) {
    if constexpr (is_optional<T>::value) {
      if (!j_.contains(key)) {
        x.reset();
        return;
      }
      x.emplace();
      (*this)(key, *x);
    } else {
      if (!j_.contains(key)) throw std::runtime_error("no key " + name(key));
      x = value<T>(j_.at(key), name(key));
    }
  }
  template <class T> void may_lack(const char* key, T& x) {
    if (j_.contains(key)) (*this)(key, x);
  }
  // A key renamed in this version: read under its new name, else its old one (a record of the
  // earlier version).
  template <class T> void renamed(const char* key, const char* old_key, T& x) {
    (*this)(!j_.contains(key) && j_.contains(old_key) ? old_key : key, x);
  }
  void pair(const char* key, double& a, double& b) {
    const std::array<double, 2> p = value<std::array<double, 2>>(at(key), name(key));
    a = p[0];
    b = p[1];
  }
  void renamed_pair(const char* key, const char* old_key, double& a, double& b) {
    pair(!j_.contains(key) && j_.contains(old_key) ? old_key : key, a, b);
  }
  template <class Fn> void object(const char* key, Fn&& fn) {
    const json& sub = at(key);
    if (!sub.is_object()) throw std::runtime_error(name(key) + " is not an object");
    Reader r(sub, name(key));
    fn(r);
  }

 private:
  const json& at(const char* key) const {
    if (!j_.contains(key)) throw std::runtime_error("no key " + name(key));
    return j_.at(key);
  }
  std::string name(const char* key) const {
    std::string n(1, '\'');
    if (!path_.empty()) n.append(path_).push_back('.');
    n.append(key).push_back('\'');
    return n;
  }
  template <class T> static T value(const json& j, const std::string& name) {
    if constexpr (std::is_same_v<T, bool>) {
      if (!j.is_boolean()) throw std::runtime_error(name + " is not true or false");
      return j.get<bool>();
    } else if constexpr (std::is_same_v<T, double>) {
      if (j.is_null()) return std::numeric_limits<double>::quiet_NaN();  // how a NaN is written
      if (!j.is_number()) throw std::runtime_error(name + " is not a number");
      return j.get<double>();
    } else if constexpr (std::is_integral_v<T>) {
      const bool negative = j.is_number_integer() && !j.is_number_unsigned() && j.get<std::int64_t>() < 0;
      if (!j.is_number_integer() || (std::is_unsigned_v<T> && negative))
        throw std::runtime_error(name + " is not " + (std::is_unsigned_v<T> ? "a count" : "an integer"));
      return j.get<T>();
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!j.is_string()) throw std::runtime_error(name + " is not a text");
      return j.get<std::string>();
    } else if constexpr (std::is_same_v<T, std::array<double, 2>>) {
      if (!j.is_array() || j.size() != 2) throw std::runtime_error(name + " is not a pair of numbers");
      return {value<double>(j[0], name + "[0]"), value<double>(j[1], name + "[1]")};
    } else if constexpr (is_vector<T>::value) {
      if (!j.is_array()) throw std::runtime_error(name + " is not a list");
      T out;
      for (std::size_t k = 0; k < j.size(); ++k)
        out.push_back(value<typename T::value_type>(j[k], name.substr(0, name.size() - 1) + "[" + std::to_string(k) + "]'"));
      return out;
    } else {
      if (!j.is_object()) throw std::runtime_error(name + " is not an object");
      T out;
      Reader r(j, name.substr(1, name.size() - 2));
      visit(out, r);
      return out;
    }
  }
  const json& j_;
  std::string path_;
};

}  // namespace

CliffRecord cliff_record(const CliffSpec& spec, const Scene& scene, const State& state,
                         const std::vector<StageRecord>& stages, bool complete, const std::string& run_file) {
  const CliffDerived d = derive(spec);
  CliffRecord r;
  r.cliff = spec.name;
  r.complete = complete;
  r.particles = state.particles.size();
  r.lambda = spec.lambda;
  r.run_file = run_file;
  r.step = state.step;
  r.time_s = state.time_s;
  r.calibration = spec.calibration_source;
  r.height_m = spec.height_m;
  r.unit_weight_kN_m3 = spec.unit_weight_N_per_m3 / 1e3;
  r.phi_deg = spec.phi_deg;
  r.tan_phi_mu = d.tan_phi_mu;
  r.density_kg_per_m3 = d.density_kg_per_m3;
  r.radii_m = {d.r_min_m, d.r_max_m};
  r.first_failure_cohesion_kPa = d.first_failure_cohesion_Pa / 1e3;
  r.first_failure_c_mu_N_per_m = d.first_failure_c_mu_N_per_m;
  r.bond_c_mu_N_per_m = d.bond_c_mu_N_per_m;
  r.withdraw_speed_m_per_s = d.withdraw_speed_m_per_s;
  r.withdraw_speed_over_wave_speed = d.withdraw_speed_m_per_s / d.wave_speed_m_per_s;
  r.porosity = cliff_porosity(spec, state);
  for (const StageRecord& s : stages) {
    CliffStageEntry e;
    e.name = s.name;
    e.start_step = s.start_step;
    if (s.end_step) {
      e.steps = *s.end_step - s.start_step;
      e.status = s.status;
    }
    r.stages.push_back(e);
  }
  const Monitors m = compute_monitors(scene_for_stage(scene, scene.stages.size() - 1), state);
  r.bonds_intact = m.bonds_intact;
  r.bonds_broken_tension = m.bonds_broken_tension;
  r.kinetic_energy_over_MgH = m.kinetic_energy_J / cliff_energy_scale_J(spec, state);
  if (complete) {
    const GeostaticCheck g = geostatic_check(spec, state);
    CliffGeostaticEntry geo;
    geo.x_range_m = {g.x_min_m, g.x_max_m};
    geo.surface_y_m = g.surface_y_m;
    geo.max_abs_rel_error = g.max_abs_rel_error;
    geo.mean_K0 = g.mean_k0;
    for (const GeostaticBand& b : g.bands)
      geo.bands.push_back({b.depth_m, b.sigma_v_Pa / 1e3, b.gamma_z_Pa / 1e3, b.sigma_h_Pa / 1e3, b.rel_error});
    r.geostatic = geo;
    r.slope_angle_deg = surface_slope(spec, state).angle_deg;
  }
  return r;
}

KindRejudging rejudge_event_kinds(std::vector<CliffFailureEntry>& failures, double strip_over_H, const EventKindRule& rule) {
  KindRejudging r;
  double crest_before = 0.0;  // the face
  for (CliffFailureEntry& e : failures) {
    if (e.kind_rule.empty() && !e.kind.empty()) {
      const std::string kind =
          event_kind_of(e.detached_area_over_H2, e.remnant_fraction, e.L_over_H - crest_before, strip_over_H, rule);
      ++r.rejudged;
      r.changed += kind != e.kind;
      e.kind = kind;
      e.kind_rule = std::string(kEventKindRule) + " (re-judged)";
      e.crest_before_over_H = crest_before;
    }
    crest_before = e.L_over_H;
  }
  return r;
}

CliffFrontsEntry cliff_fronts_entry(const FrontsResult& r, const CliffSpec& spec) {
  const FrontsSpec& f = spec.fronts;
  CliffFrontsEntry e;
  e.c_ini_kPa = f.c_ini_Pa / 1e3;
  e.vx_m_per_yr = f.vx_m_per_yr;
  e.vy_m_per_yr = f.vy_m_per_yr;
  e.vD_per_yr = f.vD_per_yr;
  e.delta_x_m = f.delta_x_m();
  e.delta_y_m = f.delta_y_m();
  e.time_scale_C = f.time_scale_C;
  e.update_every_steps = f.update_every_steps;
  e.max_years = f.max_years;
  e.max_events = f.max_events;
  e.series_every_years = f.series_every_years;
  e.wedge_min_area_over_H2 = f.wedge_min_area_over_H2;
  e.c_ini_mu_N_per_m = r.c_ini_mu_N_per_m;
  e.erosion = to_string(spec.weathering.erosion);
  e.onset_energy = spec.weathering.weathering.onset_bonded_only ? "bonded" : "all";
  e.onset_ke_ratio = spec.weathering.weathering.onset_ke_ratio;
  e.fully_weathered_yr = std::isfinite(r.fully_weathered_yr) ? r.fully_weathered_yr : std::numeric_limits<double>::quiet_NaN();
  e.time_yr = r.time_yr;
  e.stop = r.stop;
  e.stop_message = r.stop_message;
  e.dem_steps = r.dem_steps;
  e.weathering_steps = r.weathering_steps;
  e.follow_steps = r.follow_steps;
  e.cohesion_updates = r.cohesion_updates;
  e.wall_time_s = r.seconds;
  for (const FrontsEvent& x : r.events) {
    CliffFrontsEventEntry v;
    v.index = x.index;
    v.time_yr = x.time_yr;
    v.L_over_H = x.L_over_H;
    v.L_surface_over_H = x.L_surface_over_H;
    v.kind = x.kind;
    v.detached_area_over_H2 = x.detached_area_over_H2;
    v.detached_mass_kg_per_m = x.detached_mass_kg_per_m;
    v.moved_particles = x.moved_particles;
    v.bonded_fraction = x.bonded_fraction;
    v.largest_cluster_area_over_H2 = x.largest_cluster_area_over_H2;
    v.largest_cluster_discs = x.largest_cluster_discs;
    v.removed_particles = x.removed_particles;
    v.particles_at_rest = x.particles_at_rest;
    v.bonds_holding_at_rest = x.bonds_holding_at_rest;
    v.onset_step = x.onset_step;
    v.rest_step = x.rest_step;
    v.onset_time_s = x.onset_time_s;
    v.rest_time_s = x.rest_time_s;
    v.follow_steps = x.follow_steps;
    v.quiet_steps = x.quiet_steps;
    v.rest_by = x.rest_by;
    v.wall_time_follow_s = x.seconds;
    e.events.push_back(std::move(v));
  }
  for (const RetreatPoint& p : r.series) e.series.push_back({p.time_yr, p.L_over_H, p.L_surface_over_H, p.step});
  return e;
}

CliffFailureEntry cliff_failure_entry(const SuccessiveFailure& f, const SuccessiveSpec& w) {
  CliffFailureEntry e;
  e.index = f.index;
  e.c_over_gammaH = f.c_over_gammaH;
  e.c_fail_over_gammaH = f.c_fail_over_gammaH;
  e.c_stand_N_per_m = f.c_stand_N_per_m;
  e.c_fail_N_per_m = f.c_fail_N_per_m;
  e.tolerance_rel = w.weathering.tolerance_rel;
  e.cohesion_kPa = f.c_stand_Pa / 1e3;
  e.L_over_H = f.L_over_H;
  e.crest_at_rest_over_H = f.crest_at_rest_over_H;
  e.L_onset_over_H = f.L_onset_over_H;
  e.moving_particles = f.moving_particles;
  e.removed_particles = f.removed_particles;
  e.particles_at_rest = f.particles_at_rest;
  e.surface_slope_at_rest_deg = f.debris_slope_deg;
  e.surface_slope_points = f.debris_slope_points;
  e.onset_step = f.onset_step;
  e.rest_step = f.rest_step;
  e.follow_steps = f.follow_steps;
  e.quiet_steps = f.quiet_steps;
  e.quiet_move_over_r_max = f.quiet_move_over_r_max;
  e.rest_by = f.rest_by;
  e.lowering_steps = f.lowering_steps;
  e.step_fraction = w.weathering.step_fraction;
  e.bisections = f.bisections;
  e.wall_time_bracket_s = f.seconds_bracket;
  e.wall_time_follow_s = f.seconds_follow;
  e.kind = f.kind;
  e.kind_rule = f.kind_rule;
  e.crest_before_over_H = f.crest_before_over_H;
  e.mechanism_rear_over_H = f.mechanism_rear_over_H;
  e.detached_area_over_H2 = f.detached_area_over_H2;
  e.remnant_fraction = f.remnant_fraction;
  e.moved_particles = f.moved_particles;
  return e;
}

namespace {

// A record as JSON text: "schema" then its keys.
template <class R> std::string record_text(const R& r, const std::string& schema, int indent) {
  json j = json::object();
  j["schema"] = schema;
  Writer w(j);
  visit(r, w);
  return j.dump(indent);
}

// A record from JSON text of the schema given (a text without "schema" is taken as of it).
template <class R> R parse_record(std::string_view text, const std::string& where, const std::string& schema,
                                  const char* what) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw std::runtime_error(where + ": not a " + what + " (" + e.what() + ")");
  }
  if (!j.is_object()) throw std::runtime_error(where + ": not a " + std::string(what) + " (not a JSON object)");
  if (j.contains("schema") && !j["schema"].is_string()) throw std::runtime_error(where + ": 'schema' is not a text");
  const std::string found = j.value("schema", schema);
  if (found != schema) {
    throw std::runtime_error(where + ": schema " + found + ", this demla reads " + schema + " (a " + what +
                             " written by another version of demla)");
  }
  R r;
  try {
    Reader rd(j, "");
    visit(r, rd);
  } catch (const std::exception& e) {
    throw std::runtime_error(where + ": not a " + what + ": " + e.what());
  }
  return r;
}

const std::string kCliffSchema = "demla.cliff/" + std::to_string(kCliffRecordVersion);
const std::string kProgressSchema = "demla.cliff-weathering/1";
const std::string kFrontsProgressSchema = "demla.cliff-fronts/1";

}  // namespace

std::string cliff_record_text(const CliffRecord& r) { return record_text(r, kCliffSchema, 2); }

CliffRecord parse_cliff_record(std::string_view text, const std::string& where) {
  return parse_record<CliffRecord>(text, where, kCliffSchema, "demla cliff record");
}

std::string weathering_progress_text(const WeatheringProgress& p) { return record_text(p, kProgressSchema, 1); }

WeatheringProgress parse_weathering_progress(std::string_view text, const std::string& where) {
  return parse_record<WeatheringProgress>(text, where, kProgressSchema, "demla weathering progress file");
}

std::string fronts_progress_text(const FrontsProgress& p) { return record_text(p, kFrontsProgressSchema, 1); }

FrontsProgress parse_fronts_progress(std::string_view text, const std::string& where) {
  return parse_record<FrontsProgress>(text, where, kFrontsProgressSchema, "demla fronts progress file");
}

void write_cliff_record(const std::filesystem::path& path, const CliffRecord& r) {
  write_text_atomically(path, cliff_record_text(r) + "\n");
}

CliffRecord read_cliff_record(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream s;
  s << in.rdbuf();
  return parse_cliff_record(s.str(), path.string());
}

}  // namespace demla::dem
