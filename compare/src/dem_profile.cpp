// The DEM cliff's surface as a limit-analysis profile, the LA bound on it, and the log spiral
// fitted to an onset's velocity field (dem_profile.hpp).
#include "demla/compare/dem_profile.hpp"

#include <algorithm>
#include <chrono>
#include <deque>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <Eigen/Cholesky>

#include "demla/compare/progress.hpp"
#include "demla/text/number.hpp"

namespace demla::compare {

namespace {

using la::Vec2;

// Per disc: counts as material under the surface rule (docs/design.md, "The surface rule", 1).
std::vector<std::uint8_t> material_mask(const dem::State& s, SurfaceMaterial m) {
  const std::uint32_t n = s.particles.size();
  const dem::ContactStore& C = s.contacts;
  if (m == SurfaceMaterial::all || C.bond.empty()) return std::vector<std::uint8_t>(n, 1);
  std::vector<std::uint8_t> out(n, 0);
  for (std::uint32_t c = 0; c < C.size(); ++c) {
    if (C.bond[c] == static_cast<std::uint8_t>(dem::BondState::intact)) out[C.i[c]] = out[C.j[c]] = 1;
  }
  return out;
}

// Douglas-Peucker: the indices kept of pts[first..last] (both ends kept), iteratively.
std::vector<Vec2> simplify(const std::vector<Vec2>& pts, double tol) {
  if (pts.size() <= 2 || !(tol > 0.0)) return pts;
  std::vector<std::uint8_t> keep(pts.size(), 0);
  keep.front() = keep.back() = 1;
  std::vector<std::pair<std::size_t, std::size_t>> stack{{0, pts.size() - 1}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (b <= a + 1) continue;
    const Vec2 d = pts[b] - pts[a];
    const double len = d.norm();
    double worst = -1.0;
    std::size_t at = a;
    for (std::size_t i = a + 1; i < b; ++i) {
      const Vec2 e = pts[i] - pts[a];
      const double dist = len > 0.0 ? std::abs(la::cross(d, e)) / len : e.norm();
      if (dist > worst) worst = dist, at = i;
    }
    if (worst > tol) {
      keep[at] = 1;
      stack.emplace_back(a, at);
      stack.emplace_back(at, b);
    }
  }
  std::vector<Vec2> out;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (keep[i]) out.push_back(pts[i]);
  }
  return out;
}

// The room the LA search needs behind the crest (H units), as la::run_failure_sequence.
double top_room_over_H(const la::SearchOptions& o) { return o.max_exit_offset_over_depth * (1.0 + o.max_front_offset_over_H) + 1.0; }

// Clockwise angle of d from +x (la::LogSpiral's convention), in (-pi, pi].
double cw_angle(const Vec2& d) { return std::atan2(-d.y(), d.x()); }

// Wraps a onto (ref - pi, ref + pi].
double unwrap(double a, double ref) {
  const double two_pi = 2.0 * std::numbers::pi;
  while (a - ref > std::numbers::pi) a -= two_pi;
  while (a - ref <= -std::numbers::pi) a += two_pi;
  return a;
}

}  // namespace

double DemSurface::height_at(double x) const {
  const auto& e = envelope_over_H;
  if (e.empty() || !(x >= e.front().x() && x <= e.back().x())) return std::numeric_limits<double>::quiet_NaN();
  const auto it = std::lower_bound(e.begin(), e.end(), x, [](const Vec2& p, double v) { return p.x() < v; });
  if (it == e.begin()) return it->y();
  const Vec2& b = *it;
  const Vec2& a = *(it - 1);
  const double t = b.x() > a.x() ? (x - a.x()) / (b.x() - a.x()) : 1.0;
  return a.y() + t * (b.y() - a.y());
}

// ---- The surface -----------------------------------------------------------------------------

