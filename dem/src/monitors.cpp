// Monitors and energy accounting, computed serially in a fixed order from the State (so the
// values do not depend on the thread count). Contact quantities come from the geometry and
// the shear-force history, not from the derived arrays, so they are valid at any moment
// (after make_state, a step, a protocol or a checkpoint load).
#include "demla/dem/monitors.hpp"
#include "demla/text/number.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "demla/dem/laws/dispatch.hpp"
#include "walls.hpp"

namespace demla::dem {

namespace {

constexpr std::uint8_t kIntact = static_cast<std::uint8_t>(BondState::intact);

// Normal force a contact carries in its current geometry (N); `active` = touching or bonded;
// d_m = the centre distance, m (std::hypot).
inline double contact_fn(const Scene& scene, const State& s, std::uint32_t c, double& overlap, bool& active,
                         double& d_m) {
  const ParticleStore& P = s.particles;
  const ContactStore& C = s.contacts;
  const std::uint32_t i = C.i[c], j = C.j[c];
  const double d = std::hypot(P.x_m[j] - P.x_m[i], P.y_m[j] - P.y_m[i]);
  d_m = d;
  overlap = P.radius_m[i] + P.radius_m[j] - d;
  const bool bonded = !C.bond.empty() && C.bond[c] == kIntact;
  active = bonded || overlap > 0.0;
  if (!active) return 0.0;
  if (!bonded || !scene.bonds) return scene.material.k_normal_N_per_m * overlap;
  const laws::LawParams law{scene.material.k_normal_N_per_m, scene.material.k_shear_N_per_m, scene.material.tan_phi_mu};
  return with_bond_law(scene.bonds->model,
                       [&]<class Law>() { return Law::intact_fn(overlap, law, C.c_mu_N_per_m[c]); });
}

}  // namespace

Energies compute_energies(const Scene& scene, const State& s) { return compute_energies(scene, s, Vec2{}); }

namespace {

// The discs' translational and rotational kinetic energy, J, summed in disc order: the one
// loop compute_energies and kinetic_energy_J share, so both give the same bits.
void add_kinetic(const ParticleStore& P, std::uint32_t p, double& kinetic_J, double& rotational_J) {
  const double m = 1.0 / P.inv_mass_per_kg[p];
  kinetic_J += 0.5 * m * (P.vx_m_per_s[p] * P.vx_m_per_s[p] + P.vy_m_per_s[p] * P.vy_m_per_s[p]);
  if (!P.omega_rad_per_s.empty()) {
    rotational_J += 0.25 * m * P.radius_m[p] * P.radius_m[p] * P.omega_rad_per_s[p] * P.omega_rad_per_s[p];
  }
}

}  // namespace

double kinetic_energy_J(const State& s, const std::vector<std::uint8_t>& include) {
  const ParticleStore& P = s.particles;
  double kinetic = 0.0, rotational = 0.0;
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    if ((include.empty() || include[p]) && P.inv_mass_per_kg[p] > 0.0) add_kinetic(P, p, kinetic, rotational);
  }
  return kinetic + rotational;
}

