// The numerical biaxial test (paper, section 2.2): read-outs of a box state and the two
// loading phases over the public API (biaxial.hpp for the conventions).
#include "demla/dem/biaxial.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "demla/dem/monitors.hpp"
#include "demla/dem/protocols.hpp"

namespace demla::dem {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// |a - b| / mean, 0 when the mean is 0 (an unloaded pair of walls differs by nothing).
double relative_difference(double a, double b) {
  const double mean = 0.5 * (a + b);
  return mean != 0.0 ? std::abs(a - b) / std::abs(mean) : 0.0;
}

// The inertial number's pressure: the reference's p, or the mean stress when p is 0.
double inertial_pressure(const BiaxialReference& ref, double s_Pa) {
  return ref.confining_pressure_Pa > 0.0 ? ref.confining_pressure_Pa : s_Pa;
}

double inertial_number(double ed_rate, double d_m, double rho, double p_Pa) {
  if (!(p_Pa > 0.0)) return std::numeric_limits<double>::infinity();
  return std::abs(ed_rate) * d_m * std::sqrt(rho / p_Pa);
}

}  // namespace

// ---- Read-outs -----------------------------------------------------------------------------

BiaxialWalls find_biaxial_walls(const Scene& scene) {
  constexpr const char* kNames[4] = {"bottom", "right", "top", "left"};
  std::size_t idx[4];
  for (int k = 0; k < 4; ++k) {
    std::size_t found = scene.walls.size();
    for (std::size_t w = 0; w < scene.walls.size(); ++w) {
      if (scene.walls[w].name != kNames[k]) continue;
      if (found != scene.walls.size()) {
        throw std::invalid_argument(std::string("scene field 'walls': two walls named '") + kNames[k] + "'");
      }
      found = w;
    }
    if (found == scene.walls.size()) {
      throw std::invalid_argument(std::string("scene field 'walls': a biaxial box needs a wall named '") + kNames[k] +
                                  "' (bottom, right, top, left)");
    }
    // Bottom and top horizontal, left and right vertical: the strains are read off one
    // coordinate of each wall.
    const Wall& wall = scene.walls[found];
    const bool horizontal = wall.p0_m.y == wall.p1_m.y;
    const bool vertical = wall.p0_m.x == wall.p1_m.x;
    if ((k % 2 == 0 && !horizontal) || (k % 2 == 1 && !vertical)) {
      throw std::invalid_argument(std::string("scene field 'walls': wall '") + kNames[k] + "' must be " +
                                  (k % 2 == 0 ? "horizontal" : "vertical") + " in a biaxial box");
    }
    idx[k] = found;
  }
  return BiaxialWalls{idx[0], idx[1], idx[2], idx[3]};
}

BiaxialReference make_biaxial_reference(const Scene& scene, const State& state, double confining_pressure_Pa) {
  const BiaxialWalls bw = find_biaxial_walls(scene);
  BiaxialReference ref;
  ref.height_m = state.walls[bw.top].p0_m.y - state.walls[bw.bottom].p0_m.y;
  ref.width_m = state.walls[bw.right].p0_m.x - state.walls[bw.left].p0_m.x;
  if (!(ref.height_m > 0.0) || !(ref.width_m > 0.0)) {
    throw std::invalid_argument("scene field 'walls': the biaxial box has no positive height and width");
  }
  ref.confining_pressure_Pa = confining_pressure_Pa;
  double sum_d = 0.0;  // in index order: the same value at any thread count
  for (double r : state.particles.radius_m) sum_d += 2.0 * r;
  const std::uint32_t n = state.particles.size();
  ref.mean_diameter_m = n > 0 ? sum_d / n : 0.0;
  ref.step = state.step;
  ref.time_s = state.time_s;
  return ref;
}

