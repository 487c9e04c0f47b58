// Walls: initial state, motion, disc-wall forces and read-out, PFC servo control.
#include "walls.hpp"

#include <algorithm>
#include <cmath>

namespace demla::dem::detail {

std::vector<WallState> init_walls(const Scene& scene) {
  std::vector<WallState> walls;
  walls.reserve(scene.walls.size());
  for (const Wall& w : scene.walls) {
    WallState s;
    s.p0_m = w.p0_m;
    s.p1_m = w.p1_m;
    const double ex = w.p1_m.x - w.p0_m.x;
    const double ey = w.p1_m.y - w.p0_m.y;
    const double len = std::sqrt(ex * ex + ey * ey);
    // Inward normal: (p1 - p0) turned by +90 degrees when the particles are on the left.
    s.normal = w.particles_on_left ? Vec2{-ey / len, ex / len} : Vec2{ey / len, -ex / len};
    s.k_normal_N_per_m = w.k_normal_N_per_m.value_or(scene.material.k_normal_N_per_m);
    s.motion = w.motion;
    s.velocity_m_per_s = w.motion == WallMotion::velocity ? w.velocity_m_per_s : Vec2{};
    s.target_stress_Pa = w.servo.target_stress_Pa;
    s.gain_alpha = w.servo.gain_alpha;
    if (w.servo.max_speed_m_per_s) s.max_speed_m_per_s = *w.servo.max_speed_m_per_s;
    s.ref_p0_m = s.p0_m;
    walls.push_back(s);
  }
  return walls;
}

void move_walls(State& state) {
  const double dt = state.dt_s;
  for (WallState& w : state.walls) {
    if (w.motion == WallMotion::fixed) continue;
    const double dx = w.velocity_m_per_s.x * dt;
    const double dy = w.velocity_m_per_s.y * dt;
    // Work done on the discs: the force they feel (minus the force on the wall) times the
    // wall displacement (force of the last pass: first order in dt).
    state.counters.work_by_walls_J -= w.force_N.x * dx + w.force_N.y * dy;
    w.p0_m.x += dx;
    w.p0_m.y += dy;
    w.p1_m.x += dx;
    w.p1_m.y += dy;
  }
}

void wall_readout(State& state) {
  const ParticleStore& P = state.particles;
  const WallContactStore& W = state.wall_contacts;
  std::vector<WallGeom> geom;
  geom.reserve(state.walls.size());
  for (const WallState& w : state.walls) geom.push_back(wall_geom(w));
  std::vector<WallHit> hits(W.size());
  for (std::uint32_t c = 0; c < W.size(); ++c) {
    const std::uint32_t p = W.particle[c];
    hits[c] = wall_hit(geom[W.wall[c]], P.x_m[p], P.y_m[p], P.radius_m[p]);
  }
  wall_readout(state, hits);
}

void wall_readout(State& state, const std::vector<WallHit>& hits) {
  const WallContactStore& W = state.wall_contacts;
  std::vector<WallGeom> geom;
  geom.reserve(state.walls.size());
  for (WallState& w : state.walls) {
    w.force_N = {};
    w.normal_force_N = 0.0;
    w.n_contacts = 0;
    w.spring_energy_J = 0.0;
    geom.push_back(wall_geom(w));
  }
  for (std::uint32_t c = 0; c < W.size(); ++c) {
    const std::uint32_t wi = W.wall[c];
    WallState& ws = state.walls[wi];
    const WallGeom& g = geom[wi];
    const double gap = hits[c].gap_m, dx = hits[c].dx, dy = hits[c].dy;
    if (!(gap < 0.0)) continue;
    const double f = -ws.k_normal_N_per_m * gap;  // the force the gather applied to the disc
    ws.force_N.x -= f * dx;
    ws.force_N.y -= f * dy;
    ws.normal_force_N += f * (dx * g.nx + dy * g.ny);
    ws.n_contacts += 1;
    ws.spring_energy_J += 0.5 * ws.k_normal_N_per_m * gap * gap;
  }
  for (std::size_t w = 0; w < state.walls.size(); ++w) state.walls[w].stress_Pa = state.walls[w].normal_force_N / geom[w].length_m;
}

void update_servos(State& state) {
  const double dt = state.dt_s;
  for (WallState& w : state.walls) {
    if (w.motion != WallMotion::servo) continue;
    const double len = std::hypot(w.p1_m.x - w.p0_m.x, w.p1_m.y - w.p0_m.y);
    const double nc = std::max<double>(w.n_contacts, 1.0);
    const double gain = w.gain_alpha * len / (w.k_normal_N_per_m * nc * dt);
    double speed = gain * (w.stress_Pa - w.target_stress_Pa);  // > 0: move outward
    speed = std::clamp(speed, -w.max_speed_m_per_s, w.max_speed_m_per_s);
    w.velocity_m_per_s = {-speed * w.normal.x, -speed * w.normal.y};
  }
}

}  // namespace demla::dem::detail
