// The generic stage runner (stages.hpp): per-stage scenes, the actions at a stage's start,
// one run() per stage with its stop condition, equilibrium checks through the observer.
#include "demla/dem/stages.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "demla/dem/monitors.hpp"
#include "demla/dem/protocols.hpp"

namespace demla::dem {

const char* to_string(StageStatus s) {
  switch (s) {
    case StageStatus::reached_steps: return "reached_steps";
    case StageStatus::reached_time: return "reached_time";
    case StageStatus::monitor_crossed: return "monitor_crossed";
    case StageStatus::equilibrium: return "equilibrium";
    case StageStatus::max_steps_reached: return "max_steps_reached";
    case StageStatus::stopped_by_observer: return "stopped_by_observer";
    case StageStatus::trouble: return "trouble";
  }
  return "unknown";
}

Scene scene_for_stage(const Scene& base, std::size_t k) {
  if (k >= base.stages.size()) {
    throw std::out_of_range("scene_for_stage: stage " + std::to_string(k) + " of a scene with " +
                            std::to_string(base.stages.size()) + " stages");
  }
  Scene sc = base;
  for (std::size_t j = 0; j <= k; ++j) {
    const StageActions& a = base.stages[j].actions;
    if (a.tan_phi_mu) sc.material.tan_phi_mu = *a.tan_phi_mu;
    if (a.gravity_m_per_s2) {
      const Vec2 g = *a.gravity_m_per_s2;
      sc.gravity_m_per_s2 = g.x == 0.0 && g.y == 0.0 ? std::nullopt : std::optional<Vec2>(g);
    }
    if (a.damping_alpha) {
      sc.damping = *a.damping_alpha == 0.0 ? std::nullopt : std::optional<LocalDamping>(LocalDamping{*a.damping_alpha});
    }
    for (const StageWallAction& wa : a.walls) {
      Wall& w = sc.walls.at(wa.wall);
      w.motion = wa.motion;
      w.velocity_m_per_s = wa.motion == WallMotion::velocity ? wa.velocity_m_per_s : Vec2{};
      if (wa.target_stress_Pa) w.servo.target_stress_Pa = *wa.target_stress_Pa;
    }
  }
  return sc;
}

namespace {

bool in_box(const Box& b, double x, double y) {
  return x >= b.x_min_m && x <= b.x_max_m && y >= b.y_min_m && y <= b.y_max_m;
}

// Bonds the touching never-bonded contacts whose midpoint lies in the box (the rule of
// bond_contacts(), restricted to a region).
std::uint32_t bond_in_box(State& s, const Box& box, double c_mu_N_per_m) {
  ContactStore& C = s.contacts;
  const ParticleStore& P = s.particles;
  std::uint32_t bonded = 0;
  for (std::uint32_t c = 0; c < C.size(); ++c) {
    if (C.bond[c] != static_cast<std::uint8_t>(BondState::never_bonded)) continue;
    const std::uint32_t i = C.i[c], j = C.j[c];
    if (!in_box(box, 0.5 * (P.x_m[i] + P.x_m[j]), 0.5 * (P.y_m[i] + P.y_m[j]))) continue;
    const double d = std::hypot(P.x_m[j] - P.x_m[i], P.y_m[j] - P.y_m[i]);
    if (d < P.radius_m[i] + P.radius_m[j]) {
      C.bond[c] = static_cast<std::uint8_t>(BondState::intact);
      C.c_mu_N_per_m[c] = c_mu_N_per_m;
      ++bonded;
    }
  }
  return bonded;
}

// The distance from wall a's line to wall b's first endpoint, along a's inward normal (|.|):
// the gap a strain (StrainStop) or a strain rate (StageWallAction) is taken of. For axis-
// aligned walls it is exactly the difference of the two coordinates.
double wall_gap_m(const State& s, std::uint32_t a, std::uint32_t b) {
  const WallState& wa = s.walls[a];
  const WallState& wb = s.walls[b];
  return std::abs((wb.p0_m.x - wa.p0_m.x) * wa.normal.x + (wb.p0_m.y - wa.p0_m.y) * wa.normal.y);
}

// The stage's actions on the State, in the StageActions order (friction is in the scene).
void apply_actions(const Scene& sc, State& s, const StageActions& a, StageResult& r) {
  for (const StageWallAction& wa : a.walls) {
    WallState& w = s.walls.at(wa.wall);
    w.motion = wa.motion;
    w.velocity_m_per_s = wa.motion == WallMotion::velocity ? wa.velocity_m_per_s : Vec2{};
    if (wa.motion == WallMotion::velocity && wa.strain_rate_per_s) {
      // v = rate * L0 along the inward normal: -dL/dt / L0 = rate (walls translate only).
      const double speed = *wa.strain_rate_per_s * wall_gap_m(s, wa.wall, wa.strain_rate_towards);
      w.velocity_m_per_s = {speed * w.normal.x, speed * w.normal.y};
    }
    if (wa.target_stress_Pa) w.target_stress_Pa = *wa.target_stress_Pa;
  }
  if (a.remove_in_box) {
    const ParticleStore& P = s.particles;
    std::vector<std::uint8_t> mask(P.size(), 0);
    for (std::uint32_t p = 0; p < P.size(); ++p) mask[p] = in_box(*a.remove_in_box, P.x_m[p], P.y_m[p]) ? 1 : 0;
    r.discs_removed = remove_particles(sc, s, mask);
  }
  if (a.scale_radii) scale_radii(sc, s, *a.scale_radii);
  if (a.bond) {
    const double c = a.bond_c_mu_N_per_m.value_or(sc.bonds->c_mu_N_per_m);
    r.bonds_formed = a.bond_in_box ? bond_in_box(s, *a.bond_in_box, c) : bond_contacts(sc, s, c);
  }
  if (a.set_c_mu_N_per_m) set_cohesion(s, *a.set_c_mu_N_per_m);
  if (a.scale_cohesion) scale_cohesion(s, *a.scale_cohesion);
  // The forces of the next half kick and the servo velocities for the edited state.
  evaluate_forces(sc, s);
}

// The equilibrium criterion's value and whether it is met.
double criterion_value(const Scene& sc, const State& s, EquilibriumCriterion c) {
  if (c == EquilibriumCriterion::unbalanced_force_ratio) return unbalanced_force_ratio(sc, s);
  const Energies e = compute_energies(sc, s);
  const double elastic = e.normal_spring_J + e.shear_spring_J + e.wall_spring_J;
  const double kin = e.kinetic_J + e.rotational_J;
  return elastic > 0.0 ? kin / elastic : std::numeric_limits<double>::infinity();
}

const char* criterion_name(EquilibriumCriterion c) {
  return c == EquilibriumCriterion::unbalanced_force_ratio ? "unbalanced_force_ratio" : "kinetic_to_elastic_energy";
}

// Whether every wall on servo is within the equilibrium's stress tolerance of its target
// (true when the equilibrium sets no tolerance); `worst` receives the largest |stress -
// target| - tolerance over them (Pa, > 0 when outside) for the reason line.
bool servos_within(const State& s, const Equilibrium& e, double* worst = nullptr) {
  if (!e.servo_stress_tolerance_rel && !e.servo_stress_tolerance_Pa) return true;
  bool ok = true;
  double excess = -std::numeric_limits<double>::infinity();
  for (const WallState& w : s.walls) {
    if (w.motion != WallMotion::servo) continue;
    const double tol = e.servo_stress_tolerance_rel.value_or(0.0) * w.target_stress_Pa +
                       e.servo_stress_tolerance_Pa.value_or(0.0);
    const double off = std::abs(w.stress_Pa - w.target_stress_Pa);
    if (off > tol) ok = false;
    excess = std::max(excess, off - tol);
    if (!ok && !worst) return false;
  }
  if (worst) *worst = excess;
  return ok;
}

// Engineering strain of the gap between two walls against its length at the stage's start.
double gap_strain(const State& s, const std::array<std::uint32_t, 2>& p, double l0) {
  return (l0 - wall_gap_m(s, p[0], p[1])) / l0;
}

// One stage from its (already applied) start to its stop condition.
void run_one(const Scene& sc, State& s, const Stage& st, const StageObserver& obs, StageCursor cur, StageResult& r) {
  const StageStop& u = st.until;
  StopCondition stop;
  if (u.steps) stop.end_step = cur.start_step + *u.steps;
  if (u.max_steps) {
    const std::uint64_t cap = cur.start_step + *u.max_steps;
    stop.end_step = stop.end_step ? std::min(*stop.end_step, cap) : cap;
  }
  if (u.time_s) stop.end_time_s = cur.start_time_s + *u.time_s;
  if (u.monitor) {
    stop.monitor = *u.monitor;
    stop.monitor->not_before_step += cur.start_step;
  }
  stop.check_every_steps = u.check_every_steps;

  StageCursor next;
  next.stage = cur.stage + 1;
  // Whether run() is about to end the stage at this state by steps or time (run()'s tests).
  auto ends_here = [&](const State& x) {
    return (stop.end_step && x.step >= *stop.end_step) ||
           (stop.end_time_s && x.time_s >= *stop.end_time_s - 1e-6 * x.dt_s);
  };
  const std::uint64_t user_every = obs.on_state ? obs.every_steps : 0;
  bool eq_hit = false, strain_hit = false, user_stopped = false;
  double eq_value = 0.0, strain_value = 0.0;
  // The strain's gaps at the stage's start, from the cursor (run_stages sets them when the
  // stage starts; a resumed cursor must carry them).
  double l0_plus = 0.0, l0_minus = 0.0;
  if (u.strain) {
    l0_plus = cur.strain_gap0_m[0];
    l0_minus = cur.strain_gap0_m[1];
  }
  auto strain_of = [&](const State& x) {
    double e = gap_strain(x, u.strain->walls, l0_plus);
    if (u.strain->minus_walls) e -= gap_strain(x, *u.strain->minus_walls, l0_minus);
    return e;
  };
  std::uint64_t last_user = std::numeric_limits<std::uint64_t>::max();
  Observer o;
  o.every_steps = user_every;
  if (u.equilibrium || u.strain) {
    o.every_steps = user_every > 0 ? std::gcd(user_every, u.check_every_steps) : u.check_every_steps;
  }
  o.on_state = [&](const State& x) -> bool {
    const bool check_now = x.step % u.check_every_steps == 0 && x.step > cur.start_step;
    if (u.strain && check_now) {
      strain_value = strain_of(x);
      if (u.strain->crossing == Crossing::rises_above ? strain_value >= u.strain->value
                                                      : strain_value <= u.strain->value) {
        strain_hit = true;
        return false;  // as for the equilibrium below
      }
    }
    if (u.equilibrium && check_now && servos_within(x, *u.equilibrium)) {
      eq_value = criterion_value(sc, x, u.equilibrium->criterion);
      if (eq_value < u.equilibrium->value) {
        eq_hit = true;
        return false;  // the user sees this state below, with the next stage's cursor
      }
    }
    if (user_every > 0 && x.step % user_every == 0) {
      last_user = x.step;
      if (!obs.on_state(x, ends_here(x) ? next : cur)) {
        user_stopped = true;
        return false;
      }
    }
    return true;
  };
  r.run = run(sc, s, stop, o);
  r.end_step = s.step;
  const RunStatus rs = r.run.status;
  std::ostringstream os;
  os.precision(9);
  if (is_trouble(rs)) {
    r.status = StageStatus::trouble;
    r.reason = r.run.message;
    return;
  }
  if (rs == RunStatus::stopped_by_observer && strain_hit && !user_stopped) {
    r.status = StageStatus::monitor_crossed;
    os << "strain = " << strain_value << (u.strain->crossing == Crossing::rises_above ? " reached " : " fell to ")
       << u.strain->value << " at step " << s.step;
    r.reason = os.str();
  } else if (rs == RunStatus::stopped_by_observer && eq_hit && !user_stopped) {
    r.status = StageStatus::equilibrium;
    os << criterion_name(u.equilibrium->criterion) << " = " << eq_value << " fell below " << u.equilibrium->value;
    if (u.equilibrium->servo_stress_tolerance_rel || u.equilibrium->servo_stress_tolerance_Pa) {
      os << " with every servo wall within its stress tolerance";
    }
    os << " at step " << s.step;
    r.reason = os.str();
  } else if (rs == RunStatus::stopped_by_observer) {
    r.status = StageStatus::stopped_by_observer;
    r.reason = r.run.message;
  } else if (rs == RunStatus::monitor_crossed) {
    r.status = StageStatus::monitor_crossed;
    r.reason = r.run.message;
  } else if (rs == RunStatus::reached_end_time) {
    r.status = StageStatus::reached_time;
    r.reason = r.run.message;
  } else if (u.steps && s.step >= cur.start_step + *u.steps) {
    r.status = StageStatus::reached_steps;
    r.reason = r.run.message;
  } else {
    r.status = StageStatus::max_steps_reached;
    os << "max_steps = " << *u.max_steps << " reached at step " << s.step << " without the stage's "
       << (u.equilibrium ? "equilibrium" : u.strain ? "strain" : "monitor");
    if (u.equilibrium) {
      os << " (" << criterion_name(u.equilibrium->criterion) << " = " << criterion_value(sc, s, u.equilibrium->criterion)
         << ", wanted below " << u.equilibrium->value;
      double worst = 0.0;
      if (!servos_within(s, *u.equilibrium, &worst)) os << "; a servo wall is " << worst << " Pa outside its tolerance";
      os << ")";
    }
    if (u.strain) os << " (strain = " << strain_of(s) << ", wanted " << u.strain->value << ")";
    r.reason = os.str();
  }
  // The state that ends the stage, handed over once (as run() hands its last state).
  if (!user_stopped && obs.on_state && last_user != s.step) {
    if (!obs.on_state(s, next) && r.status != StageStatus::max_steps_reached) {
      r.status = StageStatus::stopped_by_observer;
      r.reason = "stopped by the observer at step " + std::to_string(s.step);
    }
  }
}

}  // namespace

std::vector<StageResult> run_stages(const Scene& scene, State& s, const StageObserver& obs, StageCursor from) {
  if (scene.stages.empty()) throw std::invalid_argument("run_stages: the scene has no stages");
  if (from.stage > scene.stages.size() || (from.stage == scene.stages.size() && from.started)) {
    throw std::invalid_argument("run_stages: cursor at stage " + std::to_string(from.stage) + " of " +
                                std::to_string(scene.stages.size()));
  }
  std::vector<StageResult> out;
  StageCursor cur = from;
  while (cur.stage < scene.stages.size()) {
    const Stage& st = scene.stages[cur.stage];
    const Scene sc = scene_for_stage(scene, cur.stage);
    StageResult r;
    r.stage = cur.stage;
    r.name = st.name;
    if (cur.started) {
      rebuild_derived(sc, s);  // resumed inside the stage: its actions ran before
    } else {
      conform_state(sc, s);
      apply_actions(sc, s, st.actions, r);
      cur.started = true;
      cur.start_step = s.step;
      cur.start_time_s = s.time_s;
      if (const auto& e = st.until.strain) {
        cur.strain_gap0_m[0] = wall_gap_m(s, e->walls[0], e->walls[1]);
        cur.strain_gap0_m[1] = e->minus_walls ? wall_gap_m(s, (*e->minus_walls)[0], (*e->minus_walls)[1]) : 0.0;
      }
    }
    if (const auto& e = st.until.strain) {
      const bool known = std::isfinite(cur.strain_gap0_m[0]) && std::isfinite(cur.strain_gap0_m[1]);
      if (!known) {
        throw std::invalid_argument("run_stages: resuming inside stage " + std::to_string(cur.stage) +
                                    ", which stops on a strain, needs the cursor's strain_gap0_m (the gaps at its "
                                    "start); restart from a checkpoint at a stage boundary");
      }
      if (!(cur.strain_gap0_m[0] > 0.0) || (e->minus_walls && !(cur.strain_gap0_m[1] > 0.0))) {
        throw std::invalid_argument("scene field 'stages[" + std::to_string(cur.stage) +
                                    "].until.strain': a wall pair has no gap at the stage's start");
      }
    }
    r.start_step = cur.start_step;
    r.start_time_s = cur.start_time_s;
    if (obs.on_stage_start) obs.on_stage_start(s, cur, st);
    run_one(sc, s, st, obs, cur, r);
    if (obs.on_stage_end) obs.on_stage_end(s, r);
    const bool go_on = stage_done(r.status);
    out.push_back(std::move(r));
    if (!go_on) break;
    const std::size_t next_stage = cur.stage + 1;
    cur = StageCursor{};
    cur.stage = next_stage;
  }
  return out;
}

}  // namespace demla::dem
