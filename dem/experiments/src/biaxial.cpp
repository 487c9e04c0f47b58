// The numerical biaxial test (paper, section 2.2): read-outs of a box state and the two
// loading phases over the public API (the conventions: biaxial.hpp, and in full docs/design.md,
// "The biaxial test as built").
#include "demla/experiments/biaxial.hpp"
#include "demla/experiments/driver.hpp"

#include <algorithm>
#include <array>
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
  g.expansion_max_steps_per_stage =
      spec.expansion_max_steps_per_stage > 0 ? spec.expansion_max_steps_per_stage : biaxial_expansion_budget(spec);
  g.expansion_final_required = spec.expansion_final_required;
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
    StopCondition stop = after_steps(state, biaxial_iso_budget(spec));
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
  if (spec.bonds) res.bonds_formed = bond_contacts(scene, state, spec.bonds->c_mu_N_per_m);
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

BiaxialTest run_biaxial_phases(const BiaxialSpec& spec) {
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

namespace demla::dem {

// ---- The test as a staged scene ---------------------------------------------------------------

namespace {
// A preset's cycle budget: base cycles at the paper's specimen, times scale when that is above
// 1 (never fewer); base for a scale that is not finite or absurd (a bad spec: validate() says
// what).
std::uint64_t scaled_budget(std::uint64_t base, double scale) {
  if (!std::isfinite(scale) || scale > 1e6) return base;
  return static_cast<std::uint64_t>(std::ceil(static_cast<double>(base) * std::max(1.0, scale)));
}
}  // namespace

std::uint64_t biaxial_expansion_budget(const BiaxialSpec& spec) {
  constexpr std::uint64_t kBase = 50000;            // Generation's default, enough at 0.2 m
  constexpr double kPaperWidthInDiameters = 0.2 / 6.0e-3;
  const double d_mean = spec.r_min_m + spec.r_max_m;  // mean diameter of radii uniform in [r_min, r_max]
  const double width = d_mean > 0.0 ? spec.box_side_m / d_mean : 0.0;
  return scaled_budget(kBase, width / kPaperWidthInDiameters);
}

std::uint64_t biaxial_iso_budget(const BiaxialSpec& spec) {
  if (spec.iso_max_steps > 0) return spec.iso_max_steps;
  constexpr std::uint64_t kBase = 400000;     // enough at the paper's k (every sweep test reached it)
  constexpr double kPaperK_N_per_m = 5.0e7;  // 5e4 kN/m
  return scaled_budget(kBase, std::sqrt(spec.k_N_per_m / kPaperK_N_per_m));
}

Scene biaxial_scene(const BiaxialSpec& spec) {
  if (!(spec.axial_strain_rate_per_s > 0.0)) {
    throw std::invalid_argument("biaxial spec 'axial_strain_rate_per_s' must be > 0");
  }
  Scene s = biaxial_specimen_scene(spec);
  s.name = "biaxial test";
  const BiaxialWalls bw = find_biaxial_walls(s);
  if (spec.bonds) {
    Bonds b = *spec.bonds;
    b.bond_initial_contacts = false;  // bonded by the loading stage, not at t = 0
    s.bonds = b;
  }
  Servo servo;
  servo.target_stress_Pa = spec.confining_pressure_Pa;
  servo.gain_alpha = spec.servo_gain_alpha;
  servo.max_speed_m_per_s = spec.servo_max_speed_m_per_s;
  for (std::size_t w : {bw.top, bw.right}) {
    s.walls[w].motion = WallMotion::servo;
    s.walls[w].servo = servo;
  }
  auto action = [](std::size_t w, WallMotion m) {
    StageWallAction a;
    a.wall = static_cast<std::uint32_t>(w);
    a.motion = m;
    return a;
  };
  // 1. Isotropic compression: top and right on servo at p to equilibrium.
  Stage iso;
  iso.name = "isotropic";
  StageWallAction top_servo = action(bw.top, WallMotion::servo), right_servo = action(bw.right, WallMotion::servo);
  top_servo.target_stress_Pa = spec.confining_pressure_Pa;
  right_servo.target_stress_Pa = spec.confining_pressure_Pa;
  // (Listed in the order a scene file's [stages.walls.<name>] tables are read: by name.)
  iso.actions.walls = {action(bw.bottom, WallMotion::fixed), action(bw.left, WallMotion::fixed), right_servo, top_servo};
  Equilibrium eq;
  eq.criterion = EquilibriumCriterion::unbalanced_force_ratio;
  eq.value = spec.iso_unbalanced_ratio;
  eq.servo_stress_tolerance_rel = spec.iso_stress_tolerance_rel;
  eq.servo_stress_tolerance_Pa = spec.iso_stress_tolerance_Pa;
  iso.until.equilibrium = eq;
  iso.until.check_every_steps = std::max<std::uint64_t>(spec.iso_check_every_steps, 1);
  iso.until.max_steps = biaxial_iso_budget(spec);
  // 2. Biaxial loading: friction, bonds, top at the axial strain rate, right on servo at p.
  Stage load;
  load.name = kBiaxialLoadingStage;
  load.actions.tan_phi_mu = spec.tan_phi_mu;
  if (spec.bonds) {
    load.actions.bond = true;
    load.actions.bond_c_mu_N_per_m = spec.bonds->c_mu_N_per_m;
  }
  StageWallAction top_down = action(bw.top, WallMotion::velocity);
  top_down.strain_rate_per_s = spec.axial_strain_rate_per_s;
  top_down.strain_rate_towards = static_cast<std::uint32_t>(bw.bottom);
  load.actions.walls = {action(bw.bottom, WallMotion::fixed), action(bw.left, WallMotion::fixed), right_servo, top_down};
  StrainStop ed;
  ed.walls = {static_cast<std::uint32_t>(bw.bottom), static_cast<std::uint32_t>(bw.top)};
  ed.minus_walls = std::array<std::uint32_t, 2>{static_cast<std::uint32_t>(bw.left), static_cast<std::uint32_t>(bw.right)};
  ed.crossing = Crossing::rises_above;
  ed.value = spec.ed_max;
  load.until.strain = ed;
  load.until.check_every_steps = std::max<std::uint64_t>(spec.record_every_steps, 1);
  load.until.max_steps = spec.loading_max_steps;
  s.stages = {iso, load};
  validate(s);
  return s;
}

std::size_t biaxial_loading_stage(const Scene& scene) {
  if (scene.stages.empty()) throw std::invalid_argument("scene field 'stages': a biaxial scene needs stages (the last, or the one named \"loading\", loads)");
  for (std::size_t k = 0; k < scene.stages.size(); ++k) {
    if (scene.stages[k].name == kBiaxialLoadingStage) return k;
  }
  return scene.stages.size() - 1;
}

namespace {

// The mean servo target of the box walls on servo in a scene (0 when none is).
double servo_pressure(const Scene& sc, const BiaxialWalls& bw) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t w : {bw.bottom, bw.right, bw.top, bw.left}) {
    if (sc.walls[w].motion != WallMotion::servo) continue;
    sum += sc.walls[w].servo.target_stress_Pa;
    ++n;
  }
  return n > 0 ? sum / n : 0.0;
}

const StageWallAction* wall_action(const Stage& st, std::size_t w) {
  for (const StageWallAction& a : st.actions.walls) {
    if (a.wall == w) return &a;
  }
  return nullptr;
}

}  // namespace