DemSurface dem_surface(const dem::CliffSpec& spec, const dem::State& state, const SurfaceOptions& o) {
  const dem::CliffDerived d = dem::derive(spec);
  if (!(o.sample_over_r_min > 0.0) || !(o.simplify_over_r_max >= 0.0) || !(o.top_band_over_r_max > 0.0) ||
      !(o.ground_band_over_r_max > 0.0) || !(o.closing_over_r_max >= 0.0))
    throw std::invalid_argument("SurfaceOptions: sample_over_r_min, top_band_over_r_max, ground_band_over_r_max > 0, "
                                "simplify_over_r_max, closing_over_r_max >= 0");
  DemSurface out;
  const double H = spec.height_m;
  const dem::ParticleStore& P = state.particles;
  const std::vector<std::uint8_t> mat = material_mask(state, o.material);
  // 2. The upper envelope of the material discs, sampled on a regular grid of x over [0, W]
  // and at every disc's two extreme abscissae x_c -+ r and just outside them (delta): a face
  // is a jump of the envelope at a disc's edge, which the extra samples keep vertical.
  const double dx = o.sample_over_r_min * d.r_min_m;
  const double delta = 1e-4 * d.r_min_m;
  std::vector<double> xs;
  const std::size_t ns = static_cast<std::size_t>(std::ceil(d.width_m / dx)) + 1;
  for (std::size_t k = 0; k < ns; ++k) xs.push_back(std::min(d.width_m, double(k) * dx));
  std::vector<std::uint32_t> used;
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    if (!mat[p]) continue;
    const double xc = P.x_m[p], yc = P.y_m[p], r = P.radius_m[p];
    if (!std::isfinite(xc) || !std::isfinite(yc) || !(r > 0.0)) continue;
    used.push_back(p);
    for (double x : {xc - r - delta, xc - r, xc, xc + r, xc + r + delta}) {
      if (x >= 0.0 && x <= d.width_m) xs.push_back(x);
    }
  }
  out.discs_used = static_cast<std::uint32_t>(used.size());
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  std::vector<double> top(xs.size(), -std::numeric_limits<double>::infinity());
  for (std::uint32_t p : used) {
    const double xc = P.x_m[p], yc = P.y_m[p], r = P.radius_m[p];
    auto k = std::lower_bound(xs.begin(), xs.end(), xc - r);
    for (; k != xs.end() && *k <= xc + r; ++k) {
      const double u = *k - xc;
      double& t = top[std::size_t(k - xs.begin())];
      t = std::max(t, yc + std::sqrt(std::max(0.0, r * r - u * u)));
    }
  }
  std::vector<Vec2> raw;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    if (std::isfinite(top[k])) raw.emplace_back((xs[k] - d.x_face_m) / H, (top[k] - d.y_ground_m) / H);
  }
  // 2b. A flat closing of width closing_over_r_max r_max on each side: y(x) = the lower of the
  // highest envelope points within that distance on the left and on the right. It fills the
  // pores between neighbouring discs (V-shaped dips up to r deep) and keeps every step of the
  // envelope where it is: a face stays vertical, a crest and a toe stay sharp.
  const double w = o.closing_over_r_max * d.r_max_m / H;
  // Sliding maxima over [x - w, x] and [x, x + w] (monotone deques: linear in the samples).
  const std::size_t nr = raw.size();
  std::vector<double> left(nr), right(nr);
  {
    std::deque<std::size_t> q;
    for (std::size_t k = 0; k < nr; ++k) {
      while (!q.empty() && raw[q.back()].y() <= raw[k].y()) q.pop_back();
      q.push_back(k);
      while (raw[k].x() - raw[q.front()].x() > w) q.pop_front();
      left[k] = raw[q.front()].y();
    }
    q.clear();
    for (std::size_t k = nr; k-- > 0;) {
      while (!q.empty() && raw[q.back()].y() <= raw[k].y()) q.pop_back();
      q.push_back(k);
      while (raw[q.front()].x() - raw[k].x() > w) q.pop_front();
      right[k] = raw[q.front()].y();
    }
  }
  out.envelope_over_H.resize(nr);
  for (std::size_t k = 0; k < nr; ++k) out.envelope_over_H[k] = Vec2(raw[k].x(), std::min(left[k], right[k]));
  const auto& env = out.envelope_over_H;
  if (env.empty()) {
    out.message = "no disc counts as material (" + std::string(o.material == SurfaceMaterial::bonded ? "bonded" : "all") +
                  "): no surface";
    return out;
  }
  // 3. The top level: mean over strips of 2 r_max in the last H of the highest envelope point.
  const double back_x = (d.width_m - d.x_face_m) / H;
  const double strip = 2.0 * d.r_max_m / H;
  {
    const std::size_t nstrip = std::max<std::size_t>(1, static_cast<std::size_t>(std::floor(1.0 / strip)));
    std::vector<double> best(nstrip, -std::numeric_limits<double>::infinity());
    for (const Vec2& e : env) {
      if (e.x() < back_x - 1.0) continue;
      const std::size_t k = std::min(nstrip - 1, static_cast<std::size_t>((e.x() - (back_x - 1.0)) / strip));
      best[k] = std::max(best[k], e.y());
    }
    double sum = 0.0;
    int n = 0;
    for (double b : best) {
      if (std::isfinite(b)) sum += b, ++n;
    }
    if (n == 0) {
      out.message = "no material in the last H before the back wall: no top level";
      return out;
    }
    out.top_level_over_H = sum / n;
  }
  const double y_top = out.top_level_over_H;
  if (!(y_top > o.ground_band_over_r_max * d.r_max_m / H)) {
    out.message = "the top level " + text::significant(y_top) + " H is at the front ground's: no cliff left";
    return out;
  }
  // 4. Crest: every sample behind it above y_top - band; toe: every sample before it below band.
  const double top_band = o.top_band_over_r_max * d.r_max_m / H;
  const double ground_band = o.ground_band_over_r_max * d.r_max_m / H;
  // The scan starts 2 r_max + the closing width before the back end: the discs against the
  // back wall pack lower (a wall layer), and the closing has nothing beyond the last disc to
  // fill its edge with, so the last samples can sit below the band (seen at lambda = 66.7: "no
  // crest" on a standing cliff).
  const double skip = 2.0 * d.r_max_m / H + w;
  std::size_t start = env.size();
  while (start > 0 && env[start - 1].x() > env.back().x() - skip) --start;
  if (start == 0) start = env.size();
  std::size_t crest = env.size();
  for (std::size_t k = start; k-- > 0;) {
    if (env[k].y() < y_top - top_band) break;
    crest = k;
  }
  if (crest == env.size()) {
    out.message = "the last sample before the back wall is below the top level: no crest";
    return out;
  }
  std::size_t toe = 0;
  bool any_ground = false;
  for (std::size_t k = 0; k < crest; ++k) {
    if (env[k].y() > ground_band) break;
    toe = k;
    any_ground = true;
  }
  if (!any_ground) {
    out.message = "the first sample in front of the face is above the front ground level: no toe";
    return out;
  }
  // 5. The face, clamped to the top level and simplified.
  std::vector<Vec2> face;
  face.emplace_back(env[toe].x(), 0.0);
  for (std::size_t k = toe + 1; k < crest; ++k) face.emplace_back(env[k].x(), std::min(env[k].y(), y_top));
  face.emplace_back(env[crest].x(), y_top);
  face = simplify(face, o.simplify_over_r_max * d.r_max_m / H);
  const double front_x = -d.x_face_m / H;
  out.polyline_over_H.emplace_back(std::min(front_x, face.front().x() - strip), 0.0);
  out.toe_index = 1;
  for (const Vec2& f : face) out.polyline_over_H.push_back(f);
  out.crest_index = out.polyline_over_H.size() - 1;
  out.polyline_over_H.emplace_back(std::max(back_x, face.back().x() + strip), y_top);
  out.ok = true;
  return out;
}