Energies compute_energies(const Scene& scene, const State& s, Vec2 datum) {
  Energies e;
  const ParticleStore& P = s.particles;
  const std::uint32_t n = P.size();
  const Vec2 g = scene.gravity_m_per_s2.value_or(Vec2{});
  for (std::uint32_t p = 0; p < n; ++p) {
    if (!(P.inv_mass_per_kg[p] > 0.0)) continue;
    const double m = 1.0 / P.inv_mass_per_kg[p];
    add_kinetic(P, p, e.kinetic_J, e.rotational_J);
    e.gravity_potential_J -= m * (g.x * (P.x_m[p] - datum.x) + g.y * (P.y_m[p] - datum.y));
  }
  const ContactStore& C = s.contacts;
  const double kn = scene.material.k_normal_N_per_m, ks = scene.material.k_shear_N_per_m;
  for (std::uint32_t c = 0; c < C.size(); ++c) {
    double overlap = 0.0, d = 0.0;
    bool active = false;
    const double fn = contact_fn(scene, s, c, overlap, active, d);
    if (!active) continue;
    e.normal_spring_J += 0.5 * fn * fn / kn;
    e.shear_spring_J += 0.5 * C.fs_N[c] * C.fs_N[c] / ks;
  }
  const WallContactStore& W = s.wall_contacts;
  for (std::uint32_t c = 0; c < W.size(); ++c) {
    const WallState& w = s.walls[W.wall[c]];
    const std::uint32_t p = W.particle[c];
    double dx = 0.0, dy = 0.0;
    const double gap = detail::wall_gap(detail::wall_geom(w), P.x_m[p], P.y_m[p], P.radius_m[p], dx, dy);
    if (gap < 0.0) e.wall_spring_J += 0.5 * w.k_normal_N_per_m * gap * gap;
  }
  e.total_J = e.kinetic_J + e.rotational_J + e.normal_spring_J + e.shear_spring_J + e.wall_spring_J + e.gravity_potential_J;
  return e;
}

namespace {

// The force balance of compute_monitors: contacts_active, bonds_intact, the max overlap and the
// unbalanced-force ratio (the resultant of each disc summed over the contacts in list order,
// then walls, then the body force). One function for compute_monitors and
// unbalanced_force_ratio(), so both give the same bits.
void force_balance(const Scene& scene, const State& s, Monitors& m) {
  const ParticleStore& P = s.particles;
  const ContactStore& C = s.contacts;
  const std::uint32_t n = P.size();
  // Resultant (undamped) force on each disc: contacts in list order, walls, body force.
  std::vector<double> rx(n, 0.0), ry(n, 0.0);
  double sum_contact = 0.0;
  for (std::uint32_t c = 0; c < C.size(); ++c) {
    double overlap = 0.0, d = 0.0;
    bool active = false;
    const double fn = contact_fn(scene, s, c, overlap, active, d);
    const std::uint32_t i = C.i[c], j = C.j[c];
    if (overlap > 0.0) {
      m.max_overlap_over_diameter =
          std::max(m.max_overlap_over_diameter, overlap / (2.0 * std::min(P.radius_m[i], P.radius_m[j])));
    }
    if (!active) continue;
    if (!C.bond.empty() && C.bond[c] == kIntact) m.bonds_intact += 1;
    m.contacts_active += 1;
    const double fs = C.fs_N[c];
    sum_contact += std::hypot(fn, fs);
    const double dx = P.x_m[j] - P.x_m[i], dy = P.y_m[j] - P.y_m[i];
    // d = std::hypot(dx, dy), from contact_fn (the same operation on the same operands).
    const double nx = d > 0.0 ? dx / d : 1.0, ny = d > 0.0 ? dy / d : 0.0;
    const double fx = fn * nx - fs * ny, fy = fn * ny + fs * nx;
    rx[j] += fx;
    ry[j] += fy;
    rx[i] -= fx;
    ry[i] -= fy;
  }
  const WallContactStore& W = s.wall_contacts;
  std::uint32_t n_wall_contacts = 0;
  for (std::uint32_t c = 0; c < W.size(); ++c) {
    const WallState& w = s.walls[W.wall[c]];
    const std::uint32_t p = W.particle[c];
    double dx = 0.0, dy = 0.0;
    const double gap = detail::wall_gap(detail::wall_geom(w), P.x_m[p], P.y_m[p], P.radius_m[p], dx, dy);
    if (!(gap < 0.0)) continue;
    const double f = -w.k_normal_N_per_m * gap;
    rx[p] += f * dx;
    ry[p] += f * dy;
    sum_contact += f;  // wall contacts count as contacts in the mean contact force
    n_wall_contacts += 1;
    m.max_overlap_over_diameter = std::max(m.max_overlap_over_diameter, -gap / (2.0 * P.radius_m[p]));
  }
  const Vec2 g = scene.gravity_m_per_s2.value_or(Vec2{});
  double sum_resultant = 0.0;
  std::uint32_t n_free = 0;
  for (std::uint32_t p = 0; p < n; ++p) {
    if (!(P.inv_mass_per_kg[p] > 0.0)) continue;
    const double mass = 1.0 / P.inv_mass_per_kg[p];
    sum_resultant += std::hypot(rx[p] + mass * g.x, ry[p] + mass * g.y);
    n_free += 1;
  }
  const double mean_res = n_free > 0 ? sum_resultant / n_free : 0.0;
  const std::uint32_t n_contacts = m.contacts_active + n_wall_contacts;
  if (n_contacts > 0 && sum_contact > 0.0) {
    m.unbalanced_force_ratio = mean_res / (sum_contact / n_contacts);
  } else {
    m.unbalanced_force_ratio = mean_res > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
  }
}

}  // namespace