BiaxialSpec biaxial_spec_of_scene(const Scene& scene) {
  const BiaxialWalls bw = find_biaxial_walls(scene);
  const std::size_t L = biaxial_loading_stage(scene);
  const Scene sl = scene_for_stage(scene, L);
  BiaxialSpec spec;
  if (const auto& g = scene.particles.generate) {
    spec.box_side_m = g->box.x_max_m - g->box.x_min_m;
    spec.r_min_m = g->r_min_m;
    spec.r_max_m = g->r_max_m;
    spec.porosity = g->porosity.value_or(0.0);
    spec.seed = g->seed;
    spec.expansion_max_steps_per_stage = g->expansion_max_steps_per_stage;
    spec.expansion_final_required = g->expansion_final_required;
  } else {
    spec.box_side_m = scene.walls[bw.right].p0_m.x - scene.walls[bw.left].p0_m.x;
    const auto& r = scene.particles.radius_m;
    spec.r_min_m = r.empty() ? 0.0 : *std::min_element(r.begin(), r.end());
    spec.r_max_m = r.empty() ? 0.0 : *std::max_element(r.begin(), r.end());
    spec.porosity = 0.0;
    spec.seed = 0;
  }
  spec.density_kg_per_m3 = scene.material.density_kg_per_m3;
  spec.k_N_per_m = scene.material.k_normal_N_per_m;
  spec.damping_alpha = scene.damping ? scene.damping->alpha : 0.0;
  spec.free_rotation = scene.free_rotation;
  spec.threads = scene.threads;
  const Wall& servo_wall = sl.walls[bw.right].motion == WallMotion::servo ? sl.walls[bw.right] : sl.walls[bw.top];
  spec.servo_gain_alpha = servo_wall.servo.gain_alpha;
  spec.servo_max_speed_m_per_s = servo_wall.servo.max_speed_m_per_s;
  spec.confining_pressure_Pa = servo_pressure(sl, bw);
  // The stage before loading: its equilibrium settings.
  if (L > 0) {
    const StageStop& u = scene.stages[L - 1].until;
    if (u.equilibrium) {
      spec.iso_unbalanced_ratio = u.equilibrium->value;
      spec.iso_stress_tolerance_rel = u.equilibrium->servo_stress_tolerance_rel.value_or(0.0);
      spec.iso_stress_tolerance_Pa = u.equilibrium->servo_stress_tolerance_Pa.value_or(0.0);
    }
    spec.iso_check_every_steps = u.check_every_steps;
    if (u.max_steps) spec.iso_max_steps = *u.max_steps;
  }
  // The loading stage.
  const Stage& ls = scene.stages[L];
  spec.tan_phi_mu = sl.material.tan_phi_mu;
  spec.bonds.reset();
  if (scene.bonds) {
    for (std::size_t k = 0; k <= L; ++k) {
      const StageActions& a = scene.stages[k].actions;
      if (!a.bond) continue;
      Bonds b = *scene.bonds;
      b.c_mu_N_per_m = a.bond_c_mu_N_per_m.value_or(scene.bonds->c_mu_N_per_m);
      spec.bonds = b;
    }
    if (scene.bonds->bond_initial_contacts && !spec.bonds) spec.bonds = *scene.bonds;
  }
  const StageWallAction* top = wall_action(ls, bw.top);
  spec.axial_strain_rate_per_s = top && top->strain_rate_per_s && top->strain_rate_towards == bw.bottom
                                     ? *top->strain_rate_per_s
                                     : std::numeric_limits<double>::quiet_NaN();
  spec.ed_max = ls.until.strain ? ls.until.strain->value : std::numeric_limits<double>::quiet_NaN();
  spec.record_every_steps = ls.until.check_every_steps;
  if (ls.until.max_steps) spec.loading_max_steps = *ls.until.max_steps;
  return spec;
}

