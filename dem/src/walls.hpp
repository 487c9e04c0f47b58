#pragma once
// Walls: rigid frictionless segments with a linear normal spring (internal API).
//
// THE CONTACT RULE: a wall is a thin rigid plate with two faces and
// rounded ends. A disc interacts with it through the distance d from the disc's centre to
// the nearest point of the segment: overlap = r - d when d < r, force k * overlap along the
// line from that nearest point to the centre (so along +-normal when the centre projects
// inside the segment, radially from the endpoint past it). Whichever side a disc is on, it is
// pushed back to that side; the particle side (WallState::normal) matters only for the
// read-out's sign and the servo's direction.
//  - A disc pressed into either face gets exactly k * overlap; the overlap, hence the force,
//    never exceeds k r (reached only with the centre on the wall). A disc can cross a wall
//    only by being crushed through it, past an overlap of r = half its diameter; the overlap
//    guard (guards.max_overlap_over_diameter, checked on walls too) catches that only when
//    it is set below 0.5.
//  - The spring energy k max(0, r - d)^2 / 2 is continuous in the disc and wall positions, so
//    a wall moving past a disc, withdrawn from the specimen or slid along its line past
//    debris, only does the work F . v of a spring it compresses gradually: no disc is ever
//    catapulted through or out of a wall.
// Why not a one-sided wall (discs behind it feel nothing): a disc crossing its plane from
// behind, as when a withdrawn wall sweeps through the debris on its back, would meet the full
// overlap r in one step and be thrown with k r^2 / 2. Two faces need no per-contact state
// (a latched side would behave the same below an overlap of r, and needs history).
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

// One disc-wall pair at the current positions: the gap (m, negative = overlap), the unit
// direction of the wall's push on the disc, and where along the wall the centre projects.
struct WallHit {
  double gap_m;  // d - r (the rule above)
  double dx, dy;  // unit direction of the push on the disc
  double s_m;     // position of the centre's projection along p0 -> p1, m (may be outside
                  // [0, length]: past an end)
};

inline WallHit wall_hit(const WallGeom& g, double x, double y, double r) {
  const double rx = x - g.ax;
  const double ry = y - g.ay;
  const double s = rx * g.ux + ry * g.uy;
  if (s >= 0.0 && s <= g.length_m) {
    // Either face: pushed along the normal towards the side the centre is on.
    const double h = rx * g.nx + ry * g.ny;
    return h >= 0.0 ? WallHit{h - r, g.nx, g.ny, s} : WallHit{-h - r, -g.nx, -g.ny, s};
  }
  // Past an end: the rounded end.
  const double qx = s < 0.0 ? g.ax : g.ax + g.length_m * g.ux;
  const double qy = s < 0.0 ? g.ay : g.ay + g.length_m * g.uy;
  const double dx = x - qx;
  const double dy = y - qy;
  const double d = std::sqrt(dx * dx + dy * dy);
  if (d > 0.0) return WallHit{d - r, dx / d, dy / d, s};
  return WallHit{-r, g.nx, g.ny, s};
}

// The gap (m, negative = overlap) and the unit direction of the wall's push on the disc
// (wall_hit() without the position along the wall).
inline double wall_gap(const WallGeom& g, double x, double y, double r, double& dirx, double& diry) {
  const WallHit h = wall_hit(g, x, y, r);
  dirx = h.dx;
  diry = h.dy;
  return h.gap_m;
}

// WallState of each scene wall at t = 0.
std::vector<WallState> init_walls(const Scene& scene);

// Translates the walls by velocity * dt and adds the work of their motion to the counters.
void move_walls(State& state);

// Each wall's read-out (force, stress, contact count, spring energy, loaded length) from the
// current positions, over the disc-wall candidates in list order (serial: fixed order). The
// disc side of these forces is added by the step's per-disc force pass.
// The stress is the normal force (compressive positive; a disc pressing on the back face
// counts negative) over the loaded length of scene.walls[w].loaded_length (scene.hpp,
// LoadedLength): touching_discs takes the extent of the discs pressing on the particle side
// (reads their radii), opposite_walls the current distance between the two walls
// perpendicular to it, given the scene's length.
void wall_readout(const Scene& scene, State& state);

// The same from the candidates' hits as the force pass found them (hits[k] for candidate k):
// the serial read-out then reads this compact array instead of the discs' positions (which
// would pull the other threads' cache lines to this core every step).
void wall_readout(const Scene& scene, State& state, const std::vector<WallHit>& hits);

// Servo walls: next velocity v = G (sigma - sigma_target) along the outward normal,
// G = alpha L / (k max(N_contacts, 1) dt) with L the loaded length of the last read-out (the
// length the stress is over), capped at the wall's max speed.
void update_servos(State& state);

}  // namespace demla::dem::detail
