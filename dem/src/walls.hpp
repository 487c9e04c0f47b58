#pragma once
// Walls: rigid frictionless segments with a linear normal spring (internal API).
// A disc whose centre projects inside the segment is pushed along the inward normal with
// overlap = r - h (h = signed distance of the centre on the particle side, so a disc that
// crossed the wall is pushed back). Past an endpoint the wall acts as a rounded end: the
// force is along the line from the endpoint to the centre.
#include <cmath>
#include <vector>

#include "demla/dem/scene.hpp"
#include "demla/dem/state.hpp"

namespace demla::dem::detail {

struct WallGeom {
  double ax, ay;  // p0, m
  double ux, uy;  // unit tangent p0 -> p1
  double nx, ny;  // inward unit normal
  double length_m;
};

inline WallGeom wall_geom(const WallState& w) {
  WallGeom g{};
  g.ax = w.p0_m.x;
  g.ay = w.p0_m.y;
  const double ex = w.p1_m.x - w.p0_m.x;
  const double ey = w.p1_m.y - w.p0_m.y;
  g.length_m = std::sqrt(ex * ex + ey * ey);
  g.ux = ex / g.length_m;
  g.uy = ey / g.length_m;
  g.nx = w.normal.x;
  g.ny = w.normal.y;
  return g;
}

// Gap between a disc and the wall (m, negative = overlap) and the unit direction of the
// wall's push on the disc.
inline double wall_gap(const WallGeom& g, double x, double y, double r, double& dirx, double& diry) {
  const double rx = x - g.ax;
  const double ry = y - g.ay;
  const double s = rx * g.ux + ry * g.uy;
  if (s >= 0.0 && s <= g.length_m) {
    dirx = g.nx;
    diry = g.ny;
    return rx * g.nx + ry * g.ny - r;
  }
  const double qx = s < 0.0 ? g.ax : g.ax + g.length_m * g.ux;
  const double qy = s < 0.0 ? g.ay : g.ay + g.length_m * g.uy;
  const double dx = x - qx;
  const double dy = y - qy;
  const double d = std::sqrt(dx * dx + dy * dy);
  if (d > 0.0) {
    dirx = dx / d;
    diry = dy / d;
  } else {
    dirx = g.nx;
    diry = g.ny;
  }
  return d - r;
}

// WallState of each scene wall at t = 0.
std::vector<WallState> init_walls(const Scene& scene);

// Translates the walls by velocity * dt and adds the work of their motion to the counters.
void move_walls(State& state);

// One disc-wall candidate at the current positions: gap (m, negative = touching) and the unit
// direction of the wall's push on the disc (wall_gap()).
struct WallHit {
  double gap_m;
  double dx, dy;
};

// Each wall's read-out (force, stress, contact count, spring energy) from the current
// positions, over the disc-wall candidates in list order (serial: fixed order). The disc
// side of these forces is added by the step's per-disc force pass.
void wall_readout(State& state);

// The same from the candidates' hits as the force pass found them (hits[k] for candidate k):
// the serial read-out then reads this compact array instead of the discs' positions (which
// would pull the other threads' cache lines to this core every step).
void wall_readout(State& state, const std::vector<WallHit>& hits);

// Servo walls: next velocity v = G (sigma - sigma_target) along the outward normal,
// G = alpha L / (k max(N_contacts, 1) dt), capped at the wall's max speed.
void update_servos(State& state);

}  // namespace demla::dem::detail
