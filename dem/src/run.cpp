// The run loop: steps until a stop condition holds; guards against numerical trouble (NaN,
// a disc leaving the domain, overlap beyond the limit, energy growth) stop it cleanly with a
// status and a one-line message. Every State handed to the observer has passed the guards,
// so a checkpoint written there is always a good one.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "demla/dem/monitors.hpp"
#include "demla/dem/step.hpp"
#include "walls.hpp"

namespace demla::dem {

const char* to_string(RunStatus s) {
  switch (s) {
    case RunStatus::reached_end_time: return "reached_end_time";
    case RunStatus::reached_end_step: return "reached_end_step";
    case RunStatus::monitor_crossed: return "monitor_crossed";
    case RunStatus::stopped_by_observer: return "stopped_by_observer";
    case RunStatus::nan_detected: return "nan_detected";
    case RunStatus::left_domain: return "left_domain";
    case RunStatus::overlap_limit: return "overlap_limit";
    case RunStatus::energy_growth: return "energy_growth";
    case RunStatus::dt_above_critical: return "dt_above_critical";
  }
  return "unknown";
}

namespace {

struct Trouble {
  RunStatus status;
  std::string message;
};

const char* monitor_name(MonitorId id) {
  switch (id) {
    case MonitorId::kinetic_energy_J: return "kinetic_energy_J";
    case MonitorId::kinetic_energy_bonded_J: return "kinetic_energy_bonded_J";
    case MonitorId::unbalanced_force_ratio: return "unbalanced_force_ratio";
    case MonitorId::bonds_intact: return "bonds_intact";
    case MonitorId::bonds_broken_tension: return "bonds_broken_tension";
    case MonitorId::bonds_broken_shear: return "bonds_broken_shear";
    case MonitorId::max_overlap_over_diameter: return "max_overlap_over_diameter";
    case MonitorId::wall_stress_Pa: return "wall_stress_Pa";
  }
  return "unknown";
}

// Energy-growth guard, origin-free. The guard's energy is kinetic + elastic + the gravity
// potential measured from the guard domain's corner lowest along g (the domain is fixed for
// a State): translating a scene (discs, walls and domain) changes nothing, and since every
// disc lies inside the domain its potential is >= 0, so removing discs never raises it.
// The guard trips when that energy exceeds its value at the first run() by
// max_energy_growth_rel times a scale: the larger of the kinetic + elastic energy at that
// moment and the gravity potential of the discs above the bottom of the lowest disc (what
// the assembly can release by settling; with gravity measured from y = 0 this scale used
// to depend on the origin, e.g. 1000x less sensitive 1000 m up).
Vec2 guard_datum(const Scene& scene, const State& s) {
  const Vec2 g = scene.gravity_m_per_s2.value_or(Vec2{});
  return Vec2{g.x > 0.0 ? s.domain.x_max_m : s.domain.x_min_m, g.y > 0.0 ? s.domain.y_max_m : s.domain.y_min_m};
}

double gravity_scale_J(const Scene& scene, const State& s) {
  const Vec2 g = scene.gravity_m_per_s2.value_or(Vec2{});
  const double g_abs = std::hypot(g.x, g.y);
  const ParticleStore& P = s.particles;
  if (!(g_abs > 0.0) || P.size() == 0) return 0.0;
  const double ux = g.x / g_abs, uy = g.y / g_abs;  // downwards
  double lowest = -std::numeric_limits<double>::infinity();  // max of (x . u + r): the bottom
  for (std::uint32_t p = 0; p < P.size(); ++p) lowest = std::max(lowest, ux * P.x_m[p] + uy * P.y_m[p] + P.radius_m[p]);
  double sum = 0.0;
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    if (!(P.inv_mass_per_kg[p] > 0.0)) continue;
    sum += g_abs / P.inv_mass_per_kg[p] * (lowest - (ux * P.x_m[p] + uy * P.y_m[p]));
  }
  return sum;
}

std::optional<Trouble> check_guards(const Scene& scene, const State& s) {
  const ParticleStore& P = s.particles;
  const std::uint32_t n = P.size();
  std::ostringstream os;
  os.precision(9);
  for (std::uint32_t p = 0; p < n; ++p) {
    const double x = P.x_m[p], y = P.y_m[p];
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(P.vx_m_per_s[p]) || !std::isfinite(P.vy_m_per_s[p])) {
      os << "numerical trouble at step " << s.step << " (t = " << s.time_s << " s): disc id " << P.id[p]
         << " has a non-finite position or velocity (time step too large for the stiffness?)";
      return Trouble{RunStatus::nan_detected, os.str()};
    }
    if (x < s.domain.x_min_m || x > s.domain.x_max_m || y < s.domain.y_min_m || y > s.domain.y_max_m) {
      os << "numerical trouble at step " << s.step << " (t = " << s.time_s << " s): disc id " << P.id[p] << " at ("
         << x << ", " << y << ") m left the domain [" << s.domain.x_min_m << ", " << s.domain.x_max_m << "] x ["
         << s.domain.y_min_m << ", " << s.domain.y_max_m << "] m";
      return Trouble{RunStatus::left_domain, os.str()};
    }
  }
  const ContactStore& C = s.contacts;
  const double limit = scene.guards.max_overlap_over_diameter;
  for (std::uint32_t c = 0; c < C.size(); ++c) {
    const std::uint32_t i = C.i[c], j = C.j[c];
    // A cheap pre-test first: sqrt(dx^2 + dy^2) is within a few ulp of std::hypot (or inf / 0
    // where the squares overflow / underflow: no trip / a tested pair), so only a pair within
    // 1e-9 of its contact size of the limit gets the exact test below, whose verdict is the
    // guard's: the same trips as testing every pair exactly, at a fraction of the cost.
    const double gx = P.x_m[j] - P.x_m[i], gy = P.y_m[j] - P.y_m[i];
    const double rsum = P.radius_m[i] + P.radius_m[j];
    const double d_fast = std::sqrt(gx * gx + gy * gy);
    const double dmin = 2.0 * std::min(P.radius_m[i], P.radius_m[j]);
    if (!(rsum - d_fast > limit * dmin - 1e-9 * (rsum + d_fast))) continue;
    const double ov = P.radius_m[i] + P.radius_m[j] - std::hypot(P.x_m[j] - P.x_m[i], P.y_m[j] - P.y_m[i]);
    if (ov > limit * dmin) {
      os << "numerical trouble at step " << s.step << " (t = " << s.time_s << " s): overlap of discs id " << P.id[i]
         << " and id " << P.id[j] << " is " << ov / dmin << " of the smaller diameter, above the limit "
         << limit << " (guards.max_overlap_over_diameter)";
      return Trouble{RunStatus::overlap_limit, os.str()};
    }
  }
  const WallContactStore& W = s.wall_contacts;
  for (std::uint32_t c = 0; c < W.size(); ++c) {
    const std::uint32_t p = W.particle[c];
    double dx = 0.0, dy = 0.0;
    const double gap = detail::wall_gap(detail::wall_geom(s.walls[W.wall[c]]), P.x_m[p], P.y_m[p], P.radius_m[p], dx, dy);
    if (-gap > limit * 2.0 * P.radius_m[p]) {
      os << "numerical trouble at step " << s.step << " (t = " << s.time_s << " s): overlap of disc id " << P.id[p]
         << " with wall " << W.wall[c] << " is " << -gap / (2.0 * P.radius_m[p])
         << " of its diameter, above the limit " << limit << " (guards.max_overlap_over_diameter)";
      return Trouble{RunStatus::overlap_limit, os.str()};
    }
  }
  if (scene.guards.max_energy_growth_rel && std::isfinite(s.energy_reference_J)) {
    const double e = compute_energies(scene, s, guard_datum(scene, s)).total_J;
    const double growth = e - s.energy_reference_J;
    if (!std::isfinite(e) || growth > *scene.guards.max_energy_growth_rel * s.energy_scale_J) {
      os << "numerical trouble at step " << s.step << " (t = " << s.time_s << " s): total energy " << e
         << " J grew by " << growth / s.energy_scale_J << " of its start value (scale " << s.energy_scale_J
         << " J), above guards.max_energy_growth_rel = " << *scene.guards.max_energy_growth_rel
         << " (unstable integration?)";
      return Trouble{RunStatus::energy_growth, os.str()};
    }
  }
  return std::nullopt;
}

}  // namespace