BiaxialReadout measure(const Scene& scene, const State& state, const BiaxialReference& ref) {
  const BiaxialWalls bw = find_biaxial_walls(scene);
  const WallState& bottom = state.walls[bw.bottom];
  const WallState& right = state.walls[bw.right];
  const WallState& top = state.walls[bw.top];
  const WallState& left = state.walls[bw.left];
  BiaxialReadout r;
  r.step = state.step;
  r.time_s = state.time_s;
  // Stresses on the loaded faces (the walls' read-out of the last force pass).
  r.sigma_bottom_Pa = bottom.stress_Pa;
  r.sigma_right_Pa = right.stress_Pa;
  r.sigma_top_Pa = top.stress_Pa;
  r.sigma_left_Pa = left.stress_Pa;
  r.sy_Pa = 0.5 * (top.stress_Pa + bottom.stress_Pa);
  r.sx_Pa = 0.5 * (right.stress_Pa + left.stress_Pa);
  r.sy_difference_rel = relative_difference(top.stress_Pa, bottom.stress_Pa);
  r.sx_difference_rel = relative_difference(right.stress_Pa, left.stress_Pa);
  r.s_Pa = 0.5 * (r.sy_Pa + r.sx_Pa);
  r.t_Pa = 0.5 * (r.sy_Pa - r.sx_Pa);
  // Engineering strains from the box size, compressive positive.
  r.height_m = top.p0_m.y - bottom.p0_m.y;
  r.width_m = right.p0_m.x - left.p0_m.x;
  r.ey = (ref.height_m - r.height_m) / ref.height_m;
  r.ex = (ref.width_m - r.width_m) / ref.width_m;
  r.ev = r.ex + r.ey;
  r.ed = r.ey - r.ex;
  // Strain rates from the walls' current velocities: dey/dt = -dH/dt / H0.
  const double ey_rate = -(top.velocity_m_per_s.y - bottom.velocity_m_per_s.y) / ref.height_m;
  const double ex_rate = -(right.velocity_m_per_s.x - left.velocity_m_per_s.x) / ref.width_m;
  r.ed_rate_per_s = ey_rate - ex_rate;
  r.inertial_number = inertial_number(r.ed_rate_per_s, ref.mean_diameter_m, scene.material.density_kg_per_m3,
                                      inertial_pressure(ref, r.s_Pa));
  // Global monitors.
  const Monitors m = compute_monitors(scene, state);
  r.unbalanced_force_ratio = m.unbalanced_force_ratio;
  r.bonds_intact = m.bonds_intact;
  r.bonds_broken_tension = m.bonds_broken_tension;
  r.bonds_broken_shear = m.bonds_broken_shear;
  r.max_overlap_over_diameter = m.max_overlap_over_diameter;
  r.contacts_active = m.contacts_active;
  return r;
}

// ---- Specimen --------------------------------------------------------------------------------

std::vector<Wall> box_walls(double w, double h, double e) {
  Wall bottom, right, top, left;
  bottom.name = "bottom";
  bottom.p0_m = {-e, 0.0};
  bottom.p1_m = {w + e, 0.0};
  right.name = "right";
  right.p0_m = {w, -e};
  right.p1_m = {w, h + e};
  top.name = "top";
  top.p0_m = {w + e, h};
  top.p1_m = {-e, h};
  left.name = "left";
  left.p0_m = {0.0, h + e};
  left.p1_m = {0.0, -e};
  return {bottom, right, top, left};
}

Scene biaxial_specimen_scene(const BiaxialSpec& spec) {
  Scene s;
  s.name = "biaxial specimen";
  s.material.density_kg_per_m3 = spec.density_kg_per_m3;
  s.material.k_normal_N_per_m = spec.k_N_per_m;
  s.material.k_shear_N_per_m = spec.k_N_per_m;
  s.material.tan_phi_mu = 0.0;  // friction 0 during generation and isotropic compression
  s.damping = LocalDamping{spec.damping_alpha};
  s.free_rotation = spec.free_rotation;
  s.threads = spec.threads;
  Generation g;
  g.box = {0.0, 0.0, spec.box_side_m, spec.box_side_m};
  g.r_min_m = spec.r_min_m;
  g.r_max_m = spec.r_max_m;
  g.porosity = spec.porosity;
  g.seed = spec.seed;
  g.method = GenerationMethod::expansion;
  s.particles.generate = g;
  // Four walls on the box sides, overhanging the corners; stresses over the opposite walls'
  // distance (the specimen's current width or height).
  s.walls = box_walls(spec.box_side_m, spec.box_side_m, spec.wall_overhang_fraction * spec.box_side_m);
  for (Wall& w : s.walls) w.loaded_length = LoadedLength::opposite_walls;
  validate(s);
  return s;
}

