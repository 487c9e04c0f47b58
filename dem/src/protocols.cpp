// Protocol operations: cohesion changes, disc removal, radius growth, settled beds.
#include "demla/dem/protocols.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "demla/dem/monitors.hpp"
#include "demla/dem/neighbour.hpp"
#include "disc_arrays.hpp"

namespace demla::dem {

namespace {
constexpr std::uint8_t kIntact = static_cast<std::uint8_t>(BondState::intact);
}

void set_cohesion(State& s, double c_mu_N_per_m) {
  if (!(c_mu_N_per_m >= 0.0)) throw std::invalid_argument("set_cohesion: c_mu_N_per_m must be >= 0");
  ContactStore& C = s.contacts;
  for (std::uint32_t c = 0; c < C.size() && !C.bond.empty(); ++c) {
    if (C.bond[c] == kIntact) C.c_mu_N_per_m[c] = c_mu_N_per_m;
  }
}

void scale_cohesion(State& s, double factor) {
  if (!(factor >= 0.0)) throw std::invalid_argument("scale_cohesion: factor must be >= 0");
  ContactStore& C = s.contacts;
  for (std::uint32_t c = 0; c < C.size() && !C.bond.empty(); ++c) {
    if (C.bond[c] == kIntact) C.c_mu_N_per_m[c] *= factor;
  }
}

void set_cohesion_by(State& s, const std::function<double(std::uint32_t, double, double, double)>& f) {
  ContactStore& C = s.contacts;
  const ParticleStore& P = s.particles;
  for (std::uint32_t c = 0; c < C.size() && !C.bond.empty(); ++c) {
    if (C.bond[c] != kIntact) continue;
    const double xm = 0.5 * (P.x_m[C.i[c]] + P.x_m[C.j[c]]);
    const double ym = 0.5 * (P.y_m[C.i[c]] + P.y_m[C.j[c]]);
    const double v = f(c, xm, ym, C.c_mu_N_per_m[c]);
    if (!(v >= 0.0)) throw std::invalid_argument("set_cohesion_by: the function returned a negative or NaN cohesion");
    C.c_mu_N_per_m[c] = v;
  }
}

std::uint32_t remove_particles(const Scene& scene, State& s, const std::vector<std::uint8_t>& remove) {
  ParticleStore& P = s.particles;
  const std::uint32_t n = P.size();
  if (remove.size() != n) throw std::invalid_argument("remove_particles: mask size differs from the number of discs");
  constexpr std::uint32_t kGone = std::numeric_limits<std::uint32_t>::max();
  std::vector<std::uint32_t> old_to_new(n, kGone);
  std::uint32_t kept = 0;
  for (std::uint32_t p = 0; p < n; ++p) {
    if (!remove[p]) old_to_new[p] = kept++;
  }
  const std::uint32_t removed = n - kept;
  if (removed == 0) return 0;
  // Compaction keeps the relative order, so the remap is monotone: contact order and i < j hold.
  auto compact = [&](auto& v) {
    if (v.empty()) return;
    std::uint32_t k = 0;
    for (std::uint32_t p = 0; p < n; ++p) {
      if (old_to_new[p] != kGone) v[k++] = v[p];
    }
    v.resize(kept);
  };
  detail::for_each_disc_array(s, [&](const char*, auto& v) { compact(v); });

  ContactStore& C = s.contacts;
  const std::uint32_t nc = C.size();
  std::uint32_t k = 0;
  for (std::uint32_t c = 0; c < nc; ++c) {
    const std::uint32_t a = old_to_new[C.i[c]], b = old_to_new[C.j[c]];
    if (a == kGone || b == kGone) continue;
    C.i[k] = a;
    C.j[k] = b;
    C.fs_N[k] = C.fs_N[c];
    if (!C.bond.empty()) {
      C.bond[k] = C.bond[c];
      C.c_mu_N_per_m[k] = C.c_mu_N_per_m[c];
    }
    if (!C.fn_N.empty()) {
      C.fn_N[k] = C.fn_N[c];
      C.fx_N[k] = C.fx_N[c];
      C.fy_N[k] = C.fy_N[c];
    }
    ++k;
  }
  C.i.resize(k);
  C.j.resize(k);
  C.fs_N.resize(k);
  if (!C.bond.empty()) {
    C.bond.resize(k);
    C.c_mu_N_per_m.resize(k);
  }
  if (!C.fn_N.empty()) {
    C.fn_N.resize(k);
    C.fx_N.resize(k);
    C.fy_N.resize(k);
  }
  WallContactStore& W = s.wall_contacts;
  std::uint32_t kw = 0;
  for (std::uint32_t c = 0; c < W.size(); ++c) {
    const std::uint32_t a = old_to_new[W.particle[c]];
    if (a == kGone) continue;
    W.particle[kw] = a;
    W.wall[kw] = W.wall[c];
    ++kw;
  }
  W.particle.resize(kw);
  W.wall.resize(kw);
  rebuild_adjacency(s);
  s.counters.particles_removed += removed;
  // The disc forces (and walls' read-out) still hold the removed discs' contacts: evaluate
  // them afresh for the next half kick (positions unchanged, so no contact law changes).
  evaluate_forces(scene, s);
  return removed;
}

void scale_radii(const Scene& scene, State& s, double factor) {
  if (!(factor > 0.0) || !std::isfinite(factor)) throw std::invalid_argument("scale_radii: factor must be > 0");
  ParticleStore& P = s.particles;
  const double rho_pi = scene.material.density_kg_per_m3 * std::numbers::pi;
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    P.radius_m[p] *= factor;
    if (P.inv_mass_per_kg[p] > 0.0) P.inv_mass_per_kg[p] = 1.0 / (rho_pi * P.radius_m[p] * P.radius_m[p]);
  }
  // Contact candidates were chosen for the old radii: rebuild now, then re-evaluate the
  // forces of the next half kick for the new overlaps.
  rebuild_neighbours(scene, s, Resort::never);
  evaluate_forces(scene, s);
}