BiaxialTest run_biaxial_scene(const Scene& scene, const BiaxialSpec& limits,
                              const std::function<void(const std::string&)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  validate(scene);
  const BiaxialWalls bw = find_biaxial_walls(scene);
  const std::size_t L = biaxial_loading_stage(scene);
  BiaxialTest test;
  test.loading_stage = L;
  char buf[320];

  // The specimen: the expansion (with its report), or the scene's own discs.
  Scene base;
  State state;
  if (scene.particles.generate && scene.particles.generate->method == GenerationMethod::expansion) {
    Specimen sp = generate_specimen_by_expansion(scene);
    base = std::move(sp.scene);
    state = std::move(sp.state);
    test.generation = sp.report;
  } else {
    base = scene;
    state = make_state(scene);
    test.generation.discs = state.particles.size();
    const Box box{state.walls[bw.left].p0_m.x, state.walls[bw.bottom].p0_m.y, state.walls[bw.right].p0_m.x,
                  state.walls[bw.top].p0_m.y};
    test.generation.porosity = porosity(state.particles.radius_m, box);
  }
  if (progress) {
    std::snprintf(buf, sizeof buf, "specimen: %u discs, porosity %.4f, %llu steps, %.1f s", test.generation.discs,
                  test.generation.porosity, static_cast<unsigned long long>(test.generation.steps), seconds_since(t0));
    progress(buf);
  }

  // The stages, with the read-outs of the loading stage.
  const Scene sl = scene_for_stage(base, L);
  BiaxialSpec spec = biaxial_spec_of_scene(scene);  // the scene as given: its generation spec
  BiaxialReference first;   // the box at the first stage's start
  BiaxialReference ref;     // at the loading stage's start
  bool recording = false, have_first = false;
  BiaxialResult& res = test.loading;
  // The stages run by the staged-run driver (no run file): the read-outs through its hooks.
  DriverOptions driver;
  driver.every_steps = std::max<std::uint64_t>(sl.stages[L].until.check_every_steps, 1);
  DriverHooks& obs = driver.hooks;
  obs.on_stage_start = [&](const State& st, const StageCursor& c, const Stage&) {
    const Scene sc = scene_for_stage(base, c.stage);
    if (!have_first) {
      first = make_biaxial_reference(sc, st, servo_pressure(sc, bw));
      have_first = true;
    }
    if (c.stage != L) return;
    ref = make_biaxial_reference(sl, st, servo_pressure(sl, bw));
    res.series.push_back(measure(sl, st, ref));
    recording = true;
  };
  obs.on_state = [&](const State& st, const StageCursor&) {
    if (recording && st.step != res.series.back().step) res.series.push_back(measure(sl, st, ref));
    return true;
  };
  obs.on_stage_end = [&](const State& st, const StageResult& r) {
    recording = false;
    if (progress) {
      std::snprintf(buf, sizeof buf, "stage %zu '%s': %s, %llu steps, %.1f s", r.stage, r.name.c_str(),
                    to_string(r.status), static_cast<unsigned long long>(r.end_step - r.start_step), seconds_since(t0));
      progress(buf);
    }
    if (r.stage + 1 == L) test.isotropic.final = measure(scene_for_stage(base, r.stage), st, first);
  };
  const auto t_stages = std::chrono::steady_clock::now();
  test.stages = drive_run(base, state, driver).stages;

  // The isotropic phase: the stages before the loading stage.
  IsotropicResult& iso = test.isotropic;
  iso.reached = true;
  for (const StageResult& r : test.stages) {
    if (r.stage >= L) break;
    iso.steps += r.end_step - r.start_step;
    iso.status = r.run.status;
    iso.message = r.reason;
    if (!stage_done(r.status)) iso.reached = false;
  }
  if (test.stages.size() < L) iso.reached = false;  // (run_stages stops at the first failure)
  iso.reference = ref;
  if (L == 0) iso.final = res.series.empty() ? BiaxialReadout{} : res.series.front();
  if (!iso.reached) {
    res.status = iso.status;
    res.message = "not loaded: " + iso.message;
    iso.seconds = seconds_since(t_stages);
    test.spec = spec;
    return test;
  }
  // The loading stage.
  const StageResult& lr = test.stages.back();
  res.status = lr.run.status;
  res.message = lr.reason;
  res.steps = lr.end_step - lr.start_step;
  res.bonds_formed = lr.bonds_formed;
  res.reached_ed_max = lr.stage == L && stage_done(lr.status);
  if (!(spec.axial_strain_rate_per_s > 0.0) && ref.height_m > 0.0) {
    // No strain-rate action: the rate from the top wall's velocity at the loading start.
    const double v = res.series.size() > 1 ? (res.series[1].height_m - res.series[0].height_m) /
                                                 (res.series[1].time_s - res.series[0].time_s)
                                           : 0.0;
    spec.axial_strain_rate_per_s = -v / ref.height_m;
  }
  BiaxialSpec lim = limits;
  lim.confining_pressure_Pa = spec.confining_pressure_Pa;
  evaluate_biaxial_series(res, ref, lim, sl.material.density_kg_per_m3);
  res.seconds = seconds_since(t_stages);
  test.spec = spec;
  return test;
}

BiaxialTest run_biaxial_test(const BiaxialSpec& spec) { return run_biaxial_scene(biaxial_scene(spec), spec); }

void check_biaxial_scene(const Scene& scene) {
  (void)find_biaxial_walls(scene);
  (void)biaxial_loading_stage(scene);
  validate(scene);
}

std::string biaxial_test_failure(const BiaxialTest& t) {
  if (!t.isotropic.reached) return "isotropic compression did not reach equilibrium: " + t.isotropic.message;
  if (is_trouble(t.loading.status) || !t.loading.reached_ed_max)
    return "biaxial loading stopped before ed_max: " + std::string(to_string(t.loading.status)) +
           (t.loading.message.empty() ? "" : " (" + t.loading.message + ")");
  return "";
}

}  // namespace demla::dem