// ---- The LA profile and the bound ------------------------------------------------------------

la::Profile dem_profile(const DemSurface& s, const la::SearchOptions& o) {
  if (!s.ok) throw std::invalid_argument("dem_profile: no surface: " + s.message);
  const auto& pl = s.polyline_over_H;
  const Vec2 toe = pl[s.toe_index];
  const Vec2 crest = pl[s.crest_index];
  std::vector<la::Piece> pieces;
  pieces.push_back(la::Piece::segment(Vec2(toe.x() - (o.max_front_offset_over_H + 2.0), 0.0), toe));
  for (std::size_t i = s.toe_index; i < s.crest_index; ++i) {
    if ((pl[i + 1] - pl[i]).norm() > 0.0) pieces.push_back(la::Piece::segment(pl[i], pl[i + 1]));
  }
  // A face of no length (the toe on the crest) is not a profile.
  if (pieces.size() < 2) throw std::invalid_argument("dem_profile: the face has no length");
  pieces.push_back(la::Piece::segment(crest, Vec2(crest.x() + 2.0 * top_room_over_H(o), crest.y())));
  return la::Profile(std::move(pieces), 1);
}

DemBound bound_on_dem_profile(const dem::CliffSpec& spec, const dem::State& state, const la::SearchOptions& o,
                              const SurfaceOptions& so) {
  const auto t0 = std::chrono::steady_clock::now();
  DemBound out;
  auto done = [&]() {
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  out.surface = dem_surface(spec, state, so);
  if (!out.surface.ok) {
    out.message = "no DEM profile: " + out.surface.message;
    return done();
  }
  o.validate();
  try {
    const la::Profile profile = dem_profile(out.surface, o);
    out.profile_points = profile.pieces().size() + 1;
    const double tan_phi = std::tan(spec.phi_deg * std::numbers::pi / 180.0);
    const la::CriticalResult cr = la::find_critical_mechanism(profile, tan_phi, 1.0, o);
    out.evaluations = cr.evaluations;
    if (cr.optimizer_failed()) {
      out.message = "the LA search's optimiser reported an error";
      return done();
    }
    if (!cr.found) {
      out.message = "the LA search gave up: no admissible mechanism found (widened " + std::to_string(cr.widenings) +
                    " times, " + std::to_string(cr.evaluations) + " evaluations)";
      return done();
    }
    if (!std::isfinite(cr.c_over_gammaH) || !std::isfinite(cr.mechanism.upper_exit.point_m.x())) {
      out.message = "the LA search returned a non-finite mechanism";
      return done();
    }
    out.found = true;
    out.c_over_gammaH = cr.c_over_gammaH;
    out.mechanism = cr.mechanism;
    out.L_over_H = cr.mechanism.upper_exit.point_m.x() - 0.0;  // the original face is x = 0
    out.pass = cr.pass;
    out.at_search_bound = cr.at_search_bound;
  } catch (const std::exception& e) {
    out.found = false;
    out.message = std::string("the DEM profile is not a valid LA profile: ") + e.what();
  }
  return done();
}

SpiralFields spiral_fields(const la::Mechanism& m, double unit) {
  SpiralFields f;
  f.centre_over_H = m.spiral.centre_m / unit;
  f.r0_over_H = m.spiral.r0_m / unit;
  f.theta0_rad = m.theta0_rad;
  f.thetah_rad = m.thetah_rad;
  f.tan_phi = m.spiral.tan_phi;
  return f;
}

// ---- The spiral fit --------------------------------------------------------------------------

SpiralFit fit_log_spiral(const dem::CliffSpec& spec, const dem::State& s, double tan_phi, const SpiralFitOptions& o) {
  SpiralFit out;
  out.tan_phi = tan_phi;
  auto fail = [&](std::string msg) {
    SpiralFit f;
    f.tan_phi = tan_phi;
    f.message = std::move(msg);
    f.moving_particles = out.moving_particles;
    f.points = out.points;
    // What was found before the failure (finite by construction), for the message's reader.
    f.omega_rad_per_s = out.omega_rad_per_s;
    f.rotation_centre_over_H = out.rotation_centre_over_H;
    f.rotation_rms_rel = out.rotation_rms_rel;
    return f;
  };
  if (!(tan_phi >= 0.0) || !std::isfinite(tan_phi)) return fail("tan_phi = " + text::significant(tan_phi) + ": must be finite and >= 0");
  const dem::CliffDerived d = dem::derive(spec);
  const double H = spec.height_m;
  const dem::ParticleStore& P = s.particles;
  const std::uint32_t n = P.size();
  if (n == 0) return fail("the state has no disc");
  // 1. Moving discs (LA frame positions, velocities in H per second).
  std::vector<Vec2> pos(n), vel(n);
  double vmax = 0.0;
  for (std::uint32_t p = 0; p < n; ++p) {
    pos[p] = Vec2((P.x_m[p] - d.x_face_m) / H, (P.y_m[p] - d.y_ground_m) / H);
    vel[p] = Vec2(P.vx_m_per_s[p], P.vy_m_per_s[p]) / H;
    const double v = vel[p].norm();
    if (std::isfinite(v)) vmax = std::max(vmax, v);
  }
  if (!(vmax > 0.0)) return fail("no disc moves: no velocity field to fit");
  std::vector<std::uint8_t> moving(n, 0);
  for (std::uint32_t p = 0; p < n; ++p) moving[p] = vel[p].norm() > o.moving_fraction * vmax && pos[p].allFinite();
  // 1b. The failing block: the connected group of moving discs (two are neighbours when their
  // gap is below r_min) with the largest sum of r^2 v^2 (kinetic energy). At an onset the
  // elastic waves of the bond breakage shake discs all over the cliff above 10 % of the
  // largest speed (at the small cliff's first onset: about 80 of 175 moving discs, far
  // behind the block); they would spoil the rigid fit. They count neither as moving nor as
  // still (`ignored`).
  std::vector<std::uint8_t> ignored(n, 0);
  {
    std::vector<std::uint32_t> parent(n);
    for (std::uint32_t p = 0; p < n; ++p) parent[p] = p;
    const auto find = [&](std::uint32_t p) {
      while (parent[p] != p) p = parent[p] = parent[parent[p]];
      return p;
    };
    const double gap = d.r_min_m / H, cell = 2.0 * d.r_max_m / H + gap;
    std::map<std::pair<long, long>, std::vector<std::uint32_t>> grid;
    for (std::uint32_t p = 0; p < n; ++p) {
      if (moving[p]) grid[{long(std::floor(pos[p].x() / cell)), long(std::floor(pos[p].y() / cell))}].push_back(p);
    }
    for (const auto& [key, list] : grid) {
      for (long gx = key.first - 1; gx <= key.first + 1; ++gx) {
        for (long gy = key.second - 1; gy <= key.second + 1; ++gy) {
          const auto it = grid.find({gx, gy});
          if (it == grid.end()) continue;
          for (std::uint32_t a : list) {
            for (std::uint32_t b : it->second) {
              if (a < b && (pos[a] - pos[b]).norm() < (P.radius_m[a] + P.radius_m[b]) / H + gap) parent[find(a)] = find(b);
            }
          }
        }
      }
    }
    std::map<std::uint32_t, double> energy;
    for (std::uint32_t p = 0; p < n; ++p) {
      if (moving[p]) energy[find(p)] += P.radius_m[p] * P.radius_m[p] * vel[p].squaredNorm();
    }
    std::uint32_t best = 0;
    double best_e = -1.0;
    for (const auto& [root, e] : energy) {
      if (e > best_e) best_e = e, best = root;
    }
    for (std::uint32_t p = 0; p < n; ++p) {
      if (moving[p] && find(p) != best) moving[p] = 0, ignored[p] = 1;
    }
  }
  // 2. Rigid rotation: vx = -y w + b, vy = x w - a (a = w cx, b = w cy), least squares. A
  // centre farther than max_centre_over_H from the moving discs' mean is no centre (a block
  // that slides: a translation, the limit of a rotation about a centre at infinity): the
  // reference motion is then the mean velocity.
  double w = 0.0;
  Vec2 c(0.0, 0.0);
  bool rotation = false;
  Vec2 mean_pos(0.0, 0.0);
  for (int pass = 0; pass < 2; ++pass) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
    std::uint32_t m = 0;
    Vec2 mean_vel(0.0, 0.0);
    mean_pos = Vec2(0.0, 0.0);
    double vrms = 0.0;
    for (std::uint32_t p = 0; p < n; ++p) {
      if (!moving[p]) continue;
      ++m;
      const Eigen::Vector3d gx(-pos[p].y(), 0.0, 1.0), gy(pos[p].x(), -1.0, 0.0);  // unknowns (w, a, b)
      A += gx * gx.transpose() + gy * gy.transpose();
      rhs += gx * vel[p].x() + gy * vel[p].y();
      mean_vel += vel[p];
      mean_pos += pos[p];
      vrms += vel[p].squaredNorm();
    }
    out.moving_particles = m;
    if (m < o.min_moving)
      return fail(counted(m, "moving disc") + " (speed above " + text::significant(o.moving_fraction) +
                  " of the largest, in the block): fewer than " + std::to_string(o.min_moving));
    mean_vel /= double(m);
    mean_pos /= double(m);
    vrms = std::sqrt(vrms / double(m));
    const Eigen::Vector3d sol = A.ldlt().solve(rhs);
    w = sol(0);
    rotation = sol.allFinite() && w != 0.0;
    if (rotation) {
      c = Vec2(sol(1) / w, sol(2) / w);
      rotation = c.allFinite() && (c - mean_pos).norm() <= o.max_centre_over_H;
    }
    double res = 0.0;
    for (std::uint32_t p = 0; p < n; ++p) {
      if (!moving[p]) continue;
      const Vec2 vf = rotation ? Vec2(-w * (pos[p] - c).y(), w * (pos[p] - c).x()) : mean_vel;
      res += (vel[p] - vf).squaredNorm() / m;
      if (pass == 0 && (vel[p] - vf).norm() > o.outlier_fraction * vel[p].norm()) moving[p] = 0, ignored[p] = 1;
    }
    out.rotation_rms_rel = std::sqrt(res) / vrms;
  }
  if (rotation) {
    out.omega_rad_per_s = w;
    out.rotation_centre_over_H = c;
  }
  // 3. The interface: a point between each moving disc and each still disc it touches (gap
  // below r_min), at the contact point (weighted by the radii).
  std::vector<Vec2> iface;
  {
    const double gap = d.r_min_m / H, cell = 2.0 * d.r_max_m / H + gap;
    std::map<std::pair<long, long>, std::vector<std::uint32_t>> still;
    for (std::uint32_t p = 0; p < n; ++p) {
      if (!moving[p] && !ignored[p] && pos[p].allFinite() && vel[p].norm() <= o.moving_fraction * vmax)
        still[{long(std::floor(pos[p].x() / cell)), long(std::floor(pos[p].y() / cell))}].push_back(p);
    }
    for (std::uint32_t p = 0; p < n; ++p) {
      if (!moving[p]) continue;
      const long gx0 = long(std::floor(pos[p].x() / cell)), gy0 = long(std::floor(pos[p].y() / cell));
      for (long gx = gx0 - 1; gx <= gx0 + 1; ++gx) {
        for (long gy = gy0 - 1; gy <= gy0 + 1; ++gy) {
          const auto it = still.find({gx, gy});
          if (it == still.end()) continue;
          for (std::uint32_t q : it->second) {
            const double ri = P.radius_m[p] / H, rj = P.radius_m[q] / H;
            if ((pos[q] - pos[p]).norm() < ri + rj + gap) iface.push_back(pos[p] + (pos[q] - pos[p]) * (ri / (ri + rj)));
          }
        }
      }
    }
  }
  out.points = static_cast<std::uint32_t>(iface.size());
  out.boundary_over_H = iface;
  if (iface.size() < o.min_points)
    return fail(counted(iface.size(), "interface point") + " between moving and still discs: fewer than " +
                std::to_string(o.min_points));
  // 4. The spiral about a centre: ln r = ln A + theta tan_phi (slope fixed); angles unwrapped
  // about the direction of the interface's mean, so a block below its centre has theta in
  // (0, pi) as la::LogSpiral's.
  struct About {
    double lnA = 0.0, var = std::numeric_limits<double>::infinity(), ref = 0.0;
    double inside = 0.0;  // fraction of the moving discs inside the spiral (the block side)
  };
  Vec2 iface_mean(0.0, 0.0);
  for (const Vec2& q : iface) iface_mean += q / double(iface.size());
  const auto about = [&](const Vec2& cc) {
    About a;
    a.ref = cw_angle(iface_mean - cc);
    double s1 = 0.0, s2 = 0.0;
    for (const Vec2& q : iface) {
      const double r = (q - cc).norm();
      if (!(r > 0.0)) return a;
      const double v = std::log(r) - unwrap(cw_angle(q - cc), a.ref) * tan_phi;
      s1 += v;
      s2 += v * v;
    }
    const double nn = double(iface.size());
    a.lnA = s1 / nn;
    a.var = std::max(0.0, s2 / nn - a.lnA * a.lnA);
    std::uint32_t in = 0, all = 0;
    for (std::uint32_t p = 0; p < n; ++p) {
      if (!moving[p]) continue;
      ++all;
      const Vec2 q = pos[p] - cc;
      if (q.norm() < std::exp(a.lnA + unwrap(cw_angle(q), a.ref) * tan_phi)) ++in;
    }
    a.inside = all ? double(in) / all : 0.0;
    return a;
  };
  About best;
  if (rotation) {
    const About a = about(c);
    if (a.inside >= 0.5) best = a, out.centre_from = "rotation";
  }
  if (out.centre_from.empty()) {
    // Geometric fit: the centre minimising the variance of ln r - theta tan_phi over the
    // interface, with the block inside the spiral; grids shrinking by 5 about the best, from a
    // box of +-max_centre_over_H about the interface's mean.
    Vec2 bc = iface_mean;
    double span = o.max_centre_over_H;
    bool any = false;
    for (int round = 0; round < 6; ++round) {
      const Vec2 centre0 = bc;
      for (int i = -10; i <= 10; ++i) {
        for (int j = -10; j <= 10; ++j) {
          const Vec2 cc = centre0 + span * Vec2(i / 10.0, j / 10.0);
          if ((cc - iface_mean).norm() > o.max_centre_over_H) continue;
          const About a = about(cc);
          if (a.inside >= 0.5 && a.var < best.var) best = a, bc = cc, any = true;
        }
      }
      span /= 5.0;
    }
    if (!any) return fail("no spiral centre within " + text::significant(o.max_centre_over_H) + " H keeps the block inside the spiral");
    c = bc;
    out.centre_from = "geometry";
  }
  out.centre_over_H = c;
  const double lnA = best.lnA, ref = best.ref;
  const auto radius = [&](double t) { return std::exp(lnA + t * tan_phi); };
  double rms = 0.0, t_lo = std::numeric_limits<double>::infinity(), t_hi = -t_lo, t_mid = 0.0;
  for (const Vec2& q : iface) {
    const double t = unwrap(cw_angle(q - c), ref);
    const double e = (q - c).norm() - radius(t);
    rms += e * e / double(iface.size());
    t_lo = std::min(t_lo, t);
    t_hi = std::max(t_hi, t);
    t_mid += t / double(iface.size());
  }
  out.rms_over_H = std::sqrt(rms);
  // 5. The exits: where the spiral leaves the soil of the onset state's envelope.
  const DemSurface surf = dem_surface(spec, s, o.surface);
  if (surf.envelope_over_H.empty()) return fail("no surface to find the exits on: " + surf.message);
  const auto point = [&](double t) { return Vec2(c + radius(t) * Vec2(std::cos(t), -std::sin(t))); };
  // The block ends at the toe level unless the DEM block itself reaches below it (a failure
  // under the toe): the spiral through the toe runs on into the foundation, which is soil but
  // does not move. Floor: the lowest moving disc's bottom, or the toe level if higher.
  double floor_y = 0.0;
  for (std::uint32_t p = 0; p < n; ++p) {
    if (moving[p]) floor_y = std::min(floor_y, pos[p].y() - P.radius_m[p] / H);
  }
  const auto in_soil = [&](double t) {
    const Vec2 q = point(t);
    const double y = surf.height_at(q.x());
    return std::isfinite(y) && q.y() < y && q.y() >= floor_y;
  };
  const auto exit_from = [&](double t_start, double dir, double& t_exit) {
    if (!in_soil(t_start)) return false;
    const double step = 1e-3;
    double a = t_start;  // in the soil
    for (int i = 1; i <= int(std::numbers::pi / step); ++i) {
      double b = t_start + dir * step * i;
      if (!in_soil(b)) {  // bisect between a (soil) and b (air)
        for (int j = 0; j < 40; ++j) {
          const double mid = 0.5 * (a + b);
          (in_soil(mid) ? a : b) = mid;
        }
        t_exit = 0.5 * (a + b);
        return true;
      }
      a = b;
    }
    return false;
  };
  // Start from the mean interface angle when an extreme one's spiral point is in the air.
  double th0 = 0.0, thh = 0.0;
  const double s0 = in_soil(t_lo) ? t_lo : t_mid, s1 = in_soil(t_hi) ? t_hi : t_mid;
  if (!exit_from(s0, -1.0, th0) || !exit_from(s1, +1.0, thh))
    return fail("the fitted spiral does not run from the top to the face inside the soil (no exit found)");
  out.theta0_rad = th0;
  out.thetah_rad = thh;
  out.r0_over_H = radius(th0);
  out.upper_exit_over_H = point(th0);
  out.lower_exit_over_H = point(thh);
  if (!std::isfinite(out.r0_over_H) || !out.centre_over_H.allFinite()) return fail("non-finite spiral");
  out.ok = true;
  return out;
}

}  // namespace demla::compare