double unbalanced_force_ratio(const Scene& scene, const State& s) {
  Monitors m;
  force_balance(scene, s, m);
  return m.unbalanced_force_ratio;
}

Monitors compute_monitors(const Scene& scene, const State& s) {
  Monitors m;
  const ParticleStore& P = s.particles;
  const ContactStore& C = s.contacts;
  const std::uint32_t n = P.size();
  m.time_s = s.time_s;
  m.step = s.step;
  m.particles = n;
  m.energy = compute_energies(scene, s);
  m.kinetic_energy_J = m.energy.kinetic_J + m.energy.rotational_J;
  m.bonds_broken_tension = s.counters.bonds_broken_tension;
  m.bonds_broken_shear = s.counters.bonds_broken_shear;
  force_balance(scene, s, m);
  m.wall_stress_Pa.reserve(s.walls.size());
  for (const WallState& w : s.walls) m.wall_stress_Pa.push_back(w.stress_Pa);
  // Kinetic energy of the bonded discs.
  if (!C.bond.empty()) {
    std::vector<std::uint8_t> bonded(n, 0);
    for (std::uint32_t c = 0; c < C.size(); ++c) {
      if (C.bond[c] == kIntact) bonded[C.i[c]] = bonded[C.j[c]] = 1;
    }
    m.kinetic_energy_bonded_J = kinetic_energy_J(s, bonded);
  }
  return m;
}

double monitor_value(const Monitors& m, MonitorId id, std::uint32_t wall) {
  switch (id) {
    case MonitorId::kinetic_energy_J: return m.kinetic_energy_J;
    case MonitorId::kinetic_energy_bonded_J: return m.kinetic_energy_bonded_J;
    case MonitorId::unbalanced_force_ratio: return m.unbalanced_force_ratio;
    case MonitorId::bonds_intact: return static_cast<double>(m.bonds_intact);
    case MonitorId::bonds_broken_tension: return static_cast<double>(m.bonds_broken_tension);
    case MonitorId::bonds_broken_shear: return static_cast<double>(m.bonds_broken_shear);
    case MonitorId::max_overlap_over_diameter: return m.max_overlap_over_diameter;
    case MonitorId::wall_stress_Pa:
      if (wall >= m.wall_stress_Pa.size()) throw std::invalid_argument("monitor_value: wall index out of range");
      return m.wall_stress_Pa[wall];
  }
  throw std::invalid_argument("monitor_value: unknown monitor");
}

// --- the set-up banner ---------------------------------------------------------------