Specimen build_biaxial_specimen(const BiaxialSpec& spec) {
  return generate_specimen_by_expansion(biaxial_specimen_scene(spec));
}

// ---- Wall controls (scene and state together) ----------------------------------------------

void set_wall_fixed(Scene& scene, State& state, std::size_t w) {
  scene.walls.at(w).motion = WallMotion::fixed;
  scene.walls[w].velocity_m_per_s = {};
  state.walls.at(w).motion = WallMotion::fixed;
  state.walls[w].velocity_m_per_s = {};
}

void set_wall_velocity(Scene& scene, State& state, std::size_t w, Vec2 velocity_m_per_s) {
  scene.walls.at(w).motion = WallMotion::velocity;
  scene.walls[w].velocity_m_per_s = velocity_m_per_s;
  state.walls.at(w).motion = WallMotion::velocity;
  state.walls[w].velocity_m_per_s = velocity_m_per_s;
}

void set_wall_servo(Scene& scene, State& state, std::size_t w, const Servo& servo) {
  scene.walls.at(w).motion = WallMotion::servo;
  scene.walls[w].servo = servo;
  scene.walls[w].velocity_m_per_s = {};
  WallState& ws = state.walls.at(w);
  ws.motion = WallMotion::servo;
  ws.target_stress_Pa = servo.target_stress_Pa;
  ws.gain_alpha = servo.gain_alpha;
  ws.max_speed_m_per_s = servo.max_speed_m_per_s.value_or(std::numeric_limits<double>::infinity());
}

// ---- Phase 1: isotropic compression ---------------------------------------------------------

IsotropicResult compress_isotropically(Scene& scene, State& state, const BiaxialSpec& spec) {
  const auto t0 = std::chrono::steady_clock::now();
  const BiaxialWalls bw = find_biaxial_walls(scene);
  const double p = spec.confining_pressure_Pa;
  Servo servo;
  servo.target_stress_Pa = p;
  servo.gain_alpha = spec.servo_gain_alpha;
  servo.max_speed_m_per_s = spec.servo_max_speed_m_per_s;
  set_wall_fixed(scene, state, bw.bottom);
  set_wall_fixed(scene, state, bw.left);
  set_wall_servo(scene, state, bw.top, servo);
  set_wall_servo(scene, state, bw.right, servo);
  validate(scene);
  evaluate_forces(scene, state);  // the servos' first velocities from the current stresses

  IsotropicResult res;
  const BiaxialReference start = make_biaxial_reference(scene, state, p);
  const double tol = spec.iso_stress_tolerance_rel * p + spec.iso_stress_tolerance_Pa;
  // Equilibrium: both servo walls at p within tol, and the unbalanced-force ratio below its limit.
  auto at_equilibrium = [&](const State& st) {
    const WallState& top = st.walls[bw.top];
    const WallState& right = st.walls[bw.right];
    if (std::abs(top.stress_Pa - p) > tol || std::abs(right.stress_Pa - p) > tol) return false;
    return compute_monitors(scene, st).unbalanced_force_ratio < spec.iso_unbalanced_ratio;
  };
  const std::uint64_t step0 = state.step;
  if (at_equilibrium(state)) {
    res.reached = true;
  } else {
    StopCondition stop = after_steps(state, spec.iso_max_steps);
    Observer obs;
    obs.every_steps = std::max<std::uint64_t>(spec.iso_check_every_steps, 1);
    obs.on_state = [&](const State& st) {
      if (!at_equilibrium(st)) return true;
      res.reached = true;
      return false;
    };
    const RunResult rr = run(scene, state, stop, obs);
    res.status = rr.status;
    res.message = rr.message;
    if (is_trouble(rr.status)) res.reached = false;
  }
  res.steps = state.step - step0;
  res.final = measure(scene, state, start);
  res.reference = make_biaxial_reference(scene, state, p);
  if (!res.reached && !is_trouble(res.status)) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "isotropic compression to %.6g Pa not at equilibrium after %llu steps (sigma_top %.6g Pa, "
                  "sigma_right %.6g Pa, unbalanced-force ratio %.3g)",
                  p, static_cast<unsigned long long>(res.steps), res.final.sigma_top_Pa, res.final.sigma_right_Pa,
                  res.final.unbalanced_force_ratio);
    res.message = buf;
  }
  res.seconds = seconds_since(t0);
  return res;
}