void conform_state(const Scene& scene, State& s) {
  validate(scene);
  if (s.walls.size() != scene.walls.size()) {
    std::string msg("conform_state: the scene has ");
    msg.append(std::to_string(scene.walls.size())).append(" walls, the state ").append(std::to_string(s.walls.size()));
    throw std::invalid_argument(msg);
  }
  ParticleStore& P = s.particles;
  const std::uint32_t n = P.size();
  if (scene.free_rotation && P.omega_rad_per_s.size() != n) {
    P.omega_rad_per_s.assign(n, 0.0);
    P.torque_N_m.assign(n, 0.0);
    P.theta_rad.assign(n, 0.0);
  } else if (!scene.free_rotation) {
    std::vector<double>().swap(P.omega_rad_per_s);
    std::vector<double>().swap(P.torque_N_m);
    std::vector<double>().swap(P.theta_rad);
  }
  ContactStore& C = s.contacts;
  if (scene.bonds && C.bond.size() != C.size()) {
    C.bond.assign(C.size(), 0);
    C.c_mu_N_per_m.assign(C.size(), 0.0);
  } else if (!scene.bonds) {
    std::vector<std::uint8_t>().swap(C.bond);
    std::vector<double>().swap(C.c_mu_N_per_m);
  }
  if (scene.bonds && P.bonds_broken.size() != n) P.bonds_broken.assign(n, 0);
  if (!scene.bonds) std::vector<std::uint16_t>().swap(P.bonds_broken);
  update_time_step(scene, s);
  rebuild_derived(scene, s);
  evaluate_forces(scene, s);
}

Scene scene_from_state(const Scene& base, const State& s) {
  Scene sc = base;
  const ParticleStore& P = s.particles;
  sc.particles = ParticleInit{};
  sc.particles.x_m = P.x_m;
  sc.particles.y_m = P.y_m;
  sc.particles.radius_m = P.radius_m;
  sc.particles.vx_m_per_s = P.vx_m_per_s;
  sc.particles.vy_m_per_s = P.vy_m_per_s;
  bool any_fixed = false;
  for (double im : P.inv_mass_per_kg) any_fixed = any_fixed || !(im > 0.0);
  if (any_fixed) {
    sc.particles.fixed.resize(P.size());
    for (std::uint32_t p = 0; p < P.size(); ++p) sc.particles.fixed[p] = P.inv_mass_per_kg[p] > 0.0 ? 0 : 1;
  }
  return sc;
}