SetupSummary describe_setup(const Scene& scene, const State& s) {
  SetupSummary out;
  const ParticleStore& P = s.particles;
  const std::uint32_t n = P.size();
  std::uint32_t fixed = 0;
  for (std::uint32_t p = 0; p < n; ++p) fixed += P.inv_mass_per_kg[p] > 0.0 ? 0u : 1u;
  // Contacts: touching or bonded pairs, and discs touching a wall (same geometry as the
  // monitors), counted from the State so the line is right after a restart too.
  const Monitors m = compute_monitors(scene, s);
  std::uint32_t on_walls = 0;
  const WallContactStore& W = s.wall_contacts;
  for (std::uint32_t c = 0; c < W.size(); ++c) {
    double dx = 0.0, dy = 0.0;
    const std::uint32_t p = W.particle[c];
    if (detail::wall_gap(detail::wall_geom(s.walls[W.wall[c]]), P.x_m[p], P.y_m[p], P.radius_m[p], dx, dy) < 0.0) ++on_walls;
  }
  std::string line = std::to_string(n) + " discs";
  if (fixed > 0) line += " (" + std::to_string(fixed) + " fixed)";
  line += " | " + std::to_string(m.contacts_active) + " contacts, " + std::to_string(on_walls) + " on walls";
  const bool bonded_at_start = scene.bonds && scene.bonds->bond_initial_contacts && s.step == 0;
  if (scene.bonds) {
    line += " | " + std::to_string(m.bonds_intact) +
            (bonded_at_start ? " bonds formed (bonds.bond_initial_contacts)" : " bonds intact");
  }
  // The time step and where it came from.
  if (scene.time_step.dt_s) {
    line += " | dt " + text::significant(s.dt_s, 3) + " s (time_step.dt_s; critical " +
            text::significant(s.dt_critical_s, 3) + " s)";
  } else {
    line += " | dt " + text::significant(s.dt_s, 3) + " s = " + text::significant(scene.time_step.safety, 3) +
            " x critical " + text::significant(s.dt_critical_s, 3) + " s (time_step.safety";
    if (scene.time_step.recompute_every_steps > 0) {
      line += "; recomputed every " + std::to_string(scene.time_step.recompute_every_steps) + " steps";
    }
    line += ")";
  }
  // The components switched on.
  std::vector<std::string> on;
  if (scene.gravity_m_per_s2) {
    on.push_back("gravity [" + text::significant(scene.gravity_m_per_s2->x, 3) + ", " +
                 text::significant(scene.gravity_m_per_s2->y, 3) + "] m/s2");
  }
  if (scene.bonds) {
    on.push_back(std::string(bond_model_name(scene.bonds->model)) + " bonds c_mu " +
                 text::significant(scene.bonds->c_mu_N_per_m, 3) + " N/m");
  }
  if (scene.damping) on.push_back("damping " + text::significant(scene.damping->alpha, 3));
  if (scene.free_rotation) on.push_back("free rotation");
  if (!scene.walls.empty()) {
    std::size_t servo = 0, moving = 0;
    for (const Wall& w : scene.walls) {
      servo += w.motion == WallMotion::servo ? 1 : 0;
      moving += w.motion == WallMotion::velocity ? 1 : 0;
    }
    std::string walls = std::to_string(scene.walls.size()) + " walls";
    std::string kinds;
    if (servo > 0) kinds += std::to_string(servo) + " servo";
    if (moving > 0) kinds += (kinds.empty() ? "" : ", ") + std::to_string(moving) + " velocity";
    if (!kinds.empty()) walls += " (" + kinds + ")";
    on.push_back(walls);
  }
  line += " | on: ";
  if (on.empty()) line += "nothing";
  for (std::size_t k = 0; k < on.size(); ++k) line += (k > 0 ? ", " : "") + on[k];
  line += " | threads " + std::to_string(scene.threads);
  out.line = std::move(line);

  // Asked for but did not happen.
  if (bonded_at_start && m.bonds_intact == 0 && n >= 2) {
    std::string w = "bonds.bond_initial_contacts = true formed 0 bonds: no two discs touch at t = 0";
    const auto& gen = scene.particles.generate;
    if (gen && gen->method == GenerationMethod::random_no_overlap) {
      w += " (particles.generate.method = \"random_no_overlap\" places them apart; \"expansion\" makes them touch, "
           "or bond them once the assembly has settled)";
    }
    out.warnings.push_back(std::move(w));
  }
  return out;
}

}  // namespace demla::dem