// ---- Phase 2: biaxial loading ------------------------------------------------------------------

void evaluate_biaxial_series(BiaxialResult& res, const BiaxialReference& ref, const BiaxialSpec& spec,
                             double density_kg_per_m3) {
  const std::vector<BiaxialReadout>& S = res.series;
  if (S.empty()) return;
  // Failure: the peak of t; no clear peak = the maximum at the last record (flagged).
  std::size_t ip = 0;
  for (std::size_t k = 1; k < S.size(); ++k) {
    if (S[k].t_Pa > S[ip].t_Pa) ip = k;
  }
  res.peak_index = ip;
  res.peak = S[ip];
  res.peak_at_end = ip + 1 == S.size();
  res.drop_after_peak_rel = S[ip].t_Pa > 0.0 ? (S[ip].t_Pa - S.back().t_Pa) / S[ip].t_Pa : 0.0;
  res.phi_deg = S[ip].s_Pa > 0.0 ? std::asin(std::clamp(S[ip].t_Pa / S[ip].s_Pa, -1.0, 1.0)) * 180.0 / std::numbers::pi
                                 : 0.0;
  // Quasi-static check over the records after the first (biaxial.hpp, QuasiStaticCheck).
  QuasiStaticCheck& q = res.quasi_static;
  q = QuasiStaticCheck{};
  for (std::size_t k = 1; k < S.size(); ++k) {
    const double dt = S[k].time_s - S[k - 1].time_s;
    if (dt > 0.0) {
      const double rate = (S[k].ed - S[k - 1].ed) / dt;
      q.max_inertial_number = std::max(
          q.max_inertial_number,
          inertial_number(rate, ref.mean_diameter_m, density_kg_per_m3, inertial_pressure(ref, S[k].s_Pa)));
    }
    q.mean_unbalanced_ratio += S[k].unbalanced_force_ratio;
    q.mean_sx_difference_rel += S[k].sx_difference_rel;
    q.mean_sy_difference_rel += S[k].sy_difference_rel;
    q.max_unbalanced_ratio = std::max(q.max_unbalanced_ratio, S[k].unbalanced_force_ratio);
    q.max_sx_difference_rel = std::max(q.max_sx_difference_rel, S[k].sx_difference_rel);
    q.max_sy_difference_rel = std::max(q.max_sy_difference_rel, S[k].sy_difference_rel);
  }
  if (S.size() > 1) {
    const double m = static_cast<double>(S.size() - 1);
    q.mean_unbalanced_ratio /= m;
    q.mean_sx_difference_rel /= m;
    q.mean_sy_difference_rel /= m;
  }
  q.inertial_ok = q.max_inertial_number < spec.max_inertial_number;
  q.unbalanced_ok = q.mean_unbalanced_ratio < spec.max_unbalanced_ratio;
  q.walls_ok = std::max(q.mean_sx_difference_rel, q.mean_sy_difference_rel) < spec.max_wall_difference_rel;
  char buf[640];
  std::snprintf(buf, sizeof buf,
                "quasi-static check: I max %.3g (limit %.3g%s); unbalanced-force ratio mean %.3g (limit %.3g%s), "
                "max %.3g; opposite walls differ by %.3g in x, %.3g in y on average (limit %.3g%s), at most %.3g, "
                "%.3g: %s",
                q.max_inertial_number, spec.max_inertial_number, q.inertial_ok ? "" : " EXCEEDED",
                q.mean_unbalanced_ratio, spec.max_unbalanced_ratio, q.unbalanced_ok ? "" : " EXCEEDED",
                q.max_unbalanced_ratio, q.mean_sx_difference_rel, q.mean_sy_difference_rel,
                spec.max_wall_difference_rel, q.walls_ok ? "" : " EXCEEDED", q.max_sx_difference_rel,
                q.max_sy_difference_rel, q.ok() ? "quasi-static" : "NOT quasi-static");
  q.summary = buf;
}