RunResult run(const Scene& scene, State& s, const StopCondition& stop, const Observer& observer) {
  if (!stop.end_time_s && !stop.end_step && !stop.monitor) {
    throw std::invalid_argument("run: the stop condition sets none of end_time_s, end_step, monitor");
  }
  if (stop.check_every_steps == 0) throw std::invalid_argument("run: stop.check_every_steps must be >= 1");
  if (scene.guards.max_energy_growth_rel && !std::isfinite(s.energy_reference_J)) {
    const Energies e = compute_energies(scene, s, guard_datum(scene, s));
    s.energy_reference_J = e.total_J;
    const double elastic = e.kinetic_J + e.rotational_J + e.normal_spring_J + e.shear_spring_J + e.wall_spring_J;
    s.energy_scale_J = std::max({elastic, gravity_scale_J(scene, s), 1e-300});
  }
  RunResult res;
  res.last_good_step = s.step;
  const bool has_obs = observer.every_steps > 0 && static_cast<bool>(observer.on_state);
  std::uint64_t last_observed = ~std::uint64_t{0};
  auto finish = [&](RunStatus st, std::string msg) {
    res.status = st;
    res.message = std::move(msg);
    if (!is_trouble(st) && observer.on_state && last_observed != s.step) observer.on_state(s);
    return res;
  };
  for (;;) {
    if (stop.end_step && s.step >= *stop.end_step) {
      return finish(RunStatus::reached_end_step, "reached step " + std::to_string(s.step));
    }
    if (stop.end_time_s && s.time_s >= *stop.end_time_s - 1e-6 * s.dt_s) {
      std::ostringstream os;
      os.precision(9);
      os << "reached t = " << s.time_s << " s at step " << s.step;
      return finish(RunStatus::reached_end_time, os.str());
    }
    if (std::string m = check_time_step(scene, s); !m.empty()) {  // a user dt the contacts outgrew
      res.status = RunStatus::dt_above_critical;
      res.message = "stopped at step " + std::to_string(s.step) + ": " + m;
      return res;
    }
    try {
      step(scene, s);
    } catch (const std::runtime_error& e) {  // e.g. the neighbour search meeting NaN
      res.steps_run += 1;
      res.status = RunStatus::nan_detected;
      res.message = "numerical trouble at step " + std::to_string(s.step) + ": " + e.what();
      return res;
    }
    res.steps_run += 1;
    const bool guard_now = s.step % scene.guards.check_every_steps == 0;
    const bool obs_now = has_obs && s.step % observer.every_steps == 0;
    const bool mon_now = stop.monitor && s.step % stop.check_every_steps == 0 && s.step >= stop.monitor->not_before_step;
    const bool at_end = (stop.end_step && s.step >= *stop.end_step) ||
                        (stop.end_time_s && s.time_s >= *stop.end_time_s - 1e-6 * s.dt_s);
    if (guard_now || obs_now || mon_now || at_end) {
      if (auto t = check_guards(scene, s)) {
        res.status = t->status;
        res.message = t->message;
        return res;
      }
      res.last_good_step = s.step;
    }
    if (mon_now) {
      // A kinetic-energy or unbalanced-force stop needs one pass, not every monitor.
      const double v = stop.monitor->monitor == MonitorId::kinetic_energy_J ? kinetic_energy_J(s)
                       : stop.monitor->monitor == MonitorId::unbalanced_force_ratio
                           ? unbalanced_force_ratio(scene, s)
                           : monitor_value(compute_monitors(scene, s), stop.monitor->monitor, stop.monitor->wall);
      const bool crossed = stop.monitor->crossing == Crossing::rises_above ? v > stop.monitor->value : v < stop.monitor->value;
      if (crossed) {
        std::ostringstream os;
        os.precision(9);
        os << "monitor " << monitor_name(stop.monitor->monitor) << " = " << v
           << (stop.monitor->crossing == Crossing::rises_above ? " rose above " : " fell below ") << stop.monitor->value
           << " at step " << s.step << " (t = " << s.time_s << " s)";
        return finish(RunStatus::monitor_crossed, os.str());
      }
    }
    if (obs_now) {
      last_observed = s.step;
      if (!observer.on_state(s)) {
        res.status = RunStatus::stopped_by_observer;
        res.message = "stopped by the observer at step " + std::to_string(s.step);
        return res;
      }
    }
  }
}

}  // namespace demla::dem