Scene bed_scene(const BedSpec& b, double width, double top) {
  Scene sc;
  sc.name = "settled_bed";
  sc.material.density_kg_per_m3 = b.density_kg_per_m3;
  sc.material.k_normal_N_per_m = b.k_normal_N_per_m;
  sc.material.k_shear_N_per_m = b.k_shear_N_per_m;
  sc.material.tan_phi_mu = b.tan_phi_mu;
  sc.gravity_m_per_s2 = Vec2{0.0, -b.gravity_m_per_s2};
  sc.threads = b.threads;
  sc.free_rotation = b.free_rotation;
  Wall bottom;
  bottom.name = "bottom";
  bottom.p0_m = {0.0, 0.0};
  bottom.p1_m = {width, 0.0};
  Wall left;
  left.name = "left";
  left.p0_m = {0.0, top};
  left.p1_m = {0.0, 0.0};
  Wall right;
  right.name = "right";
  right.p0_m = {width, 0.0};
  right.p1_m = {width, top};
  sc.walls = {bottom, left, right};
  sc.guards.domain = Box{-0.5 * width, -0.5 * width, 1.5 * width, 2.0 * top};
  return sc;
}

Bed make_settled_bed(const BedSpec& b) {
  if (b.count == 0 || !(b.r_min_m > 0.0) || !(b.r_max_m >= b.r_min_m)) {
    throw std::invalid_argument("make_settled_bed: need count >= 1 and 0 < r_min_m <= r_max_m");
  }
  if (!(b.loose_solid_fraction > 0.0 && b.loose_solid_fraction < 0.5)) {
    throw std::invalid_argument("make_settled_bed: loose_solid_fraction must be in (0, 0.5)");
  }
  // Mean disc area for radii uniform in [a, b]: pi (a^2 + a b + b^2) / 3.
  const double mean_area =
      std::numbers::pi * (b.r_min_m * b.r_min_m + b.r_min_m * b.r_max_m + b.r_max_m * b.r_max_m) / 3.0;
  const double solid = b.count * mean_area;
  const double width = b.width_m > 0.0 ? b.width_m : std::sqrt(solid / 0.82);
  const double loose_h = solid / (b.loose_solid_fraction * width);

  Scene sc = bed_scene(b, width, 1.5 * loose_h);
  Generation g;
  g.box = {0.0, 0.0, width, loose_h};
  g.r_min_m = b.r_min_m;
  g.r_max_m = b.r_max_m;
  g.seed = b.seed;
  g.count = b.count;
  sc.particles.generate = g;
  sc.time_step.recompute_every_steps = 1000;  // the bed stiffens as it packs

  Scene settle = sc;
  settle.damping = LocalDamping{b.settle_damping};
  settle.neighbour.skin_m = b.settle_skin_over_r_min * b.r_min_m;  // falling discs: fewer rebuilds
  settle.time_step.safety = 0.5;  // damped settling: accuracy of the transient does not matter
  State st = make_state(settle);
  StopCondition stop;
  stop.end_step = b.max_settle_steps;
  stop.check_every_steps = 500;
  MonitorStop ms;
  ms.monitor = MonitorId::unbalanced_force_ratio;
  ms.crossing = Crossing::falls_below;
  ms.value = b.settle_ratio;
  ms.not_before_step = 2000;
  stop.monitor = ms;
  const RunResult rr = run(settle, st, stop);
  Bed bed;
  bed.settle_steps = rr.steps_run;
  bed.settle_status = rr.status;
  bed.settle_ratio_reached = compute_monitors(settle, st).unbalanced_force_ratio;
  if (is_trouble(rr.status)) throw std::runtime_error("make_settled_bed: settling failed: " + rr.message);
  // The bed scene: settled discs at rest, no damping, dt computed on the settled packing.
  bed.scene = scene_from_state(sc, st);
  std::fill(bed.scene.particles.vx_m_per_s.begin(), bed.scene.particles.vx_m_per_s.end(), 0.0);
  std::fill(bed.scene.particles.vy_m_per_s.begin(), bed.scene.particles.vy_m_per_s.end(), 0.0);
  bed.scene.time_step.recompute_every_steps = 0;
  std::fill(st.particles.vx_m_per_s.begin(), st.particles.vx_m_per_s.end(), 0.0);
  std::fill(st.particles.vy_m_per_s.begin(), st.particles.vy_m_per_s.end(), 0.0);
  conform_state(bed.scene, st);
  bed.state = std::move(st);
  return bed;
}

}  // namespace demla::dem