BiaxialResult load_biaxially(Scene& scene, State& state, const BiaxialReference& ref, const BiaxialSpec& spec) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!(spec.axial_strain_rate_per_s > 0.0)) {
    throw std::invalid_argument("biaxial spec 'axial_strain_rate_per_s' must be > 0");
  }
  const BiaxialWalls bw = find_biaxial_walls(scene);
  BiaxialResult res;
  // Friction, and bonds on the contacts present (the state's arrays follow the scene).
  scene.material.tan_phi_mu = spec.tan_phi_mu;
  if (spec.bonds) {
    Bonds b = *spec.bonds;
    b.bond_initial_contacts = false;
    scene.bonds = b;
  } else {
    scene.bonds.reset();
  }
  conform_state(scene, state);
  if (spec.bonds) res.bonds_formed = bond_contacts(scene, state, spec.bonds->cohesion_N);
  // Walls: top down at the axial rate, right servo at p, bottom and left fixed.
  Servo servo;
  servo.target_stress_Pa = spec.confining_pressure_Pa;
  servo.gain_alpha = spec.servo_gain_alpha;
  servo.max_speed_m_per_s = spec.servo_max_speed_m_per_s;
  set_wall_fixed(scene, state, bw.bottom);
  set_wall_fixed(scene, state, bw.left);
  set_wall_servo(scene, state, bw.right, servo);
  set_wall_velocity(scene, state, bw.top, {0.0, -spec.axial_strain_rate_per_s * ref.height_m});
  validate(scene);
  evaluate_forces(scene, state);

  // Records every record_every_steps until ed >= ed_max.
  const std::uint64_t step0 = state.step;
  res.series.push_back(measure(scene, state, ref));
  if (res.series.back().ed >= spec.ed_max) {
    res.reached_ed_max = true;
  } else {
    Observer obs;
    obs.every_steps = std::max<std::uint64_t>(spec.record_every_steps, 1);
    obs.on_state = [&](const State& st) {
      if (st.step == res.series.back().step) return true;  // the end-of-run call after a record
      res.series.push_back(measure(scene, st, ref));
      if (res.series.back().ed < spec.ed_max) return true;
      res.reached_ed_max = true;
      return false;
    };
    const RunResult rr = run(scene, state, after_steps(state, spec.loading_max_steps), obs);
    res.status = rr.status;
    res.message = rr.message;
  }
  if (!res.reached_ed_max && !is_trouble(res.status)) {
    res.message = "biaxial loading stopped at ed = " + std::to_string(res.series.back().ed) + " before ed_max = " +
                  std::to_string(spec.ed_max) + " (loading_max_steps)";
  }
  res.steps = state.step - step0;
  evaluate_biaxial_series(res, ref, spec, scene.material.density_kg_per_m3);
  res.seconds = seconds_since(t0);
  return res;
}

BiaxialTest run_biaxial_test(const BiaxialSpec& spec) {
  BiaxialTest test;
  Specimen sp = build_biaxial_specimen(spec);
  test.generation = sp.report;
  test.isotropic = compress_isotropically(sp.scene, sp.state, spec);
  if (!test.isotropic.reached) {
    test.loading.status = test.isotropic.status;
    test.loading.message = "not loaded: " + test.isotropic.message;
    return test;
  }
  test.loading = load_biaxially(sp.scene, sp.state, test.isotropic.reference, spec);
  return test;
}

}  // namespace demla::dem
