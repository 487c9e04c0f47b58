// Walls: initial state, motion, disc-wall read-out (force, loaded length, stress), PFC servo.
#include "walls.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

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

void wall_readout(const Scene& scene, State& state) {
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
  wall_readout(scene, state, hits);
}

void wall_readout(const Scene& scene, State& state, const std::vector<WallHit>& hits) {
  const WallContactStore& W = state.wall_contacts;
  const std::vector<double>& radius = state.particles.radius_m;
  const std::size_t nw = state.walls.size();
  std::vector<WallGeom> geom;
  geom.reserve(nw);
  // Extent [lo, hi] along each wall of the discs pressing on its particle side.
  std::vector<double> lo(nw, std::numeric_limits<double>::infinity());
  std::vector<double> hi(nw, -std::numeric_limits<double>::infinity());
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
    const WallHit& h = hits[c];
    if (!(h.gap_m < 0.0)) continue;
    const double f = -ws.k_normal_N_per_m * h.gap_m;  // the force the gather applied to the disc
    const double along_normal = h.dx * g.nx + h.dy * g.ny;
    ws.force_N.x -= f * h.dx;
    ws.force_N.y -= f * h.dy;
    ws.normal_force_N += f * along_normal;
    ws.n_contacts += 1;
    ws.spring_energy_J += 0.5 * ws.k_normal_N_per_m * h.gap_m * h.gap_m;
    if (along_normal > 0.0 && scene.walls[wi].loaded_length == LoadedLength::touching_discs) {
      const double r = radius[W.particle[c]];
      lo[wi] = std::min(lo[wi], h.s_m - r);
      hi[wi] = std::max(hi[wi], h.s_m + r);
    }
  }
  // Loaded length (scene.hpp, LoadedLength) and the stress over it.
  for (std::size_t w = 0; w < nw; ++w) {
    WallState& ws = state.walls[w];
    const Wall& spec = scene.walls[w];
    double len = geom[w].length_m;
    switch (spec.loaded_length) {
      case LoadedLength::touching_discs:
        if (hi[w] > lo[w]) len = std::min(hi[w], geom[w].length_m) - std::max(lo[w], 0.0);
        break;
      case LoadedLength::opposite_walls: {
        const auto ab = opposite_walls_of(scene, w);
        const Vec2 a = state.walls[ab[0]].p0_m, b = state.walls[ab[1]].p0_m;
        len = std::abs((a.x - b.x) * geom[w].ux + (a.y - b.y) * geom[w].uy);
        break;
      }
      case LoadedLength::given: len = spec.loaded_length_m; break;
    }
    ws.loaded_length_m = len;
    ws.stress_Pa = ws.normal_force_N / len;
  }
}

void update_servos(State& state) {
  const double dt = state.dt_s;
  for (WallState& w : state.walls) {
    if (w.motion != WallMotion::servo) continue;
    const double nc = std::max<double>(w.n_contacts, 1.0);
    const double gain = w.gain_alpha * w.loaded_length_m / (w.k_normal_N_per_m * nc * dt);
    double speed = gain * (w.stress_Pa - w.target_stress_Pa);  // > 0: move outward
    speed = std::clamp(speed, -w.max_speed_m_per_s, w.max_speed_m_per_s);
    w.velocity_m_per_s = {-speed * w.normal.x, -speed * w.normal.y};
  }
}

}  // namespace demla::dem::detail
